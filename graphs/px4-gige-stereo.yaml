# A PX4 drone with two GigE Vision cameras and no camera-side IMU: the IMU, the clock and the landing
# controller are the autopilot's, over MAVLink v2 (README, "Autopilot link").
#  - PX4: a MAVLink instance on the companion link, e.g. TELEM2 at 921600 baud in onboard mode
#    (MAV_1_CONFIG = TELEM 2, MAV_1_MODE = Onboard, SER_TEL2_BAUD = 921600), streaming HIGHRES_IMU at
#    200 Hz and DISTANCE_SENSOR (MAV_1_RATE high enough, or MAV_CMD_SET_MESSAGE_INTERVAL).
#  - SITL or an Ethernet link instead: endpoint udpin:0.0.0.0:14540 (PX4's onboard port).
#  - Cameras: hardware-triggered by the flight controller's camera trigger output, as in
#    gige-stereo-mono8.yaml. Their frames are matched to the autopilot's IMU through TIMESYNC
#    (time_base: timesync): the frame's host capture time against the IMU mapped to the host clock.
source:
  type: aravis            # two GigE Vision cameras through Aravis
  camera:
    left_id: Basler-acA1440-220um-40123456    # vendor-model-serial as Aravis lists it (or the serial, or an IP)
    right_id: Basler-acA1440-220um-40123457   # the right camera (cam1 of the calibration), as Aravis lists it
    width: 1440                    # the acA1440's full sensor width: calibrate at exactly this region
    height: 1080                   # the full sensor height: 1440x1080 Mono8 at 30 Hz is 47 MB/s, under GigE's 125 MB/s
    offset_x: 0                    # no crop: the region the calibration was made at
    offset_y: 0                    # no crop: the region the calibration was made at
    pixel_format: Mono8            # 8-bit grey: what the matcher takes, and the least link bandwidth
    trigger: hardware              # both exposures start on the same pulse: no left/right skew while the drone moves
    trigger_source: Line1          # the opto-isolated input on Basler ace; FLIR Blackfly S: Line0
    frame_rate: 0                  # set by the trigger pulses (30 Hz)
    exposure_us: 2000              # short: the drone moves and vibrates
    gain: 0                        # no analogue gain, the least sensor noise: the short exposure needs daylight
    packet_size: 8192              # jumbo frames on the link (MTU 9000); 1500-byte links: 1444
    buffers: 8                     # 8 stream buffers per camera (0.27 s at 30 Hz): Aravis never waits for a free one
    pairing: frame_id              # both cameras count the same pulses; offset learned from arrival times
    pair_tolerance_ms: 5           # one pulse for both: arrivals differ by link jitter only, far under the 33 ms period
    timeout_ms: 150                # 4.5 missed pulses at 30 Hz = camera lost: ABORT camera, reconnect
    reconnect_ms: 200              # retry a lost camera 5 times a second: back a few frames after the link returns
calibration:
  path: calib/gige-stereo-mono8.yaml   # TEMPLATE values: replace with your rig's calibration
rectify:
  alpha: 0                # rectified images cropped to valid pixels: no black border for BM to match
  parallel_lr: false      # each remap's rows over both workers: a late worker takes a share, not an image
matcher:
  type: bm                # OpenCV block matching: the matcher 2 cores run fastest
  num_disparities: 512    # how close the sliding window can reach: f*B/512 = 0.55 m (f = 1400 px, B = 0.2 m)
  search_window_px: 320   # searched from f*B/(2h): at 1 m [140, 460) holds the 280 px ground, grass and sway
  block_size: 15          # 15x15 px window: 6.4 cm of ground at 6 m, 1 cm at 1 m (f = 1400 px)
  speckle_window: 400     # mismatched blobs up to 20x20 px go: at the top of a descent one reads as a 0.4 m step
  region: true            # the footprint region fine, the rest of the image coarse (cells around it)
  region_max_box_px: 360  # full resolution until the 1/2 pass alone spans 180 px: an in-between scale reads the footprint rougher
  region_close_min_box_px: 180  # once the coarse pass alone spans that box, it decides alone
grid:
  cell_size_m: 0.5        # 0.5 m cells: the 1 m footprint is 2x2 whole cells around the grid centre
  cells_per_side: 6       # a 3 m square: the footprint plus 1 m of surroundings on each side
  pixel_stride: 2         # every 2nd pixel: a 0.5 m cell at 6 m is 117 px, still ~3400 points (50 needed)
footprint:
  size_m: 1.0               # the square under the drone that must be safe to touch down on
  max_slope_deg: 10         # steeper ground risks the drone sliding or tipping over at touchdown
  max_roughness_m: 0.05     # bumps over 5 cm in a cell can catch a leg and tip the drone
  disparity_noise_px: 0.25  # the matcher's sub-pixel noise: roughness over the limit by less than h^2*0.25/(f*B) is UNKNOWN until lower
mono:
  outside_step_px: 80     # the paper's 20 px grid over the footprint (it decides), every 80 px elsewhere
  region_max_points: 160  # the footprint's grid thinned to every k-th point past 160: its cost stops growing
runtime:
  threads: 2              # the companion computer's two cores
  max_in_flight: 2        # the next frame's rectify and homography fill the cores while this one's match ends
  decision_deadline_ms: 150  # 4.5 trigger periods at 30 Hz: a decision never acts on ground older than that
mavlink:
  enabled: true                 # the IMU, the clock and the hold command are PX4's, over MAVLink
  endpoint: serial:/dev/ttyTHS1:921600   # Jetson's UART on the carrier board; Raspberry Pi: /dev/ttyAMA0
  system_id: 1                  # the autopilot's system
  component_id: 191             # MAV_COMP_ID_ONBOARD_COMPUTER
  target_system: 1              # PX4's default MAV_SYS_ID
  target_component: 1           # MAV_COMP_ID_AUTOPILOT1
  imu: highres_imu              # the Madgwick node's samples come from the autopilot
  # PX4's body axes are FRD; the graph's IMU axes are the left camera's (x right, y down, z along the
  # view). Looking down with the image top toward the nose: x = right, y = back, z = down = yaw -90.
  imu_roll_deg: 0
  imu_pitch_deg: 0              # no pitch between the FRD body and the camera (see above)
  imu_yaw_deg: -90              # image top toward the nose: the camera's x is the body's right (see above)
  attitude: madgwick            # or autopilot: PX4's own ATTITUDE_QUATERNION (EKF2) instead
  altitude_hint: distance_sensor  # a downward rangefinder narrows the disparity band before the first height
  time_base: timesync           # frames are stamped by the host, not PX4: TIMESYNC maps PX4's clock to capture time
  timesync_period_ms: 1000      # once a second follows the two clocks' drift at negligible link load
  heartbeat_timeout_ms: 1500    # PX4 sends HEARTBEAT at 1 Hz: one lost is tolerated, two are not
  imu_timeout_ms: 50            # 10 missed samples at 200 Hz
  decision_period_ms: 0         # LZ_SAFE with every decision
  abort_command: 193            # MAV_CMD_DO_PAUSE_CONTINUE ...
  abort_param1: 0               # ... 0 = hold position
  ack_timeout_ms: 250           # far above a 921600-baud round trip; with 3 retries the hold is given up after 1 s
  max_retries: 3                # 4 tries in 1 s: a hold PX4 has not acknowledged by then has failed

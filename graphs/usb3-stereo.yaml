# Two USB3 Vision cameras (each on its own USB3 port or hub), Mono8, hardware-triggered from one
# line. Aravis needs access to the USB device nodes: see docs/cameras.md for the udev rule.
# Adapt to your rig (docs/cameras.md): ids from `lz-pipeline --list-cameras`, trigger line, calibration.
source:
  type: aravis            # two USB3 Vision cameras through Aravis (libusb)
  camera:
    left_id: FLIR-Blackfly S BFS-U3-13Y3M-21234567    # as Aravis lists it (or the serial)
    right_id: FLIR-Blackfly S BFS-U3-13Y3M-21234568   # the right camera (cam1 of the calibration)
    width: 1280                    # the BFS-U3-13Y3M's full 1280x1024 sensor: calibrate at exactly this size
    height: 1024                   # the full sensor height: no crop, the region the calibration was made at
    pixel_format: Mono8            # 8-bit grey: what the matcher takes, and the least USB bandwidth
    trigger: hardware              # both exposures start on the same pulse: no left/right skew while the drone moves
    trigger_source: Line0          # the Blackfly S's opto-isolated input
    exposure_us: 2000              # short: the drone moves and vibrates (1 mm of travel at 0.5 m/s)
    gain: 0                        # no analogue gain, the least sensor noise: the short exposure needs daylight
    buffers: 8                     # 8 stream buffers per camera (0.27 s at 30 Hz): Aravis never waits for a free one
    pairing: frame_id              # USB3 Vision block ids are 64-bit: no wrap
    pair_tolerance_ms: 5           # one pulse for both: arrivals differ by USB jitter only, well under a 33 ms period
    timeout_ms: 150                # 4.5 missed pulses at 30 Hz = camera lost: ABORT camera, reconnect
    reconnect_ms: 300              # USB re-enumeration after a replug takes a moment
calibration:
  path: calib/usb3-stereo.yaml     # TEMPLATE values: replace with your rig's calibration
rectify:
  alpha: 0                # rectified images cropped to valid pixels: no black border for BM to match
  parallel_lr: false      # each remap's rows over both workers: a late worker takes a share, not an image
matcher:
  type: bm                # OpenCV block matching: the matcher 2 cores run fastest
  num_disparities: 240    # how close the sliding window can reach: f*B/240 = 0.5 m (f = 800 px, B = 0.15 m)
  search_window_px: 144   # searched from f*B/(2h): at 1 m [60, 204) holds the 120 px ground, grass and sway
  block_size: 15          # 15x15 px window: 11 cm of ground at 6 m, 2 cm at 1 m (f = 800 px)
  speckle_window: 400     # mismatched blobs up to 20x20 px go: at the top of a descent one reads as a 0.4 m step
  region: true            # the footprint region fine, the rest of the image coarse (cells around it)
  region_max_box_px: 360  # full resolution until the 1/2 pass alone spans 180 px: an in-between scale reads the footprint rougher
  region_close_min_box_px: 180  # once the coarse pass alone spans that box, it decides alone
grid:
  cell_size_m: 0.5        # 0.5 m cells: the 1 m footprint is 2x2 whole cells around the grid centre
  cells_per_side: 6       # a 3 m square: the footprint plus 1 m of surroundings on each side
  pixel_stride: 2         # every 2nd pixel: a 0.5 m cell at 6 m is 67 px, still ~1100 points (50 needed)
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

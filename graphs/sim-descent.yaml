# The built-in graph: what lz-pipeline runs with no --graph, and scripts/demo.sh. The simulated
# ZED-like rig (1280x720, f = 700 px, B = 0.12 m, mild distortion, 0.3 deg misalignment) at 30 Hz
# with a 200 Hz IMU, descending from 6 m to 1 m at 0.5 m/s over flat ground, on the fast path: the
# footprint matched at a fixed ground sampling, the rest of the image coarse, the homography grid
# dense only over the footprint. graphs/paper.yaml is the paper's configuration, for comparison.
# Every key is optional; `lz-pipeline --print-config` lists them all with their meaning.
source:
  type: sim               # the built-in simulated descent: no camera needed, the truth known
  realtime: true          # frames paced at sim.fps as a camera delivers them: deadlines and drops as in flight
sim:
  fps: 30                 # the rig's camera rate
  seed: 1                 # a fixed seed: the same texture, noise and biases every run, so runs compare frame by frame
  scene:
    type: flat                     # level textured ground, safe everywhere: the reference descent that should LAND
    slope_deg: 0                   # level: the descent judges texture and depth noise, not a slope
  rig:
    width: 1280                    # a ZED's HD720 mode, per eye
    height: 720                    # a ZED's HD720 mode, per eye
    focal_px: 700                  # a ZED's focal length at 1280x720: an 85 deg horizontal field of view
    baseline_m: 0.12               # the ZED's 12 cm baseline: f*B = 84 px m
  trajectory:
    start_alt_m: 6.0      # approach height: the 11 x 6 m view holds the 3 m grid; depth noise 36*0.25/84 = 0.11 m
    end_alt_m: 1.0        # touchdown: f*B/1.0 = 84 px, inside the 96 searched
    descent_mps: 0.5      # a gentle descent: 10 s from 6 m to 1 m, 1.7 cm a frame at 30 Hz
    sway_deg: 3.0         # a hovering multirotor's roll/pitch in light wind: exercises the gravity alignment
rectify:
  alpha: 0                # rectified images cropped to valid pixels: no black border for BM to match
  parallel_lr: false      # each remap's rows over both workers: a late worker takes a share, not an image
matcher:
  type: bm                # OpenCV block matching: the matcher 2 cores run fastest at 1280x720
  num_disparities: 160    # how close the sliding window can reach: f*B/160 = 0.53 m
  search_window_px: 96    # 96 searched from f*B/(2h): at 1 m [42, 138), 8 cm grass (99 px at a tilted corner) inside
  block_size: 15          # 15x15 px window: 13 cm of ground at 6 m, 2 cm at 1 m (f = 700 px), well inside a cell
  speckle_window: 400     # mismatched blobs up to 20x20 px go: at the top of a descent one reads as a 0.4 m step
  region: true            # the footprint region fine, the rest of the image at 1/2 (cells around it)
  region_max_box_px: 360  # full resolution until the 1/2 pass alone spans 180 px: an in-between scale reads the footprint rougher
  region_close_min_box_px: 180  # once the 1/2 pass alone spans that box (below 2.9 m here), it decides alone
imu:
  beta: 0.05              # 0.05 rad/s: a 20 deg attitude error gone in ~3.3 s, only ~0.03 deg chatter at 200 Hz
grid:
  cell_size_m: 0.5        # 0.5 m cells: the 1 m footprint is 2x2 whole cells around the grid centre
  cells_per_side: 6       # a 3 m square: the footprint plus 1 m of surroundings on each side
  pixel_stride: 2         # every 2nd pixel: a 0.5 m cell at 6 m is 58 px, still ~840 points (50 needed)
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
  pin_threads: true       # worker slot i on CPU i: the scheduler cannot queue both workers on one core
  decision_deadline_ms: 150  # 4.5 frame periods at 30 Hz: the drone sinks 7.5 cm at 0.5 m/s before a late frame ABORTs

# The built-in graph: what lz-pipeline runs with no --graph, and scripts/demo.sh. The simulated
# ZED-like rig (1280x720, f = 700 px, B = 0.12 m, mild distortion, 0.3 deg misalignment) at 30 Hz
# with a 200 Hz IMU, descending from 6 m to 1 m at 0.5 m/s over flat ground, on the fast path: the
# footprint matched at a fixed ground sampling, the rest of the image coarse, the homography grid
# dense only over the footprint. graphs/paper.yaml is the paper's configuration, for comparison.
# Every key is optional; `lz-pipeline --print-config` lists them all with their meaning.
source:
  type: sim
  realtime: true
sim:
  fps: 30                 # the rig's camera rate
  seed: 1
  scene:
    type: flat
    slope_deg: 0
  rig:
    width: 1280
    height: 720
    focal_px: 700
    baseline_m: 0.12
  trajectory:
    start_alt_m: 6.0
    end_alt_m: 1.0        # touchdown: f*B/1.0 = 84 px, inside the 96 searched
    descent_mps: 0.5
    sway_deg: 3.0
rectify:
  alpha: 0
  parallel_lr: false      # each remap's rows over both workers: a late worker takes a share, not an image
matcher:
  type: bm
  num_disparities: 96     # reaches f*B/96 = 0.88 m: 1 m ground (84 px) plus 3 deg of sway stays 2 steps inside
  block_size: 15
  speckle_window: 400     # mismatched blobs up to 20x20 px go: at the top of a descent one reads as a 0.4 m step
  region: true            # the footprint region fine, the rest of the image at 1/2 (cells around it)
  region_max_box_px: 180  # a wider footprint box is matched scaled: the top's ground sampling all the way down
  region_close_min_box_px: 180  # once the 1/2 pass alone spans that box (below 2.9 m here), it decides alone
imu:
  beta: 0.05
grid:
  cell_size_m: 0.5
  cells_per_side: 6
  pixel_stride: 2
footprint:
  size_m: 1.0
  max_slope_deg: 10
  max_roughness_m: 0.05
  disparity_noise_px: 0.25  # the matcher's sub-pixel noise: roughness over the limit by less than h^2*0.25/(f*B) is UNKNOWN until lower
mono:
  outside_step_px: 80     # the paper's 20 px grid over the footprint (it decides), every 80 px elsewhere
  region_max_points: 160  # the footprint's grid thinned to every k-th point past 160: its cost stops growing
runtime:
  threads: 2
  max_in_flight: 2        # the next frame's rectify and homography fill the cores while this one's match ends
  pin_threads: true       # worker slot i on CPU i: the scheduler cannot queue both workers on one core
  decision_deadline_ms: 150

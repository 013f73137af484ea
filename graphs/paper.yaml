# The paper's configuration (Garg, Yang and Scherer), for comparison with the built-in graph
# (graphs/sim-descent.yaml): full-image block matching with 96 disparities, the 20 px homography
# grid over the whole image, on the same simulated ZED-like rig (1280x720, f = 700 px, B = 0.12 m)
# descending from 6 m to 1 m at 0.5 m/s over flat ground. These are the keys' own defaults
# (`lz-pipeline --print-config`), spelled out. On 2 cores it cannot keep up with a 30 Hz camera.
source:
  type: sim
  realtime: true
sim:
  fps: 20                 # the simulator's default rate; on 2 cores this graph decides about half of its frames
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
    end_alt_m: 1.0
    descent_mps: 0.5
    sway_deg: 3.0
rectify:
  alpha: 0
matcher:
  type: bm
  num_disparities: 96     # 1 m altitude is 84 px of disparity at f = 700 px, B = 0.12 m
  block_size: 15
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
  disparity_noise_px: 0.25
runtime:
  threads: 2
  max_in_flight: 1   # one frame at a time: OpenCV parallelises inside each stage
  decision_deadline_ms: 150

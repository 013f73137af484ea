# The built-in simulated descent: a ZED-like rig (1280x720, f = 700 px, 0.12 m baseline, mild
# distortion, 0.3 deg misalignment) descending from 6 m to 1 m at 0.5 m/s over flat ground, with
# a 200 Hz IMU (noise + bias). This is what lz-pipeline runs with no --graph.
# Every key is optional; `lz-pipeline --print-config` lists them all with their meaning.
source:
  type: sim
  realtime: true
sim:
  fps: 20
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
runtime:
  threads: 2
  max_in_flight: 1   # on 2 cores 1 beats 2: 30 vs 25 fps, 39 vs 86 ms p50 (OpenCV parallelises inside stages)
  decision_deadline_ms: 150

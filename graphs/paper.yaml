# The paper's configuration (Garg, Yang and Scherer), for comparison with the built-in graph
# (graphs/sim-descent.yaml): full-image block matching with 96 disparities, the 20 px homography
# grid over the whole image, on the same simulated ZED-like rig (1280x720, f = 700 px, B = 0.12 m)
# descending from 6 m to 1 m at 0.5 m/s over flat ground. These are the keys' own defaults
# (`lz-pipeline --print-config`), spelled out. On 2 cores it cannot keep up with a 30 Hz camera.
source:
  type: sim               # the built-in graph's simulated descent: both graphs judge the same frames
  realtime: true          # paced at sim.fps like a camera: shows what 2 cores keep up with
sim:
  fps: 20                 # the simulator's default rate (every key here is its own default)
  seed: 1                 # the built-in graph's seed: the same texture and noise, so decisions compare frame by frame
  scene:
    type: flat                     # the built-in graph's level textured ground, safe everywhere
    slope_deg: 0                   # level, as the built-in graph
  rig:
    width: 1280                    # the built-in graph's ZED-like rig: HD720 per eye
    height: 720                    # the built-in graph's ZED-like rig: HD720 per eye
    focal_px: 700                  # a ZED's focal length at 1280x720 (85 deg field of view), as the built-in graph
    baseline_m: 0.12               # the ZED's 12 cm baseline: f*B = 84 px m, as the built-in graph
  trajectory:
    start_alt_m: 6.0               # the built-in graph's descent, so the two compare height by height
    end_alt_m: 1.0                 # touchdown: f*B/1.0 = 84 px, inside the paper's 96
    descent_mps: 0.5               # the built-in graph's 0.5 m/s: 10 s from 6 m to 1 m
    sway_deg: 3.0                  # the built-in graph's roll/pitch sway
rectify:
  alpha: 0                # the default: rectified images cropped to valid pixels
matcher:
  type: bm                # the paper's configuration: block matching over the whole image
  num_disparities: 96     # 1 m altitude is 84 px of disparity at f = 700 px, B = 0.12 m
  block_size: 15          # the paper's configuration: a 15x15 px window, 13 cm of ground at 6 m (f = 700 px)
imu:
  beta: 0.05              # the default Madgwick gain: a 20 deg error gone in ~3.3 s, ~0.03 deg chatter at 200 Hz
grid:
  cell_size_m: 0.5        # the paper's configuration: 0.5 m cells, the 1 m footprint 2x2 of them
  cells_per_side: 6       # the paper's configuration: a 3 m grid, 1 m of surroundings around the footprint
  pixel_stride: 2         # the paper's configuration: every 2nd pixel, ~840 points in a cell at 6 m
footprint:
  size_m: 1.0             # the paper's configuration: a 1 m square under the drone
  max_slope_deg: 10       # the paper's configuration: cells steeper than 10 deg are unsafe
  max_roughness_m: 0.05   # the paper's configuration: cells rougher than 5 cm are unsafe
  disparity_noise_px: 0.25  # the key's default: 0.25 px of matching noise is 0.11 m of depth noise at 6 m
runtime:
  threads: 2         # the companion computer's two cores, as every graph
  max_in_flight: 1   # one frame at a time: OpenCV parallelises inside each stage
  decision_deadline_ms: 150  # the default, as every graph: 3 frame periods at 20 Hz

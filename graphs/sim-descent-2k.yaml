# Benchmark graph at the ZED's 2K resolution, 2208x1242 (the paper's camera), simulated. The focal
# length is scaled from the 1280x720 rig (700 px) so both see the same field of view; with the 0.12 m
# baseline, 96 disparities reach down to f*B/96 = 1.51 m, so this descent ends at 1.7 m.
source:
  type: sim
sim:
  fps: 15                 # the ZED's 2K rate
  rig:
    width: 2208
    height: 1242
    focal_px: 1207.5      # 700 px * 2208 / 1280: the 1280x720 rig's field of view
  trajectory:
    start_alt_m: 6.0
    end_alt_m: 1.7        # the last height the 96-disparity range sees with margin at this focal length
matcher:
  num_disparities: 96
  region: true            # the footprint region at full resolution, the rest of the image at 1/2
mono:
  outside_step_px: 80     # the footprint region's grid every 20 px, the rest of the image every 80 px
  region_max_points: 160  # ... and at most 160 points in the region (every k-th row and column of its grid)
runtime:
  threads: 2
  max_in_flight: 2        # one frame's stereo chain is longer than the frame period: overlap two
  decision_deadline_ms: 150
  prefault_mb: 256        # the 2K frames' buffers are 3x the 720p ones: grow the heap by that much before the run

# Benchmark graph: the built-in graph's settings with 64 disparities, the reference point of the
# earlier lz-profile figures (perf/README.md). 64 disparities reach f*B/64 = 1.31 m, so this
# descent ends at 1.5 m; below 1.31 m the footprint is UNKNOWN, naming the range.
source:
  type: sim               # the simulated ZED-like 1280x720 rig (f = 700 px, B = 0.12 m), the benchmark's frames
sim:
  fps: 30                 # the rig's camera rate
  trajectory:
    start_alt_m: 6.0      # the built-in graph's top of descent: the same frames down to 1.5 m
    end_alt_m: 1.5        # the last height the 64-disparity range sees with margin
matcher:
  num_disparities: 64     # the search the earlier figures were measured with
  region: true            # the footprint region fine, the rest of the image at 1/2 (cells around it)
  region_close_min_box_px: 180  # once the 1/2 pass alone spans the top's box (below 2.9 m here), it decides alone
  region_max_box_px: 360  # full resolution until the 1/2 pass alone spans 180 px: an in-between scale reads the footprint rougher
rectify:
  parallel_lr: false      # each remap's rows over both workers: a late worker takes a share, not an image
mono:
  outside_step_px: 80     # the paper's 20 px grid over the footprint (it decides), every 80 px elsewhere
  region_max_points: 160  # the footprint's grid thinned to every k-th point past 160: its cost stops growing
runtime:
  threads: 2              # the companion computer's two cores
  max_in_flight: 2        # the next frame's rectify and homography fill the cores while this one's match ends
  pin_threads: true       # worker slot i on CPU i: the scheduler cannot queue both workers on one core
  decision_deadline_ms: 150  # 4.5 frame periods at 30 Hz: the drone sinks 7.5 cm at 0.5 m/s before a late frame ABORTs

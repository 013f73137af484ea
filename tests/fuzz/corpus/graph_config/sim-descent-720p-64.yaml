# Benchmark graph: 1280x720 with 64 disparities (the issue's reference point). 64 disparities reach
# down to f*B/64 = 1.31 m, so this descent ends at 1.5 m.
source:
  type: sim
sim:
  fps: 30
  trajectory:
    start_alt_m: 6.0
    end_alt_m: 1.5
matcher:
  num_disparities: 64
  region: true       # the footprint region at full resolution, the rest of the image at 1/2
mono:
  # The footprint region's grid every 20 px (the fused decision's figure), the rest of the image every
  # 80 px (16 x 9 points: the texture check and the error before a height is known). With 40 px the
  # homography node took 7.9-8.0 ms alone and 12.6 ms CPU live; with 80, 2.8-4.5 ms and 4.9-6.7 ms.
  outside_step_px: 80
runtime:
  threads: 2
  max_in_flight: 1   # on 2 cores 1 beats 2: 30 vs 25 fps, 39 vs 86 ms p50 (OpenCV parallelises inside stages)
  decision_deadline_ms: 150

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
  # Below 2.9 m the 1/2-resolution pass alone decides: the 1.5 m box (footprint plus margins) then spans
  # at least 180 coarse px, more than the full-resolution box at the 6 m top (175 px), and the depth
  # step is that of full resolution at twice the height. The match stops growing as the drone descends.
  region_close_min_box_px: 180
mono:
  # The footprint region's grid every 20 px (the fused decision's figure), the rest of the image every
  # 80 px (16 x 8 points: the texture check and the error before a height is known). With 40 px the
  # homography node took 7.9-8.0 ms alone and 12.6 ms CPU live; with 80, 2.8-4.5 ms and 4.9-6.7 ms.
  outside_step_px: 80
runtime:
  threads: 2
  # Up to three frames in the graph: the next frames' rectify and homography fill the cores while
  # this one's match finishes. 2 cores, 60 fps input (2x overload), three runs each: 57.2, 57.4 and
  # 57.4 decisions/s with 3; 58.6, 46.5 and 47.2 with 2; 55.4 with 1. At 30 fps the frames hardly
  # overlap: p50 19.1 ms with 3, 19.1 with 2, 19.5 with 1.
  max_in_flight: 3
  decision_deadline_ms: 150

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
  outside_step_px: 40  # the footprint region's grid every 20 px, the rest of the image every 40 px
runtime:
  threads: 2
  # Two frames in the graph: the next frame's rectify and homography fill the cores while this one's
  # match finishes. 2 cores, 60 fps input (2x overload): 58.6 vs 55.4 decisions/s; at 30 fps the
  # frames hardly overlap and the latency is the same (p50 19.1 vs 19.5 ms).
  max_in_flight: 2
  decision_deadline_ms: 150

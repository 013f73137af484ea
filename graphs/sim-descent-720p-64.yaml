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
  # Above 2.9 m, a box over 180 px (the top's, 175) is matched at the scale 2^(-k/8) that brings it
  # under: every frame's footprint is sampled as the top's, and the match costs the same all the way
  # down (alone 5.6-8.8 ms by altitude without the cap). lz-pipeline at 30 fps, with the row-striped
  # rectify below, 5 alternate rounds: e2e p99 median 16.6 ms against 18.7 (match live p90 9.0 / 10.2).
  region_max_box_px: 180
rectify:
  # Left then right, each remap's rows spread over the workers (OpenCV's own stripes) instead of one
  # thread per image: a worker that comes late takes a share instead of a whole image.
  parallel_lr: false
mono:
  # The footprint region's grid every 20 px (the fused decision's figure), the rest of the image every
  # 80 px (16 x 9 points: the texture check and the error before a height is known). With 40 px the
  # homography node took 7.9-8.0 ms alone and 12.6 ms CPU live; with 80, 2.8-4.5 ms and 4.9-6.7 ms.
  outside_step_px: 80
  # The footprint region's grid at most 160 points: 49 at the 6 m top, 162 at 2.9 m and 431 at the
  # 1.5 m bottom with the 20 px grid; from 2.9 m down every second row and column (40-108 points).
  # The homography node's live p90 went from 8.8-9.7 ms to 5.2-5.8 (p99 11.4 -> 8.6-9.6).
  region_max_points: 160
runtime:
  threads: 2
  # Up to two frames in the graph: the next frame's rectify and homography fill the cores while this
  # one's match finishes. 2 cores, 150 fps input (over the bound), mono.outside_step_px 80: 68-83
  # decisions/s with 2, 3 or 4, but the decisions are 27-31 ms old at p50 with 2, 39-48 with 3 and 51
  # with 4. At 30 fps the frames hardly overlap and the setting does not matter.
  max_in_flight: 2
  # Slot i on CPU i: unpinned, on the 2-vCPU VM measured, the kernel queued both workers on one vCPU
  # (or woke the idle one late) in a quarter to half of the frames. 30 fps p99 18.7-19.4 ms pinned,
  # 20.6-20.9 unpinned (perf/README.md).
  pin_threads: true
  decision_deadline_ms: 150

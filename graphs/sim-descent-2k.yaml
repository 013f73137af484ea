# Benchmark graph at the ZED's 2K resolution, 2208x1242 (the paper's camera), simulated, with the
# built-in graph's choices scaled by this rig's f and B. The focal length is scaled from the
# 1280x720 rig (700 px) so both see the same field of view.
source:
  type: sim               # the simulated rig at 2K, no camera needed, the truth known
sim:
  fps: 15                 # the ZED's 2K rate
  rig:
    width: 2208           # the ZED's 2K mode, per eye (the paper's camera)
    height: 1242          # the ZED's 2K mode, per eye
    focal_px: 1207.5      # 700 px * 2208 / 1280: the 1280x720 rig's field of view
  trajectory:
    start_alt_m: 6.0      # the built-in graph's top of descent: the same heights at both resolutions
    end_alt_m: 1.0        # touchdown: f*B/1.0 = 145 px, inside the 160 searched
rectify:
  parallel_lr: false      # each remap's rows over both workers: a late worker takes a share, not an image
matcher:
  num_disparities: 288    # how close the sliding window can reach: f*B/288 = 0.5 m (f = 1207.5 px, B = 0.12 m)
  search_window_px: 176   # searched from f*B/(2h): at 1 m [72, 248) holds the 145 px ground, grass and sway
  speckle_window: 400     # mismatched blobs up to 20x20 px go: at the top of a descent one reads as a 0.4 m step
  region: true            # the footprint region fine, the rest of the image coarse (cells around it)
  region_max_box_px: 360  # full resolution until the 1/2 pass alone spans 180 px: an in-between scale reads the footprint rougher
  region_close_min_box_px: 180  # once the 1/2 pass alone spans that box (below 5.0 m here), it decides alone
mono:
  outside_step_px: 80     # the paper's 20 px grid over the footprint (it decides), every 80 px elsewhere
  region_max_points: 160  # the footprint's grid thinned to every k-th point past 160: its cost stops growing
runtime:
  threads: 2              # the companion computer's two cores
  max_in_flight: 2        # the next frame's rectify and homography fill the cores while this one's match ends
  pin_threads: true       # worker slot i on CPU i: the scheduler cannot queue both workers on one core
  decision_deadline_ms: 150  # 2.25 frame periods at 15 Hz: the drone sinks 7.5 cm at 0.5 m/s before a late frame ABORTs
  prefault_mb: 256        # the 2K frames' buffers are 3x the 720p ones: grow the heap by that much before the run

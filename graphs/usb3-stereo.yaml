# Two USB3 Vision cameras (each on its own USB3 port or hub), Mono8, hardware-triggered from one
# line. Aravis needs access to the USB device nodes: see docs/cameras.md for the udev rule.
# Adapt to your rig (docs/cameras.md): ids from `lz-pipeline --list-cameras`, trigger line, calibration.
source:
  type: aravis
  camera:
    left_id: FLIR-Blackfly S BFS-U3-13Y3M-21234567    # as Aravis lists it (or the serial)
    right_id: FLIR-Blackfly S BFS-U3-13Y3M-21234568
    width: 1280
    height: 1024
    pixel_format: Mono8
    trigger: hardware
    trigger_source: Line0
    exposure_us: 2000
    gain: 0
    buffers: 8
    pairing: frame_id              # USB3 Vision block ids are 64-bit: no wrap
    pair_tolerance_ms: 5
    timeout_ms: 150
    reconnect_ms: 300              # USB re-enumeration after a replug takes a moment
calibration:
  path: calib/usb3-stereo.yaml     # TEMPLATE values: replace with your rig's calibration
rectify:
  alpha: 0
  parallel_lr: false      # each remap's rows over both workers: a late worker takes a share, not an image
matcher:
  type: bm
  num_disparities: 128    # reaches f*B/128 = 0.94 m (f = 800 px, B = 0.15 m): touchdown at 1 m is 120 px
  block_size: 15
  speckle_window: 400     # mismatched blobs up to 20x20 px go: at the top of a descent one reads as a 0.4 m step
  region: true            # the footprint region fine, the rest of the image coarse (cells around it)
  region_max_box_px: 180  # a wider footprint box is matched scaled: the top's ground sampling all the way down
  region_close_min_box_px: 180  # once the coarse pass alone spans that box, it decides alone
grid:
  cell_size_m: 0.5
  cells_per_side: 6
  pixel_stride: 2
footprint:
  size_m: 1.0
  max_slope_deg: 10
  max_roughness_m: 0.05
  disparity_noise_px: 0.25  # the matcher's sub-pixel noise: roughness over the limit by less than h^2*0.25/(f*B) is UNKNOWN until lower
mono:
  outside_step_px: 80     # the paper's 20 px grid over the footprint (it decides), every 80 px elsewhere
  region_max_points: 160  # the footprint's grid thinned to every k-th point past 160: its cost stops growing
runtime:
  threads: 2
  max_in_flight: 2        # the next frame's rectify and homography fill the cores while this one's match ends
  decision_deadline_ms: 150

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
matcher:
  type: bm
  num_disparities: 96
  block_size: 15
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
  max_in_flight: 1
  decision_deadline_ms: 150

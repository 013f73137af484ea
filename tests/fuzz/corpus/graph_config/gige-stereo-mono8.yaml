# Two GigE Vision cameras, Mono8, started together by a hardware trigger line (the flight
# controller's or a trigger generator's pulse wired to both cameras' Line0 input).
# Adapt to your rig (docs/cameras.md): the ids from `lz-pipeline --list-cameras`, the trigger line,
# and calibration.path from `lz-calibrate` at this very region and binning.
source:
  type: aravis
  camera:
    left_id: Basler-acA1440-220um-40123456    # vendor-model-serial as Aravis lists it (or the serial, or an IP)
    right_id: Basler-acA1440-220um-40123457
    width: 1440
    height: 1080
    offset_x: 0
    offset_y: 0
    pixel_format: Mono8
    trigger: hardware
    trigger_source: Line1          # the opto-isolated input on Basler ace; FLIR Blackfly S: Line0
    frame_rate: 0                  # set by the trigger pulses (30 Hz)
    exposure_us: 2000              # short: the drone moves and vibrates
    gain: 0
    packet_size: 8192              # jumbo frames on the link (MTU 9000); 1500-byte links: 1444
    buffers: 8
    pairing: frame_id              # both cameras count the same pulses; offset learned from arrival times
    pair_tolerance_ms: 5
    timeout_ms: 150                # 4.5 missed pulses at 30 Hz = camera lost: ABORT camera, reconnect
    reconnect_ms: 200
calibration:
  path: calib/gige-stereo-mono8.yaml   # TEMPLATE values: replace with your rig's calibration
rectify:
  alpha: 0
matcher:
  type: bm
  num_disparities: 128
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

# Two Aravis fake GigE Vision cameras (arv-fake-gv-camera-0.8) on loopback: what the camera tests
# run. Two fake cameras need two addresses, so they live in a private network namespace:
#   unshare -n sh -c 'ip link set lo up; ip addr add 127.0.0.2/8 dev lo;
#     arv-fake-gv-camera-0.8 -i 127.0.0.1 -s LZLEFT & arv-fake-gv-camera-0.8 -i 127.0.0.2 -s LZRIGHT &
#     sleep 1; build-cam/src/apps/lz-pipeline --graph graphs/fake-gige.yaml --frames 100'
# The fake cameras draw a moving test pattern, not a scene: decisions are UNKNOWN or ABORT, never
# LAND; this file exercises the capture path (GVSP, pairing, buffer counters, camera loss).
source:
  type: aravis            # the GigE Vision capture path (Aravis), which the fake cameras exercise
  camera:
    left_id: Aravis-Fake-LZLEFT     # Aravis-<vendor>-<serial>; lz-pipeline --list-cameras shows them
    right_id: Aravis-Fake-LZRIGHT   # the second fake camera, started with serial LZRIGHT on 127.0.0.2
    width: 640                      # calib/fake-gige.yaml's image size (the fake camera's default is 512)
    height: 480                     # calib/fake-gige.yaml's image size: two such streams are light on loopback
    pixel_format: Mono8             # 8-bit grey: what the matcher takes, no conversion
    frame_rate: 30                  # the 30 Hz camera rate the pipeline is sized for
    trigger: free_running           # the fake cameras both start frames on the same 1/30 s grid
    pairing: timestamp              # fake cameras share the host clock
    pair_tolerance_ms: 8            # a quarter of the frame period
    buffers: 8                      # 8 stream buffers per camera (0.27 s at 30 Hz): Aravis never waits for a free one
    timeout_ms: 100                 # 3 frames without a pair = camera fault: ABORT camera
    reconnect_after_ms: 300         # a camera silent this long is closed and reopened
    reconnect_ms: 100               # a killed fake camera comes back within a few frames: retry 10 times a second
calibration:
  path: calib/fake-gige.yaml  # an ideal 640x480 rig (f = 500 px, B = 0.12 m): the test pattern has no geometry
matcher:
  type: bm                # OpenCV block matching, as the other live graphs
  num_disparities: 64     # reaches f*B/64 = 0.94 m (f = 500 px, B = 0.12 m): the smallest range that sees 1 m (60 px)
  block_size: 15          # the other graphs' 15x15 px window: the capture path is under test, not the matcher
runtime:
  threads: 2              # the companion computer's two cores
  max_in_flight: 1        # one frame at a time: OpenCV already spreads each stage over both cores
  decision_deadline_ms: 150  # 4.5 frame periods at 30 Hz, longer than the 100 ms camera timeout

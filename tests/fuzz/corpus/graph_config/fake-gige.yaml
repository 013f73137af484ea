# Two Aravis fake GigE Vision cameras (arv-fake-gv-camera-0.8) on loopback: what the camera tests
# run. Two fake cameras need two addresses, so they live in a private network namespace:
#   unshare -n sh -c 'ip link set lo up; ip addr add 127.0.0.2/8 dev lo;
#     arv-fake-gv-camera-0.8 -i 127.0.0.1 -s LZLEFT & arv-fake-gv-camera-0.8 -i 127.0.0.2 -s LZRIGHT &
#     sleep 1; build-cam/src/apps/lz-pipeline --graph graphs/fake-gige.yaml --frames 100'
# The fake cameras draw a moving test pattern, not a scene: decisions are UNKNOWN or ABORT, never
# LAND; this file exercises the capture path (GVSP, pairing, buffer counters, camera loss).
source:
  type: aravis
  camera:
    left_id: Aravis-Fake-LZLEFT     # Aravis-<vendor>-<serial>; lz-pipeline --list-cameras shows them
    right_id: Aravis-Fake-LZRIGHT
    width: 640
    height: 480
    pixel_format: Mono8
    frame_rate: 30
    trigger: free_running           # the fake cameras both start frames on the same 1/30 s grid
    pairing: timestamp              # fake cameras share the host clock
    pair_tolerance_ms: 8            # a quarter of the frame period
    buffers: 8
    timeout_ms: 100                 # 3 frames without a pair = camera fault: ABORT camera
    reconnect_after_ms: 300         # a camera silent this long is closed and reopened
    reconnect_ms: 100
calibration:
  path: calib/fake-gige.yaml
matcher:
  type: bm
  num_disparities: 64
  block_size: 15
runtime:
  threads: 2
  max_in_flight: 1
  decision_deadline_ms: 150

# Replays an EuRoC/ASL folder (for example lz-sim's output) at its recorded rate.
#   lz-sim --out out/sim-euroc
#   lz-pipeline --graph graphs/euroc-replay.yaml
# The calibration comes from the folder's stereo_calibration.yaml unless calibration.path is set.
source:
  type: euroc
  path: ../out/sim-euroc   # relative to this file
  realtime: true           # false = as fast as possible (no drops: waits for room)
calibration:
  path: ""
matcher:
  type: bm
  num_disparities: 96
  block_size: 15
runtime:
  threads: 2
  max_in_flight: 1   # on 2 cores 1 beats 2: 30 vs 25 fps, 39 vs 86 ms p50 (OpenCV parallelises inside stages)
  decision_deadline_ms: 150

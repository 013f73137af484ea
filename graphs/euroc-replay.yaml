# Replays an EuRoC/ASL folder (for example lz-sim's output) at its recorded rate.
#   lz-sim --out out/sim-euroc
#   lz-pipeline --graph graphs/euroc-replay.yaml
# The calibration comes from the folder's stereo_calibration.yaml unless calibration.path is set.
source:
  type: euroc              # replays a recorded EuRoC/ASL folder (lz-sim's or a flight's) through the live graph
  path: ../out/sim-euroc   # relative to this file
  realtime: true           # false = as fast as possible (no drops: waits for room)
calibration:
  path: ""                # the folder's own stereo_calibration.yaml: lz-sim writes its rig's exact one
matcher:
  type: bm                # OpenCV block matching: the matcher 2 cores run fastest
  num_disparities: 160    # how close the sliding window can reach on lz-sim's rig: f*B/160 = 0.53 m (f = 700 px, B = 0.12 m)
  search_window_px: 96    # searched from f*B/(2h): at 1 m [42, 138) holds the 84 px ground, grass and sway
  block_size: 15          # 15x15 px window: 13 cm of ground at 6 m, 2 cm at 1 m (f = 700 px), well inside a 0.5 m cell
runtime:
  threads: 2         # the companion computer's two cores
  max_in_flight: 1   # one frame at a time: OpenCV already spreads each stage over both cores
  decision_deadline_ms: 150  # 4.5 frame periods at 30 Hz: the drone sinks 7.5 cm at 0.5 m/s before a late frame ABORTs

# A ZED-like UVC stereo camera in HD720 mode: one 2560x720 image per frame, the left eye in the
# left half. cv::VideoCapture opens it (V4L2); the halves must match calibration.path's image size.
# The same graph replays a side-by-side video file:  --set source.uvc.device='""' --set source.path=clip.avi
# The camera has no IMU of its own here: without imu samples the stereo cue answers UNKNOWN
# ("imu: no attitude") until an IMU source is wired in.
source:
  type: side_by_side
  uvc:
    device: "0"          # /dev/video0 (or a path: /dev/v4l/by-id/usb-...-video-index0)
    width: 2560          # both halves
    height: 720
    fps: 30
    reconnect_ms: 500    # a failed read is a camera fault (ABORT camera); reopen this often
calibration:
  path: calib/zed-720p.yaml   # the factory SN<serial>.conf [LEFT_CAM_HD]/[RIGHT_CAM_HD], or lz-calibrate
rectify:
  alpha: 0
matcher:
  type: bm
  num_disparities: 96    # 1 m altitude is 84 px of disparity at f = 700 px, B = 0.12 m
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

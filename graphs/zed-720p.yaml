# A ZED-like UVC stereo camera in HD720 mode: one 2560x720 image per frame, the left eye in the
# left half. cv::VideoCapture opens it (V4L2); the halves must match calibration.path's image size.
# The same graph replays a side-by-side video file:  --set source.uvc.device='""' --set source.path=clip.avi
# The camera has no IMU of its own here: without imu samples the stereo cue answers UNKNOWN
# ("imu: no attitude") until an IMU source is wired in.
source:
  type: side_by_side      # the ZED is one UVC device: both eyes side by side in one image
  uvc:
    device: "0"          # /dev/video0 (or a path: /dev/v4l/by-id/usb-...-video-index0)
    width: 2560          # both halves
    height: 720          # HD720: 1280x720 per eye, calib/zed-720p.yaml's size
    fps: 30              # HD720 at 30 Hz: the rate the graph is sized for on 2 cores
    reconnect_ms: 500    # a failed read is a camera fault (ABORT camera); reopen this often
calibration:
  path: calib/zed-720p.yaml   # the factory SN<serial>.conf [LEFT_CAM_HD]/[RIGHT_CAM_HD], or lz-calibrate
rectify:
  alpha: 0                # rectified images cropped to valid pixels: no black border for BM to match
  parallel_lr: false      # each remap's rows over both workers: a late worker takes a share, not an image
matcher:
  type: bm                # OpenCV block matching: the matcher 2 cores run fastest at 1280x720
  num_disparities: 160    # how close the sliding window can reach: f*B/160 = 0.53 m (f = 700 px, B = 0.12 m)
  search_window_px: 96    # searched from f*B/(2h): at 1 m [42, 138) holds the 84 px ground, grass and sway
  block_size: 15          # 15x15 px window: 13 cm of ground at 6 m, 2 cm at 1 m (f = 700 px), well inside a cell
  speckle_window: 400     # mismatched blobs up to 20x20 px go: at the top of a descent one reads as a 0.4 m step
  region: true            # the footprint region fine, the rest of the image coarse (cells around it)
  region_max_box_px: 360  # full resolution until the 1/2 pass alone spans 180 px: an in-between scale reads the footprint rougher
  region_close_min_box_px: 180  # once the coarse pass alone spans that box, it decides alone
grid:
  cell_size_m: 0.5        # 0.5 m cells: the 1 m footprint is 2x2 whole cells around the grid centre
  cells_per_side: 6       # a 3 m square: the footprint plus 1 m of surroundings on each side
  pixel_stride: 2         # every 2nd pixel: a 0.5 m cell at 6 m is 58 px, still ~840 points (50 needed)
footprint:
  size_m: 1.0               # the square under the drone that must be safe to touch down on
  max_slope_deg: 10         # steeper ground risks the drone sliding or tipping over at touchdown
  max_roughness_m: 0.05     # bumps over 5 cm in a cell can catch a leg and tip the drone
  disparity_noise_px: 0.25  # the matcher's sub-pixel noise: roughness over the limit by less than h^2*0.25/(f*B) is UNKNOWN until lower
mono:
  outside_step_px: 80     # the paper's 20 px grid over the footprint (it decides), every 80 px elsewhere
  region_max_points: 160  # the footprint's grid thinned to every k-th point past 160: its cost stops growing
runtime:
  threads: 2              # the companion computer's two cores
  max_in_flight: 2        # the next frame's rectify and homography fill the cores while this one's match ends
  decision_deadline_ms: 150  # 4.5 frame periods at 30 Hz: a decision never acts on ground older than that

#pragma once
// A side-by-side stereo camera through cv::VideoCapture (source.type: side_by_side): UVC stereo
// cameras such as the ZED deliver one image with the left view in the left half and the right view
// in the right half. Also reads a side-by-side video file (the simulator's, for tests and replay).
//  - Device (source.uvc.device: an index "0" or a path "/dev/video0"): live; the requested capture
//    mode is source.uvc.width (both halves) x height at fps. A read failure is a Kind::Fault event
//    and the device is reopened every reconnect_ms until frames come back.
//  - File (source.path): not live; t_sensor_ns from the file's frame times, paced by the runner.
#include <atomic>
#include <opencv2/videoio.hpp>
#include <string>

#include "lz/capture/source.hpp"

namespace lz::capture {

struct SideBySideSettings {
  std::string device;        ///< "" = read source.path (a video file)
  std::string path;          ///< video file
  int width = 0;             ///< full side-by-side width to request (0 = the device's default)
  int height = 0;
  double fps = 0;
  double reconnect_ms = 500;
};

class SideBySideSource : public Source {
 public:
  /// Throws lz::InputError (file = the graph file) when the device or file cannot be opened, or the
  /// halves do not match the calibration's image size.
  SideBySideSource(const SideBySideSettings& s, StereoCalibration calib, const std::string& file, size_t max_frames = 0);
  bool next(SourceEvent& ev) override;
  const StereoCalibration& calibration() const override { return calib_; }
  size_t frameCount() const override { return n_frames_; }
  std::string describe() const override;
  bool live() const override { return !s_.device.empty(); }
  void requestStop() override { stop_ = true; }

  /// Splits a side-by-side image into grey left and right halves.
  static void split(const cv::Mat& sbs, cv::Mat& left, cv::Mat& right);

 private:
  bool openCapture();
  SideBySideSettings s_;
  StereoCalibration calib_;
  std::string file_;
  size_t max_frames_ = 0, n_frames_ = 0, delivered_ = 0;
  cv::VideoCapture cap_;
  double file_fps_ = 0;
  bool fault_ = false;
  std::atomic<bool> stop_{false};
};

}  // namespace lz::capture

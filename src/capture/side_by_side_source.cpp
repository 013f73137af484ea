#include "lz/capture/side_by_side_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "lz/core/error.hpp"
#include "lz/core/time.hpp"

namespace lz::capture {
namespace {

bool allDigits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

}  // namespace

SideBySideSource::SideBySideSource(const SideBySideSettings& s, StereoCalibration calib, const std::string& file,
                                   size_t max_frames)
    : s_(s), calib_(std::move(calib)), file_(file), max_frames_(max_frames) {
  const std::string key = s.device.empty() ? "source.path" : "source.uvc.device";
  if (s.device.empty() && s.path.empty()) throw InputError(file, "source.path", "expected a side-by-side video file or source.uvc.device");
  if (!openCapture()) {
    throw InputError(file, key, fmt::format("cannot open '{}' with cv::VideoCapture", s.device.empty() ? s.path : s.device));
  }
  const int w = static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_WIDTH));
  const int h = static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_HEIGHT));
  if (w != 2 * calib_.image_size.width || h != calib_.image_size.height) {
    throw InputError(file, "calibration.path",
                     fmt::format("'{}' delivers {}x{} side by side (halves {}x{}), the calibration is for {}x{}",
                                 s.device.empty() ? s.path : s.device, w, h, w / 2, h, calib_.image_size.width,
                                 calib_.image_size.height));
  }
  if (s.device.empty()) {
    file_fps_ = cap_.get(cv::CAP_PROP_FPS);
    const auto n = static_cast<long>(cap_.get(cv::CAP_PROP_FRAME_COUNT));
    n_frames_ = n > 0 ? static_cast<size_t>(n) : 0;
    if (max_frames_ > 0 && (n_frames_ == 0 || max_frames_ < n_frames_)) n_frames_ = max_frames_;
  } else {
    n_frames_ = max_frames_;
  }
}

bool SideBySideSource::openCapture() {
  cap_.release();
  if (s_.device.empty()) return cap_.open(s_.path);
  const bool ok = allDigits(s_.device) ? cap_.open(std::stoi(s_.device)) : cap_.open(s_.device);
  if (!ok) return false;
  if (s_.width > 0) cap_.set(cv::CAP_PROP_FRAME_WIDTH, s_.width);
  if (s_.height > 0) cap_.set(cv::CAP_PROP_FRAME_HEIGHT, s_.height);
  if (s_.fps > 0) cap_.set(cv::CAP_PROP_FPS, s_.fps);
  cap_.set(cv::CAP_PROP_BUFFERSIZE, 1);  // latest frame, not a queue (where the backend honours it)
  return true;
}

void SideBySideSource::split(const cv::Mat& sbs, cv::Mat& left, cv::Mat& right) {
  cv::Mat grey;
  if (sbs.channels() == 3) {
    cv::cvtColor(sbs, grey, cv::COLOR_BGR2GRAY);
  } else if (sbs.channels() == 4) {
    cv::cvtColor(sbs, grey, cv::COLOR_BGRA2GRAY);
  } else {
    grey = sbs;
  }
  const int half = grey.cols / 2;
  left = grey(cv::Rect(0, 0, half, grey.rows)).clone();
  right = grey(cv::Rect(half, 0, half, grey.rows)).clone();
}

bool SideBySideSource::next(SourceEvent& ev) {
  while (!stop_) {
    if (max_frames_ > 0 && delivered_ >= max_frames_) return false;
    cv::Mat frame;
    const bool ok = cap_.isOpened() && cap_.read(frame) && !frame.empty();
    if (!ok) {
      if (s_.device.empty()) return false;  // end of the file
      if (!fault_) {
        fault_ = true;
        ev = SourceEvent{};
        ev.kind = SourceEvent::Kind::Fault;
        ev.t_sensor_ns = steadyNowNs();
        ev.error = fmt::format("side-by-side camera '{}' delivers no frames; reopening", s_.device);
        return true;
      }
      std::this_thread::sleep_for(std::chrono::nanoseconds(msToNs(s_.reconnect_ms)));
      openCapture();
      continue;
    }
    const int64_t now = steadyNowNs();
    ev = SourceEvent{};
    if (frame.cols != 2 * calib_.image_size.width || frame.rows != calib_.image_size.height) {
      ev.kind = SourceEvent::Kind::BadFrame;
      ev.t_sensor_ns = now;
      ev.error = fmt::format("{}: frame {} is {}x{}, expected {}x{}", s_.device.empty() ? s_.path : s_.device, delivered_,
                             frame.cols, frame.rows, 2 * calib_.image_size.width, calib_.image_size.height);
      ++delivered_;
      return true;
    }
    cv::Mat l, r;
    split(frame, l, r);
    ev.kind = SourceEvent::Kind::Frame;
    ev.left = std::make_shared<const cv::Mat>(std::move(l));
    ev.right = std::make_shared<const cv::Mat>(std::move(r));
    if (s_.device.empty()) {
      const double fps = file_fps_ > 0 ? file_fps_ : 30.0;
      ev.t_sensor_ns = static_cast<int64_t>(static_cast<double>(delivered_) * 1e9 / fps);
    } else {
      ev.t_sensor_ns = now;
      ev.t_capture_ns = now;
    }
    ev.frame_id = delivered_;
    fault_ = false;
    ++delivered_;
    return true;
  }
  return false;
}

std::string SideBySideSource::describe() const {
  return fmt::format("side_by_side {} {}x{} halves{}", s_.device.empty() ? s_.path : s_.device, calib_.image_size.width,
                     calib_.image_size.height, n_frames_ ? fmt::format(", {} frames", n_frames_) : std::string());
}

}  // namespace lz::capture

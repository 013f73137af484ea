#include "lz/capture/euroc_source.hpp"

#include <fmt/format.h>

#include "lz/core/error.hpp"
#include "lz/io/kalibr.hpp"

namespace lz::capture {

EurocSource::EurocSource(const std::string& root, const std::string& calibration_path, size_t max_frames)
    : reader_(root) {
  std::string cal = calibration_path.empty() ? reader_.calibrationPath() : calibration_path;
  if (cal.empty()) {
    throw InputError(root, "stereo_calibration.yaml",
                     "expected a calibration in the dataset folder or calibration.path in the graph file");
  }
  calib_ = io::readAnyStereoCalibration(cal);
  n_frames_ = reader_.frames().size();
  if (max_frames > 0 && max_frames < n_frames_) n_frames_ = max_frames;
}

bool EurocSource::next(SourceEvent& ev) {
  const auto& imu = reader_.imu();
  if (next_frame_ >= n_frames_) return false;
  const auto& entry = reader_.frames()[next_frame_];
  ev = SourceEvent{};
  if (next_imu_ < imu.size() && imu[next_imu_].t_ns <= entry.t_ns) {
    ev.kind = SourceEvent::Kind::Imu;
    ev.imu = imu[next_imu_++];
    ev.t_sensor_ns = ev.imu.t_ns;
    return true;
  }
  ++next_frame_;
  ev.t_sensor_ns = entry.t_ns;
  cv::Mat left, right;
  std::string err;
  if (!reader_.loadFrame(next_frame_ - 1, left, right, err)) {
    ev.kind = SourceEvent::Kind::BadFrame;
    ev.error = err;
    return true;
  }
  if (left.size() != calib_.image_size) {
    ev.kind = SourceEvent::Kind::BadFrame;
    ev.error = fmt::format("{}: size {}x{}, expected {}x{} from the calibration", entry.left_path, left.cols,
                           left.rows, calib_.image_size.width, calib_.image_size.height);
    return true;
  }
  ev.kind = SourceEvent::Kind::Frame;
  ev.left = std::make_shared<const cv::Mat>(std::move(left));
  ev.right = std::make_shared<const cv::Mat>(std::move(right));
  if (auto t = reader_.truth(entry.t_ns)) ev.truth = *t;
  return true;
}

std::string EurocSource::describe() const {
  return fmt::format("euroc {} ({} frames, {} IMU samples, {}x{})", reader_.root(), n_frames_,
                     reader_.imu().size(), calib_.image_size.width, calib_.image_size.height);
}

}  // namespace lz::capture

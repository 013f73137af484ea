#pragma once
// Replays an EuRoC/ASL folder (lz-sim's output or a recording). Images are decoded as they are
// reached; a frame that fails to decode becomes a BadFrame event (counted and skipped by the runner).
#include "lz/capture/source.hpp"
#include "lz/io/euroc.hpp"

namespace lz::capture {

class EurocSource : public Source {
 public:
  /// calibration_path "" = the folder's stereo_calibration.yaml. Throws lz::InputError.
  EurocSource(const std::string& root, const std::string& calibration_path, size_t max_frames = 0);
  bool next(SourceEvent& ev) override;
  const StereoCalibration& calibration() const override { return calib_; }
  size_t frameCount() const override { return n_frames_; }
  std::string describe() const override;

 private:
  io::EurocReader reader_;
  StereoCalibration calib_;
  size_t n_frames_ = 0;
  size_t next_frame_ = 0, next_imu_ = 0;
};

}  // namespace lz::capture

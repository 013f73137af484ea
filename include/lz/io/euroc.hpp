#pragma once
// EuRoC/ASL dataset folders:
//   <root>/mav0/cam0/data/<t_ns>.png, cam0/data.csv, cam0/sensor.yaml (same for cam1)
//   <root>/mav0/imu0/data.csv, imu0/sensor.yaml
//   <root>/mav0/state_groundtruth_estimate0/data.csv   (pose, EuRoC layout)
//   <root>/mav0/lz_truth.csv      (per frame: t_ns, altitude_m, footprint_safe, max_slope_deg,
//                                  max_roughness_m, textured, nonrigid; files without the
//                                  7th column read with nonrigid = -1)
//   <root>/stereo_calibration.yaml (lz::io::writeStereoCalibration)
// IMU values are written with round-trip precision so replay reproduces the simulator exactly.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "lz/core/stereo_calibration.hpp"
#include "lz/core/types.hpp"

namespace lz::io {

class EurocWriter {
 public:
  /// Creates the folder tree (throws lz::InputError on failure) and writes calibration + sensor.yaml.
  EurocWriter(const std::string& root, const StereoCalibration& calib, double cam_rate_hz,
              double imu_rate_hz);
  void writeFrame(int64_t t_ns, const cv::Mat& left, const cv::Mat& right, const FrameTruth& truth);
  void writeImu(const std::vector<ImuSample>& samples);
  /// Body (= cam0) pose at t_ns, world frame; q is q_world_body.
  void writePose(int64_t t_ns, const Eigen::Vector3d& p_world, const Eigen::Quaterniond& q);
  /// Flushes and closes the CSV files (also done by the destructor).
  void close();
  ~EurocWriter();
  EurocWriter(EurocWriter&&) noexcept;
  EurocWriter& operator=(EurocWriter&&) noexcept;
  EurocWriter(const EurocWriter&) = delete;
  EurocWriter& operator=(const EurocWriter&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct EurocFrameEntry {
  int64_t t_ns = 0;
  std::string left_path, right_path;
};

class EurocReader {
 public:
  /// Reads the CSV indices (not the images). Throws lz::InputError naming file, line and field.
  explicit EurocReader(const std::string& root);
  const std::vector<EurocFrameEntry>& frames() const { return frames_; }
  const std::vector<ImuSample>& imu() const { return imu_; }
  /// Truth by frame time, empty if the dataset has no lz_truth.csv.
  std::optional<FrameTruth> truth(int64_t t_ns) const;
  /// Path of the calibration file in the folder ("" if none).
  std::string calibrationPath() const;
  /// Decodes frame i into CV_8UC1 images. False (and err set, naming the file) if either image is
  /// missing, truncated or not 8-bit grey-convertible, or the sizes differ.
  bool loadFrame(size_t i, cv::Mat& left, cv::Mat& right, std::string& err) const;
  const std::string& root() const { return root_; }

 private:
  std::string root_;
  std::vector<EurocFrameEntry> frames_;
  std::vector<ImuSample> imu_;
  std::map<int64_t, FrameTruth> truth_;
};

}  // namespace lz::io

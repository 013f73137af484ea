#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "lz/core/error.hpp"
#include "lz/io/calibration_io.hpp"
#include "lz/io/euroc.hpp"
#include "lz/core/file_io.hpp"
#include "lz/io/image_file.hpp"

namespace lz::io {
namespace {

namespace fs = std::filesystem;

/// Shortest representation that parses back to the same double ("nan" for any NaN).
std::string num(double v) { return std::isnan(v) ? std::string("nan") : fmt::format("{}", v); }

void makeDir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError(dir.string(), "directory", "could not be created" + (ec ? " (" + ec.message() + ")" : std::string()));
}

void openCsv(lz::OutFile& out, const fs::path& path, const char* header) {
  out.open(path, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError(path.string(), "file", "could not be created for writing");
  out << header << '\n';
}

void writeTextFile(const fs::path& path, const std::string& text) {
  lz::OutFile out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError(path.string(), "file", "could not be created for writing");
  out << text;
  out.close();
  if (!out) throw InputError(path.string(), "file", "write failed (disk full or I/O error)");
}

/// 4x4 row-major T_BS block in EuRoC sensor.yaml layout.
std::string tbsYaml(const cv::Matx44d& T) {
  std::string s = "T_BS:\n  cols: 4\n  rows: 4\n  data: [";
  for (int r = 0; r < 4; ++r) {
    if (r > 0) s += "\n         ";
    for (int c = 0; c < 4; ++c) s += num(T(r, c)) + (r == 3 && c == 3 ? "]" : ", ");
  }
  return s + "\n";
}

std::string cameraSensorYaml(int cam, const cv::Matx44d& T_BS, double rate_hz, const cv::Size& size,
                             const cv::Matx33d& K, const cv::Mat& D) {
  double d[4] = {0, 0, 0, 0};
  for (int i = 0; i < 4 && i < static_cast<int>(D.total()); ++i) d[i] = D.at<double>(i);
  std::string s;
  s += "# General sensor definitions.\n";
  s += "sensor_type: camera\n";
  s += fmt::format("comment: lz stereo cam{} ({}); full calibration in ../../stereo_calibration.yaml\n", cam,
                   cam == 0 ? "left, body frame" : "right");
  s += "\n# Sensor extrinsics wrt. the body-frame (body = cam0): X_B = T_BS X_S.\n";
  s += tbsYaml(T_BS);
  s += "\n# Camera specific definitions.\n";
  s += fmt::format("rate_hz: {}\n", num(rate_hz));
  s += fmt::format("resolution: [{}, {}]\n", size.width, size.height);
  s += "camera_model: pinhole\n";
  s += fmt::format("intrinsics: [{}, {}, {}, {}] #fu, fv, cu, cv\n", num(K(0, 0)), num(K(1, 1)), num(K(0, 2)),
                   num(K(1, 2)));
  s += "distortion_model: radial-tangential\n";
  s += fmt::format("distortion_coefficients: [{}, {}, {}, {}]", num(d[0]), num(d[1]), num(d[2]), num(d[3]));
  if (D.total() > 4) s += " # k1, k2, p1, p2 only; higher-order terms are in stereo_calibration.yaml";
  s += "\n";
  return s;
}

std::string imuSensorYaml(double rate_hz) {
  std::string s;
  s += "# General sensor definitions.\n";
  s += "sensor_type: imu\n";
  s += "comment: lz IMU, mounted in the body (= cam0) frame\n";
  s += "\n# Sensor extrinsics wrt. the body-frame.\n";
  s += tbsYaml(cv::Matx44d::eye());
  s += fmt::format("rate_hz: {}\n", num(rate_hz));
  return s;
}

}  // namespace

struct EurocWriter::Impl {
  fs::path root, mav0;
  fs::path cam_csv_path[2], imu_csv_path, gt_csv_path, truth_csv_path;
  lz::OutFile cam_csv[2], imu_csv, gt_csv, truth_csv;
  bool closed = false;
  bool have_frame = false, have_imu = false;
  int64_t last_frame_t = 0, last_imu_t = 0;

  fs::path camDir(int cam) const { return mav0 / fmt::format("cam{}", cam); }
  void requireOpen() const {
    if (closed) throw std::logic_error("lz::io::EurocWriter: write after close() (" + root.string() + ")");
  }
  void check(lz::OutFile& out, const fs::path& path) const {
    if (!out) throw InputError(path.string(), "file", "write failed (disk full or I/O error)");
  }
};

EurocWriter::EurocWriter(const std::string& root, const StereoCalibration& calib, double cam_rate_hz,
                         double imu_rate_hz)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.root = root;
  m.mav0 = m.root / "mav0";
  if (!(cam_rate_hz > 0.0) || !std::isfinite(cam_rate_hz))
    throw InputError(root, "cam_rate_hz", fmt::format("expected a positive rate, got {}", cam_rate_hz));
  if (!(imu_rate_hz > 0.0) || !std::isfinite(imu_rate_hz))
    throw InputError(root, "imu_rate_hz", fmt::format("expected a positive rate, got {}", imu_rate_hz));

  for (int cam = 0; cam < 2; ++cam) makeDir(m.camDir(cam) / "data");
  makeDir(m.mav0 / "imu0");
  makeDir(m.mav0 / "state_groundtruth_estimate0");

  // Calibration first: it validates the calibration (throws before any CSV is created).
  writeStereoCalibration((m.root / "stereo_calibration.yaml").string(), calib);

  // cam0 is the body frame; cam1 -> body is the inverse of the extrinsic X_cam1 = R X_cam0 + T.
  const cv::Matx33d Rt = calib.R.t();
  const cv::Vec3d t = -(Rt * calib.T);
  cv::Matx44d T_B_cam1 = cv::Matx44d::eye();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T_B_cam1(r, c) = Rt(r, c);
    T_B_cam1(r, 3) = t[r];
  }
  auto distOrZeros = [](const cv::Mat& D) {
    cv::Mat d;
    if (D.empty()) return cv::Mat(cv::Mat::zeros(1, 5, CV_64F));
    D.convertTo(d, CV_64F);
    return d;
  };
  writeTextFile(m.camDir(0) / "sensor.yaml",
                cameraSensorYaml(0, cv::Matx44d::eye(), cam_rate_hz, calib.image_size, calib.K1, distOrZeros(calib.D1)));
  writeTextFile(m.camDir(1) / "sensor.yaml",
                cameraSensorYaml(1, T_B_cam1, cam_rate_hz, calib.image_size, calib.K2, distOrZeros(calib.D2)));
  writeTextFile(m.mav0 / "imu0" / "sensor.yaml", imuSensorYaml(imu_rate_hz));

  for (int cam = 0; cam < 2; ++cam) {
    m.cam_csv_path[cam] = m.camDir(cam) / "data.csv";
    openCsv(m.cam_csv[cam], m.cam_csv_path[cam], "#timestamp [ns],filename");
  }
  m.imu_csv_path = m.mav0 / "imu0" / "data.csv";
  openCsv(m.imu_csv, m.imu_csv_path,
          "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
          "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]");
  m.gt_csv_path = m.mav0 / "state_groundtruth_estimate0" / "data.csv";
  openCsv(m.gt_csv, m.gt_csv_path,
          "#timestamp,p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []");
  m.truth_csv_path = m.mav0 / "lz_truth.csv";
  openCsv(m.truth_csv, m.truth_csv_path,
          "#timestamp [ns],altitude_m,footprint_safe,max_slope_deg,max_roughness_m,textured,nonrigid");
}

void EurocWriter::writeFrame(int64_t t_ns, const cv::Mat& left, const cv::Mat& right, const FrameTruth& truth) {
  if (!impl_) throw std::logic_error("lz::io::EurocWriter: use of a moved-from writer");
  Impl& m = *impl_;
  m.requireOpen();
  if (m.have_frame && t_ns <= m.last_frame_t)
    throw InputError(m.cam_csv_path[0].string(), "timestamp",
                     fmt::format("expected strictly increasing frame timestamps, got {} after {}", t_ns, m.last_frame_t));
  const std::string name = fmt::format("{}.png", t_ns);
  const cv::Mat* img[2] = {&left, &right};
  for (int cam = 0; cam < 2; ++cam) {
    const fs::path png = m.camDir(cam) / "data" / name;
    if (img[cam]->empty()) throw InputError(png.string(), "image", "expected a non-empty image");
    bool ok = false;
    std::string why;
    try {
      ok = lz::io::writeImage(png.string(), *img[cam], {cv::IMWRITE_PNG_COMPRESSION, 1});
    } catch (const cv::Exception& e) {
      why = std::string(" (") + e.what() + ")";
    }
    if (!ok)
      throw InputError(png.string(), "image",
                       fmt::format("could not write PNG (expected an 8- or 16-bit unsigned image with 1, 3 or 4 "
                                   "channels, got {} channel(s) of depth {}){}",
                                   img[cam]->channels(), img[cam]->depth(), why));
  }
  // Index rows only after both images exist, so data.csv never references a missing file.
  for (int cam = 0; cam < 2; ++cam) {
    m.cam_csv[cam] << t_ns << ',' << name << '\n';
    m.check(m.cam_csv[cam], m.cam_csv_path[cam]);
  }
  m.truth_csv << t_ns << ',' << num(truth.altitude_m) << ',' << truth.footprint_safe << ',' << num(truth.max_slope_deg)
              << ',' << num(truth.max_roughness_m) << ',' << truth.textured << ',' << truth.nonrigid << '\n';
  m.check(m.truth_csv, m.truth_csv_path);
  m.have_frame = true;
  m.last_frame_t = t_ns;
}

void EurocWriter::writeImu(const std::vector<ImuSample>& samples) {
  if (!impl_) throw std::logic_error("lz::io::EurocWriter: use of a moved-from writer");
  Impl& m = *impl_;
  m.requireOpen();
  // Validate the whole batch first so a rejected batch leaves the file unchanged.
  bool have = m.have_imu;
  int64_t last = m.last_imu_t;
  for (const ImuSample& s : samples) {
    if (have && s.t_ns <= last)
      throw InputError(m.imu_csv_path.string(), "timestamp",
                       fmt::format("expected strictly increasing IMU timestamps, got {} after {}", s.t_ns, last));
    if (!s.gyro_rad_s.allFinite() || !s.accel_mps2.allFinite())
      throw InputError(m.imu_csv_path.string(), fmt::format("sample t={}", s.t_ns), "expected finite gyro and accel values");
    have = true;
    last = s.t_ns;
  }
  std::string buf;
  buf.reserve(samples.size() * 160);
  for (const ImuSample& s : samples) {
    // fmt's "{}" is the shortest string that parses back to the identical double.
    buf += fmt::format("{},{},{},{},{},{},{}\n", s.t_ns, s.gyro_rad_s.x(), s.gyro_rad_s.y(), s.gyro_rad_s.z(),
                       s.accel_mps2.x(), s.accel_mps2.y(), s.accel_mps2.z());
  }
  m.imu_csv << buf;
  m.check(m.imu_csv, m.imu_csv_path);
  m.have_imu = have;
  m.last_imu_t = last;
}

void EurocWriter::writePose(int64_t t_ns, const Eigen::Vector3d& p_world, const Eigen::Quaterniond& q) {
  if (!impl_) throw std::logic_error("lz::io::EurocWriter: use of a moved-from writer");
  Impl& m = *impl_;
  m.requireOpen();
  m.gt_csv << fmt::format("{},{},{},{},{},{},{},{}\n", t_ns, num(p_world.x()), num(p_world.y()), num(p_world.z()),
                          num(q.w()), num(q.x()), num(q.y()), num(q.z()));
  m.check(m.gt_csv, m.gt_csv_path);
}

void EurocWriter::close() {
  if (!impl_ || impl_->closed) return;
  Impl& m = *impl_;
  m.closed = true;
  lz::OutFile* outs[] = {&m.cam_csv[0], &m.cam_csv[1], &m.imu_csv, &m.gt_csv, &m.truth_csv};
  const fs::path* paths[] = {&m.cam_csv_path[0], &m.cam_csv_path[1], &m.imu_csv_path, &m.gt_csv_path,
                             &m.truth_csv_path};
  std::string failed;
  for (size_t i = 0; i < 5; ++i) {
    outs[i]->close();
    if (!*outs[i] && failed.empty()) failed = paths[i]->string();
  }
  if (!failed.empty()) throw InputError(failed, "file", "write failed on close (disk full or I/O error)");
}

EurocWriter::~EurocWriter() {
  try {
    close();
  } catch (...) {  // a destructor must not throw; call close() to see write errors
  }
}

EurocWriter::EurocWriter(EurocWriter&&) noexcept = default;
EurocWriter& EurocWriter::operator=(EurocWriter&& other) noexcept {
  if (this != &other) {
    try {
      close();
    } catch (...) {
    }
    impl_ = std::move(other.impl_);
  }
  return *this;
}

}  // namespace lz::io

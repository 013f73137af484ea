#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "lz/core/error.hpp"
#include "lz/io/euroc.hpp"
#include "lz/core/file_io.hpp"
#include "lz/io/image_file.hpp"
#include "text_util.hpp"

namespace lz::io {
namespace {

namespace fs = std::filesystem;
using detail::parseDouble;
using detail::parseInt64;
using detail::quote;
using detail::splitCsv;
using detail::trim;

/// Calls fn(line_number, fields) for every data line (not blank, not starting with '#').
void forEachCsvRow(const fs::path& path, const char* what,
                   const std::function<void(int, const std::vector<std::string_view>&)>& fn) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw InputError(path.string(), "file", fmt::format("expected {} (file not found)", what));
  lz::InFile in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "file", fmt::format("expected {} (cannot open)", what));
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::string_view v = line;
    if (line_no == 1 && v.substr(0, 3) == "\xEF\xBB\xBF") v.remove_prefix(3);  // UTF-8 BOM
    v = trim(v);
    if (v.empty() || v.front() == '#') continue;
    fn(line_no, splitCsv(v));
  }
  if (in.bad()) throw InputError(path.string(), fmt::format("line {}", line_no + 1), "read error");
}

std::string lineField(int line_no) { return fmt::format("line {}", line_no); }

/// t_ns -> filename, from cam<i>/data.csv.
std::map<int64_t, std::string> readCameraIndex(const fs::path& csv) {
  std::map<int64_t, std::string> out;
  forEachCsvRow(csv, "a camera index '#timestamp [ns],filename'", [&](int ln, const std::vector<std::string_view>& f) {
    const char* expected = "expected 2 columns '<timestamp [ns]>,<filename>'";
    if (f.size() != 2) throw InputError(csv.string(), lineField(ln), fmt::format("{}, got {} column(s)", expected, f.size()));
    int64_t t = 0;
    if (!parseInt64(f[0], t))
      throw InputError(csv.string(), lineField(ln), fmt::format("{}; the timestamp {} is not an integer", expected, quote(f[0])));
    if (f[1].empty()) throw InputError(csv.string(), lineField(ln), fmt::format("{}; the filename is empty", expected));
    if (!out.emplace(t, std::string(f[1])).second)
      throw InputError(csv.string(), lineField(ln), fmt::format("expected unique timestamps; {} appears twice", t));
  });
  return out;
}

std::vector<ImuSample> readImu(const fs::path& csv) {
  static const char* kColumns[7] = {"timestamp [ns]",    "w_RS_S_x [rad s^-1]", "w_RS_S_y [rad s^-1]",
                                    "w_RS_S_z [rad s^-1]", "a_RS_S_x [m s^-2]",   "a_RS_S_y [m s^-2]",
                                    "a_RS_S_z [m s^-2]"};
  std::vector<ImuSample> out;
  int prev_line = 0;
  forEachCsvRow(csv, "an IMU file '#timestamp [ns],w_RS_S_x..z,a_RS_S_x..z'", [&](int ln, const std::vector<std::string_view>& f) {
    const char* expected = "expected 7 numeric columns (timestamp [ns], w_RS_S_x/y/z [rad s^-1], a_RS_S_x/y/z [m s^-2])";
    if (f.size() != 7) throw InputError(csv.string(), lineField(ln), fmt::format("{}, got {}", expected, f.size()));
    ImuSample s;
    if (!parseInt64(f[0], s.t_ns))
      throw InputError(csv.string(), lineField(ln),
                       fmt::format("{}; column 1 ({}) {} is not an integer", expected, kColumns[0], quote(f[0])));
    double v[6];
    for (int i = 0; i < 6; ++i) {
      if (!parseDouble(f[i + 1], v[i]))
        throw InputError(csv.string(), lineField(ln),
                         fmt::format("{}; column {} ({}) {} is not a number", expected, i + 2, kColumns[i + 1], quote(f[i + 1])));
      if (!std::isfinite(v[i]))
        throw InputError(csv.string(), lineField(ln),
                         fmt::format("expected finite IMU values; column {} ({}) is {}", i + 2, kColumns[i + 1], quote(f[i + 1])));
    }
    if (!out.empty() && s.t_ns <= out.back().t_ns)
      throw InputError(csv.string(), lineField(ln),
                       fmt::format("expected strictly increasing timestamps; {} is not after {} (line {})", s.t_ns,
                                   out.back().t_ns, prev_line));
    s.gyro_rad_s = Eigen::Vector3d(v[0], v[1], v[2]);
    s.accel_mps2 = Eigen::Vector3d(v[3], v[4], v[5]);
    out.push_back(s);
    prev_line = ln;
  });
  return out;
}

std::map<int64_t, FrameTruth> readTruth(const fs::path& csv) {
  static const char* kColumns[7] = {"timestamp [ns]", "altitude_m", "footprint_safe", "max_slope_deg", "max_roughness_m",
                                    "textured", "nonrigid"};
  std::map<int64_t, FrameTruth> out;
  forEachCsvRow(csv, "a truth file", [&](int ln, const std::vector<std::string_view>& f) {
    // 7 columns since nonrigid was added; 6-column files (older recordings) leave nonrigid unknown (-1).
    const char* expected =
        "expected 7 columns (timestamp [ns], altitude_m, footprint_safe, max_slope_deg, max_roughness_m, textured, "
        "nonrigid) or the older 6 without nonrigid";
    if (f.size() != 6 && f.size() != 7) throw InputError(csv.string(), lineField(ln), fmt::format("{}, got {}", expected, f.size()));
    int64_t t = 0;
    if (!parseInt64(f[0], t))
      throw InputError(csv.string(), lineField(ln), fmt::format("{}; column 1 ({}) {} is not an integer", expected, kColumns[0], quote(f[0])));
    auto dbl = [&](int col) {
      double v = 0;
      if (!parseDouble(f[col], v))
        throw InputError(csv.string(), lineField(ln),
                         fmt::format("{}; column {} ({}) {} is not a number (use nan if unknown)", expected, col + 1, kColumns[col], quote(f[col])));
      return v;
    };
    auto flag = [&](int col) {
      int64_t v = 0;
      if (!parseInt64(f[col], v) || v < -1 || v > 1)
        throw InputError(csv.string(), lineField(ln),
                         fmt::format("{}; column {} ({}) {} is not -1 (unknown), 0 or 1", expected, col + 1, kColumns[col], quote(f[col])));
      return static_cast<int>(v);
    };
    FrameTruth tr;
    tr.altitude_m = dbl(1);
    tr.footprint_safe = flag(2);
    tr.max_slope_deg = dbl(3);
    tr.max_roughness_m = dbl(4);
    tr.textured = flag(5);
    if (f.size() == 7) tr.nonrigid = flag(6);
    if (!out.emplace(t, tr).second)
      throw InputError(csv.string(), lineField(ln), fmt::format("expected unique timestamps; {} appears twice", t));
  });
  return out;
}

/// imread + conversion to CV_8UC1. False with `err` naming the file on any failure.
bool loadGrey(const std::string& path, cv::Mat& out, std::string& err) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    err = path + ": image: expected an image file (not found)";
    return false;
  }
  cv::Mat img;
  try {
    img = lz::io::readImage(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    err = path + ": image: expected a decodable image (" + e.what() + ")";
    return false;
  }
  if (img.empty()) {
    err = path + ": image: expected a decodable image (empty, truncated or corrupt)";
    return false;
  }
  if (img.depth() != CV_8U && img.depth() != CV_16U) {
    err = fmt::format("{}: image: expected an 8- or 16-bit unsigned image, got depth {}", path, img.depth());
    return false;
  }
  cv::Mat grey;
  switch (img.channels()) {
    case 1: grey = img; break;
    case 3: cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY); break;
    case 4: cv::cvtColor(img, grey, cv::COLOR_BGRA2GRAY); break;
    default:
      err = fmt::format("{}: image: expected 1, 3 or 4 channels, got {}", path, img.channels());
      return false;
  }
  if (grey.depth() == CV_16U) grey.convertTo(grey, CV_8U, 1.0 / 256.0);
  out = grey;
  return true;
}

}  // namespace

EurocReader::EurocReader(const std::string& root) : root_(root) {
  const fs::path mav0 = fs::path(root) / "mav0";
  std::error_code ec;
  if (!fs::is_directory(mav0, ec))
    throw InputError(mav0.string(), "directory", "expected a EuRoC dataset folder <root>/mav0 (not found)");

  const fs::path cam_dir[2] = {mav0 / "cam0", mav0 / "cam1"};
  const std::map<int64_t, std::string> cam0 = readCameraIndex(cam_dir[0] / "data.csv");
  const std::map<int64_t, std::string> cam1 = readCameraIndex(cam_dir[1] / "data.csv");
  // Stereo pairs share a timestamp; a frame without a partner is skipped.
  for (const auto& [t, name0] : cam0) {
    const auto it = cam1.find(t);
    if (it == cam1.end()) continue;
    EurocFrameEntry e;
    e.t_ns = t;
    e.left_path = (cam_dir[0] / "data" / name0).string();
    e.right_path = (cam_dir[1] / "data" / it->second).string();
    frames_.push_back(std::move(e));
  }

  imu_ = readImu(mav0 / "imu0" / "data.csv");

  const fs::path truth = mav0 / "lz_truth.csv";
  if (fs::exists(truth, ec)) truth_ = readTruth(truth);
}

std::optional<FrameTruth> EurocReader::truth(int64_t t_ns) const {
  const auto it = truth_.find(t_ns);
  if (it == truth_.end()) return std::nullopt;
  return it->second;
}

std::string EurocReader::calibrationPath() const {
  const fs::path p = fs::path(root_) / "stereo_calibration.yaml";
  std::error_code ec;
  return fs::is_regular_file(p, ec) ? p.string() : std::string();
}

bool EurocReader::loadFrame(size_t i, cv::Mat& left, cv::Mat& right, std::string& err) const {
  err.clear();
  if (i >= frames_.size()) {
    err = fmt::format("{}: frame {}: expected an index below {} (the number of stereo pairs)", root_, i, frames_.size());
    return false;
  }
  const EurocFrameEntry& f = frames_[i];
  cv::Mat l, r;
  if (!loadGrey(f.left_path, l, err) || !loadGrey(f.right_path, r, err)) return false;
  if (l.size() != r.size()) {
    err = fmt::format("{}: image size: expected the size of the left image {}x{}, got {}x{}", f.right_path, l.cols, l.rows,
                      r.cols, r.rows);
    return false;
  }
  left = l;
  right = r;
  return true;
}

}  // namespace lz::io

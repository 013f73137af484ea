#include "lz/io/kalibr.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/io/calibration_io.hpp"
#include "lz/core/file_io.hpp"

namespace lz::io {
namespace {

namespace fs = std::filesystem;

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return fmt::format("a sequence of {} entries", n.size());
  if (n.IsMap()) return "a map";
  return "an unknown node";
}

class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& expected) const {
    throw InputError(path_, field, expected);
  }

  YAML::Node child(const YAML::Node& parent, const std::string& parent_field, const std::string& key) const {
    const YAML::Node n = parent[key];
    if (!n.IsDefined() || n.IsNull()) fail(join(parent_field, key), "expected a value (field is missing)");
    return n;
  }

  double number(const YAML::Node& n, const std::string& field, const std::string& expected) const {
    if (!n.IsScalar()) fail(field, expected + ", got " + describe(n));
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(field, expected + ", got " + describe(n));
    }
    if (!std::isfinite(v)) fail(field, expected + " of finite numbers, got " + describe(n));
    return v;
  }

  /// A flat sequence of exactly `count` finite numbers.
  std::vector<double> numbers(const YAML::Node& n, const std::string& field, size_t count,
                              const std::string& expected) const {
    if (!n.IsSequence() || n.size() != count) fail(field, expected + ", got " + describe(n));
    std::vector<double> v;
    for (size_t i = 0; i < count; ++i) v.push_back(number(n[i], field, expected));
    return v;
  }

  static std::string join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }

 private:
  std::string path_;
};

struct Camera {
  cv::Matx33d K;
  cv::Mat D;
  cv::Size resolution;
};

Camera readCamera(const Reader& rd, const YAML::Node& root, const std::string& cam) {
  const YAML::Node c = rd.child(root, "", cam);
  if (!c.IsMap())
    rd.fail(cam, "expected a map with camera_model, intrinsics, distortion_model, ..., got " + describe(c));

  const YAML::Node model = rd.child(c, cam, "camera_model");
  if (!model.IsScalar() || model.Scalar() != "pinhole")
    rd.fail(cam + ".camera_model", "expected 'pinhole' (only pinhole-radtan is supported), got " + describe(model));
  const YAML::Node dmodel = rd.child(c, cam, "distortion_model");
  if (!dmodel.IsScalar() || dmodel.Scalar() != "radtan")
    rd.fail(cam + ".distortion_model", "expected 'radtan' (only pinhole-radtan is supported), got " + describe(dmodel));

  Camera out;
  const std::string fi = cam + ".intrinsics";
  const std::vector<double> in = rd.numbers(rd.child(c, cam, "intrinsics"), fi, 4, "expected [fu, fv, pu, pv]");
  if (!(in[0] > 0) || !(in[1] > 0))
    rd.fail(fi, fmt::format("expected focal lengths fu, fv > 0, got {}, {}", in[0], in[1]));
  out.K = cv::Matx33d(in[0], 0, in[2], 0, in[1], in[3], 0, 0, 1);

  const std::vector<double> d = rd.numbers(rd.child(c, cam, "distortion_coeffs"), cam + ".distortion_coeffs", 4,
                                           "expected radtan [k1, k2, r1, r2]");
  out.D = (cv::Mat_<double>(1, 4) << d[0], d[1], d[2], d[3]);

  const std::string fr = cam + ".resolution";
  const std::vector<double> res = rd.numbers(rd.child(c, cam, "resolution"), fr, 2, "expected [width, height]");
  for (double v : res)
    if (!(v > 0) || v != std::floor(v) || v > 1e6)
      rd.fail(fr, fmt::format("expected positive integers [width, height], got [{}, {}]", res[0], res[1]));
  out.resolution = cv::Size(static_cast<int>(res[0]), static_cast<int>(res[1]));
  return out;
}

}  // namespace

StereoCalibration readKalibrCamchain(const std::string& path) {
  const Reader rd(path);
  std::error_code ec;
  if (!fs::exists(path, ec)) rd.fail("file", "expected an existing Kalibr camchain.yaml (not found)");
  if (!fs::is_regular_file(path, ec)) rd.fail("file", "expected a regular file (is a directory or special file)");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::ParserException& e) {
    rd.fail(fmt::format("line {}", e.mark.line + 1), "expected valid YAML (" + e.msg + ")");
  } catch (const YAML::Exception& e) {
    rd.fail("file", std::string("expected a readable YAML file (") + e.what() + ")");
  }
  if (!root.IsMap()) rd.fail("cam0", "expected a Kalibr camchain with cam0 and cam1 maps, got " + describe(root));

  const Camera c0 = readCamera(rd, root, "cam0");
  const Camera c1 = readCamera(rd, root, "cam1");
  if (c1.resolution != c0.resolution)
    rd.fail("cam1.resolution",
            fmt::format("expected the same resolution as cam0 ([{}, {}]), got [{}, {}]", c0.resolution.width,
                        c0.resolution.height, c1.resolution.width, c1.resolution.height));

  // cam1.T_cn_cnm1: 4x4 homogeneous transform cam0 -> cam1.
  const std::string ft = "cam1.T_cn_cnm1";
  const std::string te = "expected a 4x4 transform (4 rows of 4 numbers) from cam0 to cam1";
  const YAML::Node t = rd.child(root["cam1"], "cam1", "T_cn_cnm1");
  if (!t.IsSequence() || t.size() != 4) rd.fail(ft, te + ", got " + describe(t));
  cv::Matx44d M;
  for (int r = 0; r < 4; ++r) {
    const std::vector<double> row = rd.numbers(t[static_cast<size_t>(r)], ft, 4, te);
    for (int k = 0; k < 4; ++k) M(r, k) = row[static_cast<size_t>(k)];
  }
  if (std::abs(M(3, 0)) > 1e-9 || std::abs(M(3, 1)) > 1e-9 || std::abs(M(3, 2)) > 1e-9 || std::abs(M(3, 3) - 1) > 1e-9)
    rd.fail(ft,
            fmt::format("{} with last row [0, 0, 0, 1], got [{}, {}, {}, {}]", te, M(3, 0), M(3, 1), M(3, 2), M(3, 3)));

  StereoCalibration calib;
  calib.image_size = c0.resolution;
  calib.K1 = c0.K;
  calib.K2 = c1.K;
  calib.D1 = c0.D;
  calib.D2 = c1.D;
  calib.R = M.get_minor<3, 3>(0, 0);
  calib.T = cv::Vec3d(M(0, 3), M(1, 3), M(2, 3));
  // Same tolerance as the OpenCV reader: a rotation orthonormal within 1e-3 with det +1.
  const cv::Matx33d E = calib.R.t() * calib.R - cv::Matx33d::eye();
  double max_err = 0;
  for (int i = 0; i < 9; ++i) max_err = std::max(max_err, std::abs(E.val[i]));
  const double det = cv::determinant(calib.R);
  if (max_err > 1e-3 || std::abs(det - 1) > 1e-3)
    rd.fail(ft, fmt::format("expected a rotation in the upper-left 3x3 (orthonormal within 1e-3, det 1), got "
                            "max |R^T R - I| = {:.3g}, det = {:.6g}",
                            max_err, det));
  if (!(cv::norm(calib.T) > 0)) rd.fail(ft, "expected a non-zero translation (baseline > 0), got 0");
  return calib;
}

void writeKalibrCamchain(const std::string& path, const StereoCalibration& calib) {
  const auto radtan = [&](const cv::Mat& D, const char* field) {
    cv::Mat d;
    if (D.empty()) return std::vector<double>(4, 0.0);
    D.reshape(1, 1).convertTo(d, CV_64F);
    for (int i = 4; i < d.cols; ++i)
      if (d.at<double>(0, i) != 0.0)
        throw InputError(path, field,
                         fmt::format("expected radtan-expressible distortion (k1 k2 p1 p2, further "
                                     "coefficients zero), got coefficient {} = {}",
                                     i, d.at<double>(0, i)));
    if (d.cols < 4) throw InputError(path, field, "expected at least 4 distortion coefficients (k1 k2 p1 p2)");
    return std::vector<double>{d.at<double>(0, 0), d.at<double>(0, 1), d.at<double>(0, 2), d.at<double>(0, 3)};
  };
  const auto pinhole = [&](const cv::Matx33d& K, const char* field) {
    if (K(0, 1) != 0.0 || K(1, 0) != 0.0 || K(2, 0) != 0.0 || K(2, 1) != 0.0 || K(2, 2) != 1.0)
      throw InputError(path, field, "expected a pinhole camera matrix [fx 0 cx; 0 fy cy; 0 0 1] (Kalibr has no skew)");
  };
  pinhole(calib.K1, "K1");
  pinhole(calib.K2, "K2");
  const std::vector<double> d1 = radtan(calib.D1, "D1"), d2 = radtan(calib.D2, "D2");
  const auto num = [](double v) { return fmt::format("{:.17g}", v); };
  const auto list = [&](const std::vector<double>& v) {
    std::string s = "[";
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
    return s + "]";
  };
  const auto cam = [&](const char* name, const cv::Matx33d& K, const std::vector<double>& d) {
    return fmt::format(
        "{}:\n  camera_model: pinhole\n  intrinsics: {}\n  distortion_model: radtan\n"
        "  distortion_coeffs: {}\n  resolution: [{}, {}]\n",
        name, list({K(0, 0), K(1, 1), K(0, 2), K(1, 2)}), list(d), calib.image_size.width, calib.image_size.height);
  };
  std::string text = "# Kalibr camchain (pinhole-radtan) written by lz; cam1.T_cn_cnm1 maps cam0 points to cam1.\n";
  text += cam("cam0", calib.K1, d1);
  text += cam("cam1", calib.K2, d2);
  text += "  T_cn_cnm1:\n";
  for (int r = 0; r < 3; ++r) text += "  - " + list({calib.R(r, 0), calib.R(r, 1), calib.R(r, 2), calib.T[r]}) + "\n";
  text += "  - [0.0, 0.0, 0.0, 1.0]\n";
  lz::OutFile out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError(path, "file", "expected a writable path (cannot create the file)");
  out << text;
  out.close();
  if (!out) throw InputError(path, "file", "write failed (disk full or I/O error)");
}

bool looksLikeKalibrCamchain(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  try {
    const YAML::Node root = YAML::LoadFile(path);
    return root.IsMap() && root["cam0"].IsDefined() && !root["K1"].IsDefined();
  } catch (const YAML::Exception&) {
    return false;  // OpenCV's "%YAML:1.0" header, XML, or broken YAML: let the OpenCV reader report it
  }
}

StereoCalibration readAnyStereoCalibration(const std::string& path) {
  return looksLikeKalibrCamchain(path) ? readKalibrCamchain(path) : readStereoCalibration(path);
}

}  // namespace lz::io

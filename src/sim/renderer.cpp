#include "lz/sim/renderer.hpp"


#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <stdexcept>
#include <string>

#include "lz/core/error.hpp"
#include "lz/sim/seed.hpp"
#include "lz/sim/sim_parallel.hpp"

namespace lz::sim {

namespace {


/// A tiny per-row generator: splitmix64 stream, Gaussian by the Irwin-Hall sum of four 16-bit
/// uniforms (unit variance, tails cut at +-3.46 sigma; plenty for sensor noise, and fast).
class RowRng {
 public:
  RowRng(uint64_t seed, int camera, int row)
      : state_(splitmix64(seed ^ splitmix64(0xC0FFEEULL + static_cast<uint64_t>(camera) * 0x100000000ULL +
                                             static_cast<uint64_t>(row)))) {}
  double gauss() {
    state_ += 0x9E3779B97F4A7C15ULL;
    uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    const double sum = static_cast<double>((z & 0xFFFF) + ((z >> 16) & 0xFFFF) + ((z >> 32) & 0xFFFF) +
                                           (z >> 48));
    // Each 16-bit value is uniform on {0..65535}: mean 32767.5, variance (65536^2 - 1) / 12.
    constexpr double kMean = 4 * 32767.5;
    constexpr double kInvStd = 1.0 / 37837.2250995;  // 1 / sqrt(4 * (65536^2 - 1) / 12)
    return (sum - kMean) * kInvStd;
  }

 private:
  uint64_t state_;
};

Eigen::Matrix3d toEigen(const cv::Matx33d& m) {
  Eigen::Matrix3d e;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) e(r, c) = m(r, c);
  return e;
}

/// Unit rays (camera frame) of every pixel of a distorted camera, row-major.
std::vector<Eigen::Vector3f> rayTable(const cv::Matx33d& K, const cv::Mat& D, cv::Size size) {
  std::vector<Eigen::Vector3f> rays(static_cast<size_t>(size.area()));
  // Fixed-point iterations converge by ~3|k1|r^2 per step; 8 reach ~1e-10 px for mild
  // distortion. COUNT only: an EPS criterion would reproject every point in every iteration.
  const cv::TermCriteria crit(cv::TermCriteria::COUNT, 8, 0.0);
  parallelRows(size.height, 16, [&](int r_begin, int r_end) {
    std::vector<cv::Point2d> px, norm;
    px.reserve(static_cast<size_t>(size.width) * static_cast<size_t>(r_end - r_begin));
    for (int v = r_begin; v < r_end; ++v)
      for (int u = 0; u < size.width; ++u) px.emplace_back(u, v);
    cv::undistortPoints(px, norm, K, D, cv::noArray(), cv::noArray(), crit);
    size_t i = static_cast<size_t>(r_begin) * static_cast<size_t>(size.width);
    for (const cv::Point2d& p : norm) {
      rays[i++] = Eigen::Vector3d(p.x, p.y, 1.0).normalized().cast<float>();
    }
  });
  return rays;
}

}  // namespace

StereoRenderer::StereoRenderer(const StereoCalibration& calib, const HeightField& world,
                               const RenderConfig& cfg)
    : calib_(calib), world_(world), cfg_(cfg) {
  if (calib_.image_size.width <= 0 || calib_.image_size.height <= 0) {
    throw InputError("calibration", "image_size", "a positive image size");
  }
  if (calib_.K1(0, 0) <= 0 || calib_.K2(0, 0) <= 0) {
    throw InputError("calibration", "K1/K2", "positive focal lengths");
  }
  if (!(cfg_.noise_sigma >= 0) || !(cfg_.gain >= 0) || !(cfg_.ambient >= 0 && cfg_.ambient <= 1)) {
    throw InputError("render", "sim.render", "noise_sigma >= 0, gain >= 0, ambient in [0, 1]");
  }
  rays0_ = rayTable(calib_.K1, calib_.D1, calib_.image_size);
  rays1_ = rayTable(calib_.K2, calib_.D2, calib_.image_size);
  // X_cam1 = R X_cam0 + T  =>  X_cam0 = R^T X_cam1 - R^T T.
  const Eigen::Matrix3d R = toEigen(calib_.R);
  R_cam0_cam1_ = R.transpose();
  c1_in_cam0_ = -R.transpose() * Eigen::Vector3d(calib_.T[0], calib_.T[1], calib_.T[2]);
}

Eigen::Vector3d StereoRenderer::pixelRay(int camera, int u, int v) const {
  const cv::Size s = calib_.image_size;
  if ((camera != 0 && camera != 1) || u < 0 || v < 0 || u >= s.width || v >= s.height) {
    throw std::out_of_range("StereoRenderer::pixelRay: camera or pixel out of range");
  }
  const auto& rays = camera == 0 ? rays0_ : rays1_;
  return rays[static_cast<size_t>(v) * static_cast<size_t>(s.width) + static_cast<size_t>(u)]
      .cast<double>();
}

void StereoRenderer::render(const Pose& T_world_cam0, uint64_t noise_seed, cv::Mat& left,
                            cv::Mat& right) const {
  render(T_world_cam0, noise_seed, left, right, SurfaceState{});
}

void StereoRenderer::render(const Pose& T_world_cam0, uint64_t noise_seed, cv::Mat& left, cv::Mat& right,
                            const SurfaceState& surface) const {
  const cv::Size size = calib_.image_size;
  const Eigen::Vector3d light = Eigen::Vector3d(0.3, 0.2, 1.0).normalized();
  const double amb = cfg_.ambient;
  const double scale = cfg_.gain * 255.0;
  const double sigma = cfg_.noise_sigma;

  auto renderCamera = [&](int camera, const Eigen::Matrix3d& R_wc, const Eigen::Vector3d& o,
                          const std::vector<Eigen::Vector3f>& rays, double focal, cv::Mat& out) {
    out.create(size, CV_8UC1);
    const double inv_f = 1.0 / focal;
    parallelRows(size.height, 8, [&](int r_begin, int r_end) {
      Hit hit;
      for (int v = r_begin; v < r_end; ++v) {
        RowRng rng(noise_seed, camera, v);
        uchar* row = out.ptr<uchar>(v);
        const Eigen::Vector3f* ray = rays.data() + static_cast<size_t>(v) * static_cast<size_t>(size.width);
        for (int u = 0; u < size.width; ++u) {
          const Eigen::Vector3d d = R_wc * ray[u].cast<double>();
          double value;
          if (world_.intersect(o, d, hit)) {
            // Pixel size on the surface: geometric mean of the along- and across-slant footprints.
            const double cos_inc = std::max(std::abs(hit.normal.dot(d)), 0.05);
            const double footprint = hit.t * inv_f / std::sqrt(cos_inc);
            const double shade = amb + (1.0 - amb) * std::max(0.0, hit.normal.dot(light));
            value = world_.albedo(hit.point, footprint, surface) * shade * scale;
          } else {
            value = 0.8 * scale;  // sky
          }
          if (sigma > 0) value += sigma * rng.gauss();
          row[u] = cv::saturate_cast<uchar>(value);
        }
      }
    });
  };

  const Eigen::Matrix3d& R0 = T_world_cam0.R_world_body;
  const Eigen::Vector3d& p0 = T_world_cam0.p_world_body;
  renderCamera(0, R0, p0, rays0_, calib_.K1(0, 0), left);
  renderCamera(1, R0 * R_cam0_cam1_, p0 + R0 * c1_in_cam0_, rays1_, calib_.K2(0, 0), right);
}

cv::Mat StereoRenderer::renderDepth(const Pose& T_world_cam0, const cv::Matx33d& K,
                                    const cv::Matx33d& R_cam0_cam, cv::Size size) const {
  if (size.width <= 0 || size.height <= 0 || K(0, 0) <= 0 || K(1, 1) <= 0) {
    throw InputError("renderDepth", "K/size", "a positive size and focal length");
  }
  cv::Mat depth(size, CV_32F);
  const Eigen::Matrix3d R_wc = T_world_cam0.R_world_body * toEigen(R_cam0_cam);
  const Eigen::Vector3d o = T_world_cam0.p_world_body;
  const Eigen::Matrix3d Kinv = toEigen(K).inverse();
  parallelRows(size.height, 8, [&](int r_begin, int r_end) {
    Hit hit;
    for (int v = r_begin; v < r_end; ++v) {
      float* row = depth.ptr<float>(v);
      for (int u = 0; u < size.width; ++u) {
        Eigen::Vector3d ray = Kinv * Eigen::Vector3d(u, v, 1.0);
        ray /= ray.z();  // z = 1 in the camera frame
        const double len = ray.norm();
        const Eigen::Vector3d d = R_wc * (ray / len);
        row[u] = world_.intersect(o, d, hit) ? static_cast<float>(hit.t / len) : 0.0f;
      }
    }
  });
  return depth;
}

cv::Mat StereoRenderer::renderDisparity(const Pose& T_world_cam0, const cv::Matx33d& K,
                                        const cv::Matx33d& R_cam0_cam, cv::Size size, double baseline_m) const {
  if (!(baseline_m > 0)) throw InputError("renderDisparity", "baseline_m", "a positive baseline");
  return disparityFromDepth(renderDepth(T_world_cam0, K, R_cam0_cam, size), K(0, 0) * baseline_m);
}

cv::Mat disparityFromDepth(const cv::Mat& depth, double focal_baseline_px_m) {
  CV_Assert(depth.type() == CV_32FC1);
  cv::Mat disp = depth.clone();
  const float fb = static_cast<float>(focal_baseline_px_m);
  disp.forEach<float>([fb](float& z, const int*) { z = z > 0 ? fb / z : 0.0f; });
  return disp;
}

}  // namespace lz::sim

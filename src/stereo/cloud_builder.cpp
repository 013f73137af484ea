#include "lz/stereo/cloud_builder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "lz/core/error.hpp"

namespace lz::stereo {

CloudBuilder::CloudBuilder(const RectifiedGeometry& geom, const CloudConfig& cfg) : geom_(geom), cfg_(cfg) {
  if (cfg_.pixel_stride < 1) throw InputError("cloud", "cloud.pixel_stride", "an integer >= 1");
  if (!(cfg_.roi_half_m > 0) || !std::isfinite(cfg_.roi_half_m)) {
    throw InputError("cloud", "cloud.roi_half_m", "a finite value > 0 (metres)");
  }
  if (!(cfg_.max_range_m > 0) || !std::isfinite(cfg_.max_range_m)) {
    throw InputError("cloud", "cloud.max_range_m", "a finite value > 0 (metres)");
  }
  if (!(geom_.K(0, 0) > 0) || !std::isfinite(geom_.K(0, 0)) || !(geom_.baseline_m > 0) ||
      !std::isfinite(geom_.baseline_m)) {
    throw InputError("calibration", "rectified geometry", "focal length > 0 and baseline > 0");
  }
}

terrain::PointCloud CloudBuilder::build(const Disparity& disp, const Eigen::Matrix3d& R_level_rect) const {
  if (disp.disp_px.type() != CV_32FC1 || disp.valid.type() != CV_8UC1 || disp.disp_px.size() != disp.valid.size()) {
    throw InputError("disparity", "type", "CV_32F disparity and CV_8U mask of equal size");
  }
  if (disp.disp_px.size() != geom_.size) {
    throw InputError("disparity", "size", "the rectified image size " + std::to_string(geom_.size.width) + "x" +
                                              std::to_string(geom_.size.height));
  }

  const int s = cfg_.pixel_stride;
  const double f = geom_.K(0, 0);  // fx == fy after rectification
  terrain::PointCloud cloud;
  cloud.expected_density_k = f * f / (static_cast<double>(s) * s);

  const float inv_f = static_cast<float>(1.0 / f);
  const float cx = static_cast<float>(geom_.K(0, 2));
  const float cy = static_cast<float>(geom_.K(1, 2));
  const float fb = static_cast<float>(f * geom_.baseline_m);
  const float roi = static_cast<float>(cfg_.roi_half_m);
  const float fp = static_cast<float>(cfg_.footprint_half_m);
  const float max_r2 = static_cast<float>(cfg_.max_range_m * cfg_.max_range_m);
  // Range >= Z, so a disparity below fB / max_range can never be kept.
  const float d_min = std::max(0.0f, static_cast<float>(f * geom_.baseline_m / cfg_.max_range_m));
  const float d_clamp = std::max(d_min, 1e-6f);
  const Eigen::Matrix3f R = R_level_rect.cast<float>();
  const Eigen::Vector3f c0 = R.col(0), c1 = R.col(1), c2 = R.col(2);

  const int rows = disp.disp_px.rows, cols = disp.disp_px.cols;
  const size_t grid = static_cast<size_t>((rows + s - 1) / s) * static_cast<size_t>((cols + s - 1) / s);
  // Branch-free inner loop: every grid pixel writes its candidate into slot n of a per-thread scratch
  // buffer, and n only advances when the point is kept. Validity masks are noisy (BM rejects single
  // pixels), so this beats a mispredicted branch per pixel; the divide is clamped instead of skipped
  // for the same reason. The scratch is reused across calls (no page faults on a fresh grid-sized
  // buffer every frame); the result is copied out at its exact size.
  thread_local std::vector<Eigen::Vector3f> pts_scratch;
  thread_local std::vector<float> depths;
  thread_local std::vector<Eigen::Vector2f> edge_scratch;
  if (pts_scratch.size() < grid) pts_scratch.resize(grid);
  if (depths.size() < grid) depths.resize(grid);
  if (edge_scratch.size() < grid) edge_scratch.resize(grid);
  Eigen::Vector2f* edge_out = edge_scratch.data();
  Eigen::Vector3f* out = pts_scratch.data();
  float* zout = depths.data();
  size_t n = 0, m = 0;  // points kept; of those, points in the footprint (their heights go to zout)
  size_t near_edge = 0, far_edge = 0;  // footprint points at an end of the searched range
  const bool range_known = disp.search_end_px > 0;
  // No point passes a threshold of +inf / -inf: an unknown range, or a far end at 0, counts nothing.
  const float near_thr = range_known ? disp.search_end_px - 2.0f * disp.search_step_px
                                     : std::numeric_limits<float>::infinity();
  const float far_thr = range_known && disp.search_min_px > 0 ? disp.search_min_px + disp.search_step_px
                                                              : -std::numeric_limits<float>::infinity();

  for (int v = 0; v < rows; v += s) {
    const float* drow = disp.disp_px.ptr<float>(v);
    const uchar* vrow = disp.valid.ptr<uchar>(v);
    // Level-frame ray through (u, v) at unit depth: x_n * c0 + (y_n * c1 + c2).
    const Eigen::Vector3f row_base = ((static_cast<float>(v) - cy) * inv_f) * c1 + c2;
    for (int u = 0; u < cols; u += s) {
      const float d = drow[u];
      const bool ok_d = (vrow[u] != 0) & (d > d_min);   // also rejects NaN
      const float Z = fb / std::max(d_clamp, d);        // std::max(c, NaN) = c: never divides by NaN/0
      const float xn = (static_cast<float>(u) - cx) * inv_f;
      const Eigen::Vector3f p = Z * (xn * c0 + row_base);
      const bool keep = ok_d & (std::abs(p.x()) <= roi) & (std::abs(p.y()) <= roi) & (p.squaredNorm() <= max_r2);
      const bool in_fp = keep & (std::abs(p.x()) <= fp) & (std::abs(p.y()) <= fp);
      out[n] = p;
      zout[m] = -p.z();
      n += keep ? 1 : 0;
      m += in_fp ? 1 : 0;
      const bool at_near = in_fp & (d >= near_thr), at_far = in_fp & (d <= far_thr);
      edge_out[near_edge + far_edge] = p.head<2>();
      near_edge += at_near ? 1 : 0;
      far_edge += at_far ? 1 : 0;
    }
  }
  cloud.points_level.assign(out, out + n);
  cloud.footprint_points = m;
  cloud.footprint_near_edge = near_edge;
  cloud.footprint_far_edge = far_edge;
  cloud.footprint_edge_xy_m.assign(edge_out, edge_out + near_edge + far_edge);
  cloud.search_min_px = disp.search_min_px;
  cloud.search_end_px = disp.search_end_px;
  cloud.search_step_px = disp.search_step_px;

  if (m > 0) {
    float* const mid = zout + m / 2;
    std::nth_element(zout, mid, zout + m);
    double median = *mid;
    if (m % 2 == 0) median = 0.5 * (median + *std::max_element(zout, mid));  // lower middle
    cloud.footprint_median_height_m = median;
  }
  return cloud;
}

terrain::InView measurableView(const RectifiedGeometry& geom, const MatcherConfig& matcher,
                               const Eigen::Matrix3d& R_level_rect) {
  const Eigen::Matrix3d R_rect_level = R_level_rect.transpose();
  const double fx = geom.K(0, 0), fy = geom.K(1, 1), cx = geom.K(0, 2), cy = geom.K(1, 2);
  const double half = 0.5 * matcher.block_size;
  const double u_min = matcher.min_disparity + matcher.num_disparities + half, u_max = geom.size.width - 1 - half;
  const double v_min = half, v_max = geom.size.height - 1 - half;
  return [=](double x, double y, double z) {
    const Eigen::Vector3d p = R_rect_level * Eigen::Vector3d(x, y, z);
    if (!(p.z() > 1e-6)) return false;
    const double u = fx * p.x() / p.z() + cx, v = fy * p.y() / p.z() + cy;
    return u >= u_min && u <= u_max && v >= v_min && v <= v_max;
  };
}

terrain::DepthNoise depthNoise(const RectifiedGeometry& geom, const MatcherConfig& matcher,
                               const terrain::PointCloud& cloud) {
  terrain::DepthNoise n;
  n.focal_px = geom.K(0, 0);
  n.fb_px_m = geom.K(0, 0) * geom.baseline_m;
  n.step_px = cloud.search_step_px > 0 ? cloud.search_step_px : 1.0;
  n.window_px = matcher.block_size;
  return n;
}

}  // namespace lz::stereo

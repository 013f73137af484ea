#include "lz/terrain/overlay.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>

namespace lz::terrain {

namespace {

constexpr double kAlpha = 0.4;
constexpr int kShift = 4;  // sub-pixel bits for drawing
constexpr double kScale = 1 << kShift;

const cv::Scalar kFootprintSafe(0, 200, 0);     // green
const cv::Scalar kFootprintUnsafe(0, 220, 255); // yellow
const cv::Scalar kOutsideSafe(255, 100, 0);     // blue
const cv::Scalar kOutsideUnsafe(0, 0, 255);     // red
const cv::Scalar kUnknown(128, 128, 128);       // grey

cv::Scalar cellColour(CellSafety s, bool in_footprint) {
  switch (s) {
    case CellSafety::Safe: return in_footprint ? kFootprintSafe : kOutsideSafe;
    case CellSafety::Unsafe: return in_footprint ? kFootprintUnsafe : kOutsideUnsafe;
    case CellSafety::Unknown: break;
  }
  return kUnknown;
}

struct Projector {
  cv::Matx33d K;
  Eigen::Matrix3d R_rect_level;
  /// Pixel of a level-frame point in fixed point (kShift bits), or nullopt when behind the camera.
  std::optional<cv::Point> operator()(const Eigen::Vector3d& p_level) const {
    const Eigen::Vector3d p = R_rect_level * p_level;
    if (!(p.z() > 1e-3)) return std::nullopt;
    const double u = K(0, 0) * p.x() / p.z() + K(0, 1) * p.y() / p.z() + K(0, 2);
    const double v = K(1, 1) * p.y() / p.z() + K(1, 2);
    constexpr double kLimit = 1e6;  // keeps the fixed-point coordinates well inside int
    if (!(std::abs(u) < kLimit && std::abs(v) < kLimit)) return std::nullopt;
    return cv::Point(static_cast<int>(std::lround(u * kScale)), static_cast<int>(std::lround(v * kScale)));
  }
};

/// The four corners of a rectangle at the given heights, projected; nullopt if any is behind.
std::optional<std::array<cv::Point, 4>> projectQuad(const Projector& proj, double x0, double y0, double x1, double y1,
                                                   const std::array<double, 4>& z) {
  const std::array<Eigen::Vector3d, 4> corners = {Eigen::Vector3d(x0, y0, z[0]), Eigen::Vector3d(x1, y0, z[1]),
                                                  Eigen::Vector3d(x1, y1, z[2]), Eigen::Vector3d(x0, y1, z[3])};
  std::array<cv::Point, 4> px;
  for (size_t i = 0; i < 4; ++i) {
    const auto p = proj(corners[i]);
    if (!p) return std::nullopt;
    px[i] = *p;
  }
  return px;
}

}  // namespace

cv::Mat drawOverlay(const cv::Mat& left_rect, const GridResult& grid, const StereoVerdict& verdict,
                    const cv::Matx33d& K_rect, const Eigen::Matrix3d& R_level_rect) {
  cv::Mat out;
  if (left_rect.empty()) return out;
  if (left_rect.channels() == 1) {
    cv::Mat grey8;
    if (left_rect.depth() == CV_8U) {
      grey8 = left_rect;
    } else {
      left_rect.convertTo(grey8, CV_8U);
    }
    cv::cvtColor(grey8, out, cv::COLOR_GRAY2BGR);
  } else if (left_rect.channels() == 3) {
    left_rect.convertTo(out, CV_8UC3);
  } else {
    cv::cvtColor(left_rect, out, cv::COLOR_BGRA2BGR);
  }

  const Projector proj{K_rect, R_level_rect.transpose()};
  const double s = grid.config.cell_size_m;
  const bool have_verdict = verdict.cells.size() == grid.cells.size() && verdict.in_footprint.size() == grid.cells.size();

  struct Drawn {
    std::array<cv::Point, 4> px;
    cv::Scalar colour;
  };
  std::vector<Drawn> drawn;
  drawn.reserve(grid.cells.size());
  double fx0 = 1e300, fy0 = 1e300, fx1 = -1e300, fy1 = -1e300, fz_sum = 0;
  int fz_n = 0;
  for (size_t i = 0; i < grid.cells.size(); ++i) {
    const Cell& c = grid.cells[i];
    const bool in = have_verdict && verdict.in_footprint[i];
    if (in) {
      fx0 = std::min(fx0, c.x0_m);
      fy0 = std::min(fy0, c.y0_m);
      fx1 = std::max(fx1, c.x0_m + s);
      fy1 = std::max(fy1, c.y0_m + s);
    }
    if (!c.fit.ok) continue;
    if (in) {
      fz_sum += c.fit.mean_z_m;
      ++fz_n;
    }
    const double x1 = c.x0_m + s, y1 = c.y0_m + s;
    const std::array<double, 4> z = {c.fit.heightAt(c.x0_m, c.y0_m), c.fit.heightAt(x1, c.y0_m),
                                     c.fit.heightAt(x1, y1), c.fit.heightAt(c.x0_m, y1)};
    const auto px = projectQuad(proj, c.x0_m, c.y0_m, x1, y1, z);
    if (!px) continue;
    const CellSafety safety = have_verdict ? verdict.cells[i] : CellSafety::Unknown;
    drawn.push_back({*px, cellColour(safety, in)});
  }

  // Fills, blended with alpha: pixels no polygon covers are identical in both layers.
  cv::Mat layer = out.clone();
  for (const Drawn& d : drawn) {
    cv::fillConvexPoly(layer, d.px.data(), 4, d.colour, cv::LINE_AA, kShift);
  }
  cv::addWeighted(layer, kAlpha, out, 1.0 - kAlpha, 0.0, out);

  // Cell outlines in the cell's colour.
  for (const Drawn& d : drawn) {
    const cv::Point* pts = d.px.data();
    const int npts = 4;
    cv::polylines(out, &pts, &npts, 1, true, d.colour, 1, cv::LINE_AA, kShift);
  }

  // A thicker outline around the footprint, at the footprint cells' mean height.
  if (fz_n > 0 && fx1 > fx0 && fy1 > fy0) {
    const double fz = fz_sum / fz_n;
    const auto px = projectQuad(proj, fx0, fy0, fx1, fy1, {fz, fz, fz, fz});
    if (px) {
      const cv::Point* pts = px->data();
      const int npts = 4;
      cv::polylines(out, &pts, &npts, 1, true, cv::Scalar(255, 255, 255), 3, cv::LINE_AA, kShift);
    }
  }
  return out;
}

}  // namespace lz::terrain

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/core.hpp>

#include "lz/terrain/footprint.hpp"
#include "lz/terrain/overlay.hpp"
#include "lz/terrain/terrain_grid.hpp"
#include "terrain/terrain_test_util.hpp"

namespace {

using lz::terrain::CellSafety;
using lz::terrain::GridResult;
using lz::terrain::StereoVerdict;

struct Scene {
  GridResult grid;
  StereoVerdict verdict;
};

constexpr double kDepth = 3.0;

/// Flat ground at -3 m, except cell (0,2) (outside the footprint) which is very rough and
/// cell (2,2) (inside) which carries a box.
Scene makeScene() {
  const auto height = [](double x, double y) {
    const bool rough_cell = x < -1.0 && y > -0.5 && y < 0.0;
    const bool box = std::abs(x + 0.25) < 0.1 && std::abs(y + 0.25) < 0.1;
    if (rough_cell) return -kDepth + ((static_cast<int>((x + 2) * 40) + static_cast<int>((y + 2) * 40)) % 2) * 0.3;
    if (box) return -kDepth + 0.3;
    return -kDepth;
  };
  Scene s;
  s.grid = lz::terrain::TerrainGrid({}).evaluate(lz::terrain::test::makeCloud(height, 1600, 0.005, 1));
  s.verdict = lz::terrain::evaluateFootprint(s.grid, {});
  return s;
}

cv::Point2d project(const cv::Matx33d& K, const Eigen::Matrix3d& R_level_rect, const Eigen::Vector3d& p_level) {
  const Eigen::Vector3d p = R_level_rect.transpose() * p_level;
  return {K(0, 0) * p.x() / p.z() + K(0, 2), K(1, 1) * p.y() / p.z() + K(1, 2)};
}

cv::Vec3b pixelAtCellCentre(const cv::Mat& img, const Scene& s, int ix, int iy, const cv::Matx33d& K,
                            const Eigen::Matrix3d& R) {
  const auto& c = s.grid.at(ix, iy);
  const cv::Point2d px = project(K, R, Eigen::Vector3d(c.x0_m + 0.25, c.y0_m + 0.25, c.fit.mean_z_m));
  const cv::Point p(static_cast<int>(std::lround(px.x)), static_cast<int>(std::lround(px.y)));
  EXPECT_TRUE(p.inside(cv::Rect(0, 0, img.cols, img.rows))) << px;
  return img.at<cv::Vec3b>(p);
}

TEST(Overlay, ColoursCellsByFootprintAndSafetyAtTheirProjectedLocation) {
  const Scene s = makeScene();
  ASSERT_EQ(s.verdict.cells[static_cast<size_t>(2 * 6 + 0)], CellSafety::Unsafe);   // (0,2) outside
  ASSERT_EQ(s.verdict.cells[static_cast<size_t>(2 * 6 + 2)], CellSafety::Unsafe);   // (2,2) footprint box
  ASSERT_EQ(s.verdict.cells[static_cast<size_t>(3 * 6 + 3)], CellSafety::Safe);     // (3,3) footprint
  ASSERT_EQ(s.verdict.cells[static_cast<size_t>(3 * 6 + 5)], CellSafety::Safe);     // (5,3) outside

  const cv::Matx33d K(300, 0, 320, 0, 300, 240, 0, 0, 1);
  // A level, down-looking rectified camera, slightly rolled so the mapping is not trivially symmetric.
  Eigen::Matrix3d down;
  down << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  const Eigen::Matrix3d R_level_rect = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()).toRotationMatrix() * down;
  const cv::Mat grey(480, 640, CV_8UC1, cv::Scalar(128));
  const cv::Mat out = lz::terrain::drawOverlay(grey, s.grid, s.verdict, K, R_level_rect);
  ASSERT_EQ(out.type(), CV_8UC3);
  ASSERT_EQ(out.size(), grey.size());

  const cv::Vec3b safe_fp = pixelAtCellCentre(out, s, 3, 3, K, R_level_rect);    // green
  EXPECT_GT(safe_fp[1], safe_fp[0] + 40);
  EXPECT_GT(safe_fp[1], safe_fp[2] + 40);
  const cv::Vec3b unsafe_out = pixelAtCellCentre(out, s, 0, 2, K, R_level_rect); // red
  EXPECT_GT(unsafe_out[2], unsafe_out[0] + 40);
  EXPECT_GT(unsafe_out[2], unsafe_out[1] + 40);
  const cv::Vec3b unsafe_fp = pixelAtCellCentre(out, s, 2, 2, K, R_level_rect);  // yellow
  EXPECT_GT(unsafe_fp[1], unsafe_fp[0] + 40);
  EXPECT_GT(unsafe_fp[2], unsafe_fp[0] + 40);
  const cv::Vec3b safe_out = pixelAtCellCentre(out, s, 5, 3, K, R_level_rect);   // blue
  EXPECT_GT(safe_out[0], safe_out[1] + 40);
  EXPECT_GT(safe_out[0], safe_out[2] + 40);

  // Level +x is image right; the input image is untouched.
  EXPECT_GT(project(K, R_level_rect, {1.0, 0, -kDepth}).x, K(0, 2));
  EXPECT_EQ(cv::countNonZero(grey != 128), 0);
}

TEST(Overlay, LeavesPixelsOutsideTheGridAndSkipsCellsBehindTheCamera) {
  const Scene s = makeScene();
  const cv::Matx33d K(300, 0, 320, 0, 300, 240, 0, 0, 1);
  Eigen::Matrix3d down;
  down << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  // Grid spans 3 m at 3 m depth: 300 px wide around the centre. Corners of the image stay grey.
  const cv::Mat grey(480, 640, CV_8UC1, cv::Scalar(90));
  const cv::Mat out = lz::terrain::drawOverlay(grey, s.grid, s.verdict, K, down);
  EXPECT_EQ(out.at<cv::Vec3b>(5, 5), cv::Vec3b(90, 90, 90));
  EXPECT_EQ(out.at<cv::Vec3b>(470, 630), cv::Vec3b(90, 90, 90));
  EXPECT_NE(out.at<cv::Vec3b>(240, 320), cv::Vec3b(90, 90, 90));

  // Looking up: every cell is behind the camera, nothing is drawn.
  const Eigen::Matrix3d up = Eigen::Matrix3d::Identity() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) * down;
  const cv::Mat none = lz::terrain::drawOverlay(grey, s.grid, s.verdict, K, up);
  cv::Mat diff;
  cv::absdiff(none, cv::Scalar(90, 90, 90), diff);
  EXPECT_EQ(cv::sum(diff), cv::Scalar(0, 0, 0, 0));
}

}  // namespace

#pragma once
// The landing footprint (a level square under the camera) as a polygon in the rectified image, for
// cues that work in pixels (the monocular homography error over the footprint).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

namespace lz::terrain {

/// The square |x|, |y| <= half_side_m at z = -height_m in the level frame (origin at the camera,
/// z up), projected through the rectified camera K_rect with R_level_rect (rectified cam -> level).
/// Returns its four corners in pixels (a convex quadrilateral), or an empty vector when height_m or
/// half_side_m is not positive and finite or a corner is behind the camera. Pure function.
std::vector<cv::Point2f> footprintRegion(const cv::Matx33d& K_rect, const Eigen::Matrix3d& R_level_rect, double height_m,
                                         double half_side_m);

}  // namespace lz::terrain

#pragma once
// The paper's overlay on the rectified left image: footprint cells green (safe) or yellow (unsafe),
// cells outside it blue (safe) or red (unsafe); unknown cells grey. Cells are drawn as their fitted
// plane projected through the rectified camera.
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "lz/terrain/footprint.hpp"
#include "lz/terrain/terrain_grid.hpp"

namespace lz::terrain {

/// left_rect: CV_8UC1. K_rect: rectified camera matrix. R_level_rect: rectified cam -> level.
/// Returns CV_8UC3 BGR.
cv::Mat drawOverlay(const cv::Mat& left_rect, const GridResult& grid, const StereoVerdict& verdict,
                    const cv::Matx33d& K_rect, const Eigen::Matrix3d& R_level_rect);

}  // namespace lz::terrain

#pragma once
// Disparity -> gravity-aligned point cloud in the level frame. Only valid pixels become points.
// const after construction; build() may be called from several threads (per-thread scratch).
#include <Eigen/Core>

#include "lz/stereo/matcher.hpp"
#include "lz/stereo/rectifier.hpp"
#include "lz/terrain/footprint.hpp"
#include "lz/terrain/point_cloud.hpp"

namespace lz::stereo {

struct CloudConfig {
  int pixel_stride = 2;          ///< use every n-th pixel in x and y
  double roi_half_m = 1.5;       ///< keep points with |x|,|y| <= this in the level frame
  double footprint_half_m = 0.5; ///< points with |x|,|y| <= this give footprint_median_height_m
  double max_range_m = 20.0;     ///< drop points farther than this
};

class CloudBuilder {
 public:
  CloudBuilder(const RectifiedGeometry& geom, const CloudConfig& cfg);
  /// R_level_rect: rectified-left camera -> level frame rotation.
  terrain::PointCloud build(const Disparity& disp, const Eigen::Matrix3d& R_level_rect) const;

 private:
  RectifiedGeometry geom_;
  CloudConfig cfg_;
};

/// Whether a level-frame point (metres, R_level_rect's level frame) can be measured at all: it lies
/// in front of the rectified left camera and projects at least half a matching window inside the
/// image, right of the matcher's blind strip (min_disparity + num_disparities columns on the left).
terrain::InView measurableView(const RectifiedGeometry& geom, const MatcherConfig& matcher,
                               const Eigen::Matrix3d& R_level_rect);

/// The depth-noise model for a cloud's footprint (terrain::DepthNoise): the rig's f and f*B, the
/// pass that matched the footprint (cloud.search_step_px, 1 when not recorded) and the matcher's
/// window (block_size).
terrain::DepthNoise depthNoise(const RectifiedGeometry& geom, const MatcherConfig& matcher,
                               const terrain::PointCloud& cloud);

}  // namespace lz::stereo

#pragma once
// Whether the footprint under the drone is safe, from the exact height field: the footprint is cut
// into cells in the level frame (lz/core/geometry.hpp), each cell gets a least-squares plane fit of
// densely sampled true heights, and the same slope/roughness limits as the pipeline apply. A
// footprint touching a non-rigid surface (HeightField::nonrigid: water, tree crowns) gets nonrigid = 1
// and is unsafe; otherwise nonrigid = 0.
#include "lz/core/types.hpp"
#include "lz/sim/scene.hpp"
#include "lz/sim/trajectory.hpp"

namespace lz::sim {

struct FootprintSpec {
  double size_m = 1.0;           ///< footprint side
  double cell_size_m = 0.5;      ///< cell side
  double max_slope_deg = 10.0;   ///< unsafe above this
  double max_roughness_m = 0.05; ///< unsafe above this
  int samples_per_cell = 24;     ///< samples per cell side
};

FrameTruth footprintTruth(const HeightField& world, const Pose& T_world_cam0,
                          const FootprintSpec& spec);

}  // namespace lz::sim

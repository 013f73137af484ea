#pragma once
// The comparison point for the graph: the same algorithm objects in one plain loop, the
// way a user would glue them with OpenCV: per frame rectify -> match -> cloud (attitude from the
// Madgwick filter fed in the same loop) -> grid -> footprint -> homography -> fuse, one after the
// other on the calling thread (OpenCV's own parallel loops still run inside, as in a user's loop).
// No deadlines, no drops: every frame is decided. Single-threaded apart from OpenCV; not thread-safe.
#include <cstdint>

#include "lz/capture/source.hpp"
#include "lz/pipeline/graph_config.hpp"

namespace lz::pipeline {

struct BaselineResult {
  uint64_t frames = 0;       ///< frames decided
  uint64_t land = 0, abort = 0, unknown = 0;
  double busy_s = 0;         ///< wall time spent processing (sources render ahead, so it is the loop)
  double framesPerSecond() const { return busy_s > 0 ? static_cast<double>(frames) / busy_s : 0.0; }
};

/// Runs every event of source through the loop. Throws lz::InputError for a bad calibration/config.
BaselineResult runSequentialBaseline(const GraphConfig& cfg, capture::Source& source);

}  // namespace lz::pipeline

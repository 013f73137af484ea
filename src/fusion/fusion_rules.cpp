#include "lz/fusion/fusion_rules.hpp"

namespace lz::fusion {

FusedDecision fuse(const FusionInput& in) {
  if (!in.error.empty()) return {Decision::Unknown, "error: " + in.error};
  if (!in.attitude_ok) return {Decision::Unknown, "imu: no attitude"};
  if (in.stereo == nullptr) return {Decision::Unknown, "stereo: no result"};
  switch (in.stereo->safety) {
    case terrain::CellSafety::Unsafe: return {Decision::Abort, "stereo: " + in.stereo->reason};
    case terrain::CellSafety::Unknown: return {Decision::Unknown, "stereo: " + in.stereo->reason};
    case terrain::CellSafety::Safe: return {Decision::Land, "stereo: ok"};
  }
  return {Decision::Unknown, "stereo: unclassified"};
}

}  // namespace lz::fusion

#pragma once
// One payload struct per graph edge. Heavy data is shared_ptr<const ...>: copies are cheap and no
// stage mutates another's data. Every payload carries the frame header; a stage that fails on a
// frame sets header.error and passes the frame on, so the decision says why.
#include <Eigen/Core>
#include <limits>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "lz/core/types.hpp"
#include "lz/mono/homography_cue.hpp"
#include "lz/stereo/matcher.hpp"
#include "lz/terrain/footprint.hpp"
#include "lz/terrain/point_cloud.hpp"
#include "lz/terrain/terrain_grid.hpp"

namespace lz::pipeline {

struct FrameHeader {
  uint64_t seq = 0;
  int64_t t_ns = 0;          ///< steady_clock at capture
  int64_t t_sensor_ns = 0;   ///< sensor clock
  FrameTruth truth;
  std::string error;         ///< non-empty: an earlier stage failed on this frame
  bool inject_stage_fault = false;  ///< fault injection: faults.stage throws or stalls on this frame
  /// The camera height over the footprint (m) that the latest grid run had found when this frame
  /// entered rectify; NaN = none yet, or too old for this frame. Both branches place the footprint
  /// region from this one value, so which of them runs first changes no figure.
  double footprint_height_m = std::numeric_limits<double>::quiet_NaN();
};

/// rectify -> match
struct RectifiedMsg {
  FrameHeader hdr;
  std::shared_ptr<const cv::Mat> left_rect, right_rect;
};

/// match -> cloud
struct DisparityMsg {
  FrameHeader hdr;
  std::shared_ptr<const cv::Mat> left_rect;
  std::shared_ptr<const stereo::Disparity> disparity;
  bool coarse_only = false;  ///< matcher.region before a height is known: coarse pass only, cannot vouch
};

/// cloud -> grid
struct CloudMsg {
  FrameHeader hdr;
  std::shared_ptr<const cv::Mat> left_rect;
  std::shared_ptr<const terrain::PointCloud> cloud;  ///< level frame; null when no attitude
  Eigen::Matrix3d R_level_rect = Eigen::Matrix3d::Identity();
  bool attitude_ok = false;
  std::string attitude_why;  ///< !attitude_ok: why (the IMU's state), for the decision's reason
  bool coarse_only = false;  ///< from DisparityMsg
};

/// grid -> decide (and -> overlay)
struct VerdictMsg {
  FrameHeader hdr;
  std::shared_ptr<const cv::Mat> left_rect;
  std::shared_ptr<const terrain::GridResult> grid;
  std::shared_ptr<const terrain::StereoVerdict> verdict;
  Eigen::Matrix3d R_level_rect = Eigen::Matrix3d::Identity();
  bool attitude_ok = false;
  std::string attitude_why;  ///< from CloudMsg
  double height_m = std::nan("");
};

/// rectify -> homography -> decide (joined with VerdictMsg by seq)
struct MonoMsg {
  FrameHeader hdr;
  std::shared_ptr<const mono::HomographyResult> result;  ///< null when the stage failed or was skipped
  int valid_run = 0;                                     ///< valid results in a row, this one included
};

/// What one cue alone would have decided on the frame (the paper's separate tests), alongside the
/// fused decision when both cues run: the same rules with fusion.cues = stereo or mono (mono alone
/// uses the whole image's error, as a mono-only graph does: it has no footprint height).
struct CueAlone {
  bool set = false;  ///< false when the graph does not run both cues
  Decision decision = Decision::Unknown;
  std::string reason;
  bool resolving = false;  ///< UNKNOWN only from depth noise (FusedDecision::resolving)
};

/// decide -> sink
struct DecisionMsg {
  FrameHeader hdr;
  Decision decision = Decision::Unknown;
  std::string reason;
  bool hold = false;  ///< UNKNOWN from the fusion's non-rigid hold: wait (hover); the pipeline bounds the wait
  bool resolving = false;  ///< UNKNOWN only from depth noise at this height (FusedDecision::resolving)
  double slope_deg = std::nan("");
  double roughness_m = std::nan("");
  double coverage = std::nan("");
  double height_m = std::nan("");
  double homography_error_px = std::nan("");  ///< mono cue: low-passed e
  double homography_error_footprint_px = std::nan("");  ///< mono cue: low-passed e over the footprint region
  double tracked_fraction = std::nan("");     ///< mono cue: share of grid points tracked
  CueAlone stereo_alone, mono_alone;
};

}  // namespace lz::pipeline

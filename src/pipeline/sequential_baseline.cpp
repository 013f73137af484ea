#include "lz/pipeline/sequential_baseline.hpp"

#include "lz/stereo/disparity_band.hpp"

#include <cmath>
#include <limits>

#include <optional>

#include "lz/core/geometry.hpp"
#include "lz/core/time.hpp"
#include "lz/fusion/fusion_rules.hpp"
#include "lz/imu/madgwick_filter.hpp"
#include "lz/mono/homography_cue.hpp"
#include "lz/stereo/cloud_builder.hpp"
#include "lz/stereo/matcher.hpp"
#include "lz/stereo/rectifier.hpp"
#include "lz/terrain/footprint.hpp"
#include "lz/terrain/terrain_grid.hpp"

namespace lz::pipeline {

BaselineResult runSequentialBaseline(const GraphConfig& cfg, capture::Source& source) {
  const StereoCalibration& calib = source.calibration();
  const stereo::Rectifier rectifier(calib, cfg.rectify);
  auto matcher = stereo::makeMatcher(cfg.matcher.matcher);
  const stereo::CloudBuilder cloud(rectifier.geometry(), cfg.grid.cloud);
  const terrain::TerrainGrid grid(cfg.grid.grid);
  mono::HomographyCue cue(cfg.mono);
  imu::MadgwickFilter madgwick(cfg.imu.madgwick);
  const Eigen::Matrix3d R_cam0_rect = rectifier.geometry().R_cam0_rect();
  const bool stereo_on = cfg.fusion.cues != "mono", mono_on = cfg.fusion.cues != "stereo";

  BaselineResult out;
  int mono_valid = 0;
  double last_height_m = std::numeric_limits<double>::quiet_NaN();  // the previous frame's, as the graph's
  double resolving_from_height_m = std::numeric_limits<double>::quiet_NaN();  // as the graph's decide node
  capture::SourceEvent ev;
  cv::Mat l, r;
  while (source.next(ev)) {
    const int64_t t0 = steadyNowNs();
    if (ev.kind == capture::SourceEvent::Kind::Imu) {
      madgwick.update(ev.imu);
    } else if (ev.kind == capture::SourceEvent::Kind::Frame && ev.left && ev.right) {
      rectifier.rectify(*ev.left, *ev.right, l, r);
      fusion::FusionInput in;
      terrain::StereoVerdict verdict;
      double height_now_m = std::numeric_limits<double>::quiet_NaN();  // this frame's stereo height
      if (stereo_on) {
        // The graph's sliding search window (matcher.search_window_px) from the last height.
        stereo::MatcherConfig searched = cfg.matcher.matcher;
        stereo::Disparity d;
        if (cfg.matcher.slides()) {
          const auto& geom = rectifier.geometry();
          const stereo::DisparityBand w = stereo::chooseSearchWindow(last_height_m, geom.K(0, 0) * geom.baseline_m,
                                                                     cfg.matcher.matcher, cfg.matcher.search_window_px);
          d = matcher->computeWindow(l, r, w.min_disp, w.num_disp);
          searched = stereo::withRange(searched, w);
        } else {
          d = matcher->compute(l, r);
        }
        stereo::setSearchRange(d, searched);
        in.attitude_ok = madgwick.initialized();
        if (in.attitude_ok) {
          const Eigen::Matrix3d R_level_rect = levelFromRect(madgwick.q_world_body(), R_cam0_rect);
          const terrain::PointCloud pc = cloud.build(d, R_level_rect);
          const terrain::GridResult cells = grid.evaluate(pc);
          const double fb_px_m = rectifier.geometry().K(0, 0) * rectifier.geometry().baseline_m;
          verdict = terrain::evaluateFootprint(cells, cfg.footprint,
                                               stereo::measurableView(rectifier.geometry(), cfg.matcher.matcher, R_level_rect),
                                               stereo::depthNoise(rectifier.geometry(), cfg.matcher.matcher, pc));
          const terrain::RangeLimit lim =
              terrain::limitToSearchRange(verdict, cells, pc, cfg.footprint, fb_px_m, last_height_m);
          last_height_m = std::isfinite(lim.implied_height_m) ? lim.implied_height_m : pc.footprint_median_height_m;
          height_now_m = pc.footprint_median_height_m;
          in.stereo = &verdict;
        }
      }
      mono::HomographyResult h;
      if (mono_on) {
        h = cue.process(l, ev.t_sensor_ns);
        mono_valid = h.valid ? mono_valid + 1 : 0;
        in.mono = &h;
        in.mono_valid_frames = mono_valid;
      }
      in.resolving_from_height_m = resolving_from_height_m;
      in.stereo_height_m = height_now_m;
      const fusion::FusedDecision dec = fusion::fuse(in, cfg.fusion);
      resolving_from_height_m = fusion::nextResolvingFrom(resolving_from_height_m, in.stereo, height_now_m);
      ++out.frames;
      out.land += dec.decision == Decision::Land;
      out.abort += dec.decision == Decision::Abort;
      out.unknown += dec.decision == Decision::Unknown;
    }
    out.busy_s += nsToS(steadyNowNs() - t0);
  }
  return out;
}

}  // namespace lz::pipeline

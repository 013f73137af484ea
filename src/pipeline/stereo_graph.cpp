#include "lz/pipeline/stereo_graph.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "lz/core/error.hpp"
#include "lz/core/geometry.hpp"
#include "lz/core/parallel_for.hpp"
#include "lz/core/time.hpp"
#include "lz/fusion/fusion_rules.hpp"
#include "lz/terrain/footprint_region.hpp"
#include "lz/terrain/overlay.hpp"
#include "lz/io/image_file.hpp"

namespace lz::pipeline {
namespace {

using tbb::flow::continue_msg;
using tbb::flow::serial;
using tbb::flow::unlimited;

/// Live overlays queued before the oldest is dropped: a few frames (each holds its images).
constexpr size_t kOverlayQueue = 4;

FrameHeader headerOf(const StereoFrame& f) {
  FrameHeader h;
  h.seq = f.seq;
  h.t_ns = f.t_ns;
  h.t_sensor_ns = f.t_sensor_ns;
  h.truth = f.truth;
  h.inject_stage_fault = f.inject_stage_fault;
  return h;
}


/// Times a stage and turns any exception into a frame error. work(out) fills out; it is skipped
/// when an earlier stage already failed on this frame, or when the frame's deadline has passed (its
/// ABORT is already out, so the work would be wasted).
template <class Out, class Work>
void runStage(const StageFault& fault, LatencyMonitor& mon, int64_t deadline_ns, Stage s, Out& out, Work&& work) {
  const int64_t t0 = steadyNowNs();
  const int64_t cpu0 = threadCpuNs();
  const int64_t faults0 = threadPageFaults();
  mon.enter(s);
  if (out.hdr.error.empty() && deadline_ns > 0 && t0 > out.hdr.t_ns + deadline_ns) {
    out.hdr.error = "expired";
    mon.expired_skips.fetch_add(1, std::memory_order_relaxed);
  }
  if (out.hdr.error.empty()) {
    try {
      if (out.hdr.inject_stage_fault && fault.stage == static_cast<int>(s)) {
        mon.injected_faults.fetch_add(1, std::memory_order_relaxed);
        if (!fault.stall) throw std::runtime_error("injected fault (faults.stage)");
        std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int64_t>(fault.stall_ms * 1000)));
      }
      work(out);
    } catch (const std::exception& e) {
      out.hdr.error = fmt::format("{}: {}", stageName(s), e.what());
      mon.error(s, fmt::format("frame {}: {}", out.hdr.seq, e.what()));
    }
  }
  const int64_t faults1 = threadPageFaults();
  mon.leave(s, t0, steadyNowNs(), nsToMs(threadCpuNs() - cpu0), static_cast<int64_t>(out.hdr.seq),
            faults0 >= 0 && faults1 >= 0 ? faults1 - faults0 : -1);
}

}  // namespace

StereoGraph::StereoGraph(const GraphConfig& cfg, const StereoCalibration& calib, LatencyMonitor& mon,
                         DecisionSink& sink)
    : cfg_(cfg),
      mon_(mon),
      sink_(sink),
      deadline_ns_(cfg.runtime.deterministic ? 0 : msToNs(cfg.runtime.decision_deadline_ms)),
      stereo_first_(cfg.runtime.branch_priority == "stereo"),
      madgwick_(cfg.imu.madgwick) {
  const std::string graph_file = cfg_.file.empty() ? std::string("(built-in)") : cfg_.file;
  const std::string calib_name = !cfg_.calibration.path.empty() ? cfg_.calibration.path
                                 : cfg_.source.type == "euroc"  ? cfg_.source.path + "/stereo_calibration.yaml"
                                                                : std::string("(simulator calibration)");
  try {
    rectifier_ = std::make_unique<stereo::Rectifier>(calib, cfg_.rectify);
  } catch (const InputError& e) {
    // The rectifier names the calibration field ("R", "K1", ...) or a rectify.* key.
    throw InputError(e.field().rfind("rectify.", 0) == 0 ? graph_file : calib_name, e.field(), e.expected());
  }
  const auto& m = cfg_.matcher.matcher;
  if (m.min_disparity + m.num_disparities >= rectifier_->geometry().size.width) {
    throw InputError(graph_file, "matcher.num_disparities",
                     fmt::format("expected min_disparity + num_disparities < the image width {}, got {} + {}",
                                 rectifier_->geometry().size.width, m.min_disparity, m.num_disparities));
  }
  try {
    matcher_ = stereo::makeMatcher(m);
    banded_ = std::make_unique<stereo::BandedMatch>(*matcher_, m, cfg_.matcher.band,
                                                    rectifier_->geometry().K(0, 0) * rectifier_->geometry().baseline_m);
    if (cfg_.matcher.region.enabled) region_ = std::make_unique<stereo::RegionMatch>(*matcher_, m, cfg_.matcher.region);
    cloud_ = std::make_unique<stereo::CloudBuilder>(rectifier_->geometry(), cfg_.grid.cloud);
    grid_ = std::make_unique<terrain::TerrainGrid>(cfg_.grid.grid);
    if (cfg_.fusion.cues != "stereo") mono_cue_ = std::make_unique<mono::HomographyCue>(cfg_.mono);
  } catch (const InputError& e) {
    std::string key = e.field();
    if (key.rfind("cloud.", 0) == 0) key = "grid." + key.substr(6);
    throw InputError(graph_file, key, e.expected());
  } catch (const std::invalid_argument& e) {
    throw InputError(graph_file, "grid", e.what());
  }
  R_cam0_rect_ = rectifier_->geometry().R_cam0_rect();
  for (int i = 0; i < static_cast<int>(Stage::kCount); ++i) {
    if (cfg_.faults.stage == stageName(static_cast<Stage>(i))) stage_fault_.stage = i;
  }
  stage_fault_.stall = cfg_.faults.stage_fault == "stall";
  stage_fault_.stall_ms = cfg_.faults.stall_ms;
  if (!cfg_.outputs.overlay_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(cfg_.outputs.overlay_dir, ec);
    if (ec || !std::filesystem::is_directory(cfg_.outputs.overlay_dir)) {
      throw InputError(graph_file, "outputs.overlay_dir",
                       "expected a folder that can be created, got '" + cfg_.outputs.overlay_dir + "' (" + ec.message() + ")");
    }
  }
  build();
  if (cfg_.runtime.warm_up == "always" || (cfg_.runtime.warm_up == "live" && !cfg_.runtime.deterministic)) warmUp();
}

StereoGraph::~StereoGraph() {
  waitForAll();
  if (overlay_out_) overlay_out_->close();  // the queued overlays are written (a stalled disk: 2 s at most)
}

void StereoGraph::writeOverlay(const VerdictMsg& in) {
  const int64_t t0 = steadyNowNs();
  mon_.enter(Stage::Overlay);
  try {
    const cv::Mat img =
        terrain::drawOverlay(*in.left_rect, *in.grid, *in.verdict, rectifier_->geometry().K, in.R_level_rect);
    lz::io::writeImage(fmt::format("{}/overlay_{:06d}.png", cfg_.outputs.overlay_dir, in.hdr.seq), img);
  } catch (const std::exception&) {
    mon_.error(Stage::Overlay);
  }
  mon_.leave(Stage::Overlay, nsToMs(steadyNowNs() - t0));
}

void StereoGraph::waitForAll() {
  g_.wait_for_all();
}

void StereoGraph::warmUp() {
  mon_.warm_ups.fetch_add(1, std::memory_order_relaxed);
  // One pass of the heavy stages on a textured image of the calibrated size, before the first
  // frame: OpenCV's and TBB's first calls (thread start, buffers, tables) cost 30-100 ms at
  // 2208x1242, which the first real frames would otherwise pay against their deadline.
  const cv::Size size = rectifier_->geometry().size;
  cv::Mat raw(size, CV_8UC1);
  cv::RNG rng(7);
  rng.fill(raw, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(raw, raw, cv::Size(5, 5), 1.5);
  cv::Mat l, r;
  rectifier_->rectify(raw, raw, l, r);
  // A square about the image's centre, of half side `half` times the image's shorter side.
  const auto warm_box = [&](float half) {
    const float cx = 0.5f * static_cast<float>(size.width), cy = 0.5f * static_cast<float>(size.height);
    const float h = half * static_cast<float>(std::min(size.width, size.height));
    return std::vector<cv::Point2f>{{cx - h, cy - h}, {cx + h, cy - h}, {cx + h, cy + h}, {cx - h, cy + h}};
  };
  if (cfg_.fusion.cues != "mono") {
    if (region_) {
      region_->compute(l, r, {});
      // A box of 30% of the image's height and one of 15%: with region_max_box_px, the first is
      // matched scaled and the second at full resolution, so both matchers have had a first call.
      region_->compute(l, r, warm_box(0.15f));
      region_->compute(l, r, warm_box(0.075f));
    } else {
      banded_->compute(l, r, std::numeric_limits<double>::quiet_NaN());
    }
  }
  if (mono_cue_) {
    mono::HomographyCue scratch(cfg_.mono);  // the node's own cue keeps its (empty) state
    scratch.process(l, 0);
    const auto region = warm_box(0.15f);  // the region's grid and fit too, as from the second frame on
    scratch.process(l, 100'000'000, &region);
  }
}

std::string StereoGraph::noAttitudeReason(int64_t t_sensor_ns, const imu::AttitudeBuffer::Miss& why) const {
  using Kind = imu::AttitudeBuffer::Miss::Kind;
  const auto st = static_cast<ImuState>(imu_state_.load(std::memory_order_relaxed));
  if (st == ImuState::NonFinite) return "imu: no attitude (IMU samples not finite: NaN or Inf)";
  if (st == ImuState::NotIncreasing) return "imu: no attitude (IMU timestamps not increasing)";
  const auto ms = [](int64_t ns) { return static_cast<double>(ns) * 1e-6; };
  // The frame is newer than the newest sample (by a positive ns) or older (by a negative one).
  const auto since = [&](int64_t frame_minus_sample_ns) {
    if (frame_minus_sample_ns < 0) {
      return fmt::format("imu: no attitude (the IMU's time is {:.0f} ms ahead of the frame's)", ms(-frame_minus_sample_ns));
    }
    return fmt::format("imu: no attitude (no IMU sample for {:.0f} ms)", ms(frame_minus_sample_ns));
  };
  switch (why.kind) {
    case Kind::TooNew:
      return since(t_sensor_ns - why.before_ns);
    case Kind::TooOld:
      return since(t_sensor_ns - why.newest_ns);
    case Kind::Gap:
      return fmt::format("imu: no attitude (a {:.0f} ms gap in the IMU stream at the frame's time, over the {:.0f} ms "
                         "allowed)",
                         ms(why.after_ns - why.before_ns), cfg_.imu.attitude_tolerance_ms);
    case Kind::Empty:
    case Kind::None:
      break;
  }
  // Empty: none yet, or forgotten after the IMU clock went backwards.
  const int64_t last = imu_last_t_ns_.load(std::memory_order_relaxed);
  if (last == std::numeric_limits<int64_t>::min()) return "imu: no attitude (no IMU sample yet)";
  return since(t_sensor_ns - last);
}

double StereoGraph::heightAt(int64_t t_sensor_ns) const {
  const double h = band_hint_m_.load(std::memory_order_acquire);
  const int64_t t_h = height_t_ns_.load(std::memory_order_relaxed);
  if (std::llabs(t_sensor_ns - t_h) > kHeightMaxAgeNs) return std::numeric_limits<double>::quiet_NaN();
  return h;
}

std::vector<cv::Point2f> StereoGraph::footprintPolygon(const FrameHeader& hdr, double margin_m) const {
  const int64_t tol = msToNs(cfg_.imu.attitude_tolerance_ms);
  const auto q = attitude_.at(hdr.t_sensor_ns, tol, tol);
  const double h = hdr.footprint_height_m;
  if (!q || !std::isfinite(h)) return {};
  return terrain::footprintRegion(rectifier_->geometry().K, levelFromRect(*q, R_cam0_rect_), h,
                                  0.5 * cfg_.footprint.size_m + margin_m);
}

void StereoGraph::build() {
  frame_in_ = std::make_unique<FrameIn>(g_, unlimited,
                                        [](const continue_msg&, FrameIn::gateway_type&) {});

  rectify_ = std::make_unique<tbb::flow::function_node<StereoFrame, RectifiedMsg>>(
      g_, unlimited, [this](const StereoFrame& f) {
        mon_.enterGraph();
        RectifiedMsg m;
        m.hdr = headerOf(f);
        m.hdr.footprint_height_m = heightAt(f.t_sensor_ns);
        runStage(stage_fault_, mon_, deadline_ns_, Stage::Rectify, m, [&](RectifiedMsg& out) {
          if (!f.left || !f.right || f.left->empty() || f.right->empty()) throw std::runtime_error("empty image");
          auto l = std::make_shared<cv::Mat>(), r = std::make_shared<cv::Mat>();
          rectifier_->rectify(*f.left, *f.right, *l, *r);
          out.left_rect = std::move(l);
          out.right_rect = std::move(r);
        });
        return m;
      });

  match_ = std::make_unique<tbb::flow::function_node<RectifiedMsg, DisparityMsg>>(
      g_, serial, [this](const RectifiedMsg& in) {
        DisparityMsg m;
        m.hdr = in.hdr;
        m.left_rect = in.left_rect;
        runStage(stage_fault_, mon_, deadline_ns_, Stage::Match, m, [&](DisparityMsg& out) {
          // The critical branch: its loops are published for the homography to help with.
          const lz::LoopPriorityScope priority(stereo_first_ ? lz::LoopPriority::kHigh : lz::LoopPriority::kNormal);
          // Band hint: the footprint height known when this frame was rectified, else the
          // autopilot's altitude (mavlink.altitude_hint), else the source's altitude (sim, replay).
          double hint = std::numeric_limits<double>::quiet_NaN();
          if (cfg_.matcher.band.enabled) {
            hint = in.hdr.footprint_height_m;
            if (!std::isfinite(hint) && altitude_hint_) hint = altitude_hint_(in.hdr.t_sensor_ns);
            if (!std::isfinite(hint)) hint = in.hdr.truth.altitude_m;
            hint *= cfg_.matcher.band_hint_scale;
          }
          // The sliding search window (matcher.search_window_px) from the footprint height known
          // when this frame was rectified, else the autopilot's altitude; none known: the range's
          // first window (the top of a descent), until a frame places the ground.
          stereo::DisparityBand window;
          const stereo::DisparityBand* win = nullptr;
          if (cfg_.matcher.slides()) {
            double h = in.hdr.footprint_height_m;
            if (!std::isfinite(h) && altitude_hint_) h = altitude_hint_(in.hdr.t_sensor_ns);
            const auto& geom = rectifier_->geometry();
            window = stereo::chooseSearchWindow(h, geom.K(0, 0) * geom.baseline_m, cfg_.matcher.matcher,
                                                cfg_.matcher.search_window_px);
            win = &window;
          }
          // The banded match (the full range when the band is off or cannot be used), counted.
          auto banded = [&](const cv::Mat& l, const cv::Mat& r) {
            auto b = banded_->compute(l, r, hint);
            if (b.banded) mon_.band_frames.fetch_add(1, std::memory_order_relaxed);
            if (b.fell_back) mon_.band_fallbacks.fetch_add(1, std::memory_order_relaxed);
            return std::move(b.disparity);
          };
          if (region_) {
            // The footprint region from the height in the frame's header and its attitude, as the
            // homography node's; unknown (the first frames) = the coarse pass alone. Close to the
            // ground, the coarse pass alone (region_close_min_box_px), or the whole image at full
            // resolution (the region covers most of it): on the altitude's disparity band, when the
            // band is on.
            stereo::RegionMatch::WholeImage whole;
            if (cfg_.matcher.band.enabled) whole = banded;
            auto res = region_->compute(*in.left_rect, *in.right_rect,
                                        footprintPolygon(in.hdr, cfg_.matcher.region.margin_m), whole, win);
            if (res.used_region) {
              mon_.region_frames.fetch_add(1, std::memory_order_relaxed);
              if (res.fine_scale < 1.0) mon_.region_scaled_frames.fetch_add(1, std::memory_order_relaxed);
              mon_.region_scale_ppm.fetch_add(static_cast<uint64_t>(std::lround(1e6 * res.fine_scale)),
                                              std::memory_order_relaxed);
              mon_.region_share_ppm.fetch_add(
                  static_cast<uint64_t>(1e6 * res.region.area() / std::max(1, in.left_rect->rows * in.left_rect->cols)),
                  std::memory_order_relaxed);
            }
            if (res.coarse_only) mon_.region_bootstrap_frames.fetch_add(1, std::memory_order_relaxed);
            if (res.close) mon_.region_close_frames.fetch_add(1, std::memory_order_relaxed);
            out.coarse_only = res.coarse_only;
            out.disparity = std::make_shared<const stereo::Disparity>(std::move(res.disparity));
          } else if (win) {
            stereo::Disparity d = matcher_->computeWindow(*in.left_rect, *in.right_rect, win->min_disp, win->num_disp);
            stereo::setSearchRange(d, stereo::withRange(cfg_.matcher.matcher, *win));
            out.disparity = std::make_shared<const stereo::Disparity>(std::move(d));
          } else {
            out.disparity = std::make_shared<const stereo::Disparity>(banded(*in.left_rect, *in.right_rect));
          }
          if (cfg_.matcher.inject_delay_ms > 0) {
            std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int64_t>(cfg_.matcher.inject_delay_ms * 1000)));
          }
        });
        return m;
      });

  cloud_node_ = std::make_unique<tbb::flow::function_node<DisparityMsg, CloudMsg>>(
      g_, unlimited, [this](const DisparityMsg& in) {
        CloudMsg m;
        m.hdr = in.hdr;
        m.left_rect = in.left_rect;
        m.coarse_only = in.coarse_only;
        // A coarse-only frame runs even when late: it is the one that learns the height (cheap).
        runStage(stage_fault_, mon_, in.coarse_only ? 0 : deadline_ns_, Stage::Cloud, m, [&](CloudMsg& out) {
          const int64_t tol = msToNs(cfg_.imu.attitude_tolerance_ms);
          imu::AttitudeBuffer::Miss why;
          const auto q = attitude_.at(in.hdr.t_sensor_ns, tol, tol, why);
          if (!q) {  // no attitude: the decision will be UNKNOWN, saying why
            out.attitude_why = noAttitudeReason(in.hdr.t_sensor_ns, why);
            return;
          }
          out.attitude_ok = true;
          out.R_level_rect = levelFromRect(*q, R_cam0_rect_);
          out.cloud = std::make_shared<const terrain::PointCloud>(cloud_->build(*in.disparity, out.R_level_rect));
        });
        return m;
      });

  grid_node_ = std::make_unique<tbb::flow::function_node<CloudMsg, VerdictMsg>>(
      g_, unlimited, [this](const CloudMsg& in) {
        VerdictMsg m;
        m.hdr = in.hdr;
        m.left_rect = in.left_rect;
        m.R_level_rect = in.R_level_rect;
        m.attitude_ok = in.attitude_ok;
        m.attitude_why = in.attitude_why;
        // The height for the next frames' band and regions: this frame's, NaN if it had no attitude
        // or no footprint points; a frame skipped upstream (expired, failed) leaves the last one.
        if (in.hdr.error.empty()) {
          std::lock_guard<std::mutex> lock(height_mu_);
          if (in.hdr.t_sensor_ns >= height_t_ns_.load(std::memory_order_relaxed)) {
            height_t_ns_.store(in.hdr.t_sensor_ns, std::memory_order_relaxed);
            band_hint_m_.store(in.cloud ? in.cloud->footprint_median_height_m : std::numeric_limits<double>::quiet_NaN(),
                               std::memory_order_release);
          }
        }
        runStage(stage_fault_, mon_, in.coarse_only ? 0 : deadline_ns_, Stage::Grid, m, [&](VerdictMsg& out) {
          if (!in.cloud) return;
          auto grid = std::make_shared<const terrain::GridResult>(grid_->evaluate(*in.cloud));
          const auto& geom = rectifier_->geometry();
          terrain::StereoVerdict v = terrain::evaluateFootprint(
              *grid, cfg_.footprint, stereo::measurableView(geom, cfg_.matcher.matcher, in.R_level_rect),
              stereo::depthNoise(geom, cfg_.matcher.matcher, *in.cloud));
          // Ground nearer or farther than this frame's search could see: UNKNOWN naming the range,
          // never a slope or a step read off clamped disparities.
          const terrain::RangeLimit lim = terrain::limitToSearchRange(
              v, *grid, *in.cloud, cfg_.footprint, geom.K(0, 0) * geom.baseline_m, in.hdr.footprint_height_m);
          if (lim.applied) {
            mon_.range_unknown_frames.fetch_add(1, std::memory_order_relaxed);
            // The footprint's points could not place the ground: the range's end stands for the
            // next frames' height (not a median of mismatches), so they name the range too.
            if (std::isfinite(lim.implied_height_m)) {
              std::lock_guard<std::mutex> lock(height_mu_);  // unless a newer frame has published since
              if (height_t_ns_.load(std::memory_order_relaxed) == in.hdr.t_sensor_ns) {
                band_hint_m_.store(lim.implied_height_m, std::memory_order_release);
              }
            }
          }
          if (in.coarse_only) {
            // The height for the next frame's region comes from this frame; its coarse map does not
            // vouch for the footprint.
            v.safety = terrain::CellSafety::Unknown;
            v.resolving = false;
            v.reason = "bootstrap: no height yet, coarse match only (matcher.region)";
          }
          out.verdict = std::make_shared<const terrain::StereoVerdict>(std::move(v));
          out.height_m = in.cloud->footprint_median_height_m;
          out.grid = std::move(grid);
        });
        return m;
      });

  homography_ = std::make_unique<tbb::flow::function_node<RectifiedMsg, MonoMsg>>(
      g_, serial, [this](const RectifiedMsg& in) {
        MonoMsg m;
        m.hdr = in.hdr;
        runStage(stage_fault_, mon_, deadline_ns_, Stage::Homography, m, [&](MonoMsg& out) {
          // The shorter branch: between its chunks it runs what is left of the match's loops.
          const lz::LoopPriorityScope priority(stereo_first_ ? lz::LoopPriority::kYield : lz::LoopPriority::kNormal);
          // The footprint region: the camera height in the frame's header (found before this frame
          // was rectified, as the match's) and this frame's attitude.
          std::vector<cv::Point2f> region;
          if (cfg_.fusion.mono_region == "footprint") {
            region = footprintPolygon(in.hdr, cfg_.fusion.mono_region_margin_m);
          }
          auto r = std::make_shared<mono::HomographyResult>(
              mono_cue_->process(*in.left_rect, in.hdr.t_sensor_ns, region.empty() ? nullptr : &region));
          if (r->tracking_ran) {
            mon_.mono_runs.fetch_add(1, std::memory_order_relaxed);
            mon_.mono_points.fetch_add(static_cast<uint64_t>(r->grid_points), std::memory_order_relaxed);
            if (static_cast<size_t>(r->grid_points) < mono_cue_->gridPoints().size()) {
              mon_.mono_region_frames.fetch_add(1, std::memory_order_relaxed);
            }
            if (r->region_step_px > cfg_.mono.grid_step_px) {
              mon_.mono_region_thinned.fetch_add(1, std::memory_order_relaxed);
            }
          }
          mono_valid_run_ = r->valid ? mono_valid_run_ + 1 : 0;
          out.valid_run = mono_valid_run_;
          out.result = std::move(r);
        });
        if (!m.hdr.error.empty()) mono_valid_run_ = 0;
        return m;
      });

  decide_ = std::make_unique<tbb::flow::function_node<Joined, DecisionMsg>>(
      g_, unlimited, [this](const Joined& joined) {
        const VerdictMsg& st = std::get<0>(joined);
        const MonoMsg& mo = std::get<1>(joined);
        const bool stereo_on = cfg_.fusion.cues != "mono";
        DecisionMsg m;
        m.hdr = stereo_on ? st.hdr : mo.hdr;
        const int64_t t0 = steadyNowNs(), cpu0 = threadCpuNs();
        mon_.enter(Stage::Decide);
        fusion::FusionInput fin;
        fin.stereo = st.verdict.get();
        fin.attitude_ok = st.attitude_ok;
        fin.attitude_why = st.attitude_why;
        fin.stereo_error = st.hdr.error;
        fin.mono = mo.result.get();
        fin.mono_valid_frames = mo.valid_run;
        fin.mono_error = mo.hdr.error;
        fin.stereo_height_m = st.height_m;
        const int64_t t_frame = m.hdr.t_sensor_ns;
        {
          std::lock_guard<std::mutex> lock(hold_mu_);
          fin.nonrigid_held_s = nonrigid_since_ns_ >= 0 && t_frame >= nonrigid_since_ns_
                                    ? static_cast<double>(t_frame - nonrigid_since_ns_) * 1e-9
                                    : 0.0;
          fin.nonrigid_peak_px = nonrigid_since_ns_ >= 0 ? nonrigid_peak_px_ : 0.0;
          fin.resolving_from_height_m = resolving_from_height_m_;
        }
        try {
          const fusion::FusedDecision d = fusion::fuse(fin, cfg_.fusion);
          m.decision = d.decision;
          m.reason = d.reason;
          m.hold = d.hold;
          m.resolving = d.resolving;
          if (cfg_.fusion.cues == "both") {
            fusion::FusionConfig alone = cfg_.fusion;
            alone.cues = "stereo";
            const fusion::FusedDecision s = fusion::fuse(fin, alone);
            m.stereo_alone = {true, s.decision, s.reason, s.resolving};
            alone.cues = "mono";
            alone.mono_region = "image";
            const fusion::FusedDecision o = fusion::fuse(fin, alone);
            m.mono_alone = {true, o.decision, o.reason, o.resolving};
          }
          std::lock_guard<std::mutex> lock(hold_mu_);
          if (t_frame >= hold_last_t_ns_) {  // frames may reach decide out of order; the newest rules
            hold_last_t_ns_ = t_frame;
            resolving_from_height_m_ = fusion::nextResolvingFrom(resolving_from_height_m_, fin.stereo, st.height_m);
            if (!d.mono_nonrigid) {
              nonrigid_since_ns_ = -1;
              nonrigid_peak_px_ = 0.0;
            } else {
              if (nonrigid_since_ns_ < 0) nonrigid_since_ns_ = t_frame;
              if (std::isfinite(d.mono_error_px)) nonrigid_peak_px_ = std::max(nonrigid_peak_px_, d.mono_error_px);
            }
          }
        } catch (...) {
          m.decision = Decision::Unknown;  // fail safe
          m.reason = "error: decide";
          mon_.error(Stage::Decide);
        }
        if (st.verdict) {
          m.slope_deg = st.verdict->worst_slope_deg;
          m.roughness_m = st.verdict->worst_roughness_m;
          m.coverage = st.verdict->min_coverage;
        }
        m.height_m = st.height_m;
        if (mo.result) {
          m.homography_error_px = mo.result->e_filtered_px;
          if (mo.result->region_valid) m.homography_error_footprint_px = mo.result->e_region_filtered_px;
          m.tracked_fraction = mo.result->tracked_fraction;
        }
        mon_.leave(Stage::Decide, t0, steadyNowNs(), nsToMs(threadCpuNs() - cpu0), static_cast<int64_t>(m.hdr.seq));
        return m;
      });

  sink_node_ = std::make_unique<tbb::flow::function_node<DecisionMsg, continue_msg>>(
      g_, serial, [this](const DecisionMsg& in) {
        const int64_t t0 = steadyNowNs(), cpu0 = threadCpuNs();
        mon_.enter(Stage::Sink);
        try {
          sink_.complete(in);
        } catch (...) {
          mon_.error(Stage::Sink);  // a failing writer must not leak the frame's limiter slot
        }
        mon_.leaveGraph();
        admission_->release();
        mon_.leave(Stage::Sink, t0, steadyNowNs(), nsToMs(threadCpuNs() - cpu0), static_cast<int64_t>(in.hdr.seq));
        return continue_msg();
      });

  if (!cfg_.outputs.overlay_dir.empty() && !cfg_.runtime.deterministic) {
    overlay_out_ = std::make_unique<OutputThread<VerdictMsg>>("overlay", kOverlayQueue, [this](VerdictMsg& in, uint64_t) {
      writeOverlay(in);
      return true;
    });
  }
  overlay_ = std::make_unique<tbb::flow::function_node<VerdictMsg, continue_msg, tbb::flow::rejecting>>(
      g_, serial, [this](const VerdictMsg& in) {
        if (cfg_.outputs.overlay_dir.empty() || !in.grid || !in.verdict || !in.left_rect) return continue_msg();
        if (overlay_count_.fetch_add(1) % static_cast<uint64_t>(cfg_.outputs.overlay_every) != 0) {
          return continue_msg();
        }
        if (overlay_out_) {
          overlay_out_->push(in);  // the shared images only: the drawing and the disk are the thread's
        } else {
          writeOverlay(in);
        }
        return continue_msg();
      });


  const std::string& cues = cfg_.fusion.cues;
  tbb::flow::make_edge(*frame_in_, *rectify_);
  // The homography's edge is made before the match's on purpose. When rectify's output reaches two
  // successors, oneTBB spawns the task of the earlier-registered one (to be stolen) and runs the
  // later one's next on the same thread (broadcast_cache::try_put_task and combine_tasks in
  // oneapi/tbb/flow_graph.h). So the thread that rectified goes straight on with the critical branch,
  // match -> cloud -> grid, and the homography waits for the other worker: when that worker came
  // late (a vCPU preempted), the match had waited behind the whole homography, 3.6 ms in the worst
  // frames (Runtime.RectifyThreadGoesOnWithTheMatch).
  if (cues != "stereo") tbb::flow::make_edge(*rectify_, *homography_);
  if (cues != "mono") {
    tbb::flow::make_edge(*rectify_, *match_);
    tbb::flow::make_edge(*match_, *cloud_node_);
    tbb::flow::make_edge(*cloud_node_, *grid_node_);
    if (!cfg_.outputs.overlay_dir.empty()) tbb::flow::make_edge(*grid_node_, *overlay_);
  }
  if (cues == "both") {
    join_ = std::make_unique<tbb::flow::join_node<Joined, tbb::flow::key_matching<uint64_t>>>(
        g_, [](const VerdictMsg& v) { return v.hdr.seq; }, [](const MonoMsg& m) { return m.hdr.seq; });
    tbb::flow::make_edge(*grid_node_, tbb::flow::input_port<0>(*join_));
    tbb::flow::make_edge(*homography_, tbb::flow::input_port<1>(*join_));
    tbb::flow::make_edge(*join_, *decide_);
  } else if (cues == "stereo") {
    stereo_alone_ = std::make_unique<tbb::flow::function_node<VerdictMsg, Joined>>(
        g_, unlimited, [](const VerdictMsg& v) {
          return Joined(v, MonoMsg{v.hdr, nullptr, 0});
        });
    tbb::flow::make_edge(*grid_node_, *stereo_alone_);
    tbb::flow::make_edge(*stereo_alone_, *decide_);
  } else {
    mono_alone_ = std::make_unique<tbb::flow::function_node<MonoMsg, Joined>>(g_, unlimited, [](const MonoMsg& m) {
      VerdictMsg v;
      v.hdr = m.hdr;
      return Joined(std::move(v), m);
    });
    tbb::flow::make_edge(*homography_, *mono_alone_);
    tbb::flow::make_edge(*mono_alone_, *decide_);
    mon_.setPredecessor(Stage::Decide, Stage::Homography);
  }
  tbb::flow::make_edge(*decide_, *sink_node_);

  admission_ = std::make_unique<FrameAdmission>(cfg_.runtime.max_in_flight, sink_, mon_,
                                                [this](const StereoFrame& f) {
                                                  frame_in_->gateway().try_put(f);
                                                });
}

void StereoGraph::submitImu(const ImuSample& s) {
  // The filter runs here, on the caller's thread (microseconds a sample), so a frame's attitude is
  // known before the frame enters the graph: as a graph node it queued behind busy workers.
  mon_.imu_samples.fetch_add(1);
  const std::lock_guard<std::mutex> lock(imu_mu_);
  const int64_t t0 = steadyNowNs();
  mon_.enter(Stage::Imu);
  // Classify before the filter (it rejects silently) so that the decisions can say why there is no
  // attitude, and restart on a clock that went back (a replay's, a camera's reset).
  ImuState st = ImuState::Ok;
  if (!s.gyro_rad_s.allFinite() || !s.accel_mps2.allFinite()) {
    st = ImuState::NonFinite;
    mon_.imu_nonfinite.fetch_add(1, std::memory_order_relaxed);
  } else if (madgwick_.initialized() && s.t_ns < madgwick_.lastTimeNs() - kImuClockResetNs) {
    mon_.imu_clock_resets.fetch_add(1, std::memory_order_relaxed);
    madgwick_.reset();
    attitude_.reset();
  } else if (madgwick_.initialized() && s.t_ns <= madgwick_.lastTimeNs()) {
    st = ImuState::NotIncreasing;
    mon_.imu_not_increasing.fetch_add(1, std::memory_order_relaxed);
  } else if (madgwick_.initialized() &&
             s.t_ns - madgwick_.lastTimeNs() > static_cast<int64_t>(cfg_.imu.madgwick.max_dt_s * 1e9)) {
    mon_.imu_time_jumps.fetch_add(1, std::memory_order_relaxed);
  }
  if (st == ImuState::Ok && madgwick_.update(s)) attitude_.push(s.t_ns, madgwick_.q_world_body());
  imu_state_.store(static_cast<int>(st), std::memory_order_relaxed);
  if (st == ImuState::Ok) imu_last_t_ns_.store(s.t_ns, std::memory_order_relaxed);
  mon_.leave(Stage::Imu, nsToMs(steadyNowNs() - t0));
}

void StereoGraph::submitAttitude(int64_t t_ns, const Eigen::Quaterniond& q_world_imu) {
  mon_.imu_samples.fetch_add(1);
  if (!q_world_imu.coeffs().allFinite()) {
    imu_state_.store(static_cast<int>(ImuState::NonFinite), std::memory_order_relaxed);
    return;
  }
  const int64_t last = imu_last_t_ns_.load(std::memory_order_relaxed);
  if (last != std::numeric_limits<int64_t>::min() && t_ns < last - kImuClockResetNs) {
    // The autopilot rebooted or its clock was re-synced: start the attitude again, as the IMU node does.
    mon_.imu_clock_resets.fetch_add(1, std::memory_order_relaxed);
    attitude_.reset();
  } else if (t_ns <= last) {
    mon_.imu_not_increasing.fetch_add(1, std::memory_order_relaxed);
    imu_state_.store(static_cast<int>(ImuState::NotIncreasing), std::memory_order_relaxed);
    return;
  }
  attitude_.push(t_ns, q_world_imu);
  imu_last_t_ns_.store(t_ns, std::memory_order_relaxed);
  imu_state_.store(static_cast<int>(ImuState::Ok), std::memory_order_relaxed);
}

void StereoGraph::setAltitudeHint(std::function<double(int64_t)> hint_m) { altitude_hint_ = std::move(hint_m); }

}  // namespace lz::pipeline

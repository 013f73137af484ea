// Per-stage benchmarks of the pipeline (issue 7) at 640x480, 1280x720 and 2208x1242 (ZED 2K), on a
// simulated stereo pair (the default textured flat ground, hovering at 3 m, the rig's distortion and
// misalignment), rendered once per resolution outside the timed loops. The focal length scales with
// the width (700 px at 1280) so every resolution sees the same field of view.
//   BM_Rectify      Rectifier::rectify, left + right remap (parallel_lr as the graph; x_serial = the
//                   same with parallel_lr off, timed in the same iterations, / this)
//   BM_Match        each matcher (bm, bm_wls_lrc, sgbm, sgbm_wls_lrc), 64 disparities, the graph's
//                   other defaults; x_bm = this / plain BM, timed in the same iterations
//   BM_MatchBeside  BlockMatcher (striped) with one homography started beside it on another thread, as
//                   the graph's two branches start together after rectify: the whole image, a region
//                   crop (the middle 40% x 55%) and the 1/2-resolution coarse pass. Time = the match;
//                   x_plain = this / one plain cv::StereoBM call with the same settings (OpenCV's own
//                   striping) in the same iterations; x_plain_both = the same for the time until both
//                   the match and the homography are done (the frame's branch time)
//   BM_Madgwick     the imu node for one frame interval (10 samples at 200 Hz / 20 fps): MadgwickFilter
//                   update + AttitudeBuffer push per sample (resolution-independent)
//   BM_CloudGravity the cloud node: attitude lookup, R_level_rect = levelFromRect, CloudBuilder::build
//   BM_GridPlaneFit the grid node: TerrainGrid::evaluate (a CellPlaneFit per 0.5 m cell) + evaluateFootprint
//   BM_Homography   the homography node: footprintRegion + HomographyCue::process (least squares,
//                   20 px grid, footprint region), on two successive frames fed alternately
//   BM_Fuse         fusion::fuse() on this resolution's stereo verdict and homography result (one call;
//                   the decide node makes three: fused, stereo alone, mono alone)
// Counters: Mpx = image megapixels per second; points = cloud points; valid = valid disparity share.
// Run: build/perf/lz_stages_bench --benchmark_min_time=0.2 [--benchmark_filter=BM_Match]
#include <benchmark/benchmark.h>

#include <condition_variable>
#include <mutex>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include <chrono>
#include <map>
#include <memory>
#include <utility>

#include "lz/core/geometry.hpp"
#include "lz/fusion/fusion_rules.hpp"
#include "lz/imu/attitude_buffer.hpp"
#include "lz/imu/madgwick_filter.hpp"
#include "lz/mono/homography_cue.hpp"
#include "lz/sim/simulator.hpp"
#include "lz/stereo/cloud_builder.hpp"
#include "lz/stereo/block_matcher.hpp"
#include "lz/stereo/matcher.hpp"
#include "lz/stereo/region_match.hpp"
#include "lz/stereo/rectifier.hpp"
#include "lz/terrain/footprint.hpp"
#include "lz/terrain/footprint_region.hpp"
#include "lz/terrain/terrain_grid.hpp"

namespace {

constexpr int kDisparities = 64;
constexpr double kAltitudeM = 3.0;  // 64 disparities reach down to 2.3 m at 2208x1242

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

lz::stereo::MatcherConfig matcherConfig(const std::string& type) {
  lz::stereo::MatcherConfig m;
  m.type = type;
  m.num_disparities = kDisparities;
  return m;
}

/// Everything a stage needs at one resolution, built once: each stage's input is the previous
/// stage's real output on the same frame.
struct Scene {
  int w = 0, h = 0;
  std::unique_ptr<lz::sim::Simulator> sim;
  lz::sim::SimFrame f0, f1;                    // two successive frames
  std::unique_ptr<lz::stereo::Rectifier> rect;
  cv::Mat l0, r0, l1, r1;                      // rectified
  Eigen::Matrix3d R_cam0_rect, R_level_rect;
  std::vector<lz::ImuSample> imu_before;       // samples up to f0
  std::vector<lz::ImuSample> imu_between;      // samples in (f0, f1]
  lz::stereo::Disparity disp;                  // BM, 64 disparities, of f0
  lz::terrain::PointCloud cloud;
  lz::terrain::GridResult grid;
  lz::terrain::StereoVerdict verdict;
  std::vector<cv::Point2f> region;             // the footprint (+ 0.1 m) in the f0 image
  lz::mono::HomographyResult mono;             // of f1 against f0

  Scene(int width, int height) : w(width), h(height) {
    lz::sim::SimConfig cfg;
    cfg.rig.width = w;
    cfg.rig.height = h;
    cfg.rig.focal_px = 700.0 * w / 1280.0;
    cfg.trajectory.start_alt_m = kAltitudeM;
    cfg.trajectory.end_alt_m = kAltitudeM;
    sim = std::make_unique<lz::sim::Simulator>(cfg);
    f0 = sim->renderFrame(10);
    f1 = sim->renderFrame(11);
    rect = std::make_unique<lz::stereo::Rectifier>(sim->calibration());
    rect->rectify(f0.left, f0.right, l0, r0);
    rect->rectify(f1.left, f1.right, l1, r1);
    R_cam0_rect = rect->geometry().R_cam0_rect();
    for (const auto& s : sim->imu()) {
      if (s.t_ns <= f0.t_ns) imu_before.push_back(s);
      else if (s.t_ns <= f1.t_ns) imu_between.push_back(s);
    }
    lz::imu::MadgwickFilter mf;
    for (const auto& s : imu_before) mf.update(s);
    R_level_rect = lz::levelFromRect(mf.q_world_body(), R_cam0_rect);
    disp = lz::stereo::makeMatcher(matcherConfig("bm"))->compute(l0, r0);
    cloud = lz::stereo::CloudBuilder(rect->geometry(), lz::stereo::CloudConfig{}).build(disp, R_level_rect);
    grid = lz::terrain::TerrainGrid(lz::terrain::GridConfig{}).evaluate(cloud);
    verdict = lz::terrain::evaluateFootprint(grid, lz::terrain::FootprintConfig{});
    region = lz::terrain::footprintRegion(rect->geometry().K, R_level_rect, cloud.footprint_median_height_m, 0.6);
    lz::mono::HomographyCue cue;
    cue.process(l0, f0.t_ns);
    mono = cue.process(l1, f1.t_ns, &region);
  }
  double pixels() const { return static_cast<double>(w) * h; }
};

Scene& sceneAt(int w, int h) {
  static std::map<std::pair<int, int>, std::unique_ptr<Scene>> cache;
  auto& s = cache[{w, h}];
  if (!s) s = std::make_unique<Scene>(w, h);
  return *s;
}

Scene& sceneOf(const benchmark::State& st) { return sceneAt(static_cast<int>(st.range(0)), static_cast<int>(st.range(1))); }

void setPixelRate(benchmark::State& st, const Scene& s) {
  st.counters["Mpx"] = benchmark::Counter(s.pixels() * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}

double validShare(const lz::stereo::Disparity& d) {
  return d.valid.empty() ? 0.0 : static_cast<double>(cv::countNonZero(d.valid)) / static_cast<double>(d.valid.total());
}

void BM_Rectify(benchmark::State& st) {
  Scene& s = sceneOf(st);
  lz::stereo::RectifyConfig serial_cfg;
  serial_cfg.parallel_lr = false;
  const lz::stereo::Rectifier serial(s.sim->calibration(), serial_cfg);  // the reference
  cv::Mat l, r, ls, rs;
  s.rect->rectify(s.f0.left, s.f0.right, l, r);  // warm-up: output buffers allocated
  serial.rectify(s.f0.left, s.f0.right, ls, rs);
  double t_this = 0, t_ref = 0;
  for (auto _ : st) {
    const auto t0 = Clock::now();
    s.rect->rectify(s.f0.left, s.f0.right, l, r);
    benchmark::DoNotOptimize(l.data);
    benchmark::DoNotOptimize(r.data);
    t_this += secondsSince(t0);
    st.PauseTiming();
    const auto t1 = Clock::now();
    serial.rectify(s.f0.left, s.f0.right, ls, rs);
    benchmark::DoNotOptimize(ls.data);
    t_ref += secondsSince(t1);
    st.ResumeTiming();
  }
  setPixelRate(st, s);
  st.counters["x_serial"] = t_this > 0 ? t_ref / t_this : 0.0;
  st.SetLabel("parallel_lr");
}

const char* const kMatchers[] = {"bm", "bm_wls_lrc", "sgbm", "sgbm_wls_lrc", "elas"};

void BM_Match(benchmark::State& st) {
  Scene& s = sceneOf(st);
  const std::string type = kMatchers[st.range(2)];
  auto matcher = lz::stereo::makeMatcher(matcherConfig(type));
  auto reference = type == "bm" ? nullptr : lz::stereo::makeMatcher(matcherConfig("bm"));
  // Warm-up outside the timed loop: the first compute() allocates the matchers' buffers (tens of
  // MB at 2208x1242), which would otherwise land in the few timed iterations of the large sizes.
  lz::stereo::Disparity d = matcher->compute(s.l0, s.r0);
  if (reference) benchmark::DoNotOptimize(reference->compute(s.l0, s.r0).disp_px.data);
  double t_this = 0, t_ref = 0;
  for (auto _ : st) {
    const auto t0 = Clock::now();
    d = matcher->compute(s.l0, s.r0);
    benchmark::DoNotOptimize(d.disp_px.data);
    t_this += secondsSince(t0);
    if (reference) {
      st.PauseTiming();
      const auto t1 = Clock::now();
      const auto dr = reference->compute(s.l0, s.r0);
      benchmark::DoNotOptimize(dr.disp_px.data);
      t_ref += secondsSince(t1);
      st.ResumeTiming();
    }
  }
  setPixelRate(st, s);
  st.counters["valid"] = validShare(d);
  st.counters["x_bm"] = reference ? (t_ref > 0 ? t_this / t_ref : 0.0) : 1.0;
  st.SetLabel(type + ", " + std::to_string(kDisparities) + " disparities");
}

void BM_MatchBeside(benchmark::State& st) {
  Scene& s = sceneOf(st);
  const int input = static_cast<int>(st.range(2));  // 0 whole image, 1 region crop, 2 coarse pass
  lz::stereo::MatcherConfig cfg = matcherConfig("bm");
  cv::Mat l = s.l0, r = s.r0;
  if (input == 1) {
    const cv::Rect crop(static_cast<int>(0.3 * s.w), static_cast<int>(0.225 * s.h), static_cast<int>(0.4 * s.w),
                        static_cast<int>(0.55 * s.h));
    l = s.l0(crop);
    r = s.r0(crop);
  } else if (input == 2) {
    cv::resize(s.l0, l, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    cv::resize(s.r0, r, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    cfg = lz::stereo::coarseMatcherConfig(cfg, 2);
  }
  lz::stereo::BlockMatcher striped(cfg);
  auto plain = cv::StereoBM::create(cfg.num_disparities, cfg.block_size);
  plain->setMinDisparity(cfg.min_disparity);
  plain->setTextureThreshold(cfg.texture_threshold);
  plain->setUniquenessRatio(cfg.uniqueness_ratio);
  plain->setSpeckleWindowSize(cfg.speckle_window);
  plain->setSpeckleRange(cfg.speckle_range);
  plain->setPreFilterCap(cfg.pre_filter_cap);
  plain->setDisp12MaxDiff(cfg.disp12_max_diff);
  cv::Mat raw;
  lz::stereo::Disparity d = striped.compute(l, r);  // warm-up: buffers
  plain->compute(l, r, raw);
  // The homography branch, as the graph runs it: one frame's homography on another thread, started
  // with each match (both branches start when rectify is done).
  std::mutex mu;
  std::condition_variable cv_go, cv_done;
  int go = 0, done = 0;
  bool stop = false;
  std::thread load([&] {
    lz::mono::HomographyCue cue;
    int64_t t_ns = s.f0.t_ns;
    bool second = false;
    for (int n = 1;; ++n) {
      {
        std::unique_lock<std::mutex> lock(mu);
        cv_go.wait(lock, [&] { return stop || go >= n; });
        if (stop) return;
      }
      t_ns += 50'000'000;
      benchmark::DoNotOptimize(cue.process(second ? s.l1 : s.l0, t_ns, &s.region).e_px);
      second = !second;
      std::lock_guard<std::mutex> lock(mu);
      done = n;
      cv_done.notify_all();
    }
  });
  int frames = 0;
  // One frame: start the homography, match, wait for the homography. Returns {match s, both s}.
  auto frame = [&](auto&& match) {
    const auto t0 = Clock::now();
    {
      std::lock_guard<std::mutex> lock(mu);
      go = ++frames;
    }
    cv_go.notify_all();
    match();
    const double t_match = secondsSince(t0);
    std::unique_lock<std::mutex> lock(mu);
    cv_done.wait(lock, [&] { return done >= frames; });
    return std::pair{t_match, secondsSince(t0)};
  };
  double t_striped = 0, t_plain = 0, t_striped_both = 0, t_plain_both = 0;
  for (auto _ : st) {
    const auto a = frame([&] {
      d = striped.compute(l, r);
      benchmark::DoNotOptimize(d.disp_px.data);
    });
    t_striped += a.first;
    t_striped_both += a.second;
    st.PauseTiming();
    const auto b = frame([&] {
      plain->compute(l, r, raw);
      benchmark::DoNotOptimize(raw.data);
    });
    t_plain += b.first;
    t_plain_both += b.second;
    st.ResumeTiming();
  }
  {
    std::lock_guard<std::mutex> lock(mu);
    stop = true;
  }
  cv_go.notify_all();
  load.join();
  st.counters["x_plain_both"] = t_plain_both > 0 ? t_striped_both / t_plain_both : 0.0;
  st.counters["valid"] = validShare(d);
  st.counters["stripes"] = lz::stereo::BlockMatcher::stripesFor(l.rows);
  st.counters["x_plain"] = t_plain > 0 ? t_striped / t_plain : 0.0;
  st.SetLabel(std::string(input == 0 ? "whole image" : input == 1 ? "region crop" : "coarse pass") + " " +
              std::to_string(l.cols) + "x" + std::to_string(l.rows) + ", beside the homography");
}

void BM_Madgwick(benchmark::State& st) {
  Scene& s = sceneAt(1280, 720);  // the IMU stream does not depend on the image size
  lz::imu::MadgwickFilter warm;
  for (const auto& smp : s.imu_before) warm.update(smp);
  for (auto _ : st) {
    lz::imu::MadgwickFilter mf = warm;
    lz::imu::AttitudeBuffer buf(64);
    for (const auto& smp : s.imu_between) {
      if (mf.update(smp)) buf.push(smp.t_ns, mf.q_world_body());
    }
    benchmark::DoNotOptimize(buf.newestTimeNs());
  }
  st.counters["samples"] = static_cast<double>(s.imu_between.size());
  st.counters["Msamples"] =
      benchmark::Counter(1e-6 * static_cast<double>(s.imu_between.size()), benchmark::Counter::kIsIterationInvariantRate);
  st.SetLabel("one frame interval (incl. a 64-slot AttitudeBuffer)");
}

void BM_CloudGravity(benchmark::State& st) {
  Scene& s = sceneOf(st);
  lz::imu::MadgwickFilter mf;
  lz::imu::AttitudeBuffer att;
  for (const auto& smp : s.imu_before) {
    if (mf.update(smp)) att.push(smp.t_ns, mf.q_world_body());
  }
  const lz::stereo::CloudBuilder cb(s.rect->geometry(), lz::stereo::CloudConfig{});
  const int64_t tol = 20'000'000;  // imu.attitude_tolerance_ms
  size_t points = cb.build(s.disp, s.R_level_rect).points_level.size();  // warm-up
  for (auto _ : st) {
    const auto q = att.at(s.f0.t_ns, tol, tol);
    if (!q) {
      st.SkipWithError("no attitude");
      break;
    }
    const Eigen::Matrix3d R = lz::levelFromRect(*q, s.R_cam0_rect);
    const lz::terrain::PointCloud cloud = cb.build(s.disp, R);
    points = cloud.points_level.size();
    benchmark::DoNotOptimize(cloud.points_level.data());
  }
  setPixelRate(st, s);
  st.counters["points"] = static_cast<double>(points);
}

void BM_GridPlaneFit(benchmark::State& st) {
  Scene& s = sceneOf(st);
  const lz::terrain::TerrainGrid grid(lz::terrain::GridConfig{});
  for (auto _ : st) {
    const auto g = grid.evaluate(s.cloud);
    const auto v = lz::terrain::evaluateFootprint(g, lz::terrain::FootprintConfig{});
    benchmark::DoNotOptimize(v.worst_slope_deg);
  }
  const double n = static_cast<double>(s.cloud.points_level.size());
  st.counters["points"] = n;
  st.counters["Mpts"] = benchmark::Counter(n * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
  st.SetLabel(s.verdict.safety == lz::terrain::CellSafety::Safe ? "verdict safe" : "verdict " + s.verdict.reason);
}

void BM_Homography(benchmark::State& st) {
  Scene& s = sceneOf(st);
  lz::mono::HomographyCue cue;  // the graph's defaults: least squares, 20 px grid
  int64_t t_ns = s.f0.t_ns;
  cue.process(s.l0, t_ns);
  t_ns += 50'000'000;
  cue.process(s.l1, t_ns, &s.region);  // warm-up: the first tracking call allocates
  bool second = false;
  double tracked = 0;
  for (auto _ : st) {
    t_ns += 50'000'000;
    const auto region =
        lz::terrain::footprintRegion(s.rect->geometry().K, s.R_level_rect, s.cloud.footprint_median_height_m, 0.6);
    const auto r = cue.process(second ? s.l1 : s.l0, t_ns, &region);
    second = !second;
    benchmark::DoNotOptimize(r.e_px);
    tracked += r.tracked_fraction;
  }
  setPixelRate(st, s);
  st.counters["tracked"] = st.iterations() > 0 ? tracked / static_cast<double>(st.iterations()) : 0.0;
  st.counters["points"] = s.mono.grid_points;
  st.SetLabel(s.mono.region_valid ? "least_squares + footprint region" : "least_squares (region not valid)");
}

void BM_Fuse(benchmark::State& st) {
  Scene& s = sceneOf(st);
  lz::fusion::FusionInput in;
  in.stereo = &s.verdict;
  in.mono = &s.mono;
  in.mono_valid_frames = 10;
  const lz::fusion::FusionConfig cfg;
  lz::Decision d = lz::Decision::Unknown;
  for (auto _ : st) {
    const lz::fusion::FusedDecision f = lz::fusion::fuse(in, cfg);
    d = f.decision;
    benchmark::DoNotOptimize(f.reason.data());
  }
  st.SetLabel(d == lz::Decision::Land ? "LAND" : d == lz::Decision::Abort ? "ABORT" : "UNKNOWN");
}

void resolutions(benchmark::internal::Benchmark* b) {
  b->ArgNames({"w", "h"});
  for (const auto& r : {std::pair{640, 480}, std::pair{1280, 720}, std::pair{2208, 1242}}) b->Args({r.first, r.second});
}

void matcherArgs(benchmark::internal::Benchmark* b) {
  b->ArgNames({"w", "h", "matcher"});
  for (const auto& r : {std::pair{640, 480}, std::pair{1280, 720}, std::pair{2208, 1242}}) {
    for (int m = 0; m < 5; ++m) b->Args({r.first, r.second, m});
  }
}

void besideArgs(benchmark::internal::Benchmark* b) {
  b->ArgNames({"w", "h", "input"});
  for (const auto& r : {std::pair{640, 480}, std::pair{1280, 720}, std::pair{2208, 1242}}) {
    for (int i = 0; i < 3; ++i) b->Args({r.first, r.second, i});
  }
}

BENCHMARK(BM_Rectify)->Apply(resolutions)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Match)->Apply(matcherArgs)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MatchBeside)->Apply(besideArgs)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Madgwick)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CloudGravity)->Apply(resolutions)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GridPlaneFit)->Apply(resolutions)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Homography)->Apply(resolutions)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Fuse)->Apply(resolutions)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

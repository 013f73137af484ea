// The simulator's renderer (what the simulated descent, the trials and lz-sim spend their time on):
// one 1280x720 stereo pair of each scene, from 3 m straight down, at an instant with rotor downwash
// (time 5 s, 1.5 s of exposure), the rig's default calibration.
//   BM_RenderPair/scene  StereoRenderer::render of one pair; x_flat = this / the flat scene's pair,
//                        timed in the same iterations (the scene's relief and surface cost)
// The scene and the renderer's ray tables are built once per benchmark, outside the timed loop.
// Run: build/perf/lz_render_bench --benchmark_min_time=0.5 [--benchmark_filter=grass]
// (This replaces a timed unit test, Scenes/RenderPerf, whose wall-clock bound failed when the
// machine was 2-3x slower than usual.)
#include <benchmark/benchmark.h>

#include <chrono>
#include <memory>
#include <opencv2/core.hpp>

#include "lz/sim/renderer.hpp"
#include "lz/sim/scene.hpp"
#include "lz/sim/stereo_rig.hpp"

namespace {

using namespace lz::sim;
using Clock = std::chrono::steady_clock;

const char* const kScenes[] = {"flat", "steps", "water", "leaves", "trees", "grass", "tall_grass", "stones", "tables"};

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// A scene with its renderer; the renderer keeps a reference to the scene, so both live here.
struct Rendered {
  explicit Rendered(const char* type) : world(sceneConfig(type)), renderer(calib, world, RenderConfig{}) {}
  static SceneConfig sceneConfig(const char* type) {
    SceneConfig sc;
    sc.type = type;
    return sc;
  }
  double render(uint64_t seed) {
    Pose p;
    p.R_world_body << 1, 0, 0, 0, -1, 0, 0, 0, -1;
    p.p_world_body = Eigen::Vector3d(0, 0, 3.0);
    SurfaceState st;
    st.time_s = 5.0;
    st.altitude_m = 3.0;
    st.downwash_exposure_s = 1.5;
    const auto t0 = Clock::now();
    renderer.render(p, seed, left, right, st);
    return secondsSince(t0);
  }
  lz::StereoCalibration calib = rigCalibration(RigConfig{});
  HeightField world;
  StereoRenderer renderer;
  cv::Mat left, right;
};

void BM_RenderPair(benchmark::State& s) {
  const char* scene = kScenes[s.range(0)];
  Rendered r(scene);
  std::unique_ptr<Rendered> flat = s.range(0) == 0 ? nullptr : std::make_unique<Rendered>("flat");
  r.render(0);  // warm-up
  if (flat) flat->render(0);
  double t_this = 0, t_flat = 0;
  uint64_t seed = 1;
  for (auto _ : s) {
    const double t = r.render(seed);
    s.SetIterationTime(t);
    t_this += t;
    if (flat) {
      s.PauseTiming();
      t_flat += flat->render(seed);
      s.ResumeTiming();
    }
    ++seed;
  }
  s.counters["x_flat"] = flat ? (t_flat > 0 ? t_this / t_flat : 0.0) : 1.0;
  s.counters["Mpx"] = benchmark::Counter(2.0 * r.calib.image_size.area() * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
  s.SetLabel(scene);
}

}  // namespace

BENCHMARK(BM_RenderPair)->DenseRange(0, 8)->Unit(benchmark::kMillisecond)->UseManualTime();

BENCHMARK_MAIN();

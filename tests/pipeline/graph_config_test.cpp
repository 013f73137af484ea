// Bad graph files: each kind is rejected with the file and the key named, by the loader and by the
// lz-pipeline binary (exit code 2).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "lz/core/error.hpp"
#include "test_support.hpp"

namespace {

using lz::test::graphFrom;

std::string errorOf(const std::string& yaml) {
  try {
    graphFrom(yaml);
  } catch (const lz::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(GraphConfig, DefaultsAndShippedGraphsLoad) {
  const auto cfg = graphFrom("{}");
  EXPECT_EQ(cfg.source.type, "sim");
  EXPECT_EQ(cfg.matcher.matcher.type, "bm");
  for (const char* g : {"sim-descent.yaml", "paper.yaml", "sim-descent-720p-64.yaml", "sim-descent-2k.yaml"}) {
    const std::string path = std::string(LZ_SOURCE_DIR) + "/graphs/" + g;
    EXPECT_NO_THROW(lz::pipeline::loadGraphConfig(path)) << path;
  }
  // The replay graph points at lz-sim's output folder, which must exist.
  const std::string replay = std::string(LZ_SOURCE_DIR) + "/graphs/euroc-replay.yaml";
  lz::test::TempDir dir("replaygraph");
  const auto r = lz::pipeline::loadGraphConfig(replay, {"source.path=" + dir.path.string()});
  EXPECT_EQ(r.source.type, "euroc");
  EXPECT_EQ(r.source.path, dir.path.string());
  try {
    lz::pipeline::loadGraphConfig(replay, {"source.path=/nonexistent/lz-sim-out"});
    ADD_FAILURE() << "a missing replay folder must be rejected";
  } catch (const lz::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("source.path"), std::string::npos) << e.what();
  }
  const auto c = lz::pipeline::loadGraphConfig(std::string(LZ_SOURCE_DIR) + "/graphs/sim-descent-720p-64.yaml");
  EXPECT_EQ(c.matcher.matcher.num_disparities, 64);
  EXPECT_DOUBLE_EQ(c.sim.trajectory.end_alt_m, 1.5);
  EXPECT_TRUE(c.matcher.region.enabled);
  EXPECT_EQ(c.mono.outside_step_px, 80);
  EXPECT_EQ(c.mono.region_max_points, 160);
  EXPECT_EQ(c.matcher.region.max_box_px, c.matcher.region.coarse_scale * c.matcher.region.close_min_box_px)
      << "full resolution until the coarse pass alone takes over: no in-between scale";
  EXPECT_EQ(lz::pipeline::GraphConfig{}.matcher.region.max_box_px, 0) << "off by default: full resolution";
  EXPECT_FALSE(c.rectify.parallel_lr);
  EXPECT_TRUE(c.runtime.pin_threads);
  EXPECT_FALSE(lz::pipeline::GraphConfig{}.runtime.pin_threads) << "off by default: a pinned thread cannot move off a busy core";
  const auto k2 = lz::pipeline::loadGraphConfig(std::string(LZ_SOURCE_DIR) + "/graphs/sim-descent-2k.yaml");
  EXPECT_EQ(k2.sim.rig.width, 2208);
  EXPECT_EQ(k2.sim.rig.height, 1242);
  EXPECT_TRUE(k2.matcher.region.enabled) << "the built-in graph's choices";
  EXPECT_EQ(k2.matcher.region.max_box_px, k2.matcher.region.coarse_scale * k2.matcher.region.close_min_box_px);
  EXPECT_EQ(k2.matcher.region.coarse_scale, 2) << "at 1/4 the 15 px block is 5 px: up to 1 m of roughness on flat ground";
  EXPECT_LT(k2.sim.rig.focal_px * k2.sim.rig.baseline_m / k2.sim.trajectory.end_alt_m,
            k2.matcher.matcher.num_disparities - 2 * k2.matcher.region.coarse_scale)
      << "touchdown two coarse steps inside the range";
  EXPECT_EQ(k2.mono.outside_step_px, 80);
  EXPECT_EQ(k2.mono.region_max_points, 160);
}

TEST(GraphConfig, BuiltInDefaultIsTheSimDescentGraph) {
  // lz-pipeline without --graph runs the built-in graph, graphs/sim-descent.yaml compiled in; every
  // key at its own default is the paper's configuration, graphs/paper.yaml.
  auto body = [](const lz::pipeline::GraphConfig& c) {
    std::ostringstream os;
    lz::pipeline::printGraphConfig(c, os);
    const std::string s = os.str();
    return s.substr(s.find('\n') + 1);  // drop the header line naming the file
  };
  const auto file = lz::pipeline::loadGraphConfig(std::string(LZ_SOURCE_DIR) + "/graphs/sim-descent.yaml");
  const auto built_in = lz::pipeline::loadGraphConfigOrBuiltIn("", {});
  EXPECT_EQ(body(built_in), body(file));
  const auto paper = lz::pipeline::loadGraphConfig(std::string(LZ_SOURCE_DIR) + "/graphs/paper.yaml");
  EXPECT_EQ(body(graphFrom("{}")), body(paper));
  // The default is the fast path, and it sees to touchdown: 1 m is inside its disparity range.
  EXPECT_TRUE(built_in.matcher.region.enabled);
  EXPECT_FALSE(paper.matcher.region.enabled);
  EXPECT_DOUBLE_EQ(built_in.sim.fps, 30);
  EXPECT_LE(built_in.sim.trajectory.end_alt_m, 1.0);
  const double fb = built_in.sim.rig.focal_px * built_in.sim.rig.baseline_m;
  EXPECT_LT(fb / built_in.sim.trajectory.end_alt_m,
            built_in.matcher.matcher.min_disparity + built_in.matcher.matcher.num_disparities - 4)
      << "touchdown's disparity at least two coarse steps inside the range";
}

TEST(GraphConfig, FootprintMustBeWholeCells) {
  // With 0.4 m cells a 1 m footprint would leave the cells straddling its edge unchecked.
  EXPECT_THROW(graphFrom("grid: {cell_size_m: 0.4}"), lz::InputError);
  EXPECT_THROW(graphFrom("footprint: {size_m: 1.5}"), lz::InputError);  // 3 cells: not centred on a corner
  EXPECT_NO_THROW(graphFrom("grid: {cell_size_m: 0.25}"));
}

TEST(GraphConfig, ValuesAreApplied) {
  const auto cfg = graphFrom("matcher: {num_disparities: 64, block_size: 11}\nruntime: {decision_deadline_ms: 80}\n"
                             "sim: {scene: {type: box}}");
  EXPECT_EQ(cfg.matcher.matcher.num_disparities, 64);
  EXPECT_EQ(cfg.matcher.matcher.block_size, 11);
  EXPECT_DOUBLE_EQ(cfg.runtime.decision_deadline_ms, 80);
  EXPECT_EQ(cfg.sim.scene.type, "box");
  // Derived: the simulator's truth uses the footprint limits.
  EXPECT_DOUBLE_EQ(cfg.sim.footprint.max_slope_deg, cfg.footprint.max_slope_deg);
}

TEST(GraphConfig, OverridesLayerOnTop) {
  const auto cfg = graphFrom("matcher: {num_disparities: 64}", {"matcher.num_disparities=128", "sim.scene.type=steps"});
  EXPECT_EQ(cfg.matcher.matcher.num_disparities, 128);
  EXPECT_EQ(cfg.sim.scene.type, "steps");
  EXPECT_THROW(graphFrom("{}", {"matcher.nope=1"}), lz::InputError);
}

TEST(GraphConfig, EmptyPathIsTheBuiltInDefaultNamedInErrors) {
  const auto built_in = lz::pipeline::loadGraphConfigOrBuiltIn("", {"matcher.num_disparities=128"});
  EXPECT_EQ(built_in.matcher.matcher.num_disparities, 128);
  EXPECT_EQ(built_in.sim.scene.type, lz::pipeline::parseGraphConfig("{}", "(built-in)").sim.scene.type);
  const std::string file = std::string(LZ_SOURCE_DIR) + "/graphs/sim-descent-720p-64.yaml";
  EXPECT_EQ(lz::pipeline::loadGraphConfigOrBuiltIn(file, {}).matcher.matcher.num_disparities, 64);
  try {
    lz::pipeline::loadGraphConfigOrBuiltIn("", {"matcher.nope=1"});
    ADD_FAILURE() << "an unknown key must throw";
  } catch (const lz::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("(built-in)"), std::string::npos) << e.what();
  }
}

TEST(GraphConfig, UnknownKeyNamesFileAndKeyPath) {
  const std::string e = errorOf("matcher:\n  num_disparitys: 64\n");
  EXPECT_NE(e.find("test.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("matcher.num_disparitys"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  const std::string top = errorOf("matchr: {}\n");
  EXPECT_NE(top.find("matchr"), std::string::npos) << top;
}

TEST(GraphConfig, WrongTypeNamesKeyAndExpectation) {
  const std::string e = errorOf("runtime: {decision_deadline_ms: soon}");
  EXPECT_NE(e.find("runtime.decision_deadline_ms"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a number"), std::string::npos) << e;
  const std::string b = errorOf("rectify: {parallel_lr: maybe}");
  EXPECT_NE(b.find("rectify.parallel_lr"), std::string::npos) << b;
  const std::string box = errorOf("matcher: {region_max_box_px: 10}");
  EXPECT_NE(box.find("test.yaml"), std::string::npos) << box;
  EXPECT_NE(box.find("matcher.region_max_box_px"), std::string::npos) << box;
  EXPECT_NE(box.find("[32, 65535]"), std::string::npos) << box;
  const std::string m = errorOf("matcher: [1, 2]");
  EXPECT_NE(m.find("matcher"), std::string::npos) << m;
  const std::string s = errorOf("sim: {scene: {type: lava}}");
  EXPECT_NE(s.find("sim.scene.type"), std::string::npos) << s;
  EXPECT_NE(s.find("flat"), std::string::npos) << s;
}

TEST(GraphConfig, OutOfRangeNamesKeyAndRange) {
  const std::string e = errorOf("matcher: {num_disparities: 1000}");
  EXPECT_NE(e.find("matcher.num_disparities"), std::string::npos) << e;
  EXPECT_NE(e.find("[16, 512]"), std::string::npos) << e;
  EXPECT_NE(errorOf("matcher: {num_disparities: 70}").find("multiple of 16"), std::string::npos);
  EXPECT_NE(errorOf("matcher: {block_size: 16}").find("odd"), std::string::npos);
  EXPECT_NE(errorOf("footprint: {max_slope_deg: -3}").find("footprint.max_slope_deg"), std::string::npos);
  EXPECT_NE(errorOf("runtime: {max_in_flight: 0}").find("runtime.max_in_flight"), std::string::npos);
  const std::string pf = errorOf("runtime: {prefault_mb: -1}");
  EXPECT_NE(pf.find("runtime.prefault_mb"), std::string::npos) << pf;
  EXPECT_NE(pf.find("[0, 65536]"), std::string::npos) << pf;
  const std::string hp = errorOf("runtime: {huge_pages: often}");
  EXPECT_NE(hp.find("runtime.huge_pages"), std::string::npos) << hp;
}

TEST(GraphConfig, MalformedYamlNamesLine) {
  const std::string e = errorOf("matcher:\n  num_disparities: [64\n");
  EXPECT_NE(e.find("test.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("line"), std::string::npos) << e;
}

TEST(GraphConfig, PrintListsEveryKeyAndReloads) {
  auto cfg = graphFrom("matcher: {num_disparities: 48}");
  std::ostringstream os;
  lz::pipeline::printGraphConfig(cfg, os);
  const std::string text = os.str();
  EXPECT_NE(text.find("num_disparities: 48"), std::string::npos);
  EXPECT_NE(text.find("decision_deadline_ms"), std::string::npos);
  // The printed config is itself a valid graph file with the same values.
  const auto again = graphFrom(text);
  EXPECT_EQ(again.matcher.matcher.num_disparities, 48);
}

// The binary: exit code 2 and a message naming the file and key, for each kind of bad file.
TEST(GraphConfig, BinaryExitsTwoOnBadGraphFiles) {
  lz::test::TempDir dir("badgraph");
  struct Case {
    std::string yaml, must_contain;
  };
  const std::vector<Case> cases = {
      {"matcher: {bogus: 1}\n", "matcher.bogus"},
      {"runtime: {threads: many}\n", "runtime.threads"},
      {"footprint: {max_roughness_m: 99}\n", "footprint.max_roughness_m"},
      {"source: {type: sim}\ncalibration: {path: no_such_calib.yaml}\n", "no_such_calib.yaml"},
      {"source: {type: euroc, path: /nonexistent/lz}\n", "/nonexistent/lz"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const auto path = dir.path / ("bad" + std::to_string(i++) + ".yaml");
    std::ofstream(path) << c.yaml;
    std::string out;
    const int rc = lz::test::runCommand(lz::test::binary("lz-pipeline") + " -q --frames 2 --graph " + path.string(), out);
    EXPECT_EQ(rc, 2) << c.yaml << "\n" << out;
    EXPECT_NE(out.find(path.filename().string()), std::string::npos) << out;
    EXPECT_NE(out.find(c.must_contain), std::string::npos) << out;
  }
  std::string out;
  EXPECT_EQ(lz::test::runCommand(lz::test::binary("lz-pipeline") + " --graph /nonexistent/g.yaml", out), 2);
  EXPECT_NE(out.find("/nonexistent/g.yaml"), std::string::npos) << out;
  EXPECT_EQ(lz::test::runCommand(lz::test::binary("lz-pipeline") + " --frames=-3", out), 2) << out;
  EXPECT_EQ(lz::test::runCommand(lz::test::binary("lz-pipeline") + " --help", out), 0);
  for (const char* flag : {"--graph", "--frames", "--overlay-dir", "--threads", "--deterministic"}) {
    EXPECT_NE(out.find(flag), std::string::npos) << flag;
  }
}

}  // namespace

// Graph files the libFuzzer target (tests/fuzz) crashed on, kept as regressions: load or
// lz::InputError, never another exception.
TEST(FuzzRegressions, GraphFilesThatCrashedLoadOrGiveInputError) {
  const std::filesystem::path dir = std::filesystem::path(LZ_SOURCE_DIR) / "tests/fuzz/corpus/graph_config";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().filename().string().rfind("crash-", 0) != 0) continue;
    ++n;
    std::ifstream in(e.path(), std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    try {
      (void)lz::pipeline::parseGraphConfig(text, "fuzz.yaml");
    } catch (const lz::InputError& err) {
      EXPECT_EQ(err.file(), "fuzz.yaml");
    }
  }
  EXPECT_GE(n, 2);
}

// A key that is not a scalar (YAML's complex key, "? [a, b]") threw yaml-cpp's bad conversion (fuzzing).
TEST(FuzzRegressions, ComplexKeysAreAnInputErrorNamingTheSection) {
  for (const auto& [yaml, field] : {std::pair<const char*, const char*>{"? [a, b]\n: 1\n", "(top level)"},
                                    {"matcher:\n  ? [x]\n  : 2\n", "matcher"}}) {
    try {
      (void)lz::pipeline::parseGraphConfig(yaml, "k.yaml");
      ADD_FAILURE() << yaml << ": expected an InputError";
    } catch (const lz::InputError& err) {
      EXPECT_EQ(err.file(), "k.yaml");
      EXPECT_EQ(err.field(), field) << err.what();
    }
  }
}

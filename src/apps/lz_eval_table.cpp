// lz-eval disparity-table: the paper's Table 2 (bad-4 per scene and matcher) on the Middlebury Aloe
// pair and on simulated downward-looking scenes with exact ground truth. Markdown on stdout (or CSV
// with --format csv); --out DIR writes both files.
//
// Simulated scenes: the graph's rig and simulator (default: the built-in simulated descent), one
// frame at each --altitudes height, rectified by the same Rectifier the pipeline uses; truth is the
// ray-cast disparity of the rectified left image. Scores pool every pixel with known truth over the
// frames; invalid outputs, the left band a matcher cannot see and truth beyond the search range all
// count as bad (Middlebury's "all pixels" convention).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/io/disparity_io.hpp"
#include "lz/pipeline/graph_config.hpp"
#include "lz/pipeline/opencv_parallel_backend.hpp"
#include "lz/sim/simulator.hpp"
#include "lz/stereo/matcher_eval.hpp"
#include "lz/stereo/rectifier.hpp"
#include "lz/core/file_io.hpp"
#include "lz/io/image_file.hpp"
#include "lz_eval_commands.hpp"

namespace lz::apps {

namespace {

struct TableOptions {
  std::vector<std::string> scenes = {"aloe", "grass", "tarmac", "steps", "stones", "box", "tables"};
  std::vector<std::string> matchers;
  std::vector<double> altitudes_m = {2.0, 3.0, 4.0};
  int aloe_max_disp = 128;
  int sim_max_disp = 96;
  int runs = 1;
  uint64_t seed = 1;
  std::string graph;
  std::vector<std::string> sets;
  std::string data_dir = "/usr/share/doc/opencv-doc/examples/data";
  std::string out_dir;
  std::string format = "md";
  std::string region = "visible";
};

struct SceneSpec {
  std::string name, description;
};

const std::vector<SceneSpec>& sceneSpecs() {
  static const std::vector<SceneSpec> kSpecs = {
      {"aloe", "Middlebury Aloe (real, rectified; opencv-doc)"},
      {"grass", "short grass, blades up to 8 cm"},
      {"tall_grass", "tall grass, blades up to 30 cm"},
      {"tarmac", "metalled road: dark, fine-grained"},
      {"steps", "staircase, 17 cm rise, 30 cm tread"},
      {"stones", "elliptical stones, 0.3 m major axis"},
      {"box", "0.3 x 0.4 x 0.3 m box"},
      {"tables", "concrete tables (0.75 m) with benches (0.45 m)"},
      {"flat", "flat textured ground"},
      {"slope", "20 degree slope"},
      {"textureless", "uniformly coloured ground"},
  };
  return kSpecs;
}

std::string matcherLabel(const std::string& m) {
  if (m == "bm") return "BM";
  if (m == "bm_wls_lrc") return "BM + WLS + LRC";
  if (m == "sgbm") return "SGBM";
  if (m == "sgbm_wls_lrc") return "SGBM + WLS + LRC";
  if (m == "elas") return "ELAS";
  return m;
}

/// Pixel counts pooled over frames.
struct Pooled {
  size_t known = 0, valid = 0;
  double bad4 = 0, bad2 = 0;
  void add(const stereo::DisparityScore& s) {
    known += s.known;
    valid += s.valid;
    bad4 += s.bad[0] * static_cast<double>(s.known);
    bad2 += s.bad[1] * static_cast<double>(s.known);
  }
  double pct(double count) const { return known ? 100.0 * count / static_cast<double>(known) : NAN; }
};

/// One cell of the table: scores over every known pixel ("all") and over the known pixels right of
/// the left band of max_disp columns that no matcher with that search range can see ("visible").
struct Cell {
  Pooled all, visible;
  double ms_sum = 0;
  int frames = 0;
  const Pooled& pooled(bool use_visible) const { return use_visible ? visible : all; }
};

struct SceneRow {
  SceneSpec spec;
  std::string source;  // "real" or "sim"
  cv::Size size;
  int max_disp = 0;
  int frames = 0;
  std::vector<Cell> cells;  // per matcher
};

/// A rectified pair and its truth.
struct EvalPair {
  cv::Mat left, right, gt_px, known;
};

EvalPair aloePair(const std::string& dir) {
  EvalPair p;
  const std::string l = dir + "/aloeL.jpg", r = dir + "/aloeR.jpg", gt = dir + "/aloeGT.png";
  for (const auto& f : {l, r, gt}) {
    if (!std::filesystem::is_regular_file(f)) {
      throw InputError(f, "file", "the Middlebury Aloe data of Debian's opencv-doc package (--data-dir)");
    }
  }
  p.left = lz::io::readImage(l, cv::IMREAD_GRAYSCALE);
  p.right = lz::io::readImage(r, cv::IMREAD_GRAYSCALE);
  if (p.left.empty()) throw InputError(l, "file", "a readable image");
  if (p.right.empty()) throw InputError(r, "file", "a readable image");
  const io::DisparityMap m = io::readDisparity(gt, 1.0);  // full-scale truth
  p.gt_px = m.disp_px;
  p.known = m.known;
  return p;
}

std::vector<EvalPair> simPairs(const std::string& scene, const TableOptions& o, pipeline::GraphConfig cfg) {
  sim::SimConfig s = cfg.sim;
  s.scene.type = scene;
  s.seed = o.seed;
  s.scene.seed = o.seed;
  if (scene == "slope") s.scene.slope_deg = 20.0;
  const double hi = *std::max_element(o.altitudes_m.begin(), o.altitudes_m.end());
  const double lo = *std::min_element(o.altitudes_m.begin(), o.altitudes_m.end());
  s.trajectory.start_alt_m = hi;
  s.trajectory.end_alt_m = std::min(lo, hi - 0.1);
  const sim::Simulator simulator(s);
  const stereo::Rectifier rect(simulator.calibration(), cfg.rectify);
  const auto& g = rect.geometry();
  const double ground = s.scene.ground_z_m;
  std::vector<EvalPair> pairs;
  for (const double alt : o.altitudes_m) {
    // The frame whose camera height is closest to the requested altitude.
    size_t best = 0;
    double best_err = 1e9;
    for (size_t i = 0; i < simulator.frameCount(); ++i) {
      const double t = static_cast<double>(simulator.frameTimeNs(i)) * 1e-9;
      const double err = std::abs(simulator.trajectory().pose(t).p_world_body.z() - ground - alt);
      if (err < best_err) {
        best_err = err;
        best = i;
      }
    }
    const sim::SimFrame f = simulator.renderFrame(best);
    EvalPair p;
    rect.rectify(f.left, f.right, p.left, p.right);
    p.gt_px = simulator.renderer().renderDisparity(f.T_world_cam0, g.K, g.R1.t(), g.size, g.baseline_m);
    p.known = p.gt_px > 0.0f;
    pairs.push_back(std::move(p));
  }
  return pairs;
}

std::string fmtPct(double v) { return std::isfinite(v) ? fmt::format("{:.2f}", v) : std::string("-"); }

std::string markdown(const std::vector<SceneRow>& rows, const std::vector<std::string>& matchers,
                     const TableOptions& o) {
  std::ostringstream md;
  const bool vis = o.region == "visible";
  md << "# Disparity accuracy: bad-4 (%)\n\n"
     << "Share of the pixels with known truth whose disparity is off by more than 4 px; invalid outputs and "
        "truth beyond the search range count as bad. "
     << (vis ? "Scored right of the left band of max-disparity columns that no matcher can see (--region visible). "
             : "Scored over every known pixel, the left band included (--region all). ")
     << "Lower is better; the best of each row is bold. Layout of the paper's Table 2: rows are scenes, columns "
        "are matchers.\n\n";
  md << "| Scene |";
  for (const auto& m : matchers) md << " " << matcherLabel(m) << " |";
  md << "\n|---|";
  for (size_t i = 0; i < matchers.size(); ++i) md << "---:|";
  md << "\n";
  std::vector<double> sim_sum(matchers.size(), 0.0);
  int sim_rows = 0;
  for (const auto& r : rows) {
    md << "| " << r.spec.name << " |";
    double best = 1e9;
    for (const auto& c : r.cells) best = std::min(best, c.pooled(vis).pct(c.pooled(vis).bad4));
    for (size_t k = 0; k < r.cells.size(); ++k) {
      const Pooled& p = r.cells[k].pooled(vis);
      const double v = p.pct(p.bad4);
      md << " " << (v == best ? "**" + fmtPct(v) + "**" : fmtPct(v)) << " |";
      if (r.source == "sim") sim_sum[k] += v;
    }
    sim_rows += r.source == "sim";
    md << "\n";
  }
  if (sim_rows > 0) {
    md << "| *mean of the simulated scenes* |";
    for (const double v : sim_sum) md << " " << fmtPct(v / sim_rows) << " |";
    md << "\n";
  }
  md << "\n## Per scene and matcher\n\n"
     << "bad-4, bad-2 and density (share of known pixels with a valid output) right of the left band, then "
        "bad-4 over all known pixels.\n\n"
     << "| Scene | Description | Size | Disparities | Frames | Matcher | bad-4 % | bad-2 % | density % | bad-4 % (all) | ms |\n"
     << "|---|---|---|---:|---:|---|---:|---:|---:|---:|---:|\n";
  for (const auto& r : rows) {
    for (size_t k = 0; k < r.cells.size(); ++k) {
      const Cell& c = r.cells[k];
      const Pooled& v = c.visible;
      md << fmt::format("| {} | {} | {}x{} | {} | {} | {} | {} | {} | {} | {} | {:.1f} |\n", r.spec.name,
                        r.spec.description, r.size.width, r.size.height, r.max_disp, r.frames, matcherLabel(matchers[k]),
                        fmtPct(v.pct(v.bad4)), fmtPct(v.pct(v.bad2)), fmtPct(v.pct(static_cast<double>(v.valid))),
                        fmtPct(c.all.pct(c.all.bad4)), c.frames ? c.ms_sum / c.frames : 0.0);
    }
  }
  md << fmt::format("\nSimulated scenes: one frame at each of {} m above the ground, seed {}. Time: median of {} run(s) "
                    "per frame after a warm-up, averaged over the frames.\n",
                    fmt::join(o.altitudes_m, ", "), o.seed, o.runs);
  return md.str();
}

std::string csv(const std::vector<SceneRow>& rows, const std::vector<std::string>& matchers) {
  std::ostringstream out;
  out << "scene,source,width,height,max_disp,frames,matcher,known_pixels,bad4_pct,bad2_pct,density_pct,"
         "known_pixels_all,bad4_all_pct,bad2_all_pct,density_all_pct,ms\n";
  for (const auto& r : rows) {
    for (size_t k = 0; k < r.cells.size(); ++k) {
      const Cell& c = r.cells[k];
      const Pooled &v = c.visible, &a = c.all;
      out << fmt::format("{},{},{},{},{},{},{},{},{:.4f},{:.4f},{:.4f},{},{:.4f},{:.4f},{:.4f},{:.3f}\n", r.spec.name,
                         r.source, r.size.width, r.size.height, r.max_disp, r.frames, matchers[k], v.known,
                         v.pct(v.bad4), v.pct(v.bad2), v.pct(static_cast<double>(v.valid)), a.known, a.pct(a.bad4),
                         a.pct(a.bad2), a.pct(static_cast<double>(a.valid)), c.frames ? c.ms_sum / c.frames : 0.0);
    }
  }
  return out.str();
}

void writeFile(const std::filesystem::path& path, const std::string& text) {
  lz::OutFile f(path);
  f << text;
  f.close();
  if (!f) throw InputError(path.string(), "file", "a writable output file");
}

int runTable(const TableOptions& o) {
  const auto& known_matchers = stereo::evaluatedMatchers();
  std::vector<std::string> matchers = o.matchers.empty() ? known_matchers : o.matchers;
  for (const auto& m : matchers) {
    if (std::find(known_matchers.begin(), known_matchers.end(), m) == known_matchers.end()) {
      throw InputError("command line", "--matcher", fmt::format("one of: {} (got '{}')", fmt::join(known_matchers, ", "), m));
    }
  }
  std::vector<SceneSpec> scenes;
  for (const auto& name : o.scenes) {
    const auto& specs = sceneSpecs();
    const auto it = std::find_if(specs.begin(), specs.end(), [&](const SceneSpec& s) { return s.name == name; });
    if (it == specs.end()) {
      std::vector<std::string> names;
      for (const auto& s : specs) names.push_back(s.name);
      throw InputError("command line", "--scenes", fmt::format("one of: {} (got '{}')", fmt::join(names, ", "), name));
    }
    scenes.push_back(*it);
  }
  if (o.altitudes_m.empty()) throw InputError("command line", "--altitudes", "at least one altitude");
  for (const double a : o.altitudes_m) {
    if (!(a >= 0.5 && a <= 50)) throw InputError("command line", "--altitudes", "altitudes in [0.5, 50] m");
  }
  if (o.format != "md" && o.format != "csv") throw InputError("command line", "--format", "md or csv");
  if (o.region != "visible" && o.region != "all") throw InputError("command line", "--region", "visible or all");
  pipeline::GraphConfig cfg = pipeline::loadGraphConfigOrBuiltIn(o.graph, o.sets);
  // The graph's runtime.opencv_parallel, as lz-pipeline: before any OpenCV call.
  pipeline::useOpenCvParallelBackend(cfg.runtime.opencv_parallel);

  std::vector<SceneRow> rows;
  for (const SceneSpec& spec : scenes) {
    SceneRow row;
    row.spec = spec;
    std::vector<EvalPair> pairs;
    if (spec.name == "aloe") {
      row.source = "real";
      row.max_disp = o.aloe_max_disp;
      pairs.push_back(aloePair(o.data_dir));
    } else {
      row.source = "sim";
      row.max_disp = o.sim_max_disp;
      pairs = simPairs(spec.name, o, cfg);
    }
    row.size = pairs.front().left.size();
    row.frames = static_cast<int>(pairs.size());
    for (const auto& m : matchers) {
      stereo::MatcherConfig mc = cfg.matcher.matcher;
      mc.type = m;
      mc.num_disparities = row.max_disp;
      mc.min_disparity = 0;
      Cell cell;
      for (const EvalPair& p : pairs) {
        const stereo::MatcherRun r = stereo::evaluateMatcher(mc, p.left, p.right, p.gt_px, p.known, o.runs);
        cv::Mat region(p.known.size(), CV_8U, cv::Scalar(0));
        region.colRange(std::min(row.max_disp + mc.min_disparity, region.cols), region.cols).setTo(255);
        cell.all.add(r.score);
        cell.visible.add(stereo::scoreDisparity(r.output, p.gt_px, p.known, {4.0, 2.0}, region));
        cell.ms_sum += r.ms;
        ++cell.frames;
      }
      row.cells.push_back(cell);
    }
    std::cerr << fmt::format("lz-eval: {:<12} done ({} frame(s), {}x{})\n", spec.name, row.frames, row.size.width,
                             row.size.height);
    rows.push_back(std::move(row));
  }

  const std::string md = markdown(rows, matchers, o), table_csv = csv(rows, matchers);
  if (!o.out_dir.empty()) {
    std::filesystem::create_directories(o.out_dir);
    writeFile(std::filesystem::path(o.out_dir) / "disparity_table.md", md);
    writeFile(std::filesystem::path(o.out_dir) / "disparity_table.csv", table_csv);
  }
  std::cout << (o.format == "csv" ? table_csv : md);
  return 0;
}

}  // namespace

EvalRun addDisparityTableCommand(CLI::App& app) {
  auto o = std::make_shared<TableOptions>();
  auto* cmd = app.add_subcommand("disparity-table",
                                 "the paper's Table 2: bad-4 per scene (rows) and matcher (columns), Markdown + CSV");
  std::vector<std::string> scene_names;
  for (const auto& s : sceneSpecs()) scene_names.push_back(s.name);
  cmd->add_option("--scenes", o->scenes, fmt::format("scenes, in order: {}", fmt::join(scene_names, ", ")))
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--matcher,-m", o->matchers,
                  "matchers (repeatable; default all): " + fmt::format("{}", fmt::join(stereo::evaluatedMatchers(), ", ")))
      ->delimiter(',');
  cmd->add_option("--altitudes", o->altitudes_m, "simulated scenes: camera heights above the ground (m), one frame each")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--aloe-max-disp", o->aloe_max_disp, "Aloe: disparity search range (its truth reaches ~211)")
      ->capture_default_str();
  cmd->add_option("--sim-max-disp", o->sim_max_disp, "simulated scenes: disparity search range")->capture_default_str();
  cmd->add_option("--runs", o->runs, "timed runs per matcher and frame (median)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "simulated scenes: texture and placement seed")->capture_default_str();
  cmd->add_option("--graph", o->graph, "graph file for the rig, simulator and matcher parameters (default: built-in)");
  cmd->add_option("--set", o->sets, "override a graph key, e.g. --set sim.rig.width=640 (repeatable)");
  cmd->add_option("--data-dir", o->data_dir, "folder with aloeL.jpg, aloeR.jpg, aloeGT.png")->capture_default_str();
  cmd->add_option("--out", o->out_dir, "also write disparity_table.md and disparity_table.csv here");
  cmd->add_option("--format", o->format, "stdout format: md or csv")->capture_default_str();
  cmd->add_option("--region", o->region,
                  "main table's pixels: visible (right of the left band of max-disparity columns) or all")
      ->capture_default_str();
  return [o] { return runTable(*o); };
}

}  // namespace lz::apps

// lz-eval stereo --left L --right R --gt GT [--matcher M ...|all] [--max-disp D] [--gt-scale S] [--json]
// scores each matcher against ground-truth disparity: bad-4 and bad-2 (% of known-truth pixels whose
// error exceeds 4 / 2 px; invalid outputs count as bad), density (% of known-truth pixels with a valid
// output) and time (median of --runs runs after one warm-up).
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/io/disparity_io.hpp"
#include "lz/pipeline/graph_config.hpp"
#include "lz/stereo/matcher_eval.hpp"
#include "lz/io/image_file.hpp"
#include "lz_eval_commands.hpp"

namespace lz::apps {

namespace {

struct StereoOptions {
  std::string left_path, right_path, gt_path;
  std::vector<std::string> matchers;
  int max_disp = 128, runs = 3;
  std::vector<std::string> sets;
  double gt_scale = 1.0;
  bool json = false;
};

cv::Mat readGrey(const std::string& path, const char* which) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, which, "an existing image file");
  cv::Mat img = lz::io::readImage(path, cv::IMREAD_GRAYSCALE);
  if (img.empty()) throw InputError(path, which, "a readable image");
  return img;
}

int runStereo(const StereoOptions& o) {
  const auto& known_matchers = stereo::evaluatedMatchers();
  std::vector<std::string> matchers = o.matchers;
  if (matchers.empty() || std::find(matchers.begin(), matchers.end(), "all") != matchers.end()) {
    matchers = known_matchers;
  }
  for (const auto& m : matchers) {
    if (std::find(known_matchers.begin(), known_matchers.end(), m) == known_matchers.end()) {
      throw InputError("command line", "--matcher",
                       fmt::format("one of: {}, all (got '{}')", fmt::join(known_matchers, ", "), m));
    }
  }
  const cv::Mat left = readGrey(o.left_path, "--left");
  const cv::Mat right = readGrey(o.right_path, "--right");
  const io::DisparityMap gt = io::readDisparity(o.gt_path, o.gt_scale);
  if (left.size() != right.size()) {
    throw InputError(o.right_path, "size",
                     fmt::format("the left image's size {}x{}, got {}x{}", left.cols, left.rows, right.cols,
                                 right.rows));
  }
  if (gt.disp_px.size() != left.size()) {
    throw InputError(o.gt_path, "size",
                     fmt::format("the left image's size {}x{}, got {}x{}", left.cols, left.rows, gt.disp_px.cols,
                                 gt.disp_px.rows));
  }
  if (cv::countNonZero(gt.known) == 0) throw InputError(o.gt_path, "data", "at least one known-truth pixel");

  // Matcher parameters: the graph file defaults plus --set overrides; --max-disp wins.
  for (const auto& kv : o.sets) {
    if (kv.rfind("matcher.", 0) != 0) throw InputError("command line", "--set", "a matcher.<key>=<value> override");
  }
  stereo::MatcherConfig base = pipeline::parseGraphConfig("{}", "(command line)", o.sets).matcher.matcher;
  base.num_disparities = o.max_disp;
  stereo::validateMatcherConfig(base);

  std::vector<stereo::MatcherRun> rows;
  for (const auto& m : matchers) {
    stereo::MatcherConfig cfg = base;
    cfg.type = m;
    rows.push_back(stereo::evaluateMatcher(cfg, left, right, gt.disp_px, gt.known, o.runs));
  }

  const size_t known = rows.empty() ? 0 : rows.front().score.known;
  if (o.json) {
    nlohmann::json j;
    j["left"] = o.left_path;
    j["right"] = o.right_path;
    j["gt"] = o.gt_path;
    j["width"] = left.cols;
    j["height"] = left.rows;
    j["max_disp"] = o.max_disp;
    j["known_pixels"] = known;
    j["matchers"] = nlohmann::json::array();
    for (const auto& r : rows) {
      j["matchers"].push_back({{"name", r.matcher},
                               {"bad4_pct", 100.0 * r.score.bad[0]},
                               {"bad2_pct", 100.0 * r.score.bad[1]},
                               {"density_pct", 100.0 * r.score.density()},
                               {"ms", r.ms}});
    }
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format("# {}x{}, {} known-truth pixels, {} disparities; invalid outputs count as bad\n",
                             left.cols, left.rows, known, o.max_disp);
    std::cout << fmt::format("{:<14} {:>8} {:>8} {:>9} {:>9}\n", "matcher", "bad-4 %", "bad-2 %", "density %", "ms");
    for (const auto& r : rows) {
      std::cout << fmt::format("{:<14} {:>8.2f} {:>8.2f} {:>9.2f} {:>9.1f}\n", r.matcher, 100.0 * r.score.bad[0],
                               100.0 * r.score.bad[1], 100.0 * r.score.density(), r.ms);
    }
  }
  return 0;
}

}  // namespace

EvalRun addStereoCommand(CLI::App& app) {
  auto o = std::make_shared<StereoOptions>();
  auto* cmd = app.add_subcommand("stereo", "score stereo matchers against ground-truth disparity");
  cmd->add_option("--left,-l", o->left_path, "rectified left image")->required();
  cmd->add_option("--right,-r", o->right_path, "rectified right image")->required();
  cmd->add_option("--gt", o->gt_path,
                  "ground-truth left disparity: 8-bit PNG (value = disparity * --gt-scale, 0 = unknown), "
                  "16-bit KITTI PNG (value / 256) or PFM (inf = unknown)")
      ->required();
  cmd->add_option("--matcher,-m", o->matchers,
                  "matcher type (repeatable), or 'all' (default: all): " +
                      fmt::format("{}", fmt::join(stereo::evaluatedMatchers(), ", ")));
  cmd->add_option("--max-disp", o->max_disp, "disparity search range (multiple of 16, 16..256)")->capture_default_str();
  cmd->add_option("--gt-scale", o->gt_scale, "8-bit PNG ground truth: stored value per pixel of disparity")
      ->capture_default_str();
  cmd->add_option("--set", o->sets,
                  "override a matcher key as in a graph file, e.g. --set matcher.block_size=9 (repeatable)");
  cmd->add_option("--runs", o->runs, "timed runs per matcher (median reported)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_flag("--json", o->json, "print JSON instead of a table");
  return [o] { return runStereo(*o); };
}

}  // namespace lz::apps

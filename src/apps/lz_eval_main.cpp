// lz-eval: offline evaluation tools.
//   lz-eval stereo --left L --right R --gt GT [--matcher M ...|all] [--max-disp D] [--gt-scale S] [--json]
// scores each matcher against ground-truth disparity: bad-4 and bad-2 (% of known-truth pixels whose
// error exceeds 4 / 2 px; invalid outputs count as bad), density (% of known-truth pixels with a valid
// output) and time (median of --runs runs after one warm-up).
// Exit codes: 0 ok, 2 bad input (missing file, size mismatch, bad option), 1 internal error.
#include <CLI/CLI.hpp>

#include "cli_util.hpp"
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/io/disparity_io.hpp"
#include "lz/pipeline/graph_config.hpp"
#include "lz/stereo/disparity_metrics.hpp"
#include "lz/stereo/matcher.hpp"

namespace {

const std::vector<std::string> kMatchers = {"bm", "bm_wls_lrc", "sgbm", "sgbm_wls_lrc"};

cv::Mat readGrey(const std::string& path, const char* which) {
  if (!std::filesystem::is_regular_file(path)) throw lz::InputError(path, which, "an existing image file");
  cv::Mat img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (img.empty()) throw lz::InputError(path, which, "a readable image");
  return img;
}

struct Row {
  std::string matcher;
  lz::stereo::DisparityScore score;
  double ms = 0;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lz-eval: evaluation tools for the landing-zone pipeline"};
  app.require_subcommand(1);
  auto* stereo = app.add_subcommand("stereo", "score stereo matchers against ground-truth disparity");
  std::string left_path, right_path, gt_path;
  std::vector<std::string> matchers;
  int max_disp = 128, runs = 3;
  std::vector<std::string> sets;
  double gt_scale = 1.0;
  bool json = false;
  stereo->add_option("--left,-l", left_path, "rectified left image")->required();
  stereo->add_option("--right,-r", right_path, "rectified right image")->required();
  stereo->add_option("--gt", gt_path,
                     "ground-truth left disparity: 8-bit PNG (value = disparity * --gt-scale, 0 = unknown), "
                     "16-bit KITTI PNG (value / 256) or PFM (inf = unknown)")
      ->required();
  stereo->add_option("--matcher,-m", matchers, "matcher type (repeatable), or 'all' (default: all): " +
                                                   fmt::format("{}", fmt::join(kMatchers, ", ")));
  stereo->add_option("--max-disp", max_disp, "disparity search range (multiple of 16, 16..256)")
      ->capture_default_str();
  stereo->add_option("--gt-scale", gt_scale, "8-bit PNG ground truth: stored value per pixel of disparity")
      ->capture_default_str();
  stereo->add_option("--set", sets,
                     "override a matcher key as in a graph file, e.g. --set matcher.block_size=9 (repeatable)");
  stereo->add_option("--runs", runs, "timed runs per matcher (median reported)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  stereo->add_flag("--json", json, "print JSON instead of a table");
  app.footer("Exit codes: 0 ok; 2 bad input (missing file, size mismatch, bad option); 1 internal error.");
  if (const int rc = lz::apps::parseCommandLine(app, argc, argv); rc >= 0) return rc;

  try {
    if (matchers.empty() || std::find(matchers.begin(), matchers.end(), "all") != matchers.end()) {
      matchers = kMatchers;
    }
    for (const auto& m : matchers) {
      if (std::find(kMatchers.begin(), kMatchers.end(), m) == kMatchers.end()) {
        throw lz::InputError("command line", "--matcher",
                             fmt::format("one of: {}, all (got '{}')", fmt::join(kMatchers, ", "), m));
      }
    }
    const cv::Mat left = readGrey(left_path, "--left");
    const cv::Mat right = readGrey(right_path, "--right");
    const lz::io::DisparityMap gt = lz::io::readDisparity(gt_path, gt_scale);
    if (left.size() != right.size()) {
      throw lz::InputError(right_path, "size",
                           fmt::format("the left image's size {}x{}, got {}x{}", left.cols, left.rows, right.cols,
                                       right.rows));
    }
    if (gt.disp_px.size() != left.size()) {
      throw lz::InputError(gt_path, "size",
                           fmt::format("the left image's size {}x{}, got {}x{}", left.cols, left.rows,
                                       gt.disp_px.cols, gt.disp_px.rows));
    }
    if (cv::countNonZero(gt.known) == 0) throw lz::InputError(gt_path, "data", "at least one known-truth pixel");

    // Matcher parameters: the graph file defaults plus --set overrides; --max-disp wins.
    for (const auto& kv : sets) {
      if (kv.rfind("matcher.", 0) != 0) throw lz::InputError("command line", "--set", "a matcher.<key>=<value> override");
    }
    lz::stereo::MatcherConfig base = lz::pipeline::parseGraphConfig("{}", "(command line)", sets).matcher.matcher;
    base.num_disparities = max_disp;
    lz::stereo::validateMatcherConfig(base);

    std::vector<Row> rows;
    for (const auto& m : matchers) {
      lz::stereo::MatcherConfig cfg = base;
      cfg.type = m;
      auto matcher = lz::stereo::makeMatcher(cfg);
      lz::stereo::Disparity out = matcher->compute(left, right);  // warm-up
      std::vector<double> ms;
      for (int i = 0; i < runs; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        out = matcher->compute(left, right);
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      }
      std::sort(ms.begin(), ms.end());
      Row r;
      r.matcher = m;
      r.score = lz::stereo::scoreDisparity(out, gt.disp_px, gt.known, {4.0, 2.0});
      r.ms = ms[ms.size() / 2];
      rows.push_back(r);
    }

    if (json) {
      nlohmann::json j;
      j["left"] = left_path;
      j["right"] = right_path;
      j["gt"] = gt_path;
      j["width"] = left.cols;
      j["height"] = left.rows;
      j["max_disp"] = max_disp;
      j["known_pixels"] = rows.empty() ? 0 : rows.front().score.known;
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
                               left.cols, left.rows, rows.empty() ? 0 : rows.front().score.known, max_disp);
      std::cout << fmt::format("{:<14} {:>8} {:>8} {:>9} {:>9}\n", "matcher", "bad-4 %", "bad-2 %", "density %",
                               "ms");
      for (const auto& r : rows) {
        std::cout << fmt::format("{:<14} {:>8.2f} {:>8.2f} {:>9.2f} {:>9.1f}\n", r.matcher, 100.0 * r.score.bad[0],
                                 100.0 * r.score.bad[1], 100.0 * r.score.density(), r.ms);
      }
    }
    return 0;
  } catch (const lz::InputError& e) {
    std::cerr << "lz-eval: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "lz-eval: internal error: " << e.what() << "\n";
    return 1;
  }
}

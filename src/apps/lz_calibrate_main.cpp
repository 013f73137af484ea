// lz-calibrate: stereo calibration from chessboard pairs, written as the OpenCV YAML calibration the
// graph reads (calibration.path). Prints per pair whether it was usable, the RMS reprojection error
// and the row error of matching corners after rectifying with lz::stereo::Rectifier.
// Exit codes: 0 ok, 2 bad input (the message names the file), 1 internal error.
#include <fmt/format.h>

#include <CLI/CLI.hpp>

#include "cli_util.hpp"
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <opencv2/core/utility.hpp>
#include <regex>
#include <string>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/io/calibration_io.hpp"
#include "lz/io/image_list.hpp"
#include "lz/io/kalibr.hpp"
#include "lz/stereo/chessboard_calibration.hpp"

namespace {

namespace fs = std::filesystem;

std::vector<std::string> globSorted(const std::string& pattern) {
  std::vector<cv::String> found;
  cv::glob(pattern, found, false);
  std::vector<std::string> out(found.begin(), found.end());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "lz-calibrate: stereo calibration from chessboard image pairs (writes the OpenCV YAML "
      "calibration the graph reads)"};
  std::string list, left_glob, right_glob, out, kalibr_out, board = "9x6";
  std::vector<std::string> lefts, rights;
  double square = 0.025, alpha = 0.0;
  int subpix = 7;
  auto* o_list = app.add_option("--list", list,
                                "OpenCV image list (XML/YAML `imagelist`, e.g. opencv-doc's stereo_calib.xml): "
                                "alternating left, right file names, relative to the list's folder");
  auto* o_left = app.add_option("--left", lefts, "left image of a pair (repeat, in the order of --right)");
  auto* o_right = app.add_option("--right", rights, "right image of a pair (repeat)");
  auto* o_lg = app.add_option("--left-glob", left_glob,
                              "left images by pattern, e.g. 'cal/left*.png' (cv::glob: * and ? only; sorted)");
  auto* o_rg = app.add_option("--right-glob", right_glob, "right images by pattern (sorted, paired by position)");
  app.add_option("--board", board, "inner corners per row x per column, e.g. 9x6")->capture_default_str();
  app.add_option("--square", square, "square edge in metres (sets the unit of T)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--subpix-window", subpix, "cornerSubPix half-window in pixels")
      ->check(CLI::Range(1, 50))
      ->capture_default_str();
  app.add_option("--alpha", alpha, "rectification alpha for the row-error check (0 crops, 1 keeps all)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--out,-o", out, "calibration file to write (OpenCV YAML)")->required();
  app.add_option("--kalibr-out", kalibr_out, "also write a Kalibr camchain.yaml (pinhole-radtan)");
  o_list->excludes(o_left)->excludes(o_right)->excludes(o_lg)->excludes(o_rg);
  o_left->excludes(o_lg)->excludes(o_rg);
  o_right->excludes(o_lg)->excludes(o_rg);
  o_lg->needs(o_rg);
  o_rg->needs(o_lg);
  o_left->needs(o_right);
  o_right->needs(o_left);
  app.footer(
      "Exit codes: 0 ok; 2 bad input (no usable pairs, missing or unreadable files; the message names the "
      "file); 1 internal error.");
  if (const int rc = lz::apps::parseCommandLine(app, argc, argv,
                                                [&] {
                                                  if (list.empty() && lefts.empty() && left_glob.empty())
                                                    throw CLI::RequiredError(
                                                        "one of --list, --left/--right or --left-glob/--right-glob");
                                                });
      rc >= 0) {
    return rc;
  }

  try {
    lz::stereo::ChessboardConfig cfg;
    std::smatch m;
    static const std::regex kBoard(R"((\d+)[xX](\d+))");
    if (!std::regex_match(board, m, kBoard) || std::stoi(m[1]) < 2 || std::stoi(m[2]) < 2)
      throw lz::InputError("command line", "--board", "expected inner corners as WxH, e.g. 9x6, got '" + board + "'");
    cfg.pattern = cv::Size(std::stoi(m[1]), std::stoi(m[2]));
    cfg.square_m = square;
    cfg.subpix_half_window = subpix;
    cfg.rectify.alpha = alpha;

    std::vector<lz::io::StereoImagePair> files;
    if (!list.empty()) {
      files = lz::io::readStereoImageList(list);
      cfg.source = list;
    } else if (!lefts.empty()) {
      if (lefts.size() != rights.size())
        throw lz::InputError(
            "command line", "--left/--right",
            fmt::format("expected as many --left as --right images, got {} and {}", lefts.size(), rights.size()));
      for (size_t i = 0; i < lefts.size(); ++i) files.push_back({lefts[i], rights[i]});
      cfg.source = "command line";
    } else {
      const auto l = globSorted(left_glob), r = globSorted(right_glob);
      if (l.empty()) throw lz::InputError(left_glob, "--left-glob", "expected a pattern matching at least one image");
      if (l.size() != r.size())
        throw lz::InputError(right_glob, "--right-glob",
                             fmt::format("expected as many right images as left ({}), got {}", l.size(), r.size()));
      for (size_t i = 0; i < l.size(); ++i) files.push_back({l[i], r[i]});
      cfg.source = left_glob;
    }

    std::vector<lz::stereo::ChessboardPairImages> pairs;
    for (const auto& f : files)
      pairs.push_back({f.left, f.right, lz::io::readGrayImage(f.left), lz::io::readGrayImage(f.right)});

    const auto pairName = [](const lz::stereo::ChessboardPairReport& p) {
      return fs::path(p.left_name).filename().string() + " " + fs::path(p.right_name).filename().string();
    };
    const auto r =
        lz::stereo::calibrateStereoChessboard(pairs, cfg, [&](size_t i, const lz::stereo::ChessboardPairReport& p) {
          std::cout << fmt::format("pair {:2d} {}: {}\n", i + 1, pairName(p),
                                   p.used ? "usable" : "skipped (" + p.reason + ")")
                    << std::flush;
        });
    std::cout << "per-pair reprojection rms (stereoCalibrate), left / right:\n";
    for (size_t i = 0; i < r.pairs.size(); ++i) {
      const auto& p = r.pairs[i];
      if (!p.used) continue;
      std::cout << fmt::format("  pair {:2d} {}: {:.3f} / {:.3f} px{}\n", i + 1, pairName(p), p.rms_left_px,
                               p.rms_right_px, p.rectified_found ? "" : " (board not found again after rectification)");
    }
    const auto& c = r.calib;
    std::cout << fmt::format("used {} of {} pairs, {}x{} images, board {}x{}, square {} m\n", r.used_pairs,
                             r.pairs.size(), c.image_size.width, c.image_size.height, cfg.pattern.width,
                             cfg.pattern.height, cfg.square_m);
    std::cout << fmt::format(
        "RMS reprojection error: {:.4f} px stereo (calibrateCamera alone: left {:.4f}, right {:.4f})\n", r.rms_px,
        r.rms_left_px, r.rms_right_px);
    std::cout << fmt::format(
        "rectified row error |yL - yR|: mean {:.4f} px, max {:.4f} px ({} corners in {} pairs "
        "detected again in the Rectifier's output)\n",
        r.rectified.mean_px, r.rectified.max_px, r.rectified.points, r.rectified.pairs);
    std::cout << fmt::format("model row error (raw corners through undistortPoints): mean {:.4f} px, max {:.4f} px\n",
                             r.model.mean_px, r.model.max_px);
    std::cout << fmt::format("baseline {:.4f} m, T = [{:.4f}, {:.4f}, {:.4f}], fx L {:.1f} R {:.1f}\n", c.baseline_m(),
                             c.T[0], c.T[1], c.T[2], c.K1(0, 0), c.K2(0, 0));
    if (!(r.rms_px < 1.0) || !(r.rectified.max_px < 1.0) || r.rectified.pairs == 0)
      std::cerr << "lz-calibrate: warning: RMS >= 1 px or rectified rows differ by >= 1 px; check the boards\n";

    lz::io::writeStereoCalibration(out, c);
    std::cout << "wrote " << out << "\n";
    if (!kalibr_out.empty()) {
      lz::io::writeKalibrCamchain(kalibr_out, c);
      std::cout << "wrote " << kalibr_out << "\n";
    }
    return 0;
  } catch (const lz::InputError& e) {
    std::cerr << "lz-calibrate: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "lz-calibrate: internal error: " << e.what() << "\n";
    return 1;
  }
}

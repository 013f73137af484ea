#include "lz/stereo/chessboard_calibration.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/io/image_list.hpp"

namespace {

namespace fs = std::filesystem;
using lz::stereo::ChessboardConfig;
using lz::stereo::ChessboardPairImages;

std::vector<ChessboardPairImages> loadOpenCvPairs() {
  const std::string list = std::string(LZ_OPENCV_DATA_DIR) + "/stereo_calib.xml";
  std::vector<ChessboardPairImages> out;
  for (const auto& p : lz::io::readStereoImageList(list)) {
    out.push_back({fs::path(p.left).filename().string(), fs::path(p.right).filename().string(),
                   lz::io::readGrayImage(p.left), lz::io::readGrayImage(p.right)});
  }
  return out;
}

// Debian's opencv-doc: 13 pairs left01..right14 (no 10), 640x480, 9x6 inner corners.
TEST(ChessboardCalibration, OpenCvDocPairsCalibrateAndRectifyToSameRows) {
  if (!fs::exists(std::string(LZ_OPENCV_DATA_DIR) + "/stereo_calib.xml")) GTEST_SKIP() << "opencv-doc not installed";
  const auto pairs = loadOpenCvPairs();
  ASSERT_EQ(pairs.size(), 13u);
  ChessboardConfig cfg;
  cfg.square_m = 0.025;
  const auto r = lz::stereo::calibrateStereoChessboard(pairs, cfg);
  for (const auto& p : r.pairs) {
    std::printf("  %s %s: %s%s (rms L %.3f R %.3f)%s\n", p.left_name.c_str(), p.right_name.c_str(),
                p.used ? "used" : "skipped: ", p.reason.c_str(), p.rms_left_px, p.rms_right_px,
                p.used && !p.rectified_found ? " [not found after rectification]" : "");
  }
  std::printf(
      "[chessboard] %d/%zu pairs, rms stereo %.4f px (mono L %.4f R %.4f); rectified row error over "
      "%d pairs / %d corners: mean %.4f max %.4f px; model: mean %.4f max %.4f px; f=%.1f B=%.4f m\n",
      r.used_pairs, pairs.size(), r.rms_px, r.rms_left_px, r.rms_right_px, r.rectified.pairs, r.rectified.points,
      r.rectified.mean_px, r.rectified.max_px, r.model.mean_px, r.model.max_px, r.calib.K1(0, 0), r.calib.baseline_m());
  EXPECT_GE(r.used_pairs, 10);
  EXPECT_LT(r.rms_px, 1.0);
  EXPECT_GE(r.rectified.pairs, 8);
  EXPECT_LT(r.rectified.mean_px, 0.5);
  EXPECT_LT(r.rectified.max_px, 1.0);
  EXPECT_LT(r.model.mean_px, 0.5);
  EXPECT_LT(r.model.max_px, 1.0);
  // 25 mm squares: the opencv-doc rig's cam1 is to the right, a few centimetres away.
  EXPECT_LT(r.calib.T[0], 0.0);
  EXPECT_GT(r.calib.baseline_m(), 0.01);
  EXPECT_LT(r.calib.baseline_m(), 0.5);
}

TEST(ChessboardCalibration, TooFewUsablePairsNamesTheSource) {
  if (!fs::exists(std::string(LZ_OPENCV_DATA_DIR) + "/left01.jpg")) GTEST_SKIP() << "opencv-doc not installed";
  auto pairs = loadOpenCvPairs();
  pairs.resize(2);
  ChessboardConfig cfg;
  cfg.source = "my_list.xml";
  try {
    lz::stereo::calibrateStereoChessboard(pairs, cfg);
    FAIL() << "calibrated from 2 pairs";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.file(), "my_list.xml");
    EXPECT_EQ(e.field(), "pairs");
  }
  // A blank image pair has no board: skipped, and with nothing else there is no usable pair.
  std::vector<ChessboardPairImages> blank = {
      {"a.png", "b.png", cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)), cv::Mat(480, 640, CV_8UC1, cv::Scalar(128))}};
  EXPECT_THROW(lz::stereo::calibrateStereoChessboard(blank, cfg), lz::InputError);
  // A wrong-size image names that image.
  pairs = loadOpenCvPairs();
  pairs[3].right = cv::Mat(240, 320, CV_8UC1, cv::Scalar(0));
  try {
    lz::stereo::calibrateStereoChessboard(pairs, cfg);
    FAIL() << "accepted a 320x240 image among 640x480";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.file(), pairs[3].right_name);
    EXPECT_EQ(e.field(), "image_size");
  }
}

TEST(ChessboardCalibration, SwappedLeftAndRightIsAnInputErrorOnT) {
  if (!fs::exists(std::string(LZ_OPENCV_DATA_DIR) + "/left01.jpg")) GTEST_SKIP() << "opencv-doc not installed";
  auto pairs = loadOpenCvPairs();
  pairs.resize(6);
  for (auto& p : pairs) std::swap(p.left, p.right);
  ChessboardConfig cfg;
  cfg.source = "swapped.xml";
  try {
    lz::stereo::calibrateStereoChessboard(pairs, cfg);
    FAIL() << "accepted cam1 to the left of cam0";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.file(), "swapped.xml");
    EXPECT_EQ(e.field(), "T");
    EXPECT_NE(std::string(e.what()).find("swapped"), std::string::npos) << e.what();
  }
}

TEST(ChessboardCalibration, ImageListErrorsNameTheFile) {
  const fs::path dir = fs::temp_directory_path() / ("lz_imagelist_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto write = [&](const std::string& name, const std::string& text) {
    const fs::path p = dir / name;
    std::FILE* f = std::fopen(p.string().c_str(), "w");
    std::fputs(text.c_str(), f);
    std::fclose(f);
    return p.string();
  };
  const std::string odd =
      write("odd.xml",
            "<?xml version=\"1.0\"?>\n<opencv_storage>\n<imagelist>\n\"a.jpg\"\n</imagelist>\n</opencv_storage>\n");
  const std::string none = write("none.yaml", "%YAML:1.0\nfoo: 1\n");
  const std::string ok = write("ok.yaml", "%YAML:1.0\nimagelist:\n  - \"l.png\"\n  - \"/abs/r.png\"\n");
  for (const std::string& p : {odd, none}) {
    try {
      lz::io::readStereoImageList(p);
      ADD_FAILURE() << "accepted " << p;
    } catch (const lz::InputError& e) {
      EXPECT_EQ(e.file(), p);
      EXPECT_EQ(e.field(), "imagelist");
    }
  }
  const auto l = lz::io::readStereoImageList(ok);
  ASSERT_EQ(l.size(), 1u);
  EXPECT_EQ(l[0].left, (dir / "l.png").string());
  EXPECT_EQ(l[0].right, "/abs/r.png");
  try {
    lz::io::readGrayImage((dir / "missing.png").string());
    ADD_FAILURE() << "read a missing image";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.file(), (dir / "missing.png").string());
  }
  EXPECT_THROW(lz::io::readStereoImageList((dir / "missing.xml").string()), lz::InputError);
  fs::remove_all(dir);
}

}  // namespace

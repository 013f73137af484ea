// The real lz-calibrate binary, end to end on Debian's opencv-doc stereo chessboards.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <string>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/io/calibration_io.hpp"
#include "lz/io/kalibr.hpp"
#include "lz/stereo/rectifier.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using lz::test::binary;
using lz::test::runCommand;
using lz::test::TempDir;

const std::string kData = LZ_OPENCV_DATA_DIR;

double number(const std::string& out, const std::string& pattern) {
  std::smatch m;
  const std::regex re(pattern);
  if (!std::regex_search(out, m, re)) {
    ADD_FAILURE() << "no match for '" << pattern << "' in:\n" << out;
    return 1e9;
  }
  return std::stod(m[1].str());
}

TEST(LzCalibrate, OpenCvDocListWritesALoadableCalibration) {
  if (!fs::exists(kData + "/stereo_calib.xml")) GTEST_SKIP() << "opencv-doc not installed";
  TempDir dir("lz_calibrate");
  const std::string out = (dir.path / "calib.yaml").string(), kal = (dir.path / "camchain.yaml").string();
  std::string log;
  const int rc =
      runCommand(binary("lz-calibrate") + " --list " + kData + "/stereo_calib.xml --board 9x6 --square 0.025" +
                     " --out " + out + " --kalibr-out " + kal,
                 log);
  ASSERT_EQ(rc, 0) << log;
  std::printf("%s", log.c_str());
  EXPECT_NE(log.find("used 13 of 13 pairs"), std::string::npos) << log;
  EXPECT_NE(log.find("pair 13 left14.jpg right14.jpg: usable"), std::string::npos) << log;
  EXPECT_EQ(log.find("skipped"), std::string::npos) << log;
  EXPECT_LT(number(log, R"(RMS reprojection error: ([0-9.]+) px)"), 1.0);
  EXPECT_LT(number(log, R"(rectified row error \|yL - yR\|: mean ([0-9.]+) px)"), 0.5);
  EXPECT_LT(number(log, R"(rectified row error \|yL - yR\|: mean [0-9.]+ px, max ([0-9.]+) px)"), 1.0);

  const lz::StereoCalibration c = lz::io::readStereoCalibration(out);
  EXPECT_EQ(c.image_size, cv::Size(640, 480));
  EXPECT_LT(c.T[0], 0.0);
  EXPECT_GT(c.baseline_m(), 0.01);
  EXPECT_LT(c.baseline_m(), 0.5);
  EXPECT_NO_THROW(lz::stereo::Rectifier r(c));
  // The Kalibr export describes the same rig.
  const lz::StereoCalibration k = lz::io::readAnyStereoCalibration(kal);
  EXPECT_EQ(k.K1, c.K1);
  EXPECT_EQ(k.R, c.R);
  EXPECT_EQ(k.T, c.T);
}

TEST(LzCalibrate, ExplicitPairsWork) {
  if (!fs::exists(kData + "/left01.jpg")) GTEST_SKIP() << "opencv-doc not installed";
  TempDir dir("lz_calibrate_pairs");
  const std::string out = (dir.path / "calib.yaml").string();
  std::string cmd = binary("lz-calibrate");
  for (const char* n : {"01", "03", "05", "07", "09", "12"})
    cmd += " --left " + kData + "/left" + n + ".jpg --right " + kData + "/right" + n + ".jpg";
  std::string log;
  ASSERT_EQ(runCommand(cmd + " -o " + out, log), 0) << log;
  EXPECT_NE(log.find("used 6 of 6 pairs"), std::string::npos) << log;
  EXPECT_NO_THROW(lz::io::readStereoCalibration(out));
}

TEST(LzCalibrate, BadInputExitsTwoNamingTheFile) {
  TempDir dir("lz_calibrate_bad");
  const std::string out = (dir.path / "calib.yaml").string();
  std::string log;
  // A list naming an image that does not exist.
  const std::string list = (dir.path / "list.xml").string();
  {
    std::ofstream f(list);
    f << "<?xml version=\"1.0\"?>\n<opencv_storage>\n<imagelist>\n\"left01.jpg\"\n\"right01.jpg\"\n</imagelist>\n"
         "</opencv_storage>\n";
  }
  EXPECT_EQ(runCommand(binary("lz-calibrate") + " --list " + list + " -o " + out, log), 2) << log;
  EXPECT_NE(log.find((dir.path / "left01.jpg").string()), std::string::npos) << log;
  // A missing list.
  EXPECT_EQ(runCommand(binary("lz-calibrate") + " --list " + (dir.path / "none.xml").string() + " -o " + out, log), 2);
  EXPECT_NE(log.find("none.xml"), std::string::npos) << log;
  // Images without a board: no usable pair; the list is named.
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(128));
  cv::imwrite((dir.path / "left01.jpg").string(), blank);
  cv::imwrite((dir.path / "right01.jpg").string(), blank);
  EXPECT_EQ(runCommand(binary("lz-calibrate") + " --list " + list + " -o " + out, log), 2) << log;
  EXPECT_NE(log.find(list + ": pairs: "), std::string::npos) << log;
  EXPECT_NE(log.find("pair  1 left01.jpg right01.jpg: skipped (no 9x6 board found in the left and right image)"),
            std::string::npos)
      << log;
  EXPECT_FALSE(fs::exists(out));
  // No input at all, a bad board spec, unequal --left/--right counts.
  EXPECT_EQ(runCommand(binary("lz-calibrate") + " -o " + out, log), 2) << log;
  EXPECT_EQ(runCommand(binary("lz-calibrate") + " --list " + list + " --board 9 -o " + out, log), 2) << log;
  EXPECT_NE(log.find("--board"), std::string::npos) << log;
  EXPECT_EQ(runCommand(binary("lz-calibrate") + " --left a.png --left b.png --right c.png -o " + out, log), 2) << log;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace

namespace {

// The graph's calibration.path accepts a Kalibr camchain: replaying an lz-sim folder with the rig
// exported as camchain.yaml gives the same decisions as with its OpenCV stereo_calibration.yaml.
TEST(LzCalibrate, ReplayWithKalibrCamchainGivesSameDecisions) {
  TempDir dir("lz_calibrate_kalibr_replay");
  const std::vector<std::string> scene = {
      "sim.rig.width=640",          "sim.rig.height=360",           "sim.rig.focal_px=350",
      "matcher.num_disparities=48", "matcher.block_size=11",        "sim.fps=10",
      "sim.scene.type=box",         "sim.trajectory.start_alt_m=4", "runtime.deterministic=true"};
  std::string cmd = binary("lz-sim") + " --out " + dir.path.string() + " --frames 12", log;
  for (const auto& s : scene) cmd += " --set " + s;
  ASSERT_EQ(runCommand(cmd, log), 0) << log;
  const fs::path opencv_file = dir.path / "stereo_calibration.yaml", kalibr_file = dir.path / "camchain.yaml";
  lz::io::writeKalibrCamchain(kalibr_file.string(), lz::io::readStereoCalibration(opencv_file.string()));

  auto sets = scene;
  sets.push_back("source.type=euroc");
  sets.push_back("source.path=" + dir.path.string());
  const auto a = lz::test::runPipeline(lz::test::graphFrom("{}", sets));
  sets.push_back("calibration.path=" + kalibr_file.string());
  const auto b = lz::test::runPipeline(lz::test::graphFrom("{}", sets));
  ASSERT_EQ(a.decisions.size(), 12u);
  ASSERT_EQ(b.decisions.size(), a.decisions.size());
  for (size_t i = 0; i < a.decisions.size(); ++i) {
    EXPECT_EQ(a.decisions[i].decision, b.decisions[i].decision) << i;
    EXPECT_DOUBLE_EQ(a.decisions[i].slope_deg, b.decisions[i].slope_deg) << i;
    EXPECT_DOUBLE_EQ(a.decisions[i].roughness_m, b.decisions[i].roughness_m) << i;
  }
  // The camchain really is what was read: a broken one is rejected naming it and the field.
  {
    std::ifstream in(kalibr_file);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text = text.substr(0, text.find("  T_cn_cnm1:"));
    std::ofstream(kalibr_file, std::ios::trunc) << text;
  }
  try {
    lz::test::runPipeline(lz::test::graphFrom("{}", sets));
    ADD_FAILURE() << "ran with a camchain without cam1.T_cn_cnm1";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.file(), kalibr_file.string());
    EXPECT_EQ(e.field(), "cam1.T_cn_cnm1");
  }
}

}  // namespace

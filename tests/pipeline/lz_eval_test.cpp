// Runs the real lz-eval binary on the opencv-doc Aloe pair.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "test_support.hpp"

namespace {

using lz::test::binary;
using lz::test::runCommand;

const std::string kData = LZ_OPENCV_DATA_DIR;

std::string aloeArgs() {
  return " stereo --left " + kData + "/aloeL.jpg --right " + kData + "/aloeR.jpg --gt " + kData + "/aloeGT.png";
}

TEST(LzEval, StereoJsonOnAloe) {
  std::string out;
  const int rc = runCommand(binary("lz-eval") + aloeArgs() + " --matcher all --max-disp 128 --runs 1 --json", out);
  ASSERT_EQ(rc, 0) << out;
  const auto j = nlohmann::json::parse(out);
  ASSERT_EQ(j["matchers"].size(), 5u);
  EXPECT_EQ(j["max_disp"], 128);
  std::map<std::string, double> bad4;
  for (const auto& m : j["matchers"]) {
    const std::string name = m["name"];
    bad4[name] = m["bad4_pct"];
    EXPECT_GE(m["bad2_pct"].get<double>(), m["bad4_pct"].get<double>()) << name;
    EXPECT_GT(m["density_pct"].get<double>(), 50.0) << name;
    EXPECT_LE(m["density_pct"].get<double>(), 100.0) << name;
    EXPECT_GT(m["ms"].get<double>(), 0.0) << name;
  }
  EXPECT_LT(bad4["sgbm"], bad4["bm"] - 5);
  EXPECT_LE(bad4["bm_wls_lrc"], bad4["bm"]);
  EXPECT_LE(bad4["sgbm_wls_lrc"], bad4["sgbm"]);
}

TEST(LzEval, ElasBeatsSgbmOnAloeByAQuarter) {
  // The paper's table has LIBELAS below SGBM; bad-4 at least 25% lower (relative), with
  // LIBELAS's own Middlebury setting, under the same measurement as SGBM.
  std::string out;
  const int rc = runCommand(binary("lz-eval") + aloeArgs() +
                                " -m sgbm -m elas --set matcher.elas.preset=middlebury --max-disp 128 --runs 1 --json",
                            out);
  ASSERT_EQ(rc, 0) << out;
  const auto j = nlohmann::json::parse(out);
  std::map<std::string, nlohmann::json> by;
  for (const auto& m : j["matchers"]) by[m["name"]] = m;
  ASSERT_TRUE(by.count("elas") && by.count("sgbm")) << out;
  const double e = by["elas"]["bad4_pct"], s = by["sgbm"]["bad4_pct"];
  std::printf("Aloe bad-4: ELAS %.2f %% (bad-2 %.2f %%, density %.2f %%), SGBM %.2f %% (bad-2 %.2f %%, density %.2f %%): %.1f %% lower\n", e,
              by["elas"]["bad2_pct"].get<double>(), by["elas"]["density_pct"].get<double>(), s,
              by["sgbm"]["bad2_pct"].get<double>(), by["sgbm"]["density_pct"].get<double>(), 100 * (1 - e / s));
  EXPECT_LE(e, 0.75 * s);
}

TEST(LzEval, StereoTableOneLinePerMatcher) {
  std::string out;
  const int rc = runCommand(binary("lz-eval") + aloeArgs() + " -m bm -m sgbm --runs 1", out);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("\nbm "), std::string::npos) << out;
  EXPECT_NE(out.find("\nsgbm "), std::string::npos) << out;
  EXPECT_EQ(out.find("wls"), std::string::npos) << out;
  EXPECT_NE(out.find("bad-4"), std::string::npos) << out;
}

TEST(LzEval, BadInputExitsTwoWithAClearMessage) {
  lz::test::TempDir tmp("lz_eval");
  std::string out;
  // Missing file.
  EXPECT_EQ(runCommand(binary("lz-eval") + " stereo --left /nonexistent/l.png --right " + kData +
                           "/aloeR.jpg --gt " + kData + "/aloeGT.png",
                       out),
            2);
  EXPECT_NE(out.find("/nonexistent/l.png"), std::string::npos) << out;
  // Size mismatch between the images and the truth.
  const std::string small = (tmp.path / "small.png").string();
  ASSERT_TRUE(cv::imwrite(small, cv::Mat(100, 120, CV_8UC1, cv::Scalar(7))));
  EXPECT_EQ(runCommand(binary("lz-eval") + " stereo --left " + kData + "/aloeL.jpg --right " + kData +
                           "/aloeR.jpg --gt " + small,
                       out),
            2);
  EXPECT_NE(out.find("size"), std::string::npos) << out;
  EXPECT_NE(out.find("small.png"), std::string::npos) << out;
  EXPECT_EQ(runCommand(binary("lz-eval") + " stereo --left " + kData + "/aloeL.jpg --right " + small + " --gt " +
                           kData + "/aloeGT.png",
                       out),
            2);
  EXPECT_NE(out.find("size"), std::string::npos) << out;
  // Unknown matcher, bad search range, missing required option, bad override.
  EXPECT_EQ(runCommand(binary("lz-eval") + aloeArgs() + " --matcher census", out), 2);
  EXPECT_NE(out.find("--matcher"), std::string::npos) << out;
  EXPECT_EQ(runCommand(binary("lz-eval") + aloeArgs() + " --max-disp 100", out), 2);
  EXPECT_NE(out.find("num_disparities"), std::string::npos) << out;
  EXPECT_EQ(runCommand(binary("lz-eval") + " stereo --left " + kData + "/aloeL.jpg", out), 2);
  EXPECT_EQ(runCommand(binary("lz-eval") + aloeArgs() + " --set matcher.block_size=8", out), 2);
  EXPECT_NE(out.find("block_size"), std::string::npos) << out;
  EXPECT_EQ(runCommand(binary("lz-eval") + aloeArgs() + " --set grid.cell_size_m=1", out), 2);
  EXPECT_EQ(runCommand(binary("lz-eval") + aloeArgs() + " -m sgbm --set matcher.sgbm_mode=fast", out), 2);
  EXPECT_NE(out.find("sgbm_mode"), std::string::npos) << out;
  EXPECT_EQ(runCommand(binary("lz-eval") + aloeArgs() + " -m sgbm_wls_lrc --set matcher.min_confidence=300", out), 2);
  EXPECT_NE(out.find("min_confidence"), std::string::npos) << out;
}

TEST(LzEval, GraphKeysReachTheMatcher) {
  // The new matcher keys parse as graph-file keys and change the result.
  std::string a, b;
  ASSERT_EQ(runCommand(binary("lz-eval") + aloeArgs() + " -m sgbm_wls_lrc --runs 1 --json", a), 0) << a;
  ASSERT_EQ(runCommand(binary("lz-eval") + aloeArgs() +
                           " -m sgbm_wls_lrc --runs 1 --json --set matcher.min_confidence=100 --set matcher.p1=200 "
                           "--set matcher.p2=3000 --set matcher.wls_lambda=2000 --set matcher.wls_sigma=1.0 "
                           "--set matcher.lrc_max_diff_px=1 --set matcher.sgbm_mode=sgbm",
                       b),
            0)
      << b;
  const double da = nlohmann::json::parse(a)["matchers"][0]["density_pct"];
  const double db = nlohmann::json::parse(b)["matchers"][0]["density_pct"];
  EXPECT_LT(db, da) << "min_confidence 100 keeps fewer pixels";
}

}  // namespace

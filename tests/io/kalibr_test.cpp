#include "lz/io/kalibr.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>
#include <string>

#include "io/io_test_util.hpp"
#include "lz/core/error.hpp"
#include "lz/io/calibration_io.hpp"

namespace {

namespace fs = std::filesystem;

struct TempDir : lz::test::IoTempDir {
  TempDir() : IoTempDir("kalibr") {}
};

void writeText(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// EuRoC MAV's published camchain (Kalibr output for the VI sensor), verbatim apart from rostopic lines.
const char* kEurocCamchain = R"(cam0:
  T_cam_imu:
  - [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975]
  - [0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768]
  - [-0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949]
  - [0.0, 0.0, 0.0, 1.0]
  cam_overlaps: [1]
  camera_model: pinhole
  distortion_coeffs: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
  distortion_model: radtan
  intrinsics: [458.654, 457.296, 367.215, 248.375]
  resolution: [752, 480]
cam1:
  T_cam_imu:
  - [0.0125552670891, -0.999755099723, 0.0182237714554, -0.0198435579556]
  - [0.999598781151, 0.0130119051815, 0.0251588363115, 0.0453689425024]
  - [-0.0253898008918, 0.0179005838253, 0.999517347078, 0.00786212447038]
  - [0.0, 0.0, 0.0, 1.0]
  T_cn_cnm1:
  - [0.999997256477797, 0.002317135723275, 0.000343393120620, -0.110074137800478]
  - [-0.002312067192432, 0.999898048507103, -0.014090668452683, 0.000399114749339]
  - [-0.000376008102320, 0.014089835846691, 0.999900662638081, -0.000853702503357]
  - [0.0, 0.0, 0.0, 1.0]
  cam_overlaps: [0]
  camera_model: pinhole
  distortion_coeffs: [-0.28368365, 0.07451284, -0.00010473, -3.55590700e-05]
  distortion_model: radtan
  intrinsics: [457.587, 456.134, 379.999, 255.238]
  resolution: [752, 480]
)";

TEST(Kalibr, ReadsEurocCamchain) {
  TempDir dir;
  const fs::path p = dir / "camchain.yaml";
  writeText(p, kEurocCamchain);
  EXPECT_TRUE(lz::io::looksLikeKalibrCamchain(p.string()));
  const lz::StereoCalibration c = lz::io::readAnyStereoCalibration(p.string());
  EXPECT_EQ(c.image_size, cv::Size(752, 480));
  EXPECT_EQ(c.K1, cv::Matx33d(458.654, 0, 367.215, 0, 457.296, 248.375, 0, 0, 1));
  EXPECT_EQ(c.K2, cv::Matx33d(457.587, 0, 379.999, 0, 456.134, 255.238, 0, 0, 1));
  ASSERT_EQ(c.D1.total(), 4u);
  EXPECT_EQ(c.D1.at<double>(0), -0.28340811);
  EXPECT_EQ(c.D1.at<double>(3), 1.76187114e-05);
  EXPECT_EQ(c.D2.at<double>(2), -0.00010473);
  // T_cn_cnm1 is OpenCV's R|T as is (cam0 -> cam1), row-major.
  EXPECT_EQ(c.R(0, 1), 0.002317135723275);
  EXPECT_EQ(c.R(1, 0), -0.002312067192432);
  EXPECT_EQ(c.R(2, 1), 0.014089835846691);
  EXPECT_EQ(c.T, cv::Vec3d(-0.110074137800478, 0.000399114749339, -0.000853702503357));
  EXPECT_NEAR(c.baseline_m(), 0.11008, 1e-4);
}

// A rig with distortion (k3 = 0, since radtan has none) and a small rotation.
lz::StereoCalibration syntheticRig() {
  lz::StereoCalibration c;
  c.image_size = cv::Size(1280, 720);
  c.K1 = cv::Matx33d(700.25, 0, 650.5, 0, 702.125, 355.75, 0, 0, 1);
  c.K2 = cv::Matx33d(690.5, 0, 630.25, 0, 693.375, 368.5, 0, 0, 1);
  c.D1 = (cv::Mat_<double>(1, 5) << -0.28, 0.09, 0.0008, -0.0005, 0.0);
  c.D2 = (cv::Mat_<double>(1, 5) << -0.25, 0.07, -0.0006, 0.0009, 0.0);
  cv::Mat R;
  cv::Rodrigues(cv::Vec3d(0.012, -0.021, 0.008), R);
  c.R = cv::Matx33d(R);
  c.T = cv::Vec3d(-0.12, 0.004, -0.003);
  return c;
}

/// What lz::stereo::Rectifier builds (stereoRectify, alpha 0, then initUndistortRectifyMap), as float maps.
void floatMaps(const lz::StereoCalibration& c, cv::Mat maps[4], int type = CV_32FC1) {
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(c.K1, c.D1, c.K2, c.D2, c.image_size, c.R, c.T, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, 0.0,
                    c.image_size);
  cv::initUndistortRectifyMap(c.K1, c.D1, R1, P1, c.image_size, type, maps[0], maps[1]);
  cv::initUndistortRectifyMap(c.K2, c.D2, R2, P2, c.image_size, type, maps[2], maps[3]);
}

TEST(Kalibr, SameRigAsOpenCvFileGivesIdenticalRemapTables) {
  TempDir dir;
  const lz::StereoCalibration rig = syntheticRig();
  const std::string cv_path = (dir / "calib.yaml").string(), k_path = (dir / "camchain.yaml").string();
  lz::io::writeStereoCalibration(cv_path, rig);
  lz::io::writeKalibrCamchain(k_path, rig);
  EXPECT_FALSE(lz::io::looksLikeKalibrCamchain(cv_path));
  EXPECT_TRUE(lz::io::looksLikeKalibrCamchain(k_path));
  const lz::StereoCalibration a = lz::io::readAnyStereoCalibration(cv_path);
  const lz::StereoCalibration b = lz::io::readAnyStereoCalibration(k_path);
  EXPECT_EQ(a.D1.total(), 5u);
  EXPECT_EQ(b.D1.total(), 4u);  // radtan: k1 k2 p1 p2
  EXPECT_EQ(b.K1, a.K1);
  EXPECT_EQ(b.R, a.R);
  EXPECT_EQ(b.T, a.T);

  cv::Mat ma[4], mb[4];
  floatMaps(a, ma);
  floatMaps(b, mb);
  for (int i = 0; i < 4; ++i) {
    ASSERT_EQ(ma[i].size(), rig.image_size);
    EXPECT_EQ(cv::norm(ma[i], mb[i], cv::NORM_INF), 0.0) << "float map " << i;
  }
  floatMaps(a, ma, CV_16SC2);  // the fixed-point tables the Rectifier keeps
  floatMaps(b, mb, CV_16SC2);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(cv::norm(ma[i], mb[i], cv::NORM_INF), 0.0) << "fixed-point map " << i;
  // And the tables do something: distortion moves pixels by more than a pixel somewhere.
  cv::Mat ident_x(rig.image_size, CV_32FC1);
  for (int v = 0; v < ident_x.rows; ++v)
    for (int u = 0; u < ident_x.cols; ++u) ident_x.at<float>(v, u) = float(u);
  floatMaps(a, ma);
  EXPECT_GT(cv::norm(ma[0], ident_x, cv::NORM_INF), 1.0);
}

TEST(Kalibr, WriterRejectsWhatRadtanCannotExpress) {
  TempDir dir;
  const std::string p = (dir / "camchain.yaml").string();
  lz::StereoCalibration c = syntheticRig();
  c.D2.at<double>(4) = 0.01;  // k3
  try {
    lz::io::writeKalibrCamchain(p, c);
    FAIL() << "wrote k3 as radtan";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.field(), "D2");
  }
  c = syntheticRig();
  c.K1(0, 1) = 0.5;  // skew
  try {
    lz::io::writeKalibrCamchain(p, c);
    FAIL() << "wrote skew";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.field(), "K1");
  }
}

// Small valid camchain; each bad case replaces one substring of it.
const std::string kBase = R"(cam0:
  camera_model: pinhole
  intrinsics: [500.0, 501.0, 320.0, 240.0]
  distortion_model: radtan
  distortion_coeffs: [-0.1, 0.01, 0.001, -0.001]
  resolution: [640, 480]
cam1:
  T_cn_cnm1:
  - [1.0, 0.0, 0.0, -0.1]
  - [0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 1.0, 0.0]
  - [0.0, 0.0, 0.0, 1.0]
  camera_model: pinhole
  intrinsics: [502.0, 503.0, 321.0, 241.0]
  distortion_model: radtan
  distortion_coeffs: [-0.11, 0.012, 0.0, 0.0]
  resolution: [640, 480]
)";

std::string replaced(const std::string& from, const std::string& to) {
  std::string s = kBase;
  const size_t at = s.find(from);
  if (at == std::string::npos)
    ADD_FAILURE() << "test bug: '" << from << "' not in the base file";
  else
    s.replace(at, from.size(), to);
  return s;
}

const char* kT =
    "  T_cn_cnm1:\n  - [1.0, 0.0, 0.0, -0.1]\n  - [0.0, 1.0, 0.0, 0.0]\n  - [0.0, 0.0, 1.0, 0.0]\n  - [0.0, 0.0, 0.0, "
    "1.0]\n";

TEST(Kalibr, ValidBaseIsAccepted) {
  TempDir dir;
  writeText(dir / "base.yaml", kBase);
  const lz::StereoCalibration c = lz::io::readAnyStereoCalibration((dir / "base.yaml").string());
  EXPECT_EQ(c.image_size, cv::Size(640, 480));
  EXPECT_EQ(c.T, cv::Vec3d(-0.1, 0, 0));
}

TEST(Kalibr, MalformedCamchainsNameFileAndField) {
  struct Case {
    const char* name;
    const char* field;
    std::string text;
  };
  const Case cases[] = {
      {"missing_T", "cam1.T_cn_cnm1", replaced(kT, "")},
      {"T_3_rows", "cam1.T_cn_cnm1", replaced("  - [0.0, 0.0, 0.0, 1.0]\n", "")},
      {"T_row_of_3", "cam1.T_cn_cnm1", replaced("[0.0, 1.0, 0.0, 0.0]", "[0.0, 1.0, 0.0]")},
      {"T_nan", "cam1.T_cn_cnm1", replaced("[1.0, 0.0, 0.0, -0.1]", "[1.0, 0.0, 0.0, .nan]")},
      {"T_inf", "cam1.T_cn_cnm1", replaced("[0.0, 1.0, 0.0, 0.0]", "[0.0, .inf, 0.0, 0.0]")},
      {"T_string", "cam1.T_cn_cnm1", replaced("[0.0, 1.0, 0.0, 0.0]", "[0.0, one, 0.0, 0.0]")},
      {"T_scalar", "cam1.T_cn_cnm1", replaced(kT, "  T_cn_cnm1: 4\n")},
      {"T_bottom_row", "cam1.T_cn_cnm1", replaced("[0.0, 0.0, 0.0, 1.0]", "[0.0, 0.0, 0.5, 1.0]")},
      {"T_not_rotation", "cam1.T_cn_cnm1", replaced("[0.0, 1.0, 0.0, 0.0]", "[0.0, 2.0, 0.0, 0.0]")},
      {"T_reflection", "cam1.T_cn_cnm1", replaced("[0.0, 0.0, 1.0, 0.0]", "[0.0, 0.0, -1.0, 0.0]")},
      {"T_zero_baseline", "cam1.T_cn_cnm1", replaced("[1.0, 0.0, 0.0, -0.1]", "[1.0, 0.0, 0.0, 0.0]")},
      {"equidistant", "cam0.distortion_model", replaced("distortion_model: radtan", "distortion_model: equidistant")},
      {"omni", "cam1.camera_model",
       replaced("  camera_model: pinhole\n  intrinsics: [502.0", "  camera_model: omni\n  intrinsics: [502.0")},
      {"no_model", "cam0.camera_model",
       replaced("  camera_model: pinhole\n  intrinsics: [500.0", "  intrinsics: [500.0")},
      {"missing_intrinsics", "cam0.intrinsics", replaced("  intrinsics: [500.0, 501.0, 320.0, 240.0]\n", "")},
      {"intrinsics_3", "cam0.intrinsics", replaced("[500.0, 501.0, 320.0, 240.0]", "[500.0, 501.0, 320.0]")},
      {"intrinsics_nan", "cam0.intrinsics", replaced("[500.0, 501.0, 320.0, 240.0]", "[500.0, .NaN, 320.0, 240.0]")},
      {"intrinsics_neg_f", "cam1.intrinsics", replaced("[502.0, 503.0", "[-502.0, 503.0")},
      {"intrinsics_map", "cam0.intrinsics", replaced("[500.0, 501.0, 320.0, 240.0]", "{fu: 500}")},
      {"dist_5", "cam1.distortion_coeffs", replaced("[-0.11, 0.012, 0.0, 0.0]", "[-0.11, 0.012, 0.0, 0.0, 0.0]")},
      {"dist_missing", "cam0.distortion_coeffs", replaced("  distortion_coeffs: [-0.1, 0.01, 0.001, -0.001]\n", "")},
      {"res_missing", "cam0.resolution", replaced("  resolution: [640, 480]\ncam1:", "cam1:")},
      {"res_fraction", "cam0.resolution",
       replaced("  resolution: [640, 480]\ncam1:", "  resolution: [640.5, 480]\ncam1:")},
      {"res_mismatch", "cam1.resolution", kBase.substr(0, kBase.rfind("[640, 480]")) + "[752, 480]\n"},
      {"missing_cam1", "cam1", kBase.substr(0, kBase.find("cam1:"))},
      {"cam0_scalar", "cam0", "cam0: pinhole\ncam1: {}\n"},
  };
  TempDir dir;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string file = std::string(c.name) + ".yaml";
    const std::string p = (dir / file).string();
    writeText(p, c.text);
    EXPECT_TRUE(lz::io::looksLikeKalibrCamchain(p));
    try {
      lz::io::readAnyStereoCalibration(p);  // auto-detection must route it to the Kalibr reader
      ADD_FAILURE() << c.name << " was accepted";
    } catch (const lz::InputError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(e.file(), p);
      EXPECT_EQ(e.field(), c.field) << msg;
      EXPECT_NE(msg.find(file), std::string::npos) << msg;
      EXPECT_NE(msg.find(std::string(": ") + c.field + ": expected"), std::string::npos) << msg;
    }
  }
}

TEST(Kalibr, BrokenYamlAndMissingFile) {
  TempDir dir;
  const std::string bad = (dir / "broken.yaml").string();
  writeText(bad, "cam0:\n  intrinsics: [1, 2\n  camera_model: : :\n");
  try {
    lz::io::readKalibrCamchain(bad);
    FAIL() << "accepted broken YAML";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.file(), bad);
    EXPECT_EQ(e.field().rfind("line ", 0), 0u) << e.what();
  }
  const std::string missing = (dir / "missing.yaml").string();
  EXPECT_FALSE(lz::io::looksLikeKalibrCamchain(missing));
  for (auto read : {&lz::io::readKalibrCamchain, &lz::io::readAnyStereoCalibration}) {
    try {
      read(missing);
      ADD_FAILURE() << "accepted a missing file";
    } catch (const lz::InputError& e) {
      EXPECT_EQ(e.file(), missing);
      EXPECT_EQ(e.field(), "file");
    }
  }
}

TEST(Kalibr, OpenCvFilesStillGoToTheOpenCvReader) {
  TempDir dir;
  // An OpenCV file with a typo in K1 must be reported on K1 by the OpenCV reader, not as a camchain.
  const std::string p = (dir / "calib.yaml").string();
  writeText(p, "%YAML:1.0\nimage_size: [640, 480]\nK1: [1, 2, 3]\n");
  EXPECT_FALSE(lz::io::looksLikeKalibrCamchain(p));
  try {
    lz::io::readAnyStereoCalibration(p);
    FAIL();
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.field(), "K1") << e.what();
  }
}

}  // namespace

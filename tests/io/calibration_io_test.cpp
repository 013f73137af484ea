#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <utility>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "io/io_test_util.hpp"
#include "lz/core/error.hpp"
#include "lz/io/kalibr.hpp"
#include "lz/io/calibration_io.hpp"

namespace {

namespace fs = std::filesystem;

struct TempDir : lz::test::IoTempDir {
  TempDir() : IoTempDir("calib") {}
};

lz::StereoCalibration sampleCalibration(int n_dist = 5) {
  lz::StereoCalibration c;
  c.image_size = cv::Size(752, 480);
  c.K1 = cv::Matx33d(458.654, 0.1, 367.215, 0, 457.296, 248.375, 0, 0, 1);
  c.K2 = cv::Matx33d(457.587, 0, 379.999, 0, 456.134, 255.238, 0, 0, 1);
  c.D1 = cv::Mat(1, n_dist, CV_64F);
  c.D2 = cv::Mat(1, n_dist, CV_64F);
  for (int i = 0; i < n_dist; ++i) {
    c.D1.at<double>(i) = -0.28340811 / (i + 1) + 1e-17 * i;
    c.D2.at<double>(i) = std::nextafter(0.07395907 * (i + 1), 1.0);
  }
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.0123456789012345, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(-0.00314159265358979, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c.R(r, k) = R(r, k);
  c.T = cv::Vec3d(-0.110073808127187, 0.000399121547014, -0.000853702503358);
  return c;
}

void writeText(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

void expectNearRel(double a, double b) { EXPECT_NEAR(a, b, 1e-12 * std::max(1.0, std::abs(b))); }

void expectSameCalibration(const lz::StereoCalibration& a, const lz::StereoCalibration& b) {
  EXPECT_EQ(a.image_size, b.image_size);
  for (int i = 0; i < 9; ++i) {
    expectNearRel(a.K1.val[i], b.K1.val[i]);
    expectNearRel(a.K2.val[i], b.K2.val[i]);
    expectNearRel(a.R.val[i], b.R.val[i]);
  }
  for (int i = 0; i < 3; ++i) expectNearRel(a.T[i], b.T[i]);
  ASSERT_EQ(a.D1.total(), b.D1.total());
  ASSERT_EQ(a.D2.total(), b.D2.total());
  EXPECT_EQ(a.D1.type(), CV_64F);
  EXPECT_EQ(a.D1.rows, 1);
  for (size_t i = 0; i < b.D1.total(); ++i) {
    expectNearRel(a.D1.at<double>(static_cast<int>(i)), b.D1.at<double>(static_cast<int>(i)));
    expectNearRel(a.D2.at<double>(static_cast<int>(i)), b.D2.at<double>(static_cast<int>(i)));
  }
}

TEST(CalibrationIo, RoundTripIsExact) {
  TempDir dir;
  for (int n : {4, 5, 8, 12, 14}) {
    const lz::StereoCalibration c = sampleCalibration(n);
    const std::string path = (dir / ("calib" + std::to_string(n) + ".yaml")).string();
    lz::io::writeStereoCalibration(path, c);
    const lz::StereoCalibration r = lz::io::readStereoCalibration(path);
    SCOPED_TRACE(n);
    expectSameCalibration(r, c);
    EXPECT_DOUBLE_EQ(r.baseline_m(), c.baseline_m());
  }
}

TEST(CalibrationIo, WrittenFileDocumentsConvention) {
  TempDir dir;
  const std::string path = (dir / "calib.yaml").string();
  lz::io::writeStereoCalibration(path, sampleCalibration());
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("X_cam1 = R X_cam0 + T"), std::string::npos);
  EXPECT_NE(text.find("image_size: [ 752, 480 ]"), std::string::npos);
}

TEST(CalibrationIo, EmptyDistortionIsWrittenAsZeros) {
  TempDir dir;
  lz::StereoCalibration c = sampleCalibration();
  c.D1 = cv::Mat();
  c.D2 = cv::Mat();
  const std::string path = (dir / "calib.yaml").string();
  lz::io::writeStereoCalibration(path, c);
  const lz::StereoCalibration r = lz::io::readStereoCalibration(path);
  ASSERT_EQ(r.D1.total(), 5u);
  EXPECT_EQ(cv::countNonZero(r.D1), 0);
  EXPECT_EQ(cv::countNonZero(r.D2), 0);
}

// A hand-written file: no %YAML header, plain sequences, T as 1x3, image_width/image_height.
TEST(CalibrationIo, ReadsHandWrittenVariants) {
  TempDir dir;
  const fs::path p = dir / "hand.yaml";
  writeText(p,
            "# hand written\n"
            "image_width: 640\n"
            "image_height: 480\n"
            "K1: [[500, 0, 320], [0, 501, 240], [0, 0, 1]]\n"
            "D1: [0.1, -0.2, 0.001, 0.002]\n"
            "K2: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: [ 502., 0., 321., 0., 503., 241., 0., 0., 1. ]\n"
            "D2: !!opencv-matrix\n  rows: 5\n  cols: 1\n  dt: d\n  data: [ 0., 0., 0., 0., 0.5 ]\n"
            "R: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
            "T: !!opencv-matrix\n  rows: 1\n  cols: 3\n  dt: d\n  data: [ -0.12, 0., 0. ]\n");
  const lz::StereoCalibration c = lz::io::readStereoCalibration(p.string());
  EXPECT_EQ(c.image_size, cv::Size(640, 480));
  EXPECT_EQ(c.K1(1, 1), 501.0);
  EXPECT_EQ(c.K2(0, 2), 321.0);
  EXPECT_EQ(c.D1.total(), 4u);
  EXPECT_EQ(c.D2.cols, 5);
  EXPECT_EQ(c.D2.at<double>(4), 0.5);
  EXPECT_EQ(c.T[0], -0.12);
  EXPECT_DOUBLE_EQ(c.baseline_m(), 0.12);
}

// --- every kind of bad calibration: the message names the file and the field ---

struct BadCase {
  const char* name;
  const char* field;   // expected InputError::field()
  std::string text;    // file content
};

std::string validWithout(const std::string& drop, const std::string& replacement = "") {
  // One field per block so that a test can replace exactly one of them.
  const std::pair<const char*, std::string> fields[] = {
      {"image_size", "image_size: [ 640, 480 ]\n"},
      {"K1", "K1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n"},
      {"D1", "D1: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0.1, 0.01, 0., 0., 0. ]\n"},
      {"K2", "K2: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]\n"},
      {"D2", "D2: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0.1, 0.01, 0., 0., 0. ]\n"},
      {"R", "R: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]\n"},
      {"T", "T: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [ -0.1, 0., 0. ]\n"},
  };
  std::string s = "%YAML:1.0\n---\n";
  for (const auto& [name, text] : fields) s += (drop == name) ? replacement : text;
  return s;
}

std::string mat(const char* name, int rows, int cols, const std::string& data) {
  return std::string(name) + ": !!opencv-matrix\n   rows: " + std::to_string(rows) + "\n   cols: " +
         std::to_string(cols) + "\n   dt: d\n   data: [ " + data + " ]\n";
}

TEST(CalibrationIo, ValidBaseFileIsAccepted) {
  TempDir dir;
  const fs::path p = dir / "base.yaml";
  writeText(p, validWithout(""));
  EXPECT_NO_THROW(lz::io::readStereoCalibration(p.string()));
}

TEST(CalibrationIo, RejectsBadFilesNamingFileAndField) {
  const BadCase cases[] = {
      {"malformed_yaml", "line 3", "%YAML:1.0\nK1: [1, 2\n  foo: : :\n"},
      {"tab_yaml", "line 3", "%YAML:1.0\nK1: [1,0,\n\t0]\n"},
      {"empty", "file", ""},
      {"missing_K1", "K1", validWithout("K1")},
      {"K1_3x2", "K1", validWithout("K1", mat("K1", 3, 2, "500., 0., 0., 500., 0., 0."))},
      {"K1_count_mismatch", "K1", validWithout("K1", mat("K1", 3, 3, "500., 0., 320., 0., 500., 240., 0., 0."))},
      {"K1_string", "K1", validWithout("K1", "K1: \"identity\"\n")},
      {"K1_nan", "K1", validWithout("K1", mat("K1", 3, 3, "500., 0., 320., 0., .Nan, 240., 0., 0., 1."))},
      {"K1_negative_fx", "K1", validWithout("K1", mat("K1", 3, 3, "-500., 0., 320., 0., 500., 240., 0., 0., 1."))},
      {"K2_bad_last_row", "K2", validWithout("K2", mat("K2", 3, 3, "500., 0., 320., 0., 500., 240., 0., 0., 0."))},
      {"missing_D2", "D2", validWithout("D2")},
      {"D1_length_3", "D1", validWithout("D1", mat("D1", 1, 3, "0.1, 0.2, 0.3"))},
      {"D2_length_6", "D2", validWithout("D2", mat("D2", 6, 1, "0.1, 0.2, 0.3, 0., 0., 0."))},
      {"D1_2x2", "D1", validWithout("D1", mat("D1", 2, 2, "0.1, 0.2, 0.3, 0.4"))},
      {"R_scaled", "R", validWithout("R", mat("R", 3, 3, "1.01, 0., 0., 0., 1.01, 0., 0., 0., 1.01"))},
      {"R_reflection", "R", validWithout("R", mat("R", 3, 3, "1., 0., 0., 0., 1., 0., 0., 0., -1."))},
      {"R_missing", "R", validWithout("R")},
      {"T_zero", "T", validWithout("T", mat("T", 3, 1, "0., 0., 0."))},
      {"T_4", "T", validWithout("T", mat("T", 4, 1, "0.1, 0., 0., 1."))},
      {"T_inf", "T", validWithout("T", mat("T", 1, 3, ".Inf, 0., 0."))},
      {"missing_image_size", "image_size", validWithout("image_size")},
      {"image_size_3", "image_size", validWithout("image_size", "image_size: [ 640, 480, 3 ]\n")},
      {"image_size_negative", "image_size", validWithout("image_size", "image_size: [ -640, 480 ]\n")},
      {"image_size_string", "image_size", validWithout("image_size", "image_size: \"640x480\"\n")},
      {"only_width", "image_height", validWithout("image_size", "image_width: 640\n")},
      {"height_real", "image_height", validWithout("image_size", "image_width: 640\nimage_height: 480.5\n")},
      {"width_zero", "image_width", validWithout("image_size", "image_width: 0\nimage_height: 480\n")},
  };
  TempDir dir;
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string file = std::string(c.name) + ".yaml";
    const fs::path p = dir / file;
    writeText(p, c.text);
    try {
      lz::io::readStereoCalibration(p.string());
      ADD_FAILURE() << c.name << " was accepted";
    } catch (const lz::InputError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(e.file(), p.string());
      EXPECT_EQ(e.field(), c.field) << msg;
      EXPECT_NE(msg.find(file), std::string::npos) << msg;
      EXPECT_NE(msg.find(std::string(": ") + c.field + ": "), std::string::npos) << msg;
      EXPECT_NE(msg.find("expected"), std::string::npos) << msg;
    }
  }
}

TEST(CalibrationIo, MissingFileNamesThePath) {
  TempDir dir;
  const std::string p = (dir / "does_not_exist.yaml").string();
  try {
    lz::io::readStereoCalibration(p);
    FAIL() << "accepted a missing file";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.file(), p);
    EXPECT_NE(std::string(e.what()).find("does_not_exist.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos) << e.what();
  }
}

TEST(CalibrationIo, DirectoryIsNotACalibration) {
  TempDir dir;
  fs::create_directories(dir / "calib.yaml");
  EXPECT_THROW(lz::io::readStereoCalibration((dir / "calib.yaml").string()), lz::InputError);
}

TEST(CalibrationIo, WriteToUnwritablePathThrows) {
  TempDir dir;
  writeText(dir / "plain_file", "x");
  const std::string p = (dir / "plain_file" / "calib.yaml").string();  // parent is a file
  try {
    lz::io::writeStereoCalibration(p, sampleCalibration());
    FAIL() << "wrote under a regular file";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.file(), p);
  }
}

TEST(CalibrationIo, WriteRejectsInvalidCalibration) {
  TempDir dir;
  lz::StereoCalibration c = sampleCalibration();
  c.R = c.R * 2.0;
  const std::string p = (dir / "calib.yaml").string();
  try {
    lz::io::writeStereoCalibration(p, c);
    FAIL() << "wrote a non-rotation R";
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.field(), "R");
  }
  EXPECT_FALSE(fs::exists(p));
  c = sampleCalibration();
  c.D1 = cv::Mat::zeros(1, 3, CV_64F);
  EXPECT_THROW(lz::io::writeStereoCalibration(p, c), lz::InputError);
}

// Real files shipped by Debian's opencv-doc: the stereo sample's image list and its intrinsics file
// (which names the camera matrices M1/M2). Neither is an lz calibration; both are rejected on K1.
TEST(CalibrationIo, RejectsOpenCvSampleFilesNamingMissingField) {
  for (const char* name : {"stereo_calib.xml", "intrinsics.yml"}) {
    const fs::path p = fs::path(LZ_OPENCV_DATA_DIR) / name;
    if (!fs::exists(p)) GTEST_SKIP() << p << " not installed (opencv-doc)";
    SCOPED_TRACE(name);
    try {
      lz::io::readStereoCalibration(p.string());
      ADD_FAILURE() << "accepted " << p;
    } catch (const lz::InputError& e) {
      EXPECT_EQ(e.file(), p.string());
      EXPECT_EQ(e.field(), "K1") << e.what();
      EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
    }
  }
}

}  // namespace

// Inputs the libFuzzer targets (tests/fuzz) crashed on, kept as regressions: each must give a
// clear lz::InputError, never another exception.
TEST(FuzzRegressions, CalibrationInputsThatCrashedGiveInputError) {
  const std::filesystem::path dir = std::filesystem::path(LZ_SOURCE_DIR) / "tests/fuzz/corpus/calibration";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("crash-", 0) != 0 && name.rfind("timeout-", 0) != 0) continue;
    ++n;
    try {
      (void)lz::io::readAnyStereoCalibration(e.path().string());
    } catch (const lz::InputError& err) {
      EXPECT_EQ(err.file(), e.path().string());
    }
  }
  EXPECT_GE(n, 5);
}

// OpenCV's YAML parser never returns on these (fuzzer timeouts); the pre-check names the line.
TEST(FuzzRegressions, InputsThatHungOpenCvsParserAreLineErrors) {
  const std::filesystem::path dir = std::filesystem::path(LZ_SOURCE_DIR) / "tests/fuzz/corpus/calibration";
  // " a: 3\n- [-]\n": the root map ends at the dedent on line 3 (line 1 is the header).
  // " L:0\n---\n-": no header (one is added), the root map ends at the "---" on line 2.
  // "---...-\nT": OpenCV skips the "..." right after the "---", then spins on the '-'.
  for (const auto& [name, line] : {std::pair<const char*, const char*>{"timeout-minimal.yaml", "line 3"},
                                   {"timeout-minimal-2.yaml", "line 2"},
                                   {"timeout-minimal-3.yaml", "line 1"}}) {
    const std::string path = (dir / name).string();
    try {
      (void)lz::io::readStereoCalibration(path);
      ADD_FAILURE() << name << ": expected an InputError";
    } catch (const lz::InputError& err) {
      EXPECT_EQ(err.file(), path);
      EXPECT_EQ(err.field(), line) << err.what();
    }
  }
}

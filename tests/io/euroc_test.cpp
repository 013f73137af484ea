#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "io/io_test_util.hpp"
#include "lz/core/error.hpp"
#include "lz/io/calibration_io.hpp"
#include "lz/io/euroc.hpp"

namespace {

namespace fs = std::filesystem;

struct TempDir : lz::test::IoTempDir {
  TempDir() : IoTempDir("euroc") {}
};

lz::StereoCalibration calibration(cv::Size size) {
  lz::StereoCalibration c;
  c.image_size = size;
  c.K1 = cv::Matx33d(410.5, 0, 19.75, 0, 411.25, 14.5, 0, 0, 1);
  c.K2 = cv::Matx33d(409.125, 0, 20.0625, 0, 410.0, 15.25, 0, 0, 1);
  c.D1 = (cv::Mat_<double>(1, 5) << -0.28, 0.07, 1.9e-4, 1.7e-5, 0.01);
  c.D2 = (cv::Mat_<double>(1, 4) << -0.27, 0.06, -2e-4, 3e-5);
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(-0.01, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(0.005, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c.R(r, k) = R(r, k);
  c.T = cv::Vec3d(-0.11, 0.0004, -0.0008);
  return c;
}

constexpr int64_t kT0 = 1403636579763555584;  // a real EuRoC-sized stamp
constexpr int64_t kFramePeriod = 50'000'000;
const cv::Size kSize(40, 30);

/// Doubles that break a naive "%.6f"/"%g" writer or a locale-dependent reader.
std::vector<double> awkwardDoubles() {
  std::vector<double> v = {0.1,
                           1e-17,
                           -9.80665,
                           std::nextafter(1.0, 2.0),
                           std::nextafter(0.0, 1.0),  // smallest subnormal
                           -0.0,
                           1.0 / 3.0,
                           DBL_MAX,
                           -DBL_MIN,
                           std::nextafter(9.81, 0.0),
                           123456789.123456789,
                           -1e300,
                           6.02214076e23,
                           0.30000000000000004};
  std::mt19937_64 rng(42);  // random bit patterns across the whole exponent range
  while (v.size() < 200) {
    const uint64_t bits = rng();
    double d;
    std::memcpy(&d, &bits, sizeof d);
    if (std::isfinite(d)) v.push_back(d);
  }
  return v;
}

std::vector<lz::ImuSample> makeImu(size_t n) {
  const std::vector<double> vals = awkwardDoubles();
  std::vector<lz::ImuSample> out(n);
  for (size_t i = 0; i < n; ++i) {
    out[i].t_ns = kT0 - 10'000'000 + static_cast<int64_t>(i) * 5'000'000 + static_cast<int64_t>(i % 3);
    for (int k = 0; k < 3; ++k) {
      out[i].gyro_rad_s[k] = vals[(6 * i + k) % vals.size()];
      out[i].accel_mps2[k] = vals[(6 * i + 3 + k) % vals.size()];
    }
  }
  return out;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool sameOrBothNan(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

lz::FrameTruth makeTruth(int i) {
  lz::FrameTruth t;
  if (i % 3 != 2) {  // every third frame: everything unknown
    t.altitude_m = 30.0 - 0.1 * i;
    t.footprint_safe = i % 2;
    t.max_slope_deg = std::nextafter(4.5 + i, 100.0);
    t.max_roughness_m = i == 1 ? std::nan("") : 0.015 * i;  // mixed known / unknown
    t.textured = (i + 1) % 2;
    t.nonrigid = i % 4 == 0 ? 1 : 0;
  }
  return t;
}

struct Dataset {
  std::vector<cv::Mat> left, right;
  std::vector<lz::ImuSample> imu;
  std::vector<lz::FrameTruth> truth;
  std::vector<int64_t> t;
};

Dataset writeDataset(const std::string& root, int n_frames, size_t n_imu) {
  Dataset d;
  cv::RNG rng(7);
  lz::io::EurocWriter w(root, calibration(kSize), 20.0, 200.0);
  d.imu = makeImu(n_imu);
  w.writeImu(std::vector<lz::ImuSample>(d.imu.begin(), d.imu.begin() + static_cast<long>(n_imu / 2)));
  w.writeImu(std::vector<lz::ImuSample>(d.imu.begin() + static_cast<long>(n_imu / 2), d.imu.end()));
  for (int i = 0; i < n_frames; ++i) {
    cv::Mat l(kSize, CV_8UC1), r(kSize, CV_8UC1);
    rng.fill(l, cv::RNG::UNIFORM, 0, 256);
    rng.fill(r, cv::RNG::UNIFORM, 0, 256);
    const int64_t t = kT0 + i * kFramePeriod;
    w.writeFrame(t, l, r, makeTruth(i));
    w.writePose(t, Eigen::Vector3d(0.1 * i, -0.2, 30.0), Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitZ())));
    d.left.push_back(l);
    d.right.push_back(r);
    d.truth.push_back(makeTruth(i));
    d.t.push_back(t);
  }
  w.close();
  return d;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
std::string firstLine(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  return line;
}
void writeText(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary | std::ios::trunc) << s; }
void appendText(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary | std::ios::app) << s; }

bool identical(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

TEST(Euroc, RoundTripImagesImuTruthCalibration) {
  TempDir dir;
  const Dataset d = writeDataset(dir.str(), 6, 101);
  const fs::path mav0 = dir.path() / "mav0";

  EXPECT_EQ(firstLine(mav0 / "cam0" / "data.csv"), "#timestamp [ns],filename");
  EXPECT_EQ(firstLine(mav0 / "imu0" / "data.csv"),
            "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],"
            "a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]");
  EXPECT_EQ(firstLine(mav0 / "state_groundtruth_estimate0" / "data.csv"),
            "#timestamp,p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []");
  EXPECT_EQ(firstLine(mav0 / "lz_truth.csv"),
            "#timestamp [ns],altitude_m,footprint_safe,max_slope_deg,max_roughness_m,textured,nonrigid");
  EXPECT_TRUE(fs::exists(mav0 / "cam1" / "data" / (std::to_string(d.t[3]) + ".png")));
  EXPECT_NE(readText(mav0 / "lz_truth.csv").find(",nan,"), std::string::npos);
  const std::string gt = readText(mav0 / "state_groundtruth_estimate0" / "data.csv");
  EXPECT_EQ(std::count(gt.begin(), gt.end(), '\n'), 1 + 6);

  const lz::io::EurocReader reader(dir.str());
  EXPECT_EQ(reader.root(), dir.str());
  ASSERT_EQ(reader.frames().size(), d.t.size());
  for (size_t i = 0; i < d.t.size(); ++i) {
    SCOPED_TRACE(i);
    const lz::io::EurocFrameEntry& f = reader.frames()[i];
    EXPECT_EQ(f.t_ns, d.t[i]);
    EXPECT_EQ(fs::path(f.left_path), mav0 / "cam0" / "data" / (std::to_string(d.t[i]) + ".png"));
    EXPECT_EQ(fs::path(f.right_path), mav0 / "cam1" / "data" / (std::to_string(d.t[i]) + ".png"));
    cv::Mat l, r;
    std::string err = "stale";
    ASSERT_TRUE(reader.loadFrame(i, l, r, err)) << err;
    EXPECT_TRUE(err.empty());
    EXPECT_TRUE(identical(l, d.left[i]));
    EXPECT_TRUE(identical(r, d.right[i]));
    EXPECT_FALSE(identical(l, r));

    const std::optional<lz::FrameTruth> t = reader.truth(d.t[i]);
    ASSERT_TRUE(t.has_value());
    EXPECT_TRUE(sameOrBothNan(t->altitude_m, d.truth[i].altitude_m));
    EXPECT_EQ(t->footprint_safe, d.truth[i].footprint_safe);
    EXPECT_TRUE(sameOrBothNan(t->max_slope_deg, d.truth[i].max_slope_deg));
    EXPECT_TRUE(sameOrBothNan(t->max_roughness_m, d.truth[i].max_roughness_m));
    EXPECT_EQ(t->textured, d.truth[i].textured);
    EXPECT_EQ(t->nonrigid, d.truth[i].nonrigid);
  }
  EXPECT_FALSE(reader.truth(d.t[0] + 1).has_value());

  ASSERT_EQ(reader.imu().size(), d.imu.size());
  for (size_t i = 0; i < d.imu.size(); ++i) {
    const lz::ImuSample& a = reader.imu()[i];
    const lz::ImuSample& b = d.imu[i];
    ASSERT_EQ(a.t_ns, b.t_ns) << i;
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(sameBits(a.gyro_rad_s[k], b.gyro_rad_s[k])) << i << " gyro " << k << ": " << a.gyro_rad_s[k];
      ASSERT_TRUE(sameBits(a.accel_mps2[k], b.accel_mps2[k])) << i << " accel " << k << ": " << a.accel_mps2[k];
    }
  }

  EXPECT_EQ(fs::path(reader.calibrationPath()), dir.path() / "stereo_calibration.yaml");
  const lz::StereoCalibration c = lz::io::readStereoCalibration(reader.calibrationPath());
  const lz::StereoCalibration ref = calibration(kSize);
  EXPECT_EQ(c.image_size, ref.image_size);
  EXPECT_LT(cv::norm(cv::Mat(c.R), cv::Mat(ref.R), cv::NORM_INF), 1e-15);
  EXPECT_LT(cv::norm(cv::Mat(c.T), cv::Mat(ref.T), cv::NORM_INF), 1e-15);
  EXPECT_EQ(cv::norm(cv::Mat(c.K2), cv::Mat(ref.K2), cv::NORM_INF), 0.0);
}

TEST(Euroc, SensorYamlIsEurocStyle) {
  TempDir dir;
  writeDataset(dir.str(), 1, 4);
  const lz::StereoCalibration ref = calibration(kSize);
  const fs::path mav0 = dir.path() / "mav0";
  auto tbs = [](const YAML::Node& n) {
    EXPECT_EQ(n["T_BS"]["rows"].as<int>(), 4);
    EXPECT_EQ(n["T_BS"]["cols"].as<int>(), 4);
    const std::vector<double> v = n["T_BS"]["data"].as<std::vector<double>>();
    EXPECT_EQ(v.size(), 16u);
    Eigen::Matrix4d T = Eigen::Matrix4d::Zero();
    for (size_t i = 0; i < v.size() && i < 16; ++i) T(static_cast<int>(i / 4), static_cast<int>(i % 4)) = v[i];
    return T;
  };
  const YAML::Node cam0 = YAML::LoadFile((mav0 / "cam0" / "sensor.yaml").string());
  const YAML::Node cam1 = YAML::LoadFile((mav0 / "cam1" / "sensor.yaml").string());
  const YAML::Node imu = YAML::LoadFile((mav0 / "imu0" / "sensor.yaml").string());
  EXPECT_EQ(cam0["sensor_type"].as<std::string>(), "camera");
  EXPECT_EQ(cam1["camera_model"].as<std::string>(), "pinhole");
  EXPECT_EQ(cam1["distortion_model"].as<std::string>(), "radial-tangential");
  EXPECT_EQ(cam0["rate_hz"].as<double>(), 20.0);
  EXPECT_EQ(cam1["resolution"].as<std::vector<int>>(), (std::vector<int>{kSize.width, kSize.height}));
  EXPECT_EQ(cam1["intrinsics"].as<std::vector<double>>(),
            (std::vector<double>{ref.K2(0, 0), ref.K2(1, 1), ref.K2(0, 2), ref.K2(1, 2)}));
  const std::vector<double> d1 = cam0["distortion_coefficients"].as<std::vector<double>>();
  ASSERT_EQ(d1.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(d1[i], ref.D1.at<double>(i));
  EXPECT_TRUE(tbs(cam0).isApprox(Eigen::Matrix4d::Identity(), 0.0));

  // cam1's T_BS maps cam1 points to the body (= cam0); composed with X_cam1 = R X_cam0 + T it is identity.
  Eigen::Matrix4d T_cam1_cam0 = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) T_cam1_cam0(r, k) = ref.R(r, k);
    T_cam1_cam0(r, 3) = ref.T[r];
  }
  const Eigen::Matrix4d I = tbs(cam1) * T_cam1_cam0;
  EXPECT_LT((I - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_FALSE(tbs(cam1).isApprox(Eigen::Matrix4d::Identity(), 1e-6));

  EXPECT_EQ(imu["sensor_type"].as<std::string>(), "imu");
  EXPECT_EQ(imu["rate_hz"].as<double>(), 200.0);
  EXPECT_TRUE(tbs(imu).isApprox(Eigen::Matrix4d::Identity(), 0.0));
}

TEST(Euroc, ColourAnd16BitImagesAreConvertedToGrey) {
  TempDir dir;
  cv::Mat colour(kSize, CV_8UC3), deep(kSize, CV_16UC1);
  cv::RNG rng(3);
  rng.fill(colour, cv::RNG::UNIFORM, 0, 256);
  rng.fill(deep, cv::RNG::UNIFORM, 0, 65536);
  {
    lz::io::EurocWriter w(dir.str(), calibration(kSize), 20.0, 200.0);
    w.writeFrame(kT0, colour, deep, lz::FrameTruth{});
  }  // destructor closes
  const lz::io::EurocReader reader(dir.str());
  ASSERT_EQ(reader.frames().size(), 1u);
  cv::Mat l, r, expected_l, expected_r;
  std::string err;
  ASSERT_TRUE(reader.loadFrame(0, l, r, err)) << err;
  cv::cvtColor(colour, expected_l, cv::COLOR_BGR2GRAY);
  deep.convertTo(expected_r, CV_8U, 1.0 / 256.0);
  EXPECT_TRUE(identical(l, expected_l));
  EXPECT_TRUE(identical(r, expected_r));
  // Unknown truth survives as unknown.
  const std::optional<lz::FrameTruth> t = reader.truth(kT0);
  ASSERT_TRUE(t.has_value());
  EXPECT_TRUE(std::isnan(t->altitude_m));
  EXPECT_EQ(t->footprint_safe, -1);
  EXPECT_EQ(t->textured, -1);
  EXPECT_EQ(t->nonrigid, -1);
}

TEST(Euroc, PairsByTimestampAndToleratesCrlfAndWhitespace) {
  TempDir dir;
  const Dataset d = writeDataset(dir.str(), 3, 10);
  const fs::path mav0 = dir.path() / "mav0";
  const std::string n0 = std::to_string(d.t[0]) + ".png", n1 = std::to_string(d.t[1]) + ".png",
                    n2 = std::to_string(d.t[2]) + ".png";
  // Shuffled rows, CRLF, trailing blanks, blank lines, extra comments, and a frame without partner
  // in each camera.
  writeText(mav0 / "cam0" / "data.csv", "#timestamp [ns],filename\r\n" + std::to_string(d.t[2]) + "," + n2 +
                                            "  \r\n\r\n# a comment\r\n" + std::to_string(d.t[0]) + ", " + n0 +
                                            "\t\r\n" + std::to_string(d.t[1] + 7) + "," + n1 + "\r\n" +
                                            std::to_string(d.t[1]) + "," + n1 + "\r\n");
  writeText(mav0 / "cam1" / "data.csv", "#timestamp [ns],filename\n" + std::to_string(d.t[0]) + "," + n0 + "\n" +
                                            std::to_string(d.t[1]) + "," + n1 + "\n" + std::to_string(d.t[2]) + "," +
                                            n2 + "\n" + std::to_string(d.t[2] + 1) + "," + n2);  // no final newline
  // IMU with CRLF line ends still restores identical doubles.
  std::string imu = readText(mav0 / "imu0" / "data.csv");
  std::string crlf;
  for (char c : imu) crlf += (c == '\n') ? std::string(" \r\n") : std::string(1, c);
  writeText(mav0 / "imu0" / "data.csv", crlf);

  const lz::io::EurocReader reader(dir.str());
  ASSERT_EQ(reader.frames().size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(reader.frames()[i].t_ns, d.t[i]);
    cv::Mat l, r;
    std::string err;
    ASSERT_TRUE(reader.loadFrame(i, l, r, err)) << err;
    EXPECT_TRUE(identical(l, d.left[i]));
    EXPECT_TRUE(identical(r, d.right[i]));
  }
  ASSERT_EQ(reader.imu().size(), d.imu.size());
  for (size_t i = 0; i < d.imu.size(); ++i)
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(sameBits(reader.imu()[i].accel_mps2[k], d.imu[i].accel_mps2[k]));
}

TEST(Euroc, TruncatedPngFailsThatFrameOnly) {
  TempDir dir;
  const Dataset d = writeDataset(dir.str(), 3, 4);
  const fs::path png = dir.path() / "mav0" / "cam1" / "data" / (std::to_string(d.t[1]) + ".png");
  const auto size = fs::file_size(png);
  fs::resize_file(png, size / 2);

  const lz::io::EurocReader reader(dir.str());
  ASSERT_EQ(reader.frames().size(), 3u);
  cv::Mat l, r;
  std::string err;
  EXPECT_FALSE(reader.loadFrame(1, l, r, err));  // libpng may print a warning here
  EXPECT_NE(err.find(png.string()), std::string::npos) << err;
  for (size_t i : {0u, 2u}) {
    EXPECT_TRUE(reader.loadFrame(i, l, r, err)) << err;
    EXPECT_TRUE(identical(r, d.right[i]));
  }
}

TEST(Euroc, LoadFrameReportsMissingFileSizeMismatchAndBadIndex) {
  TempDir dir;
  {
    lz::io::EurocWriter w(dir.str(), calibration(kSize), 20.0, 200.0);
    w.writeFrame(kT0, cv::Mat(kSize, CV_8UC1, cv::Scalar(1)), cv::Mat(kSize, CV_8UC1, cv::Scalar(2)), {});
    w.writeFrame(kT0 + 1, cv::Mat(kSize, CV_8UC1, cv::Scalar(1)), cv::Mat(20, 10, CV_8UC1, cv::Scalar(2)), {});
  }
  const fs::path missing = dir.path() / "mav0" / "cam0" / "data" / (std::to_string(kT0) + ".png");
  fs::remove(missing);
  const lz::io::EurocReader reader(dir.str());
  ASSERT_EQ(reader.frames().size(), 2u);
  cv::Mat l, r;
  std::string err;
  EXPECT_FALSE(reader.loadFrame(0, l, r, err));
  EXPECT_NE(err.find(missing.string()), std::string::npos) << err;
  EXPECT_FALSE(reader.loadFrame(1, l, r, err));
  EXPECT_NE(err.find(std::to_string(kT0 + 1) + ".png"), std::string::npos) << err;
  EXPECT_NE(err.find("10x20"), std::string::npos) << err;
  EXPECT_FALSE(reader.loadFrame(2, l, r, err));
  EXPECT_FALSE(err.empty());
}

/// Expects EurocReader(root) to throw an InputError whose file ends with `file_suffix`, whose field
/// is `field` (if given) and whose message contains `text`.
void expectReaderError(const std::string& root, const std::string& file_suffix, const std::string& field,
                       const std::string& text) {
  try {
    lz::io::EurocReader reader(root);
    ADD_FAILURE() << "accepted the dataset";
  } catch (const lz::InputError& e) {
    const std::string msg = e.what();
    EXPECT_GE(e.file().size(), file_suffix.size());
    EXPECT_EQ(fs::path(e.file()), fs::path(root) / file_suffix) << msg;
    if (!field.empty()) {
      EXPECT_EQ(e.field(), field) << msg;
    }
    EXPECT_NE(msg.find(file_suffix), std::string::npos) << msg;
    EXPECT_NE(msg.find(text), std::string::npos) << msg;
  }
}

TEST(Euroc, MalformedImuLinesNameFileAndLine) {
  const size_t n = 10;  // header is line 1, samples lines 2..11, appended line 12
  const std::string imu_csv = "mav0/imu0/data.csv";
  struct Case {
    std::string line, expected;
  };
  const Case cases[] = {
      {std::to_string(kT0 + 1) + ",0.1,0.2,0.3,0.4,0.5\n", "expected 7 numeric columns"},
      {std::to_string(kT0 + 1) + ",0.1,0.2,abc,0.4,0.5,0.6\n", "'abc' is not a number"},
      {std::to_string(kT0 + 1) + ",0.1,0.2,0.3,0.4,0.5,0.6,0.7\n", "expected 7 numeric columns"},
      {"1.5e18,0.1,0.2,0.3,0.4,0.5,0.6\n", "is not an integer"},
      {std::to_string(kT0 + 1) + ",0.1,0.2,nan,0.4,0.5,0.6\n", "expected finite"},
      {"0,0.1,0.2,0.3,0.4,0.5,0.6\n", "increasing"},  // before the last sample
      {std::to_string(makeImu(n).back().t_ns) + ",0.1,0.2,0.3,0.4,0.5,0.6\n", "increasing"},  // duplicate
      {std::to_string(kT0 + 1) + ",0.1,0.2,0.3,0.4,0.5,0,6\n", "expected 7 numeric columns"},  // decimal comma typo
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.line);
    TempDir dir;
    writeDataset(dir.str(), 1, n);
    appendText(dir.path() / imu_csv, c.line);
    expectReaderError(dir.str(), imu_csv, "line 12", c.expected);
  }
}

TEST(Euroc, MissingMandatoryFilesAreNamed) {
  for (const std::string rel : {"mav0/cam1/data.csv", "mav0/cam0/data.csv", "mav0/imu0/data.csv"}) {
    SCOPED_TRACE(rel);
    TempDir dir;
    writeDataset(dir.str(), 2, 4);
    fs::remove(dir.path() / rel);
    expectReaderError(dir.str(), rel, "file", "not found");
  }
  TempDir empty;
  expectReaderError(empty.str(), "mav0", "directory", "not found");
}

TEST(Euroc, BadCameraAndTruthRowsNameFileAndLine) {
  {
    TempDir dir;
    writeDataset(dir.str(), 2, 4);
    appendText(dir.path() / "mav0/cam1/data.csv", "12x34,foo.png\n");
    expectReaderError(dir.str(), "mav0/cam1/data.csv", "line 4", "not an integer");
  }
  {
    TempDir dir;
    writeDataset(dir.str(), 2, 4);
    appendText(dir.path() / "mav0/cam0/data.csv", std::to_string(kT0) + ",again.png\n");
    expectReaderError(dir.str(), "mav0/cam0/data.csv", "line 4", "appears twice");
  }
  {
    TempDir dir;
    writeDataset(dir.str(), 2, 4);
    appendText(dir.path() / "mav0/lz_truth.csv", std::to_string(kT0 + 5) + ",1.0,2,3.0,0.1,1\n");
    expectReaderError(dir.str(), "mav0/lz_truth.csv", "line 4", "footprint_safe");
  }
  {
    TempDir dir;
    writeDataset(dir.str(), 2, 4);
    appendText(dir.path() / "mav0/lz_truth.csv", std::to_string(kT0 + 5) + ",1.0,1,3.0,0.1,1,7\n");
    expectReaderError(dir.str(), "mav0/lz_truth.csv", "line 4", "nonrigid");
  }
  {
    TempDir dir;
    writeDataset(dir.str(), 2, 4);
    appendText(dir.path() / "mav0/lz_truth.csv", std::to_string(kT0 + 5) + ",1.0,1,3.0,0.1,1,0,9\n");
    expectReaderError(dir.str(), "mav0/lz_truth.csv", "line 4", "7 columns");
  }
}

// Recordings made before the nonrigid column: 6 columns still read, nonrigid unknown.
TEST(Euroc, ReadsOldSixColumnTruth) {
  TempDir dir;
  const Dataset d = writeDataset(dir.str(), 2, 4);
  writeText(dir.path() / "mav0/lz_truth.csv",
            "#timestamp [ns],altitude_m,footprint_safe,max_slope_deg,max_roughness_m,textured\n" +
                std::to_string(d.t[0]) + ",2.5,1,3.0,0.01,1\n" + std::to_string(d.t[1]) + ",2.4,0,nan,0.2,0\n");
  const lz::io::EurocReader reader(dir.str());
  const std::optional<lz::FrameTruth> t0 = reader.truth(d.t[0]), t1 = reader.truth(d.t[1]);
  ASSERT_TRUE(t0.has_value());
  ASSERT_TRUE(t1.has_value());
  EXPECT_DOUBLE_EQ(t0->altitude_m, 2.5);
  EXPECT_EQ(t0->footprint_safe, 1);
  EXPECT_EQ(t0->textured, 1);
  EXPECT_EQ(t0->nonrigid, -1);
  EXPECT_EQ(t1->footprint_safe, 0);
  EXPECT_TRUE(std::isnan(t1->max_slope_deg));
  EXPECT_EQ(t1->nonrigid, -1);
}

TEST(Euroc, TruthAndCalibrationAreOptional) {
  TempDir dir;
  const Dataset d = writeDataset(dir.str(), 2, 4);
  fs::remove(dir.path() / "mav0" / "lz_truth.csv");
  fs::remove(dir.path() / "stereo_calibration.yaml");
  const lz::io::EurocReader reader(dir.str());
  EXPECT_EQ(reader.frames().size(), 2u);
  EXPECT_FALSE(reader.truth(d.t[0]).has_value());
  EXPECT_EQ(reader.calibrationPath(), "");
}

TEST(Euroc, WriterRejectsBadUseAndUncreatablePaths) {
  TempDir dir;
  writeText(dir.path() / "file", "x");
  try {
    lz::io::EurocWriter w((dir.path() / "file" / "ds").string(), calibration(kSize), 20.0, 200.0);
    FAIL() << "created a dataset under a regular file";
  } catch (const lz::InputError& e) {
    EXPECT_NE(std::string(e.what()).find((dir.path() / "file").string()), std::string::npos) << e.what();
  }

  const cv::Mat img(kSize, CV_8UC1, cv::Scalar(9));
  lz::io::EurocWriter w((dir.path() / "ds").string(), calibration(kSize), 20.0, 200.0);
  w.writeFrame(kT0, img, img, {});
  EXPECT_THROW(w.writeFrame(kT0, img, img, {}), lz::InputError);  // not increasing
  EXPECT_THROW(w.writeFrame(kT0 + 1, cv::Mat(), img, {}), lz::InputError);
  lz::ImuSample s;
  s.t_ns = kT0;
  w.writeImu({s});
  EXPECT_THROW(w.writeImu({s}), lz::InputError);  // not increasing across calls
  s.t_ns = kT0 + 1;
  s.accel_mps2.x() = std::nan("");
  EXPECT_THROW(w.writeImu({s}), lz::InputError);

  lz::io::EurocWriter moved(std::move(w));
  moved.writeFrame(kT0 + 2, img, img, {});
  moved.close();
  EXPECT_THROW(moved.writeFrame(kT0 + 3, img, img, {}), std::logic_error);

  const lz::io::EurocReader reader((dir.path() / "ds").string());
  EXPECT_EQ(reader.frames().size(), 2u);  // the rejected frames left no rows behind
  EXPECT_EQ(reader.imu().size(), 1u);
}

TEST(Euroc, WriterRejectsInvalidCalibration) {
  TempDir dir;
  lz::StereoCalibration c = calibration(kSize);
  c.T = cv::Vec3d(0, 0, 0);
  EXPECT_THROW(lz::io::EurocWriter((dir.path() / "ds").string(), c, 20.0, 200.0), lz::InputError);
}

}  // namespace

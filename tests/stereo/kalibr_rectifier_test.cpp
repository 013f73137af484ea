// A Kalibr camchain and an OpenCV calibration file describing the same rig give the same
// Rectifier remap tables (the tables the pipeline builds once per graph).
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "lz/io/calibration_io.hpp"
#include "lz/io/kalibr.hpp"
#include "lz/stereo/rectifier.hpp"

namespace {

namespace fs = std::filesystem;

TEST(KalibrRectifier, KalibrAndOpenCvFilesGiveIdenticalRemapTables) {
  lz::StereoCalibration rig;
  rig.image_size = cv::Size(752, 480);
  rig.K1 = cv::Matx33d(458.654, 0, 367.215, 0, 457.296, 248.375, 0, 0, 1);
  rig.K2 = cv::Matx33d(457.587, 0, 379.999, 0, 456.134, 255.238, 0, 0, 1);
  rig.D1 = (cv::Mat_<double>(1, 4) << -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05);
  rig.D2 = (cv::Mat_<double>(1, 5) << -0.28368365, 0.07451284, -0.00010473, -3.55590700e-05, 0.0);
  cv::Mat R;
  cv::Rodrigues(cv::Vec3d(0.0141, 0.00036, -0.00231), R);
  rig.R = cv::Matx33d(R);
  rig.T = cv::Vec3d(-0.110074137800478, 0.000399114749339, -0.000853702503357);

  std::random_device rd;
  const fs::path dir = fs::temp_directory_path() / ("lz_kalibr_rect_" + std::to_string(rd()));
  fs::create_directories(dir);
  const std::string cv_path = (dir / "calib.yaml").string(), k_path = (dir / "camchain.yaml").string();
  lz::io::writeStereoCalibration(cv_path, rig);
  lz::io::writeKalibrCamchain(k_path, rig);
  const lz::StereoCalibration a = lz::io::readAnyStereoCalibration(cv_path);
  const lz::StereoCalibration b = lz::io::readAnyStereoCalibration(k_path);
  fs::remove_all(dir);

  for (const double alpha : {0.0, 1.0}) {
    SCOPED_TRACE(alpha);
    const lz::stereo::Rectifier ra(a, {alpha, false}), rb(b, {alpha, false});
    EXPECT_EQ(ra.geometry().K, rb.geometry().K);
    EXPECT_EQ(ra.geometry().R1, rb.geometry().R1);
    EXPECT_EQ(ra.geometry().baseline_m, rb.geometry().baseline_m);
    for (int view = 0; view < 2; ++view) {
      ASSERT_EQ(ra.remapXY(view).size(), rig.image_size);
      EXPECT_EQ(ra.remapXY(view).type(), CV_16SC2);
      EXPECT_EQ(cv::norm(ra.remapXY(view), rb.remapXY(view), cv::NORM_INF), 0.0) << "view " << view;
      EXPECT_EQ(cv::norm(ra.remapInterp(view), rb.remapInterp(view), cv::NORM_INF), 0.0) << "view " << view;
      cv::Mat fa_x, fa_y, fb_x, fb_y;
      cv::convertMaps(ra.remapXY(view), ra.remapInterp(view), fa_x, fa_y, CV_32FC1);
      cv::convertMaps(rb.remapXY(view), rb.remapInterp(view), fb_x, fb_y, CV_32FC1);
      EXPECT_EQ(cv::norm(fa_x, fb_x, cv::NORM_INF), 0.0);
      EXPECT_EQ(cv::norm(fa_y, fb_y, cv::NORM_INF), 0.0);
    }
    // The two views' tables differ (the test would be vacuous otherwise).
    EXPECT_GT(cv::norm(ra.remapXY(0), ra.remapXY(1), cv::NORM_INF), 0.0);
  }
}

}  // namespace

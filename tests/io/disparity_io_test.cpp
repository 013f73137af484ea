#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <unistd.h>

#include "lz/core/error.hpp"
#include "lz/io/disparity_io.hpp"

namespace {

namespace fs = std::filesystem;
using lz::io::DisparityFormat;
using lz::io::DisparityMap;
using lz::io::readDisparity;

struct Tmp {
  fs::path dir;
  Tmp() {
    dir = fs::temp_directory_path() / ("lz_disp_io_" + std::to_string(::getpid()));
    fs::create_directories(dir);
  }
  ~Tmp() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::string file(const std::string& n) const { return (dir / n).string(); }
};

// Writes a PFM by hand: given byte order, rows bottom to top, values row-major top to bottom.
void writePfm(const std::string& path, int w, int h, const std::vector<float>& top_down, bool little,
              const std::string& scale_text) {
  std::ofstream out(path, std::ios::binary);
  out << "Pf\n" << w << " " << h << "\n" << scale_text << "\n";
  for (int row = h - 1; row >= 0; --row) {
    for (int x = 0; x < w; ++x) {
      uint32_t u;
      std::memcpy(&u, &top_down[static_cast<size_t>(row) * w + x], 4);
      unsigned char b[4] = {uint8_t(u), uint8_t(u >> 8), uint8_t(u >> 16), uint8_t(u >> 24)};
      if (!little) std::swap(b[0], b[3]), std::swap(b[1], b[2]);
      out.write(reinterpret_cast<const char*>(b), 4);
    }
  }
}

std::string fieldOf(const std::string& path, double scale = 1.0) {
  try {
    readDisparity(path, scale);
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.file(), path);
    return e.field();
  }
  return "no error";
}

TEST(DisparityIo, MiddleburyPng8WithScale) {
  Tmp t;
  cv::Mat img = (cv::Mat_<uchar>(2, 3) << 0, 8, 16, 200, 255, 0);
  const std::string p = t.file("gt.png");
  ASSERT_TRUE(cv::imwrite(p, img));
  const DisparityMap full = readDisparity(p);
  ASSERT_EQ(full.disp_px.type(), CV_32FC1);
  ASSERT_EQ(full.known.type(), CV_8UC1);
  EXPECT_FLOAT_EQ(full.disp_px.at<float>(0, 1), 8);
  EXPECT_FLOAT_EQ(full.disp_px.at<float>(1, 1), 255);
  EXPECT_EQ(full.known.at<uchar>(0, 0), 0);
  EXPECT_EQ(full.known.at<uchar>(1, 2), 0);
  EXPECT_EQ(cv::countNonZero(full.known), 4);
  const DisparityMap quarter = readDisparity(p, 4.0);  // e.g. Middlebury quarter-size GT: value = 4 * d
  EXPECT_FLOAT_EQ(quarter.disp_px.at<float>(0, 2), 4);
  EXPECT_FLOAT_EQ(quarter.disp_px.at<float>(1, 0), 50);
  EXPECT_EQ(fieldOf(p, 0.0), "scale");
  EXPECT_EQ(fieldOf(p, -1.0), "scale");
}

TEST(DisparityIo, KittiPng16) {
  Tmp t;
  cv::Mat img = (cv::Mat_<uint16_t>(1, 4) << 0, 256, 256 * 37 + 128, 65535);
  const std::string p = t.file("kitti.png");
  ASSERT_TRUE(cv::imwrite(p, img));
  const DisparityMap d = readDisparity(p, 123.0);  // the 8-bit scale does not apply
  EXPECT_EQ(d.known.at<uchar>(0, 0), 0);
  EXPECT_FLOAT_EQ(d.disp_px.at<float>(0, 1), 1.0f);
  EXPECT_FLOAT_EQ(d.disp_px.at<float>(0, 2), 37.5f);
  EXPECT_NEAR(d.disp_px.at<float>(0, 3), 255.996, 1e-3);
  // Round trip through the writer.
  const std::string q = t.file("kitti2.png");
  lz::io::writeDisparityKitti(q, d);
  const DisparityMap e = readDisparity(q);
  EXPECT_EQ(cv::norm(d.disp_px, e.disp_px, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(d.known, e.known, cv::NORM_INF), 0);
}

TEST(DisparityIo, PfmBothByteOrdersBottomUpAndUnknowns) {
  Tmp t;
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<float> v = {1.5f, 2.0f, inf, 10.25f, nan, 0.0f};  // 3 wide, 2 high, top row first
  for (const bool little : {true, false}) {
    const std::string p = t.file(little ? "le.pfm" : "be.pfm");
    writePfm(p, 3, 2, v, little, little ? "-1.0" : "1");
    const DisparityMap d = readDisparity(p);
    ASSERT_EQ(d.disp_px.size(), cv::Size(3, 2));
    EXPECT_FLOAT_EQ(d.disp_px.at<float>(0, 0), 1.5f) << "top row is the file's last row";
    EXPECT_FLOAT_EQ(d.disp_px.at<float>(0, 1), 2.0f);
    EXPECT_FLOAT_EQ(d.disp_px.at<float>(1, 0), 10.25f);
    EXPECT_EQ(d.known.at<uchar>(0, 2), 0);  // inf
    EXPECT_EQ(d.known.at<uchar>(1, 1), 0);  // nan
    EXPECT_EQ(d.known.at<uchar>(1, 2), 255);  // 0 is a real disparity in PFM
    EXPECT_EQ(cv::countNonZero(d.known), 4);
  }
  // Writer round trip.
  DisparityMap m;
  m.disp_px = (cv::Mat_<float>(2, 2) << 1, 2, 3, 4);
  m.known = (cv::Mat_<uchar>(2, 2) << 255, 0, 255, 255);
  const std::string p = t.file("rt.pfm");
  lz::io::writeDisparityPfm(p, m);
  const DisparityMap r = readDisparity(p, 1.0, DisparityFormat::Pfm);
  EXPECT_EQ(cv::norm(r.known, m.known, cv::NORM_INF), 0);
  EXPECT_FLOAT_EQ(r.disp_px.at<float>(1, 0), 3);
  EXPECT_FLOAT_EQ(r.disp_px.at<float>(1, 1), 4);
}

TEST(DisparityIo, MalformedFilesNameTheField) {
  Tmp t;
  EXPECT_EQ(fieldOf(t.file("missing.png")), "file");
  EXPECT_EQ(fieldOf(t.file("missing.pfm")), "file");
  auto text = [&](const std::string& name, const std::string& body) {
    std::ofstream(t.file(name), std::ios::binary) << body;
    return t.file(name);
  };
  EXPECT_EQ(fieldOf(text("a.pfm", "P6\n3 2\n-1\n")), "header");
  EXPECT_EQ(fieldOf(text("b.pfm", "PF\n3 2\n-1\n")), "header");
  EXPECT_EQ(fieldOf(text("c.pfm", "Pf\n3 x\n-1\n")), "header");
  EXPECT_EQ(fieldOf(text("d.pfm", "Pf\n0 2\n-1\n")), "size");
  EXPECT_EQ(fieldOf(text("e.pfm", "Pf\n3 2\n0\n")), "scale");
  EXPECT_EQ(fieldOf(text("f.pfm", "Pf\n3 2\n-1\n" + std::string(8, '\0'))), "data");
  EXPECT_EQ(fieldOf(text("g.png", "not a png")), "image");
  EXPECT_EQ(fieldOf(text("h.txt", "x")), "format");
  const std::string rgb = t.file("rgb.png");
  ASSERT_TRUE(cv::imwrite(rgb, cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3))));
  EXPECT_EQ(fieldOf(rgb), "channels");
  const std::string p16 = t.file("as8.png");
  ASSERT_TRUE(cv::imwrite(p16, cv::Mat(4, 4, CV_16U, cv::Scalar(300))));
  EXPECT_THROW(readDisparity(p16, 1.0, DisparityFormat::MiddleburyPng), lz::InputError);
}

TEST(DisparityIo, AloeGroundTruth) {
  const std::string p = std::string(LZ_OPENCV_DATA_DIR) + "/aloeGT.png";
  const DisparityMap d = readDisparity(p);
  ASSERT_EQ(d.disp_px.size(), cv::Size(1282, 1110));
  double hi = 0;
  cv::minMaxLoc(d.disp_px, nullptr, &hi, nullptr, nullptr, d.known);
  EXPECT_NEAR(hi, 211, 5);
  EXPECT_GT(cv::countNonZero(d.known), int(d.known.total() * 0.8));
  EXPECT_LT(cv::countNonZero(d.known), int(d.known.total()));
}

}  // namespace

// lz::io::readImage and writeImage: what cv::imread and cv::imwrite give, through O_CLOEXEC
// descriptors, and an empty image or false where they fail.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "lz/core/file_io.hpp"
#include "lz/io/image_file.hpp"

namespace fs = std::filesystem;

TEST(ImageFile, RoundTripsAsOpenCvDoesAndFailsWhereItFails) {
  const fs::path dir = fs::temp_directory_path() / ("lz_image_file_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  cv::Mat grey(37, 53, CV_8UC1), deep(20, 30, CV_16UC1);
  cv::randu(grey, 0, 256);
  cv::randu(deep, 0, 65535);
  const std::string a = (dir / "a.png").string(), b = (dir / "b.png").string();
  ASSERT_TRUE(lz::io::writeImage(a, grey, {cv::IMWRITE_PNG_COMPRESSION, 1}));
  ASSERT_TRUE(lz::io::writeImage(b, deep));
  const cv::Mat g = lz::io::readImage(a, cv::IMREAD_GRAYSCALE), d = lz::io::readImage(b, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(g.type(), CV_8UC1);
  ASSERT_EQ(d.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(g, grey, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(d, deep, cv::NORM_INF), 0);
  // The same pixels as OpenCV's own reader of the same file.
  EXPECT_EQ(cv::norm(g, cv::imread(a, cv::IMREAD_GRAYSCALE), cv::NORM_INF), 0);
  EXPECT_EQ(lz::io::readImage(a, cv::IMREAD_COLOR).channels(), 3);

  std::string bytes;
  ASSERT_TRUE(lz::readFile(a, bytes));
  ASSERT_TRUE(lz::writeFile((dir / "cut.png").string(), bytes.substr(0, bytes.size() / 3)));
  EXPECT_TRUE(lz::io::readImage((dir / "cut.png").string(), cv::IMREAD_GRAYSCALE).empty()) << "a truncated PNG";
  EXPECT_TRUE(lz::io::readImage((dir / "none.png").string()).empty()) << "a missing file";
  EXPECT_FALSE(lz::io::writeImage((dir / "a.unknown").string(), grey)) << "no encoder for the extension";
  EXPECT_FALSE(lz::io::writeImage((dir / "no/such/dir.png").string(), grey)) << "an unwritable path";
  EXPECT_FALSE(lz::io::writeImage((dir / "empty.png").string(), cv::Mat()));
  fs::remove_all(dir);
}

#pragma once
// Synthetic stereo inputs shared by the matcher tests.
#include <algorithm>
#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "lz/core/error.hpp"
#include "lz/stereo/matcher.hpp"

namespace lz::test {

/// Smooth random texture (blurred noise), CV_8U.
inline cv::Mat texture(cv::Size size, uint64_t seed, double blur = 1.2) {
  cv::Mat img(size, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(img, img, cv::Size(0, 0), blur);
  cv::normalize(img, img, 0, 255, cv::NORM_MINMAX);
  return img;
}

/// The right image of a fronto-parallel scene at constant disparity d: right(x) = left(x + d).
inline cv::Mat shiftLeft(const cv::Mat& left, int d) {
  cv::Mat right(left.size(), left.type(), cv::Scalar(0));
  left.colRange(d, left.cols).copyTo(right.colRange(0, left.cols - d));
  return right;
}

inline double medianOf(std::vector<float> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

/// The key path makeMatcher() rejects cfg with ("no error" if it accepts it).
inline std::string rejectedKey(const stereo::MatcherConfig& cfg) {
  try {
    auto m = stereo::makeMatcher(cfg);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "matcher");
    EXPECT_NE(std::string(e.what()).find(e.field()), std::string::npos);
    return e.field();
  }
  return "no error";
}

}  // namespace lz::test

#pragma once
// Ground-truth disparity files:
//  - Middlebury-style 8-bit PNG: value = disparity * scale, 0 = unknown (scale is a parameter;
//    Aloe in opencv-doc is at full scale, i.e. scale 1).
//  - KITTI 16-bit PNG: disparity = value / 256, 0 = unknown.
//  - PFM ("Pf", grey float): the header's scale sign gives the byte order (negative = little endian),
//    rows are stored bottom to top; inf, nan and negative values are unknown.
// Errors: lz::InputError(path, field, expected).
#include <opencv2/core.hpp>
#include <string>

namespace lz::io {

enum class DisparityFormat {
  Auto,           ///< by extension (.pfm) and PNG bit depth (8-bit Middlebury, 16-bit KITTI)
  MiddleburyPng,  ///< 8-bit PNG, value / scale
  KittiPng,       ///< 16-bit PNG, value / 256
  Pfm,            ///< portable float map
};

struct DisparityMap {
  cv::Mat disp_px;  ///< CV_32F disparity in pixels (0 where unknown)
  cv::Mat known;    ///< CV_8U, 255 where the truth is known
};

/// png8_scale: Middlebury 8-bit PNG value per pixel of disparity (ignored for KITTI and PFM).
DisparityMap readDisparity(const std::string& path, double png8_scale = 1.0,
                           DisparityFormat format = DisparityFormat::Auto);

/// Writers (tests, simulated scenes). PFM is written little-endian, bottom row first; unknown
/// pixels are written as +inf. KITTI: round(d * 256), unknown = 0.
void writeDisparityPfm(const std::string& path, const DisparityMap& d);
void writeDisparityKitti(const std::string& path, const DisparityMap& d);

}  // namespace lz::io

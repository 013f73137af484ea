#pragma once
// OpenCV image lists (the stereo_calib sample's format): an XML or YAML FileStorage with an
// `imagelist` sequence of file names, alternating left and right.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace lz::io {

struct StereoImagePair {
  std::string left, right;  ///< file paths; relative names in a list are resolved against the list's folder
};

/// Reads an image list with an even number of entries (left, right, left, right, ...).
/// Throws lz::InputError(path, "imagelist", ...) if the file is missing, unparsable, or the list is
/// empty, odd-sized or has a non-string entry.
std::vector<StereoImagePair> readStereoImageList(const std::string& path);

/// cv::imread as 8-bit grayscale. Throws lz::InputError(path, "file", ...) if missing or undecodable.
cv::Mat readGrayImage(const std::string& path);

}  // namespace lz::io

#include "lz/io/image_file.hpp"

#include <opencv2/imgcodecs.hpp>

#include "lz/core/file_io.hpp"

namespace lz::io {

cv::Mat readImage(const std::string& path, int flags) {
  std::string bytes;
  if (!lz::readFile(path, bytes) || bytes.empty()) return cv::Mat();
  const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1, bytes.data());
  try {
    return cv::imdecode(raw, flags);
  } catch (const cv::Exception&) {
    return cv::Mat();  // a decoder that throws on a malformed file, as cv::imread returns empty
  }
}

bool writeImage(const std::string& path, const cv::Mat& img, const std::vector<int>& params) {
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || img.empty()) return false;
  std::vector<uchar> buf;
  try {
    if (!cv::imencode(path.substr(dot), img, buf, params)) return false;
  } catch (const cv::Exception&) {
    return false;
  }
  return lz::writeFile(path, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

}  // namespace lz::io

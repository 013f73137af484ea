#include "lz/io/image_list.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "lz/core/error.hpp"
#include "lz/core/file_io.hpp"
#include "lz/io/image_file.hpp"

namespace lz::io {

namespace fs = std::filesystem;

std::vector<StereoImagePair> readStereoImageList(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw InputError(path, "file", "expected an existing image list file (not found)");
  std::string text;  // read here, not by FileStorage's fopen: O_CLOEXEC (lz/core/file_io.hpp)
  if (!lz::readFile(path, text)) throw InputError(path, "file", "expected a readable image list file");
  cv::FileStorage store;
  try {
    if (text.empty() || !store.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY))
      throw InputError(path, "file", "expected an OpenCV XML/YAML image list (could not be parsed)");
  } catch (const cv::Exception& e) {
    throw InputError(path, "file", std::string("expected an OpenCV XML/YAML image list (") + e.what() + ")");
  }
  const cv::FileNode list = store["imagelist"];
  if (list.empty() || list.isNone() || !list.isSeq())
    throw InputError(path, "imagelist", "expected a sequence of image file names (alternating left, right)");
  if (list.size() == 0 || list.size() % 2 != 0)
    throw InputError(
        path, "imagelist",
        fmt::format("expected an even, non-zero number of file names (left, right, ...), got {}", list.size()));
  const fs::path dir = fs::path(path).parent_path();
  std::vector<std::string> names;
  for (const cv::FileNode& n : list) {
    if (!n.isString())
      throw InputError(path, fmt::format("imagelist[{}]", names.size()), "expected a file name string");
    const fs::path p(static_cast<std::string>(n));
    names.push_back((p.is_absolute() ? p : dir / p).string());
  }
  std::vector<StereoImagePair> pairs;
  for (size_t i = 0; i + 1 < names.size(); i += 2) pairs.push_back({names[i], names[i + 1]});
  return pairs;
}

cv::Mat readGrayImage(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path, "file", "expected an existing image file (not found)");
  cv::Mat img;
  try {
    img = lz::io::readImage(path, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    throw InputError(path, "file", std::string("expected a decodable image (") + e.what() + ")");
  }
  if (img.empty()) throw InputError(path, "file", "expected a decodable image (cv::imread failed)");
  return img;
}

}  // namespace lz::io

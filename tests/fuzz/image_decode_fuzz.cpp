// libFuzzer: the image path a replay or lz-eval reads frames through (lz::io::readGrayImage: the
// file's bytes decoded by OpenCV, then checked). A Mat or lz::InputError; anything else is a bug.
#include <cstdint>

#include "fuzz_util.hpp"
#include "lz/core/error.hpp"
#include "lz/io/image_list.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = lz::fuzz::scratch() / "frame.png";
  lz::fuzz::writeFile(path, data, size);
  try {
    const cv::Mat m = lz::io::readGrayImage(path.string());
    (void)m.total();
  } catch (const lz::InputError&) {
  }
  return 0;
}

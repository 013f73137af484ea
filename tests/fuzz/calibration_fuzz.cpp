// libFuzzer: the calibration loaders (OpenCV YAML and Kalibr camchain, chosen by content as
// readAnyStereoCalibration does). Load or lz::InputError; anything else is a bug.
#include <cstdint>

#include "fuzz_util.hpp"
#include "lz/core/error.hpp"
#include "lz/io/kalibr.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = lz::fuzz::scratch() / "calib.yaml";
  lz::fuzz::writeFile(path, data, size);
  try {
    (void)lz::io::readAnyStereoCalibration(path.string());
  } catch (const lz::InputError&) {
  }
  return 0;
}

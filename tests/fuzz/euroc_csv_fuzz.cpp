// libFuzzer: the EuRoC CSV reader. The first byte picks the file the rest becomes (imu0/data.csv,
// cam0/data.csv or lz_truth.csv); the other files are minimal and valid. Read or lz::InputError.
#include <cstdint>
#include <filesystem>

#include "fuzz_util.hpp"
#include "lz/core/error.hpp"
#include "lz/io/euroc.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  namespace fs = std::filesystem;
  const fs::path root = lz::fuzz::scratch() / "euroc";
  const fs::path mav0 = root / "mav0";
  static const bool made = [&] {
    for (const char* d : {"cam0/data", "cam1/data", "imu0"}) fs::create_directories(mav0 / d);
    return true;
  }();
  (void)made;
  const std::string cam = "#timestamp [ns],filename\n1000,1000.png\n2000,2000.png\n";
  const std::string imu = "#timestamp [ns],w_RS_S_x,w_RS_S_y,w_RS_S_z,a_RS_S_x,a_RS_S_y,a_RS_S_z\n1000,0,0,0,0,0,9.81\n";
  lz::fuzz::writeFile(mav0 / "cam0" / "data.csv", cam);
  lz::fuzz::writeFile(mav0 / "cam1" / "data.csv", cam);
  lz::fuzz::writeFile(mav0 / "imu0" / "data.csv", imu);
  std::error_code ec;
  fs::remove(mav0 / "lz_truth.csv", ec);
  const fs::path target = data[0] % 3 == 0   ? mav0 / "imu0" / "data.csv"
                          : data[0] % 3 == 1 ? mav0 / "cam0" / "data.csv"
                                             : mav0 / "lz_truth.csv";
  lz::fuzz::writeFile(target, data + 1, size - 1);
  try {
    const lz::io::EurocReader reader(root.string());
    (void)reader.frames().size();
  } catch (const lz::InputError&) {
  }
  return 0;
}

#pragma once
// Shared by the libFuzzer targets: a private scratch folder (in /dev/shm when there is one) and a
// helper that writes the fuzz input to a file there, since our loaders read files by path.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace lz::fuzz {

inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    std::error_code ec;
    const std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec) ? std::filesystem::path("/dev/shm")
                                                                                       : std::filesystem::temp_directory_path();
    auto d = base / ("lz_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline void writeFile(const std::filesystem::path& p, const uint8_t* data, size_t size) {
  std::FILE* f = std::fopen(p.c_str(), "wb");
  if (!f) return;
  if (size > 0) std::fwrite(data, 1, size, f);
  std::fclose(f);
}

inline void writeFile(const std::filesystem::path& p, const std::string& text) {
  writeFile(p, reinterpret_cast<const uint8_t*>(text.data()), text.size());
}

}  // namespace lz::fuzz

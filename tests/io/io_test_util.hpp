#pragma once
// A per-test temporary folder for the io tests, removed when the test ends.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>

namespace lz::test {

class IoTempDir {
 public:
  explicit IoTempDir(const std::string& tag) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("lz_io_" + tag + "_" + std::string(info->name()) + "_" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~IoTempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  IoTempDir(const IoTempDir&) = delete;
  IoTempDir& operator=(const IoTempDir&) = delete;
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  const std::filesystem::path& path() const { return path_; }
  std::string str() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace lz::test

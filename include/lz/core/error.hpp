#pragma once
// Error types. Library code throws these and never exits; main() maps InputError to exit code 2.
#include <stdexcept>
#include <string>

namespace lz {

/// Bad user input: a config, calibration, image or data file that is malformed.
/// what() reads "<file>: <field>: <what was expected>".
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, const std::string& field, const std::string& expected)
      : std::runtime_error(file + ": " + field + ": " + expected),
        file_(file), field_(field), expected_(expected) {}
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  const std::string& expected() const { return expected_; }

 private:
  std::string file_;
  std::string field_;
  std::string expected_;
};

}  // namespace lz

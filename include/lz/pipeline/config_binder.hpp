#pragma once
// Binds a YAML mapping to config struct fields declared once per section. The same binding code
// loads (type, range and unknown-key checks, errors naming file and key path) and prints the
// effective config with each field's one-line doc.
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <functional>
#include <limits>
#include <ostream>
#include <set>
#include <string>
#include <vector>

namespace lz::pipeline {

class ConfigBinder {
 public:
  enum class Mode { Load, Print };

  /// node: the mapping for this level (may be null/absent: then every field keeps its default).
  /// file: shown in errors. path: key prefix, e.g. "matcher". out: where Print mode writes.
  ConfigBinder(Mode mode, YAML::Node node, std::string file, std::string path, std::ostream* out = nullptr,
               int indent = 0);

  void field(const char* key, double& v, double lo, double hi, const char* doc);
  void field(const char* key, int& v, int lo, int hi, const char* doc);
  void field(const char* key, uint64_t& v, const char* doc);
  void field(const char* key, bool& v, const char* doc);
  void field(const char* key, std::string& v, const char* doc);
  /// A string restricted to choices.
  void choice(const char* key, std::string& v, const std::vector<std::string>& choices, const char* doc);
  /// A nested mapping.
  void section(const char* key, const std::function<void(ConfigBinder&)>& bind);

  /// Load mode: throws lz::InputError for any key in this mapping that no field() consumed.
  void finish();
  std::string keyPath(const char* key) const;
  /// True in Load mode (e.g. to apply a preset between a key and the keys that override it).
  bool loading() const { return mode_ == Mode::Load; }
  const std::string& file() const { return file_; }

 private:
  template <class T>
  bool fetch(const char* key, T& v, const char* expected);
  template <class T>
  void print(const char* key, const T& v, const char* doc);
  Mode mode_;
  YAML::Node node_;
  std::string file_, path_;
  std::ostream* out_;
  int indent_;
  std::set<std::string> seen_;
};

}  // namespace lz::pipeline

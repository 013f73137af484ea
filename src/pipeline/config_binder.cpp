#include "lz/pipeline/config_binder.hpp"

#include <fmt/format.h>

#include <cmath>
#include <sstream>

#include "lz/core/error.hpp"

namespace lz::pipeline {

ConfigBinder::ConfigBinder(Mode mode, YAML::Node node, std::string file, std::string path,
                           std::ostream* out, int indent)
    : mode_(mode), node_(std::move(node)), file_(std::move(file)), path_(std::move(path)), out_(out),
      indent_(indent) {
  if (mode_ == Mode::Load && node_ && !node_.IsNull() && !node_.IsMap()) {
    throw InputError(file_, path_.empty() ? "(top level)" : path_, "expected a mapping of keys");
  }
}

std::string ConfigBinder::keyPath(const char* key) const {
  return path_.empty() ? std::string(key) : path_ + "." + key;
}

template <class T>
bool ConfigBinder::fetch(const char* key, T& v, const char* expected) {
  seen_.insert(key);
  if (!node_ || node_.IsNull() || !node_.IsMap()) return false;
  const YAML::Node n = node_[key];
  if (!n) return false;
  if (!n.IsScalar()) throw InputError(file_, keyPath(key), std::string("expected ") + expected);
  try {
    v = n.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(file_, keyPath(key),
                     fmt::format("expected {}, got '{}'", expected, n.Scalar()));
  }
  return true;
}

template <class T>
void ConfigBinder::print(const char* key, const T& v, const char* doc) {
  if (!out_) return;
  std::ostringstream val;
  if constexpr (std::is_same_v<T, bool>) {
    val << (v ? "true" : "false");
  } else if constexpr (std::is_same_v<T, std::string>) {
    val << '"' << v << '"';
  } else {
    val << v;
  }
  *out_ << std::string(static_cast<size_t>(indent_), ' ') << key << ": " << val.str();
  const int pad = 34 - indent_ - static_cast<int>(std::string(key).size() + val.str().size());
  *out_ << std::string(static_cast<size_t>(std::max(1, pad)), ' ') << "# " << doc << "\n";
}

void ConfigBinder::field(const char* key, double& v, double lo, double hi, const char* doc) {
  if (mode_ == Mode::Print) return print(key, v, doc);
  if (fetch(key, v, "a number")) {
    if (!std::isfinite(v) || v < lo || v > hi) {
      throw InputError(file_, keyPath(key), fmt::format("expected a number in [{}, {}], got {}", lo, hi, v));
    }
  }
}

void ConfigBinder::field(const char* key, int& v, int lo, int hi, const char* doc) {
  if (mode_ == Mode::Print) return print(key, v, doc);
  if (fetch(key, v, "an integer")) {
    if (v < lo || v > hi) {
      throw InputError(file_, keyPath(key), fmt::format("expected an integer in [{}, {}], got {}", lo, hi, v));
    }
  }
}

void ConfigBinder::field(const char* key, uint64_t& v, const char* doc) {
  if (mode_ == Mode::Print) return print(key, v, doc);
  fetch(key, v, "a non-negative integer");
}

void ConfigBinder::field(const char* key, bool& v, const char* doc) {
  if (mode_ == Mode::Print) return print(key, v, doc);
  fetch(key, v, "true or false");
}

void ConfigBinder::field(const char* key, std::string& v, const char* doc) {
  if (mode_ == Mode::Print) return print(key, v, doc);
  fetch(key, v, "a string");
}

void ConfigBinder::choice(const char* key, std::string& v, const std::vector<std::string>& choices,
                          const char* doc) {
  if (mode_ == Mode::Print) return print(key, v, doc);
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : " | ") + c;
  if (fetch(key, v, ("one of " + list).c_str())) {
    for (const auto& c : choices) {
      if (c == v) return;
    }
    throw InputError(file_, keyPath(key), fmt::format("expected one of {}, got '{}'", list, v));
  }
}

void ConfigBinder::section(const char* key, const std::function<void(ConfigBinder&)>& bind) {
  seen_.insert(key);
  if (mode_ == Mode::Print) {
    if (out_) *out_ << std::string(static_cast<size_t>(indent_), ' ') << key << ":\n";
    ConfigBinder sub(mode_, YAML::Node(), file_, keyPath(key), out_, indent_ + 2);
    bind(sub);
    return;
  }
  YAML::Node n;
  if (node_ && node_.IsMap()) n = node_[key];
  ConfigBinder sub(mode_, n, file_, keyPath(key), out_, indent_ + 2);
  bind(sub);
  sub.finish();
}

void ConfigBinder::finish() {
  if (mode_ != Mode::Load || !node_ || !node_.IsMap()) return;
  for (const auto& kv : node_) {
    // A key that is not a scalar (YAML's "? [a, b]": found by fuzzing) has no name to look up.
    if (!kv.first.IsScalar()) {
      throw InputError(file_, path_.empty() ? std::string("(top level)") : path_,
                       fmt::format("expected plain key names, got a {} as a key at line {}",
                                   kv.first.IsMap() ? "map" : kv.first.IsSequence() ? "sequence" : "null",
                                   kv.first.Mark().line + 1));
    }
    const std::string k = kv.first.as<std::string>();
    if (!seen_.count(k)) {
      std::string known;
      for (const auto& s : seen_) known += (known.empty() ? "" : ", ") + s;
      throw InputError(file_, keyPath(k.c_str()), "unknown key (known here: " + known + ")");
    }
  }
}

}  // namespace lz::pipeline

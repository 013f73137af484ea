#pragma once
// Helpers for graph tests: run the real pipeline in-process and collect its decisions.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "lz/pipeline/graph_config.hpp"
#include "lz/pipeline/runner.hpp"

namespace lz::test {

struct Run {
  std::vector<pipeline::DecisionRecord> decisions;
  pipeline::RunResult result;
  uint64_t offered = 0, admitted = 0, dropped = 0, late = 0, deadline_aborts = 0, bad_frames = 0;
  int max_in_flight_seen = 0;
  int max_in_graph_seen = 0;
};

inline Run runPipeline(const pipeline::GraphConfig& cfg, capture::Source& src) {
  Run r;
  pipeline::PipelineRunner runner(cfg);
  r.result = runner.run(src, [&](const pipeline::DecisionRecord& d) { r.decisions.push_back(d); }, nullptr);
  const auto& m = runner.monitor();
  r.offered = m.frames_offered;
  r.admitted = m.frames_admitted;
  r.dropped = m.frames_dropped;
  r.late = m.late_results;
  r.deadline_aborts = m.deadline_aborts;
  r.bad_frames = m.bad_frames;
  r.max_in_flight_seen = m.max_in_flight_seen;
  r.max_in_graph_seen = m.max_in_graph_seen;
  return r;
}

inline Run runPipeline(const pipeline::GraphConfig& cfg) {
  auto src = pipeline::makeSource(cfg);
  return runPipeline(cfg, *src);
}

/// A graph config from YAML text plus overrides (file name "test.yaml").
inline pipeline::GraphConfig graphFrom(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  return pipeline::parseGraphConfig(yaml, "test.yaml", sets);
}

/// Records a source's whole stream once and replays it (images shared, not copied), so that two
/// runs that differ only in how they process the frames see the very same input without rendering
/// it twice. rewind() starts the replay over.
class RecordedSource : public capture::Source {
 public:
  explicit RecordedSource(capture::Source& src) : calib_(src.calibration()), describe_("recorded " + src.describe()) {
    capture::SourceEvent ev;
    while (src.next(ev)) {
      events_.push_back(ev);
      frames_ += ev.kind == capture::SourceEvent::Kind::Frame;
      ev = capture::SourceEvent{};
    }
  }
  bool next(capture::SourceEvent& ev) override {
    if (pos_ >= events_.size()) return false;
    ev = events_[pos_++];
    return true;
  }
  void rewind() { pos_ = 0; }
  const StereoCalibration& calibration() const override { return calib_; }
  size_t frameCount() const override { return frames_; }
  std::string describe() const override { return describe_; }

 private:
  StereoCalibration calib_;
  std::string describe_;
  std::vector<capture::SourceEvent> events_;
  size_t pos_ = 0, frames_ = 0;
};

/// A fresh empty temp folder, removed by the destructor.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& tag) {
    path = std::filesystem::temp_directory_path() /
           ("lz_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(reinterpret_cast<uintptr_t>(this)));
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

/// Runs a shell command, returns its exit code and captures stdout+stderr.
inline int runCommand(const std::string& cmd, std::string& output) {
  output.clear();
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, p)) output.append(buf, n);
  const int st = ::pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

inline std::string binary(const std::string& name) { return std::string(LZ_BINARY_DIR) + "/src/apps/" + name; }

/// A file's whole text ("" when it cannot be read).
inline std::string readFile(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// The lines of a text, without their line ends.
inline std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

}  // namespace lz::test

#include "lz/pipeline/trial_journal.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "lz/core/error.hpp"
#include "lz/core/file_io.hpp"
#include "lz/io/image_file.hpp"

namespace lz::pipeline {

namespace fs = std::filesystem;

namespace {

constexpr const char* kMagic = "lz-trial-journal 1";

struct Fnv {
  uint64_t h = 1469598103934665603ULL;
  void add(const char* p, size_t n) {
    for (size_t i = 0; i < n; ++i) {
      h ^= static_cast<unsigned char>(p[i]);
      h *= 1099511628211ULL;
    }
  }
  void add(const std::string& s) {
    add(s.data(), s.size());
    add("\0", 1);  // "ab","c" differs from "a","bc"
  }
  std::string hex() const { return fmt::format("{:016x}", h); }
};

// Doubles round-trip exactly (17 significant digits); NaN as "nan", which strtod reads back.
std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.17g}", v) : std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf"); }

// A reason on one line: the journal's fields are separated by tabs and records by newlines.
std::string oneLine(const std::string& s) {
  std::string out = s;
  for (char& c : out) {
    if (c == '\t' || c == '\n' || c == '\r') c = ' ';
  }
  return out;
}

bool decisionFrom(const std::string& s, Decision& d) {
  for (const Decision c : {Decision::Land, Decision::Abort, Decision::Unknown}) {
    if (s == toString(c)) {
      d = c;
      return true;
    }
  }
  return false;
}

std::vector<std::string> splitTabs(const std::string& line) {
  std::vector<std::string> out;
  size_t start = 0;
  for (;;) {
    const size_t tab = line.find('\t', start);
    out.push_back(line.substr(start, tab == std::string::npos ? std::string::npos : tab - start));
    if (tab == std::string::npos) return out;
    start = tab + 1;
  }
}

bool toDouble(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

template <typename Int>
bool toInt(const std::string& s, Int& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long long x = std::strtoll(s.c_str(), &end, 10);
  if (end != s.c_str() + s.size() || errno != 0) return false;
  v = static_cast<Int>(x);
  return true;
}

/// Reads "name<TAB>fields..." lines in a fixed order; any mismatch fails the whole file.
class Reader {
 public:
  explicit Reader(std::istream& in) : in_(in) {}
  bool next(const char* name, std::vector<std::string>& fields) {
    std::string line;
    if (!std::getline(in_, line)) return false;
    fields = splitTabs(line);
    if (fields.empty() || fields[0] != name) return false;
    fields.erase(fields.begin());
    return true;
  }

 private:
  std::istream& in_;
};

}  // namespace

std::string campaignKey(const CampaignOptions& o, const std::string& salt) {
  Fnv f;
  f.add(salt);
  f.add(o.graph_file.empty() ? std::string("(built-in)") : fileFingerprint(o.graph_file));
  for (const auto& s : o.sets) f.add(s);
  f.add(o.deterministic ? "deterministic" : "live");
  f.add(o.compare);
  f.add(std::to_string(o.rules.unknown_hold_frames));
  return f.hex();
}

std::string fileFingerprint(const std::string& path) {
  lz::InFile in(path, std::ios::binary);
  if (!in) return "";
  Fnv f;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    f.add(buf, static_cast<size_t>(in.gcount()));
  }
  return f.hex();
}

TrialJournal::TrialJournal(std::string dir, std::string key) : dir_(std::move(dir)), key_(std::move(key)) {}

std::string TrialJournal::path(const std::string& row_name, int trial, bool snapshot) const {
  return (fs::path(dir_) / fmt::format("{}-{}{}-{}.txt", row_name, trial, snapshot ? "-snapshot" : "", key_)).string();
}

void TrialJournal::save(const std::string& row_name, bool snapshot, const TrialRun& t) const {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  const std::string file = path(row_name, t.trial, snapshot);
  std::ostringstream o;
  o << kMagic << '\n' << "key\t" << key_ << '\n' << "row\t" << row_name << '\n';
  o << fmt::format("run\t{}\t{}\t{}\t{}\t{}\n", t.trial, t.seed, t.expect_land ? 1 : 0, t.truth_safe_last,
                   t.truth_textured_last);
  o << fmt::format("stats\t{}\t{}\t{}\t{}\t{}\t{}\n", num(t.wall_s), t.frames_run, t.deadline_aborts, t.dropped,
                   num(t.compare_s), t.snapshot_seq);
  const Agreement& g = t.agreement;
  o << fmt::format("agreement\t{}\t{}\t{}\t{}\t{}\t{}\n", g.frames, g.same, g.differ, g.a_right, g.b_right, g.unscored);
  o << "outcomes\t" << t.outcomes.size() << '\n';
  for (const TrialOutcome& x : t.outcomes) {
    o << fmt::format("outcome\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\n", x.landed ? 1 : 0, x.stop_seq, toString(x.stop_decision),
                     num(x.stop_altitude_m), x.truth_safe_at_stop, x.frames, x.hold_frames, x.resolving_frames,
                     oneLine(x.stop_reason));
  }
  o << "samples\t" << t.samples.size() << '\n';
  for (const TrialSample& s : t.samples) {
    o << fmt::format("sample\t{}\t{}\t{}\n", num(s.altitude_m), num(s.e_filtered_px), num(s.slope_deg));
  }
  o << "differences\t" << t.differences.size() << '\n';
  for (const DecisionDifference& d : t.differences) {
    o << fmt::format("difference\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\n", d.seq, num(d.altitude_m), d.footprint_safe, d.textured,
                     toString(d.a), toString(d.b), oneLine(d.a_reason), oneLine(d.b_reason));
  }
  o << "end\n";
  const std::string png = file.substr(0, file.size() - 4) + ".png";
  if (!t.snapshot.empty()) {
    bool ok = false;
    try {
      ok = lz::io::writeImage(png, t.snapshot);
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok) throw InputError(png, "--out", "a writable folder for the campaign's journal");
  }
  const std::string tmp = file + fmt::format(".tmp{}", ::getpid());
  {
    lz::OutFile f(tmp, std::ios::trunc);
    f << o.str();
    f.close();
    if (!f) throw InputError(tmp, "--out", "a writable folder for the campaign's journal");
  }
  fs::rename(tmp, file, ec);
  if (ec) throw InputError(file, "--out", "a writable folder for the campaign's journal (" + ec.message() + ")");
}

bool TrialJournal::load(const std::string& row_name, int trial, bool snapshot, TrialRun& out) const {
  const std::string file = path(row_name, trial, snapshot);
  lz::InFile in(file);
  if (!in) return false;
  std::string line;
  if (!std::getline(in, line) || line != kMagic) return false;
  Reader r(in);
  std::vector<std::string> f;
  TrialRun t;
  if (!r.next("key", f) || f.size() != 1 || f[0] != key_) return false;
  if (!r.next("row", f) || f.size() != 1 || f[0] != row_name) return false;
  int expect = 0;
  if (!r.next("run", f) || f.size() != 5 || !toInt(f[0], t.trial) || t.trial != trial || !toInt(f[1], t.seed) ||
      !toInt(f[2], expect) || !toInt(f[3], t.truth_safe_last) || !toInt(f[4], t.truth_textured_last)) {
    return false;
  }
  t.expect_land = expect != 0;
  if (!r.next("stats", f) || f.size() != 6 || !toDouble(f[0], t.wall_s) || !toInt(f[1], t.frames_run) ||
      !toInt(f[2], t.deadline_aborts) || !toInt(f[3], t.dropped) || !toDouble(f[4], t.compare_s) ||
      !toInt(f[5], t.snapshot_seq)) {
    return false;
  }
  Agreement& g = t.agreement;
  if (!r.next("agreement", f) || f.size() != 6 || !toInt(f[0], g.frames) || !toInt(f[1], g.same) ||
      !toInt(f[2], g.differ) || !toInt(f[3], g.a_right) || !toInt(f[4], g.b_right) || !toInt(f[5], g.unscored)) {
    return false;
  }
  size_t n = 0;
  if (!r.next("outcomes", f) || f.size() != 1 || !toInt(f[0], n) || n > 16) return false;
  for (size_t i = 0; i < n; ++i) {
    TrialOutcome x;
    int landed = 0;
    if (!r.next("outcome", f) || f.size() != 9 || !toInt(f[0], landed) || !toInt(f[1], x.stop_seq) ||
        !decisionFrom(f[2], x.stop_decision) || !toDouble(f[3], x.stop_altitude_m) || !toInt(f[4], x.truth_safe_at_stop) ||
        !toInt(f[5], x.frames) || !toInt(f[6], x.hold_frames) || !toInt(f[7], x.resolving_frames)) {
      return false;
    }
    x.landed = landed != 0;
    x.stop_reason = f[8];
    t.outcomes.push_back(std::move(x));
  }
  if (!r.next("samples", f) || f.size() != 1 || !toInt(f[0], n) || n > 10000000) return false;
  t.samples.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    TrialSample s;
    if (!r.next("sample", f) || f.size() != 3 || !toDouble(f[0], s.altitude_m) || !toDouble(f[1], s.e_filtered_px) ||
        !toDouble(f[2], s.slope_deg)) {
      return false;
    }
    t.samples.push_back(s);
  }
  if (!r.next("differences", f) || f.size() != 1 || !toInt(f[0], n) || n > 10000000) return false;
  for (size_t i = 0; i < n; ++i) {
    DecisionDifference d;
    if (!r.next("difference", f) || f.size() != 8 || !toInt(f[0], d.seq) || !toDouble(f[1], d.altitude_m) ||
        !toInt(f[2], d.footprint_safe) || !toInt(f[3], d.textured) || !decisionFrom(f[4], d.a) || !decisionFrom(f[5], d.b)) {
      return false;
    }
    d.a_reason = f[6];
    d.b_reason = f[7];
    t.differences.push_back(std::move(d));
  }
  if (!r.next("end", f) || !f.empty()) return false;
  if (snapshot) {
    const std::string png = file.substr(0, file.size() - 4) + ".png";
    if (fs::exists(png)) t.snapshot = lz::io::readImage(png, cv::IMREAD_COLOR);
  }
  t.resumed = true;
  out = std::move(t);
  return true;
}

}  // namespace lz::pipeline

#include "lz/pipeline/trial_campaign.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <thread>
#include <unistd.h>

#include "lz/core/error.hpp"
#include "lz/capture/sim_source.hpp"
#include "lz/pipeline/runner.hpp"
#include "lz/pipeline/trial_journal.hpp"
#include "lz/sim/seed.hpp"
#include "lz/core/file_io.hpp"
#include "lz/io/image_file.hpp"

namespace lz::pipeline {

namespace fs = std::filesystem;

const std::vector<CampaignRow>& campaignRows() {
  static const std::vector<CampaignRow> kRows = {
      // Table 1: the monocular trials.
      {"water", "Water", 1, "water", "pond (4 m radius) whose surface ripples under the downwash", {}, 0},
      {"ground", "Solid ground/roof", 1, "flat", "flat textured soil or a flat roof", {}, 0},
      {"grass", "Grass", 1, "grass", "grass, blades up to 8 cm, swaying in the downwash", {}, 0},
      {"leaves", "Fallen leaves", 1, "leaves", "fallen leaves on soil, blown away by the downwash", {}, 0},
      {"trees", "Trees", 1, "trees", "tree crowns (top 2.5 m) whose leaves move", {}, 0},
      // Table 3: the stereo trials.
      {"short_grass", "Short grass", 3, "grass", "short grass, blades up to 8 cm (other seeds)", {}, 100},
      {"tarmac", "Tarmac", 3, "tarmac", "metalled road: dark, fine-grained", {}, 0},
      {"chairs", "Chair", 3, "chairs", "outdoor lounge chairs (seat 0.35 m, backrest to 0.8 m) on a lawn", {}, 0},
      {"box", "Box", 3, "box", "0.3 x 0.4 x 0.3 m box under the drone", {}, 0},
      {"tables", "Tables", 3, "tables", "concrete tables (0.75 m) with benches (0.45 m)", {}, 0},
      {"concrete", "Concrete", 3, "flat", "flat concrete (flat textured plane, other seeds)", {}, 200},
      {"steps", "Steps", 3, "steps", "concrete staircase, 17 cm rise, 30 cm tread", {}, 0},
      {"stones", "Stones", 3, "stones", "large elliptical stones (0.3 m major axis, 13-19 cm high), a heap under the drone", {}, 0},
      {"tall_grass", "Tall grass", 3, "tall_grass", "tall grass, blades up to 30 cm", {}, 0},
      {"textureless", "Textureless", 3, "textureless", "uniformly coloured court (12 m square): cannot be vouched for",
       {"sim.scene.textureless_half_m=6"}, 0},
  };
  return kRows;
}

std::vector<CampaignRow> selectCampaignRows(const std::vector<std::string>& names) {
  const auto& all = campaignRows();
  std::vector<CampaignRow> out;
  for (const auto& n : names) {
    const auto it = std::find_if(all.begin(), all.end(), [&](const CampaignRow& r) { return r.name == n; });
    if (it == all.end()) {
      std::vector<std::string> known;
      for (const auto& r : all) known.push_back(r.name);
      throw InputError("command line", "--rows", fmt::format("rows from: {} (got '{}')", fmt::join(known, ", "), n));
    }
    if (std::any_of(out.begin(), out.end(), [&](const CampaignRow& r) { return r.name == n; })) {
      throw InputError("command line", "--rows", fmt::format("each row once (got '{}' twice)", n));
    }
    out.push_back(*it);
  }
  return out;
}

const std::vector<TrialMode>& campaignModes() {
  static const std::vector<TrialMode> kModes = {TrialMode::Fused, TrialMode::StereoAlone, TrialMode::MonoAlone};
  return kModes;
}

const char* modeName(TrialMode m) {
  switch (m) {
    case TrialMode::Fused: return "fused";
    case TrialMode::StereoAlone: return "stereo";
    case TrialMode::MonoAlone: return "mono";
  }
  return "?";
}

const char* modeTitle(TrialMode m) {
  switch (m) {
    case TrialMode::Fused: return "Fused (stereo + monocular)";
    case TrialMode::StereoAlone: return "Stereo cue alone";
    case TrialMode::MonoAlone: return "Monocular cue alone";
  }
  return "?";
}

const std::vector<std::string>& campaignDescentSets() {
  static const std::vector<std::string> kSets = {"runtime.deterministic=true",
                                                 "sim.fps=8",
                                                 "sim.trajectory.start_alt_m=2",
                                                 "sim.trajectory.end_alt_m=1",
                                                 "sim.trajectory.hover_start_s=0.3",
                                                 "sim.trajectory.hover_end_s=0",
                                                 "outputs.print_config=false",
                                                 "runtime.stats_period_ms=0"};
  return kSets;
}

const std::vector<std::string>& campaignLiveSets() {
  static const std::vector<std::string> kSets = {"runtime.deterministic=false", "source.realtime=true",
                                                 "source.render_ahead=true", "outputs.print_config=false",
                                                 "runtime.stats_period_ms=0"};
  return kSets;
}

const std::vector<CampaignVariation>& robustnessVariations() {
  // Each rig's search from its own f*B: a window of about 1.14 f*B disparities sliding from f*B/(2h)
  // inside a range of about 1.9 f*B (reaching 0.5 m), as the built-in graph's 96 in 160 at f*B = 84.
  static const std::vector<CampaignVariation> kVariations = {
      {"fast_descent", "1 m/s, twice the descent rate: the height the region comes from moves twice as far a frame",
       {"sim.trajectory.descent_mps=1.0"}},
      {"sway_8deg", "8 deg of sway, twice the campaign's largest: gusts move the footprint and spread its disparity",
       {"sim.trajectory.sway_deg=8"}},
      {"noisy", "sensor noise 6 grey levels, 4x the default: a small sensor in poor light", {"sim.render.noise_sigma=6"}},
      {"low_contrast", "half the light and flat shading (gain 0.5, ambient 0.7): dusk or overcast",
       {"sim.render.gain=0.5", "sim.render.ambient=0.7"}},
      {"vga_global_shutter", "752x480, f = 420 px (83 deg), B = 0.11 m: a global-shutter VGA pair; f*B = 46 px at 1 m",
       {"sim.rig.width=752", "sim.rig.height=480", "sim.rig.focal_px=420", "sim.rig.baseline_m=0.11",
        "matcher.num_disparities=96", "matcher.search_window_px=64"}},
      {"zed_2k", "2208x1242 at 15 Hz, f = 1207.5 px, B = 0.12 m: the paper's ZED at 2K; f*B = 145 px at 1 m",
       {"sim.rig.width=2208", "sim.rig.height=1242", "sim.rig.focal_px=1207.5", "sim.fps=15",
        "matcher.num_disparities=288", "matcher.search_window_px=176", "runtime.prefault_mb=256"}},
  };
  return kVariations;
}

VariationSummary summarise(const CampaignResult& r, const CampaignVariation& v) {
  VariationSummary s;
  s.variation = v;
  for (const auto& run : r.runs) {
    ++s.descents;
    s.fused_false_lands += run.falseLand(0);
    const bool safe_textured = run.truth_safe_last == 1 && run.truth_textured_last != 0;
    s.safe_textured += safe_textured;
    s.safe_textured_landed += safe_textured && run.outcomes.at(0).landed;
    s.deadline_aborts += run.deadline_aborts;
    s.dropped += run.dropped;
    s.resumed += run.resumed ? 1 : 0;
  }
  for (size_t i = 0; i < r.rows.size(); ++i) {
    int n = 0, ok = 0;
    for (const auto& run : r.runs) {
      if (run.row != i) continue;
      ++n;
      ok += run.success(0);
    }
    if (ok < n) s.failed_rows.push_back(fmt::format("{} ({} of {})", r.rows[i].name, ok, n));
  }
  return s;
}

namespace {

/// A uniform number in [0, 1) from (seed, k), the same on every platform.
double seedUnit(uint64_t seed, uint64_t k) {
  return static_cast<double>(sim::splitmix64(sim::splitmix64(seed ^ 0x7121A15ULL) + k) >> 11) * (1.0 / 9007199254740992.0);
}

std::vector<std::string> trialSets(const CampaignOptions& o, const CampaignRow& row, uint64_t seed) {
  std::vector<std::string> sets = o.deterministic ? campaignDescentSets() : campaignLiveSets();
  sets.push_back("sim.scene.type=" + row.scene);
  sets.push_back("sim.seed=" + std::to_string(seed));  // placement, texture, IMU noise and biases
  // Lighting gain and the drone's sway follow the seed too (a row's or the user's sets may fix them).
  sets.push_back(fmt::format("sim.render.gain={:.4f}", 0.85 + 0.3 * seedUnit(seed, 1)));
  sets.push_back(fmt::format("sim.trajectory.sway_deg={:.3f}", 2.0 + 2.0 * seedUnit(seed, 2)));
  sets.insert(sets.end(), row.sets.begin(), row.sets.end());
  sets.insert(sets.end(), o.sets.begin(), o.sets.end());
  // The campaign needs what each cue alone decides on the same frames; its mode is not the user's.
  sets.push_back(o.deterministic ? "runtime.deterministic=true" : "runtime.deterministic=false");
  sets.push_back("fusion.cues=both");
  return sets;
}

/// The overlay whose seq is the largest at or before `seq` (seq < 0: the last one).
cv::Mat pickOverlay(const fs::path& dir, int64_t seq, int64_t& picked) {
  int64_t best = -1;
  fs::path best_path;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("overlay_", 0) != 0 || e.path().extension() != ".png") continue;
    int64_t s = -1;
    try {
      s = std::stoll(n.substr(8));
    } catch (const std::exception&) {
      continue;
    }
    if ((seq < 0 || s <= seq) && s > best) {
      best = s;
      best_path = e.path();
    }
  }
  picked = best;
  return best < 0 ? cv::Mat() : lz::io::readImage(best_path.string(), cv::IMREAD_COLOR);
}

TrialRun runTrial(const CampaignOptions& o, size_t row_index, int trial, bool snapshot) {
  const CampaignRow& row = o.rows[row_index];
  TrialRun t;
  t.row = row_index;
  t.trial = trial;
  t.seed = row.seed_offset + static_cast<uint64_t>(trial);
  std::vector<std::string> sets = trialSets(o, row, t.seed);
  fs::path overlay_dir;
  if (snapshot) {
    overlay_dir = fs::temp_directory_path() /
                  fmt::format("lz_trials_{}_{}_{}", ::getpid(), row.name, t.seed);
    fs::remove_all(overlay_dir);
    sets.push_back("outputs.overlay_dir=" + overlay_dir.string());
    sets.push_back("outputs.overlay_every=1");
  }
  // Frames are rendered as they are due, so a descent that every mode has already stopped ends
  // there (the snapshot trial runs to the end: its plot shows the whole descent).
  // Live, every frame is rendered ahead (campaignLiveSets): on time, whatever the scene costs.
  if (!snapshot && o.deterministic) sets.push_back("source.render_ahead=false");
  const auto t0 = std::chrono::steady_clock::now();
  const GraphConfig cfg = loadGraphConfigOrBuiltIn(o.graph_file, sets);
  std::vector<DecisionRecord> decisions;
  auto rulesFor = [&](TrialMode m) {
    TrialRules rules = o.rules;
    rules.mode = m;
    return rules;
  };
  FrameTruth truth_last;
  bool have_truth_last = false;
  {
    auto src = makeSource(cfg);
    auto* sim_src = dynamic_cast<capture::SimSource*>(src.get());
    {
      PipelineRunner runner(cfg);
      runner.run(*src, [&](const DecisionRecord& d) {
        decisions.push_back(d);
        if (snapshot || !sim_src) return;
        const bool all_stopped = std::all_of(campaignModes().begin(), campaignModes().end(), [&](TrialMode m) {
          return !evaluateTrial(decisions, rulesFor(m)).landed;
        });
        if (all_stopped) src->requestStop();
      }, nullptr);
      t.deadline_aborts = runner.monitor().deadline_aborts.load();
      t.dropped = runner.monitor().frames_dropped.load();
    }
    // Success is judged against the truth where the descent would have touched down.
    if (sim_src && sim_src->frameCount() > 0) {
      truth_last = sim_src->simulator().frameTruth(sim_src->frameCount() - 1);
      have_truth_last = true;
    }
    // The compared graph on the same frames (rendered once), up to the last one this descent decided.
    if (!o.compare.empty() && sim_src) {
      int64_t last_seq = -1;
      for (const auto& d : decisions) last_seq = std::max(last_seq, d.seq);
      if (last_seq >= 0) {
        const GraphConfig c = comparisonConfig(cfg, o.compare);
        sim_src->rewind();
        std::vector<DecisionRecord> compared;
        const auto c0 = std::chrono::steady_clock::now();
        PipelineRunner runner(c);
        runner.run(*src, [&](const DecisionRecord& d) {
          if (d.seq < 0) return;
          compared.push_back(d);
          if (d.seq >= last_seq) src->requestStop();
        }, nullptr);
        t.compare_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
        t.agreement = compareDecisions(decisions, compared, &t.differences);
      }
    }
  }
  for (const TrialMode m : campaignModes()) t.outcomes.push_back(evaluateTrial(decisions, rulesFor(m)));
  t.frames_run = decisions.size();
  for (const auto& d : decisions) {
    if (d.seq < 0) continue;
    TrialSample s;
    s.altitude_m = d.truth.altitude_m;
    s.e_filtered_px = std::isfinite(d.homography_error_footprint_px) ? d.homography_error_footprint_px
                                                                     : d.homography_error_px;
    s.slope_deg = d.slope_deg;
    t.samples.push_back(s);
  }
  if (have_truth_last) {
    t.truth_safe_last = truth_last.footprint_safe;
    t.truth_textured_last = truth_last.textured;
  } else if (!decisions.empty()) {
    t.truth_safe_last = decisions.back().truth.footprint_safe;
    t.truth_textured_last = decisions.back().truth.textured;
  }
  t.expect_land = t.truth_safe_last == 1 && t.truth_textured_last != 0;
  if (snapshot) {
    t.snapshot = pickOverlay(overlay_dir, t.outcomes.front().landed ? -1 : t.outcomes.front().stop_seq, t.snapshot_seq);
    std::error_code ec;
    fs::remove_all(overlay_dir, ec);
  }
  t.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return t;
}

}  // namespace

CampaignResult runCampaign(const CampaignOptions& o, const CampaignProgress& progress) {
  if (o.trials < 1) throw InputError("command line", "--trials", fmt::format("at least 1 trial per row (got {})", o.trials));
  if (o.jobs < 1) throw InputError("command line", "--jobs", fmt::format("at least 1 (got {})", o.jobs));
  if (o.rows.empty()) throw InputError("command line", "--rows", "at least one row");
  if (!o.deterministic && o.jobs != 1) {
    throw InputError("command line", "--jobs",
                     fmt::format("1 in live mode (each descent runs in real time on the machine's cores; "
                                 "--deterministic runs several at once), got {}", o.jobs));
  }
  // Validate the graph and the overrides once, up front (a bad key fails here, not in a worker).
  const GraphConfig base = loadGraphConfigOrBuiltIn(o.graph_file, trialSets(o, o.rows.front(), 1));
  if (base.source.type != "sim") {
    throw InputError(base.file.empty() ? "(built-in)" : base.file, "source.type",
                     "sim (the campaign runs simulated descents), got '" + base.source.type + "'");
  }

  CampaignResult r;
  r.rows = o.rows;
  r.trials = o.trials;
  r.graph_file = o.graph_file;
  r.effective_sets = o.deterministic ? campaignDescentSets() : campaignLiveSets();
  r.effective_sets.insert(r.effective_sets.end(), o.sets.begin(), o.sets.end());
  r.deterministic = o.deterministic;
  r.fps = base.sim.fps;
  r.start_alt_m = base.sim.trajectory.start_alt_m;
  r.end_alt_m = base.sim.trajectory.end_alt_m;
  r.mono_max_error_px = base.fusion.mono_max_error_px;
  r.max_slope_deg = base.footprint.max_slope_deg;
  r.unknown_hold_frames = o.rules.unknown_hold_frames;
  if (!o.compare.empty()) (void)comparisonConfig(base, o.compare, &r.compare_name);  // a bad file fails here

  const size_t total = o.rows.size() * static_cast<size_t>(o.trials);
  r.runs.resize(total);
  const TrialJournal journal(o.journal_dir, o.journal_dir.empty() ? std::string() : campaignKey(o, o.journal_salt));
  std::atomic<size_t> next{0};
  std::mutex mu;
  size_t done = 0;
  std::exception_ptr error;
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (;;) {
      const size_t i = next.fetch_add(1);
      if (i >= total) return;
      {
        std::lock_guard<std::mutex> lock(mu);
        if (error) return;
      }
      const size_t row = i / static_cast<size_t>(o.trials);
      const int trial = static_cast<int>(i % static_cast<size_t>(o.trials)) + 1;
      try {
        const bool snapshot = o.snapshots && trial == 1;
        TrialRun t;
        if (!(o.resume && !o.journal_dir.empty() && journal.load(o.rows[row].name, trial, snapshot, t))) {
          t = runTrial(o, row, trial, snapshot);
          if (!o.journal_dir.empty()) journal.save(o.rows[row].name, snapshot, t);
        }
        t.row = row;
        std::lock_guard<std::mutex> lock(mu);
        r.runs[i] = std::move(t);
        ++done;
        if (progress) progress(done, total, r.runs[i]);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
        return;
      }
    }
  };
  const size_t n_threads = std::min<size_t>(static_cast<size_t>(o.jobs), total);
  std::vector<std::thread> pool;
  for (size_t k = 1; k < n_threads; ++k) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& run : r.runs) {
    r.resumed += run.resumed ? 1 : 0;
    r.descents_wall_s += run.wall_s;
  }
  return r;
}

namespace {

std::string outcomeWord(const TrialOutcome& o) { return o.landed ? "LAND" : toString(o.stop_decision); }

std::string csvQuote(const std::string& s) {
  std::string q = "\"";
  for (const char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string mdEscape(const std::string& s) {
  std::string out;
  for (const char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string num(double v, int digits = 2) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : std::string(); }

/// Per row and mode: successes, landings, false LANDs.
struct Tally {
  int trials = 0, success = 0, landed = 0, false_land = 0, missed = 0, expect_land = 0;
};

Tally tally(const CampaignResult& r, size_t row, size_t mode) {
  Tally t;
  for (const auto& run : r.runs) {
    if (run.row != row) continue;
    ++t.trials;
    t.success += run.success(mode);
    t.landed += run.outcomes[mode].landed;
    t.false_land += run.falseLand(mode);
    t.missed += run.expect_land && !run.outcomes[mode].landed;
    t.expect_land += run.expect_land;
  }
  return t;
}

std::string expectation(const Tally& t) {
  if (t.expect_land == t.trials) return "land";
  if (t.expect_land == 0) return "stop";
  return fmt::format("land {}/{}", t.expect_land, t.trials);
}

}  // namespace

std::string campaignMarkdown(const CampaignResult& r, const std::string& command_line) {
  std::ostringstream md;
  const auto& modes = campaignModes();
  md << "# Landing trials in simulation (the paper's Tables 1 and 3)\n\n"
     << "Each trial is one closed-loop descent through the real graph ("
     << (r.deterministic ? "deterministic mode: one frame at a time, no deadlines"
                         : "live: real time at the camera rate, deadlines on, as it flies")
     << ") over a simulated "
        "surface, seeded by `sim.seed`. The descent stops at the first ABORT, or at "
     << r.unknown_hold_frames
     << " UNKNOWN decisions in a row (neither a non-rigid hold nor a resolving UNKNOWN, the stereo cue within its "
        "depth noise h^2 sigma_d/(f B) high up, stops it), and lands otherwise, when a LAND followed the last resolving frame. "
        "Success: it landed where the simulator's truth at touchdown says the footprint is safe and textured, "
        "or it stopped where it says unsafe (or textureless, which the pipeline cannot vouch for). "
        "The three modes judge the same descents: the fused decision, and what each cue alone decided "
        "on the same frames.\n\n";
  md << "Command:\n\n```sh\n" << command_line << "\n```\n\n";
  md << "Per trial, from its seed: the scene's placement and texture, the IMU's noise and biases, the lighting gain "
        "(`sim.render.gain` 0.85..1.15) and the drone's sway (`sim.trajectory.sway_deg` 2..4).\n\n";
  md << fmt::format("Graph: {}; settings: `{}`.\n\n", r.graph_file.empty() ? "the built-in graph (graphs/sim-descent.yaml)" : r.graph_file,
                    fmt::join(r.effective_sets, " "));
  md << fmt::format("Mode: **{}**; the descents: {:.1f} m -> {:.1f} m at {:.0f} Hz.\n\n",
                    r.deterministic ? "deterministic" : "live", r.start_alt_m, r.end_alt_m, r.fps);
  // A row the graph could not pass is named here, never left to the tables.
  std::vector<std::string> failed;
  for (size_t i = 0; i < r.rows.size(); ++i) {
    const Tally t = tally(r, i, 0);
    if (t.success < t.trials) {
      failed.push_back(fmt::format("{} ({} of {}{})", r.rows[i].name, t.success, t.trials,
                                   t.expect_land > 0 && t.landed == 0 ? "; landed on none of its safe trials" : ""));
    }
  }
  md << (failed.empty() ? std::string("Fused: every row passed.\n\n")
                        : fmt::format("**Fused: failed rows: {}.**\n\n", fmt::join(failed, ", ")));
  int false_lands[3] = {0, 0, 0}, succ[3] = {0, 0, 0};
  int total = 0;
  for (size_t m = 0; m < modes.size(); ++m) {
    md << "## " << modeTitle(modes[m]) << "\n\n"
       << "| Surface | Table | Trials | Success rate | Landed | False LAND | Expected | Description |\n"
       << "|---|---:|---:|---:|---:|---:|---|---|\n";
    for (size_t i = 0; i < r.rows.size(); ++i) {
      const Tally t = tally(r, i, m);
      md << fmt::format("| {} | {} | {} | {:.0f}% | {} | {} | {} | {} |\n", r.rows[i].surface, r.rows[i].paper_table,
                        t.trials, t.trials ? 100.0 * t.success / t.trials : 0.0, t.landed, t.false_land, expectation(t),
                        mdEscape(r.rows[i].description));
      false_lands[m] += t.false_land;
      succ[m] += t.success;
      if (m == 0) total += t.trials;
    }
    md << "\n";
  }
  md << "## Summary\n\n";
  for (size_t m = 0; m < modes.size(); ++m) {
    md << fmt::format("- **{}**: {} false LAND(s) across the campaign; {} of {} trials successful ({:.1f}%).\n",
                      modeTitle(modes[m]), false_lands[m], succ[m], total, total ? 100.0 * succ[m] / total : 0.0);
  }
  md << fmt::format("\n{} rows x {} trials = {} descents, wall time {:.1f} s.\n\n", r.rows.size(), r.trials, total,
                    r.wall_s);
  if (r.resumed > 0) {
    md << fmt::format("Resumed: {} of the {} descents were read from the journal (`descents/` beside this report) of an "
                      "earlier run of the same binary with the same graph, settings, mode and comparison that was "
                      "stopped before it ended; the wall time above is this run's, the descents' own sum {:.1f} s.\n\n",
                      r.resumed, total, r.descents_wall_s);
  }
  md << "## Deadlines and drops per row\n\n"
     << "| Surface | Trials | Decisions | Deadline ABORTs | Frames superseded |\n|---|---:|---:|---:|---:|\n";
  for (size_t i = 0; i < r.rows.size(); ++i) {
    uint64_t n = 0, decisions = 0, deadline = 0, dropped = 0;
    for (const auto& run : r.runs) {
      if (run.row != i) continue;
      ++n;
      decisions += run.frames_run;
      deadline += run.deadline_aborts;
      dropped += run.dropped;
    }
    md << fmt::format("| {} | {} | {} | {} | {} |\n", r.rows[i].surface, n, decisions, deadline, dropped);
  }
  md << "\n";

  if (!r.compare_name.empty()) {
    md << "## Agreement with " << mdEscape(r.compare_name) << "\n\n"
       << "After each descent, the compared graph decided the same frames one at a time (deterministic, unpaced), "
          "up to the last frame the descent decided; the fused decisions are compared frame by frame. Where they "
          "differ, the simulator's truth at that frame judges: LAND is right on a safe, textured footprint, ABORT or "
          "UNKNOWN elsewhere (both are right when ABORT meets UNKNOWN there). Every frame where they differ, with both "
          "reasons: agreement.csv.\n\n"
       << "| Surface | Frames | Same | Agreement | Differ | This graph right | Compared right | Without truth | "
          "Compared wall time (s) |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    Agreement all;
    double all_s = 0;
    for (size_t i = 0; i < r.rows.size(); ++i) {
      Agreement g;
      double secs = 0;
      for (const auto& run : r.runs) {
        if (run.row != i) continue;
        g += run.agreement;
        secs += run.compare_s;
      }
      all += g;
      all_s += secs;
      md << fmt::format("| {} | {} | {} | {:.1f}% | {} | {} | {} | {} | {:.1f} |\n", r.rows[i].surface, g.frames, g.same,
                        100.0 * g.sameShare(), g.differ, g.a_right, g.b_right, g.unscored, secs);
    }
    md << fmt::format("| **All** | {} | {} | **{:.1f}%** | {} | {} | {} | {} | {:.1f} |\n\n", all.frames, all.same,
                      100.0 * all.sameShare(), all.differ, all.a_right, all.b_right, all.unscored, all_s);
  }

  if (!r.robustness.empty()) {
    md << "## Robustness\n\n"
       << "The same campaign (rows, trials, mode) again under each variation, its settings applied after the "
          "user's. Passed: no fused false LAND, and fused landings on at least 90% of the descents whose truth at "
          "touchdown is safe and textured.\n\n"
       << "| Variation | Why | Settings | Descents | Fused false LAND | Landed on safe textured | Deadline ABORTs | "
          "Superseded | Failed rows | Passed |\n|---|---|---|---:|---:|---:|---:|---:|---|---|\n";
    for (const auto& v : r.robustness) {
      md << fmt::format("| {} | {} | `{}` | {}{} | {} | {} of {} | {} | {} | {} | {} |\n", v.variation.name,
                        mdEscape(v.variation.why), fmt::join(v.variation.sets, " "), v.descents,
                        v.resumed > 0 ? fmt::format(" ({} resumed)", v.resumed) : std::string(), v.fused_false_lands,
                        v.safe_textured_landed, v.safe_textured, v.deadline_aborts, v.dropped,
                        v.failed_rows.empty() ? std::string("none") : mdEscape(fmt::format("{}", fmt::join(v.failed_rows, ", "))),
                        v.passed() ? "yes" : "**no**");
    }
    md << "\n";
  }
  md << "## Per row\n\n"
     << "Overlay (the paper's colours: footprint cells green safe / yellow unsafe, cells outside blue safe / red "
        "unsafe, grey unknown) of the first trial at or just before the fused decision's stop (the last frame when "
        "it landed). Plot: the filtered homography error (footprint region when known) and the worst footprint "
        "slope against altitude, every trial of the row, with the thresholds dashed.\n\n";
  for (size_t i = 0; i < r.rows.size(); ++i) {
    const CampaignRow& row = r.rows[i];
    md << "### " << row.surface << " (`" << row.name << "`, scene `" << row.scene << "`)\n\n";
    const TrialRun* first = nullptr;
    for (const auto& run : r.runs) {
      if (run.row == i && run.trial == 1) first = &run;
    }
    if (first && !first->snapshot.empty()) {
      md << fmt::format("![{} overlay]({}_overlay.png) ", row.name, row.name);
    }
    md << fmt::format("![{} plot]({}_plot.png)\n\n", row.name, row.name);
    md << "| Seed | Expected | Fused | Stereo alone | Mono alone |\n|---:|---|---|---|---|\n";
    for (const auto& run : r.runs) {
      if (run.row != i) continue;
      md << "| " << run.seed << " | " << (run.expect_land ? "land" : "stop");
      for (size_t m = 0; m < modes.size(); ++m) {
        const TrialOutcome& o = run.outcomes[m];
        std::string cell = o.landed ? std::string("LAND")
                                    : fmt::format("{} at {} m: {}", outcomeWord(o), num(o.stop_altitude_m), o.stop_reason);
        if (!run.success(m)) cell = "**" + cell + "** (fail)";
        md << " | " << mdEscape(cell);
      }
      md << " |\n";
    }
    md << "\n";
  }
  return md.str();
}

std::string campaignCsv(const CampaignResult& r) {
  std::ostringstream out;
  out << "row,seed,mode,outcome,success,expected,stop_altitude_m,hold_frames,resolving_frames,reason\n";
  const auto& modes = campaignModes();
  for (const auto& run : r.runs) {
    for (size_t m = 0; m < modes.size(); ++m) {
      const TrialOutcome& o = run.outcomes[m];
      out << r.rows[run.row].name << ',' << run.seed << ',' << modeName(modes[m]) << ',' << outcomeWord(o) << ','
          << (run.success(m) ? 1 : 0) << ',' << (run.expect_land ? "land" : "stop") << ','
          << (o.landed ? std::string() : num(o.stop_altitude_m, 3)) << ',' << o.hold_frames << ','
          << o.resolving_frames << ',' << csvQuote(o.landed ? std::string() : o.stop_reason) << '\n';
    }
  }
  return out.str();
}

std::string agreementCsv(const CampaignResult& r) {
  std::ostringstream out;
  out << "row,seed,seq,altitude_m,truth_safe,truth_textured,this,this_reason,compared,compared_reason\n";
  for (const auto& run : r.runs) {
    for (const auto& d : run.differences) {
      out << r.rows[run.row].name << ',' << run.seed << ',' << d.seq << ',' << num(d.altitude_m, 3) << ','
          << d.footprint_safe << ',' << d.textured << ',' << toString(d.a) << ',' << csvQuote(d.a_reason) << ','
          << toString(d.b) << ',' << csvQuote(d.b_reason) << '\n';
    }
  }
  return out.str();
}

cv::Mat campaignPlot(const CampaignResult& r, size_t row) {
  const int W = 900, PH = 300, L = 70, R = 20, T = 40, B = 45, GAP = 20;
  const int H = T + 2 * PH + GAP + B;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<const TrialRun*> runs;
  for (const auto& run : r.runs) {
    if (run.row == row) runs.push_back(&run);
  }
  double amin = 1e9, amax = -1e9, emax = r.mono_max_error_px * 1.5, smax = r.max_slope_deg * 1.5;
  for (const auto* run : runs) {
    for (const auto& s : run->samples) {
      if (!std::isfinite(s.altitude_m)) continue;
      amin = std::min(amin, s.altitude_m);
      amax = std::max(amax, s.altitude_m);
      if (std::isfinite(s.e_filtered_px)) emax = std::max(emax, s.e_filtered_px);
      if (std::isfinite(s.slope_deg)) smax = std::max(smax, s.slope_deg);
    }
  }
  if (!(amax > amin)) {
    amin = 0;
    amax = 1;
  }
  emax *= 1.05;
  smax *= 1.05;
  // Altitude decreases to the right: the descent reads left to right.
  auto X = [&](double a) { return L + static_cast<int>(std::lround((amax - a) / (amax - amin) * (W - L - R))); };
  const cv::Scalar black(0, 0, 0);
  const std::string title = fmt::format("{} ({}): {} trial(s)", r.rows[row].surface, r.rows[row].scene, runs.size());
  cv::putText(img, title, cv::Point(L, 22), cv::FONT_HERSHEY_SIMPLEX, 0.55, black, 1, cv::LINE_AA);
  auto panel = [&](int top, double ymax, double threshold, const std::string& label, auto value) {
    auto Y = [&](double v) { return top + PH - static_cast<int>(std::lround(std::min(v, ymax) / ymax * PH)); };
    cv::rectangle(img, cv::Point(L, top), cv::Point(W - R, top + PH), black, 1);
    for (int k = 0; k <= 4; ++k) {
      const double v = ymax * k / 4;
      cv::line(img, cv::Point(L - 4, Y(v)), cv::Point(L, Y(v)), black, 1);
      cv::putText(img, fmt::format("{:.2f}", v), cv::Point(6, Y(v) + 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, black, 1);
    }
    cv::putText(img, label, cv::Point(L + 8, top + 16), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
    for (int x = L; x < W - R; x += 12) {
      cv::line(img, cv::Point(x, Y(threshold)), cv::Point(std::min(x + 6, W - R), Y(threshold)), cv::Scalar(0, 0, 220), 1);
    }
    for (size_t k = 0; k < runs.size(); ++k) {
      const cv::Scalar colour = cv::Scalar((53 * k + 200) % 256, (97 * k + 80) % 200, (151 * k) % 180);
      const auto& ss = runs[k]->samples;
      for (size_t i = 1; i < ss.size(); ++i) {
        const double a0 = ss[i - 1].altitude_m, a1 = ss[i].altitude_m, v0 = value(ss[i - 1]), v1 = value(ss[i]);
        if (std::isfinite(a0) && std::isfinite(a1) && std::isfinite(v0) && std::isfinite(v1)) {
          cv::line(img, cv::Point(X(a0), Y(v0)), cv::Point(X(a1), Y(v1)), colour, 2, cv::LINE_AA);
        }
      }
    }
  };
  panel(T, emax, r.mono_max_error_px, "filtered homography error (px); threshold dashed",
        [](const TrialSample& s) { return s.e_filtered_px; });
  panel(T + PH + GAP, smax, r.max_slope_deg, "worst footprint slope (deg); threshold dashed",
        [](const TrialSample& s) { return s.slope_deg; });
  for (int k = 0; k <= 4; ++k) {
    const double a = amax - (amax - amin) * k / 4;
    cv::putText(img, fmt::format("{:.2f}", a), cv::Point(X(a) - 14, H - B + 18), cv::FONT_HERSHEY_SIMPLEX, 0.4, black, 1);
  }
  cv::putText(img, "altitude (m), descending", cv::Point(W / 2 - 80, H - 10), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1,
              cv::LINE_AA);
  return img;
}

namespace {

void writeText(const fs::path& path, const std::string& text) {
  lz::OutFile f(path);
  f << text;
  f.close();
  if (!f) throw InputError(path.string(), "--out", "a writable output file");
}

void writePng(const fs::path& path, const cv::Mat& img) {
  bool ok = false;
  try {
    ok = lz::io::writeImage(path.string(), img);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw InputError(path.string(), "--out", "a writable PNG path");
}

}  // namespace

void writeCampaignReport(const CampaignResult& r, const std::string& out_dir, const std::string& command_line) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (!fs::is_directory(out_dir)) throw InputError(out_dir, "--out", "a folder that can be created");
  const fs::path dir(out_dir);
  writeText(dir / "report.md", campaignMarkdown(r, command_line));
  writeText(dir / "trials.csv", campaignCsv(r));
  if (!r.compare_name.empty()) writeText(dir / "agreement.csv", agreementCsv(r));
  for (size_t i = 0; i < r.rows.size(); ++i) {
    writePng(dir / (r.rows[i].name + "_plot.png"), campaignPlot(r, i));
    for (const auto& run : r.runs) {
      if (run.row == i && run.trial == 1 && !run.snapshot.empty()) {
        // At most 640 px wide: the committed report stays small.
        cv::Mat img = run.snapshot;
        if (img.cols > 640) {
          cv::resize(run.snapshot, img, cv::Size(640, static_cast<int>(std::lround(640.0 * img.rows / img.cols))), 0, 0,
                     cv::INTER_AREA);
        }
        writePng(dir / (r.rows[i].name + "_overlay.png"), img);
      }
    }
  }
}

}  // namespace lz::pipeline

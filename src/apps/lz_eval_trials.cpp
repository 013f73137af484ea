// lz-eval trials [--graph FILE] [--set k=v ...] [--trials N] [--rows a,b,...] [--out DIR]
//                [--deterministic [--jobs N]]
// The paper's landing-trial campaign (Tables 1 and 3) in simulation: one closed-loop descent per row
// and seed through the real graph, judged fused, stereo alone and mono alone (lz/pipeline/trial_campaign.hpp).
// Live by default (real time at the graph's camera rate, deadlines on, its own descent, one at a
// time); --deterministic runs the campaign's short bit-exact descents, several at once.
// Writes DIR/report.md, DIR/trials.csv and per row DIR/<row>_overlay.png and DIR/<row>_plot.png; the
// report's summary goes to stdout. Progress on stderr: a bar on a terminal, a line per trial otherwise.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/pipeline/graph_config.hpp"
#include "lz/pipeline/opencv_parallel_backend.hpp"
#include "lz/pipeline/trial_campaign.hpp"
#include "lz/pipeline/trial_journal.hpp"
#include "lz_eval_commands.hpp"

namespace lz::apps {

namespace {

struct TrialsOptions {
  std::string graph;
  std::vector<std::string> sets;
  int trials = 10;
  std::vector<std::string> rows;
  std::string out_dir = "out/trials";
  int jobs = 0;  // 0 = the available cores (deterministic), 1 (live)
  bool deterministic = false;
  bool robustness = false;
  int robustness_trials = 0;  // 0 = --trials
  int unknown_hold_frames = pipeline::TrialRules{}.unknown_hold_frames;
  std::string compare = "none";
  bool resume = false;
  std::string command_line;
};

std::string describe(const pipeline::TrialOutcome& o) {
  if (o.landed) return "LAND";
  return fmt::format("{} at {:.2f} m", toString(o.stop_decision), o.stop_altitude_m);
}

int runTrials(const TrialsOptions& o) {
  pipeline::CampaignOptions c;
  c.graph_file = o.graph;
  c.sets = o.sets;
  std::vector<std::string> names = o.rows;
  if (names.empty()) {
    for (const auto& r : pipeline::campaignRows()) names.push_back(r.name);
  }
  c.rows = pipeline::selectCampaignRows(names);
  if (o.trials < 1) throw InputError("command line", "--trials", fmt::format("at least 1 trial per row (got {})", o.trials));
  if (o.jobs < 0) throw InputError("command line", "--jobs", fmt::format("0 (the available cores) or more (got {})", o.jobs));
  if (o.unknown_hold_frames < 1) {
    throw InputError("command line", "--unknown-frames", fmt::format("at least 1 (got {})", o.unknown_hold_frames));
  }
  if (o.out_dir.empty()) throw InputError("command line", "--out", "a folder");
  if (o.robustness_trials < 0) {
    throw InputError("command line", "--robustness-trials", fmt::format("0 (= --trials) or more (got {})", o.robustness_trials));
  }
  c.trials = o.trials;
  c.deterministic = o.deterministic;
  c.jobs = o.jobs > 0 ? o.jobs : o.deterministic ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency())) : 1;
  c.rules.unknown_hold_frames = o.unknown_hold_frames;
  c.compare = o.compare == "none" ? std::string() : o.compare;
  // Every finished descent is journaled beside the report, under a key that includes this binary's
  // own bytes: --resume reuses only what the same code decided with the same settings.
  c.journal_dir = (std::filesystem::path(o.out_dir) / "descents").string();
  c.journal_salt = pipeline::fileFingerprint("/proc/self/exe");
  c.resume = o.resume;
  if (o.resume && c.journal_salt.empty()) {
    throw InputError("/proc/self/exe", "--resume", "a readable binary to tell whether a journaled descent is this code's");
  }
  // The graph's runtime.opencv_parallel, as lz-pipeline and lz-profile: installed before any OpenCV
  // call and before the campaign's threads start (setParallelForBackend is not thread-safe).
  const pipeline::GraphConfig graph = pipeline::loadGraphConfigOrBuiltIn(o.graph, o.sets);
  pipeline::useOpenCvParallelBackend(graph.runtime.opencv_parallel);
  std::cerr << "lz-eval trials: OpenCV's parallel loops: " << graph.runtime.opencv_parallel << " (runtime.opencv_parallel)\n";

  const bool tty = ::isatty(STDERR_FILENO) == 1;
  const auto progress = [&](size_t done, size_t total, const pipeline::TrialRun& run) {
    const auto& row = c.rows[run.row];
    if (tty) {
      const int width = 30;
      const int filled = static_cast<int>(width * done / total);
      std::cerr << fmt::format("\r[{}{}] {}/{} {:<12} seed {:<4}", std::string(filled, '#'),
                               std::string(width - filled, '.'), done, total, row.name, run.seed)
                << (done == total ? "\n" : "") << std::flush;
    } else {
      const std::string agree =
          run.agreement.frames > 0
              ? fmt::format("; compared: {} of {} the same", run.agreement.same, run.agreement.frames)
              : std::string();
      std::cerr << fmt::format("lz-eval trials: {}/{} {} seed {}: expect {}; fused {}, stereo {}, mono {}{} ({:.1f} s{})\n",
                               done, total, row.name, run.seed, run.expect_land ? "land" : "stop",
                               describe(run.outcomes[0]), describe(run.outcomes[1]), describe(run.outcomes[2]), agree,
                               run.wall_s, run.resumed ? ", resumed from the journal" : "");
    }
  };
  pipeline::CampaignResult r = pipeline::runCampaign(c, progress);
  if (o.robustness) {
    // The same campaign under each variation, its settings after the user's; no snapshots.
    for (const auto& v : pipeline::robustnessVariations()) {
      pipeline::CampaignOptions vc = c;
      vc.sets.insert(vc.sets.end(), v.sets.begin(), v.sets.end());
      vc.snapshots = false;
      vc.compare.clear();  // the agreement is the main campaign's
      if (o.robustness_trials > 0) vc.trials = o.robustness_trials;
      std::cerr << "lz-eval trials: robustness: " << v.name << " (" << fmt::format("{}", fmt::join(v.sets, " ")) << ")\n";
      const pipeline::CampaignResult vr = pipeline::runCampaign(vc, progress);
      r.robustness.push_back(pipeline::summarise(vr, v));
    }
  }
  pipeline::writeCampaignReport(r, o.out_dir, o.command_line);

  const auto& modes = pipeline::campaignModes();
  std::cout << fmt::format("{:<12} {:>6}", "row", "trials");
  for (const auto m : modes) std::cout << fmt::format(" {:>8}", pipeline::modeName(m));
  std::cout << "\n";
  std::vector<int> false_lands(modes.size(), 0);
  for (size_t i = 0; i < r.rows.size(); ++i) {
    std::vector<int> succ(modes.size(), 0);
    int n = 0;
    for (const auto& run : r.runs) {
      if (run.row != i) continue;
      ++n;
      for (size_t m = 0; m < modes.size(); ++m) {
        succ[m] += run.success(m);
        false_lands[m] += run.falseLand(m);
      }
    }
    std::cout << fmt::format("{:<12} {:>6}", r.rows[i].name, n);
    for (size_t m = 0; m < modes.size(); ++m) std::cout << fmt::format(" {:>7.0f}%", n ? 100.0 * succ[m] / n : 0.0);
    std::cout << "\n";
  }
  uint64_t deadline = 0, dropped = 0;
  for (const auto& run : r.runs) {
    deadline += run.deadline_aborts;
    dropped += run.dropped;
  }
  std::cout << fmt::format("false LANDs: fused {}, stereo {}, mono {}; {} descents in {:.1f} s ({}, {:.1f} -> {:.1f} m at "
                           "{:.0f} Hz; deadline ABORTs {}, frames superseded {}); report: {}/report.md\n",
                           false_lands[0], false_lands[1], false_lands[2], r.runs.size(), r.wall_s,
                           r.deterministic ? "deterministic" : "live", r.start_alt_m, r.end_alt_m, r.fps, deadline, dropped,
                           o.out_dir);
  if (!r.compare_name.empty()) {
    pipeline::Agreement g;
    for (const auto& run : r.runs) g += run.agreement;
    std::cout << fmt::format("compared with {}: {} of {} decisions the same ({:.1f} %); of the {} that differ, the truth "
                             "says this graph was right on {}, the compared one on {} ({} without truth)\n",
                             r.compare_name, g.same, g.frames, 100.0 * g.sameShare(), g.differ, g.a_right, g.b_right,
                             g.unscored);
  }
  const std::vector<std::string> failed = pipeline::summarise(r, {}).failed_rows;
  if (!failed.empty()) std::cout << fmt::format("fused: failed rows: {}\n", fmt::join(failed, ", "));
  for (const auto& v : r.robustness) {
    std::cout << fmt::format("robustness {:<18} {}: {} descents, fused false LANDs {}, landed on {} of {} safe textured; "
                             "deadline ABORTs {}, superseded {}{}\n",
                             v.variation.name, v.passed() ? "passed" : "FAILED", v.descents, v.fused_false_lands,
                             v.safe_textured_landed, v.safe_textured, v.deadline_aborts, v.dropped,
                             v.failed_rows.empty() ? std::string() : fmt::format("; failed rows: {}", fmt::join(v.failed_rows, ", ")));
  }
  return 0;
}

}  // namespace

EvalRun addTrialsCommand(CLI::App& app) {
  auto o = std::make_shared<TrialsOptions>();
  auto* cmd = app.add_subcommand(
      "trials",
      "the paper's landing trials (Tables 1 and 3) in simulation: closed-loop descents through the real graph per "
      "row and seed, success rates fused / stereo alone / mono alone; report.md, trials.csv and PNGs in --out");
  std::vector<std::string> row_names;
  for (const auto& r : pipeline::campaignRows()) row_names.push_back(r.name);
  cmd->add_option("--graph", o->graph, "graph file (default: built-in, graphs/sim-descent.yaml); live, its own descent and camera rate");
  cmd->add_option("--set", o->sets, "override a graph key after the campaign's settings, e.g. --set sim.rig.width=640 (repeatable)");
  cmd->add_option("--trials", o->trials, "trials (seeds) per row")->capture_default_str();
  cmd->add_option("--rows", o->rows, fmt::format("rows, in order (default all): {}", fmt::join(row_names, ", ")))
      ->delimiter(',');
  cmd->add_option("--out", o->out_dir, "output folder")->capture_default_str();
  cmd->add_flag("--deterministic", o->deterministic,
                "one frame at a time, no deadlines, the campaign's 2 m -> 1 m descent at 8 fps (bit-exact by seed); "
                "default: live, real time at the graph's camera rate with its deadlines, over its own descent");
  cmd->add_flag("--robustness", o->robustness,
                "then the same campaign under each variation (a faster descent, more sway, noise, low contrast, a VGA "
                "and a 2K rig): the report's robustness section");
  cmd->add_option("--robustness-trials", o->robustness_trials, "trials per row in each variation (0 = --trials)")
      ->capture_default_str();
  cmd->add_option("--jobs,-j", o->jobs, "descents run in parallel: --deterministic only (0 = the available cores); live runs one")
      ->capture_default_str();
  cmd->add_option("--compare", o->compare,
                  "after each descent, a second graph decides the same frames one at a time: 'paper' (graphs/paper.yaml), "
                  "a graph file, or 'none'; the report's agreement section")
      ->capture_default_str();
  cmd->add_flag("--resume", o->resume,
                "go on with an interrupted campaign: a descent already journaled in --out/descents by this binary with "
                "the same graph, settings, mode and comparison is read back instead of run again (the report counts them)");
  cmd->add_option("--unknown-frames", o->unknown_hold_frames, "UNKNOWN decisions in a row that stop a descent")
      ->capture_default_str();
  return [o, cmd] {
    std::string line = "build/src/apps/lz-eval trials";
    for (const auto* opt : cmd->get_options()) {
      if (opt->get_name() == "--help") continue;
      if (opt->count() == 0) continue;
      if (opt->get_name() == "--deterministic" || opt->get_name() == "--robustness" || opt->get_name() == "--resume") {
        line += " " + opt->get_name();
        continue;
      }
      if (opt->get_name() == "--rows") {
        line += " --rows " + fmt::format("{}", fmt::join(opt->results(), ","));
        continue;
      }
      for (const auto& v : opt->results()) line += " " + opt->get_name() + " " + v;
    }
    o->command_line = line;
    return runTrials(*o);
  };
}

}  // namespace lz::apps

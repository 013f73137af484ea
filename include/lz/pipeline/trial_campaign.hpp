#pragma once
// The paper's landing-trial campaign (Tables 1 and 3) in simulation: one closed-loop descent per
// (row, seed) through the real graph, judged three ways from the same decisions
// (fused, stereo alone, mono alone; see trial.hpp), aggregated per row and written as a Markdown
// report, a CSV and per-row PNGs (overlay snapshot, homography error and worst slope against altitude).
//
// A trial's expectation comes from the simulator's truth at the descent's last frame (where the
// drone would touch down): LAND when the footprint there is safe and textured, a stop otherwise (the
// pipeline cannot vouch for textureless ground, so stopping there is the right outcome). Success:
// landed where LAND is expected, stopped where a stop is. A false LAND is a landing where a stop was
// expected.
//
// Two modes. Live (the default): the graph as it flies, real time at its own camera rate with its
// deadlines, over its own descent (the built-in graph's: 6 m -> 1 m at 30 Hz); a deadline ABORT stops
// a descent like any other, and each row counts them and the frames superseded. One descent at a
// time (each needs the machine's cores). Deterministic (CampaignOptions::deterministic): one frame at
// a time, no deadlines, the campaign's short descent (campaignDescentSets()): bit-exact by seed, on a
// pool of `jobs` threads, the result independent of it.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "lz/pipeline/graph_comparison.hpp"
#include "lz/pipeline/graph_config.hpp"
#include "lz/pipeline/trial.hpp"

namespace lz::pipeline {

/// One row of the campaign: a paper surface mapped onto a simulator scene.
struct CampaignRow {
  std::string name;                ///< unique row id (--rows)
  std::string surface;             ///< the paper's name for it
  int paper_table = 0;             ///< 1 (monocular trials) or 3 (stereo trials)
  std::string scene;               ///< sim.scene.type
  std::string description;         ///< what the simulator renders
  std::vector<std::string> sets;   ///< extra graph overrides for this row (after the campaign's)
  uint64_t seed_offset = 0;        ///< trial k (1..N) uses sim.seed = seed_offset + k
};

/// Every row the campaign knows, Table 1's first, in the report's order.
const std::vector<CampaignRow>& campaignRows();
/// The rows named (in that order); throws InputError("command line", "--rows", ...) for an unknown one.
std::vector<CampaignRow> selectCampaignRows(const std::vector<std::string>& names);

/// The three ways a descent is judged, in the report's order.
const std::vector<TrialMode>& campaignModes();
const char* modeName(TrialMode m);   ///< "fused", "stereo", "mono"
const char* modeTitle(TrialMode m);  ///< "Fused (stereo + mono)", ...

struct CampaignOptions {
  std::string graph_file;              ///< "" = built-in defaults
  std::vector<std::string> sets;       ///< user overrides, applied after the campaign's descent settings
  std::vector<CampaignRow> rows;
  int trials = 10;                     ///< seeds per row
  int jobs = 1;                        ///< parallel descents
  TrialRules rules;                    ///< mode is ignored (all three are evaluated)
  bool snapshots = true;               ///< overlay snapshot of each row's first trial (the graph's overlay output, in a temp folder)
  /// false (live): real time at the graph's camera rate, deadlines on, its own descent, jobs must be
  /// 1; true: one frame at a time, no deadlines, campaignDescentSets()' descent (bit-exact).
  bool deterministic = false;
  /// "" = none; "paper" (graphs/paper.yaml) or a graph file: after each descent, that graph decides
  /// the same frames one at a time (comparisonConfig()), up to the last frame the descent decided,
  /// and the report says how often the two agree and, where they differ, which the truth favours.
  std::string compare;
  /// "" = none: each finished descent is recorded in this folder (TrialJournal, trial_journal.hpp)
  /// under campaignKey(*this, journal_salt).
  std::string journal_dir;
  std::string journal_salt;  ///< the caller's identity of the code (lz-eval: a hash of its binary)
  /// With journal_dir: a descent recorded there under the same key is reused instead of run again
  /// (an interrupted campaign goes on where it stopped).
  bool resume = false;
};

/// The descent settings a deterministic campaign applies before the user's --set (a 2 m -> 1 m
/// descent at 8 fps in deterministic mode, as tests/pipeline/trials_test.cpp).
const std::vector<std::string>& campaignDescentSets();
/// What a live campaign applies before the user's --set: nothing of the descent or the rate (the
/// graph's own), only quiet outputs, real time and frames rendered ahead (rendering a 1280x720 pair
/// takes longer than a frame period on 2 cores).
const std::vector<std::string>& campaignLiveSets();

/// One frame's numbers for the plots.
struct TrialSample {
  double altitude_m = 0;
  double e_filtered_px = 0;   ///< low-passed homography error (NaN without one)
  double slope_deg = 0;       ///< worst footprint cell slope (NaN without one)
};

struct TrialRun {
  size_t row = 0;                       ///< index into CampaignOptions::rows
  int trial = 0;                        ///< 1..N
  uint64_t seed = 0;                    ///< sim.seed used
  bool expect_land = false;             ///< the truth at the last frame: safe and textured
  int truth_safe_last = -1, truth_textured_last = -1;
  std::vector<TrialOutcome> outcomes;   ///< per campaignModes()
  std::vector<TrialSample> samples;     ///< per frame decision, in order
  double wall_s = 0;                    ///< this descent's wall time (not deterministic)
  size_t frames_run = 0;                ///< decisions made (fewer than the descent's frames when every mode stopped early)
  uint64_t deadline_aborts = 0;         ///< live: ABORT "deadline" decisions (a frame not decided in time)
  uint64_t dropped = 0;                 ///< live: frames superseded before they entered the graph
  Agreement agreement;                  ///< the fused decisions (a) against the compared graph's (b); empty without --compare
  std::vector<DecisionDifference> differences;  ///< the frames where they differ (agreement.csv)
  double compare_s = 0;                 ///< the compared graph's wall time on this descent's frames
  cv::Mat snapshot;                     ///< overlay at or just before the fused stop (first trial of a row; empty = none)
  int64_t snapshot_seq = -1;
  bool resumed = false;                 ///< read from the journal of an earlier run (CampaignOptions::resume)
  bool success(size_t mode) const { return outcomes.at(mode).landed == expect_land; }
  bool falseLand(size_t mode) const { return outcomes.at(mode).landed && !expect_land; }
};

/// A variation of the campaign for its robustness section: overrides applied after the user's.
struct CampaignVariation {
  std::string name;               ///< short id ("fast_descent")
  std::string why;                ///< what it stands for, in one line
  std::vector<std::string> sets;  ///< graph overrides
};

/// The robustness section's variations: a faster descent, more sway, noisier and lower-contrast
/// images, a global-shutter VGA pair and the ZED at 2K (each rig's disparity range from its own f*B).
const std::vector<CampaignVariation>& robustnessVariations();

/// One variation's campaign, summed over its rows.
struct VariationSummary {
  CampaignVariation variation;
  int descents = 0;
  int fused_false_lands = 0;
  int safe_textured = 0;          ///< descents whose truth at touchdown is safe and textured
  int safe_textured_landed = 0;   ///< of those, fused landings
  uint64_t deadline_aborts = 0, dropped = 0;
  size_t resumed = 0;             ///< of the descents, read from the journal (CampaignResult::resumed)
  std::vector<std::string> failed_rows;  ///< rows below 100% fused success ("box (1 of 2)")
  /// The acceptance: no fused false LAND, and at least 90% landings on the safe textured descents.
  bool passed() const {
    return fused_false_lands == 0 && (safe_textured == 0 || safe_textured_landed * 10 >= safe_textured * 9);
  }
};

struct CampaignResult {
  std::vector<CampaignRow> rows;
  std::vector<TrialRun> runs;   ///< ordered by row, then trial (independent of the run order)
  int trials = 0;
  double wall_s = 0;
  std::vector<std::string> effective_sets;  ///< campaign descent sets + user sets (for the report)
  std::string graph_file;
  bool deterministic = false;   ///< the mode it ran in (CampaignOptions::deterministic)
  double fps = 0;               ///< the camera rate the descents ran at (sim.fps)
  double start_alt_m = 0, end_alt_m = 0;  ///< the descent (sim.trajectory)
  double mono_max_error_px = 0, max_slope_deg = 0;  ///< the thresholds drawn on the plots
  int unknown_hold_frames = 0;
  std::vector<VariationSummary> robustness;  ///< the robustness section (empty: not run)
  std::string compare_name;     ///< the compared graph (CampaignOptions::compare described; "" = none)
  size_t resumed = 0;           ///< descents read from the journal instead of run (CampaignOptions::resume)
  double descents_wall_s = 0;   ///< the descents' own wall times summed (resumed ones included)
};

/// Summarises a campaign (the fused mode) as one variation's row.
VariationSummary summarise(const CampaignResult& r, const CampaignVariation& v);

/// Progress: called (serialised) after each finished descent with the count done, the total and it.
using CampaignProgress = std::function<void(size_t done, size_t total, const TrialRun& run)>;

/// Runs every (row, trial). Throws InputError for bad options (--trials < 1, --jobs < 1, no rows, a
/// bad graph or override).
CampaignResult runCampaign(const CampaignOptions& opts, const CampaignProgress& progress = {});

/// Markdown report (one table per mode in the paper's layout, a summary, the per-row pictures).
/// It references <row>_overlay.png and <row>_plot.png beside it.
std::string campaignMarkdown(const CampaignResult& r, const std::string& command_line);
/// trials.csv: row,seed,mode,outcome,success,expected,stop_altitude_m,reason
std::string campaignCsv(const CampaignResult& r);
/// agreement.csv (with --compare): row,seed,seq,altitude_m,truth_safe,truth_textured,this,this_reason,
/// compared,compared_reason, one line per frame the two graphs decided differently.
std::string agreementCsv(const CampaignResult& r);
/// Per-row plot: filtered homography error and worst footprint slope against altitude, every trial.
cv::Mat campaignPlot(const CampaignResult& r, size_t row);

/// Writes report.md, trials.csv, agreement.csv (with --compare), <row>_plot.png and <row>_overlay.png (when a snapshot exists) into
/// out_dir (created). Throws InputError when it cannot write.
void writeCampaignReport(const CampaignResult& r, const std::string& out_dir, const std::string& command_line);

}  // namespace lz::pipeline

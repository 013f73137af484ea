// Runs the real `lz-eval trials` (the paper's landing-trial campaign) as a CI smoke version: two
// trials per row, a shorter descent at half resolution, on every row and (for --jobs independence)
// on two fast rows with one job and two. Checks the report, the CSV and the PNGs, and the exit code
// for bad input.
// Plus unit checks of the campaign library on a hand-made result.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "lz/core/error.hpp"
#include "lz/pipeline/trial_campaign.hpp"
#include "lz/pipeline/trial_journal.hpp"
#include "test_support.hpp"

namespace {

using lz::test::binary;
using lz::test::runCommand;
using lz::test::TempDir;

using lz::test::lines;
using lz::test::readFile;

/// A decodable image with some variation (not one constant colour).
void expectNonTrivialPng(const std::filesystem::path& p) {
  ASSERT_TRUE(std::filesystem::is_regular_file(p)) << p;
  const cv::Mat img = cv::imread(p.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << p;
  EXPECT_GE(img.cols, 100) << p;
  EXPECT_GE(img.rows, 100) << p;
  cv::Scalar mean, stddev;
  cv::meanStdDev(img, mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 1.0) << p << " is a constant image";
}

// Half resolution (same field of view), 1.6 m -> 1 m: about 15 frames a descent.
const std::string kSmokeSets =
    " --set sim.rig.width=640 --set sim.rig.height=360 --set sim.rig.focal_px=350"
    " --set sim.trajectory.start_alt_m=1.6";

std::string trialsCommand(const std::string& out, int jobs, const std::string& extra = "") {
  return binary("lz-eval") + " trials --deterministic --rows ground,box --trials 2 --jobs " + std::to_string(jobs) +
         " --out " + out + kSmokeSets + extra;
}

// The second campaign also runs OpenCV's loops in OpenCV's own arena (runtime.opencv_parallel, which
// lz-eval takes from the graph as lz-pipeline does): neither the jobs nor the backend may change a result.
TEST(LzEvalTrials, SmokeCampaignWritesReportCsvAndPngsIndependentOfJobs) {
  TempDir tmp("lz_eval_trials");
  const auto a = tmp.path / "jobs1", b = tmp.path / "jobs2";
  std::string out;
  ASSERT_EQ(runCommand(trialsCommand(a.string(), 1), out), 0) << out;
  EXPECT_NE(out.find("lz-eval trials: 4/4"), std::string::npos) << "a line per finished trial off a terminal:\n" << out;
  EXPECT_NE(out.find("false LANDs: fused 0"), std::string::npos) << out;
  EXPECT_NE(out.find("OpenCV's parallel loops: arena"), std::string::npos) << out;
  ASSERT_EQ(runCommand(trialsCommand(b.string(), 2, " --set runtime.opencv_parallel=opencv"), out), 0) << out;
  EXPECT_NE(out.find("OpenCV's parallel loops: opencv"), std::string::npos) << out;

  // Report: one table per mode in the paper's layout, the summary, the pictures referenced.
  const std::string md = readFile(a / "report.md");
  for (const std::string s : {"## Fused (stereo + monocular)", "## Stereo cue alone", "## Monocular cue alone",
                              "| Surface | Table | Trials | Success rate |", "| Solid ground/roof | 1 | 2 |", "| Box | 3 | 2 |",
                              "false LAND", "(ground_overlay.png)", "(ground_plot.png)", "(box_overlay.png)",
                              "(box_plot.png)", "--trials 2 --rows ground,box"}) {
    EXPECT_NE(md.find(s), std::string::npos) << "report.md lacks '" << s << "':\n" << md;
  }
  for (const std::string png : {"ground_overlay.png", "ground_plot.png", "box_overlay.png", "box_plot.png"}) {
    expectNonTrivialPng(a / png);
    expectNonTrivialPng(b / png);
  }

  // CSV: header + rows x trials x modes; the same with one job or two.
  const std::string csv_a = readFile(a / "trials.csv"), csv_b = readFile(b / "trials.csv");
  const auto rows = lines(csv_a);
  ASSERT_EQ(rows.size(), 1u + 2 * 2 * 3) << csv_a;
  EXPECT_EQ(rows[0], "row,seed,mode,outcome,success,expected,stop_altitude_m,hold_frames,resolving_frames,reason");
  EXPECT_EQ(csv_a, csv_b) << "results depend on --jobs or the OpenCV backend";
  // Flat ground lands, the box under the drone stops it (stereo sees it; fused must not land).
  for (const auto& l : rows) {
    const bool fused = l.find(",fused,") != std::string::npos, stereo = l.find(",stereo,") != std::string::npos;
    if (l.rfind("ground,", 0) == 0 && fused) {
      EXPECT_NE(l.find(",LAND,1,land,"), std::string::npos) << l;
    }
    if (l.rfind("box,", 0) == 0 && fused) {
      EXPECT_NE(l.find(",1,stop,"), std::string::npos) << l;
    }
    if (l.rfind("box,", 0) == 0 && stereo) {
      EXPECT_EQ(l.find(",LAND,"), std::string::npos) << l;
    }
  }
  // The report's tables and per-trial cells (everything but its wall time) are the same too.
  const std::string md_b = readFile(b / "report.md");
  auto tables = [](const std::string& m) {
    const size_t from = m.find("## Fused"), wall = m.find(" descents, wall time"), per_row = m.find("## Per row");
    return m.substr(from, wall - from) + m.substr(per_row);
  };
  EXPECT_EQ(tables(md), tables(md_b)) << "report depends on --jobs or the OpenCV backend";
}

// The CI smoke version: every row, two trials each, at half resolution on a shorter descent.
// At half resolution grass blades alias (stereo may not vouch for grass), so success rates are not
// asserted here; what must hold at any resolution: no false LAND in fused mode, every row reported
// with its pictures, three modes per trial.
TEST(LzEvalTrials, SmokeAllRowsTwoTrialsNoFusedFalseLand) {
  TempDir tmp("lz_eval_trials_all");
  const auto dir = tmp.path / "all";
  std::string out;
  ASSERT_EQ(runCommand(binary("lz-eval") + " trials --deterministic --trials 2 --jobs 2 --out " + dir.string() + kSmokeSets,
                       out),
            0)
      << out;
  const size_t n_rows = lz::pipeline::campaignRows().size();
  EXPECT_NE(out.find("lz-eval trials: " + std::to_string(2 * n_rows) + "/" + std::to_string(2 * n_rows)),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("false LANDs: fused 0,"), std::string::npos) << out;
  const std::string md = readFile(dir / "report.md");
  const auto csv = lines(readFile(dir / "trials.csv"));
  ASSERT_EQ(csv.size(), 1 + n_rows * 2 * 3) << "a line per row, trial and mode";
  for (const auto& row : lz::pipeline::campaignRows()) {
    EXPECT_NE(md.find("| " + row.surface + " | " + std::to_string(row.paper_table) + " | 2 |"), std::string::npos)
        << row.name << " is missing from report.md";
    for (const std::string kind : {"_overlay.png", "_plot.png"}) {
      EXPECT_NE(md.find("(" + row.name + kind + ")"), std::string::npos) << row.name << kind << " is not referenced";
      expectNonTrivialPng(dir / (row.name + kind));
    }
  }
  for (const auto& l : csv) {
    if (l.find(",fused,LAND,") != std::string::npos) {
      EXPECT_NE(l.find(",LAND,1,land,"), std::string::npos) << "a fused LAND where the truth says stop: " << l;
    }
  }
}

// The robustness section: the same (deterministic, small) campaign under every variation, each in
// the report's table and on stdout; the box under the drone is never a fused LAND in any of them.
TEST(LzEvalTrials, RobustnessSectionRunsEveryVariation) {
  TempDir tmp("lz_eval_trials_robust");
  const auto dir = tmp.path / "robust";
  std::string out;
  ASSERT_EQ(runCommand(binary("lz-eval") + " trials --deterministic --robustness --rows ground,box --trials 1 --jobs 2 --out " +
                           dir.string() + " --set sim.trajectory.start_alt_m=1.3",
                       out),
            0)
      << out;
  const std::string md = readFile(dir / "report.md");
  EXPECT_NE(md.find("## Robustness"), std::string::npos) << md;
  EXPECT_NE(md.find("--robustness"), std::string::npos) << "the command line names it\n" << md;
  for (const auto& v : lz::pipeline::robustnessVariations()) {
    EXPECT_NE(md.find("| " + v.name + " | "), std::string::npos) << v.name << "\n" << md;
    const std::regex line("robustness " + v.name + " +(passed|FAILED): 2 descents, fused false LANDs ([0-9]+), landed on "
                          "([0-9]+) of ([0-9]+) safe textured");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(out, m, line)) << v.name << "\n" << out;
    EXPECT_EQ(m[2], "0") << v.name << ": a fused false LAND\n" << out;
    EXPECT_EQ(m[4], "1") << v.name << ": the flat ground descent is the safe textured one\n" << out;
  }
}

// --compare runs a second graph on each descent's own frames (the source rewound). The built-in
// graph against its own file decides every frame the same; against the paper's configuration the
// section counts the same frames, and every difference is scored or named as without truth.
TEST(LzEvalTrials, CompareDecidesTheSameFramesAgain) {
  TempDir tmp("lz_eval_trials_compare");
  const auto self = tmp.path / "self", paper = tmp.path / "paper";
  std::string out;
  ASSERT_EQ(runCommand(binary("lz-eval") + " trials --deterministic --rows ground,box --trials 1 --jobs 2 --out " +
                           self.string() + kSmokeSets + " --compare " + LZ_SOURCE_DIR + "/graphs/sim-descent.yaml",
                       out),
            0)
      << out;
  std::smatch m;
  const std::regex summary("compared with [^:]*: ([0-9]+) of ([0-9]+) decisions the same");
  ASSERT_TRUE(std::regex_search(out, m, summary)) << out;
  EXPECT_GE(std::stoi(m[2]), 10) << "both descents' frames\n" << out;
  EXPECT_EQ(m[1], m[2]) << "the same graph on the same frames\n" << out;
  const std::string md = readFile(self / "report.md");
  EXPECT_NE(md.find("## Agreement with "), std::string::npos) << md;
  EXPECT_NE(md.find("--compare"), std::string::npos) << "the command line names it\n" << md;

  ASSERT_EQ(runCommand(binary("lz-eval") + " trials --deterministic --rows ground,box --trials 1 --jobs 2 --out " +
                           paper.string() + kSmokeSets + " --compare paper",
                       out),
            0)
      << out;
  const std::regex full("compared with the paper's configuration[^:]*: ([0-9]+) of ([0-9]+) decisions the same "
                        "\\(([0-9.]+) %\\); of the ([0-9]+) that differ, the truth says this graph was right on ([0-9]+), "
                        "the compared one on ([0-9]+) \\(([0-9]+) without truth\\)");
  ASSERT_TRUE(std::regex_search(out, m, full)) << out;
  const int same = std::stoi(m[1]), frames = std::stoi(m[2]), differ = std::stoi(m[4]);
  EXPECT_GE(frames, 10) << out;
  EXPECT_EQ(same + differ, frames) << out;
  EXPECT_LE(std::stoi(m[7]), differ) << out;
  EXPECT_GE(std::stoi(m[5]) + std::stoi(m[6]) + std::stoi(m[7]), differ) << "each difference judged or named unscored\n" << out;
  EXPECT_NE(readFile(paper / "report.md").find("## Agreement with the paper's configuration"), std::string::npos);
  // agreement.csv: a header and one line per differing frame, whose decisions differ.
  const std::string csv = readFile(paper / "agreement.csv");
  std::istringstream lines(csv);
  std::string line;
  ASSERT_TRUE(std::getline(lines, line)) << csv;
  EXPECT_EQ(line, "row,seed,seq,altitude_m,truth_safe,truth_textured,this,this_reason,compared,compared_reason");
  int listed = 0;
  const std::regex entry("^(ground|box),[0-9]+,[0-9]+,[0-9.]*,-?[01],-?[01],(LAND|ABORT|UNKNOWN),.*");
  while (std::getline(lines, line)) {
    ++listed;
    EXPECT_TRUE(std::regex_match(line, entry)) << line;
  }
  EXPECT_EQ(listed, differ) << csv;
  EXPECT_EQ(readFile(self / "agreement.csv"),
            "row,seed,seq,altitude_m,truth_safe,truth_textured,this,this_reason,compared,compared_reason\n")
      << "the same graph: the header alone";
}

// --resume reads back what an earlier run journaled, and only that: a descent whose journal is cut
// short, or one under other settings, runs again; the results are the same either way.
TEST(LzEvalTrials, ResumeReadsBackOnlyWhatTheSameRunJournaled) {
  TempDir tmp("lz_eval_trials_resume");
  const auto dir = tmp.path / "out";
  const std::string cmd = binary("lz-eval") + " trials --deterministic --rows ground,box --trials 1 --jobs 2 --out " +
                          dir.string() + kSmokeSets + " --compare paper";
  std::string out;
  ASSERT_EQ(runCommand(cmd, out), 0) << out;
  EXPECT_EQ(out.find("resumed"), std::string::npos) << out;
  const std::string csv = readFile(dir / "trials.csv"), agreement = readFile(dir / "agreement.csv");
  std::vector<std::filesystem::path> journal;
  for (const auto& e : std::filesystem::directory_iterator(dir / "descents")) {
    if (e.path().extension() == ".txt") journal.push_back(e.path());
  }
  ASSERT_EQ(journal.size(), 2u) << "one file per descent";

  auto count = [](const std::string& text, const std::string& what) {
    size_t n = 0;
    for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  };
  ASSERT_EQ(runCommand(cmd + " --resume", out), 0) << out;
  EXPECT_EQ(count(out, "resumed from the journal"), 2u) << out;
  EXPECT_EQ(readFile(dir / "trials.csv"), csv);
  EXPECT_EQ(readFile(dir / "agreement.csv"), agreement);
  EXPECT_NE(readFile(dir / "report.md").find("Resumed: 2 of the 2 descents"), std::string::npos);
  expectNonTrivialPng(dir / "ground_overlay.png");  // the snapshot came back from the journal too

  // A descent cut short (no end line) runs again, and decides the same.
  std::string text = readFile(journal[0]);
  text.resize(text.rfind("end\n"));
  { std::ofstream(journal[0], std::ios::trunc) << text; }
  ASSERT_EQ(runCommand(cmd + " --resume", out), 0) << out;
  EXPECT_EQ(count(out, "resumed from the journal"), 1u) << out;
  EXPECT_EQ(readFile(dir / "trials.csv"), csv);

  // Other settings: nothing journaled applies.
  ASSERT_EQ(runCommand(cmd + " --resume --set footprint.max_slope_deg=9", out), 0) << out;
  EXPECT_EQ(count(out, "resumed from the journal"), 0u) << out;
}

TEST(LzEvalTrials, BadInputExitsTwoNamingTheOption) {
  std::string out;
  EXPECT_EQ(runCommand(binary("lz-eval") + " trials --rows ground,nope --trials 1 --out /tmp/lz_never", out), 2) << out;
  EXPECT_NE(out.find("--rows"), std::string::npos) << out;
  EXPECT_NE(out.find("nope"), std::string::npos) << out;
  EXPECT_EQ(runCommand(binary("lz-eval") + " trials --rows ground --trials 0 --out /tmp/lz_never", out), 2) << out;
  EXPECT_NE(out.find("--trials"), std::string::npos) << out;
  EXPECT_EQ(runCommand(binary("lz-eval") + " trials --rows ground --jobs -1 --out /tmp/lz_never", out), 2) << out;
  EXPECT_NE(out.find("--jobs"), std::string::npos) << out;
  // Live descents run one at a time: each needs the machine's cores in real time.
  EXPECT_EQ(runCommand(binary("lz-eval") + " trials --rows ground --jobs 2 --out /tmp/lz_never", out), 2) << out;
  EXPECT_NE(out.find("--jobs"), std::string::npos) << out;
  EXPECT_NE(out.find("live mode"), std::string::npos) << out;
  EXPECT_EQ(runCommand(binary("lz-eval") + " trials --rows ground --set sim.nokey=1 --out /tmp/lz_never", out), 2) << out;
  EXPECT_NE(out.find("sim.nokey"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists("/tmp/lz_never"));
}

TEST(LzEvalTrialsLib, RowsCoverBothTablesWithUniqueNames) {
  const auto& rows = lz::pipeline::campaignRows();
  EXPECT_EQ(rows.size(), 15u);
  std::set<std::string> names, scenes;
  int t1 = 0, t3 = 0;
  for (const auto& r : rows) {
    EXPECT_TRUE(names.insert(r.name).second) << r.name;
    scenes.insert(r.scene);
    EXPECT_FALSE(r.description.empty());
    t1 += r.paper_table == 1;
    t3 += r.paper_table == 3;
  }
  EXPECT_EQ(t1, 5);   // the paper's Table 1: water, solid ground/roof, grass, fallen leaves, trees
  EXPECT_EQ(t3, 10);  // Table 3: short grass, tarmac, chair, box, tables, concrete, steps, stones, tall grass, textureless
  for (const std::string s : {"water", "flat", "grass", "leaves", "trees", "tarmac", "chairs", "box", "tables", "steps",
                              "stones", "tall_grass", "textureless"}) {
    EXPECT_TRUE(scenes.count(s)) << s;
  }
  EXPECT_THROW(lz::pipeline::selectCampaignRows({"box", "box"}), lz::InputError);
  try {
    lz::pipeline::selectCampaignRows({"lava"});
    FAIL();
  } catch (const lz::InputError& e) {
    EXPECT_EQ(e.field(), "--rows");
  }
}

// compareDecisions on hand-made records: matched by seq (heartbeats and frames one side lacks are
// left out), and each difference judged by the first record's truth.
TEST(LzEvalTrialsLib, AgreementMatchesBySeqAndJudgesByTruth) {
  using lz::Decision;
  auto rec = [](int64_t seq, Decision d, int safe, int textured = 1) {
    lz::pipeline::DecisionRecord r;
    r.seq = seq;
    r.decision = d;
    r.truth.footprint_safe = safe;
    r.truth.textured = textured;
    return r;
  };
  const std::vector<lz::pipeline::DecisionRecord> a = {
      rec(-1, Decision::Abort, -1), rec(0, Decision::Land, 1), rec(1, Decision::Land, 1), rec(2, Decision::Abort, 0),
      rec(3, Decision::Land, 0), rec(4, Decision::Unknown, 1, 0), rec(5, Decision::Abort, -1), rec(7, Decision::Land, 1)};
  const std::vector<lz::pipeline::DecisionRecord> b = {
      rec(0, Decision::Land, 1), rec(1, Decision::Abort, 1), rec(2, Decision::Unknown, 0), rec(3, Decision::Abort, 0),
      rec(4, Decision::Land, 1, 0), rec(5, Decision::Land, -1), rec(6, Decision::Land, 1)};
  std::vector<lz::pipeline::DecisionDifference> diffs;
  const lz::pipeline::Agreement g = lz::pipeline::compareDecisions(a, b, &diffs);
  ASSERT_EQ(diffs.size(), 5u);  // one per differing frame, in seq order, both decisions named
  EXPECT_EQ(diffs[0].seq, 1);
  EXPECT_EQ(diffs[0].a, Decision::Land);
  EXPECT_EQ(diffs[0].b, Decision::Abort);
  EXPECT_EQ(diffs[4].seq, 5);
  EXPECT_EQ(diffs[4].footprint_safe, -1);
  EXPECT_EQ(lz::pipeline::compareDecisions(a, b).differ, g.differ) << "the list is optional";
  EXPECT_EQ(g.frames, 6u);    // seq 0..5; -1 is a heartbeat, 6 and 7 are on one side only
  EXPECT_EQ(g.same, 1u);      // seq 0
  EXPECT_EQ(g.differ, 5u);
  EXPECT_EQ(g.unscored, 1u);  // seq 5
  EXPECT_EQ(g.a_right, 3u);   // seq 1 (LAND on safe), 2 (ABORT vs UNKNOWN on unsafe: both), 4 (textureless)
  EXPECT_EQ(g.b_right, 2u);   // seq 2, 3
  lz::pipeline::Agreement sum = g;
  sum += g;
  EXPECT_EQ(sum.frames, 12u);
  EXPECT_DOUBLE_EQ(sum.sameShare(), 1.0 / 6.0);
}

// A journaled descent reads back field for field (NaN included; a tab or newline in a reason becomes
// a space), and only under its own key, row, trial and snapshot flag.
TEST(LzEvalTrialsLib, JournalRoundTripsADescentUnderItsKeyOnly) {
  TempDir tmp("lz_trial_journal");
  lz::pipeline::TrialRun t;
  t.trial = 3;
  t.seed = 103;
  t.expect_land = true;
  t.truth_safe_last = 1;
  t.truth_textured_last = 1;
  t.wall_s = 12.25;
  t.frames_run = 391;
  t.deadline_aborts = 2;
  t.dropped = 5;
  t.compare_s = 19.5;
  t.agreement.frames = 391;
  t.agreement.same = 389;
  t.agreement.differ = 2;
  t.agreement.a_right = 2;
  lz::pipeline::TrialOutcome landed, stopped;
  landed.landed = true;
  landed.frames = 391;
  stopped.stop_seq = 77;
  stopped.stop_decision = lz::Decision::Unknown;
  stopped.stop_altitude_m = 1.0 / 3.0;
  stopped.stop_reason = "stereo: coverage\t0.2\nnext";
  stopped.resolving_frames = 4;
  t.outcomes = {landed, stopped, landed};
  t.samples = {{5.5, std::nan(""), 3.25}, {5.4, 0.5, std::nan("")}};
  lz::pipeline::DecisionDifference d;
  d.seq = 12;
  d.altitude_m = 5.1;
  d.footprint_safe = 1;
  d.textured = 1;
  d.a = lz::Decision::Land;
  d.b = lz::Decision::Unknown;
  d.b_reason = "stereo: roughness 0.051 m > 0.050";
  t.differences = {d};
  const lz::pipeline::TrialJournal journal(tmp.path.string(), "00000000000000aa");
  journal.save("grass", false, t);

  lz::pipeline::TrialRun back;
  ASSERT_TRUE(journal.load("grass", 3, false, back));
  EXPECT_TRUE(back.resumed);
  EXPECT_EQ(back.seed, 103u);
  EXPECT_TRUE(back.expect_land);
  EXPECT_DOUBLE_EQ(back.wall_s, 12.25);
  EXPECT_EQ(back.frames_run, 391u);
  EXPECT_EQ(back.deadline_aborts, 2u);
  EXPECT_EQ(back.dropped, 5u);
  EXPECT_EQ(back.agreement.same, 389u);
  ASSERT_EQ(back.outcomes.size(), 3u);
  EXPECT_TRUE(back.outcomes[0].landed);
  EXPECT_EQ(back.outcomes[1].stop_seq, 77);
  EXPECT_EQ(back.outcomes[1].stop_decision, lz::Decision::Unknown);
  EXPECT_DOUBLE_EQ(back.outcomes[1].stop_altitude_m, 1.0 / 3.0) << "17 digits: exact";
  EXPECT_EQ(back.outcomes[1].stop_reason, "stereo: coverage 0.2 next");
  EXPECT_EQ(back.outcomes[1].resolving_frames, 4u);
  ASSERT_EQ(back.samples.size(), 2u);
  EXPECT_TRUE(std::isnan(back.samples[0].e_filtered_px));
  EXPECT_DOUBLE_EQ(back.samples[1].e_filtered_px, 0.5);
  ASSERT_EQ(back.differences.size(), 1u);
  EXPECT_EQ(back.differences[0].b, lz::Decision::Unknown);
  EXPECT_EQ(back.differences[0].b_reason, d.b_reason);
  EXPECT_EQ(back.differences[0].a_reason, "");

  EXPECT_FALSE(journal.load("grass", 2, false, back)) << "another trial";
  EXPECT_FALSE(journal.load("grass", 3, true, back)) << "the snapshot descent is another file";
  EXPECT_FALSE(journal.load("stones", 3, false, back)) << "another row";
  EXPECT_FALSE(lz::pipeline::TrialJournal(tmp.path.string(), "00000000000000bb").load("grass", 3, false, back))
      << "another key";

  lz::pipeline::CampaignOptions o;
  o.sets = {"sim.fps=30"};
  const std::string k = lz::pipeline::campaignKey(o, "salt");
  EXPECT_EQ(k.size(), 16u);
  EXPECT_EQ(lz::pipeline::campaignKey(o, "salt"), k);
  EXPECT_NE(lz::pipeline::campaignKey(o, "other binary"), k);
  o.deterministic = true;
  EXPECT_NE(lz::pipeline::campaignKey(o, "salt"), k);
}

TEST(LzEvalTrialsLib, SuccessAndFalseLandFromTruth) {
  lz::pipeline::CampaignResult r;
  r.rows = lz::pipeline::selectCampaignRows({"water"});
  r.trials = 1;
  lz::pipeline::TrialRun run;
  run.seed = 1;
  run.expect_land = false;
  lz::pipeline::TrialOutcome landed, stopped;
  landed.landed = true;
  stopped.stop_decision = lz::Decision::Abort;
  stopped.stop_altitude_m = 1.8;
  stopped.stop_reason = "mono: non-rigid, \"not clearing\"";
  run.outcomes = {stopped, landed, stopped};  // fused, stereo, mono
  r.runs.push_back(run);
  EXPECT_TRUE(run.success(0));
  EXPECT_TRUE(run.falseLand(1));
  EXPECT_FALSE(run.falseLand(2));
  const std::string csv = lz::pipeline::campaignCsv(r);
  EXPECT_NE(csv.find("water,1,fused,ABORT,1,stop,1.800,0,0,\"mono: non-rigid, \"\"not clearing\"\"\""), std::string::npos) << csv;
  EXPECT_NE(csv.find("water,1,stereo,LAND,0,stop,,0,0,\"\""), std::string::npos) << csv;
  const std::string md = lz::pipeline::campaignMarkdown(r, "cmd");
  EXPECT_NE(md.find("| Water | 1 | 1 | 100% | 0 | 0 | stop |"), std::string::npos) << md;
  EXPECT_NE(md.find("| Water | 1 | 1 | 0% | 1 | 1 | stop |"), std::string::npos) << md;
  EXPECT_NE(md.find("**Stereo cue alone**: 1 false LAND(s)"), std::string::npos) << md;
  const cv::Mat plot = lz::pipeline::campaignPlot(r, 0);
  EXPECT_FALSE(plot.empty());
}

}  // namespace

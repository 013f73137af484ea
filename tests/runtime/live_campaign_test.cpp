// lz-eval trials live (its default): the built-in graph as it flies, real time at its camera rate
// with its deadlines. In the runtime tests because it measures wall-clock behaviour: it runs alone.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "pipeline/test_support.hpp"

namespace {

using lz::test::binary;
using lz::test::runCommand;
using lz::test::TempDir;

using lz::test::lines;
using lz::test::readFile;

// A shorter descent of the built-in rig at its 30 Hz; the report says so and counts deadline ABORTs
// and drops per row.
TEST(LzEvalTrialsLive, CampaignRunsTheBuiltInGraphAsItFlies) {
  TempDir tmp("lz_eval_trials_live");
  const auto dir = tmp.path / "live";
  std::string out;
  ASSERT_EQ(runCommand(binary("lz-eval") + " trials --rows ground,box --trials 1 --out " + dir.string() +
                           " --set sim.trajectory.start_alt_m=1.6",
                       out),
            0)
      << out;
  EXPECT_NE(out.find("(live, 1.6 -> 1.0 m at 30 Hz; deadline ABORTs "), std::string::npos) << out;
  const std::string md = readFile(dir / "report.md");
  for (const std::string s : {"through the real graph (live: real time at the camera rate, deadlines on",
                              "Mode: **live**; the descents: 1.6 m -> 1.0 m at 30 Hz.",
                              "Graph: the built-in graph (graphs/sim-descent.yaml)", "## Deadlines and drops per row",
                              "| Surface | Trials | Decisions | Deadline ABORTs | Frames superseded |",
                              "| Solid ground/roof | 1 | "}) {
    EXPECT_NE(md.find(s), std::string::npos) << "report.md lacks '" << s << "':\n" << md;
  }
  // A 150 ms deadline against a path of about 15 ms: flat ground lands, the box stops the descent.
  const auto csv = lines(readFile(dir / "trials.csv"));
  ASSERT_EQ(csv.size(), 1u + 2 * 3) << "a line per row, trial and mode";
  for (const auto& l : csv) {
    if (l.rfind("ground,", 0) == 0 && l.find(",fused,") != std::string::npos) {
      EXPECT_NE(l.find(",LAND,1,land,"), std::string::npos) << l << "\n" << md;
    }
    if (l.rfind("box,", 0) == 0 && l.find(",fused,") != std::string::npos) {
      EXPECT_NE(l.find(",1,stop,"), std::string::npos) << l << "\n" << md;
    }
  }
}

}  // namespace

// Runs the real `lz-eval disparity-table` on Aloe (opencv-doc) and small simulated scenes.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace {

using lz::test::binary;
using lz::test::runCommand;
using lz::test::TempDir;

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, sep)) out.push_back(f);
  return out;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// A CSV with a header line: the column of each name, then the rows' fields.
struct Csv {
  std::vector<std::string> header;
  std::map<std::string, size_t> col;
  std::vector<std::vector<std::string>> rows;
};

Csv parseCsv(const std::string& text) {
  Csv c;
  std::stringstream ss(text);
  std::string line;
  std::getline(ss, line);
  c.header = split(line, ',');
  for (size_t i = 0; i < c.header.size(); ++i) c.col[c.header[i]] = i;
  while (std::getline(ss, line)) c.rows.push_back(split(line, ','));
  return c;
}

// A small rig keeps the run short; the table's layout and scoring are the same at any size.
const std::string kSmallRig =
    " --set sim.rig.width=640 --set sim.rig.height=360 --set sim.rig.focal_px=350 --sim-max-disp 48 --altitudes 3";

TEST(LzEvalTable, ScenesByMatchersInMarkdownAndCsv) {
  TempDir dir("dtable");
  std::string out;
  const int rc = runCommand(binary("lz-eval") + " disparity-table --scenes aloe,tarmac,box,tables --out " +
                                dir.path.string() + kSmallRig,
                            out);
  ASSERT_EQ(rc, 0) << out;
  const std::string md = slurp(dir.path / "disparity_table.md");
  const std::string csv = slurp(dir.path / "disparity_table.csv");
  ASSERT_FALSE(md.empty());
  ASSERT_FALSE(csv.empty());
  EXPECT_NE(out.find("| Scene | BM | BM + WLS + LRC | SGBM | SGBM + WLS + LRC | ELAS |"), std::string::npos) << out;
  // Rows in the requested order.
  const size_t a = md.find("| aloe |"), t = md.find("| tarmac |"), b = md.find("| box |"), tb = md.find("| tables |");
  ASSERT_NE(a, std::string::npos) << md;
  ASSERT_NE(tb, std::string::npos) << md;
  EXPECT_LT(a, t);
  EXPECT_LT(t, b);
  EXPECT_LT(b, tb);

  // CSV: one row per scene and matcher, numbers in range.
  const Csv table = parseCsv(csv);
  auto col = table.col;
  for (const char* k : {"scene", "matcher", "bad4_pct", "bad2_pct", "density_pct", "bad4_all_pct", "ms", "known_pixels"}) {
    ASSERT_TRUE(col.count(k)) << "missing column " << k << " in " << csv.substr(0, csv.find('\n'));
  }
  std::map<std::string, std::map<std::string, double>> bad4, bad4_all;
  int rows = 0;
  for (const auto& f : table.rows) {
    ASSERT_EQ(f.size(), table.header.size()) << csv;
    const double b4 = std::stod(f[col["bad4_pct"]]), b2 = std::stod(f[col["bad2_pct"]]);
    const double dens = std::stod(f[col["density_pct"]]);
    EXPECT_GE(b2, b4) << f[0];
    EXPECT_GE(dens, 0.0);
    EXPECT_LE(dens, 100.0);
    EXPECT_GE(b4 + dens, 100.0 - 1e-6) << "every invalid pixel counts as bad: " << f[0] << " " << f[1];
    EXPECT_GT(std::stod(f[col["ms"]]), 0.0);
    EXPECT_GT(std::stol(f[col["known_pixels"]]), 10000);
    bad4[f[col["scene"]]][f[col["matcher"]]] = b4;
    bad4_all[f[col["scene"]]][f[col["matcher"]]] = std::stod(f[col["bad4_all_pct"]]);
    ++rows;
  }
  EXPECT_EQ(rows, 20);
  // Aloe: SGBM beats BM, as in the paper; WLS is not worse than its base.
  EXPECT_LT(bad4["aloe"]["sgbm"], bad4["aloe"]["bm"] - 5);
  EXPECT_LE(bad4["aloe"]["bm_wls_lrc"], bad4["aloe"]["bm"]);
  EXPECT_LE(bad4["aloe"]["sgbm_wls_lrc"], bad4["aloe"]["sgbm"]);
  // Simulated truth is aligned with the rectified pair: SGBM is nearly exact on textured tarmac (a
  // shifted or mis-scaled truth would put most pixels off by more than 4 px).
  EXPECT_LT(bad4["tarmac"]["sgbm"], 3.0);
  EXPECT_LT(bad4["box"]["sgbm"], 5.0);
  // Counting the left band that no matcher sees can only add bad pixels.
  for (const auto& [scene, m] : bad4)
    for (const auto& [matcher, v] : m) EXPECT_GE(bad4_all[scene][matcher], v - 1e-9) << scene << " " << matcher;
}

/// bad4_pct per scene and matcher from a disparity-table CSV.
std::map<std::string, std::map<std::string, double>> bad4Of(const std::string& csv) {
  const Csv table = parseCsv(csv);
  std::map<std::string, std::map<std::string, double>> out;
  for (const auto& f : table.rows) {
    if (f.size() == table.header.size()) {
      out[f[table.col.at("scene")]][f[table.col.at("matcher")]] = std::stod(f[table.col.at("bad4_pct")]);
    }
  }
  return out;
}

TEST(LzEvalTable, ElasAtLeastAsAccurateAsSgbmOnTheSimulatedScenesOnAverage) {
  // The downward scenes at the default rig (1280x720), 2, 3 and 4 m, ELAS's default
  // (LIBELAS's robotics setting) against SGBM.
  std::string out;
  const int rc = runCommand(binary("lz-eval") + " disparity-table --scenes grass,tarmac,steps,stones,box,tables -m sgbm -m elas --format csv", out);
  ASSERT_EQ(rc, 0) << out;
  const auto bad4 = bad4Of(out.substr(out.find("scene,")));
  ASSERT_EQ(bad4.size(), 6u) << out;
  double elas = 0, sgbm = 0;
  for (const auto& [scene, m] : bad4) {
    ASSERT_TRUE(m.count("elas") && m.count("sgbm")) << scene;
    elas += m.at("elas") / 6;
    sgbm += m.at("sgbm") / 6;
    EXPECT_LT(m.at("elas"), 3.0) << scene;
  }
  std::printf("simulated scenes, mean bad-4: ELAS %.3f %%, SGBM %.3f %%\n", elas, sgbm);
  EXPECT_LE(elas, sgbm);
}

TEST(LzEvalTable, BadOptionsExitTwoNamingTheProblem) {
  std::string out;
  EXPECT_EQ(runCommand(binary("lz-eval") + " disparity-table --scenes aloe,lava", out), 2);
  EXPECT_NE(out.find("--scenes"), std::string::npos) << out;
  EXPECT_NE(out.find("lava"), std::string::npos) << out;
  EXPECT_EQ(runCommand(binary("lz-eval") + " disparity-table --scenes aloe --data-dir /nonexistent", out), 2);
  EXPECT_NE(out.find("/nonexistent/aloeL.jpg"), std::string::npos) << out;
  EXPECT_EQ(runCommand(binary("lz-eval") + " disparity-table --scenes box --altitudes 0.1", out), 2);
  EXPECT_NE(out.find("--altitudes"), std::string::npos) << out;
  EXPECT_EQ(runCommand(binary("lz-eval") + " disparity-table --scenes box --set sim.rig.width=-5", out), 2);
  EXPECT_NE(out.find("sim.rig.width"), std::string::npos) << out;
  EXPECT_EQ(runCommand(binary("lz-eval") + " disparity-table --scenes box -m census", out), 2);
  EXPECT_NE(out.find("--matcher"), std::string::npos) << out;
}

}  // namespace

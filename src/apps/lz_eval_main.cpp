// lz-eval: offline evaluation tools. One subcommand per file (lz_eval_<command>.cpp):
//   lz-eval stereo            score stereo matchers on one pair against ground-truth disparity
//   lz-eval disparity-table   the paper's Table 2: scenes x matchers, Markdown + CSV
//   lz-eval flow              the monocular homography cue on a video or image sequence, CSV
//   lz-eval trials            the paper's landing trials (Tables 1 and 3) in simulation, report + PNGs
// Exit codes: 0 ok, 2 bad input (missing file, size mismatch, bad option), 1 internal error.
#include <CLI/CLI.hpp>

#include <iostream>
#include <map>
#include <string>

#include "cli_util.hpp"
#include "lz/core/error.hpp"
#include "lz_eval_commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"lz-eval: evaluation tools for the landing-zone pipeline"};
  app.require_subcommand(1);
  std::map<std::string, lz::apps::EvalRun> runs;
  runs["stereo"] = lz::apps::addStereoCommand(app);
  runs["disparity-table"] = lz::apps::addDisparityTableCommand(app);
  runs["flow"] = lz::apps::addFlowCommand(app);
  runs["trials"] = lz::apps::addTrialsCommand(app);
  app.footer("Exit codes: 0 ok; 2 bad input (missing file, size mismatch, bad option); 1 internal error.");
  if (const int rc = lz::apps::parseCommandLine(app, argc, argv); rc >= 0) return rc;

  try {
    for (const auto& [name, run] : runs) {
      if (app.got_subcommand(name)) return run();
    }
    std::cerr << "lz-eval: no subcommand\n";
    return 2;
  } catch (const lz::InputError& e) {
    std::cerr << "lz-eval: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "lz-eval: internal error: " << e.what() << "\n";
    return 1;
  }
}

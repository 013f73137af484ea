#pragma once
// lz-eval's subcommands. Each add*Command registers its options on `app` and returns the function
// that runs it once the command line is parsed. The runner may throw lz::InputError (main maps it to
// exit code 2) and returns the exit code otherwise.
#include <CLI/CLI.hpp>

#include <functional>

namespace lz::apps {

using EvalRun = std::function<int()>;

/// lz-eval stereo: score matchers on one image pair against ground truth (lz_eval_stereo.cpp).
EvalRun addStereoCommand(CLI::App& app);
/// lz-eval disparity-table: the paper's Table 2 (scenes x matchers) on Aloe and simulated scenes
/// (lz_eval_table.cpp).
EvalRun addDisparityTableCommand(CLI::App& app);
/// lz-eval flow: the monocular homography cue on a video or an image sequence, CSV per frame
/// (lz_eval_flow.cpp).
EvalRun addFlowCommand(CLI::App& app);
/// lz-eval trials: the paper's landing-trial campaign (Tables 1 and 3) in simulation, Markdown + CSV +
/// PNGs (lz_eval_trials.cpp).
EvalRun addTrialsCommand(CLI::App& app);

}  // namespace lz::apps

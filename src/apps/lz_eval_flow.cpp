// lz-eval flow: placeholder until the monocular cue lands (being written now; see issue 4).
#include "lz/core/error.hpp"
#include "lz_eval_commands.hpp"

namespace lz::apps {

EvalRun addFlowCommand(CLI::App& app) {
  app.add_subcommand("flow", "monocular homography cue per frame (not built yet)");
  return [] () -> int { throw InputError("command line", "flow", "a built monocular cue (not yet available)"); };
}

}  // namespace lz::apps

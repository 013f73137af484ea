// lz-eval disparity-table: placeholder (being written now).
#include "lz/core/error.hpp"
#include "lz_eval_commands.hpp"

namespace lz::apps {

EvalRun addDisparityTableCommand(CLI::App& app) {
  app.add_subcommand("disparity-table", "the paper's Table 2 (not built yet)");
  return [] () -> int { throw InputError("command line", "disparity-table", "not yet available"); };
}

}  // namespace lz::apps

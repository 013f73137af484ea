#pragma once
// Command-line parsing shared by the lz binaries: --help exits 0, a bad command line exits 2.
#include <CLI/CLI.hpp>

#include <functional>

namespace lz::apps {

/// Parses argv; extra_check may throw a CLI::ParseError for cross-option rules. Returns -1 when the
/// program should go on, otherwise the exit code (0 after --help, 2 for a bad command line).
inline int parseCommandLine(CLI::App& app, int argc, char** argv, const std::function<void()>& extra_check = {}) {
  try {
    app.parse(argc, argv);
    if (extra_check) extra_check();
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints the problem
    return 2;
  }
  return -1;
}

}  // namespace lz::apps

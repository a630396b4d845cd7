// What every rmc command-line tool does alike (docs/cli.md): its exit codes, how bad input is reported, and how
// CLI11's parse errors and a run's exceptions become one line on stderr and an exit code. Header-only: each tool
// is one source file (tools/CMakeLists.txt).
#pragma once

#include <exception>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

// The project's version (CMakeLists.txt: project(rmc VERSION ...)), given to every program by tools/ and daemon/.
#ifndef RMC_VERSION
#error "RMC_VERSION is not defined: tools/CMakeLists.txt and daemon/CMakeLists.txt define it for their programs"
#endif

namespace rmc::cli {

// 0 is done. 1: the input was fine but there is no result (an unreachable pose, a failed solve, a file that cannot
// be written). 2: bad input, which the user must change.
constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

// Bad command-line input: reported on stderr, exit code 2.
struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Parses the command line into `app`, which also gets --version. nullopt when the tool should go on; otherwise
// the exit code to return: 0 for --help and --version (after printing them), kExitBadInput for anything CLI11
// refuses, reported as "PROGRAM: problem (see PROGRAM --help)".
inline std::optional<int> Parse(CLI::App& app, const std::string& program, int argc, char** argv) {
  app.set_version_flag("--version", program + " (rmc) " + RMC_VERSION);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << program << ": " << e.what() << " (see " << program << " --help)\n";
    return kExitBadInput;
  }
  return std::nullopt;
}

// The exit code of `run()`; an exception it throws is reported as "PROGRAM: what()" and exits with kExitBadInput
// for BadInput and kExitFailure for anything else, so that no tool ends in std::terminate.
template <typename Run>
int RunReporting(const std::string& program, Run&& run) {
  try {
    return run();
  } catch (const BadInput& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return kExitFailure;
  }
}

}  // namespace rmc::cli

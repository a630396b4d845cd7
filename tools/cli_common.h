// What every rmc command-line tool does alike (docs/cli.md): its exit codes, how bad input is reported, and how
// CLI11's parse errors and a run's exceptions become one line on stderr and an exit code. Header-only: each tool
// is one source file (tools/CMakeLists.txt).
#pragma once

#include <exception>
#include <filesystem>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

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

// A file a tool reads or writes, with what names it on the command line ("--out-robot", "the campaign"), for
// messages.
struct NamedPath {
  std::string name;
  std::string path;  // "" when the option was not given
};

// Whether two paths name one file: the same inode when both exist (./a and a, a hard link, a symbolic link), else
// the same path once made absolute and normal, symbolic links of its folders resolved (an output not written yet).
inline bool SameFile(const std::string& a, const std::string& b) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (fs::equivalent(a, b, error)) return true;
  const auto normal = [](const std::string& path) {
    std::error_code ignored;
    // Absolute first: weakly_canonical leaves a relative path of which nothing exists as it is.
    const fs::path absolute = fs::absolute(path, ignored).lexically_normal();
    const fs::path canonical = fs::weakly_canonical(absolute, ignored);
    return ignored ? absolute : canonical;
  };
  return normal(a) == normal(b);
}

// Refuses (BadInput), before anything is written, an output that names one of the inputs, or another output: a
// tool must never write over what it reads (rmc-solve --out-robot naming the campaign file would replace the
// measurements with a robot file), and two outputs in one file would leave only one of them. Empty paths are
// options not given and are skipped.
inline void RequireOutputsApart(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs) {
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    const NamedPath& output = outputs[k];
    if (output.path.empty()) continue;
    for (const NamedPath& input : inputs) {
      if (!input.path.empty() && SameFile(output.path, input.path)) {
        throw BadInput(output.name + " '" + output.path + "' and " + input.name + " '" + input.path +
                       "' name the same file: an output must not overwrite an input");
      }
    }
    for (std::size_t other = k + 1; other < outputs.size(); ++other) {
      if (!outputs[other].path.empty() && SameFile(output.path, outputs[other].path)) {
        throw BadInput(output.name + " and " + outputs[other].name + " name the same file '" + output.path +
                       "': each output needs its own");
      }
    }
  }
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

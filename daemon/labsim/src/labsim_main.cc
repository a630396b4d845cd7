// rmc-labsim: the simulated lab (docs/labsim.md): the C500C controller on a pseudo-terminal for a465-bridge, with
// the real robot (nominal + deviations + repeatability) behind it, the camera and displacement sensor on LCM, the
// operator who places the rulers and teaches, heartbeats, and injected faults.
// Exit codes: 0 after SIGTERM or SIGINT, 1 when LCM or the terminal cannot start or an output cannot be written,
// 2 for a bad command line or configuration (or a plan the robot cannot reach).
#include <csignal>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include "cli_common.h"
#include "rmc/labsim/labsim.h"
#include "rmc/labsim/labsim_config.h"

namespace {

volatile std::sig_atomic_t g_stop = 0;

void RequestStop(int) { g_stop = 1; }

}  // namespace

int main(int argc, char** argv) {
  const std::string program = "rmc-labsim";
  CLI::App app{"rmc-labsim: a simulated lab for rmcd: the A465's C500C controller on a pseudo-terminal (for "
               "a465-bridge), the camera and displacement sensor answering capture_request_t on LCM, the operator, "
               "heartbeats and injected faults (docs/labsim.md)"};
  std::string config_path;
  std::string lcm_url;
  std::string link;
  double time_scale = 0.0;
  bool verbose = false;
  app.add_option("--config", config_path, "configuration file (schema rmc-labsim/1)")->required();
  app.add_option("--lcm-url", lcm_url, "LCM provider, instead of the configuration's lcm_url");
  app.add_option("--link", link, "symbolic link to the controller's terminal, instead of controller.link");
  app.add_option("--time-scale", time_scale, "emulated time runs this many times faster, instead of "
                                             "controller.time_scale")->check(CLI::PositiveNumber);
  app.add_flag("--verbose,-v", verbose, "one line on stderr per event (frames, readings, faults, operator)");
  if (const std::optional<int> exit_code = rmc::cli::Parse(app, program, argc, argv)) return *exit_code;

  return rmc::cli::RunReporting(program, [&]() {
    rmc::lab::LabsimConfig config;
    try {
      config = rmc::lab::LoadLabsimConfig(config_path);
    } catch (const rmc::lab::LabsimConfigError& error) {
      throw rmc::cli::BadInput(error.what());
    }
    if (!lcm_url.empty()) {
      const std::string problem = rmc::lab::LcmUrlProblem(lcm_url);
      if (!problem.empty()) throw rmc::cli::BadInput("--lcm-url: " + problem);
      config.lcm_url = lcm_url;
    }
    if (!link.empty()) config.emulator.link_path = link;
    if (time_scale > 0.0) config.emulator.time_scale = time_scale;

    // A known provider that does not start is this host's problem (a multicast route), not the configuration's.
    lcm::LCM lcm(config.lcm_url);
    if (!lcm.good()) {
      std::cerr << program << ": cannot start LCM with '" << config.lcm_url
                << "' (a multicast provider needs a multicast route; see docs/messages.md)\n";
      return rmc::cli::kExitFailure;
    }
    std::signal(SIGTERM, RequestStop);
    std::signal(SIGINT, RequestStop);

    rmc::lab::Labsim::Log log;
    if (verbose) log = [&program](const std::string& line) { std::cerr << program << ": " << line << "\n"; };
    std::optional<rmc::lab::Labsim> labsim;
    try {
      labsim.emplace(lcm, config, log);
    } catch (const std::runtime_error& error) {
      // A placement the robot cannot be taught on or stepped along is the configuration's problem.
      const std::string what = error.what();
      if (what.rfind("placement ", 0) == 0) throw rmc::cli::BadInput(config_path + ": " + what);
      throw;
    }
    // The one line a script waits for: where a465-bridge must open the controller.
    std::cerr << program << ": controller on " << labsim->device_path() << ", LCM " << config.lcm_url
              << ", operator " << (config.op.mode == rmc::lab::OperatorMode::kAuto ? "auto" : "manual") << std::endl;
    labsim->Run(g_stop);
    std::cerr << program << ": stopped\n";
    return 0;
  });
}

// rmcd: the calibration daemon (docs/rmcd.md). Runs in the foreground (systemd Type=notify; it never forks),
// resumes an interrupted campaign from its log at start, SIGTERM / SIGINT stop it cleanly, SIGHUP reloads the
// configuration. Exit codes: 0 stopped by a signal, 1 failure (LCM, the output directory, an unusable log),
// 2 bad input (the command line, the configuration).
#include <systemd/sd-daemon.h>

#include <csignal>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include "cli_common.h"
#include "library_logs.h"
#include "rmc/rmcd/rmcd_config.h"
#include "rmc/rmcd/rmcd_daemon.h"

namespace {

volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_reload = 0;

void OnStop(int) { g_stop = 1; }
void OnReload(int) { g_reload = 1; }

void Notify(const std::string& text) {
  // A no-op returning 0 when NOTIFY_SOCKET is unset (not started by systemd).
  sd_notify(0, text.c_str());
}

int Run(const std::string& config_path, bool foreground) {
  rmc::lab::RmcdConfig config;
  try {
    config = rmc::lab::LoadRmcdConfig(config_path);
    rmc::lab::LoadBridgeKey(&config);
  } catch (const rmc::lab::RmcdConfigError& e) {
    throw rmc::cli::BadInput(e.what());
  }
  lcm::LCM lcm(config.lcm_url);
  if (!lcm.good()) {
    std::cerr << "rmcd: LCM does not start with " << config.lcm_url
              << " (no multicast route? docs/messages.md, \"Providers\")\n";
    return rmc::cli::kExitFailure;
  }
  rmc::lab::RmcDaemon daemon(lcm, config);
  const std::string resumed = daemon.Resume();
  if (!resumed.empty()) std::cerr << "rmcd: " << resumed << "\n";

  std::signal(SIGTERM, OnStop);
  std::signal(SIGINT, OnStop);
  std::signal(SIGHUP, OnReload);
  uint64_t watchdog_us = 0;
  const bool watchdog = sd_watchdog_enabled(0, &watchdog_us) > 0;
  int64_t next_watchdog = 0;
  std::string last_status;
  Notify("READY=1\nSTATUS=" + daemon.StatusLine());
  std::cerr << "rmcd: ready on " << config.lcm_url << ", campaigns in " << config.output_dir << "\n";
  while (g_stop == 0) {
    daemon.Poll(50);
    if (g_reload != 0) {
      g_reload = 0;
      Notify("RELOADING=1");
      std::string problem;
      try {
        rmc::lab::RmcdConfig reloaded = rmc::lab::LoadRmcdConfig(config_path);
        rmc::lab::LoadBridgeKey(&reloaded);
        problem = daemon.Reload(reloaded);
      } catch (const std::exception& e) {
        problem = e.what();
      }
      std::cerr << "rmcd: SIGHUP: " << (problem.empty() ? "reloaded " + config_path
                                                         : "kept the old configuration: " + problem)
                << "\n";
      Notify("READY=1");
    }
    const std::string status = daemon.StatusLine();
    if (status != last_status) {
      last_status = status;
      Notify("STATUS=" + status);
      if (foreground) std::cout << "rmcd: " << status << std::endl;
    }
    const int64_t now = rmc::lab::NowUtime();
    if (watchdog && now >= next_watchdog) {
      Notify("WATCHDOG=1");
      next_watchdog = now + static_cast<int64_t>(watchdog_us / 2);
    }
  }
  Notify("STOPPING=1");
  daemon.Shutdown();
  std::cerr << "rmcd: stopped, log closed\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Ceres' glog lines reach the journal as one "rmcd: Ceres: ..." line, never raw (tools/library_logs.h).
  rmc::cli::RouteLibraryLogs("rmcd");
  CLI::App app{"rmcd: the rmc calibration daemon (docs/rmcd.md). Exit codes: 0 stopped by SIGTERM/SIGINT, "
               "1 failure, 2 bad input."};
  std::string config_path;
  bool foreground = false;
  app.add_option("--config", config_path, "configuration file (rmc-rmcd/1)")->required();
  app.add_flag("--foreground", foreground,
               "also print every change of the campaign's status on stdout (rmcd never forks: systemd runs it as "
               "Type=notify)");
  if (const std::optional<int> exit_code = rmc::cli::Parse(app, "rmcd", argc, argv)) return *exit_code;
  return rmc::cli::RunReporting("rmcd", [&] { return Run(config_path, foreground); });
}

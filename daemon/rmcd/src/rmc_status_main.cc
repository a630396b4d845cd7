// rmc-status: a live view of an rmcd campaign from its campaign_status_t messages (docs/rmcd.md, "rmc-status"):
// the state, a progress bar, the last measurement, the errors. --once prints one status and exits 0, or 1 when
// none arrives within --timeout. With a command (--start NAME, --confirm I, --pause, ...) it sends that
// campaign_command_t and prints rmcd's answer. Exit codes: 0 done, 1 no status, a refused command or an LCM
// failure, 2 bad input.
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "rmc/lab/lcm_channels.h"
#include "rmc/lab/lcm_decode.h"
#include "rmc/lab/lcm_subscription.h"
#include "rmc/rmcd/rmcd_config.h"
#include "rmc/rmcd/rmcd_daemon.h"
#include "rmc/rmcd/status_view.h"
#include "rmc_lcm/campaign_command_t.hpp"
#include "rmc_lcm/campaign_status_t.hpp"
#include "rmc_lcm/ruler_measurement_t.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void OnStop(int) { g_stop = 1; }

struct Request {
  int8_t command = 0;  // 0: none, only watch
  int32_t index = 0;
  std::string argument;
};

int Run(const std::string& url, bool once, bool json, double timeout_s, const Request& request) {
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::cerr << "rmc-status: LCM does not start with " << url << "\n";
    return rmc::cli::kExitFailure;
  }
  std::optional<rmc_lcm::campaign_status_t> status;
  std::optional<rmc_lcm::ruler_measurement_t> measurement;
  bool fresh = false;
  rmc::lab::LcmSubscription status_subscription(lcm, rmc::lab::channels::kCampaignStatus,
                                                [&](const void* data, int size, const std::string& channel) {
                                                  std::string error;
                                                  auto s = rmc::lab::DecodeMessage<rmc_lcm::campaign_status_t>(
                                                      channel, data, size, &error);
                                                  if (!s) {
                                                    std::cerr << "rmc-status: " << error << "\n";
                                                    return;
                                                  }
                                                  status = std::move(s);
                                                  fresh = true;
                                                });
  rmc::lab::LcmSubscription measurement_subscription(
      lcm, rmc::lab::channels::kRulerMeasurement, [&](const void* data, int size, const std::string& channel) {
        std::string error;
        auto m = rmc::lab::DecodeMessage<rmc_lcm::ruler_measurement_t>(channel, data, size, &error);
        if (m) measurement = std::move(m);
      });
  std::signal(SIGINT, OnStop);
  std::signal(SIGTERM, OnStop);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int64_t command_id = 0;
  if (request.command != 0) {
    rmc_lcm::campaign_command_t c;
    c.schema_version = rmc_lcm::campaign_command_t::SCHEMA_VERSION;
    c.utime = rmc::lab::NowUtime();
    c.command_id = c.utime;  // increasing over runs of rmc-status, as the messages' rule asks
    c.sender = "rmc-status";
    c.command = request.command;
    c.index = request.index;
    c.argument = request.argument;
    command_id = c.command_id;
    std::vector<uint8_t> bytes(static_cast<size_t>(c.getEncodedSize()));
    c.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    lcm.publish(rmc::lab::channels::kCampaignCommand, bytes.data(), static_cast<unsigned int>(bytes.size()));
  }
  while (g_stop == 0) {
    lcm.handleTimeout(100);
    if (command_id != 0) {
      // A command: wait for the status that answers it.
      if (fresh && status->last_command_id == command_id) {
        std::cout << (json ? rmc::lab::StatusJson(*status, measurement).dump(2)
                           : rmc::lab::StatusText(*status, measurement))
                  << std::endl;
        if (status->last_command_result == "ok") return 0;
        std::cerr << "rmc-status: rmcd " << status->last_command_result << "\n";
        return rmc::cli::kExitFailure;
      }
      fresh = false;
      if (std::chrono::steady_clock::now() > deadline) {
        std::cerr << "rmc-status: no answer from rmcd to the command within " << timeout_s << " s\n";
        return rmc::cli::kExitFailure;
      }
      continue;
    }
    if (fresh) {
      fresh = false;
      if (json) {
        std::cout << rmc::lab::StatusJson(*status, measurement).dump(once ? 2 : -1) << std::endl;
      } else {
        std::cout << rmc::lab::StatusText(*status, measurement) << std::endl;
      }
      if (once) return 0;
    }
    if (once && std::chrono::steady_clock::now() > deadline) {
      std::cerr << "rmc-status: no campaign status on " << rmc::lab::channels::kCampaignStatus << " within "
                << timeout_s << " s (is rmcd running on " << url << "?)\n";
      return rmc::cli::kExitFailure;
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rmc-status: live view of an rmcd campaign (docs/rmcd.md). Exit codes: 0 done, 1 no status, "
               "2 bad input."};
  std::string url = rmc::lab::kDefaultLcmUrl;
  bool once = false;
  bool json = false;
  double timeout_s = 3.0;
  app.add_option("--lcm-url", url, "LCM URL (default udpm://239.255.76.67:7667?ttl=0)");
  app.add_flag("--once", once, "print one status and exit (1 when none arrives within --timeout)");
  app.add_flag("--json", json, "JSON output, one object per status");
  app.add_option("--timeout", timeout_s, "with --once or a command: seconds to wait for rmcd (default 3)")
      ->check(CLI::PositiveNumber);
  // The operator's commands (campaign_command_t); one at a time.
  using C = rmc_lcm::campaign_command_t;
  std::string start, start_repeatability;
  int confirm = -1;
  bool pause = false, resume = false, abort = false, estop = false;
  auto* commands = app.add_option_group("commands", "send one command to rmcd and print its answer");
  commands->add_option("--start", start, "start a calibration campaign of this name");
  commands->add_option("--start-repeatability", start_repeatability, "start a repeatability campaign of this name");
  commands->add_option("--confirm", confirm, "confirm placement I (the ruler placed, the reference pose taught)")
      ->check(CLI::NonNegativeNumber);
  commands->add_flag("--pause", pause, "pause after the step under way");
  commands->add_flag("--resume", resume, "resume a paused or e-stopped campaign");
  commands->add_flag("--abort", abort, "abort the campaign (what was recorded is kept)");
  commands->add_flag("--estop", estop, "stop at once: no further move");
  commands->require_option(0, 1);
  if (const std::optional<int> exit_code = rmc::cli::Parse(app, "rmc-status", argc, argv)) return *exit_code;
  Request request;
  if (!start.empty()) request = {C::COMMAND_START, 0, start};
  if (!start_repeatability.empty()) request = {C::COMMAND_START_REPEATABILITY, 0, start_repeatability};
  if (confirm >= 0) request = {C::COMMAND_CONFIRM_PLACEMENT, confirm, ""};
  if (pause) request = {C::COMMAND_PAUSE, 0, ""};
  if (resume) request = {C::COMMAND_RESUME, 0, ""};
  if (abort) request = {C::COMMAND_ABORT, 0, ""};
  if (estop) request = {C::COMMAND_ESTOP, 0, ""};
  return rmc::cli::RunReporting("rmc-status", [&] { return Run(url, once, json, timeout_s, request); });
}

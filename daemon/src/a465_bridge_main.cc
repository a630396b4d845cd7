// a465-bridge: between LCM and the Thermo CRS A465's C500C controller on a serial line (docs/a465-protocol.md).
// Exit codes: 0 after SIGTERM or SIGINT, 1 when LCM cannot start, 2 for a bad command line, configuration or key.
// Runs in the foreground (systemd Type=notify: READY=1 once serving, STOPPING=1 on the way out).
#include <systemd/sd-daemon.h>

#include <csignal>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include "cli_common.h"
#include "rmc/lab/a465_bridge.h"
#include "rmc/lab/bridge_config.h"
#include "rmc/lab/move_auth.h"

namespace {

volatile std::sig_atomic_t g_stop = 0;

void RequestStop(int) { g_stop = 1; }

}  // namespace

int main(int argc, char** argv) {
  const std::string program = "a465-bridge";
  CLI::App app{"a465-bridge: executes signed move_command_t messages on a Thermo CRS A465 (C500C controller) over a "
               "serial line and publishes joint_state_t, move_status_t, heartbeat_t and bridge_session_t on LCM"};
  std::string config_path;
  std::string device;
  std::string lcm_url;
  std::string new_key;
  app.add_option("config", config_path, "configuration file (schema rmc-a465-bridge/1)");
  app.add_option("--device", device, "serial port, instead of the configuration's serial.device");
  app.add_option("--lcm-url", lcm_url, "LCM provider, instead of the configuration's lcm_url");
  app.add_option("--new-key", new_key,
                 "write a new random key to this file (mode 0640, never over an existing file) and exit; give it to "
                 "auth.key_file here and bridge_key_file in rmcd's configuration");
  if (const std::optional<int> exit_code = rmc::cli::Parse(app, program, argc, argv)) return *exit_code;

  return rmc::cli::RunReporting(program, [&]() {
    if (!new_key.empty()) {
      try {
        rmc::lab::WriteNewAuthKey(new_key);
      } catch (const rmc::lab::AuthKeyError& error) {
        throw rmc::cli::BadInput(error.what());
      }
      std::cerr << program << ": wrote a new key to " << new_key << "\n";
      return 0;
    }
    if (config_path.empty()) throw rmc::cli::BadInput("give the configuration file (or --new-key FILE)");
    rmc::lab::BridgeConfig config;
    rmc::lab::AuthKey key{};
    try {
      config = rmc::lab::LoadBridgeConfig(config_path);
      key = rmc::lab::LoadAuthKey(config.key_file);
    } catch (const rmc::lab::BridgeConfigError& error) {
      throw rmc::cli::BadInput(error.what());
    } catch (const rmc::lab::AuthKeyError& error) {
      throw rmc::cli::BadInput(config_path + ": auth.key_file: " + error.what());
    }
    if (!device.empty()) config.serial.device = device;
    if (!lcm_url.empty()) config.lcm_url = lcm_url;
    // One attempt per reconnection; the bridge's loop spaces them (reconnect_period_s) and keeps publishing.
    config.session.reconnect_timeout = std::chrono::milliseconds(0);

    // An unknown provider is a mistake in the configuration; a known one that does not start is this host's.
    bool known_provider = false;
    for (const char* provider : {"udpm://", "mpudpm://", "memq://", "file://", "tcpq://"}) {
      known_provider = known_provider || config.lcm_url.rfind(provider, 0) == 0;
    }
    if (!known_provider) {
      throw rmc::cli::BadInput("lcm_url '" + config.lcm_url + "' names no LCM provider (udpm://, memq://, file://, "
                               "tcpq://)");
    }
    lcm::LCM lcm(config.lcm_url);
    if (!lcm.good()) {
      std::cerr << program << ": cannot start LCM with '" << config.lcm_url
                << "' (a multicast provider needs a multicast route; see docs/messages.md)\n";
      return rmc::cli::kExitFailure;
    }
    struct sigaction action {};
    action.sa_handler = RequestStop;
    sigemptyset(&action.sa_mask);
    sigaction(SIGTERM, &action, nullptr);
    sigaction(SIGINT, &action, nullptr);

    rmc::lab::SerialPort port;
    std::optional<rmc::lab::ControllerSession> session;
    try {
      session.emplace(port, config.serial, config.session);
    } catch (const std::invalid_argument& error) {
      throw rmc::cli::BadInput(config_path + ": " + error.what());
    }
    rmc::lab::A465Bridge bridge(lcm, port, *session, config, key);
    std::cerr << program << ": serving " << config.serial.device << " (" << config.serial.Describe() << ") on "
              << config.lcm_url << ", moves signed by '" << config.sender << "' only (bridge session "
              << bridge.session_id() << ")\n";
    // A no-op when NOTIFY_SOCKET is unset (not started by systemd).
    sd_notify(0, "READY=1\nSTATUS=serving the controller");
    bridge.Run(g_stop);
    sd_notify(0, "STOPPING=1");
    std::cerr << program << ": stopped\n";
    return 0;
  });
}

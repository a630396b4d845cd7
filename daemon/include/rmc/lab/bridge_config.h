// The configuration of a465-bridge: a strict YAML file (schema rmc-a465-bridge/1, every key known, units in the
// key names), described in docs/a465-protocol.md.
#pragma once

#include <stdexcept>
#include <string>

#include "rmc/lab/controller_session.h"
#include "rmc/lab/serial_port.h"

namespace rmc::lab {

// LCM provider by default: multicast with ttl=0, so nothing leaves the host unless configured.
inline constexpr char kDefaultLcmUrl[] = "udpm://239.255.76.67:7667?ttl=0";

struct BridgeConfig {
  SerialSettings serial;
  SessionOptions session;  // session.limits: the robot file's joint limits and the `limits:` section
  std::string robot_file;  // the robot file of the limits, resolved
  // Who may move the arm (move_auth.h): the key file both this bridge and the sender read, and the sender's name.
  std::string key_file;
  std::string sender = "rmcd";
  // A move command whose utime is further than this from the bridge's clock is refused as stale (or from a clock
  // that is not set): s.
  double max_command_age_s = 5.0;
  std::string lcm_url = kDefaultLcmUrl;
  double move_timeout_s = 60.0;          // a move not finished by then is reported FAILED (unless the command says)
  double joint_state_period_s = 0.1;     // joint_state_t while idle; as fast as the line allows while moving
  double heartbeat_period_s = 1.0;
  double reconnect_period_s = 1.0;       // between attempts to reopen a lost serial line
};

// "FILE:LINE: KEY: problem".
class BridgeConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Paths in the file (robot, auth.key_file) are relative to `base_folder`.
BridgeConfig ParseBridgeConfig(const std::string& yaml_text, const std::string& source_name,
                               const std::string& base_folder);
BridgeConfig LoadBridgeConfig(const std::string& path);

}  // namespace rmc::lab

// rmcd's configuration (schema rmc-rmcd/1, docs/rmcd.md): the campaign plan and the measurement head's files, the
// LCM URL, the safety envelope, retries, timeouts and the output directory. Read strictly like every YAML file of
// rmc: every key known, none twice, units in the key names, "FILE:LINE: KEY: problem" on any fault.
#pragma once

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "rmc/core/campaign.h"
#include "rmc/core/robot_model.h"
#include "rmc/lab/move_auth.h"
#include "rmc/vision/camera_model.h"
#include "rmc/vision/displacement_sensor.h"
#include "rmc/vision/ruler_spec.h"

namespace rmc::lab {

// Any problem with an rmcd configuration; what() is "FILE:LINE: KEY: problem".
class RmcdConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr char kDefaultLcmUrl[] = "udpm://239.255.76.67:7667?ttl=0";

struct SafetyLimits {
  // The tool (camera) position in the world, by the nominal kinematics of every commanded target, must lie in this
  // box (inclusive), m.
  std::array<double, 3> workspace_min_m{};
  std::array<double, 3> workspace_max_m{};
  // Per joint (the file: one number for all, or a list of 6), between the present joint state and a move's target.
  std::array<double, 6> max_joint_step_rad{0.5, 0.5, 0.5, 0.5, 0.5, 0.5};
  double heartbeat_stale_s = 2.0;   // the bridge's heartbeat older than this: no move is commanded
};

struct RetryLimits {
  int capture = 3;  // a frame or reading that fails (timeout, bad status) is asked again this many times
  int move = 2;     // a move REJECTED, FAILED or timed out is commanded again (a new command id) this many times,
  double move_delay_s = 1.0;  // this long after the failure (a link that is down gets the time to come back)
};

struct Timeouts {
  double move_s = 60.0;         // from a move command to its FINISHED status
  double capture_s = 5.0;       // from a capture request to both the frame and the reading
  double joint_state_s = 1.0;   // the newest joint state may be this old when a placement is confirmed
};

struct RepeatabilitySettings {
  int cycles = 5;            // each cycle approaches from the six directions +-x, +-y, +-z: 6 x cycles images
  double approach_m = 0.02;  // distance of the approach poses from the taught pose, world frame
};

struct RmcdConfig {
  std::string source;        // the file it was read from, for messages
  std::string plan_path;     // resolved against the configuration's folder
  RobotModel nominal;        // the robot the controller believes in, camera as its tool
  std::vector<RulerPlacement> placements;
  NoiseModel noise;          // the solver's weights (the plan's noise unless the configuration gives its own)
  vision::CameraModel camera;
  vision::RulerSpec ruler;
  vision::DisplacementSensor sensor;
  std::string lcm_url = kDefaultLcmUrl;
  std::string output_dir;    // campaigns go into <output_dir>/<campaign name>/
  std::string bridge_source = "a465-bridge";  // heartbeat_t.source of the controller bridge
  // The key a465-bridge reads too (bridge_key_file): rmcd signs every move command with it. Without it the bridge
  // refuses every move.
  std::string bridge_key_file;
  std::optional<AuthKey> bridge_key;
  SafetyLimits safety;
  RetryLimits retries;
  Timeouts timeouts;
  RepeatabilitySettings repeatability;
  double move_speed_percent = 0.0;  // move_command_t.speed_percent (0: the controller's)
};

// Reads and validates a configuration; relative paths are resolved against its folder. Throws RmcdConfigError.
RmcdConfig LoadRmcdConfig(const std::string& path);
// Reads bridge_key_file into bridge_key (when one is named). Throws RmcdConfigError naming the file and the problem.
void LoadBridgeKey(RmcdConfig* config);
// The same from text; `base_folder` is what relative paths are resolved against.
RmcdConfig ParseRmcdConfig(const std::string& yaml_text, const std::string& source_name,
                           const std::string& base_folder);

}  // namespace rmc::lab

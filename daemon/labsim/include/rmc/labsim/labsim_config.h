// rmc-labsim's configuration (schema rmc-labsim/1, docs/labsim.md): which robot, truth, ruler placements, camera,
// ruler and sensor the simulated lab has, how the controller and the operator behave, and which faults it injects.
// Read strictly like every YAML file of rmc: every key known, none twice, units in the key names,
// "FILE:LINE: KEY: problem" on any fault; the files it names are read too, relative to its folder.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "rmc/core/campaign_plan.h"
#include "rmc/core/deviations.h"
#include "rmc/lab/c500c_emulator.h"
#include "rmc/labsim/fault_rule.h"
#include "rmc/vision/camera_model.h"
#include "rmc/vision/displacement_sensor.h"
#include "rmc/vision/ruler_camera.h"
#include "rmc/vision/ruler_spec.h"

namespace rmc::lab {

class LabsimConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The faults of the simulated camera and displacement sensor; each rule counts its own events (fault_rule.h).
struct CameraFaults {
  FaultRule drop_frames;     // event: a frame asked for; hit: never published, its sequence number skipped
  FaultRule corrupt_frames;  // event: a frame asked for; hit: published with garbled, cut data (fails to decode)
  FaultRule drop_readings;   // event: a reading asked for; hit: it is never published
  FaultRule stall;           // event: a capture request; hit: the camera and sensor answer nothing for stall_s
  double stall_s = 2.0;      // real time
};

// One fault of the emulated controller (c500c_emulator.h), armed `at_s` seconds (real time) after the start.
struct ControllerFault {
  enum class Kind { kDropReplies, kDelayReplies, kLoseCommands, kFailCommands, kNoise, kDisconnect, kArmPower };
  Kind kind = Kind::kDropReplies;
  double at_s = 0.0;
  int count = 1;            // command lines hit (drop, delay, lose, fail)
  std::string verb;         // of those lines, "" for any ("moves", "joint", "w2", ...)
  double delay_s = 0.0;     // kDelayReplies
  std::string code;         // kFailCommands: the exception text, "Joint 2 limit exceeded"
  int bytes = 0;            // kNoise
  bool printable = false;   // kNoise
  double down_s = 0.0;      // kDisconnect
  bool power_on = false;    // kArmPower
};

enum class OperatorMode {
  kAuto,    // follows rmcd's campaign_status_t: places the ruler, teaches, confirms
  kManual,  // only when told on RMC_LABSIM_CONTROL ("place 2")
};

struct OperatorSettings {
  OperatorMode mode = OperatorMode::kAuto;
  // Standard deviation of the operator's teaching error, per joint, added to the taught joints (seeded).
  double teaching_error_rad = 0.0;
  // Confirm only once the bridge's joint_state_t shows the arm at rest at the taught pose (off: the emulator's own
  // state is enough, for a lab without a bridge).
  bool wait_for_joint_state = true;
  // When rmcd still waits for the same placement this long after a confirmation, confirm again.
  double confirm_retry_s = 3.0;
};

struct LabsimConfig {
  std::string source;  // the configuration file

  // The plan (core's rmc-plan/1): the nominal robot (its robot file with its tool: what the controller believes),
  // the placements where the rulers lie nominally, the placement errors and the teach posture.
  std::string plan_path;
  CampaignPlan plan;
  // The truth: the real robot is plan.nominal + deviations (the plan's own, unless the configuration's `truth`
  // replaces them).
  std::vector<Deviation> deviations;
  std::string deviation_source;
  RobotModel actual;

  vision::CameraModel camera;
  vision::RulerSpec ruler;
  vision::DisplacementSensor sensor;
  std::string camera_name = "flange";

  double joint_repeatability_rad = 0.0;  // per joint, where each motion comes to rest
  uint64_t seed = 1;                     // of every random number of the simulator

  EmulatorOptions emulator;  // time_scale, speeds, initial joints, link_path
  std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  double heartbeat_period_s = 1.0;

  std::string truth_path;          // core's truth file, written at the start ("" none)
  std::string nominal_robot_path;  // the nominal robot file for rmcd / rmc-solve, written at the start ("" none)

  OperatorSettings op;
  bool png = true;  // frames as PNG (else raw MONO8)
  vision::RenderOptions render;
  CameraFaults camera_faults;
  std::vector<ControllerFault> controller_faults;
};

// Why `url` names no LCM provider rmc knows (udpm://, mpudpm://, memq://, file://, tcpq://); "" when it does.
std::string LcmUrlProblem(const std::string& url);

// Reads and validates a configuration and the files it names; relative paths (plan, camera, ruler, sensor, truth
// table, outputs, the terminal link) are taken from the configuration's folder. Throws LabsimConfigError.
LabsimConfig LoadLabsimConfig(const std::string& path);
// The same from text: source_name names it in messages, base_folder is what relative paths are resolved against.
LabsimConfig ParseLabsimConfig(const std::string& yaml_text, const std::string& source_name,
                               const std::string& base_folder);

}  // namespace rmc::lab

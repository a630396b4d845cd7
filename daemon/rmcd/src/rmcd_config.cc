#include "rmc/rmcd/rmcd_config.h"

#include <cmath>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "rmc/core/campaign_plan.h"
#include "rmc/core/robot_file.h"
#include "rmc/vision/camera_file.h"
#include "rmc/vision/vision_files.h"
#include "text_files.h"
#include "yaml_fields.h"

namespace rmc::lab {
namespace {

using namespace yaml_fields;

constexpr FileKind kRmcdFile = {"rmc-rmcd/1", "an rmcd configuration", "an rmcd configuration",
                                "schema, plan, camera, ruler, sensor, output_dir, safety, ..."};
constexpr std::size_t kMaxFileBytes = 1u << 20;

std::array<double, 3> ReadVector3(const MapReader& map, const MapReader::Entry& entry) {
  if (!entry.value.IsSequence() || entry.value.size() != 3) {
    const std::string got =
        entry.value.IsSequence() ? "a list of " + std::to_string(entry.value.size()) : Describe(entry.value);
    map.Fail(entry, "must be [x, y, z], got " + got);
  }
  std::array<double, 3> out{};
  for (std::size_t i = 0; i < 3; ++i) {
    out[i] = ReadNumber(map, entry.key + "[" + std::to_string(i + 1) + "]", entry.value[i], entry.line);
  }
  return out;
}

// The largest joint change of one move: one number for every joint, or [q1, ..., q6]; each positive.
std::array<double, 6> ReadJointSteps(const MapReader& map, const MapReader::Entry& entry) {
  std::array<double, 6> out{};
  if (entry.value.IsSequence()) {
    if (entry.value.size() != 6) {
      map.Fail(entry, "must be one number or a list of 6, got a list of " + std::to_string(entry.value.size()));
    }
    for (std::size_t j = 0; j < 6; ++j) {
      out[j] = ReadNumber(map, entry.key + "[" + std::to_string(j + 1) + "]", entry.value[j], entry.line);
      if (!(out[j] > 0.0)) map.Fail(entry, "joint " + std::to_string(j + 1) + ": must be positive");
    }
    return out;
  }
  out.fill(ReadPositiveNumber(map, entry));
  return out;
}

// A file named by the configuration, loaded by its own reader; its error is reported at the key that names it,
// followed by the reader's own "FILE:LINE: KEY: problem".
template <typename Load>
auto LoadReferenced(const MapReader& file, const MapReader::Entry& entry, const std::string& base_folder,
                    Load&& load) {
  const std::string path = ResolvePath(base_folder, ReadNonEmptyString(file, entry));
  try {
    return load(path);
  } catch (const std::exception& error) {
    file.Fail(entry, std::string("cannot be used: ") + error.what());
  }
}

void ReadPlan(const MapReader& file, const std::string& base_folder, RmcdConfig* config) {
  const MapReader::Entry& entry =
      Required(file, "plan", "give the campaign plan (docs/plan-format.md), relative to this file's folder");
  const CampaignPlan plan = LoadReferenced(file, entry, base_folder, LoadCampaignPlan);
  config->plan_path = ResolvePath(base_folder, ReadNonEmptyString(file, entry));
  config->nominal = plan.nominal;
  config->placements = plan.placements;
  config->noise = plan.simulation.noise;
  if (config->placements.empty()) file.Fail(entry, "the plan has no placements");
  // The robot file, when given, replaces the plan's nominal robot (it must carry the camera as its tool).
  if (const MapReader::Entry* robot = file.Find("robot")) {
    const RobotModel model = LoadReferenced(file, *robot, base_folder, LoadRobotFile);
    if (model.name != plan.nominal.name) {
      file.Fail(*robot, "is robot '" + model.name + "', but the plan " + config->plan_path + " is of robot '" +
                            plan.nominal.name + "'");
    }
    config->nominal = model;
  }
  // Move commands, CommandedRulerPath and the safety checks are for six-joint arms.
  if (config->nominal.num_joints() != 6 || config->nominal.joint_limits.size() != 6) {
    file.Fail(entry, "rmcd drives six-joint arms; the robot '" + config->nominal.name + "' has " +
                         std::to_string(config->nominal.num_joints()));
  }
}

void ReadSafety(const MapReader& file, RmcdConfig* config) {
  const MapReader::Entry& entry = Required(
      file, "safety", "give workspace_min_m, workspace_max_m, max_joint_step_rad, heartbeat_stale_s");
  const MapReader map(file.source(), "safety", entry.value, entry.line);
  map.ExpectOnly({"workspace_min_m", "workspace_max_m", "max_joint_step_rad", "heartbeat_stale_s"});
  SafetyLimits& s = config->safety;
  s.workspace_min_m = ReadVector3(map, Required(map, "workspace_min_m", "give [x, y, z] of the box's low corner"));
  const MapReader::Entry& high = Required(map, "workspace_max_m", "give [x, y, z] of the box's high corner");
  s.workspace_max_m = ReadVector3(map, high);
  for (std::size_t i = 0; i < 3; ++i) {
    if (!(s.workspace_min_m[i] < s.workspace_max_m[i])) {
      map.Fail(high, "must be above workspace_min_m in every coordinate (coordinate " + std::to_string(i + 1) + ")");
    }
  }
  s.max_joint_step_rad = ReadJointSteps(map, Required(map, "max_joint_step_rad", "give the largest joint change"));
  s.heartbeat_stale_s = ReadPositiveNumber(map, Required(map, "heartbeat_stale_s", "give the heartbeat's staleness"));
}

void ReadRetries(const MapReader& file, RmcdConfig* config) {
  const MapReader::Entry* entry = file.Find("retries");
  if (entry == nullptr) return;
  const MapReader map(file.source(), "retries", entry->value, entry->line);
  map.ExpectOnly({"capture", "move", "move_delay_s"});
  if (const MapReader::Entry* e = map.Find("capture")) config->retries.capture = static_cast<int>(ReadWholeNumber(map, *e, 0, 100));
  if (const MapReader::Entry* e = map.Find("move")) config->retries.move = static_cast<int>(ReadWholeNumber(map, *e, 0, 100));
  if (const MapReader::Entry* e = map.Find("move_delay_s")) config->retries.move_delay_s = ReadPositiveNumber(map, *e);
}

void ReadTimeouts(const MapReader& file, RmcdConfig* config) {
  const MapReader::Entry* entry = file.Find("timeouts");
  if (entry == nullptr) return;
  const MapReader map(file.source(), "timeouts", entry->value, entry->line);
  map.ExpectOnly({"move_s", "capture_s", "joint_state_s"});
  if (const MapReader::Entry* e = map.Find("move_s")) config->timeouts.move_s = ReadPositiveNumber(map, *e);
  if (const MapReader::Entry* e = map.Find("capture_s")) config->timeouts.capture_s = ReadPositiveNumber(map, *e);
  if (const MapReader::Entry* e = map.Find("joint_state_s")) {
    config->timeouts.joint_state_s = ReadPositiveNumber(map, *e);
  }
}

void ReadRepeatability(const MapReader& file, RmcdConfig* config) {
  const MapReader::Entry* entry = file.Find("repeatability");
  if (entry == nullptr) return;
  const MapReader map(file.source(), "repeatability", entry->value, entry->line);
  map.ExpectOnly({"cycles", "approach_m"});
  if (const MapReader::Entry* e = map.Find("cycles")) config->repeatability.cycles = static_cast<int>(ReadWholeNumber(map, *e, 1, 1000));
  if (const MapReader::Entry* e = map.Find("approach_m")) {
    config->repeatability.approach_m = ReadPositiveNumber(map, *e);
  }
}

void ReadNoise(const MapReader& file, RmcdConfig* config) {
  const MapReader::Entry* entry = file.Find("noise");
  if (entry == nullptr) return;
  const MapReader map(file.source(), "noise", entry->value, entry->line);
  map.ExpectOnly({"offset_xy_m", "offset_z_m", "joint_repeatability_rad"});
  config->noise.offset_xy_m = ReadPositiveNumber(map, Required(map, "offset_xy_m", "give the image offsets' sigma"));
  config->noise.offset_z_m = ReadPositiveNumber(map, Required(map, "offset_z_m", "give the sensor's sigma"));
  const MapReader::Entry& joint = Required(map, "joint_repeatability_rad", "give the joints' repeatability sigma");
  config->noise.joint_repeatability_rad = ReadNumber(map, joint.key, joint.value, joint.line);
  if (config->noise.joint_repeatability_rad < 0.0) map.Fail(joint, "must not be negative");
}

RmcdConfig Parse(const std::string& yaml_text, const std::string& source, const std::string& base_folder) {
  const YAML::Node root = ParseSingleDocument(yaml_text, source, kRmcdFile);
  const MapReader file(source, root, kRmcdFile);
  file.ExpectOnly({"schema", "plan", "robot", "camera", "ruler", "sensor", "lcm_url", "output_dir", "bridge_source",
                   "bridge_key_file",
                   "safety", "retries", "timeouts", "repeatability", "noise", "move_speed_percent"});
  ReadSchema(file, kRmcdFile);
  RmcdConfig config;
  config.source = source;
  ReadPlan(file, base_folder, &config);
  config.camera = LoadReferenced(file, Required(file, "camera", "give the camera file (rmc-camera/1)"), base_folder,
                                 vision::LoadCameraFile);
  config.ruler = LoadReferenced(file, Required(file, "ruler", "give the ruler file (rmc-ruler/1)"), base_folder,
                                vision::LoadRulerFile);
  config.sensor = LoadReferenced(file, Required(file, "sensor", "give the displacement sensor file (rmc-sensor/1)"),
                                 base_folder, vision::LoadSensorFile);
  if (const MapReader::Entry* e = file.Find("lcm_url")) config.lcm_url = ReadNonEmptyString(file, *e);
  config.output_dir = ResolvePath(base_folder, ReadNonEmptyString(
                                               file, Required(file, "output_dir", "give the campaigns' folder")));
  if (const MapReader::Entry* e = file.Find("bridge_source")) config.bridge_source = ReadNonEmptyString(file, *e);
  if (const MapReader::Entry* e = file.Find("bridge_key_file")) {
    // Read when rmcd starts (LoadBridgeKey), not here: the lab's file names /etc/rmc/bridge.key, which a test host
    // has not.
    config.bridge_key_file = ResolvePath(base_folder, ReadNonEmptyString(file, *e));
  }
  if (const MapReader::Entry* e = file.Find("move_speed_percent")) {
    config.move_speed_percent = static_cast<int>(ReadWholeNumber(file, *e, 0, 100));
  }
  ReadSafety(file, &config);
  ReadRetries(file, &config);
  ReadTimeouts(file, &config);
  ReadRepeatability(file, &config);
  ReadNoise(file, &config);
  return config;
}

}  // namespace

RmcdConfig ParseRmcdConfig(const std::string& yaml_text, const std::string& source_name,
                           const std::string& base_folder) {
  return RethrowAs<RmcdConfigError>([&] { return Parse(yaml_text, source_name, base_folder); });
}

void LoadBridgeKey(RmcdConfig* config) {
  if (config->bridge_key_file.empty()) return;
  try {
    config->bridge_key = LoadAuthKey(config->bridge_key_file);
  } catch (const AuthKeyError& error) {
    throw RmcdConfigError(config->source + ": bridge_key_file: " + error.what());
  }
}

RmcdConfig LoadRmcdConfig(const std::string& path) {
  const std::string text =
      text_files::ReadWholeFileOrThrow<RmcdConfigError>(path, "rmcd configuration", kMaxFileBytes);
  return ParseRmcdConfig(text, path, std::filesystem::path(path).parent_path().string());
}

}  // namespace rmc::lab

// Reading a465-bridge's configuration (bridge_config.h) with the core's strict YAML helpers.
#include "rmc/lab/bridge_config.h"

#include <cmath>
#include <filesystem>

#include "rmc/core/robot_file.h"
#include "text_files.h"
#include "yaml_fields.h"

namespace rmc::lab {

namespace {

using namespace yaml_fields;

constexpr FileKind kBridgeFile = {"rmc-a465-bridge/1", "an a465-bridge configuration", "a configuration",
                                  "schema, serial, ..."};
constexpr std::size_t kMaxFileBytes = 1u << 20;

// A number that must be positive; `fallback` when the key is absent.
double ReadPositive(const MapReader& map, const std::string& key, double fallback) {
  const MapReader::Entry* entry = map.Find(key);
  return entry == nullptr ? fallback : ReadPositiveNumber(map, *entry);
}

std::chrono::milliseconds Milliseconds(double seconds) {
  return std::chrono::milliseconds(static_cast<long long>(std::llround(seconds * 1000.0)));
}

// Six numbers.
std::array<double, 6> ReadSix(const MapReader& map, const MapReader::Entry& entry) {
  if (!entry.value.IsSequence() || entry.value.size() != 6) {
    map.Fail(entry, "must be a list of 6 numbers, one per joint, got " + Describe(entry.value));
  }
  std::array<double, 6> values{};
  for (std::size_t i = 0; i < 6; ++i) {
    values[i] = ReadNumber(map, entry.key + "[" + std::to_string(i) + "]", entry.value[i],
                           LineOf(entry.value[i], entry.line));
  }
  return values;
}

void ReadSerial(const MapReader& file, BridgeConfig* config) {
  const MapReader::Entry& entry = Required(file, "serial", "give {device: /dev/ttyS0, baud_rate: 57600, framing: 8N1}");
  const MapReader map(file.source(), "serial", entry.value, entry.line);
  map.ExpectOnly({"device", "baud_rate", "framing"});
  config->serial.device = ReadNonEmptyString(map, Required(map, "device", "give the serial port, e.g. /dev/ttyS0"));
  if (const MapReader::Entry* baud = map.Find("baud_rate")) {
    config->serial.baud_rate = ReadWholeNumber(map, *baud, 1, 4000000);
  }
  if (const MapReader::Entry* framing = map.Find("framing")) {
    std::string problem;
    if (!ParseFraming(ReadString(map, *framing), &config->serial, &problem)) map.Fail(*framing, problem);
  }
  const std::string problem = config->serial.Check();
  if (!problem.empty()) map.Fail(entry.line, "serial", problem);
}

void ReadController(const MapReader& file, BridgeConfig* config) {
  const MapReader::Entry* entry = file.Find("controller");
  if (entry == nullptr) return;
  const MapReader map(file.source(), "controller", entry->value, entry->line);
  map.ExpectOnly({"app", "reply_timeout_s", "move_timeout_s", "joint_signs", "joint_offsets_deg"});
  SessionOptions& session = config->session;
  if (const MapReader::Entry* app = map.Find("app")) {
    session.app = ReadNonEmptyString(map, *app);
    if (!a465::IsValidVariableName(session.app)) map.Fail(*app, "'" + session.app + "' is not an application name");
  }
  session.reply_timeout = Milliseconds(ReadPositive(map, "reply_timeout_s", 2.0));
  config->move_timeout_s = ReadPositive(map, "move_timeout_s", config->move_timeout_s);
  if (const MapReader::Entry* signs = map.Find("joint_signs")) {
    session.joints.sign = ReadSix(map, *signs);
    for (double sign : session.joints.sign) {
      if (sign != 1.0 && sign != -1.0) map.Fail(*signs, "every sign must be 1 or -1");
    }
  }
  if (const MapReader::Entry* offsets = map.Find("joint_offsets_deg")) {
    const std::array<double, 6> deg = ReadSix(map, *offsets);
    for (int i = 0; i < 6; ++i) session.joints.offset_rad[i] = DegToRad(deg[i]);
  }
}

// The robot file's joint limits: the arm is never commanded beyond them.
void ReadRobot(const MapReader& file, const std::string& base_folder, BridgeConfig* config) {
  const MapReader::Entry& entry = Required(
      file, "robot", "give the robot file whose joint limits the bridge keeps to (config/robots/crs_a465.yaml)");
  config->robot_file = ResolvePath(base_folder, ReadNonEmptyString(file, entry));
  RobotModel model;
  try {
    model = LoadRobotFile(config->robot_file);
  } catch (const std::exception& error) {
    file.Fail(entry, std::string("cannot be used: ") + error.what());
  }
  if (model.joint_limits.size() != 6) file.Fail(entry, "the robot has " + std::to_string(model.joint_limits.size()) +
                                                           " joints; a465-bridge moves six");
  for (int i = 0; i < 6; ++i) config->session.limits.joints[i] = model.joint_limits[static_cast<std::size_t>(i)];
}

// `limits:`, all optional: margins, the largest step of one move, the top speeds, straight-line steps.
void ReadLimits(const MapReader& file, BridgeConfig* config) {
  const MapReader::Entry* entry = file.Find("limits");
  if (entry == nullptr) return;
  const MapReader map(file.source(), "limits", entry->value, entry->line);
  map.ExpectOnly({"command_margin_deg", "reading_margin_deg", "max_joint_step_deg", "max_joint_speed_deg_s",
                  "max_straight_step_m", "max_straight_turn_deg"});
  MotionLimits& limits = config->session.limits;
  if (const MapReader::Entry* margin = map.Find("command_margin_deg")) {
    limits.command_margin_rad = DegToRad(ReadPositiveNumber(map, *margin, true));
  }
  if (const MapReader::Entry* margin = map.Find("reading_margin_deg")) {
    limits.reading_margin_rad = DegToRad(ReadPositiveNumber(map, *margin, true));
  }
  if (const MapReader::Entry* steps = map.Find("max_joint_step_deg")) {
    const std::array<double, 6> deg = ReadSix(map, *steps);
    for (int i = 0; i < 6; ++i) {
      if (!(deg[i] > 0.0)) map.Fail(*steps, "every step must be positive");
      limits.max_step_rad[i] = DegToRad(deg[i]);
    }
  }
  if (const MapReader::Entry* speeds = map.Find("max_joint_speed_deg_s")) {
    const std::array<double, 6> deg = ReadSix(map, *speeds);
    for (int i = 0; i < 6; ++i) {
      if (!(deg[i] > 0.0)) map.Fail(*speeds, "every speed must be positive");
      limits.max_speed_rad_s[i] = DegToRad(deg[i]);
    }
  }
  if (const MapReader::Entry* step = map.Find("max_straight_step_m")) {
    limits.max_straight_step_m = ReadPositiveNumber(map, *step);
  }
  if (const MapReader::Entry* turn = map.Find("max_straight_turn_deg")) {
    limits.max_straight_turn_rad = DegToRad(ReadPositiveNumber(map, *turn));
  }
  const std::string problem = limits.Check();
  if (!problem.empty()) map.Fail(entry->line, "limits", problem);
}

// `auth:` (required): the key file and the one sender whose moves are executed.
void ReadAuth(const MapReader& file, const std::string& base_folder, BridgeConfig* config) {
  const MapReader::Entry& entry = Required(
      file, "auth", "give {key_file: /etc/rmc/bridge.key, sender: rmcd}: the bridge executes only signed moves "
                    "(a465-bridge --new-key FILE makes a key)");
  const MapReader map(file.source(), "auth", entry.value, entry.line);
  map.ExpectOnly({"key_file", "sender", "max_command_age_s"});
  const MapReader::Entry& key = Required(map, "key_file", "give the key file rmcd reads too");
  config->key_file = ResolvePath(base_folder, ReadNonEmptyString(map, key));
  if (const MapReader::Entry* sender = map.Find("sender")) config->sender = ReadNonEmptyString(map, *sender);
  config->max_command_age_s = ReadPositive(map, "max_command_age_s", config->max_command_age_s);
}

BridgeConfig ReadBridge(const std::string& source, const YAML::Node& root, const std::string& base_folder) {
  const MapReader file(source, root, kBridgeFile);
  file.ExpectOnly({"schema", "serial", "controller", "robot", "limits", "auth", "lcm_url", "joint_state_period_s",
                   "heartbeat_period_s", "reconnect_period_s"});
  ReadSchema(file, kBridgeFile);
  BridgeConfig config;
  ReadSerial(file, &config);
  ReadController(file, &config);
  ReadRobot(file, base_folder, &config);
  ReadLimits(file, &config);
  ReadAuth(file, base_folder, &config);
  if (const MapReader::Entry* url = file.Find("lcm_url")) config.lcm_url = ReadNonEmptyString(file, *url);
  config.joint_state_period_s = ReadPositive(file, "joint_state_period_s", config.joint_state_period_s);
  config.heartbeat_period_s = ReadPositive(file, "heartbeat_period_s", config.heartbeat_period_s);
  config.reconnect_period_s = ReadPositive(file, "reconnect_period_s", config.reconnect_period_s);
  return config;
}

}  // namespace

BridgeConfig ParseBridgeConfig(const std::string& yaml_text, const std::string& source_name,
                               const std::string& base_folder) {
  return RethrowAs<BridgeConfigError>([&] {
    return ReadBridge(source_name, ParseSingleDocument(yaml_text, source_name, kBridgeFile), base_folder);
  });
}

BridgeConfig LoadBridgeConfig(const std::string& path) {
  const std::string text =
      text_files::ReadWholeFileOrThrow<BridgeConfigError>(path, "a465-bridge configuration", kMaxFileBytes);
  return ParseBridgeConfig(text, path, std::filesystem::path(path).parent_path().string());
}

}  // namespace rmc::lab

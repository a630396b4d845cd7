// Reading rmc-labsim's configuration (labsim_config.h) with the core's strict YAML helpers.
#include "rmc/labsim/labsim_config.h"

#include <cmath>
#include <filesystem>

#include "rmc/vision/camera_file.h"
#include "rmc/vision/vision_files.h"
#include "text_files.h"
#include "yaml_fields.h"

namespace rmc::lab {

namespace {

using namespace yaml_fields;

constexpr FileKind kLabsimFile = {"rmc-labsim/1", "an rmc-labsim configuration", "a configuration",
                                  "schema, plan, camera, ruler, sensor, ..."};
constexpr std::size_t kMaxFileBytes = 1u << 20;

// A number that must be >= 0 (or > 0 when `positive`); `fallback` when absent.
double ReadNonNegative(const MapReader& map, const std::string& key, double fallback, bool positive = false) {
  const MapReader::Entry* entry = map.Find(key);
  return entry == nullptr ? fallback : ReadPositiveNumber(map, *entry, !positive);
}

// Six joint angles in the unit of the key (`base`_rad | `base`_deg).
std::optional<JointVector> ReadJoints(const MapReader& map, const std::string& base) {
  const std::optional<UnitEntry> found = FindWithUnit(map, base, kAngle);
  if (!found) return std::nullopt;
  const MapReader::Entry& entry = *found->entry;
  if (!entry.value.IsSequence() || entry.value.size() != 6) {
    map.Fail(entry, "must be a list of 6 angles, one per joint, got " + Describe(entry.value));
  }
  JointVector q{};
  for (std::size_t i = 0; i < 6; ++i) {
    q[i] = found->unit.to_si(ReadNumber(map, entry.key + "[" + std::to_string(i) + "]", entry.value[i],
                                        LineOf(entry.value[i], entry.line)));
  }
  return q;
}

// A file the configuration names, read by its own reader; its error becomes "CONFIG:LINE: KEY: <its message>".
template <typename Load>
auto ReadNamedFile(const MapReader& file, const std::string& key, const std::string& base_folder, Load&& load) {
  const MapReader::Entry& entry = Required(file, key, "give the path of the " + key + " file");
  const std::string path = ResolvePath(base_folder, ReadNonEmptyString(file, entry));
  try {
    return load(path);
  } catch (const std::exception& error) {
    file.Fail(entry, error.what());
  }
}

void ReadTruth(const MapReader& file, const std::string& base_folder, LabsimConfig* config) {
  config->deviations = config->plan.deviations;
  config->deviation_source = config->plan.deviation_source + " (the plan's)";
  if (const MapReader::Entry* entry = file.Find("truth")) {
    const MapReader truth(file.source(), "truth", entry->value, entry->line);
    truth.ExpectOnly({"random", "table"});
    const MapReader::Entry* random = truth.Find("random");
    const MapReader::Entry* table = truth.Find("table");
    if ((random == nullptr) == (table == nullptr)) truth.Fail(entry->line, "truth", "give exactly one of random, table");
    if (random != nullptr) {
      const MapReader sizes(file.source(), "truth.random", random->value, random->line);
      sizes.ExpectOnly({"length_m", "length_mm", "angle_rad", "angle_deg", "seed"});
      RandomDeviationSizes size;
      size.length_m = RequiredQuantity(sizes, "length", kLength);
      size.angle_rad = RequiredQuantity(sizes, "angle", kAngle);
      if (!(size.length_m >= 0.0) || !(size.angle_rad >= 0.0)) sizes.Fail(random->line, "truth.random", "sizes must be 0 or more");
      const uint64_t seed = static_cast<uint64_t>(ReadWholeNumber(sizes, Required(sizes, "seed", "give a whole number"), 0, 9e15));
      config->deviations = RandomDeviations(config->plan.nominal, size, seed);
      config->deviation_source = "random (length " + text_files::FormatNumber(size.length_m) + " m, angle " +
                                 text_files::FormatNumber(size.angle_rad) + " rad, seed " + std::to_string(seed) + ")";
    } else {
      const MapReader spec(file.source(), "truth.table", table->value, table->line);
      spec.ExpectOnly({"path", "column", "scale"});
      const std::string path = ResolvePath(base_folder, ReadNonEmptyString(spec, Required(spec, "path", "a CSV table")));
      const std::string column = ReadNonEmptyString(spec, Required(spec, "column", "the table's column"));
      const double scale = ReadNonNegative(spec, "scale", 1.0, true);
      try {
        config->deviations = LoadDeviationTable(path, column, scale);
      } catch (const std::exception& error) {
        spec.Fail(*table, error.what());
      }
      config->deviation_source = "table " + path + ", column " + column + ", scale " + text_files::FormatNumber(scale);
    }
  }
  try {
    config->actual = ApplyDeviations(config->plan.nominal, config->deviations);
  } catch (const std::exception& error) {
    const MapReader::Entry* entry = file.Find("truth");
    file.Fail(entry != nullptr ? entry->line : file.line(), "truth", error.what());
  }
}

void ReadController(const MapReader& file, const std::string& base_folder, LabsimConfig* config) {
  EmulatorOptions& emulator = config->emulator;
  emulator.initial_joints_rad = config->plan.simulation.teach_posture;
  emulator.ready_joints_rad = config->plan.simulation.teach_posture;
  const MapReader::Entry* entry = file.Find("controller");
  if (entry == nullptr) return;
  const MapReader map(file.source(), "controller", entry->value, entry->line);
  map.ExpectOnly({"link", "app", "time_scale", "speed_percent", "max_linear_speed_m_s", "initial_joints_rad",
                  "initial_joints_deg", "ready_joints_rad", "ready_joints_deg"});
  if (const MapReader::Entry* link = map.Find("link")) emulator.link_path = ResolvePath(base_folder, ReadNonEmptyString(map, *link));
  if (const MapReader::Entry* app = map.Find("app")) emulator.app = ReadNonEmptyString(map, *app);
  emulator.time_scale = ReadNonNegative(map, "time_scale", emulator.time_scale, true);
  if (const MapReader::Entry* speed = map.Find("speed_percent")) {
    emulator.speed_percent = static_cast<int>(ReadWholeNumber(map, *speed, 1, 100));
  }
  emulator.max_linear_speed_m_s = ReadNonNegative(map, "max_linear_speed_m_s", emulator.max_linear_speed_m_s, true);
  if (std::optional<JointVector> q = ReadJoints(map, "initial_joints")) emulator.initial_joints_rad = *q;
  if (std::optional<JointVector> q = ReadJoints(map, "ready_joints")) emulator.ready_joints_rad = *q;
  const std::string problem = emulator.Check();
  if (!problem.empty()) map.Fail(entry->line, "controller", problem);
}

void ReadOperator(const MapReader& file, LabsimConfig* config) {
  const MapReader::Entry* entry = file.Find("operator");
  if (entry == nullptr) return;
  const MapReader map(file.source(), "operator", entry->value, entry->line);
  map.ExpectOnly({"mode", "teaching_error_rad", "teaching_error_deg", "wait_for_joint_state", "confirm_retry_s"});
  if (const MapReader::Entry* mode = map.Find("mode")) {
    const std::string text = ReadString(map, *mode);
    if (text != "auto" && text != "manual") map.Fail(*mode, "must be auto or manual, got " + Describe(mode->value));
    config->op.mode = text == "auto" ? OperatorMode::kAuto : OperatorMode::kManual;
  }
  config->op.teaching_error_rad = OptionalQuantity(map, "teaching_error", kAngle, 0.0);
  if (!(config->op.teaching_error_rad >= 0.0)) map.Fail(entry->line, "operator.teaching_error", "must be 0 or more");
  if (const MapReader::Entry* wait = map.Find("wait_for_joint_state")) config->op.wait_for_joint_state = ReadBool(map, *wait);
  config->op.confirm_retry_s = ReadNonNegative(map, "confirm_retry_s", config->op.confirm_retry_s, true);
}

void ReadImage(const MapReader& file, LabsimConfig* config) {
  vision::RenderOptions& render = config->render;
  render.blur_sigma_px = 0.7;  // a well-focused 1X lens: a little softer than the pixel (docs/labsim.md)
  // The defocus on the pixel grid: three times faster than on 4 x 4 sub-pixels, and its phase-dependent edge shift
  // (under 0.01 px = 0.1 um) is nothing against the lab's 10 um of noise (docs/vision.md, "Defocus").
  render.blur_subpixels = 1;
  const MapReader::Entry* entry = file.Find("image");
  if (entry == nullptr) return;
  const MapReader map(file.source(), "image", entry->value, entry->line);
  map.ExpectOnly({"encoding", "blur_sigma_px", "blur_subpixels", "shot_noise", "read_noise_grey", "vignetting_power",
                  "white_grey"});
  if (const MapReader::Entry* encoding = map.Find("encoding")) {
    const std::string text = ReadString(map, *encoding);
    if (text != "png" && text != "mono8") map.Fail(*encoding, "must be png or mono8, got " + Describe(encoding->value));
    config->png = text == "png";
  }
  render.blur_sigma_px = ReadNonNegative(map, "blur_sigma_px", render.blur_sigma_px);
  if (const MapReader::Entry* subpixels = map.Find("blur_subpixels")) {
    const double n = ReadNumber(map, subpixels->key, subpixels->value, subpixels->line);
    if (!(n >= 1 && n <= 8 && n == std::floor(n))) map.Fail(*subpixels, "must be a whole number from 1 to 8, got " + Describe(subpixels->value));
    render.blur_subpixels = static_cast<int>(n);
  }
  if (const MapReader::Entry* shot = map.Find("shot_noise")) render.shot_noise = ReadBool(map, *shot);
  if (map.Find("read_noise_grey") != nullptr) render.read_noise_grey = ReadNonNegative(map, "read_noise_grey", 0.0);
  render.vignetting_power = ReadNonNegative(map, "vignetting_power", render.vignetting_power);
  render.white_grey = ReadNonNegative(map, "white_grey", render.white_grey, true);
}

FaultRule ReadRule(const MapReader& map, const MapReader::Entry& entry, const std::vector<std::string>& extra) {
  const MapReader rule_map(map.source(), map.PathOf(entry.key), entry.value, entry.line);
  std::vector<std::string> known = {"count", "probability", "after"};
  known.insert(known.end(), extra.begin(), extra.end());
  rule_map.ExpectOnly(known);
  FaultRule rule;
  rule.count = static_cast<int>(ReadWholeNumber(rule_map, Required(rule_map, "count", "how many events it hits"), 0, 1e9));
  if (const MapReader::Entry* after = rule_map.Find("after")) rule.after = static_cast<int>(ReadWholeNumber(rule_map, *after, 0, 1e9));
  rule.probability = ReadNonNegative(rule_map, "probability", 1.0);
  const std::string problem = rule.Check();
  if (!problem.empty()) map.Fail(entry, problem);
  return rule;
}

ControllerFault ReadControllerFault(const MapReader& list, const YAML::Node& node, int index, int line) {
  const std::string path = list.PathOf("controller[" + std::to_string(index) + "]");
  const MapReader map(list.source(), path, node, line);
  map.ExpectOnly({"kind", "at_s", "count", "verb", "delay_s", "code", "bytes", "printable", "down_s", "power"});
  ControllerFault fault;
  const MapReader::Entry& kind = Required(map, "kind", "drop_replies, delay_replies, lose_commands, fail_commands, "
                                                       "noise, disconnect or arm_power");
  const std::string name = ReadString(map, kind);
  using Kind = ControllerFault::Kind;
  const std::vector<std::pair<std::string, Kind>> kinds = {
      {"drop_replies", Kind::kDropReplies}, {"delay_replies", Kind::kDelayReplies},
      {"lose_commands", Kind::kLoseCommands}, {"fail_commands", Kind::kFailCommands},
      {"noise", Kind::kNoise}, {"disconnect", Kind::kDisconnect}, {"arm_power", Kind::kArmPower}};
  bool known = false;
  for (const auto& [text, value] : kinds) {
    if (text == name) {
      fault.kind = value;
      known = true;
    }
  }
  if (!known) map.Fail(kind, "unknown fault kind " + Describe(kind.value));
  fault.at_s = ReadNonNegative(map, "at_s", 0.0);
  if (const MapReader::Entry* count = map.Find("count")) fault.count = static_cast<int>(ReadWholeNumber(map, *count, 1, 1e9));
  if (const MapReader::Entry* verb = map.Find("verb")) fault.verb = ReadString(map, *verb);
  fault.delay_s = ReadNonNegative(map, "delay_s", 0.5);
  if (const MapReader::Entry* code = map.Find("code")) fault.code = ReadNonEmptyString(map, *code);
  if (fault.kind == Kind::kFailCommands && fault.code.empty()) fault.code = "Location out of reach";
  if (const MapReader::Entry* bytes = map.Find("bytes")) fault.bytes = static_cast<int>(ReadWholeNumber(map, *bytes, 1, 65536));
  if (fault.kind == Kind::kNoise && fault.bytes == 0) fault.bytes = 16;
  if (const MapReader::Entry* printable = map.Find("printable")) fault.printable = ReadBool(map, *printable);
  fault.down_s = ReadNonNegative(map, "down_s", 1.0);
  if (const MapReader::Entry* power = map.Find("power")) {
    const std::string text = ReadString(map, *power);
    if (text != "on" && text != "off") map.Fail(*power, "must be on or off, got " + Describe(power->value));
    fault.power_on = text == "on";
  }
  return fault;
}

void ReadFaults(const MapReader& file, LabsimConfig* config) {
  const MapReader::Entry* entry = file.Find("faults");
  if (entry == nullptr) return;
  const MapReader map(file.source(), "faults", entry->value, entry->line);
  map.ExpectOnly({"drop_frames", "corrupt_frames", "drop_readings", "stall_camera", "controller"});
  CameraFaults& camera = config->camera_faults;
  if (const MapReader::Entry* rule = map.Find("drop_frames")) camera.drop_frames = ReadRule(map, *rule, {});
  if (const MapReader::Entry* rule = map.Find("corrupt_frames")) camera.corrupt_frames = ReadRule(map, *rule, {});
  if (const MapReader::Entry* rule = map.Find("drop_readings")) camera.drop_readings = ReadRule(map, *rule, {});
  if (const MapReader::Entry* rule = map.Find("stall_camera")) {
    camera.stall = ReadRule(map, *rule, {"duration_s"});
    const MapReader stall(map.source(), "faults.stall_camera", rule->value, rule->line);
    camera.stall_s = ReadNonNegative(stall, "duration_s", camera.stall_s, true);
  }
  if (const MapReader::Entry* list = map.Find("controller")) {
    if (!list->value.IsSequence()) map.Fail(*list, "must be a list of faults, got " + Describe(list->value));
    for (std::size_t i = 0; i < list->value.size(); ++i) {
      config->controller_faults.push_back(
          ReadControllerFault(map, list->value[i], static_cast<int>(i), LineOf(list->value[i], list->line)));
    }
  }
}

LabsimConfig ReadLabsim(const std::string& source, const YAML::Node& root, const std::string& base_folder) {
  const MapReader file(source, root, kLabsimFile);
  file.ExpectOnly({"schema", "plan", "truth", "camera", "camera_name", "ruler", "sensor", "joint_repeatability_rad",
                   "joint_repeatability_deg", "seed", "controller", "lcm_url", "heartbeat_period_s", "truth_file",
                   "nominal_robot_file", "operator", "image", "faults"});
  ReadSchema(file, kLabsimFile);
  LabsimConfig config;
  config.source = source;
  config.plan = ReadNamedFile(file, "plan", base_folder, [&](const std::string& path) {
    config.plan_path = path;
    return LoadCampaignPlan(path);
  });
  ReadTruth(file, base_folder, &config);
  config.camera = ReadNamedFile(file, "camera", base_folder, vision::LoadCameraFile);
  config.ruler = ReadNamedFile(file, "ruler", base_folder, vision::LoadRulerFile);
  config.sensor = ReadNamedFile(file, "sensor", base_folder, vision::LoadSensorFile);
  if (const MapReader::Entry* name = file.Find("camera_name")) config.camera_name = ReadNonEmptyString(file, *name);
  config.joint_repeatability_rad =
      OptionalQuantity(file, "joint_repeatability", kAngle, config.plan.simulation.noise.joint_repeatability_rad);
  if (!(config.joint_repeatability_rad >= 0.0)) file.Fail(file.line(), "joint_repeatability", "must be 0 or more");
  if (const MapReader::Entry* seed = file.Find("seed")) config.seed = static_cast<uint64_t>(ReadWholeNumber(file, *seed, 0, 9e15));
  ReadController(file, base_folder, &config);
  if (const MapReader::Entry* url = file.Find("lcm_url")) {
    config.lcm_url = ReadNonEmptyString(file, *url);
    const std::string problem = LcmUrlProblem(config.lcm_url);
    if (!problem.empty()) file.Fail(*url, problem);
  }
  config.heartbeat_period_s = ReadNonNegative(file, "heartbeat_period_s", config.heartbeat_period_s, true);
  if (const MapReader::Entry* truth = file.Find("truth_file")) config.truth_path = ResolvePath(base_folder, ReadNonEmptyString(file, *truth));
  if (const MapReader::Entry* robot = file.Find("nominal_robot_file")) {
    config.nominal_robot_path = ResolvePath(base_folder, ReadNonEmptyString(file, *robot));
  }
  ReadOperator(file, &config);
  ReadImage(file, &config);
  ReadFaults(file, &config);
  return config;
}

}  // namespace

std::string LcmUrlProblem(const std::string& url) {
  for (const char* provider : {"udpm://", "mpudpm://", "memq://", "file://", "tcpq://"}) {
    if (url.rfind(provider, 0) == 0) return "";
  }
  return "'" + url + "' names no LCM provider (udpm://, memq://, file://, tcpq://)";
}

LabsimConfig ParseLabsimConfig(const std::string& yaml_text, const std::string& source_name,
                               const std::string& base_folder) {
  return RethrowAs<LabsimConfigError>([&] {
    return ReadLabsim(source_name, ParseSingleDocument(yaml_text, source_name, kLabsimFile), base_folder);
  });
}

LabsimConfig LoadLabsimConfig(const std::string& path) {
  const std::string text =
      text_files::ReadWholeFileOrThrow<LabsimConfigError>(path, "rmc-labsim configuration", kMaxFileBytes);
  return ParseLabsimConfig(text, path, std::filesystem::path(path).parent_path().string());
}

}  // namespace rmc::lab

#include "rmc/core/campaign_plan.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "rmc/core/input_bounds.h"
#include "rmc/core/parameters.h"
#include "rmc/core/robot_file.h"
#include "text_files.h"
#include "yaml_fields.h"

namespace rmc {

namespace {

// Values are read as robot files read them (core/src/yaml_fields.h): the same strictness, the same spellings of
// units, the same "FILE:LINE: KEY: problem" messages.
using namespace yaml_fields;
using text_files::FormatNumber;

constexpr FileKind kPlanFile = {"rmc-plan/1", "a campaign plan", "a plan", "schema, robot, ..."};
constexpr std::size_t kMaxFileBytes = 16u << 20;
// More images than any real campaign takes; it stops a typo (80000 for 80) from simulating for hours.
constexpr long long kMaxSteps = 100000;
constexpr std::size_t kMaxPlacements = 1000;
constexpr std::size_t kMaxPivotTurns = 1000;

// ---------------------------------------------------------------------------------------------------------------
// Values only plans have.

// A whole decimal number (no fraction, no exponent) within [lowest, highest].
template <typename Integer>
Integer ReadInteger(const MapReader& map, const MapReader::Entry& entry, Integer lowest, Integer highest) {
  const int value_line = LineOf(entry.value, entry.line);
  const std::string path = map.PathOf(entry.key);
  if (!entry.value.IsScalar()) map.Fail(value_line, path, "must be a whole number, got " + Describe(entry.value));
  const std::string& text = entry.value.Scalar();
  const char* first = text.data();
  const char* last = first + text.size();
  if (last - first > 1 && first[0] == '+' && first[1] != '-' && first[1] != '+') ++first;
  Integer number = 0;
  const std::from_chars_result result = std::from_chars(first, last, number);
  if (result.ec == std::errc::result_out_of_range && result.ptr == last) {
    map.Fail(value_line, path, "is out of range, got " + Describe(entry.value));
  }
  if (result.ec != std::errc() || result.ptr != last) {
    map.Fail(value_line, path, "must be a whole number, got " + Describe(entry.value));
  }
  if (number < lowest || number > highest) {
    map.Fail(value_line, path,
             "must lie in " + std::to_string(lowest) + " .. " + std::to_string(highest) + ", got " +
                 Describe(entry.value));
  }
  return number;
}

// A value that must be >= 0 (or > 0 when `positive`); `fallback` when absent (nullopt: required).
double CheckedQuantity(const MapReader& map, const std::string& base, const Quantity& quantity,
                       std::optional<double> fallback, bool positive) {
  const std::optional<UnitEntry> found = FindWithUnit(map, base, quantity);
  if (!found && fallback) return *fallback;
  const UnitEntry entry = found ? *found : RequiredEntry(map, base, quantity);  // missing and required: throws
  const double value = ReadUnitValue(map, entry);
  if (positive ? !(value > 0.0) : value < 0.0) {
    map.Fail(*entry.entry, std::string(positive ? "must be positive" : "must not be negative") + ", got " +
                               Describe(entry.entry->value));
  }
  return value;
}

// A list of exactly `count` numbers in the entry's unit.
std::vector<double> ReadNumberList(const MapReader& map, const UnitEntry& found, std::size_t count) {
  const MapReader::Entry& entry = *found.entry;
  if (!entry.value.IsSequence() || entry.value.size() != count) {
    const std::string got =
        entry.value.IsSequence() ? "a list of " + std::to_string(entry.value.size()) : Describe(entry.value);
    map.Fail(entry, "must be a list of " + std::to_string(count) + " numbers, got " + got);
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < count; ++i) {
    const double value = ReadNumber(map, entry.key + "[" + std::to_string(i + 1) + "]", entry.value[i], entry.line);
    out.push_back(found.unit.to_si(value));
  }
  return out;
}

// ---------------------------------------------------------------------------------------------------------------
// The parts of a plan.

void ReadRobot(const MapReader& file, const std::string& base_folder, CampaignPlan* plan) {
  const MapReader::Entry& entry = Required(file, "robot", "give the robot file, relative to the plan's folder");
  const std::string path = ReadNonEmptyString(file, entry);
  plan->robot_path = ResolvePath(base_folder, path);
  try {
    plan->nominal = LoadRobotFile(plan->robot_path);
  } catch (const RobotFileError& error) {
    file.Fail(entry, std::string("the robot file cannot be used: ") + error.what());
  }
  if (plan->nominal.num_joints() != 6) {
    file.Fail(entry, "robot '" + plan->nominal.name + "' has " + std::to_string(plan->nominal.num_joints()) +
                         " joints; ruler campaigns are for six-axis arms");
  }
}

void ReadTool(const MapReader& file, CampaignPlan* plan) {
  const MapReader::Entry* entry = file.Find("tool");
  if (entry == nullptr) return;
  const MapReader map(file.source(), "tool", entry->value, entry->line);
  std::vector<std::string> keys;
  for (const char* length : {"x", "y", "z"}) AddSpellings(length, kLength, &keys);
  for (const char* angle : {"roll", "pitch", "yaw"}) AddSpellings(angle, kAngle, &keys);
  keys.push_back("identify");
  map.ExpectOnly(keys);
  RigidTransformParameters& tool = plan->nominal.tool;
  tool.x = OptionalQuantity(map, "x", kLength, 0.0);
  tool.y = OptionalQuantity(map, "y", kLength, 0.0);
  tool.z = OptionalQuantity(map, "z", kLength, 0.0);
  tool.roll = OptionalQuantity(map, "roll", kAngle, 0.0);
  tool.pitch = OptionalQuantity(map, "pitch", kAngle, 0.0);
  tool.yaw = OptionalQuantity(map, "yaw", kAngle, 0.0);
  const MapReader::Entry* identify = map.Find("identify");
  plan->nominal.tool_is_parameter = identify != nullptr && ReadBool(map, *identify);
}

// The geometry name of a table's parameter: as it is ("theta[2]", "tool.x"), or the paper's spelling "theta2",
// "alpha6", "d1" with the joint number put in brackets. Empty when the model has no such value.
std::string GeometryName(const RobotModel& model, const std::string& name) {
  const std::vector<ParameterInfo> info = DescribeGeometry(model);
  auto has = [&](const std::string& candidate) {
    return std::any_of(info.begin(), info.end(), [&](const ParameterInfo& p) { return p.name == candidate; });
  };
  if (has(name)) return name;
  const std::size_t digits = name.find_first_of("0123456789");
  if (digits != std::string::npos && digits > 0 &&
      name.find_first_not_of("0123456789", digits) == std::string::npos) {
    const std::string bracketed = name.substr(0, digits) + "[" + name.substr(digits) + "]";
    if (has(bracketed)) return bracketed;
  }
  return "";
}

void ReadTableDeviations(const MapReader& map, const std::string& base_folder, CampaignPlan* plan) {
  const MapReader::Entry& table = Required(map, "table", "give the CSV table of deviations");
  const MapReader::Entry& column = Required(map, "column", "give the table's column to read");
  const MapReader::Entry& scale_entry = Required(map, "scale", "give the factor to SI (1e-6 for micro-units)");
  const std::string path = ResolvePath(base_folder, ReadNonEmptyString(map, table));
  const std::string column_name = ReadNonEmptyString(map, column);
  const double scale = ReadNumber(map, scale_entry.key, scale_entry.value, scale_entry.line);
  if (!(scale > 0.0)) map.Fail(scale_entry, "must be positive, got " + Describe(scale_entry.value));
  std::vector<Deviation> rows;
  try {
    rows = LoadDeviationTable(path, column_name, scale);
  } catch (const std::runtime_error& error) {
    map.Fail(table, std::string("the deviation table cannot be used: ") + error.what());
  }
  if (rows.empty()) map.Fail(table, "the deviation table " + path + " has no rows");
  for (Deviation& row : rows) {
    const std::string name = GeometryName(plan->nominal, row.parameter);
    if (name.empty()) {
      map.Fail(table, "the deviation table " + path + " names '" + row.parameter + "', which robot '" +
                          plan->nominal.name + "' does not have (names: docs/kinematics.md)");
    }
    for (const Deviation& earlier : plan->deviations) {
      if (earlier.parameter == name) {
        map.Fail(table, "the deviation table " + path + " gives '" + name + "' twice");
      }
    }
    plan->deviations.push_back({name, row.value});
  }
  plan->deviation_source = "table " + path + ", column " + column_name + ", scale " + FormatNumber(scale);
  plan->deviation_table_path = path;
}

void ReadRandomDeviations(const MapReader& deviations, const MapReader::Entry& entry, CampaignPlan* plan) {
  const MapReader map(deviations.source(), deviations.PathOf("random"), entry.value, entry.line);
  std::vector<std::string> keys;
  AddSpellings("length", kLength, &keys);
  AddSpellings("angle", kAngle, &keys);
  keys.push_back("seed");
  map.ExpectOnly(keys);
  RandomDeviationSizes sizes;
  sizes.length_m = CheckedQuantity(map, "length", kLength, std::nullopt, false);
  sizes.angle_rad = CheckedQuantity(map, "angle", kAngle, std::nullopt, false);
  const std::uint64_t seed = ReadInteger<std::uint64_t>(map, Required(map, "seed", "give a whole number"), 0,
                                                        std::numeric_limits<std::uint64_t>::max());
  plan->deviations = RandomDeviations(plan->nominal, sizes, seed);
  plan->deviation_source = "random (length " + FormatNumber(sizes.length_m) + " m, angle " +
                           FormatNumber(sizes.angle_rad) + " rad, seed " + std::to_string(seed) + ")";
}

void ReadDeviations(const MapReader& file, const std::string& base_folder, CampaignPlan* plan) {
  const MapReader::Entry& entry = Required(file, "deviations", "give {table: PATH, column: NAME, scale: S} or "
                                                               "{random: {length_m: L, angle_rad: A, seed: N}}");
  const MapReader map(file.source(), "deviations", entry.value, entry.line);
  map.ExpectOnly({"table", "column", "scale", "random"});
  const MapReader::Entry* random = map.Find("random");
  if (random != nullptr) {
    for (const char* key : {"table", "column", "scale"}) {
      if (const MapReader::Entry* other = map.Find(key)) {
        map.Fail(other->line, map.PathOf(key), "give either random or table/column/scale, not both");
      }
    }
    ReadRandomDeviations(map, *random, plan);
  } else {
    ReadTableDeviations(map, base_folder, plan);
  }
}

void ReadNoise(const MapReader& file, CampaignPlan* plan) {
  const MapReader::Entry& entry =
      Required(file, "noise", "give offset_xy_m, offset_z_m, joint_repeatability_rad (standard deviations)");
  const MapReader map(file.source(), "noise", entry.value, entry.line);
  std::vector<std::string> keys;
  AddSpellings("offset_xy", kLength, &keys);
  AddSpellings("offset_z", kLength, &keys);
  AddSpellings("joint_repeatability", kAngle, &keys);
  map.ExpectOnly(keys);
  NoiseModel& noise = plan->simulation.noise;
  noise.offset_xy_m = CheckedQuantity(map, "offset_xy", kLength, 0.0, false);
  noise.offset_z_m = CheckedQuantity(map, "offset_z", kLength, 0.0, false);
  noise.joint_repeatability_rad = CheckedQuantity(map, "joint_repeatability", kAngle, 0.0, false);
}

void ReadSimulation(const MapReader& file, CampaignPlan* plan) {
  SimulationOptions& options = plan->simulation;
  const MapReader::Entry* entry = file.Find("simulation");
  if (entry == nullptr) return;
  const MapReader map(file.source(), "simulation", entry->value, entry->line);
  std::vector<std::string> keys = {"seed"};
  AddSpellings("placement_position_error", kLength, &keys);
  AddSpellings("placement_angle_error", kAngle, &keys);
  AddSpellings("teach_posture", kAngle, &keys);
  map.ExpectOnly(keys);
  if (const MapReader::Entry* seed = map.Find("seed")) {
    options.seed = ReadInteger<std::uint64_t>(map, *seed, 0, std::numeric_limits<std::uint64_t>::max());
  }
  options.placement_position_error_m =
      CheckedQuantity(map, "placement_position_error", kLength, options.placement_position_error_m, false);
  options.placement_angle_error_rad =
      CheckedQuantity(map, "placement_angle_error", kAngle, options.placement_angle_error_rad, false);
  if (const std::optional<UnitEntry> posture = FindWithUnit(map, "teach_posture", kAngle)) {
    const std::vector<double> q = ReadNumberList(map, *posture, 6);
    // The posture the robot is taught near is one of its poses: within its joint limits (and their margin).
    for (std::size_t j = 0; j < q.size(); ++j) {
      const std::string problem = JointAngleProblem(plan->nominal, static_cast<int>(j), q[j]);
      if (!problem.empty()) {
        map.Fail(posture->entry->line, map.PathOf(posture->entry->key) + "[" + std::to_string(j + 1) + "]", problem);
      }
    }
    std::copy(q.begin(), q.end(), options.teach_posture.begin());
  }
}

// What a campaign file accepts as a name (docs/formats.md), checked here so that the plan's line is named.
std::string NameProblem(const std::string& name) {
  if (name.empty()) return "must not be empty";
  if (name.find(',') != std::string::npos) return "must not contain a comma (campaign files are CSV)";
  if (std::any_of(name.begin(), name.end(), [](unsigned char c) { return std::iscntrl(c) != 0; }))
    return "must not contain a control character";
  if (name.front() == ' ' || name.back() == ' ') return "must not start or end with a space";
  return "";
}

std::vector<std::string> PlacementKeys() {
  std::vector<std::string> keys = {"name"};
  for (const char* length : {"x", "y", "z"}) AddSpellings(length, kLength, &keys);
  for (const char* angle : {"roll", "pitch", "yaw"}) AddSpellings(angle, kAngle, &keys);
  // The graduation pitch, a length: pitch_m / pitch_mm (pitch_deg / pitch_rad is the ruler's rotation).
  AddSpellings("pitch", kLength, &keys);
  keys.push_back("steps");
  AddSpellings("step", kLength, &keys);
  AddSpellings("standoff", kLength, &keys);
  AddSpellings("camera_roll", kAngle, &keys);
  AddSpellings("camera_tilt_x", kAngle, &keys);
  AddSpellings("camera_tilt_y", kAngle, &keys);
  keys.push_back("pivot_step");
  AddSpellings("pivot_turns", kAngle, &keys);
  return keys;
}

RulerPlacement ReadPlacement(const MapReader& map, const std::vector<RulerPlacement>& earlier) {
  map.ExpectOnly(PlacementKeys());
  RulerPlacement p;
  const MapReader::Entry& name = Required(map, "name", "give a label such as hole-1");
  p.name = ReadString(map, name);
  const std::string problem = NameProblem(p.name);
  if (!problem.empty()) map.Fail(name, problem);
  for (const RulerPlacement& other : earlier) {
    if (other.name == p.name) map.Fail(name, "'" + p.name + "' names an earlier placement too");
  }
  p.nominal_pose.x = RequiredQuantity(map, "x", kLength);
  p.nominal_pose.y = RequiredQuantity(map, "y", kLength);
  p.nominal_pose.z = RequiredQuantity(map, "z", kLength);
  p.nominal_pose.roll = OptionalQuantity(map, "roll", kAngle, 0.0);
  p.nominal_pose.pitch = OptionalQuantity(map, "pitch", kAngle, 0.0);
  p.nominal_pose.yaw = RequiredQuantity(map, "yaw", kAngle, " (the heading of the ruler's length)");
  p.pitch_m = CheckedQuantity(map, "pitch", kLength, std::nullopt, true);
  p.steps = ReadInteger<int>(map, Required(map, "steps", "give the number of steps after the reference image"), 0,
                             static_cast<int>(kMaxSteps));
  if (const std::optional<UnitEntry> step = FindWithUnit(map, "step", kLength)) {
    const std::vector<double> s = ReadNumberList(map, *step, 3);
    std::copy(s.begin(), s.end(), p.step_m.begin());
    if (p.steps > 0 && s[0] == 0.0 && s[1] == 0.0 && s[2] == 0.0) map.Fail(*step->entry, "must not be zero");
  } else {
    p.step_m = {p.pitch_m, 0.0, 0.0};
  }
  p.standoff_m = CheckedQuantity(map, "standoff", kLength, std::nullopt, true);
  p.camera_roll_rad = OptionalQuantity(map, "camera_roll", kAngle, 0.0);
  p.camera_tilt_x_rad = OptionalQuantity(map, "camera_tilt_x", kAngle, 0.0);
  p.camera_tilt_y_rad = OptionalQuantity(map, "camera_tilt_y", kAngle, 0.0);
  if (const MapReader::Entry* pivot = map.Find("pivot_step")) {
    p.pivot_step = ReadInteger<int>(map, *pivot, 0, p.steps);
  }
  if (const std::optional<UnitEntry> turns = FindWithUnit(map, "pivot_turns", kAngle)) {
    const MapReader::Entry& entry = *turns->entry;
    if (!entry.value.IsSequence()) {
      map.Fail(entry, "must be a list of [roll, tilt_x, tilt_y] turns, got " + Describe(entry.value));
    }
    if (entry.value.size() > kMaxPivotTurns) {
      map.Fail(entry, "has " + std::to_string(entry.value.size()) + " turns; at most " +
                          std::to_string(kMaxPivotTurns));
    }
    for (std::size_t k = 0; k < entry.value.size(); ++k) {
      const YAML::Node turn = entry.value[k];
      const std::string key = entry.key + "[" + std::to_string(k + 1) + "]";
      const int line = LineOf(turn, entry.line);
      if (!turn.IsSequence() || turn.size() != 3) {
        const std::string got = turn.IsSequence() ? "a list of " + std::to_string(turn.size()) : Describe(turn);
        map.Fail(line, map.PathOf(key), "must be [roll, tilt_x, tilt_y], got " + got);
      }
      std::array<double, 3> values{};
      for (std::size_t c = 0; c < 3; ++c) {
        values[c] = turns->unit.to_si(ReadNumber(map, key + "[" + std::to_string(c + 1) + "]", turn[c], line));
      }
      p.pivot_turns_rad.push_back(values);
    }
  }
  return p;
}

void ReadPlacements(const MapReader& file, CampaignPlan* plan) {
  const MapReader::Entry& entry = Required(file, "placements", "give one entry per placement of the ruler");
  if (!entry.value.IsSequence()) file.Fail(entry, "must be a list of placements, got " + Describe(entry.value));
  const std::size_t count = entry.value.size();
  if (count < 1 || count > kMaxPlacements) {
    file.Fail(entry.line, "placements",
              "has " + std::to_string(count) + " entries; give 1 to " + std::to_string(kMaxPlacements));
  }
  for (std::size_t i = 0; i < count; ++i) {
    const YAML::Node node = entry.value[i];
    const MapReader map(file.source(), "placements[" + std::to_string(i + 1) + "]", node,
                        LineOf(node, entry.line));
    plan->placements.push_back(ReadPlacement(map, plan->placements));
  }
}

CampaignPlan ReadPlan(const std::string& source, const std::string& base_folder, const YAML::Node& root) {
  const MapReader file(source, root, kPlanFile);
  ReadSchema(file, kPlanFile);
  file.ExpectOnly({"schema", "description", "robot", "tool", "deviations", "noise", "simulation", "placements"});
  CampaignPlan plan;
  if (const MapReader::Entry* description = file.Find("description")) {
    plan.description = ReadString(file, *description);
  }
  ReadRobot(file, base_folder, &plan);
  ReadTool(file, &plan);
  const std::string problem = ValidateRobotModel(plan.nominal);
  if (!problem.empty()) file.Fail(file.line(), "(robot)", problem);
  ReadDeviations(file, base_folder, &plan);
  ReadNoise(file, &plan);
  ReadSimulation(file, &plan);
  ReadPlacements(file, &plan);
  plan.actual = ApplyDeviations(plan.nominal, plan.deviations);
  const std::string actual_problem = ValidateRobotModel(plan.actual);
  if (!actual_problem.empty()) {
    const MapReader::Entry* deviations = file.Find("deviations");
    file.Fail(deviations->line, "deviations", "the deviated robot is not usable: " + actual_problem);
  }
  return plan;
}

}  // namespace

CampaignPlan ParseCampaignPlan(const std::string& yaml_text, const std::string& source_name,
                               const std::string& base_folder) {
  return RethrowAs<CampaignPlanError>(
      [&] { return ReadPlan(source_name, base_folder, ParseSingleDocument(yaml_text, source_name, kPlanFile)); });
}

CampaignPlan LoadCampaignPlan(const std::string& path) {
  std::string text;
  try {
    text = text_files::ReadWholeFile(path, "campaign plan", kMaxFileBytes);
  } catch (const text_files::FileReadError& error) {
    // Only the problem: a plan's message has never named the system's reason ("cannot be opened", where a robot
    // file says "cannot be opened: No such file or directory").
    throw CampaignPlanError(path + ":1: (file): " + error.problem());
  }
  return ParseCampaignPlan(text, path, std::filesystem::path(path).parent_path().string());
}

}  // namespace rmc

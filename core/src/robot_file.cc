#include "rmc/core/robot_file.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "rmc/core/input_bounds.h"
#include "text_files.h"
#include "yaml_fields.h"

namespace rmc {

namespace {

// The strict YAML reading that robot files share with campaign plans, and the file handling they share with
// campaign files.
using namespace yaml_fields;
using text_files::FormatNumber;

constexpr FileKind kRobotFile = {"rmc-robot/1", "a robot file", "a robot file", "schema, name, ..."};
// Far more than any robot file; it stops a mistaken path such as /dev/zero from reading forever.
constexpr std::size_t kMaxFileBytes = 16u << 20;

// ---------------------------------------------------------------------------------------------------------------
// Physical bounds (input_bounds.h): a length or angle no robot has is refused at its line, so that forward
// kinematics and the solvers never see it (a d of 1e300 m gives a flange at inf, and a Jacobian of nan).

std::string LengthBoundText(double bound_m) { return "+-" + FormatNumber(bound_m) + " m"; }
std::string AngleBoundText() {
  return "+-" + FormatNumber(RadToDeg(kMaxRobotAngleRad)) + " deg (" + FormatNumber(kMaxRobotAngleRad / (2 * kPi)) +
         " turns)";
}

// `value` (SI) of the entry of `base`, or a FieldError at its line when it is beyond +-bound. `bound_text` says the
// bound in words for the message.
double Bounded(const MapReader& map, const std::string& base, const Quantity& quantity, double value, double bound,
               const std::string& bound_text) {
  if (std::abs(value) <= bound) return value;
  const std::optional<UnitEntry> found = FindWithUnit(map, base, quantity);
  // A missing key reads as 0, within every bound: `found` is there.
  map.Fail(*found->entry, "is " + Describe(found->entry->value) + ", beyond the physical bound of " + bound_text +
                              " (docs/formats.md, \"Physical bounds\")");
}

double BoundedLength(const MapReader& map, const std::string& base, double value, double bound_m = kMaxRobotLengthM) {
  return Bounded(map, base, kLength, value, bound_m, LengthBoundText(bound_m));
}

double BoundedAngle(const MapReader& map, const std::string& base, double value) {
  return Bounded(map, base, kAngle, value, kMaxRobotAngleRad, AngleBoundText());
}

// ---------------------------------------------------------------------------------------------------------------
// The parts of a robot file.

std::vector<std::string> LinkKeys() {
  std::vector<std::string> keys;
  AddSpellings("theta_offset", kAngle, &keys);
  AddSpellings("d", kLength, &keys);
  AddSpellings("a", kLength, &keys);
  AddSpellings("alpha", kAngle, &keys);
  AddSpellings("beta", kAngle, &keys);
  keys.push_back("parameterisation");
  AddSpellings("limits", kAngle, &keys);
  return keys;
}

// True for a Hayati row (beta identified instead of d), false for a DH row, the default.
bool ReadHayati(const MapReader& row) {
  const MapReader::Entry* entry = row.Find("parameterisation");
  if (entry == nullptr) return false;
  const std::string value = ReadString(row, *entry);
  if (value == "dh") return false;
  if (value == "hayati") return true;
  row.Fail(*entry, "is " + Describe(entry->value) + "; expected dh or hayati");
}

JointLimit ReadLimits(const MapReader& row) {
  const std::optional<UnitEntry> found = FindWithUnit(row, "limits", kAngle);
  if (!found) row.Fail(row.line(), row.PathOf("limits_deg"), "missing; give limits_deg or limits_rad: [lower, upper]");
  const MapReader::Entry& entry = *found->entry;
  if (!entry.value.IsSequence() || entry.value.size() != 2) {
    const std::string got =
        entry.value.IsSequence() ? "a list of " + std::to_string(entry.value.size()) : Describe(entry.value);
    row.Fail(entry, "must be [lower, upper], got " + got);
  }
  JointLimit limit;
  limit.lower = found->unit.to_si(ReadNumber(row, entry.key, entry.value[0], entry.line));
  limit.upper = found->unit.to_si(ReadNumber(row, entry.key, entry.value[1], entry.line));
  for (const double value : {limit.lower, limit.upper}) {
    if (!(std::abs(value) <= kMaxRobotAngleRad)) {
      row.Fail(entry, "must lie within the physical bound of " + AngleBoundText() + ", got " + Describe(entry.value) +
                          " (docs/formats.md, \"Physical bounds\")");
    }
  }
  if (!(limit.lower < limit.upper)) {
    row.Fail(entry, "lower limit must be below upper, got " + Describe(entry.value[0]) + " and " +
                        Describe(entry.value[1]));
  }
  return limit;
}

Link ReadLink(const MapReader& row, JointLimit* limit) {
  row.ExpectOnly(LinkKeys());
  Link link;
  const bool hayati = ReadHayati(row);
  link.d_is_parameter = !hayati;
  link.beta_is_parameter = hayati;
  link.theta_offset = BoundedAngle(row, "theta_offset", OptionalQuantity(row, "theta_offset", kAngle));
  // A Hayati row identifies beta, so d is only a constant of the geometry and is commonly zero.
  link.d = BoundedLength(
      row, "d",
      hayati ? OptionalQuantity(row, "d", kLength)
             : RequiredQuantity(row, "d", kLength, " (only a 'parameterisation: hayati' row may leave d out)"));
  link.a = BoundedLength(row, "a", RequiredQuantity(row, "a", kLength));
  link.alpha = BoundedAngle(row, "alpha", RequiredQuantity(row, "alpha", kAngle));
  link.beta = BoundedAngle(row, "beta", OptionalQuantity(row, "beta", kAngle));
  *limit = ReadLimits(row);
  return link;
}

void ReadJoints(const MapReader& file, RobotModel* model) {
  const MapReader::Entry& joints = Required(file, "joints", "give one row per joint, base first");
  if (!joints.value.IsSequence()) file.Fail(joints, "must be a list of joint rows, got " + Describe(joints.value));
  const int count = static_cast<int>(joints.value.size());
  if (count < 1 || count > kMaxJoints) {
    file.Fail(joints.line, "joints",
              "has " + std::to_string(count) + " rows; rmc supports 1 to " + std::to_string(kMaxJoints) + " joints");
  }
  for (int i = 0; i < count; ++i) {
    const YAML::Node row_node = joints.value[i];
    const MapReader row(file.source(), "joints[" + std::to_string(i + 1) + "]", row_node,
                        LineOf(row_node, joints.line));
    JointLimit limit;
    model->links.push_back(ReadLink(row, &limit));
    model->joint_limits.push_back(limit);
  }
}

Convention ReadConvention(const MapReader& file) {
  const MapReader::Entry& entry = Required(file, "convention", "give standard_dh or modified_dh");
  const std::string value = ReadString(file, entry);
  for (Convention convention : {Convention::kStandardDH, Convention::kModifiedDH}) {
    if (value == ConventionName(convention)) return convention;
  }
  file.Fail(entry, "is " + Describe(entry.value) + "; expected standard_dh or modified_dh");
}

void ReadFlange(const MapReader& file, RobotModel* model) {
  const MapReader::Entry* entry = file.Find("flange");
  if (entry == nullptr) return;
  if (model->convention != Convention::kModifiedDH) {
    file.Fail(entry->line, "flange",
              "only a modified_dh chain has a flange entry; a standard-DH chain ends at the flange");
  }
  const MapReader flange(file.source(), "flange", entry->value, entry->line);
  std::vector<std::string> keys;
  AddSpellings("a", kLength, &keys);
  AddSpellings("alpha", kAngle, &keys);
  flange.ExpectOnly(keys);
  model->flange_a = BoundedLength(flange, "a", OptionalQuantity(flange, "a", kLength));
  model->flange_alpha = BoundedAngle(flange, "alpha", OptionalQuantity(flange, "alpha", kAngle));
}

void ReadTransform(const MapReader& file, const std::string& name, RigidTransformParameters* transform,
                   bool* is_parameter) {
  const MapReader::Entry* entry = file.Find(name);
  if (entry == nullptr) return;
  const MapReader map(file.source(), name, entry->value, entry->line);
  const char* lengths[] = {"x", "y", "z"};
  const char* angles[] = {"roll", "pitch", "yaw"};
  std::vector<std::string> keys;
  for (const char* length : lengths) AddSpellings(length, kLength, &keys);
  for (const char* angle : angles) AddSpellings(angle, kAngle, &keys);
  keys.push_back("identify");
  map.ExpectOnly(keys);
  // The base may stand farther from the world's origin than any link is long.
  const double length_bound = name == "base" ? kMaxBaseOffsetM : kMaxRobotLengthM;
  transform->x = BoundedLength(map, "x", OptionalQuantity(map, "x", kLength), length_bound);
  transform->y = BoundedLength(map, "y", OptionalQuantity(map, "y", kLength), length_bound);
  transform->z = BoundedLength(map, "z", OptionalQuantity(map, "z", kLength), length_bound);
  transform->roll = BoundedAngle(map, "roll", OptionalQuantity(map, "roll", kAngle));
  transform->pitch = BoundedAngle(map, "pitch", OptionalQuantity(map, "pitch", kAngle));
  transform->yaw = BoundedAngle(map, "yaw", OptionalQuantity(map, "yaw", kAngle));
  const MapReader::Entry* identify = map.Find("identify");
  *is_parameter = identify != nullptr && ReadBool(map, *identify);
}

std::map<std::string, std::string> ReadSources(const MapReader& file) {
  const MapReader::Entry& entry = Required(file, "sources", "say where the geometry and the joint limits come from");
  const MapReader sources(file.source(), "sources", entry.value, entry.line);
  std::map<std::string, std::string> out;
  for (const MapReader::Entry& source : sources.entries()) out[source.key] = ReadNonEmptyString(sources, source);
  Required(sources, "geometry", "say where the geometry comes from");
  Required(sources, "joint_limits", "say where the joint limits come from");
  return out;
}

double ReadRepeatability(const MapReader& file) {
  const double value = RequiredQuantity(file, "repeatability", kLength, " (the stated pose repeatability, +-)");
  if (value < 0.0) {
    const UnitEntry found = *FindWithUnit(file, "repeatability", kLength);
    file.Fail(*found.entry, "must not be negative, got " + Describe(found.entry->value));
  }
  return BoundedLength(file, "repeatability", value);
}

// Optional: the manufacturing tolerances (one sigma) that calibration takes as prior knowledge.
void ReadTolerances(const MapReader& file, ManufacturingTolerances* tolerances) {
  const MapReader::Entry* entry = file.Find("tolerances");
  if (entry == nullptr) return;
  const MapReader map(file.source(), "tolerances", entry->value, entry->line);
  std::vector<std::string> keys;
  AddSpellings("length", kLength, &keys);
  AddSpellings("angle", kAngle, &keys);
  map.ExpectOnly(keys);
  tolerances->length_m = RequiredQuantity(map, "length", kLength, " (one standard deviation of the lengths)");
  tolerances->angle_rad = RequiredQuantity(map, "angle", kAngle, " (one standard deviation of the angles)");
  if (!(tolerances->length_m > 0.0) || !(tolerances->angle_rad > 0.0)) {
    map.Fail(entry->line, "tolerances", "must be positive");
  }
  tolerances->stated = true;
}

std::vector<std::string> FileKeys() {
  std::vector<std::string> keys = {"schema", "name", "description", "convention", "joints", "flange", "base", "tool",
                                   "tolerances"};
  AddSpellings("repeatability", kLength, &keys);
  keys.push_back("sources");
  return keys;
}

RobotModel ReadRobot(const std::string& source, const YAML::Node& root) {
  const MapReader file(source, root, kRobotFile);
  // The schema first: a file of another schema is better told so than listed its unknown keys.
  ReadSchema(file, kRobotFile);
  file.ExpectOnly(FileKeys());
  RobotModel model;
  model.name = ReadNonEmptyString(file, Required(file, "name", ""));
  if (const MapReader::Entry* description = file.Find("description")) {
    model.description = ReadString(file, *description);
  }
  model.convention = ReadConvention(file);
  ReadJoints(file, &model);
  ReadFlange(file, &model);
  ReadTransform(file, "base", &model.base, &model.base_is_parameter);
  ReadTransform(file, "tool", &model.tool, &model.tool_is_parameter);
  model.repeatability_m = ReadRepeatability(file);
  ReadTolerances(file, &model.tolerances);
  model.sources = ReadSources(file);
  // The checks above name the line of every problem they know of; this is the model's own, last word.
  const std::string problem = ValidateRobotModel(model);
  if (!problem.empty()) file.Fail(file.line(), "(robot)", problem);
  return model;
}

// ---------------------------------------------------------------------------------------------------------------
// Writing.

bool SameBits(double a, double b) {
  std::uint64_t x = 0;
  std::uint64_t y = 0;
  std::memcpy(&x, &a, sizeof x);
  std::memcpy(&y, &b, sizeof y);
  return x == y;
}

// The shortest degree text that DegToRad turns back into exactly `rad`, if there is one. Nominal tables always
// have one (-90, 175, ...); an arbitrary calibrated angle often has none, and is then written in radians.
std::optional<std::string> ExactDegrees(double rad) {
  // The degree value we want can sit an ulp or two either side of the first guess; the guess comes first so that
  // it wins ties.
  const double guess = RadToDeg(rad);
  const double up = std::nextafter(guess, HUGE_VAL);
  const double down = std::nextafter(guess, -HUGE_VAL);
  const double candidates[] = {guess, up, down, std::nextafter(up, HUGE_VAL), std::nextafter(down, -HUGE_VAL)};
  std::optional<std::string> best;
  for (double candidate : candidates) {
    if (!std::isfinite(candidate) || !SameBits(DegToRad(candidate), rad)) continue;
    std::string text = FormatNumber(candidate);
    if (!best || text.size() < best->size()) best = std::move(text);
  }
  return best;
}

void EmitLength(YAML::Emitter& out, const std::string& base, double metres) {
  out << YAML::Key << base + "_m" << YAML::Value << FormatNumber(metres);
}

void EmitAngle(YAML::Emitter& out, const std::string& base, double rad) {
  if (const std::optional<std::string> degrees = ExactDegrees(rad)) {
    out << YAML::Key << base + "_deg" << YAML::Value << *degrees;
  } else {
    out << YAML::Key << base + "_rad" << YAML::Value << FormatNumber(rad);
  }
}

// Both limits in one unit: degrees when both are exact in degrees.
void EmitLimits(YAML::Emitter& out, const JointLimit& limit) {
  const std::optional<std::string> lower = ExactDegrees(limit.lower);
  const std::optional<std::string> upper = ExactDegrees(limit.upper);
  const bool degrees = lower && upper;
  out << YAML::Key << (degrees ? "limits_deg" : "limits_rad") << YAML::Value << YAML::Flow << YAML::BeginSeq
      << (degrees ? *lower : FormatNumber(limit.lower)) << (degrees ? *upper : FormatNumber(limit.upper))
      << YAML::EndSeq;
}

// +0.0 is what an absent optional key reads as; anything else, -0.0 included, must be written to come back.
bool IsDefault(double value) { return SameBits(value, 0.0); }

void EmitLink(YAML::Emitter& out, const Link& link, const JointLimit& limit) {
  out << YAML::Flow << YAML::BeginMap;
  EmitAngle(out, "theta_offset", link.theta_offset);
  EmitLength(out, "d", link.d);
  EmitLength(out, "a", link.a);
  EmitAngle(out, "alpha", link.alpha);
  if (link.beta_is_parameter || !IsDefault(link.beta)) EmitAngle(out, "beta", link.beta);
  if (link.beta_is_parameter) out << YAML::Key << "parameterisation" << YAML::Value << "hayati";
  EmitLimits(out, limit);
  out << YAML::EndMap;
}

void EmitTransform(YAML::Emitter& out, const std::string& name, const RigidTransformParameters& t,
                   bool is_parameter) {
  const double values[] = {t.x, t.y, t.z, t.roll, t.pitch, t.yaw};
  const bool all_default = std::all_of(std::begin(values), std::end(values), IsDefault);
  if (all_default && !is_parameter) return;
  out << YAML::Key << name << YAML::Value << YAML::Flow << YAML::BeginMap;
  EmitLength(out, "x", t.x);
  EmitLength(out, "y", t.y);
  EmitLength(out, "z", t.z);
  EmitAngle(out, "roll", t.roll);
  EmitAngle(out, "pitch", t.pitch);
  EmitAngle(out, "yaw", t.yaw);
  if (is_parameter) out << YAML::Key << "identify" << YAML::Value << true;
  out << YAML::EndMap;
}

// What the file format cannot say about a model, or "".
std::string UnwritableProblem(const RobotModel& model) {
  const std::string problem = ValidateRobotModel(model);
  if (!problem.empty()) return problem;
  for (int i = 0; i < model.num_joints(); ++i) {
    const Link& link = model.links[i];
    // A row is either 'dh' (d identified) or 'hayati' (beta identified); a modified-DH model converted from a
    // Hayati chain can have both or neither on one link, which a row cannot express.
    if (link.d_is_parameter == link.beta_is_parameter) {
      return "joint " + std::to_string(i + 1) +
             (link.d_is_parameter ? " identifies both d and beta" : " identifies neither d nor beta") +
             "; a robot-file row identifies exactly one (parameterisation dh or hayati)";
    }
  }
  return "";
}

std::string EmitRobot(const RobotModel& model) {
  YAML::Emitter out;
  out.SetIndent(2);
  out << YAML::BeginMap;
  out << YAML::Key << "schema" << YAML::Value << kRobotFile.schema;
  out << YAML::Key << "name" << YAML::Value << model.name;
  if (!model.description.empty()) out << YAML::Key << "description" << YAML::Value << model.description;
  out << YAML::Key << "convention" << YAML::Value << ConventionName(model.convention);
  out << YAML::Key << "joints" << YAML::Value << YAML::BeginSeq;
  for (int i = 0; i < model.num_joints(); ++i) EmitLink(out, model.links[i], model.joint_limits[i]);
  out << YAML::EndSeq;
  if (model.convention == Convention::kModifiedDH) {
    out << YAML::Key << "flange" << YAML::Value << YAML::Flow << YAML::BeginMap;
    EmitLength(out, "a", model.flange_a);
    EmitAngle(out, "alpha", model.flange_alpha);
    out << YAML::EndMap;
  }
  EmitTransform(out, "base", model.base, model.base_is_parameter);
  EmitTransform(out, "tool", model.tool, model.tool_is_parameter);
  EmitLength(out, "repeatability", model.repeatability_m);
  if (model.tolerances.stated) {
    out << YAML::Key << "tolerances" << YAML::Value << YAML::Flow << YAML::BeginMap;
    EmitLength(out, "length", model.tolerances.length_m);
    EmitAngle(out, "angle", model.tolerances.angle_rad);
    out << YAML::EndMap;
  }
  out << YAML::Key << "sources" << YAML::Value << YAML::BeginMap;
  for (const auto& [key, text] : model.sources) out << YAML::Key << key << YAML::Value << text;
  out << YAML::EndMap;
  out << YAML::EndMap;
  if (!out.good()) throw std::logic_error("RobotToYaml: yaml-cpp emitter: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

}  // namespace

RobotModel ParseRobotYaml(const std::string& yaml_text, const std::string& source_name) {
  return RethrowAs<RobotFileError>(
      [&] { return ReadRobot(source_name, ParseSingleDocument(yaml_text, source_name, kRobotFile)); });
}

RobotModel LoadRobotFile(const std::string& path) {
  const std::string text = text_files::ReadWholeFileOrThrow<RobotFileError>(path, "robot file", kMaxFileBytes);
  return ParseRobotYaml(text, path);
}

std::string RobotToYaml(const RobotModel& model) {
  const std::string problem = UnwritableProblem(model);
  if (!problem.empty()) throw std::invalid_argument("RobotToYaml: robot '" + model.name + "': " + problem);
  std::string text = EmitRobot(model);
  // What the loader alone checks (a name, the required sources): a file that would not load is never written.
  try {
    ParseRobotYaml(text, "(written text)");
  } catch (const RobotFileError& error) {
    throw std::invalid_argument("RobotToYaml: robot '" + model.name + "' would not load again: " + error.what());
  }
  return text;
}

void SaveRobotFile(const RobotModel& model, const std::string& path) {
  constexpr char kNoun[] = "robot file";
  std::string text;
  try {
    text = RobotToYaml(model);
  } catch (const std::invalid_argument& error) {
    text_files::FailSave(kNoun, path, error.what());
  }
  text_files::SaveTextAtomically(kNoun, text, path);
}

}  // namespace rmc

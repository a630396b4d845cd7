#include "rmc/vision/vision_files.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "text_files.h"
#include "yaml_fields.h"

namespace rmc::vision {

namespace {

// The strict YAML reading of the core's file formats (core/src/yaml_fields.h).
using namespace yaml_fields;

constexpr FileKind kRulerFile = {"rmc-ruler/1", "a ruler file", "a ruler file", "schema, name, pitch_mm, ..."};
constexpr FileKind kSensorFile = {"rmc-sensor/1", "a sensor file", "a sensor file", "schema, name, range_min_mm, ..."};
// Far more than any such file; it stops a mistaken path such as /dev/zero from reading forever.
constexpr std::size_t kMaxFileBytes = 1u << 20;
// Graduation indices and "every" counts: far beyond any ruler, far inside an int.
constexpr int kMaxWholeNumber = 1000000;

double UmToM(double um) { return um / 1e6; }
// Small lengths (resolution, noise of a sensor) in micrometres, or metres.
constexpr Quantity kFineLength = {{{"um", UmToM}, {"m", Identity}}};

// Reads the fields of one file and remembers where each came from, so that the model's own check (RulerProblem,
// SensorProblem: "pitch_m: must be positive ...") can point at the line and the key as the file spells them.
class FieldReader {
 public:
  explicit FieldReader(const MapReader& map) : map_(map) {}

  double Length(const std::string& base, const Quantity& quantity, const std::string& field) {
    const UnitEntry found = RequiredEntry(map_, base, quantity);
    Remember(field, *found.entry);
    return ReadUnitValue(map_, found);
  }

  double Number(const MapReader& map, const std::string& key, const std::string& field) {
    const MapReader::Entry& entry = Required(map, key, "");
    places_[field] = {LineOf(entry.value, entry.line), map.PathOf(key)};
    return ReadNumber(map, key, entry.value, entry.line);
  }

  int WholeNumber(const std::string& key, int lowest) {
    const double value = Number(map_, key, key);
    if (!(value == std::floor(value) && value >= lowest && value <= kMaxWholeNumber)) {
      map_.Fail(*map_.Find(key), "must be a whole number from " + std::to_string(lowest) + " to " +
                                     std::to_string(kMaxWholeNumber) + ", got " + Describe(map_.Find(key)->value));
    }
    return static_cast<int>(value);
  }

  // Fails at the place of the field that `problem` ("field: what") names, or at the file when none.
  [[noreturn]] void FailAt(const std::string& problem) const {
    const std::size_t colon = problem.find(": ");
    const auto place = colon == std::string::npos ? places_.end() : places_.find(problem.substr(0, colon));
    if (place == places_.end()) map_.Fail(map_.line(), "(file)", problem);
    map_.Fail(place->second.line, place->second.key, problem.substr(colon + 2));
  }

 private:
  struct Place {
    int line;
    std::string key;
  };
  void Remember(const std::string& field, const MapReader::Entry& entry) {
    places_[field] = {LineOf(entry.value, entry.line), map_.PathOf(entry.key)};
  }

  const MapReader& map_;
  std::map<std::string, Place> places_;
};

// The top-level map of a file of `kind` whose keys are all `known`. The schema is checked first: a file of another
// schema is better told so than listed its unknown keys.
MapReader CheckedFile(const std::string& source, const YAML::Node& root, const FileKind& kind,
                      const std::vector<std::string>& known) {
  MapReader file(source, root, kind);
  ReadSchema(file, kind);
  file.ExpectOnly(known);
  return file;
}

// ---------------------------------------------------------------------------------------------------------------
// Ruler files.

std::vector<std::string> RulerKeys() {
  std::vector<std::string> keys = {"schema",    "name",        "first_graduation", "last_graduation",
                                   "mid_every", "major_every", "reflectance"};
  for (const char* base : {"pitch", "line_width", "mark_start", "minor_length", "mid_length", "major_length",
                           "body_width", "end_margin"}) {
    AddSpellings(base, kLength, &keys);
  }
  return keys;
}

RulerSpec ReadRuler(const std::string& source, const YAML::Node& root) {
  const MapReader file = CheckedFile(source, root, kRulerFile, RulerKeys());
  FieldReader fields(file);
  RulerSpec ruler;
  ruler.name = ReadNonEmptyString(file, Required(file, "name", ""));
  ruler.pitch_m = fields.Length("pitch", kLength, "pitch_m");
  ruler.first_graduation = fields.WholeNumber("first_graduation", -kMaxWholeNumber);
  ruler.last_graduation = fields.WholeNumber("last_graduation", -kMaxWholeNumber);
  ruler.line_width_m = fields.Length("line_width", kLength, "line_width_m");
  ruler.mark_start_m = fields.Length("mark_start", kLength, "mark_start_m");
  ruler.minor_length_m = fields.Length("minor_length", kLength, "minor_length_m");
  ruler.mid_every = fields.WholeNumber("mid_every", 0);
  ruler.mid_length_m = fields.Length("mid_length", kLength, "mid_length_m");
  ruler.major_every = fields.WholeNumber("major_every", 0);
  ruler.major_length_m = fields.Length("major_length", kLength, "major_length_m");
  ruler.body_width_m = fields.Length("body_width", kLength, "body_width_m");
  ruler.end_margin_m = fields.Length("end_margin", kLength, "end_margin_m");

  const MapReader::Entry& entry =
      Required(file, "reflectance", "give {body, mark, beyond_edge}, fractions of the light sent back");
  const MapReader reflectance(source, "reflectance", entry.value, entry.line);
  reflectance.ExpectOnly({"body", "mark", "beyond_edge"});
  ruler.reflectance_body = fields.Number(reflectance, "body", "reflectance_body");
  ruler.reflectance_mark = fields.Number(reflectance, "mark", "reflectance_mark");
  ruler.reflectance_beyond_edge = fields.Number(reflectance, "beyond_edge", "reflectance_beyond_edge");

  // The model's own check has the last word.
  if (const std::optional<std::string> problem = RulerProblem(ruler)) fields.FailAt(*problem);
  return ruler;
}

// ---------------------------------------------------------------------------------------------------------------
// Sensor files.

std::vector<std::string> SensorKeys() {
  std::vector<std::string> keys = {"schema", "name"};
  AddSpellings("range_min", kLength, &keys);
  AddSpellings("range_max", kLength, &keys);
  AddSpellings("resolution", kFineLength, &keys);
  AddSpellings("noise_sigma", kFineLength, &keys);
  return keys;
}

DisplacementSensor ReadSensor(const std::string& source, const YAML::Node& root) {
  const MapReader file = CheckedFile(source, root, kSensorFile, SensorKeys());
  FieldReader fields(file);
  DisplacementSensor sensor;
  sensor.name = ReadNonEmptyString(file, Required(file, "name", ""));
  sensor.range_min_m = fields.Length("range_min", kLength, "range_min_m");
  sensor.range_max_m = fields.Length("range_max", kLength, "range_max_m");
  sensor.resolution_m = fields.Length("resolution", kFineLength, "resolution_m");
  sensor.noise_sigma_m = fields.Length("noise_sigma", kFineLength, "noise_sigma_m");
  if (const std::optional<std::string> problem = SensorProblem(sensor)) fields.FailAt(*problem);
  return sensor;
}

// The whole of `path`, with a problem reading it reported like a problem in it.
std::string ReadFileText(const std::string& path, const char* noun) {
  return text_files::ReadWholeFileOrThrow<VisionFileError>(path, noun, kMaxFileBytes);
}

}  // namespace

RulerSpec ParseRulerYaml(const std::string& yaml_text, const std::string& source_name) {
  return RethrowAs<VisionFileError>(
      [&] { return ReadRuler(source_name, ParseSingleDocument(yaml_text, source_name, kRulerFile)); });
}

RulerSpec LoadRulerFile(const std::string& path) { return ParseRulerYaml(ReadFileText(path, "ruler file"), path); }

DisplacementSensor ParseSensorYaml(const std::string& yaml_text, const std::string& source_name) {
  return RethrowAs<VisionFileError>(
      [&] { return ReadSensor(source_name, ParseSingleDocument(yaml_text, source_name, kSensorFile)); });
}

DisplacementSensor LoadSensorFile(const std::string& path) {
  return ParseSensorYaml(ReadFileText(path, "sensor file"), path);
}

}  // namespace rmc::vision

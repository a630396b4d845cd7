// Strict reading of the YAML files of rmc (robot files, campaign plans): one YAML document, maps whose keys are
// all known and none twice, numbers read bit-exactly with their unit in the key (d_m, alpha_deg), and every
// problem reported as "FILE:LINE: KEY: problem". Shared by core/src/robot_file.cc and campaign_plan.cc so that the
// two formats read alike (docs/formats.md, docs/plan-format.md); private to the core library.
#pragma once

#include <cstdint>

#include <yaml-cpp/yaml.h>

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace rmc::yaml_fields {

// ---------------------------------------------------------------------------------------------------------------
// Errors.

// Every helper here throws this. It is not the public error of either format: each public function of a reader
// rethrows it as its own type (RobotFileError, CampaignPlanError), with the same what().
class FieldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The result of `read()`, with a FieldError it throws rethrown as the format's public `Error`, same message.
template <typename Error, typename Read>
auto RethrowAs(Read&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const FieldError& error) {
    throw Error(error.what());
  }
}

// Throws FieldError("SOURCE:LINE: KEY: PROBLEM").
[[noreturn]] void Fail(const std::string& source, int line, const std::string& key, const std::string& problem);

// 1-based line of a node. yaml-cpp counts from 0. A node without a mark takes the line of what holds it, and so
// does an empty value, whose mark is that of the next token (often on the next line).
int LineOf(const YAML::Node& node, int fallback);

// What a node is, for messages; a long scalar is cut so that the message stays one readable line.
std::string Describe(const YAML::Node& node);

// "a, b, c", for lists of keys in messages.
std::string JoinKeys(const std::vector<std::string>& keys);

// What the messages call one format, and the schema its files must name.
struct FileKind {
  const char* schema;        // "rmc-robot/1"
  const char* noun;          // "a robot file", in "is empty; a robot file starts with 'schema: rmc-robot/1'"
  const char* short_noun;    // "a plan", in "holds more than one YAML document; a plan is one"
  const char* example_keys;  // "schema, name, ...", in "must be a map of keys (schema, name, ...), got ..."
};

// ---------------------------------------------------------------------------------------------------------------
// Documents.

// The one YAML document of `text`, which must not be empty. Checked without YAML::LoadAll, which never returns on
// some bad files (see yaml_fields.cc).
YAML::Node ParseSingleDocument(const std::string& text, const std::string& source, const FileKind& kind);

// ---------------------------------------------------------------------------------------------------------------
// Maps.

// One map of a file, keyed by name. It refuses duplicate keys itself because yaml-cpp keeps them without a word,
// and a second value silently winning or losing is exactly the kind of mistake a file must not hide.
class MapReader {
 public:
  struct Entry {
    std::string key;
    int line;  // of the key, where a person looks first
    YAML::Node value;
  };

  // The top-level map of a file of `kind`.
  MapReader(std::string source, const YAML::Node& root, const FileKind& kind);
  // A map inside it. path: dotted path of this map ("joints[2]", "deviations.random"); line: where the map is
  // introduced.
  MapReader(std::string source, std::string path, const YAML::Node& node, int line);

  // Every key must be one of `known`, so that a misspelt key is an error instead of a silently missing value.
  void ExpectOnly(const std::vector<std::string>& known) const;

  const Entry* Find(const std::string& key) const;

  const std::vector<Entry>& entries() const { return entries_; }
  const std::string& source() const { return source_; }
  int line() const { return line_; }
  std::string PathOf(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  [[noreturn]] void Fail(int line, const std::string& key, const std::string& problem) const {
    yaml_fields::Fail(source_, line, key, problem);
  }
  [[noreturn]] void Fail(const Entry& entry, const std::string& problem) const {
    Fail(LineOf(entry.value, entry.line), PathOf(entry.key), problem);
  }

 private:
  // not_a_map: the problem when `node` is no map, up to the description of what it is.
  MapReader(std::string source, std::string path, const YAML::Node& node, int line, const std::string& not_a_map);

  std::string source_;
  std::string path_;  // "" for the file
  int line_;
  std::vector<Entry> entries_;
};

// ---------------------------------------------------------------------------------------------------------------
// Scalars.

// A finite number read with std::from_chars: independent of the locale, and the exact inverse of the
// std::to_chars the writers use, which is what makes a round trip bit-exact. `key` is the name within `map`, list
// indices included ("step_m[2]").
double ReadNumber(const MapReader& map, const std::string& key, const YAML::Node& value, int line);

std::string ReadString(const MapReader& map, const MapReader::Entry& entry);
std::string ReadNonEmptyString(const MapReader& map, const MapReader::Entry& entry);
bool ReadBool(const MapReader& map, const MapReader::Entry& entry);
// A number above 0 ("must be positive, got ..."), or with zero_allowed 0 or above ("must be 0 or more, got ...").
double ReadPositiveNumber(const MapReader& map, const MapReader::Entry& entry, bool zero_allowed = false);
// A whole number within [lowest, highest] ("must be a whole number from L to H, got ...").
int64_t ReadWholeNumber(const MapReader& map, const MapReader::Entry& entry, double lowest, double highest);

// The entry of `key`; "missing; HINT" when there is none.
const MapReader::Entry& Required(const MapReader& map, const std::string& key, const std::string& hint);

// The schema key of a file of `kind`, which must name kind.schema.
void ReadSchema(const MapReader& file, const FileKind& kind);

// A file named in a YAML file: relative paths are relative to that file's folder (base_folder; "" for the current
// folder), normalised.
std::string ResolvePath(const std::string& base_folder, const std::string& path);

// ---------------------------------------------------------------------------------------------------------------
// Values with units. deg / 180 * pi rather than deg * pi / 180: the quotient of every multiple of 45 deg is exact,
// so -90 deg becomes exactly -kPi / 2, the same double as code that writes the right angle itself.

inline constexpr double kPi = 3.14159265358979323846;

inline double Identity(double value) { return value; }
inline double DegToRad(double deg) { return deg / 180.0 * kPi; }
// The inverse of DegToRad, for writers that want to give an angle in degrees.
inline double RadToDeg(double rad) { return rad / kPi * 180.0; }
inline double MmToM(double mm) { return mm / 1000.0; }

struct Unit {
  const char* suffix;
  double (*to_si)(double);
};

// A quantity's two spellings; the file must use exactly one. The first is what the writers use.
struct Quantity {
  Unit units[2];
};

inline constexpr Quantity kLength = {{{"m", Identity}, {"mm", MmToM}}};
inline constexpr Quantity kAngle = {{{"deg", DegToRad}, {"rad", Identity}}};

// The keys of `base` in `quantity`'s units: "d" -> d_m, d_mm.
std::vector<std::string> Spellings(const std::string& base, const Quantity& quantity);
void AddSpellings(const std::string& base, const Quantity& quantity, std::vector<std::string>* keys);

struct UnitEntry {
  const MapReader::Entry* entry;
  Unit unit;
};

// The entry of `base` in whichever unit the file uses; nullopt if absent, an error if both spellings are there.
std::optional<UnitEntry> FindWithUnit(const MapReader& map, const std::string& base, const Quantity& quantity);

// The number of `found`, in SI units.
double ReadUnitValue(const MapReader& map, const UnitEntry& found);

// `base` in SI units, or `fallback` when the map has neither spelling.
double OptionalQuantity(const MapReader& map, const std::string& base, const Quantity& quantity,
                        double fallback = 0.0);

// The entry of `base`; "missing; give KEY_1 or KEY_2HINT" when there is none.
UnitEntry RequiredEntry(const MapReader& map, const std::string& base, const Quantity& quantity,
                        const std::string& hint = "");
double RequiredQuantity(const MapReader& map, const std::string& base, const Quantity& quantity,
                        const std::string& hint = "");

}  // namespace rmc::yaml_fields

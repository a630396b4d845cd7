#include "rmc/core/robot_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace rmc {

namespace {

constexpr char kSchema[] = "rmc-robot/1";
constexpr double kPi = 3.14159265358979323846;
// Far more than any robot file; it stops a mistaken path such as /dev/zero from reading forever.
constexpr std::size_t kMaxFileBytes = 16u << 20;

// ---------------------------------------------------------------------------------------------------------------
// Units. deg / 180 * pi rather than deg * pi / 180: the quotient of every multiple of 45 deg is exact, so -90 deg
// becomes exactly -kPi / 2, the same double as code that writes the right angle itself.

double Identity(double value) { return value; }
double DegToRad(double deg) { return deg / 180.0 * kPi; }
double RadToDeg(double rad) { return rad / kPi * 180.0; }
double MmToM(double mm) { return mm / 1000.0; }

struct Unit {
  const char* suffix;
  double (*to_si)(double);
};

// A quantity's two spellings; the file must use exactly one. The first is what RobotToYaml writes for lengths.
struct Quantity {
  Unit units[2];
};

constexpr Quantity kLength = {{{"m", Identity}, {"mm", MmToM}}};
constexpr Quantity kAngle = {{{"deg", DegToRad}, {"rad", Identity}}};

// ---------------------------------------------------------------------------------------------------------------
// Errors and YAML helpers.

[[noreturn]] void Fail(const std::string& source, int line, const std::string& key, const std::string& problem) {
  throw RobotFileError(source + ":" + std::to_string(line) + ": " + key + ": " + problem);
}

// 1-based line of a node. yaml-cpp counts from 0. A node without a mark takes the line of what holds it, and so
// does an empty value, whose mark is that of the next token (often on the next line).
int LineOf(const YAML::Node& node, int fallback) {
  const YAML::Mark mark = node.Mark();
  return mark.is_null() || node.IsNull() ? fallback : mark.line + 1;
}

// What a node is, for messages; a long scalar is cut so that the message stays one readable line.
std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar: {
      const std::string& text = node.Scalar();
      return "'" + (text.size() > 40 ? text.substr(0, 37) + "..." : text) + "'";
    }
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

std::string JoinKeys(const std::vector<std::string>& keys) {
  std::string out;
  for (const std::string& key : keys) out += (out.empty() ? "" : ", ") + key;
  return out;
}

// One map of the file, keyed by name. It refuses duplicate keys itself because yaml-cpp keeps them without a
// word, and a second value silently winning or losing is exactly the kind of mistake a robot file must not hide.
class MapReader {
 public:
  struct Entry {
    std::string key;
    int line;  // of the key, where a person looks first
    YAML::Node value;
  };

  // path: dotted path of this map ("" for the file, "joints[2]", "base"); line: where the map is introduced.
  MapReader(std::string source, std::string path, const YAML::Node& node, int line)
      : source_(std::move(source)), path_(std::move(path)), line_(line) {
    if (!node.IsMap()) {
      Fail(line_, path_.empty() ? "(file)" : path_,
           (path_.empty() ? "must be a map of keys (schema, name, ...), got " : "must be a map of keys, got ") +
               Describe(node));
    }
    for (auto it = node.begin(); it != node.end(); ++it) {
      const int key_line = LineOf(it->first, line_);
      if (!it->first.IsScalar()) {
        Fail(key_line, path_.empty() ? "(file)" : path_, "a key must be a plain name, got " + Describe(it->first));
      }
      const std::string key = it->first.Scalar();
      if (Find(key) != nullptr) Fail(key_line, PathOf(key), "appears twice");
      entries_.push_back({key, key_line, it->second});
    }
  }

  // Every key must be one of `known`, so that a misspelt key is an error instead of a silently missing value.
  void ExpectOnly(const std::vector<std::string>& known) const {
    for (const Entry& entry : entries_) {
      if (std::find(known.begin(), known.end(), entry.key) != known.end()) continue;
      std::vector<std::string> spellings;
      for (const std::string& name : known) {
        if (name.rfind(entry.key + "_", 0) == 0) spellings.push_back(name);
      }
      if (!spellings.empty()) {
        Fail(entry.line, PathOf(entry.key), "the key must name the unit: " + JoinKeys(spellings));
      }
      Fail(entry.line, PathOf(entry.key), "unknown key; expected one of " + JoinKeys(known));
    }
  }

  const Entry* Find(const std::string& key) const {
    for (const Entry& entry : entries_) {
      if (entry.key == key) return &entry;
    }
    return nullptr;
  }

  const std::vector<Entry>& entries() const { return entries_; }
  const std::string& source() const { return source_; }
  int line() const { return line_; }
  std::string PathOf(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  [[noreturn]] void Fail(int line, const std::string& key, const std::string& problem) const {
    rmc::Fail(source_, line, key, problem);
  }
  [[noreturn]] void Fail(const Entry& entry, const std::string& problem) const {
    Fail(LineOf(entry.value, entry.line), PathOf(entry.key), problem);
  }

 private:
  std::string source_;
  std::string path_;
  int line_;
  std::vector<Entry> entries_;
};

// ---------------------------------------------------------------------------------------------------------------
// Scalars.

// YAML's spellings of infinity and NaN (.inf, -.Inf, .NaN, ...) besides those std::from_chars knows.
bool IsYamlNonFinite(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  if (!text.empty() && (text[0] == '+' || text[0] == '-')) text.erase(0, 1);
  return text == ".inf" || text == ".nan";
}

// A number read with std::from_chars: independent of the locale, and the exact inverse of the std::to_chars that
// RobotToYaml writes with, which is what makes the round trip bit-exact.
double ReadNumber(const MapReader& map, const std::string& key, const YAML::Node& value, int line) {
  const std::string path = map.PathOf(key);
  const int value_line = LineOf(value, line);
  if (!value.IsScalar()) map.Fail(value_line, path, "must be a number, got " + Describe(value));
  const std::string& text = value.Scalar();
  const char* first = text.data();
  const char* last = first + text.size();
  // YAML allows an explicit plus sign; std::from_chars does not.
  if (last - first > 1 && first[0] == '+' && first[1] != '-' && first[1] != '+') ++first;
  double number = 0.0;
  const std::from_chars_result result = std::from_chars(first, last, number);
  if (result.ec == std::errc::result_out_of_range && result.ptr == last) {
    map.Fail(value_line, path, "is out of the range of a double, got " + Describe(value));
  }
  if (IsYamlNonFinite(text) || (result.ec == std::errc() && result.ptr == last && !std::isfinite(number))) {
    map.Fail(value_line, path, "must be a finite number, got " + Describe(value));
  }
  if (result.ec != std::errc() || result.ptr != last) {
    map.Fail(value_line, path, "must be a number, got " + Describe(value));
  }
  return number;
}

std::string ReadString(const MapReader& map, const MapReader::Entry& entry) {
  if (!entry.value.IsScalar()) map.Fail(entry, "must be a string, got " + Describe(entry.value));
  return entry.value.Scalar();
}

std::string ReadNonEmptyString(const MapReader& map, const MapReader::Entry& entry) {
  std::string text = ReadString(map, entry);
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) map.Fail(entry, "must not be empty");
  return text;
}

const MapReader::Entry& Required(const MapReader& map, const std::string& key, const std::string& hint) {
  const MapReader::Entry* entry = map.Find(key);
  if (entry == nullptr) map.Fail(map.line(), map.PathOf(key), "missing" + (hint.empty() ? "" : "; " + hint));
  return *entry;
}

bool ReadBool(const MapReader& map, const MapReader::Entry& entry) {
  bool value = false;
  if (!YAML::convert<bool>::decode(entry.value, value)) {
    map.Fail(entry, "must be true or false, got " + Describe(entry.value));
  }
  return value;
}

// ---------------------------------------------------------------------------------------------------------------
// Values with units.

std::vector<std::string> Spellings(const std::string& base, const Quantity& quantity) {
  return {base + "_" + quantity.units[0].suffix, base + "_" + quantity.units[1].suffix};
}

void AddSpellings(const std::string& base, const Quantity& quantity, std::vector<std::string>* keys) {
  for (std::string& key : Spellings(base, quantity)) keys->push_back(std::move(key));
}

struct UnitEntry {
  const MapReader::Entry* entry;
  Unit unit;
};

// The entry of `base` in whichever unit the file uses; nullopt if absent, an error if both spellings are there.
std::optional<UnitEntry> FindWithUnit(const MapReader& map, const std::string& base, const Quantity& quantity) {
  const std::vector<std::string> keys = Spellings(base, quantity);
  const MapReader::Entry* first = map.Find(keys[0]);
  const MapReader::Entry* second = map.Find(keys[1]);
  if (first != nullptr && second != nullptr) {
    const MapReader::Entry* later = first->line > second->line ? first : second;
    map.Fail(later->line, map.PathOf(later->key), "give either " + keys[0] + " or " + keys[1] + ", not both");
  }
  if (first != nullptr) return UnitEntry{first, quantity.units[0]};
  if (second != nullptr) return UnitEntry{second, quantity.units[1]};
  return std::nullopt;
}

double ReadUnitValue(const MapReader& map, const UnitEntry& found) {
  return found.unit.to_si(ReadNumber(map, found.entry->key, found.entry->value, found.entry->line));
}

double OptionalQuantity(const MapReader& map, const std::string& base, const Quantity& quantity) {
  const std::optional<UnitEntry> found = FindWithUnit(map, base, quantity);
  return found ? ReadUnitValue(map, *found) : 0.0;
}

double RequiredQuantity(const MapReader& map, const std::string& base, const Quantity& quantity,
                        const std::string& hint = "") {
  const std::optional<UnitEntry> found = FindWithUnit(map, base, quantity);
  if (!found) {
    const std::vector<std::string> keys = Spellings(base, quantity);
    map.Fail(map.line(), map.PathOf(keys[0]), "missing; give " + keys[0] + " or " + keys[1] + hint);
  }
  return ReadUnitValue(map, *found);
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
  link.theta_offset = OptionalQuantity(row, "theta_offset", kAngle);
  // A Hayati row identifies beta, so d is only a constant of the geometry and is commonly zero.
  link.d = hayati ? OptionalQuantity(row, "d", kLength)
                  : RequiredQuantity(row, "d", kLength, " (only a 'parameterisation: hayati' row may leave d out)");
  link.a = RequiredQuantity(row, "a", kLength);
  link.alpha = RequiredQuantity(row, "alpha", kAngle);
  link.beta = OptionalQuantity(row, "beta", kAngle);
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
  model->flange_a = OptionalQuantity(flange, "a", kLength);
  model->flange_alpha = OptionalQuantity(flange, "alpha", kAngle);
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
  transform->x = OptionalQuantity(map, "x", kLength);
  transform->y = OptionalQuantity(map, "y", kLength);
  transform->z = OptionalQuantity(map, "z", kLength);
  transform->roll = OptionalQuantity(map, "roll", kAngle);
  transform->pitch = OptionalQuantity(map, "pitch", kAngle);
  transform->yaw = OptionalQuantity(map, "yaw", kAngle);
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
  return value;
}

void ReadSchema(const MapReader& file) {
  const MapReader::Entry& entry =
      Required(file, "schema", std::string("a robot file starts with 'schema: ") + kSchema + "'");
  const std::string value = ReadString(file, entry);
  if (value != kSchema) file.Fail(entry, "is " + Describe(entry.value) + "; this rmc reads '" + kSchema + "'");
}

std::vector<std::string> FileKeys() {
  std::vector<std::string> keys = {"schema", "name", "description", "convention", "joints", "flange", "base", "tool"};
  AddSpellings("repeatability", kLength, &keys);
  keys.push_back("sources");
  return keys;
}

RobotModel ReadRobot(const std::string& source, const YAML::Node& root) {
  const MapReader file(source, "", root, LineOf(root, 1));
  // The schema first: a file of another schema is better told so than listed its unknown keys.
  ReadSchema(file);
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
  model.sources = ReadSources(file);
  // The checks above name the line of every problem they know of; this is the model's own, last word.
  const std::string problem = ValidateRobotModel(model);
  if (!problem.empty()) file.Fail(file.line(), "(robot)", problem);
  return model;
}

// Records where each YAML document starts; the other events are not needed.
class DocumentStarts : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}

  std::vector<YAML::Mark> starts;
};

// Checks that the text holds exactly one YAML document, without YAML::LoadAll: yaml-cpp 0.7 takes a stray token
// where a document should begin (a leading ',', say) for an empty document without consuming it, so LoadAll
// loops and fills memory (jbeder/yaml-cpp#1040). Walking the documents one at a time, a document that starts
// where the previous one started is that token.
void CheckSingleDocument(const std::string& text, const std::string& source) {
  std::istringstream stream(text);
  YAML::Parser parser(stream);
  DocumentStarts documents;
  // Three are enough to tell one document, several, and a token the parser cannot get past.
  while (documents.starts.size() < 3 && parser.HandleNextDocument(documents)) {
    const std::vector<YAML::Mark>& starts = documents.starts;
    const std::size_t n = starts.size();
    if (n >= 2 && starts[n - 1].pos == starts[n - 2].pos) {
      const YAML::Mark& stuck = starts[n - 1];
      const std::string token = static_cast<std::size_t>(stuck.pos) < text.size() ? text.substr(stuck.pos, 1) : "";
      Fail(source, stuck.line + 1, "(syntax)", "not valid YAML: unexpected '" + token + "'");
    }
  }
  if (documents.starts.empty()) {
    Fail(source, 1, "(file)", std::string("is empty; a robot file starts with 'schema: ") + kSchema + "'");
  }
  if (documents.starts.size() > 1) {
    Fail(source, documents.starts[1].line + 1, "(file)", "holds more than one YAML document; a robot file is one");
  }
}

YAML::Node ParseSingleDocument(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    CheckSingleDocument(text, source);
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& error) {
    // yaml-cpp's own message for this is "bad file".
    Fail(source, error.mark.line + 1, "(syntax)", "nested more than 500 levels deep");
  } catch (const YAML::Exception& error) {
    Fail(source, error.mark.is_null() ? 1 : error.mark.line + 1, "(syntax)", "not valid YAML: " + error.msg);
  }
  if (root.IsNull()) {
    Fail(source, 1, "(file)", std::string("is empty; a robot file starts with 'schema: ") + kSchema + "'");
  }
  return root;
}

// ---------------------------------------------------------------------------------------------------------------
// Files.

// Closes a POSIX file descriptor on every path out of a function.
class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) : fd_(fd) {}
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  ~FileDescriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }
  // Closes now, so that the caller sees a failing close (a write that reached no disk).
  int Close() {
    const int result = ::close(fd_);
    fd_ = -1;
    return result;
  }

 private:
  int fd_;
};

std::string ReadWholeFile(const std::string& path) {
  const FileDescriptor file(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (file.get() < 0) {
    const int error = errno;
    Fail(path, 1, "(file)", std::string("cannot be opened: ") + std::strerror(error));
  }
  struct stat status {};
  if (::fstat(file.get(), &status) == 0 && S_ISDIR(status.st_mode)) {
    Fail(path, 1, "(file)", "is a directory, not a robot file");
  }
  std::string text;
  char buffer[65536];
  for (;;) {
    const ssize_t count = ::read(file.get(), buffer, sizeof buffer);
    if (count < 0 && errno == EINTR) continue;
    if (count < 0) {
      const int error = errno;
      Fail(path, 1, "(file)", std::string("cannot be read: ") + std::strerror(error));
    }
    if (count == 0) break;
    text.append(buffer, static_cast<std::size_t>(count));
    if (text.size() > kMaxFileBytes) Fail(path, 1, "(file)", "is larger than 16 MiB, not a robot file");
  }
  return text;
}

[[noreturn]] void FailSave(const std::string& path, const std::string& problem) {
  throw std::runtime_error("cannot save robot file '" + path + "': " + problem);
}

bool WriteAll(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t count = ::write(fd, text.data() + done, text.size() - done);
    if (count < 0 && errno == EINTR) continue;
    if (count < 0) return false;
    if (count == 0) {
      errno = EIO;  // a write of nothing with no error: treat it as one, or the caller would see errno 0
      return false;
    }
    done += static_cast<std::size_t>(count);
  }
  return true;
}

// Creates a new file next to `path` (so that rename stays within one file system) and returns its name. O_EXCL
// and a per-process counter keep two writers, or a leftover of a crash, from sharing a temporary file.
std::string CreateTemporaryBeside(const std::string& path, int* fd) {
  static std::atomic<unsigned> counter{0};
  for (int attempt = 0; attempt < 100; ++attempt) {
    const std::string name =
        path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter.fetch_add(1));
    *fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (*fd >= 0) return name;
    const int error = errno;
    if (error != EEXIST) FailSave(path, "cannot create temporary file '" + name + "': " + std::strerror(error));
  }
  FailSave(path, "cannot find a free temporary file name beside it");
}

// Makes the rename itself durable. Best effort: the file is complete whether or not this succeeds.
void SyncFolderOf(const std::string& path) {
  std::string folder = std::filesystem::path(path).parent_path().string();
  if (folder.empty()) folder = ".";
  const FileDescriptor directory(::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (directory.get() >= 0) ::fsync(directory.get());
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

// The shortest decimal text that reads back as exactly `value`: std::to_chars guarantees it, and ReadNumber reads
// it with the matching std::from_chars.
std::string FormatNumber(double value) {
  char buffer[64];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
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
  out << YAML::Key << "schema" << YAML::Value << kSchema;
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
  out << YAML::Key << "sources" << YAML::Value << YAML::BeginMap;
  for (const auto& [key, text] : model.sources) out << YAML::Key << key << YAML::Value << text;
  out << YAML::EndMap;
  out << YAML::EndMap;
  if (!out.good()) throw std::logic_error("RobotToYaml: yaml-cpp emitter: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

}  // namespace

RobotModel ParseRobotYaml(const std::string& yaml_text, const std::string& source_name) {
  return ReadRobot(source_name, ParseSingleDocument(yaml_text, source_name));
}

RobotModel LoadRobotFile(const std::string& path) { return ParseRobotYaml(ReadWholeFile(path), path); }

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
  std::string text;
  try {
    text = RobotToYaml(model);
  } catch (const std::invalid_argument& error) {
    FailSave(path, error.what());
  }
  int raw_fd = -1;
  const std::string temporary = CreateTemporaryBeside(path, &raw_fd);
  FileDescriptor file(raw_fd);
  // fsync before rename: otherwise a crash soon after could leave the new name on an empty file.
  int error = 0;
  if (!WriteAll(file.get(), text) || ::fsync(file.get()) != 0) error = errno;
  if (file.Close() != 0 && error == 0) error = errno;
  if (error != 0) {
    ::unlink(temporary.c_str());
    FailSave(path, "cannot write temporary file '" + temporary + "': " + std::strerror(error));
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int rename_error = errno;
    ::unlink(temporary.c_str());
    FailSave(path, std::string("cannot rename '") + temporary + "' to it: " + std::strerror(rename_error));
  }
  SyncFolderOf(path);
}

}  // namespace rmc

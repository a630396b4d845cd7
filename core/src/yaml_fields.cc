#include "yaml_fields.h"

#include <filesystem>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <sstream>
#include <system_error>
#include <utility>

namespace rmc::yaml_fields {

namespace {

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

std::string EmptyProblem(const FileKind& kind) {
  return std::string("is empty; ") + kind.noun + " starts with 'schema: " + kind.schema + "'";
}

// Checks that the text holds exactly one YAML document, without YAML::LoadAll: yaml-cpp 0.7 takes a stray token
// where a document should begin (a leading ',', say) for an empty document without consuming it, so LoadAll
// loops and fills memory (jbeder/yaml-cpp#1040). Walking the documents one at a time, a document that starts
// where the previous one started is that token.
void CheckSingleDocument(const std::string& text, const std::string& source, const FileKind& kind) {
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
  if (documents.starts.empty()) Fail(source, 1, "(file)", EmptyProblem(kind));
  if (documents.starts.size() > 1) {
    Fail(source, documents.starts[1].line + 1, "(file)",
         std::string("holds more than one YAML document; ") + kind.short_noun + " is one");
  }
}

// YAML's spellings of infinity and NaN (.inf, -.Inf, .NaN, ...) besides those std::from_chars knows.
bool IsYamlNonFinite(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  if (!text.empty() && (text[0] == '+' || text[0] == '-')) text.erase(0, 1);
  return text == ".inf" || text == ".nan";
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------------
// Errors.

void Fail(const std::string& source, int line, const std::string& key, const std::string& problem) {
  throw FieldError(source + ":" + std::to_string(line) + ": " + key + ": " + problem);
}

int LineOf(const YAML::Node& node, int fallback) {
  const YAML::Mark mark = node.Mark();
  return mark.is_null() || node.IsNull() ? fallback : mark.line + 1;
}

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

// ---------------------------------------------------------------------------------------------------------------
// Documents.

YAML::Node ParseSingleDocument(const std::string& text, const std::string& source, const FileKind& kind) {
  YAML::Node root;
  try {
    CheckSingleDocument(text, source, kind);
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& error) {
    // yaml-cpp's own message for this is "bad file".
    Fail(source, error.mark.line + 1, "(syntax)", "nested more than 500 levels deep");
  } catch (const YAML::Exception& error) {
    Fail(source, error.mark.is_null() ? 1 : error.mark.line + 1, "(syntax)", "not valid YAML: " + error.msg);
  }
  if (root.IsNull()) Fail(source, 1, "(file)", EmptyProblem(kind));
  return root;
}

// ---------------------------------------------------------------------------------------------------------------
// Maps.

MapReader::MapReader(std::string source, const YAML::Node& root, const FileKind& kind)
    : MapReader(std::move(source), "", root, LineOf(root, 1),
                std::string("must be a map of keys (") + kind.example_keys + "), got ") {}

MapReader::MapReader(std::string source, std::string path, const YAML::Node& node, int line)
    : MapReader(std::move(source), std::move(path), node, line, "must be a map of keys, got ") {}

MapReader::MapReader(std::string source, std::string path, const YAML::Node& node, int line,
                     const std::string& not_a_map)
    : source_(std::move(source)), path_(std::move(path)), line_(line) {
  if (!node.IsMap()) Fail(line_, path_.empty() ? "(file)" : path_, not_a_map + Describe(node));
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

void MapReader::ExpectOnly(const std::vector<std::string>& known) const {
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

const MapReader::Entry* MapReader::Find(const std::string& key) const {
  for (const Entry& entry : entries_) {
    if (entry.key == key) return &entry;
  }
  return nullptr;
}

// ---------------------------------------------------------------------------------------------------------------
// Scalars.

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

bool ReadBool(const MapReader& map, const MapReader::Entry& entry) {
  bool value = false;
  if (!YAML::convert<bool>::decode(entry.value, value)) {
    map.Fail(entry, "must be true or false, got " + Describe(entry.value));
  }
  return value;
}

const MapReader::Entry& Required(const MapReader& map, const std::string& key, const std::string& hint) {
  const MapReader::Entry* entry = map.Find(key);
  if (entry == nullptr) map.Fail(map.line(), map.PathOf(key), "missing" + (hint.empty() ? "" : "; " + hint));
  return *entry;
}

void ReadSchema(const MapReader& file, const FileKind& kind) {
  const MapReader::Entry& entry =
      Required(file, "schema", std::string(kind.noun) + " starts with 'schema: " + kind.schema + "'");
  const std::string value = ReadString(file, entry);
  if (value != kind.schema) {
    file.Fail(entry, "is " + Describe(entry.value) + "; this rmc reads '" + kind.schema + "'");
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Values with units.

std::vector<std::string> Spellings(const std::string& base, const Quantity& quantity) {
  return {base + "_" + quantity.units[0].suffix, base + "_" + quantity.units[1].suffix};
}

void AddSpellings(const std::string& base, const Quantity& quantity, std::vector<std::string>* keys) {
  for (std::string& key : Spellings(base, quantity)) keys->push_back(std::move(key));
}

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

double OptionalQuantity(const MapReader& map, const std::string& base, const Quantity& quantity, double fallback) {
  const std::optional<UnitEntry> found = FindWithUnit(map, base, quantity);
  return found ? ReadUnitValue(map, *found) : fallback;
}

UnitEntry RequiredEntry(const MapReader& map, const std::string& base, const Quantity& quantity,
                        const std::string& hint) {
  const std::optional<UnitEntry> found = FindWithUnit(map, base, quantity);
  if (!found) {
    const std::vector<std::string> keys = Spellings(base, quantity);
    map.Fail(map.line(), map.PathOf(keys[0]), "missing; give " + keys[0] + " or " + keys[1] + hint);
  }
  return *found;
}

double RequiredQuantity(const MapReader& map, const std::string& base, const Quantity& quantity,
                        const std::string& hint) {
  return ReadUnitValue(map, RequiredEntry(map, base, quantity, hint));
}

double ReadPositiveNumber(const MapReader& map, const MapReader::Entry& entry, bool zero_allowed) {
  const double value = ReadNumber(map, entry.key, entry.value, entry.line);
  if (zero_allowed ? !(value >= 0.0) : !(value > 0.0)) {
    map.Fail(entry, std::string(zero_allowed ? "must be 0 or more" : "must be positive") + ", got " +
                        Describe(entry.value));
  }
  return value;
}

int64_t ReadWholeNumber(const MapReader& map, const MapReader::Entry& entry, double lowest, double highest) {
  const double value = ReadNumber(map, entry.key, entry.value, entry.line);
  if (value != std::floor(value) || value < lowest || value > highest) {
    auto whole = [](double bound) {
      std::ostringstream text;
      text.precision(17);
      text << bound;
      return text.str();
    };
    map.Fail(entry, "must be a whole number from " + whole(lowest) + " to " + whole(highest) + ", got " +
                        Describe(entry.value));
  }
  return static_cast<int64_t>(value);
}

std::string ResolvePath(const std::string& base_folder, const std::string& path) {
  const std::filesystem::path p(path);
  if (p.is_absolute() || base_folder.empty()) return p.lexically_normal().string();
  return (std::filesystem::path(base_folder) / p).lexically_normal().string();
}

}  // namespace rmc::yaml_fields

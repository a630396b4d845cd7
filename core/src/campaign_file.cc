#include "rmc/core/campaign_file.h"

#include <locale.h>
#include <stdlib.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "rmc/core/input_bounds.h"
#include "text_files.h"

namespace rmc {

namespace {

constexpr char kCampaignFormat[] = "rmc-campaign/1";
constexpr char kTruthFormat[] = "rmc-truth/1";
constexpr int kJoints = 6;  // JointVector
// Far more than any campaign (a few hundred bytes a row); it stops a mistaken path such as /dev/zero from reading
// forever.
constexpr std::size_t kMaxFileBytes = std::size_t{256} << 20;

// ---------------------------------------------------------------------------------------------------------------
// Errors.

// The file name of every message, and the one way out of the reader: "FILE:LINE: FIELD: problem".
class Source {
 public:
  explicit Source(std::string name) : name_(std::move(name)) {}
  [[noreturn]] void Fail(int line, const std::string& field, const std::string& problem) const {
    throw CampaignFileError(name_ + ":" + std::to_string(line) + ": " + field + ": " + problem);
  }

 private:
  std::string name_;
};

// A cell for a message, cut so that the message stays one readable line.
std::string Quote(std::string_view text) {
  const std::string cell(text.size() > 40 ? std::string(text.substr(0, 37)) + "..." : std::string(text));
  return "'" + cell + "'";
}

std::string Join(const std::vector<std::string>& cells) {
  std::string out;
  for (const std::string& cell : cells) out += (out.empty() ? "" : ",") + cell;
  return out;
}

// ---------------------------------------------------------------------------------------------------------------
// Lines and cells.

std::string_view Trim(std::string_view text) {
  const std::size_t begin = text.find_first_not_of(" \t\r");
  if (begin == std::string_view::npos) return {};
  const std::size_t end = text.find_last_not_of(" \t\r");
  return text.substr(begin, end - begin + 1);
}

// One line that is neither blank nor a comment.
struct Record {
  int line = 0;
  std::vector<std::string> cells;  // at least one (the record type), each trimmed of spaces and tabs
  bool terminated = true;          // followed by a newline; the writer ends every line with one
};

// Walks the text one record at a time, counting every line (comments and blank lines too) for the messages.
class RecordReader {
 public:
  explicit RecordReader(const std::string& text) : text_(text) {}

  bool Next(Record* record) {
    while (position_ < text_.size()) {
      const std::size_t newline = text_.find('\n', position_);
      const bool terminated = newline != std::string::npos;
      const std::size_t end = terminated ? newline : text_.size();
      const std::string_view content = Trim(std::string_view(text_).substr(position_, end - position_));
      position_ = terminated ? end + 1 : end;
      ++line_;
      if (content.empty() || content.front() == '#') continue;
      record->line = line_;
      record->terminated = terminated;
      record->cells.clear();
      std::size_t begin = 0;
      for (;;) {
        const std::size_t comma = content.find(',', begin);
        record->cells.emplace_back(Trim(content.substr(begin, comma == std::string_view::npos ? comma : comma - begin)));
        if (comma == std::string_view::npos) break;
        begin = comma + 1;
      }
      return true;
    }
    return false;
  }

  // The number of the last line read: after the last record, the last line of the file.
  int line() const { return line_; }

 private:
  const std::string& text_;
  std::size_t position_ = 0;
  int line_ = 0;
};

// ---------------------------------------------------------------------------------------------------------------
// Values.

// strtod in the "C" locale: a program that sets another locale (with a decimal comma) reads the same files.
locale_t CLocale() {
  static const locale_t c_locale = ::newlocale(LC_NUMERIC_MASK, "C", nullptr);
  return c_locale;
}

// Whether the whole cell is a number to strtod (finite or not).
bool ParsesAsNumber(const std::string& text) {
  if (text.empty()) return false;
  char* end = nullptr;
  ::strtod_l(text.c_str(), &end, CLocale());
  return end == text.c_str() + text.size();
}

double ReadNumber(const Source& source, const Record& record, std::size_t cell, const std::string& field) {
  const std::string& text = record.cells[cell];
  if (text.empty()) source.Fail(record.line, field, "is empty; expected a number");
  errno = 0;
  char* end = nullptr;
  const double value = ::strtod_l(text.c_str(), &end, CLocale());
  const int error = errno;
  if (end != text.c_str() + text.size()) source.Fail(record.line, field, "must be a number, got " + Quote(text));
  if (!std::isfinite(value)) {
    source.Fail(record.line, field,
                (error == ERANGE ? "is out of the range of a double, got " : "must be a finite number, got ") +
                    Quote(text));
  }
  // Subnormal values come back with ERANGE too and are kept: the writer writes them and they must round-trip.
  if (error == ERANGE && value == 0.0) {
    source.Fail(record.line, field, "is too small for a double (it would read as 0), got " + Quote(text));
  }
  return value;
}

int ReadInteger(const Source& source, const Record& record, std::size_t cell, const std::string& field) {
  const std::string& text = record.cells[cell];
  if (text.empty()) source.Fail(record.line, field, "is empty; expected an integer");
  int value = 0;
  const char* last = text.data() + text.size();
  const std::from_chars_result result = std::from_chars(text.data(), last, value);
  if (result.ec == std::errc::result_out_of_range) source.Fail(record.line, field, "is out of range, got " + Quote(text));
  if (result.ec != std::errc() || result.ptr != last) {
    source.Fail(record.line, field, "must be an integer, got " + Quote(text));
  }
  return value;
}

// What makes a name unusable in a file, or "": the reader trims cells and splits them at commas.
std::string NameProblem(const std::string& name) {
  if (name.empty()) return "is empty";
  if (name.find(',') != std::string::npos) return "contains a comma, which would split the cell";
  for (const char c : name) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) return "contains a control character (a tab or line break, ...)";
  }
  if (name.front() == ' ' || name.back() == ' ') return "starts or ends with a space, which the reader would drop";
  return "";
}

std::string ReadName(const Source& source, const Record& record, std::size_t cell, const std::string& field) {
  const std::string& text = record.cells[cell];
  const std::string problem = NameProblem(text);
  if (!problem.empty()) source.Fail(record.line, field, "must be a name, but " + problem);
  return text;
}

// A reference to a placement defined above, 1-based in the file; returns the 0-based index.
int ReadPlacementReference(const Source& source, const Record& record, std::size_t cell, const std::string& field,
                           std::size_t placement_count) {
  const int index = ReadInteger(source, record, cell, field);
  if (index < 1 || static_cast<std::size_t>(index) > placement_count) {
    source.Fail(record.line, field,
                "is " + record.cells[cell] +
                    (placement_count == 0   ? std::string(", but no placement is defined above")
                     : placement_count == 1 ? std::string(", but only placement 1 is defined above")
                                            : ", but only placements 1 to " + std::to_string(placement_count) +
                                                  " are defined above") +
                    " (a placement row comes before the rows that refer to it)");
  }
  return index - 1;
}

// ---------------------------------------------------------------------------------------------------------------
// Tables: a record type, its columns, and a header line naming them that must come once before the rows.

struct Table {
  std::string record;
  std::vector<std::string> columns;  // after the record type
  // Rows start with a number, so a line of this type whose second cell is a word is a header (perhaps of another
  // version of the format). Otherwise only a second cell equal to the first column name makes a header.
  bool numeric_first = true;
};

const Table kPlacementTable = {
    "placement",
    {"index", "name", "x_m", "y_m", "z_m", "roll_rad", "pitch_rad", "yaw_rad", "pitch_m", "steps", "step_x_m",
     "step_y_m", "step_z_m", "standoff_m", "camera_roll_rad", "camera_tilt_y_rad", "camera_tilt_x_rad",
     "pivot_step"}};
const Table kPivotTurnTable = {"pivot_turn", {"placement", "turn", "roll_rad", "tilt_x_rad", "tilt_y_rad"}};
const Table kRulerTable = {"ruler",
                           {"placement", "step", "graduation", "q1_rad", "q2_rad", "q3_rad", "q4_rad", "q5_rad",
                            "q6_rad", "offset_x_m", "offset_y_m", "offset_z_m"}};
const Table kAbsoluteTable = {"absolute",
                              {"q1_rad", "q2_rad", "q3_rad", "q4_rad", "q5_rad", "q6_rad", "x_m", "y_m", "z_m",
                               "has_orientation", "roll_rad", "pitch_rad", "yaw_rad"}};
const Table kDeviationTable = {"deviation", {"parameter", "value"}, false};
const Table kRulerPoseTable = {"ruler_pose", {"placement", "x_m", "y_m", "z_m", "roll_rad", "pitch_rad", "yaw_rad"}};

std::string HeaderText(const Table& table) { return table.record + "," + Join(table.columns); }

// How many cells of a header name a joint angle (q1_rad, q7_deg, ...).
int JointColumns(const std::vector<std::string>& cells) {
  int count = 0;
  for (const std::string& cell : cells) {
    if (cell.size() >= 2 && cell[0] == 'q' && std::isdigit(static_cast<unsigned char>(cell[1]))) ++count;
  }
  return count;
}

class TableReader {
 public:
  TableReader(const Source& source, const Table& table, const char* format)
      : source_(source), table_(table), format_(format) {}

  // Takes a line of this table's record type: true for the header (checked), false for a row of the right length.
  bool Take(const Record& record) {
    const std::vector<std::string>& cells = record.cells;
    // Once the header has been read, a word where a number belongs is a bad row, not a second header.
    const bool header = cells.size() >= 2 &&
                        (cells[1] == table_.columns[0] ||
                         (table_.numeric_first && header_line_ == 0 && !cells[1].empty() &&
                          std::isalpha(static_cast<unsigned char>(cells[1][0])) && !ParsesAsNumber(cells[1])));
    if (header) {
      if (header_line_ != 0) {
        Fail(record, table_.record,
             "the table's header line appears twice (first on line " + std::to_string(header_line_) + ")");
      }
      CheckHeader(record);
      header_line_ = record.line;
      return true;
    }
    if (header_line_ == 0) {
      Fail(record, table_.record, "a row before the table's header line, which must read '" + HeaderText(table_) + "'");
    }
    const std::size_t expected = table_.columns.size() + 1;
    if (cells.size() < expected) {
      Fail(record, Field(cells.size()),
           "missing: the row has " + std::to_string(cells.size() - 1) + " values, the table " +
               std::to_string(table_.columns.size()) + " columns");
    }
    if (cells.size() > expected) {
      Fail(record, table_.record,
           "the row has " + std::to_string(cells.size() - 1) + " values, the table only " +
               std::to_string(table_.columns.size()) + " columns (the last is " + table_.columns.back() + ")");
    }
    ++rows_;
    return false;
  }

  // "ruler.q3_rad" for cell 6 of a ruler row.
  std::string Field(std::size_t cell) const { return table_.record + "." + table_.columns[cell - 1]; }

  double Number(const Record& record, std::size_t cell) const {
    return ReadNumber(source_, record, cell, Field(cell));
  }
  int Integer(const Record& record, std::size_t cell) const { return ReadInteger(source_, record, cell, Field(cell)); }
  std::string Name(const Record& record, std::size_t cell) const {
    return ReadName(source_, record, cell, Field(cell));
  }
  std::array<double, 3> Three(const Record& record, std::size_t first) const {
    return {Number(record, first), Number(record, first + 1), Number(record, first + 2)};
  }
  RigidTransformParameters Transform(const Record& record, std::size_t first) const {
    RigidTransformParameters t;
    t.x = Number(record, first);
    t.y = Number(record, first + 1);
    t.z = Number(record, first + 2);
    t.roll = Number(record, first + 3);
    t.pitch = Number(record, first + 4);
    t.yaw = Number(record, first + 5);
    return t;
  }

  [[noreturn]] void Fail(const Record& record, const std::string& field, const std::string& problem) const {
    source_.Fail(record.line, field, problem);
  }

  // A file without this table's header line (one without rows too: the header says which version wrote it).
  void RequireHeader(int line) const {
    if (header_line_ == 0) {
      source_.Fail(line, table_.record,
                   "the table's header line is missing; every file has it, even with no rows: '" +
                       HeaderText(table_) + "'");
    }
  }

  int rows() const { return rows_; }

 private:
  void CheckHeader(const Record& record) const {
    std::vector<std::string> expected = table_.columns;
    expected.insert(expected.begin(), table_.record);
    const std::vector<std::string>& cells = record.cells;
    if (cells == expected) return;
    const std::string must = "; the header of " + std::string(format_) + " reads '" + HeaderText(table_) + "'";
    const int expected_joints = JointColumns(expected);
    const int joints = JointColumns(cells);
    if (expected_joints > 0 && joints != expected_joints) {
      Fail(record, table_.record,
           "the header has " + std::to_string(joints) + " joint columns; rmc campaigns are for " +
               std::to_string(kJoints) + "-joint arms" + must);
    }
    std::size_t i = 1;
    while (i < cells.size() && i < expected.size() && cells[i] == expected[i]) ++i;
    if (i < cells.size() && i < expected.size()) {
      Fail(record, table_.record,
           "header column " + std::to_string(i + 1) + " is " + Quote(cells[i]) + " where " + format_ + " has '" +
               expected[i] + "' (a file of another version?)" + must);
    }
    Fail(record, table_.record,
         "the header has " + std::to_string(cells.size() - 1) + " columns where " + format_ + " has " +
             std::to_string(expected.size() - 1) + must);
  }

  const Source& source_;
  const Table& table_;
  const char* format_;
  int header_line_ = 0;
  int rows_ = 0;
};

// ---------------------------------------------------------------------------------------------------------------
// Lines common to both files.

struct FileKind {
  const char* format;
  const char* noun;  // "campaign file"
  const char* other_format;
  const char* other_noun;
  const char* end_line;  // the form of the end line, for messages
};

const FileKind kCampaignKind = {kCampaignFormat, "campaign file", kTruthFormat, "truth file",
                                "end,ruler_rows,N,absolute_rows,N,pivot_turn_rows,N"};
const FileKind kTruthKind = {kTruthFormat, "truth file", kCampaignFormat, "campaign file",
                             "end,deviations,N,ruler_poses,N"};

// Reads the first record, which must be the format line of `kind`.
void ReadFormat(const Source& source, RecordReader* reader, Record* record, const FileKind& kind) {
  const std::string expected = std::string("format,") + kind.format;
  if (!reader->Next(record)) {
    source.Fail(std::max(1, reader->line()), "format",
                std::string("the file is empty or only comments (an empty file is often a truncated one); a ") +
                    kind.noun + " starts with '" + expected + "' and ends with '" + kind.end_line + "'");
  }
  if (!record->terminated) {
    source.Fail(record->line, record->cells[0], "truncated: the file ends in the middle of its first line");
  }
  const std::vector<std::string>& cells = record->cells;
  if (cells[0] != "format") {
    source.Fail(record->line, "format",
                "missing: a " + std::string(kind.noun) + " starts with '" + expected + "', got " + Quote(Join(cells)));
  }
  if (cells.size() != 2) source.Fail(record->line, "format", "must read '" + expected + "', got " + Quote(Join(cells)));
  if (cells[1] == kind.other_format) {
    source.Fail(record->line, "format",
                "is " + Quote(cells[1]) + ": this is a " + kind.other_noun + ", not a " + kind.noun + " (" +
                    kind.format + ")");
  }
  if (cells[1] != kind.format) {
    source.Fail(record->line, "format",
                "is " + Quote(cells[1]) + "; this version of rmc reads " + kind.format + " (a file of another version?)");
  }
}

std::string ReadRobotLine(const Source& source, const Record& record, int* seen_line) {
  if (*seen_line != 0) source.Fail(record.line, "robot", "appears twice (first on line " + std::to_string(*seen_line) + ")");
  if (record.cells.size() != 2) {
    source.Fail(record.line, "robot", "must read 'robot,NAME', got " + std::to_string(record.cells.size()) + " cells");
  }
  *seen_line = record.line;
  return ReadName(source, record, 1, "robot");
}

// The end line: fixed keys, each followed by the count of rows the writer wrote.
void ReadEnd(const Source& source, const Record& record, const FileKind& kind,
             const std::vector<std::pair<std::string, int>>& counts) {
  const std::vector<std::string>& cells = record.cells;
  if (cells.size() != 1 + 2 * counts.size()) {
    source.Fail(record.line, "end", std::string("must read '") + kind.end_line + "', got " + Quote(Join(cells)));
  }
  for (std::size_t k = 0; k < counts.size(); ++k) {
    const std::string& key = cells[1 + 2 * k];
    if (key != counts[k].first) {
      source.Fail(record.line, "end",
                  "key " + std::to_string(k + 1) + " is " + Quote(key) + " where '" + counts[k].first +
                      "' belongs; the end line reads '" + kind.end_line + "'");
    }
  }
  for (std::size_t k = 0; k < counts.size(); ++k) {
    const std::string field = "end." + counts[k].first;
    const int written = ReadInteger(source, record, 2 + 2 * k, field);
    if (written != counts[k].second) {
      source.Fail(record.line, field,
                  "is " + std::to_string(written) + ", but the file has " + std::to_string(counts[k].second) +
                      " such rows: rows were lost (or added) after the file was written");
    }
  }
}

// Reads the records after the format line: `take` handles each one and returns false for an unknown record type;
// then the end line, which must be the last. Returns the end line's number.
template <typename Take, typename Counts>
int ReadBody(const Source& source, RecordReader* reader, const FileKind& kind, const std::string& known_types,
             Take take, Counts counts) {
  Record record;
  int end_line = 0;
  while (reader->Next(&record)) {
    const std::string& type = record.cells[0];
    if (end_line != 0) {
      source.Fail(record.line, type,
                  "comes after the end line (line " + std::to_string(end_line) + "), which must be the last line");
    }
    if (type == "end") {
      end_line = record.line;
      try {
        ReadEnd(source, record, kind, counts());
      } catch (const CampaignFileError& error) {
        if (record.terminated) throw;
        throw CampaignFileError(std::string(error.what()) + " (the file ends without a newline here: truncated?)");
      }
      continue;
    }
    if (!record.terminated) {
      source.Fail(record.line, type,
                  std::string("truncated: the file ends in the middle of this line, before its end line '") +
                      kind.end_line + "'");
    }
    if (type == "format") source.Fail(record.line, "format", "appears twice; the format line is the first line");
    if (!take(record)) {
      source.Fail(record.line, "(record)",
                  "unknown record type " + Quote(type) + "; a " + kind.noun + " has " + known_types);
    }
  }
  if (end_line == 0) {
    source.Fail(std::max(1, reader->line()), "end",
                "truncated: no end line; the file stops after line " + std::to_string(reader->line()) +
                    " without '" + kind.end_line + "'");
  }
  return end_line;
}

// ---------------------------------------------------------------------------------------------------------------
// Campaign files.

struct NoiseKey {
  const char* name;
  double NoiseModel::*member;
};

const NoiseKey kNoiseKeys[] = {{"offset_xy_m", &NoiseModel::offset_xy_m},
                               {"offset_z_m", &NoiseModel::offset_z_m},
                               {"absolute_position_m", &NoiseModel::absolute_position_m},
                               {"absolute_orientation_rad", &NoiseModel::absolute_orientation_rad},
                               {"joint_repeatability_rad", &NoiseModel::joint_repeatability_rad}};

std::string NoiseKeyList() {
  std::string out;
  for (const NoiseKey& key : kNoiseKeys) out += (out.empty() ? "" : ", ") + std::string(key.name);
  return out;
}

NoiseModel ReadNoise(const Source& source, const Record& record) {
  NoiseModel noise;
  const std::vector<std::string>& cells = record.cells;
  std::set<std::string> seen;
  for (std::size_t i = 1; i < cells.size(); i += 2) {
    const std::string& key = cells[i];
    const NoiseKey* found = nullptr;
    for (const NoiseKey& known : kNoiseKeys) {
      if (key == known.name) found = &known;
    }
    if (found == nullptr) {
      source.Fail(record.line, "noise",
                  "unknown key " + Quote(key) + "; the noise line gives key,value pairs of " + NoiseKeyList());
    }
    const std::string field = "noise." + key;
    if (!seen.insert(key).second) source.Fail(record.line, field, "appears twice");
    if (i + 1 >= cells.size()) source.Fail(record.line, field, "has no value");
    const double value = ReadNumber(source, record, i + 1, field);
    if (value < 0.0) {
      source.Fail(record.line, field, "must be 0 or more (a standard deviation), got " + Quote(cells[i + 1]));
    }
    noise.*(found->member) = value;
  }
  for (const NoiseKey& key : kNoiseKeys) {
    if (seen.count(key.name) == 0) {
      source.Fail(record.line, std::string("noise.") + key.name, "missing; the noise line gives all of " + NoiseKeyList());
    }
  }
  return noise;
}

RulerPlacement ReadPlacement(const TableReader& table, const Record& record, std::size_t defined) {
  const int index = table.Integer(record, 1);
  if (index < 1 || static_cast<std::size_t>(index) != defined + 1) {
    table.Fail(record, table.Field(1),
               "is " + record.cells[1] + " where " + std::to_string(defined + 1) +
                   " belongs: placements are numbered 1, 2, 3, ... in the order of the file");
  }
  RulerPlacement placement;
  placement.name = table.Name(record, 2);
  placement.nominal_pose = table.Transform(record, 3);
  placement.pitch_m = table.Number(record, 9);
  if (!(placement.pitch_m > 0.0)) table.Fail(record, table.Field(9), "must be positive, got " + Quote(record.cells[9]));
  placement.steps = table.Integer(record, 10);
  if (placement.steps < 0) table.Fail(record, table.Field(10), "must be 0 or more, got " + Quote(record.cells[10]));
  placement.step_m = table.Three(record, 11);
  placement.standoff_m = table.Number(record, 14);
  if (!(placement.standoff_m > 0.0)) {
    table.Fail(record, table.Field(14), "must be positive, got " + Quote(record.cells[14]));
  }
  placement.camera_roll_rad = table.Number(record, 15);
  placement.camera_tilt_y_rad = table.Number(record, 16);
  placement.camera_tilt_x_rad = table.Number(record, 17);
  placement.pivot_step = table.Integer(record, 18);
  if (placement.pivot_step < 0 || placement.pivot_step > placement.steps) {
    table.Fail(record, table.Field(18),
               "must be a step of the line, 0 to " + std::to_string(placement.steps) + " (steps), got " +
                   Quote(record.cells[18]));
  }
  return placement;
}

void ReadPivotTurn(const Source& source, const TableReader& table, const Record& record,
                   std::vector<RulerPlacement>* placements) {
  const int p = ReadPlacementReference(source, record, 1, table.Field(1), placements->size());
  std::vector<std::array<double, 3>>& turns = (*placements)[p].pivot_turns_rad;
  const int turn = table.Integer(record, 2);
  if (turn < 1 || static_cast<std::size_t>(turn) != turns.size() + 1) {
    table.Fail(record, table.Field(2),
               "is " + record.cells[2] + " where " + std::to_string(turns.size() + 1) +
                   " belongs: the turns of placement " + std::to_string(p + 1) +
                   " are numbered 1, 2, 3, ... in the order of the file");
  }
  turns.push_back(table.Three(record, 3));
}

JointVector ReadJoints(const TableReader& table, const Record& record, std::size_t first) {
  JointVector q{};
  for (int j = 0; j < kJoints; ++j) q[j] = table.Number(record, first + j);
  return q;
}

// Where each placement's ruler rows stand, for the checks that need them all.
struct RulerBookkeeping {
  std::map<std::pair<int, int>, int> line_of_step;  // (placement, step) -> line
  std::vector<int> first_line;                      // per placement, 0 without rows
  std::vector<bool> has_reference;                  // per placement: a step 0 row
};

// What the measurement head can measure (docs/formats.md, "Physical bounds"). The campaign file knows the head
// only through the placement: its graduation pitch, the standoff it was taught at and the steps it commanded.
// - The displacement sensor's distance t: above 0 (the camera is in front of the ruler) and at most twice the
//   farthest distance the placement commands, standoff + steps * |step_z|: a sensor's range is centred on the
//   standoff it is used at (the lab's: 40 to 60 mm for 50 mm), and a tilt of up to 60 deg at most doubles the
//   distance a rise step adds.
// - The across offset: the edge is in the image, whose field of view on the ruler reaches at most t on either side
//   of the axis (a lens within 45 deg of its axis; the lab's camera sees +-6.4 mm at 50 mm).
// - The along offset: measured from the graduation nearest the image centre, or one tracked from the image before,
//   in view: at most half a pitch plus that field of view.
void CheckOffsets(const TableReader& table, const Record& record, std::size_t first, const RulerPlacement& placement,
                  const std::array<double, 3>& offset) {
  const double farthest_m = placement.standoff_m + placement.steps * std::abs(placement.step_m[2]);
  const double distance_bound_m = 2.0 * farthest_m;
  const auto fail = [&](std::size_t axis, const std::string& bound) {
    table.Fail(record, table.Field(first + axis),
               "is " + record.cells[first + axis] + " m, beyond what the measurement head can measure: " + bound +
                   " (docs/formats.md, \"Physical bounds\")");
  };
  const double t = offset[2];
  if (!(t > 0.0 && t <= distance_bound_m)) {
    fail(2, "the displacement sensor reads above 0 and at most twice the placement's farthest distance, 2 * (" +
                text_files::FormatNumber(placement.standoff_m) + " + " + std::to_string(placement.steps) + " * " +
                text_files::FormatNumber(std::abs(placement.step_m[2])) + ") = " +
                text_files::FormatNumber(distance_bound_m) + " m");
  }
  const std::string view = "a field of view of at most the sensor's distance (" + record.cells[first + 2] +
                           " m) on either side of the optical axis";
  if (!(std::abs(offset[1]) <= t)) fail(1, "the edge is in the image, " + view);
  const double along_bound_m = placement.pitch_m / 2.0 + t;
  if (!(std::abs(offset[0]) <= along_bound_m)) {
    fail(0, "the graduation is in view: at most half a pitch (" + text_files::FormatNumber(placement.pitch_m / 2.0) +
                " m) plus " + view);
  }
}

RulerObservation ReadRulerRow(const Source& source, const TableReader& table, const Record& record,
                              const std::vector<RulerPlacement>& placements, RulerBookkeeping* book) {
  const std::size_t placement_count = placements.size();
  RulerObservation observation;
  observation.placement = ReadPlacementReference(source, record, 1, table.Field(1), placement_count);
  observation.step = table.Integer(record, 2);
  if (observation.step < 0) {
    table.Fail(record, table.Field(2), "must be 0 or more (0 is the reference image), got " + Quote(record.cells[2]));
  }
  const auto [it, inserted] = book->line_of_step.emplace(std::make_pair(observation.placement, observation.step),
                                                         record.line);
  if (!inserted) {
    table.Fail(record, table.Field(2),
               "placement " + std::to_string(observation.placement + 1) + " step " + record.cells[2] +
                   " appears twice (first on line " + std::to_string(it->second) + ")");
  }
  observation.graduation = table.Integer(record, 3);
  observation.q = ReadJoints(table, record, 4);
  observation.offset_m = table.Three(record, 4 + kJoints);
  CheckOffsets(table, record, 4 + kJoints, placements[observation.placement], observation.offset_m);
  book->first_line.resize(placement_count, 0);
  book->has_reference.resize(placement_count, false);
  if (book->first_line[observation.placement] == 0) book->first_line[observation.placement] = record.line;
  if (observation.step == 0) book->has_reference[observation.placement] = true;
  return observation;
}

AbsoluteObservation ReadAbsoluteRow(const TableReader& table, const Record& record) {
  AbsoluteObservation observation;
  observation.q = ReadJoints(table, record, 1);
  observation.position_m = table.Three(record, 1 + kJoints);
  const std::size_t flag = 4 + kJoints;
  const std::string& text = record.cells[flag];
  if (text != "0" && text != "1") table.Fail(record, table.Field(flag), "must be 0 or 1, got " + Quote(text));
  observation.has_orientation = text == "1";
  observation.rpy_rad = table.Three(record, flag + 1);
  return observation;
}

// The campaign against the robot it was taken with: the robot line names it, it has the campaign's six joints, and
// every joint angle lies within its limits widened by kJointLimitMarginRad (input_bounds.h). After the whole file
// has been read, so that a campaign of another robot is told so rather than its first angle beyond a limit.
void CheckAgainstRobot(const Source& source, const Campaign& campaign, const RobotModel& robot, int robot_line,
                       const std::vector<int>& ruler_lines, const std::vector<int>& absolute_lines) {
  if (campaign.robot_name != robot.name) {
    source.Fail(robot_line, "robot",
                "is '" + campaign.robot_name + "', but the robot file is of robot '" + robot.name +
                    "': the campaign was taken with another robot");
  }
  if (robot.num_joints() != kJoints) {
    source.Fail(robot_line, "robot",
                "robot '" + robot.name + "' has " + std::to_string(robot.num_joints()) + " joints; rmc campaigns are for " +
                    std::to_string(kJoints) + "-joint arms");
  }
  const auto check = [&](const char* table, int line, const JointVector& q) {
    for (int j = 0; j < kJoints; ++j) {
      const std::string problem = JointAngleProblem(robot, j, q[j]);
      if (!problem.empty()) source.Fail(line, std::string(table) + ".q" + std::to_string(j + 1) + "_rad", problem);
    }
  };
  for (std::size_t k = 0; k < campaign.ruler.size(); ++k) check("ruler", ruler_lines[k], campaign.ruler[k].q);
  for (std::size_t k = 0; k < campaign.absolute.size(); ++k) {
    check("absolute", absolute_lines[k], campaign.absolute[k].q);
  }
}

// robot: the robot the campaign was taken with, checked by CheckAgainstRobot; nullptr for the file alone.
Campaign ReadCampaign(const std::string& text, const std::string& source_name, const RobotModel* robot) {
  const Source source(source_name);
  RecordReader reader(text);
  Record first;
  ReadFormat(source, &reader, &first, kCampaignKind);

  Campaign campaign;
  TableReader placements(source, kPlacementTable, kCampaignFormat);
  TableReader pivot_turns(source, kPivotTurnTable, kCampaignFormat);
  TableReader ruler(source, kRulerTable, kCampaignFormat);
  TableReader absolute(source, kAbsoluteTable, kCampaignFormat);
  RulerBookkeeping book;
  int robot_line = 0;
  int noise_line = 0;
  std::vector<int> ruler_lines;  // the line of each row, for CheckAgainstRobot
  std::vector<int> absolute_lines;

  const auto take = [&](const Record& record) {
    const std::string& type = record.cells[0];
    if (type == "robot") {
      campaign.robot_name = ReadRobotLine(source, record, &robot_line);
    } else if (type == "noise") {
      if (noise_line != 0) {
        source.Fail(record.line, "noise", "appears twice (first on line " + std::to_string(noise_line) + ")");
      }
      noise_line = record.line;
      campaign.noise = ReadNoise(source, record);
    } else if (type == kPlacementTable.record) {
      if (!placements.Take(record)) {
        campaign.placements.push_back(ReadPlacement(placements, record, campaign.placements.size()));
      }
    } else if (type == kPivotTurnTable.record) {
      if (!pivot_turns.Take(record)) ReadPivotTurn(source, pivot_turns, record, &campaign.placements);
    } else if (type == kRulerTable.record) {
      if (!ruler.Take(record)) {
        campaign.ruler.push_back(ReadRulerRow(source, ruler, record, campaign.placements, &book));
        ruler_lines.push_back(record.line);
      }
    } else if (type == kAbsoluteTable.record) {
      if (!absolute.Take(record)) {
        campaign.absolute.push_back(ReadAbsoluteRow(absolute, record));
        absolute_lines.push_back(record.line);
      }
    } else {
      return false;
    }
    return true;
  };
  const auto counts = [&]() -> std::vector<std::pair<std::string, int>> {
    return {{"ruler_rows", ruler.rows()}, {"absolute_rows", absolute.rows()}, {"pivot_turn_rows", pivot_turns.rows()}};
  };
  const int end_line =
      ReadBody(source, &reader, kCampaignKind,
               "format, robot, noise, placement, pivot_turn, ruler, absolute and end lines", take, counts);

  if (robot_line == 0) source.Fail(end_line, "robot", "missing; a campaign file names its robot: 'robot,NAME'");
  if (noise_line == 0) {
    source.Fail(end_line, "noise", "missing; a campaign file has a line 'noise,KEY,VALUE,...' with " + NoiseKeyList());
  }
  for (const TableReader* table : {&placements, &pivot_turns, &ruler, &absolute}) table->RequireHeader(end_line);
  for (std::size_t p = 0; p < book.first_line.size(); ++p) {
    if (book.first_line[p] != 0 && !book.has_reference[p]) {
      source.Fail(book.first_line[p], "ruler.step",
                  "placement " + std::to_string(p + 1) +
                      " has rows but none with step 0, the reference image its steps are measured from");
    }
  }
  if (robot != nullptr) CheckAgainstRobot(source, campaign, *robot, robot_line, ruler_lines, absolute_lines);
  return campaign;
}

// ---------------------------------------------------------------------------------------------------------------
// Truth files.

CampaignTruth ReadTruth(const std::string& text, const std::string& source_name) {
  const Source source(source_name);
  RecordReader reader(text);
  Record first;
  ReadFormat(source, &reader, &first, kTruthKind);

  CampaignTruth truth;
  TableReader deviations(source, kDeviationTable, kTruthFormat);
  TableReader poses(source, kRulerPoseTable, kTruthFormat);
  std::map<std::string, int> line_of_parameter;
  int robot_line = 0;

  const auto take = [&](const Record& record) {
    const std::string& type = record.cells[0];
    if (type == "robot") {
      truth.robot_name = ReadRobotLine(source, record, &robot_line);
    } else if (type == kDeviationTable.record) {
      if (deviations.Take(record)) return true;
      Deviation deviation;
      deviation.parameter = deviations.Name(record, 1);
      const auto [it, inserted] = line_of_parameter.emplace(deviation.parameter, record.line);
      if (!inserted) {
        deviations.Fail(record, deviations.Field(1),
                        Quote(deviation.parameter) + " appears twice (first on line " + std::to_string(it->second) +
                            ")");
      }
      deviation.value = deviations.Number(record, 2);
      truth.deviations.push_back(deviation);
    } else if (type == kRulerPoseTable.record) {
      if (poses.Take(record)) return true;
      const int placement = poses.Integer(record, 1);
      if (placement < 1 || static_cast<std::size_t>(placement) != truth.ruler_poses.size() + 1) {
        poses.Fail(record, poses.Field(1),
                   "is " + record.cells[1] + " where " + std::to_string(truth.ruler_poses.size() + 1) +
                       " belongs: one pose per placement, numbered 1, 2, 3, ... in placement order");
      }
      truth.ruler_poses.push_back(poses.Transform(record, 2));
    } else {
      return false;
    }
    return true;
  };
  const auto counts = [&]() -> std::vector<std::pair<std::string, int>> {
    return {{"deviations", deviations.rows()}, {"ruler_poses", poses.rows()}};
  };
  const int end_line =
      ReadBody(source, &reader, kTruthKind, "format, robot, deviation, ruler_pose and end lines", take, counts);
  if (robot_line == 0) source.Fail(end_line, "robot", "missing; a truth file names its robot: 'robot,NAME'");
  deviations.RequireHeader(end_line);
  poses.RequireHeader(end_line);
  return truth;
}

// ---------------------------------------------------------------------------------------------------------------
// Writing.

// The shortest decimal text that reads back as exactly `value` (at most 17 significant digits).
void AppendNumber(std::string* out, double value) {
  out->push_back(',');
  *out += text_files::FormatNumber(value);
}

void AppendInteger(std::string* out, long long value) {
  out->push_back(',');
  *out += std::to_string(value);
}

void AppendName(std::string* out, const std::string& name) {
  out->push_back(',');
  *out += name;
}

void CheckName(const char* function, const std::string& what, const std::string& name) {
  const std::string problem = NameProblem(name);
  if (!problem.empty()) {
    throw std::invalid_argument(std::string(function) + ": " + what + " " + Quote(name) + " " + problem +
                                "; names in rmc files must not be empty nor contain commas or line breaks");
  }
}

// The writers unpack every structure with a structured binding, which must name each member: a field added to one
// of them stops the build here until the file format holds it, instead of being silently left out of the files.

void AppendTransform(std::string* out, const RigidTransformParameters& transform) {
  const auto& [x, y, z, roll, pitch, yaw] = transform;
  for (double value : {x, y, z, roll, pitch, yaw}) AppendNumber(out, value);
}

void AppendNoise(std::string* out, const NoiseModel& noise) {
  const auto& [offset_xy_m, offset_z_m, absolute_position_m, absolute_orientation_rad, joint_repeatability_rad] = noise;
  static_assert(sizeof kNoiseKeys / sizeof kNoiseKeys[0] == 5, "kNoiseKeys names every member of NoiseModel");
  static_cast<void>(offset_xy_m);  // written through kNoiseKeys, which the reader shares
  static_cast<void>(offset_z_m);
  static_cast<void>(absolute_position_m);
  static_cast<void>(absolute_orientation_rad);
  static_cast<void>(joint_repeatability_rad);
  *out += "noise";
  for (const NoiseKey& key : kNoiseKeys) {
    AppendName(out, key.name);
    AppendNumber(out, noise.*(key.member));
  }
  *out += "\n";
}

void AppendPlacement(std::string* out, std::size_t index, const RulerPlacement& placement) {
  const auto& [name, nominal_pose, pitch_m, steps, step_m, standoff_m, camera_roll_rad, camera_tilt_y_rad,
               camera_tilt_x_rad, pivot_turns_rad, pivot_step] = placement;
  static_cast<void>(pivot_turns_rad);  // a table of its own: AppendPivotTurns
  *out += kPlacementTable.record;
  AppendInteger(out, static_cast<long long>(index) + 1);
  AppendName(out, name);
  AppendTransform(out, nominal_pose);
  AppendNumber(out, pitch_m);
  AppendInteger(out, steps);
  for (double value : step_m) AppendNumber(out, value);
  for (double value : {standoff_m, camera_roll_rad, camera_tilt_y_rad, camera_tilt_x_rad}) AppendNumber(out, value);
  AppendInteger(out, pivot_step);
  *out += "\n";
}

// Returns the number of rows written.
std::size_t AppendPivotTurns(std::string* out, std::size_t index, const RulerPlacement& placement) {
  const std::vector<std::array<double, 3>>& turns = placement.pivot_turns_rad;
  for (std::size_t k = 0; k < turns.size(); ++k) {
    const auto& [roll, tilt_x, tilt_y] = turns[k];
    *out += kPivotTurnTable.record;
    AppendInteger(out, static_cast<long long>(index) + 1);
    AppendInteger(out, static_cast<long long>(k) + 1);
    for (double value : {roll, tilt_x, tilt_y}) AppendNumber(out, value);
    *out += "\n";
  }
  return turns.size();
}

void AppendRulerRow(std::string* out, const RulerObservation& observation) {
  const auto& [placement, step, graduation, q, offset_m] = observation;
  *out += kRulerTable.record;
  AppendInteger(out, static_cast<long long>(placement) + 1);
  AppendInteger(out, step);
  AppendInteger(out, graduation);
  for (double value : q) AppendNumber(out, value);
  for (double value : offset_m) AppendNumber(out, value);
  *out += "\n";
}

void AppendAbsoluteRow(std::string* out, const AbsoluteObservation& observation) {
  const auto& [q, position_m, has_orientation, rpy_rad] = observation;
  *out += kAbsoluteTable.record;
  for (double value : q) AppendNumber(out, value);
  for (double value : position_m) AppendNumber(out, value);
  AppendInteger(out, has_orientation ? 1 : 0);
  for (double value : rpy_rad) AppendNumber(out, value);
  *out += "\n";
}

std::string EmitCampaign(const Campaign& campaign) {
  const auto& [robot_name, placements, ruler, absolute, noise] = campaign;
  std::string out;
  out.reserve(512 + 256 * (ruler.size() + absolute.size() + placements.size()));
  out += "# rmc campaign file: SI units (m, rad). Columns are documented in docs/formats.md.\n";
  out += std::string("format,") + kCampaignFormat + "\n";
  out += "robot," + robot_name + "\n";
  AppendNoise(&out, noise);
  out += HeaderText(kPlacementTable) + "\n";
  for (std::size_t p = 0; p < placements.size(); ++p) AppendPlacement(&out, p, placements[p]);
  out += HeaderText(kPivotTurnTable) + "\n";
  std::size_t pivot_turn_rows = 0;
  for (std::size_t p = 0; p < placements.size(); ++p) pivot_turn_rows += AppendPivotTurns(&out, p, placements[p]);
  out += HeaderText(kRulerTable) + "\n";
  for (const RulerObservation& observation : ruler) AppendRulerRow(&out, observation);
  out += HeaderText(kAbsoluteTable) + "\n";
  for (const AbsoluteObservation& observation : absolute) AppendAbsoluteRow(&out, observation);
  out += "end,ruler_rows," + std::to_string(ruler.size()) + ",absolute_rows," + std::to_string(absolute.size()) +
         ",pivot_turn_rows," + std::to_string(pivot_turn_rows) + "\n";
  return out;
}

std::string EmitTruth(const CampaignTruth& truth) {
  const auto& [robot_name, deviations, ruler_poses] = truth;
  std::string out;
  out.reserve(256 + 64 * deviations.size() + 160 * ruler_poses.size());
  out += "# rmc truth file: the deviations and ruler poses a simulation used. SI units.\n";
  out += std::string("format,") + kTruthFormat + "\n";
  out += "robot," + robot_name + "\n";
  out += HeaderText(kDeviationTable) + "\n";
  for (const Deviation& deviation : deviations) {
    const auto& [parameter, value] = deviation;
    out += kDeviationTable.record;
    AppendName(&out, parameter);
    AppendNumber(&out, value);
    out += "\n";
  }
  out += HeaderText(kRulerPoseTable) + "\n";
  for (std::size_t p = 0; p < ruler_poses.size(); ++p) {
    out += kRulerPoseTable.record;
    AppendInteger(&out, static_cast<long long>(p) + 1);
    AppendTransform(&out, ruler_poses[p]);
    out += "\n";
  }
  out += "end,deviations," + std::to_string(deviations.size()) + ",ruler_poses," +
         std::to_string(ruler_poses.size()) + "\n";
  return out;
}

// ---------------------------------------------------------------------------------------------------------------
// Files.

std::string ReadWholeFile(const std::string& path, const char* noun) {
  try {
    return text_files::ReadWholeFile(path, noun, kMaxFileBytes);
  } catch (const text_files::FileReadError& error) {
    Source(path).Fail(1, "(file)", error.what());
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------------
// The API.

Campaign ParseCampaign(const std::string& text, const std::string& source_name) {
  return ReadCampaign(text, source_name, nullptr);
}

Campaign LoadCampaignFile(const std::string& path) {
  return ParseCampaign(ReadWholeFile(path, "campaign file"), path);
}

Campaign ParseCampaign(const std::string& text, const std::string& source_name, const RobotModel& robot) {
  return ReadCampaign(text, source_name, &robot);
}

Campaign LoadCampaignFile(const std::string& path, const RobotModel& robot) {
  return ParseCampaign(ReadWholeFile(path, "campaign file"), path, robot);
}

std::string CampaignToText(const Campaign& campaign) {
  constexpr char kFunction[] = "CampaignToText";
  CheckName(kFunction, "robot name", campaign.robot_name);
  for (std::size_t p = 0; p < campaign.placements.size(); ++p) {
    CheckName(kFunction, "placement " + std::to_string(p + 1) + " name", campaign.placements[p].name);
  }
  std::string text = EmitCampaign(campaign);
  // Everything else the reader checks (finite values, references, steps): a file that would not load is never
  // written.
  try {
    ReadCampaign(text, "(written text)", nullptr);
  } catch (const CampaignFileError& error) {
    throw std::invalid_argument(std::string(kFunction) + ": the campaign would not load again: " + error.what());
  }
  return text;
}

void SaveCampaignFile(const Campaign& campaign, const std::string& path) {
  std::string text;
  try {
    text = CampaignToText(campaign);
  } catch (const std::invalid_argument& error) {
    text_files::FailSave("campaign file", path, error.what());
  }
  text_files::SaveTextAtomically("campaign file", text, path);
}

CampaignTruth ParseTruth(const std::string& text, const std::string& source_name) {
  return ReadTruth(text, source_name);
}

CampaignTruth LoadTruthFile(const std::string& path) { return ParseTruth(ReadWholeFile(path, "truth file"), path); }

std::string TruthToText(const CampaignTruth& truth) {
  constexpr char kFunction[] = "TruthToText";
  CheckName(kFunction, "robot name", truth.robot_name);
  for (std::size_t k = 0; k < truth.deviations.size(); ++k) {
    CheckName(kFunction, "deviation " + std::to_string(k + 1) + " parameter", truth.deviations[k].parameter);
  }
  std::string text = EmitTruth(truth);
  try {
    ReadTruth(text, "(written text)");
  } catch (const CampaignFileError& error) {
    throw std::invalid_argument(std::string(kFunction) + ": the truth would not load again: " + error.what());
  }
  return text;
}

void SaveTruthFile(const CampaignTruth& truth, const std::string& path) {
  std::string text;
  try {
    text = TruthToText(truth);
  } catch (const std::invalid_argument& error) {
    text_files::FailSave("truth file", path, error.what());
  }
  text_files::SaveTextAtomically("truth file", text, path);
}

}  // namespace rmc

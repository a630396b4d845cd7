#include "rmc/exports/pose_csv.h"

#include <charconv>
#include <cmath>
#include <sstream>

#include "text_files.h"

namespace rmc::exports {
namespace {

constexpr double kPi = 3.14159265358979323846;
const char* const kColumns[6] = {"x_mm", "y_mm", "z_mm", "yaw_deg", "pitch_deg", "roll_deg"};

std::string Trimmed(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(" \t") + 1 - first);
}

std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream row(line);
  std::string cell;
  while (std::getline(row, cell, ',')) cells.push_back(Trimmed(cell));
  if (!line.empty() && line.back() == ',') cells.push_back("");
  return cells;
}

[[noreturn]] void Fail(const std::string& source, int line, const std::string& problem) {
  throw PoseCsvError(source + ":" + std::to_string(line) + ": " + problem);
}

// A finite decimal number and nothing else (std::from_chars: independent of the locale, no hex, no "nan").
double Number(const std::string& cell, const std::string& source, int line, const char* column) {
  double value = 0.0;
  const char* end = cell.data() + cell.size();
  const char* start = cell.data() + (!cell.empty() && cell[0] == '+' ? 1 : 0);
  const auto [ptr, ec] = std::from_chars(start, end, value, std::chars_format::general);
  if (cell.empty() || ec != std::errc() || ptr != end || !std::isfinite(value)) {
    Fail(source, line, std::string(column) + ": must be a finite number, got '" + cell + "'");
  }
  return value;
}

}  // namespace

std::vector<PoseRow> ParsePoseCsv(const std::string& text, const std::string& source) {
  std::vector<PoseRow> poses;
  std::stringstream lines(text);
  std::string line;
  int number = 0;
  bool header_seen = false;
  while (std::getline(lines, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (Trimmed(line).empty() || Trimmed(line)[0] == '#') continue;
    const std::vector<std::string> cells = Cells(line);
    if (!header_seen) {
      bool matches = cells.size() == 6;
      for (size_t c = 0; matches && c < 6; ++c) matches = cells[c] == kColumns[c];
      if (!matches) {
        Fail(source, number, "the header must be 'x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg', got '" + line + "'");
      }
      header_seen = true;
      continue;
    }
    if (cells.size() != 6) {
      Fail(source, number, "a pose has 6 values (x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg), this line has " +
                               std::to_string(cells.size()));
    }
    double v[6];
    for (int c = 0; c < 6; ++c) v[c] = Number(cells[c], source, number, kColumns[c]);
    PoseRow row;
    row.line = number;
    // Columns x, y, z, yaw, pitch, roll; RigidTransformParameters holds x, y, z, roll, pitch, yaw.
    row.pose = {v[0] / 1000.0,      v[1] / 1000.0,      v[2] / 1000.0,
                v[5] / 180.0 * kPi, v[4] / 180.0 * kPi, v[3] / 180.0 * kPi};
    poses.push_back(row);
  }
  if (!header_seen) Fail(source, 1, "no header; the file starts with 'x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg'");
  if (poses.empty()) Fail(source, number, "no pose after the header");
  return poses;
}

std::vector<PoseRow> LoadPoseCsv(const std::string& path) {
  const std::string text = text_files::ReadWholeFileOrThrow<PoseCsvError>(path, "pose file", 64u << 20);
  return ParsePoseCsv(text, path);
}

}  // namespace rmc::exports

#include "rmc/core/deviations.h"

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "rmc/core/parameters.h"

namespace rmc {

namespace {

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream row(line);
  std::string cell;
  while (std::getline(row, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

std::string Trim(const std::string& s) {
  const size_t begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  const size_t end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

}  // namespace

std::vector<Deviation> LoadDeviationTable(const std::string& path, const std::string& column, double scale) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  std::string line;
  int line_number = 0;
  int value_column = -1;
  size_t header_size = 0;
  std::vector<Deviation> out;
  while (std::getline(in, line)) {
    ++line_number;
    const std::string trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    const std::vector<std::string> cells = SplitCsv(trimmed);
    const std::string where = path + ":" + std::to_string(line_number) + ": ";
    if (value_column < 0) {
      if (cells.empty() || Trim(cells[0]) != "parameter")
        throw std::runtime_error(where + "the header row must start with 'parameter'");
      for (size_t c = 1; c < cells.size(); ++c) {
        if (Trim(cells[c]) == column) value_column = static_cast<int>(c);
      }
      if (value_column < 0) throw std::runtime_error(where + "no column named '" + column + "'");
      header_size = cells.size();
      continue;
    }
    if (cells.size() != header_size) {
      throw std::runtime_error(where + std::to_string(cells.size()) + " cells, the header has " +
                               std::to_string(header_size));
    }
    const std::string text = Trim(cells[value_column]);
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value)) {
      throw std::runtime_error(where + column + ": '" + text + "' is not a finite number");
    }
    out.push_back({Trim(cells[0]), value * scale});
  }
  if (value_column < 0) throw std::runtime_error(path + ": no header row");
  return out;
}

std::vector<Deviation> RandomDeviations(const RobotModel& model, const RandomDeviationSizes& sizes, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<Deviation> out;
  for (const ParameterInfo& info : DescribeGeometry(model)) {
    if (!info.is_model_parameter) continue;
    const double size = info.unit == ParameterUnit::kMetre ? sizes.length_m : sizes.angle_rad;
    out.push_back({info.name, size * unit(rng)});
  }
  return out;
}

RobotModel ApplyDeviations(const RobotModel& nominal, const std::vector<Deviation>& deviations) {
  std::vector<double> g = PackGeometry(nominal);
  for (const Deviation& deviation : deviations) g[FindGeometryIndex(nominal, deviation.parameter)] += deviation.value;
  RobotModel actual = nominal;
  UnpackGeometry(g, &actual);
  return actual;
}

std::vector<double> GeometryDifference(const RobotModel& actual, const RobotModel& nominal) {
  const std::vector<double> a = PackGeometry(actual);
  const std::vector<double> n = PackGeometry(nominal);
  if (a.size() != n.size()) throw std::invalid_argument("GeometryDifference: robots of different joint counts");
  std::vector<double> out(a.size());
  for (size_t i = 0; i < a.size(); ++i) out[i] = a[i] - n[i];
  return out;
}

}  // namespace rmc

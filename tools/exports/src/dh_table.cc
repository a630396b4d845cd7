#include "rmc/exports/dh_table.h"

#include <charconv>
#include <cstdio>
#include <stdexcept>

#include "rmc/core/convention_conversion.h"
#include "text_files.h"

namespace rmc::exports {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The number in the table's unit with the fewest significant digits that the robot files' conversion (mm / 1000,
// deg / 180 * pi) takes back to exactly `si`: 0.3302 m is 330.2 mm, not the 330.20000000000005 of 0.3302 * 1000.
// So a table's CSV typed into a robot file gives the same doubles.
double InUnit(double si, double scale_to_unit, double (*to_si)(double)) {
  const double direct = si * scale_to_unit;
  for (int digits = 1; digits <= 17; ++digits) {
    char text[64];
    const std::to_chars_result written =
        std::to_chars(text, text + sizeof text, direct, std::chars_format::general, digits);
    double candidate = 0.0;
    std::from_chars(text, written.ptr, candidate);
    if (to_si(candidate) == si) return candidate;
  }
  return direct;
}

double MmToM(double mm) { return mm / 1000.0; }
double DegToRad(double deg) { return deg / 180.0 * kPi; }
double Deg(double rad) { return InUnit(rad, 180.0 / kPi, DegToRad); }
double Mm(double m) { return InUnit(m, 1000.0, MmToM); }

TransformRow TransformRowOf(const RigidTransformParameters& t) {
  return {Mm(t.x), Mm(t.y), Mm(t.z), Deg(t.roll), Deg(t.pitch), Deg(t.yaw)};
}

RobotModel InConvention(const RobotModel& model, Convention convention) {
  if (model.convention == convention) return model;
  return convention == Convention::kModifiedDH ? ToModifiedDH(model) : ToStandardDH(model);
}

// Column headers of the joint table: Craig's indices for modified DH.
std::vector<std::string> JointColumns(const DhTable& table, bool with_units_in_brackets) {
  const bool modified = table.convention == Convention::kModifiedDH;
  auto name = [&](const char* base, const char* unit) {
    return with_units_in_brackets ? std::string(base) + " [" + unit + "]" : std::string(base) + "_" + unit;
  };
  std::vector<std::string> columns = {"joint", "parameterisation"};
  if (modified) {
    columns.push_back(name("alpha(i-1)", "deg"));
    columns.push_back(name("a(i-1)", "mm"));
    if (table.has_beta) columns.push_back(name("beta(i-1)", "deg"));
    columns.push_back(name("theta_offset(i)", "deg"));
    columns.push_back(name("d(i)", "mm"));
  } else {
    columns.push_back(name("theta_offset", "deg"));
    columns.push_back(name("d", "mm"));
    columns.push_back(name("a", "mm"));
    columns.push_back(name("alpha", "deg"));
    if (table.has_beta) columns.push_back(name("beta", "deg"));
  }
  return columns;
}

// The numbers of a row in the order of JointColumns.
std::vector<double> JointValues(const DhTable& table, const DhTableRow& row) {
  if (table.convention == Convention::kModifiedDH) {
    std::vector<double> v = {row.alpha_deg, row.a_mm};
    if (table.has_beta) v.push_back(row.beta_deg);
    v.push_back(row.theta_offset_deg);
    v.push_back(row.d_mm);
    return v;
  }
  std::vector<double> v = {row.theta_offset_deg, row.d_mm, row.a_mm, row.alpha_deg};
  if (table.has_beta) v.push_back(row.beta_deg);
  return v;
}

const char* ParameterisationName(const DhTableRow& row) { return row.hayati ? "hayati" : "dh"; }

std::vector<double> TransformValues(const TransformRow& t) {
  return {t.x_mm, t.y_mm, t.z_mm, t.roll_deg, t.pitch_deg, t.yaw_deg};
}

// The column a unit header's values are printed with: lengths 6 decimals, angles 7.
int DecimalsOf(const std::string& header) { return header.find("mm") != std::string::npos ? 6 : 7; }

std::string Fixed(double value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  std::string out = text;
  // "-0.000000" would look like a sign that means something.
  if (out.find_first_not_of("-0.") == std::string::npos && out[0] == '-') out.erase(0, 1);
  return out;
}

// Right-aligned columns of width max(header, 16).
std::string AlignedRow(const std::vector<std::string>& cells, const std::vector<std::string>& headers) {
  std::string line;
  for (size_t c = 0; c < cells.size(); ++c) {
    const size_t width = c == 0 ? 8 : std::max<size_t>(headers[c].size(), 16) + 2;
    line += std::string(width > cells[c].size() ? width - cells[c].size() : 1, ' ') + cells[c];
  }
  return line + "\n";
}

}  // namespace

DhTable MakeDhTable(const RobotModel& source, Convention convention) {
  const std::string problem = ValidateRobotModel(source);
  if (!problem.empty()) throw std::invalid_argument("robot '" + source.name + "' cannot be tabulated: " + problem);
  const RobotModel model = InConvention(source, convention);
  DhTable table;
  table.robot = model.name;
  table.convention = convention;
  for (int i = 0; i < model.num_joints(); ++i) {
    const Link& link = model.links[i];
    table.rows.push_back({i + 1, link.beta_is_parameter, Deg(link.theta_offset), Mm(link.d), Mm(link.a),
                          Deg(link.alpha), Deg(link.beta)});
    table.has_beta = table.has_beta || link.beta_is_parameter || link.beta != 0.0;
  }
  table.flange_a_mm = Mm(model.flange_a);
  table.flange_alpha_deg = Deg(model.flange_alpha);
  table.base = TransformRowOf(model.base);
  table.tool = TransformRowOf(model.tool);
  return table;
}

std::string DhTableText(const DhTable& table) {
  const bool modified = table.convention == Convention::kModifiedDH;
  std::string text = table.robot + ": " +
                     (modified ? "modified DH (Craig), link i = Rx(alpha(i-1)) Tx(a(i-1)) Ry(beta(i-1)) "
                                 "Rz(q(i) + theta_offset(i)) Tz(d(i))"
                               : "standard DH, link i = Rz(q(i) + theta_offset(i)) Tz(d(i)) Tx(a(i)) Rx(alpha(i)) "
                                 "Ry(beta(i))") +
                     "\nJoint angles q are rmc's (the robot file's); the robot is base * links * " +
                     (modified ? "flange * " : "") + "tool.\n\n";
  const std::vector<std::string> headers = JointColumns(table, true);
  text += AlignedRow(headers, headers);
  for (const DhTableRow& row : table.rows) {
    std::vector<std::string> cells = {std::to_string(row.joint), ParameterisationName(row)};
    const std::vector<double> values = JointValues(table, row);
    for (size_t k = 0; k < values.size(); ++k) cells.push_back(Fixed(values[k], DecimalsOf(headers[k + 2])));
    text += AlignedRow(cells, headers);
  }
  if (modified) {
    text += "\nflange (a(n), alpha(n)): a [mm] " + Fixed(table.flange_a_mm, 6) + ", alpha [deg] " +
            Fixed(table.flange_alpha_deg, 7) + "\n";
  }
  const std::vector<std::string> transform_headers = {"frame",       "x [mm]",    "y [mm]",
                                                      "z [mm]",      "roll [deg]", "pitch [deg]",
                                                      "yaw [deg]"};
  text += "\nbase and tool, Trans(x, y, z) Rz(yaw) Ry(pitch) Rx(roll):\n" +
          AlignedRow(transform_headers, transform_headers);
  for (const auto& [name, row] : {std::pair<const char*, const TransformRow&>{"base", table.base},
                                  std::pair<const char*, const TransformRow&>{"tool", table.tool}}) {
    std::vector<std::string> cells = {name};
    const std::vector<double> values = TransformValues(row);
    for (size_t k = 0; k < values.size(); ++k) cells.push_back(Fixed(values[k], k < 3 ? 6 : 7));
    text += AlignedRow(cells, transform_headers);
  }
  return text;
}

std::string DhTableCsv(const DhTable& table) {
  using text_files::FormatNumber;
  auto join = [](const std::vector<std::string>& cells) {
    std::string line;
    for (size_t c = 0; c < cells.size(); ++c) line += (c ? "," : "") + cells[c];
    return line + "\n";
  };
  std::string csv = join(JointColumns(table, false));
  for (const DhTableRow& row : table.rows) {
    std::vector<std::string> cells = {std::to_string(row.joint), ParameterisationName(row)};
    for (double v : JointValues(table, row)) cells.push_back(FormatNumber(v));
    csv += join(cells);
  }
  if (table.convention == Convention::kModifiedDH) {
    // The flange carries a(n), alpha(n) in the alpha(i-1), a(i-1) columns; it has no joint of its own.
    std::vector<std::string> cells = {"flange", "", FormatNumber(table.flange_alpha_deg),
                                      FormatNumber(table.flange_a_mm)};
    if (table.has_beta) cells.push_back("0");
    cells.push_back("");
    cells.push_back("");
    csv += join(cells);
  }
  csv += "\n" + join({"frame", "x_mm", "y_mm", "z_mm", "roll_deg", "pitch_deg", "yaw_deg"});
  for (const auto& [name, row] : {std::pair<const char*, const TransformRow&>{"base", table.base},
                                  std::pair<const char*, const TransformRow&>{"tool", table.tool}}) {
    std::vector<std::string> cells = {name};
    for (double v : TransformValues(row)) cells.push_back(FormatNumber(v));
    csv += join(cells);
  }
  return csv;
}

}  // namespace rmc::exports

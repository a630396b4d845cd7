#include "html_table.h"

#include <cctype>
#include <cmath>
#include <cstdio>

#include "rmc/report/plot/svg.h"

namespace rmc::report::html {
namespace {

// A cell that starts like a number is right-aligned, so that digits line up.
bool LooksNumeric(const std::string& cell) {
  return !cell.empty() && (std::isdigit(static_cast<unsigned char>(cell[0])) ||
                           ((cell[0] == '-' || cell[0] == '+') && cell.size() > 1 &&
                            std::isdigit(static_cast<unsigned char>(cell[1]))));
}

}  // namespace

// The same escaping as the SVG inlined beside it.
std::string Escape(const std::string& text) { return plot::EscapeXml(text); }

std::string Number(double value, int decimals) {
  if (!std::isfinite(value)) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

std::string Scientific(double value) {
  if (!std::isfinite(value)) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.3g", value);
  return buffer;
}

Table::Table(const std::string& caption, const std::vector<std::string>& header) {
  text_ = "<table>";
  if (!caption.empty()) text_ += "<caption>" + Escape(caption) + "</caption>";
  text_ += "<thead><tr>";
  for (const std::string& h : header) text_ += "<th>" + Escape(h) + "</th>";
  text_ += "</tr></thead><tbody>\n";
}

void Table::Row(const std::vector<std::string>& cells, const std::string& row_class) {
  text_ += row_class.empty() ? "<tr>" : "<tr class=\"" + Escape(row_class) + "\">";
  for (const std::string& cell : cells) {
    text_ += LooksNumeric(cell) ? "<td class=\"n\">" : "<td>";
    text_ += Escape(cell) + "</td>";
  }
  text_ += "</tr>\n";
}

std::string Table::Finish() const { return text_ + "</tbody></table>\n"; }

}  // namespace rmc::report::html

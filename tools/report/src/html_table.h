// HTML text for the report's tables: escaping, number cells in fixed units, one table built row by row.
#pragma once

#include <string>
#include <vector>

namespace rmc::report::html {

// Text with &, <, >, " escaped.
std::string Escape(const std::string& text);

// A number with `decimals` decimals; "-" for NaN or infinity.
std::string Number(double value, int decimals);

// `value` in scientific notation with three significant digits ("2.53e-10").
std::string Scientific(double value);

class Table {
 public:
  // Header cells are escaped; an empty `caption` writes none.
  Table(const std::string& caption, const std::vector<std::string>& header);
  // Cells are escaped. Numbers are right-aligned by the page's style (td.n).
  void Row(const std::vector<std::string>& cells, const std::string& row_class = "");
  std::string Finish() const;

 private:
  std::string text_;
};

}  // namespace rmc::report::html

#include "rmc/report/plot/heat_map.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "rmc/report/plot/colours.h"
#include "rmc/report/plot/svg.h"

namespace rmc::plot {
namespace {

constexpr double kNamesPx = 80.0;       // room for the row names on the left and the column names on top
constexpr double kTitlePx = 28.0;
constexpr double kScaleGapPx = 24.0;    // between the matrix and the colour scale
constexpr double kScaleWidthPx = 16.0;
constexpr double kScaleLabelsPx = 40.0;

std::string Value(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f", value);
  return buffer;
}

}  // namespace

std::string HeatMapSvg(const std::string& title, const std::vector<std::string>& names, const Eigen::MatrixXd& matrix,
                       double cell_px) {
  const Eigen::Index n = static_cast<Eigen::Index>(names.size());
  if (matrix.rows() != n || matrix.cols() != n) {
    throw std::invalid_argument("HeatMapSvg: " + std::to_string(names.size()) + " names for a " +
                                std::to_string(matrix.rows()) + " x " + std::to_string(matrix.cols()) + " matrix");
  }
  const double side = cell_px * static_cast<double>(n);
  const double left = kNamesPx, top = kTitlePx + kNamesPx;
  const double scale_left = left + side + kScaleGapPx;
  const double scale_height = std::max(side, 120.0);
  Svg svg(scale_left + kScaleWidthPx + kScaleLabelsPx, top + scale_height + 12.0);
  TextStyle title_style;
  title_style.size_px = 14.0;
  title_style.bold = true;
  svg.Text(4.0, 18.0, title, title_style);
  TextStyle name_style;
  name_style.size_px = std::min(11.0, cell_px * 0.7);
  for (Eigen::Index r = 0; r < n; ++r) {
    const double y = top + cell_px * static_cast<double>(r);
    TextStyle row = name_style;
    row.anchor = Anchor::kEnd;
    svg.Text(left - 4.0, y + 0.72 * cell_px, names[static_cast<size_t>(r)], row);
    TextStyle column = name_style;
    column.rotate_deg = -60.0;
    const double x = left + cell_px * static_cast<double>(r);
    svg.Text(x + 0.6 * cell_px, top - 4.0, names[static_cast<size_t>(r)], column);
    for (Eigen::Index c = 0; c < n; ++c) {
      const double value = matrix(r, c);
      svg.Rect(left + cell_px * static_cast<double>(c), y, cell_px, cell_px, DivergingColour(value), Layer::kMark,
               names[static_cast<size_t>(r)] + " / " + names[static_cast<size_t>(c)] + ": " + Value(value));
    }
  }
  svg.Line(left, top, left + side, top, {"#444", 1.0, false}, Layer::kFrame);
  svg.Line(left, top + side, left + side, top + side, {"#444", 1.0, false}, Layer::kFrame);
  // The colour scale: +1 at the top, -1 at the bottom, in 40 steps.
  constexpr int kSteps = 40;
  for (int k = 0; k < kSteps; ++k) {
    const double value = 1.0 - 2.0 * (k + 0.5) / kSteps;
    svg.Rect(scale_left, top + scale_height * k / kSteps, kScaleWidthPx, scale_height / kSteps + 0.5,
             DivergingColour(value), Layer::kFrame);
  }
  TextStyle tick;
  tick.size_px = 11.0;
  for (double value : {1.0, 0.5, 0.0, -0.5, -1.0}) {
    const double y = top + scale_height * (1.0 - value) / 2.0;
    svg.Line(scale_left + kScaleWidthPx, y, scale_left + kScaleWidthPx + 4.0, y, {"#444", 1.0, false}, Layer::kFrame);
    char label[16];
    std::snprintf(label, sizeof label, "%+.1f", value);
    svg.Text(scale_left + kScaleWidthPx + 6.0, y + 4.0, value == 0.0 ? "0" : label, tick);
  }
  return svg.Finish();
}

}  // namespace rmc::plot

// Counting values into equal bins, for histogram charts.
#pragma once

#include <vector>

#include "rmc/report/plot/xy_chart.h"

namespace rmc::plot {

struct Histogram {
  double low = 0.0;        // left edge of the first bin
  double bin_width = 1.0;
  std::vector<int> counts;
  int outside = 0;         // values beyond [low, low + bins * bin_width] and NaN: not counted in any bin
};

// `bins` equal bins over [low, high]; a value equal to high falls in the last bin. Throws std::invalid_argument
// for bins < 1 or high <= low.
Histogram MakeHistogram(const std::vector<double>& values, double low, double high, int bins);

// One bar per bin, for XYChart::AddBars; tooltips "[a, b): n".
std::vector<Bar> HistogramBars(const Histogram& histogram);

}  // namespace rmc::plot

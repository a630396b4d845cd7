#include "rmc/report/plot/histogram.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace rmc::plot {

Histogram MakeHistogram(const std::vector<double>& values, double low, double high, int bins) {
  if (bins < 1 || !(high > low)) throw std::invalid_argument("MakeHistogram: bins >= 1 and high > low");
  Histogram h;
  h.low = low;
  h.bin_width = (high - low) / bins;
  h.counts.assign(static_cast<size_t>(bins), 0);
  for (double value : values) {
    if (!(value >= low && value <= high)) {
      ++h.outside;
      continue;
    }
    const int bin = std::min(bins - 1, static_cast<int>(std::floor((value - low) / h.bin_width)));
    ++h.counts[static_cast<size_t>(bin)];
  }
  return h;
}

std::vector<Bar> HistogramBars(const Histogram& histogram) {
  std::vector<Bar> bars;
  for (size_t k = 0; k < histogram.counts.size(); ++k) {
    const double a = histogram.low + histogram.bin_width * static_cast<double>(k);
    const double b = a + histogram.bin_width;
    char tooltip[96];
    std::snprintf(tooltip, sizeof tooltip, "[%.4g, %.4g): %d", a, b, histogram.counts[k]);
    bars.push_back({a, b, 0.0, static_cast<double>(histogram.counts[k]), tooltip});
  }
  return bars;
}

}  // namespace rmc::plot

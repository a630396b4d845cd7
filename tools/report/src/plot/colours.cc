#include "rmc/report/plot/colours.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace rmc::plot {

const char* SeriesColour(int k) {
  static const char* const kColours[8] = {"#0072b2", "#d55e00", "#009e73", "#cc79a7",
                                          "#e69f00", "#56b4e9", "#f0e442", "#000000"};
  return kColours[((k % 8) + 8) % 8];
}

std::string DivergingColour(double value) {
  if (std::isnan(value)) return "#bbbbbb";
  const double t = std::clamp(value, -1.0, 1.0);
  // White to the end colour, linearly in RGB: blue (33, 102, 172) at -1, red (178, 24, 43) at +1.
  const double end[2][3] = {{33, 102, 172}, {178, 24, 43}};
  const double* e = t < 0.0 ? end[0] : end[1];
  const double a = std::abs(t);
  int rgb[3];
  for (int c = 0; c < 3; ++c) rgb[c] = static_cast<int>(std::lround(255.0 + a * (e[c] - 255.0)));
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "#%02x%02x%02x", rgb[0], rgb[1], rgb[2]);
  return buffer;
}

}  // namespace rmc::plot

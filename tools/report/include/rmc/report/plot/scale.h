// How data values map to pixels along one axis, linear or logarithmic, and where the ticks go.
#pragma once

#include <string>
#include <vector>

namespace rmc::plot {

struct Tick {
  double value = 0.0;
  std::string label;
};

class Scale {
 public:
  // [low, high] onto [pixel_low, pixel_high]; pixel_high may be below pixel_low (a y axis, pixels downwards).
  // low == high is widened so that the mapping stays defined. Log: low and high must be > 0 (std::invalid_argument).
  static Scale Linear(double low, double high, double pixel_low, double pixel_high);
  static Scale Log(double low, double high, double pixel_low, double pixel_high);

  double ToPixel(double value) const;
  bool is_log() const { return log_; }
  double low() const { return low_; }
  double high() const { return high_; }

  // Linear: about `target_count` ticks at 1, 2 or 5 times a power of ten, within [low, high]. Log: one per power of
  // ten (and 2 and 5 times it when the range spans at most two decades); over more than target_count decades
  // one every k-th power of ten (exponents that are multiples of k), so that the labels do not overlap.
  std::vector<Tick> Ticks(int target_count = 6) const;

 private:
  Scale(bool log, double low, double high, double pixel_low, double pixel_high);
  bool log_;
  double low_, high_;
  double pixel_low_, pixel_high_;
};

// The 1-2-5 step nearest span / target_count (in ratio).
double NiceStep(double span, int target_count);

// [low, high] widened outwards to multiples of the nice step: an axis that starts and ends on a tick.
void WidenToNiceRange(double* low, double* high, int target_count);

// [low, high] widened to whole powers of ten (both > 0).
void WidenToDecades(double* low, double* high);

// A tick label: the value with as many decimals as the step needs ("0.5", "-20", "1e-08" for log ticks).
std::string TickLabel(double value, double step);

}  // namespace rmc::plot

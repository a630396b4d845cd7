#include "rmc/report/plot/scale.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace rmc::plot {

Scale::Scale(bool log, double low, double high, double pixel_low, double pixel_high)
    : log_(log), low_(low), high_(high), pixel_low_(pixel_low), pixel_high_(pixel_high) {}

Scale Scale::Linear(double low, double high, double pixel_low, double pixel_high) {
  if (!(std::isfinite(low) && std::isfinite(high))) throw std::invalid_argument("Scale::Linear: a non-finite range");
  if (high < low) std::swap(low, high);
  if (high == low) {
    // A constant series: a range around it, one unit or a tenth of the value, so that it sits mid-axis.
    const double half = low == 0.0 ? 1.0 : 0.1 * std::abs(low);
    low -= half;
    high += half;
  }
  return Scale(false, low, high, pixel_low, pixel_high);
}

Scale Scale::Log(double low, double high, double pixel_low, double pixel_high) {
  if (!(low > 0.0 && high > 0.0 && std::isfinite(low) && std::isfinite(high))) {
    throw std::invalid_argument("Scale::Log: the range must be positive and finite");
  }
  if (high < low) std::swap(low, high);
  if (high == low) {
    low /= 10.0;
    high *= 10.0;
  }
  return Scale(true, low, high, pixel_low, pixel_high);
}

double Scale::ToPixel(double value) const {
  double t;
  if (log_) {
    // Zero and negative values have no place on a log axis: they are put at its low end rather than at -infinity.
    const double v = value > 0.0 ? value : low_;
    t = (std::log10(v) - std::log10(low_)) / (std::log10(high_) - std::log10(low_));
  } else {
    t = (value - low_) / (high_ - low_);
  }
  return pixel_low_ + t * (pixel_high_ - pixel_low_);
}

double NiceStep(double span, int target_count) {
  if (!(span > 0.0) || target_count < 1) return 1.0;
  const double raw = span / target_count;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  // The nice step nearest the raw one in ratio, so that the count of ticks stays near the target either way.
  double best = decade;
  for (double multiple : {2.0, 5.0, 10.0}) {
    if (std::abs(std::log(multiple * decade / raw)) < std::abs(std::log(best / raw))) best = multiple * decade;
  }
  return best;
}

void WidenToNiceRange(double* low, double* high, int target_count) {
  if (*high < *low) std::swap(*low, *high);
  if (*high == *low) {
    const double half = *low == 0.0 ? 1.0 : 0.1 * std::abs(*low);
    *low -= half;
    *high += half;
  }
  const double step = NiceStep(*high - *low, target_count);
  *low = std::floor(*low / step + 1e-9) * step;
  *high = std::ceil(*high / step - 1e-9) * step;
}

void WidenToDecades(double* low, double* high) {
  *low = std::pow(10.0, std::floor(std::log10(*low) + 1e-9));
  *high = std::pow(10.0, std::ceil(std::log10(*high) - 1e-9));
  if (*high <= *low) *high = *low * 10.0;
}

std::string TickLabel(double value, double step) {
  char buffer[48];
  if (std::abs(value) < step * 1e-6) value = 0.0;  // rounding of k * step about zero
  const double magnitude = std::max(std::abs(value), step);
  if (magnitude >= 1e6 || magnitude < 1e-3) {
    std::snprintf(buffer, sizeof buffer, "%.0e", value);
    return buffer;
  }
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

std::vector<Tick> Scale::Ticks(int target_count) const {
  std::vector<Tick> ticks;
  if (log_) {
    const int first = static_cast<int>(std::ceil(std::log10(low_) - 1e-9));
    const int last = static_cast<int>(std::floor(std::log10(high_) + 1e-9));
    const bool few_decades = last - first <= 2;
    // Many decades (a singular value spectrum spans twenty): every stride-th power of ten, on multiples of it.
    const int stride = std::max(1, static_cast<int>(std::ceil((last - first + 1.0) / std::max(1, target_count))));
    for (int e = first - 1; e <= last; ++e) {
      if (e % stride != 0) continue;
      for (double multiple : {1.0, 2.0, 5.0}) {
        if (multiple != 1.0 && !few_decades) continue;
        const double value = multiple * std::pow(10.0, e);
        if (value < low_ * (1 - 1e-9) || value > high_ * (1 + 1e-9)) continue;
        ticks.push_back({value, TickLabel(value, value)});
      }
    }
    return ticks;
  }
  const double step = NiceStep(high_ - low_, target_count);
  const double first = std::ceil(low_ / step - 1e-9);
  for (double k = first; k * step <= high_ + step * 1e-9; k += 1.0) {
    ticks.push_back({k * step, TickLabel(k * step, step)});
  }
  return ticks;
}

}  // namespace rmc::plot

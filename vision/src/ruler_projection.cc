#include "ruler_projection.h"

#include <algorithm>
#include <cmath>

namespace rmc::vision::detail {

Projection::Projection(double min_coordinate, double max_coordinate)
    : origin_(std::floor(min_coordinate) - 1.0),
      sum_(static_cast<std::size_t>(std::ceil(max_coordinate) - std::floor(min_coordinate)) + 3, 0.0),
      weight_(sum_.size(), 0.0) {}

void Projection::Add(double coordinate, double grey) {
  // Bin i's centre is at origin + i + 0.5: the pixel goes to the bins either side of it, by closeness.
  const double position = coordinate - origin_ - 0.5;
  if (!(position >= 0.0)) return;
  // Truncation is the floor for position >= 0 (and far cheaper than std::floor in this innermost loop).
  const auto k = static_cast<std::size_t>(position);
  if (k + 1 >= sum_.size()) return;
  const double upper_share = position - static_cast<double>(k);
  sum_[k] += (1.0 - upper_share) * grey;
  weight_[k] += 1.0 - upper_share;
  sum_[k + 1] += upper_share * grey;
  weight_[k + 1] += upper_share;
}

std::vector<double> Projection::Means(double min_weight) const {
  std::vector<double> out(sum_.size(), NAN);
  for (std::size_t i = 0; i < sum_.size(); ++i) {
    if (weight_[i] >= min_weight && weight_[i] > 0.0) out[i] = sum_[i] / weight_[i];
  }
  return out;
}

double Projection::MaxWeight() const { return *std::max_element(weight_.begin(), weight_.end()); }

std::optional<double> ProfilePeriod(const std::vector<double>& profile, double min_correlation,
                                    std::optional<double> expected_bins) {
  // The autocorrelation of the profile's differences, not of the profile: every graduation gives a sharp fall and
  // rise there, while what is broad (a finger over the image, vignetting, the ruler's body ending near a corner)
  // adds a couple of steps at most, instead of a wide hump that would hide the first period.
  std::vector<double> differences(profile.size(), 0.0);
  std::vector<char> ok(profile.size(), 0);
  int valid = 0;
  for (std::size_t i = 0; i + 1 < profile.size(); ++i) {
    if (std::isfinite(profile[i]) && std::isfinite(profile[i + 1])) {
      differences[i] = profile[i + 1] - profile[i];
      ok[i] = 1;
      ++valid;
    }
  }
  if (valid < 16) return std::nullopt;
  // Correlation per overlapping pair, so that long lags (few pairs) are not penalised; only lags with at least two
  // periods' worth of data (half the valid span) are looked at.
  const std::size_t max_lag = static_cast<std::size_t>(valid / 2);
  std::vector<double> correlation(max_lag + 2, 0.0);
  for (std::size_t lag = 0; lag < correlation.size(); ++lag) {
    double sum = 0.0;
    int pairs = 0;
    for (std::size_t i = 0; i + lag < profile.size(); ++i) {
      if (ok[i] && ok[i + lag]) sum += differences[i] * differences[i + lag], ++pairs;
    }
    correlation[lag] = pairs > 0 ? sum / pairs : 0.0;
  }
  if (!(correlation[0] > 0.0)) return std::nullopt;
  // Past the dip: the first lag where the correlation is negative.
  std::size_t start = 1;
  while (start < max_lag && correlation[start] >= 0.0) ++start;
  std::size_t lo = start, hi = max_lag;
  if (expected_bins) {
    lo = std::max(lo, static_cast<std::size_t>(std::floor(0.75 * *expected_bins)));
    hi = std::min(hi, static_cast<std::size_t>(std::ceil(1.25 * *expected_bins)));
  }
  double strongest = 0.0;
  for (std::size_t lag = lo; lag <= hi && lag + 1 < correlation.size(); ++lag) {
    strongest = std::max(strongest, correlation[lag]);
  }
  for (std::size_t lag = std::max<std::size_t>(lo, 1); lag <= hi && lag + 1 < correlation.size(); ++lag) {
    const double here = correlation[lag];
    if (here < correlation[lag - 1] || here < correlation[lag + 1]) continue;
    if (here < 0.5 * strongest || here < min_correlation * correlation[0]) continue;
    const double left = correlation[lag - 1], right = correlation[lag + 1];
    const double curvature = left - 2.0 * here + right;
    const double shift = curvature < 0.0 ? 0.5 * (left - right) / curvature : 0.0;
    return static_cast<double>(lag) + std::clamp(shift, -0.5, 0.5);
  }
  return std::nullopt;
}

}  // namespace rmc::vision::detail

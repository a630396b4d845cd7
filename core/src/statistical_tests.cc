#include "rmc/core/statistical_tests.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rmc {

double NormalQuantile(double p) {
  if (!(p > 0.0 && p < 1.0)) throw std::invalid_argument("NormalQuantile: p must lie in (0, 1)");
  // Bisection on the distribution function 0.5 erfc(-x / sqrt 2): slow only by a few microseconds, and exact to
  // rounding in both tails, where the closed approximations lose digits.
  double low = -40.0, high = 40.0;
  for (int i = 0; i < 200 && high - low > 1e-14 * std::max(1.0, std::fabs(low)); ++i) {
    const double middle = 0.5 * (low + high);
    const double cdf = 0.5 * std::erfc(-middle / std::sqrt(2.0));
    (cdf < p ? low : high) = middle;
  }
  return 0.5 * (low + high);
}

double ChiSquareQuantile(double p, int dof) {
  if (dof < 1) throw std::invalid_argument("ChiSquareQuantile: at least one degree of freedom");
  const double k = dof;
  const double z = NormalQuantile(p);
  const double c = 2.0 / (9.0 * k);
  return k * std::pow(std::max(0.0, 1.0 - c + z * std::sqrt(c)), 3);
}

VarianceFactorTest TestVarianceFactor(double variance_factor, int dof, double alpha) {
  VarianceFactorTest test;
  test.variance_factor = variance_factor;
  test.dof = dof;
  test.alpha = alpha;
  if (dof < 1) return test;  // nothing to test: not passed
  test.lower = ChiSquareQuantile(0.5 * alpha, dof) / dof;
  test.upper = ChiSquareQuantile(1.0 - 0.5 * alpha, dof) / dof;
  test.passed = std::isfinite(variance_factor) && variance_factor >= test.lower && variance_factor <= test.upper;
  return test;
}

double SnoopingCriticalValue(int tests, double alpha) {
  return NormalQuantile(1.0 - 0.5 * alpha / std::max(1, tests));
}

}  // namespace rmc

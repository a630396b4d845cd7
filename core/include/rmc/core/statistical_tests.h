// The two statistical tests a calibration applies to its own residuals (docs/calibration.md, "How rmc checks its
// answer"): the global test of the variance factor against its chi-square distribution, and the quantiles of the
// normal distribution that data snooping compares each observation's normalised residual with.
#pragma once

namespace rmc {

// x with P(Z <= x) = p for a standard normal Z, 0 < p < 1.
double NormalQuantile(double p);

// x with P(X <= x) = p for X ~ chi-square with `dof` degrees of freedom (Wilson and Hilferty's cube-root
// approximation: within 0.1 % of the exact quantile for the hundreds of degrees of freedom of a campaign).
double ChiSquareQuantile(double p, int dof);

// The global test: under the noise model, dof * s0^2 ~ chi-square(dof), s0^2 the variance factor.
struct VarianceFactorTest {
  double variance_factor = 0.0;
  int dof = 0;
  double alpha = 0.001;  // two-sided
  double lower = 0.0;    // the band the variance factor should lie in
  double upper = 0.0;
  bool passed = false;
};
VarianceFactorTest TestVarianceFactor(double variance_factor, int dof, double alpha = 0.001);

// The critical value of data snooping for `tests` normalised residuals tested together at family-wise error rate
// `alpha` (Bonferroni, two-sided): |w| above it is an outlier. One test at alpha 0.001 gives 3.29 (Baarda); a campaign
// tests thousands, and a per-test 0.001 would reject a few good images in every clean campaign.
double SnoopingCriticalValue(int tests, double alpha = 0.01);

}  // namespace rmc

#include "rmc/core/calibration.h"

namespace rmc {

bool CalibrationOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (robust_loss != "none" && robust_loss != "huber" && robust_loss != "cauchy")
    return fail("robust_loss must be none, huber or cauchy (got '" + robust_loss + "')");
  if (trust_region != "dogleg" && trust_region != "levenberg_marquardt")
    return fail("trust_region must be dogleg or levenberg_marquardt (got '" + trust_region + "')");
  if (linear_solver != "dense_schur" && linear_solver != "sparse_schur" && linear_solver != "dense_qr")
    return fail("linear_solver must be dense_schur, sparse_schur or dense_qr (got '" + linear_solver + "')");
  if (!(robust_loss_scale > 0.0)) return fail("robust_loss_scale must be positive");
  if (max_iterations < 1) return fail("max_iterations must be at least 1");
  if (!(function_tolerance >= 0.0) || !(parameter_tolerance >= 0.0) || !(gradient_tolerance >= 0.0))
    return fail("tolerances must not be negative");
  if (num_threads < 1) return fail("num_threads must be at least 1");
  if (!(plausible_length_deviation_m > 0.0) || !(plausible_angle_deviation_rad > 0.0))
    return fail("plausible deviations must be positive");
  if (!(plausible_ruler_angle_error_rad > 0.0) || !(plausible_ruler_position_error_m > 0.0))
    return fail("plausible ruler errors must be positive");
  if (!(observability.relative_cutoff > 0.0 && observability.relative_cutoff < 1.0))
    return fail("observability.relative_cutoff must lie in (0, 1)");
  return true;
}

int FindEstimate(const CalibrationResult& result, const std::string& name) {
  for (size_t i = 0; i < result.parameters.size(); ++i) {
    if (result.parameters[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace rmc

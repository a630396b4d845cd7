#include "rmc/core/calibration.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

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

std::string PlacementLabel(const Campaign& campaign, int placement) {
  const std::string& name = campaign.placements[placement].name;
  return "placement " + std::to_string(placement + 1) + (name.empty() ? "" : " ('" + name + "')");
}

// Each placement needs exactly one reference image (step 0): the Ceres path estimates the ruler's pose from it, the
// classical path's p_C estimate anchors the relative offsets on it.
std::string CheckCalibrationInput(const RobotModel& nominal, const Campaign& campaign) {
  if (nominal.num_joints() != 6)
    return "the robot must have 6 joints (it has " + std::to_string(nominal.num_joints()) + ")";
  if (campaign.ruler.empty() && campaign.absolute.empty()) return "the campaign has no measurements";
  std::vector<int> references(campaign.placements.size(), 0);
  for (size_t i = 0; i < campaign.ruler.size(); ++i) {
    const RulerObservation& o = campaign.ruler[i];
    if (o.placement < 0 || o.placement >= static_cast<int>(campaign.placements.size()))
      return "ruler observation " + std::to_string(i + 1) + " names placement " + std::to_string(o.placement + 1) +
             ", which the campaign does not have";
    for (double v : o.q)
      if (!std::isfinite(v)) return "ruler observation " + std::to_string(i + 1) + " has a non-finite joint angle";
    for (double v : o.offset_m)
      if (!std::isfinite(v)) return "ruler observation " + std::to_string(i + 1) + " has a non-finite offset";
    if (o.step == 0) ++references[o.placement];
  }
  for (size_t p = 0; p < campaign.placements.size(); ++p) {
    const bool used = std::any_of(campaign.ruler.begin(), campaign.ruler.end(),
                                  [&](const RulerObservation& o) { return o.placement == static_cast<int>(p); });
    if (used && references[p] != 1)
      return PlacementLabel(campaign, static_cast<int>(p)) + " has " + std::to_string(references[p]) +
             " reference images (step 0); the relative offsets need exactly one";
    if (!(campaign.placements[p].pitch_m > 0.0)) return PlacementLabel(campaign, static_cast<int>(p)) + " has no pitch";
  }
  for (size_t i = 0; i < campaign.absolute.size(); ++i) {
    const AbsoluteObservation& o = campaign.absolute[i];
    for (double v : o.q)
      if (!std::isfinite(v)) return "absolute observation " + std::to_string(i + 1) + " has a non-finite joint angle";
    for (double v : o.position_m)
      if (!std::isfinite(v)) return "absolute observation " + std::to_string(i + 1) + " has a non-finite position";
    for (double v : o.rpy_rad)
      if (o.has_orientation && !std::isfinite(v))
        return "absolute observation " + std::to_string(i + 1) + " has a non-finite orientation";
  }
  return "";
}

std::vector<int> CandidateParameterIndices(const RobotModel& nominal, const std::vector<std::string>& names,
                                           std::string* error) {
  if (names.empty()) return ModelParameterIndices(nominal);
  std::vector<int> indices;
  try {
    for (const std::string& name : names) indices.push_back(FindGeometryIndex(nominal, name));
  } catch (const std::invalid_argument& e) {
    if (error != nullptr) *error = e.what();
    return {};
  }
  std::sort(indices.begin(), indices.end());
  indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
  return indices;
}

}  // namespace rmc

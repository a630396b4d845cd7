#include "rmc/exports/controller_joints.h"

#include <cmath>

namespace rmc::exports {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

JointVector ControllerJoints::ToModelRad(const ControllerDegrees& controller_deg) const {
  JointVector q{};
  for (int j = 0; j < 6; ++j) q[j] = sign[j] * controller_deg[j] * kPi / 180.0 + offset_deg[j] * kPi / 180.0;
  return q;
}

ControllerDegrees ControllerJoints::ToControllerDeg(const JointVector& model_rad) const {
  ControllerDegrees deg{};
  // sign is +-1, so dividing by it is multiplying by it.
  for (int j = 0; j < 6; ++j) deg[j] = sign[j] * (model_rad[j] - offset_deg[j] * kPi / 180.0) * 180.0 / kPi;
  return deg;
}

std::string ControllerJoints::Check() const {
  for (int j = 0; j < 6; ++j) {
    if (sign[j] != 1.0 && sign[j] != -1.0) return "joint " + std::to_string(j + 1) + ": sign must be 1 or -1";
    if (!std::isfinite(offset_deg[j])) return "joint " + std::to_string(j + 1) + ": offset must be a finite number";
  }
  return "";
}

}  // namespace rmc::exports

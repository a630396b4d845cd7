#include "rmc/core/robot_model.h"

#include <cmath>
#include <sstream>

namespace rmc {

const char* ConventionName(Convention convention) {
  switch (convention) {
    case Convention::kStandardDH:
      return "standard_dh";
    case Convention::kModifiedDH:
      return "modified_dh";
  }
  return "unknown";
}

std::string ValidateRobotModel(const RobotModel& model) {
  std::ostringstream error;
  const int n = model.num_joints();
  if (n < 1 || n > kMaxJoints) {
    error << "robot '" << model.name << "' has " << n << " joints; rmc supports 1 to " << kMaxJoints;
    return error.str();
  }
  if (static_cast<int>(model.joint_limits.size()) != n) {
    error << "robot '" << model.name << "' has " << n << " joints but " << model.joint_limits.size()
          << " joint limits";
    return error.str();
  }
  for (int i = 0; i < n; ++i) {
    const Link& link = model.links[i];
    const double values[] = {link.theta_offset, link.d, link.a, link.alpha, link.beta};
    for (double v : values) {
      if (!std::isfinite(v)) {
        error << "joint " << i + 1 << " has a non-finite geometry value";
        return error.str();
      }
    }
    if (link.d_is_parameter == link.beta_is_parameter && model.convention == Convention::kStandardDH) {
      error << "joint " << i + 1 << " must identify exactly one of d (DH) and beta (Hayati)";
      return error.str();
    }
    const JointLimit& limit = model.joint_limits[i];
    if (!std::isfinite(limit.lower) || !std::isfinite(limit.upper) || !(limit.lower < limit.upper)) {
      error << "joint " << i + 1 << " limits must be finite with lower < upper (got " << limit.lower << ", "
            << limit.upper << " rad)";
      return error.str();
    }
  }
  if (model.convention == Convention::kStandardDH && (model.flange_a != 0.0 || model.flange_alpha != 0.0)) {
    return "flange_a / flange_alpha belong to modified DH; a standard-DH chain already ends at the flange";
  }
  const RigidTransformParameters* transforms[] = {&model.base, &model.tool};
  for (const RigidTransformParameters* t : transforms) {
    const double values[] = {t->x, t->y, t->z, t->roll, t->pitch, t->yaw, model.flange_a, model.flange_alpha};
    for (double v : values) {
      if (!std::isfinite(v)) return "base, tool or flange transform has a non-finite value";
    }
  }
  if (!std::isfinite(model.repeatability_m) || model.repeatability_m < 0.0) {
    return "repeatability must be finite and not negative";
  }
  return "";
}

bool WithinJointLimits(const RobotModel& model, const double* q) {
  for (int i = 0; i < model.num_joints(); ++i) {
    if (!std::isfinite(q[i])) return false;
    if (q[i] < model.joint_limits[i].lower || q[i] > model.joint_limits[i].upper) return false;
  }
  return true;
}

}  // namespace rmc

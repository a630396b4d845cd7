#include "rmc/core/input_bounds.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "text_files.h"

namespace rmc {

namespace {

std::string Degrees(double rad) {
  char text[64];
  std::snprintf(text, sizeof text, "%.6g", rad * 180.0 / 3.14159265358979323846);
  return text;
}

}  // namespace

std::string JointAngleProblem(const RobotModel& model, int joint, double q) {
  const std::string which = "joint " + std::to_string(joint + 1);
  if (!std::isfinite(q)) return "is not a finite number";
  const JointLimit& limit = model.joint_limits[static_cast<std::size_t>(joint)];
  if (q >= limit.lower - kJointLimitMarginRad && q <= limit.upper + kJointLimitMarginRad) return "";
  // An angle too large for its degrees to be a double is given in radians only.
  const std::string degrees = std::abs(q) < 1e300 ? " (" + Degrees(q) + " deg)" : "";
  return "is " + text_files::FormatNumber(q) + " rad" + degrees + ", beyond " + which + "'s limits [" +
         Degrees(limit.lower) + ", " + Degrees(limit.upper) + "] deg of robot '" + model.name +
         "' by more than the " + Degrees(kJointLimitMarginRad) + " deg margin";
}

}  // namespace rmc

// Between the robot model's joint angles (rad) and the controller's (deg), for programs and tables a controller
// reads. The same relation as the lab bridge's a465::JointConvention (docs/a465-protocol.md, "Units"):
//   model_rad = sign * controller_deg * pi / 180 + offset_rad
// kept here so that the exports need only the core library. Identity by default: the A465 robot file's joint zeros
// and signs are RoboDK's and have not been checked against a C500C.
#pragma once

#include <array>
#include <string>

#include "rmc/core/inverse_kinematics.h"

namespace rmc::exports {

using ControllerDegrees = std::array<double, 6>;

struct ControllerJoints {
  std::array<double, 6> sign{1, 1, 1, 1, 1, 1};  // +1 or -1
  std::array<double, 6> offset_deg{};             // the bridge configuration's joint_offsets_deg

  JointVector ToModelRad(const ControllerDegrees& controller_deg) const;
  ControllerDegrees ToControllerDeg(const JointVector& model_rad) const;
  // Empty when every sign is +-1 and every offset finite; otherwise what is wrong ("joint 3: sign must be ...").
  std::string Check() const;
};

}  // namespace rmc::exports

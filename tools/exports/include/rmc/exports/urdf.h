// A robot model as a URDF (ROS's Unified Robot Description Format): a kinematic tree of links and joints that
// reproduces rmc's forward kinematics exactly (docs/exports.md, "URDF").
//
// Layout: world --base_joint (fixed)--> base_link --joint_1--> link_1 ... --joint_n--> link_n
//         --flange_joint (fixed)--> flange --tool_joint (fixed)--> tool.
// Every revolute joint turns about z of its own frame (axis 0 0 1). URDF has no joint offset, so each joint's
// theta offset is folded into its origin: the URDF's joint angles ARE rmc's (and the robot file's limits apply
// unchanged); a URDF joint at 0 is where rmc's joint is at 0, not where the DH angle q + theta is.
#pragma once

#include <string>

#include "rmc/core/frame.h"
#include "rmc/core/robot_model.h"

namespace rmc::exports {

// The URDF document (XML text). `source` names where the model came from, for the leading comment. Throws
// std::invalid_argument when ValidateRobotModel rejects the model.
std::string RobotToUrdf(const RobotModel& model, const std::string& source);

// Roll, pitch, yaw (rad) of a rotation as URDF's rpy means them, R = Rz(yaw) Ry(pitch) Rx(roll), computed so that
// the rotation they give back matches R to rounding also at and near pitch = +-90 deg (gimbal lock), where roll
// and yaw are separately ill-conditioned: yaw is taken first, and roll from what remains once yaw is undone, so
// that roll absorbs yaw's error.
Vec3<double> UrdfRollPitchYaw(const Mat3<double>& R);

}  // namespace rmc::exports

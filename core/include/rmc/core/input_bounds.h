// The physical bounds that rmc's readers hold their input to (docs/formats.md, "Physical bounds"). A value beyond
// them cannot come from a real robot or a real measurement head: it is a typing mistake, a unit mistake or a
// corrupt file, and a solver or forward kinematics given it answers with garbage, inf or nan instead of an error.
// The bounds are wide on purpose: they refuse what is impossible, not what is merely unusual.
#pragma once

#include <string>

#include "rmc/core/robot_model.h"

namespace rmc {

// Any length of a robot's chain (d, a, the flange's a, the tool's translation) and its repeatability: no serial arm
// has a link of 10 m (the largest industrial arms reach about 4 m in total).
inline constexpr double kMaxRobotLengthM = 10.0;
// The base's translation in the world: the world frame may be a cell's corner or a laser tracker's frame, metres
// away from the robot, but not 100 m.
inline constexpr double kMaxBaseOffsetM = 100.0;
// Any angle of a robot file (theta offsets, twists, beta, base and tool rotations, joint limits): 4 turns. A DH
// angle lies within half a turn and the widest-turning joints turn about +-2 turns; beyond 4 turns the number is a
// mistake (degrees given as radians, say).
inline constexpr double kMaxRobotAngleRad = 8.0 * 3.14159265358979323846;
// How far a joint angle read from a file or a command line may lie beyond the robot's joint limits before it is
// refused: 1 deg, more than a controller's overtravel at its soft limits and its encoder's noise, far less than
// any joint's range.
inline constexpr double kJointLimitMarginRad = 3.14159265358979323846 / 180.0;

// What is wrong with angle `q` (rad) of joint `joint` (0-based) of `model`, or "" when it lies within the joint's
// limits widened by kJointLimitMarginRad: "is 3.2 rad (183.3 deg), beyond joint 1's limits [-175, 175] deg by more
// than the 1 deg margin". Non-finite angles are refused too.
std::string JointAngleProblem(const RobotModel& model, int joint, double q);

}  // namespace rmc

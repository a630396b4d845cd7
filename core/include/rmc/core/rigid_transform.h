// Between the six numbers of a base or tool transform and the frame they describe.
#pragma once

#include "rmc/core/frame.h"
#include "rmc/core/robot_model.h"

namespace rmc {

// Trans(x, y, z) * Rz(yaw) * Ry(pitch) * Rx(roll).
Frame<double> FrameOf(const RigidTransformParameters& t);

// The inverse of FrameOf, exact to rounding for |pitch| < 90 deg; at pitch = +-90 deg (gimbal lock) roll is set
// to zero and yaw carries the whole rotation about the common axis.
RigidTransformParameters ParametersOf(const Frame<double>& frame);

// Roll, pitch, yaw (rad) of a rotation written as Rz(yaw) * Ry(pitch) * Rx(roll).
Vec3<double> RollPitchYaw(const Mat3<double>& R);

}  // namespace rmc

#include "rmc/core/rigid_transform.h"

#include <cmath>

namespace rmc {

Frame<double> FrameOf(const RigidTransformParameters& t) {
  Frame<double> frame;
  frame.p = Vec3<double>(t.x, t.y, t.z);
  frame.RotateLocal(Axis::kZ, MakeCosSin(t.yaw));
  frame.RotateLocal(Axis::kY, MakeCosSin(t.pitch));
  frame.RotateLocal(Axis::kX, MakeCosSin(t.roll));
  return frame;
}

Vec3<double> RollPitchYaw(const Mat3<double>& R) {
  // R = Rz(y) Ry(p) Rx(r): R(2,0) = -sin p, R(2,1) = cos p sin r, R(2,2) = cos p cos r,
  // R(1,0) = sin y cos p, R(0,0) = cos y cos p.
  const double cos_pitch = std::hypot(R(0, 0), R(1, 0));
  const double pitch = std::atan2(-R(2, 0), cos_pitch);
  // Below this cos(pitch) roll and yaw are not separable to better than rounding.
  constexpr double kGimbalLock = 1e-12;
  if (cos_pitch < kGimbalLock) {
    // R = Rz(yaw) Ry(+-90) Rx(0): R(0,1) = -sin(yaw), R(1,1) = cos(yaw).
    return Vec3<double>(0.0, pitch, std::atan2(-R(0, 1), R(1, 1)));
  }
  return Vec3<double>(std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0)));
}

RigidTransformParameters ParametersOf(const Frame<double>& frame) {
  const Vec3<double> rpy = RollPitchYaw(frame.R);
  RigidTransformParameters t;
  t.x = frame.p.x();
  t.y = frame.p.y();
  t.z = frame.p.z();
  t.roll = rpy.x();
  t.pitch = rpy.y();
  t.yaw = rpy.z();
  return t;
}

}  // namespace rmc

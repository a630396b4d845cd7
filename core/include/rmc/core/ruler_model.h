// What the measurement head sees of a precision-ruled straight edge: the measurement model of the Relative
// Measurement Concept, templated on the scalar like the forward kinematics it is composed with.
//
// Frames: the ruler frame R has its origin where graduation 0 meets the straight edge, x along the ruler (towards
// graduation 1), y across it in its plane, z out of its plane towards the camera. The camera frame C is the robot's
// tool frame, with z along the optical axis, pointing at the ruler (the displacement sensor of the measurement head
// is taken coaxial with it).
//
// The optical axis pierces the ruler plane at the point c. The pixel at the image centre sees c, so the image
// tells where c lies relative to the graduations and the edge, and the displacement sensor tells how far away the
// plane is along the axis:
//
//   p = R_WR^T (p_WC - p_WR),  v = R_WR^T z_C          camera origin and optical axis in ruler coordinates
//   t = -p_z / v_z                                      distance along the axis to the plane
//   c = p + t v
//   offset(k) = [c_x - k * pitch,  c_y,  t]             along the ruler from graduation k, across from the edge,
//                                                       and the sensor's distance
//
// A perfect robot, taught centred on graduation 0 and stepped by one pitch along the ruler, sees the same offset at
// every graduation; what changes from image to image is the relative measurement.
#pragma once

#include "rmc/core/frame.h"

namespace rmc {

// The offset seen at graduation `graduation` (its position along the ruler is graduation * pitch_m). Returns false
// (and leaves offset untouched) when the optical axis does not point at the ruler plane from in front of it.
template <typename T>
bool RulerOffset(const Frame<T>& X_world_camera, const Frame<T>& X_world_ruler, double graduation_position_m,
                 Vec3<T>* offset) {
  const Mat3<T> R_rw = X_world_ruler.R.transpose();
  const Vec3<T> p = R_rw * (X_world_camera.p - X_world_ruler.p);
  const Vec3<T> v = R_rw * X_world_camera.R.col(2);
  // The axis must point down at the plane (v_z < 0) from above it (p_z > 0).
  if (!(v.z() < T(0.0)) || !(p.z() > T(0.0))) return false;
  const T t = -p.z() / v.z();
  (*offset)[0] = p.x() + t * v.x() - T(graduation_position_m);
  (*offset)[1] = p.y() + t * v.y();
  (*offset)[2] = t;
  return true;
}

}  // namespace rmc

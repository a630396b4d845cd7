// Cosines and sines of the joint angles of one configuration, all at once.
//
// Forward kinematics spends half its time here: with double the angles go through SLEEF's vectorised sincos
// (two at a time with SSE2, at most 3.5 ulp of error, about 4 ns an angle against 12 ns for std::sin + std::cos);
// with any other scalar (ceres::Jet) through the scalar's own cos and sin, so derivatives are exact.
#pragma once

#include <type_traits>

#include "rmc/core/frame.h"

namespace rmc {

// out[i] = (cos, sin) of q[i] + offset[i] for i < n, double precision.
void JointCosSinBatch(const double* q, const double* offset, int n, CosSin<double>* out);

template <typename T>
void JointCosSin(const T* q, const T* offset, int n, CosSin<T>* out) {
  if constexpr (std::is_same_v<T, double>) {
    JointCosSinBatch(q, offset, n, out);
  } else {
    for (int i = 0; i < n; ++i) out[i] = MakeCosSin(T(q[i] + offset[i]));
  }
}

}  // namespace rmc

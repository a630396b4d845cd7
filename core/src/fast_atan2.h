// atan2 to about 1 ulp for the inverse kinematics' hot path, where glibc's atan2 took two thirds of the time of a
// whole Pieper solution (about 18 ns a call there, against about 5 for this).
//
// Method: the octant reduction t = min(|x|, |y|) / max(|x|, |y|) in [0, 1]; then atan(t) = c_k + atan(tau) with
// tau = (t - tan c_k) / (1 + t tan c_k) for the nearest of c_k = 0, pi/12, pi/6, pi/4, which leaves
// |tau| <= tan(pi/24) = 0.1317; there the Taylor series of atan to tau^17 has a truncation error below 1e-17 of
// tau (the next term is tau^19 / 19). The octant and quadrant follow from the signs and the swap. Only finite
// input is expected; atan2(0, 0) = 0, and the result lies in (-pi, pi] (y = -0 with x < 0 gives +pi).
//
// Two forms with the same arithmetic in the same order, so they agree to the last bit: one angle, and four angles
// at once in SIMD lanes (lanes.h), where table lookups and branches become selects.
#pragma once

#include <cmath>

#include "lanes.h"

namespace rmc::internal {
inline namespace RMC_SIMD_NAMESPACE {

// atan(tau) for |tau| <= tan(pi/24): tau (1 - z/3 + z^2/5 - ... + z^8/17), z = tau^2, by Estrin's scheme (a short
// dependency chain instead of Horner's nine steps), with the reciprocals as constants: a division in each term
// would cost more than all the rest. For one angle (double) or four (Lanes).
template <typename T>
T AtanOfReduced(const T& tau) {
  constexpr double kInverse[9] = {1.0,       1.0 / 3.0,  1.0 / 5.0,  1.0 / 7.0, 1.0 / 9.0,
                                  1.0 / 11.0, 1.0 / 13.0, 1.0 / 15.0, 1.0 / 17.0};
  const T z = tau * tau;
  const T z2 = z * z;
  const T z4 = z2 * z2;
  const T p01 = kInverse[0] - z * kInverse[1];
  const T p23 = kInverse[2] - z * kInverse[3];
  const T p45 = kInverse[4] - z * kInverse[5];
  const T p67 = kInverse[6] - z * kInverse[7];
  const T p03 = p01 + z2 * p23;
  const T p47 = p45 + z2 * p67;
  return tau * (p03 + z4 * (p47 + z4 * kInverse[8]));
}

inline double FastAtan2(double y, double x) {
  constexpr double kPi = 3.14159265358979323846;
  // tan(k pi / 12) and k pi / 12 for k = 0..3, and the switch points tan((2k + 1) pi / 24) between them.
  constexpr double kTan[4] = {0.0, 0.26794919243112270647, 0.57735026918962576451, 1.0};
  constexpr double kAngle[4] = {0.0, kPi / 12.0, kPi / 6.0, kPi / 4.0};
  constexpr double kSwitch[3] = {0.13165249758739585347, 0.41421356237309504880, 0.76732698797895998118};
  const double ax = std::abs(x);
  const double ay = std::abs(y);
  const bool swapped = ay > ax;
  const double num = swapped ? ax : ay;  // t = num / den in [0, 1]
  const double den = swapped ? ay : ax;
  if (den == 0.0) return 0.0;
  // The nearest c_k, counted without branches (random angles would mispredict them half the time).
  const int k = static_cast<int>(num >= kSwitch[0] * den) + static_cast<int>(num >= kSwitch[1] * den) +
                static_cast<int>(num >= kSwitch[2] * den);
  // tau = (t - tan c_k) / (1 + t tan c_k), with one division.
  const double tau = (num - kTan[k] * den) / (den + kTan[k] * num);
  double angle = kAngle[k] + AtanOfReduced(tau);  // atan(t) in [0, pi/4]
  if (swapped) angle = kPi / 2.0 - angle;    // [0, pi/2]
  if (x < 0.0) angle = kPi - angle;          // [0, pi]
  return y < 0.0 ? -angle : angle;
}

inline Lanes FastAtan2(const Lanes& y, const Lanes& x) {
  constexpr double kPi = 3.14159265358979323846;
  constexpr double kTan[4] = {0.0, 0.26794919243112270647, 0.57735026918962576451, 1.0};
  constexpr double kAngle[4] = {0.0, kPi / 12.0, kPi / 6.0, kPi / 4.0};
  constexpr double kSwitch[3] = {0.13165249758739585347, 0.41421356237309504880, 0.76732698797895998118};
  const Lanes ax = Abs(x);
  const Lanes ay = Abs(y);
  const LaneMask swapped = ay > ax;
  const Lanes num = Min(ax, ay);
  const Lanes den = Max(ax, ay);
  const LaneMask above0 = num >= kSwitch[0] * den;
  const LaneMask above1 = num >= kSwitch[1] * den;
  const LaneMask above2 = num >= kSwitch[2] * den;
  const Lanes tan_c = Select(above2, kTan[3], Select(above1, kTan[2], Select(above0, kTan[1], kTan[0])));
  const Lanes angle_c = Select(above2, kAngle[3], Select(above1, kAngle[2], Select(above0, kAngle[1], kAngle[0])));
  const Lanes tau = (num - tan_c * den) / (den + tan_c * num);
  Lanes angle = angle_c + AtanOfReduced(tau);
  angle = Select(swapped, kPi / 2.0 - angle, angle);
  angle = Select(x < 0.0, kPi - angle, angle);
  angle = NegateWhere(y < 0.0, angle);
  return ZeroWhere(den == 0.0, angle);  // 0 / 0 gave NaN there
}

}  // namespace RMC_SIMD_NAMESPACE
}  // namespace rmc::internal

// atan2 to about 1 ulp for the inverse kinematics' hot path, where glibc's atan2 took two thirds of the time of a
// whole Pieper solution (about 18 ns a call there, against about 5 for this).
//
// Method: the octant reduction t = min(|x|, |y|) / max(|x|, |y|) in [0, 1]; then atan(t) = c_k + atan(tau) with
// tau = (t - tan c_k) / (1 + t tan c_k) for the nearest of c_k = 0, pi/12, pi/6, pi/4, which leaves
// |tau| <= tan(pi/24) = 0.1317; there the Taylor series of atan to tau^17 has a truncation error below 1e-17 of
// tau (the next term is tau^19 / 19). The octant and quadrant follow from the signs and the swap. Only finite
// input is expected; atan2(0, 0) = 0, and the result lies in (-pi, pi] (y = -0 with x < 0 gives +pi).
#pragma once

#include <cmath>

namespace rmc::internal {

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
  const double z = tau * tau;
  // 1 - z/3 + z^2/5 - ... + z^8/17, by Estrin's scheme (a short dependency chain instead of Horner's nine steps),
  // with the reciprocals as constants: a division in each term would cost more than all the rest.
  constexpr double kInverse[9] = {1.0,       1.0 / 3.0,  1.0 / 5.0,  1.0 / 7.0, 1.0 / 9.0,
                                  1.0 / 11.0, 1.0 / 13.0, 1.0 / 15.0, 1.0 / 17.0};
  const double z2 = z * z;
  const double z4 = z2 * z2;
  const double p01 = kInverse[0] - z * kInverse[1];
  const double p23 = kInverse[2] - z * kInverse[3];
  const double p45 = kInverse[4] - z * kInverse[5];
  const double p67 = kInverse[6] - z * kInverse[7];
  const double p03 = p01 + z2 * p23;
  const double p47 = p45 + z2 * p67;
  const double series = p03 + z4 * (p47 + z4 * kInverse[8]);
  double angle = kAngle[k] + tau * series;  // atan(t) in [0, pi/4]
  if (swapped) angle = kPi / 2.0 - angle;    // [0, pi/2]
  if (x < 0.0) angle = kPi - angle;          // [0, pi]
  return y < 0.0 ? -angle : angle;
}

}  // namespace rmc::internal

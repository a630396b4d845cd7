// Angles of inverse kinematics, one at a time: wrapping, the small rotation angle of a check, and the
// representative q + 2 k pi of a joint angle within its limits. Shared by the closed-form stage (ik_candidates.cc,
// compiled once per SIMD target: hence the inline namespace) and the refinement (inverse_kinematics.cc).
#pragma once

#include <algorithm>
#include <cmath>

#include "rmc/core/robot_model.h"
#include "simd_target.h"

namespace rmc::internal {

// How a joint's angles are represented in a solution, prepared once per robot.
struct JointRange {
  JointLimit limit;
  double theta_offset = 0.0;  // rad, modified DH: Craig's theta' = q + theta_offset
  bool wide = false;          // range above 2 pi: representatives q + 2 k pi differ, compare raw angles
  int k_lowest = 0, k_highest = 0;  // the turns k that can put some angle of (-pi, pi] into the limits
  // At most one turn and limits within +-3 pi: the representative is the wrapped angle or one a turn up or down.
  bool simple = false;
  // The limits hold all of [-pi, pi]: every wrapped angle is within them.
  bool covers_a_turn = false;
};

// Defined in ik_setup.cc (compiled once).
JointRange MakeJointRange(const JointLimit& limit, double theta_offset);

inline namespace RMC_SIMD_NAMESPACE {

inline constexpr double kIkPi = 3.14159265358979323846;
inline constexpr double kIkTwoPi = 2.0 * kIkPi;

inline double WrapAngle(double angle) {
  // Into (-pi, pi]; an angle already in range comes back unchanged. Within 3 pi of zero (nearly always) one turn
  // up or down, counted without a branch (random angles would mispredict one); further out whole turns one by one,
  // and std::remainder for anything many turns out (a seed).
  if (!(std::abs(angle) < 3.0 * kIkPi)) {
    if (std::abs(angle) > 8.0 * kIkPi) angle = std::remainder(angle, kIkTwoPi);
    while (angle > kIkPi) angle -= kIkTwoPi;
    while (angle <= -kIkPi) angle += kIkTwoPi;
    return angle;
  }
  const int turns = static_cast<int>(angle > kIkPi) - static_cast<int>(angle <= -kIkPi);
  return angle - kIkTwoPi * turns;
}

// Below this sin(angle) the angle of a rotation is asin's series s + s^3/6 (the next term, 3 s^5/40, is below
// 1e-20 of s): the check of every solution meets tiny angles, and a library atan2 in each check is measurable.
inline constexpr double kSmallAngleSine = 1e-4;

// The angle whose sine and cosine these are (s >= 0).
inline double AngleFromSineCosine(double s, double c) {
  if (s < kSmallAngleSine && c > 0.0) return s + s * s * s / 6.0;
  return std::atan2(s, c);
}

// Wraps an angle of a joint into (-pi, pi], then moves it by whole turns into the limits where it is outside: to
// the representative nearest the seed angle (which matters for joints whose range exceeds 2 pi), or without a seed
// the one nearest zero. *within says whether it is within the limits.
inline double Representative(const JointRange& joint, double angle, const double* seed_angle, bool* within) {
  const double wrapped = WrapAngle(angle);
  const JointLimit& limit = joint.limit;
  // First choice: the representative nearest the seed for a joint of more than a turn, otherwise the wrapped
  // angle (a joint of at most one turn has no other representative within its limits). Rounded by hand:
  // std::round is a library call here.
  double preferred = wrapped;
  if (seed_angle != nullptr && joint.wide) {
    const double turns =
        std::clamp((*seed_angle - wrapped) * (1.0 / kIkTwoPi), joint.k_lowest - 1.0, joint.k_highest + 1.0);
    preferred += kIkTwoPi * static_cast<int>(turns + (turns >= 0.0 ? 0.5 : -0.5));
  }
  *within = true;
  if (limit.lower <= preferred && preferred <= limit.upper) return preferred;
  // The turns k that put wrapped + 2 k pi within the limits: k_min .. k_max, found from the few that can.
  int k_min = joint.k_lowest;
  while (k_min <= joint.k_highest && wrapped + kIkTwoPi * k_min < limit.lower) ++k_min;
  int k_max = joint.k_highest;
  while (k_max >= k_min && wrapped + kIkTwoPi * k_max > limit.upper) --k_max;
  if (k_min > k_max) {  // no representative within the limits
    *within = false;
    return wrapped;
  }
  // The one nearest the seed (|wrapped + 2 k pi - seed| is convex in k, so clamping its unconstrained optimum
  // is right), or without a seed the one nearest zero.
  double turns = 0.0;
  if (seed_angle != nullptr) turns = std::clamp((*seed_angle - wrapped) * (1.0 / kIkTwoPi), k_min - 1.0, k_max + 1.0);
  const int nearest = static_cast<int>(turns + (turns >= 0.0 ? 0.5 : -0.5));
  return wrapped + kIkTwoPi * std::clamp(nearest, k_min, k_max);
}

}  // namespace RMC_SIMD_NAMESPACE
}  // namespace rmc::internal

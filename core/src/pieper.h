// Pieper's closed-form inverse kinematics (Pieper 1968; Craig, "Introduction to Robotics", section 4.7) for a 6R
// arm in modified DH whose last three axes intersect: the wrist centre depends on theta1..theta3 only, so those
// come from its position (the elbow angle from one polynomial equation), and theta4..theta6 from the orientation
// that is left. Private to rmc_core: inverse_kinematics.cc idealises the robot, ik_candidates.cc calls this and
// checks every candidate by forward kinematics.
//
// The up to four arm solutions (elbow roots times shoulder branches) go through the same arithmetic side by side
// in SIMD lanes (lanes.h); every angle comes from one atan2 of the lanes at the end.
//
// Angles here are Craig's theta_i' = q_i + theta_offset_i, in radians, each in (-pi, pi].
//
// The geometry (plain values) is prepared once (pieper_geometry.cc); the solution, which works in lanes, is compiled
// once per SIMD target (simd_target.h), hence its inline namespace.
#pragma once

#include <array>

#include "lanes.h"
#include "rmc/core/frame.h"
#include "rmc/core/robot_model.h"
#include "simd_target.h"

namespace rmc::internal {

// A cos(t) + B sin(t) + C: every coordinate of the wrist centre seen from frame 2 is one of these in theta3.
struct Harmonic1 {
  double C = 0.0, A = 0.0, B = 0.0;
  double operator()(double c, double s) const { return A * c + B * s + C; }
};

// a0 + a1 cos(t) + b1 sin(t) + a2 cos(2t) + b2 sin(2t): products of two Harmonic1.
struct Harmonic2 {
  double a0 = 0.0, a1 = 0.0, b1 = 0.0, a2 = 0.0, b2 = 0.0;
};

// Which of Craig's position equations determine theta3.
enum class ElbowEquation {
  kQuartic,       // a1 != 0 and sin(alpha1) != 0: r and z together (the KUKA KR 15/2)
  kDistance,      // a1 = 0: r alone, a quadratic (Puma 560, CRS A465)
  kHeight,        // sin(alpha1) = 0: z alone, a quadratic
};

// The constants of the ideal geometry that the solution uses, in Craig's symbols (modified DH, frame 0' being
// frame 0 after the first link's alpha_0, a_0 and beta_0, which carry no joint).
struct PieperGeometry {
  double d1 = 0.0, a1 = 0.0, d2 = 0.0, a2 = 0.0, d3 = 0.0, a3 = 0.0, d4 = 0.0, d6 = 0.0;
  CosSin<double> alpha1{1.0, 0.0}, alpha2{1.0, 0.0}, alpha3{1.0, 0.0}, alpha4{1.0, 0.0}, alpha5{1.0, 0.0};
  ElbowEquation elbow = ElbowEquation::kQuartic;
  // Craig's f1, f2, f3 (the wrist centre in frame 2, before d2) and |f|^2 as functions of theta3.
  Harmonic1 f1, f2, f3, f_squared;
  double length_scale = 1.0;  // m, sum of the |a| and |d| of the arm, for relative thresholds
  // The quartic is the product of two quadratics that are known in closed form: cos(alpha1) = 0 and f3 does not
  // depend on theta3 (axes 2 and 3 parallel), as on the KR 15/2 and most industrial arms. The wrist centre's
  // coordinate along frame 1's y axis is then the constant -sin(alpha1) (f3 + d2), which gives theta1's two
  // branches directly, and each branch leaves one equation A cos(theta3) + B sin(theta3) + C = 0. MakePieperGeometry
  // sets it where it applies; false solves the quartic as such (tests compare the two).
  bool quartic_factors = false;
  // alpha4 and alpha5 are +-90 deg: the second wrist solution is exactly (t4 + pi, -t5, t6 + pi) of the first.
  bool perpendicular_wrist = false;
};

// Reads the ideal geometry (modified DH, spherical wrist: a4 = a5 = d5 = 0 and beta1..beta5 = 0). Throws
// std::invalid_argument when the position equations cannot determine the arm: a1 = 0 and sin(alpha1) = 0 at once,
// sin(alpha4) sin(alpha5) = 0, or theta3 not moving the wrist centre in the equation that has to determine it.
PieperGeometry MakePieperGeometry(const RobotModel& ideal_modified_dh);

enum class PieperOutcome {
  kSolved,                  // at least one candidate
  kWristCentreOutOfReach,   // no real elbow angle, or no shoulder angle for any of them
  kOrientationOutOfReach,   // the wrist centre is reachable, the orientation is not (|cos theta5| > 1)
};

inline constexpr int kMaxPieperCandidates = 8;

inline namespace RMC_SIMD_NAMESPACE {

// The candidates, lane by lane: lane k holds one arm solution (theta1..3) and its two wrist solutions (theta4..6),
// candidates (k, 0) and (k, 1). Angles are theta_i' in (-pi, pi] except the free values of a singular pose; lanes
// without a candidate hold angles of 0.
struct PieperArms {
  LaneMask wrist;     // the lane holds an arm solution whose wrist reaches the orientation: candidate (k, 0), and
                      // (k, 1) unless singular
  LaneMask singular;  // ... with axes 4 and 6 aligned: one wrist solution only, (k, 0)
  Lanes theta[3];             // theta1', theta2', theta3'
  Lanes wrist_theta[2][3];    // theta4', theta5', theta6' of the two wrist solutions
  // The second wrist solution is (theta4 +- pi, -theta5, theta6 +- pi) of the first, which gives the same rotation
  // exactly on a perpendicular wrist (PieperGeometry::perpendicular_wrist).
  bool mirrored = false;
  PieperOutcome outcome = PieperOutcome::kWristCentreOutOfReach;
};

// All candidates for frame 6 at X_06 (in frame 0'). free_theta holds theta' values for the angles that a singular
// pose leaves free: theta1 (wrist centre on axis 1), theta2 (wrist centre on axis 2) and theta4 (axes 4 and 6
// aligned, |sin(theta5)| below wrist_singularity_threshold: theta5 is set to 0 or pi and theta6 takes the rest).
// free_theta[2], [4] and [5] are not used.
//
// near_miss (rad) > 0 keeps poses just out of the ideal geometry's reach as candidates: an elbow root whose
// imaginary part is up to about near_miss, a shoulder or wrist angle whose cosine misses [-1, 1] by about
// near_miss^2 / 2, each taken at the nearest real value. That is for a real geometry whose own reach differs from
// the ideal one's by the size of the idealised offsets: its solutions near the boundary then still get a start.
void SolvePieper(const PieperGeometry& geometry, const Frame<double>& X_06, const std::array<double, 6>& free_theta,
                 double wrist_singularity_threshold, double near_miss, PieperArms* solutions);

}  // namespace RMC_SIMD_NAMESPACE
}  // namespace rmc::internal

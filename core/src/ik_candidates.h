// The closed-form stage of inverse kinematics: Pieper's candidates for one target as joint angles in the
// representation returned (wrapped, turned into the limits, nearest the seed), with their distances from the seed,
// on an ideal geometry their errors by forward kinematics, and which of them can be the same configuration. It works
// four arm solutions at a time in SIMD lanes, and is compiled once per SIMD target (simd_target.h); the interface is
// plain values, so that inverse_kinematics.cc, compiled once, can call either build.
#pragma once

#include <array>

#include "ik_angles.h"
#include "lane_kinematics.h"
#include "pieper.h"
#include "rmc/core/frame.h"
#include "rmc/core/inverse_kinematics.h"

namespace rmc::internal {

// What the stage needs of the robot, prepared once (inverse_kinematics.cc).
struct CandidateSetup {
  PieperGeometry pieper;  // the ideal geometry
  LaneChain chain;        // the real geometry, for the check
  std::array<JointRange, 6> joints;
  bool check = true;        // the geometry is ideal: check each candidate here (otherwise refinement does)
  double near_miss = 0.0;   // SolvePieper's near_miss (rad)
  double wrist_singularity_threshold = 0.0;
  // A checked candidate within both is converged and may be listed as it is: IkOptions' tolerances, but no looser
  // than what the solver accepts at all (kRejectTolerance in inverse_kinematics.cc).
  double position_tolerance_m = 0.0;
  double orientation_tolerance_rad = 0.0;
  // For a mirrored wrist solution (pieper.h): the tool point's distance from the wrist centre, and
  // 2 (|cos(alpha4)| + |cos(alpha5)|), what the mirror identity misses by on alpha4, alpha5 given as +-90 deg.
  double wrist_to_tool_m = 0.0;
  double mirror_alpha_error_rad = 0.0;
};

// The setup for a 6-joint robot: `robot` as given (joint limits), `mdh` its modified-DH form (theta offsets, wrist
// alphas, the real chain in `real_fk`), `ideal_mdh` the ideal geometry Pieper's method solves; tool_point_6 is the
// tool frame's origin in frame 6. `ideal`: the real geometry is the ideal one (candidates are checked here).
CandidateSetup MakeCandidateSetup(const RobotModel& robot, const RobotModel& mdh, const RobotModel& ideal_mdh,
                                  const PreparedChain<double>& real_chain, const Vec3<double>& tool_point_6, bool ideal,
                                  double near_miss, double wrist_singularity_threshold, double position_tolerance_m,
                                  double orientation_tolerance_rad);

// The candidates in arm order, each arm's first wrist solution before its second, as the solutions they become:
// q in the representation returned, within_limits, wrist_singular, and (with CandidateSetup::check) the errors by
// forward kinematics in position_error_m, orientation_error_rad, and converged where those are within the
// tolerances (always false without the check).
struct ClosedFormCandidates {
  PieperOutcome outcome = PieperOutcome::kWristCentreOutOfReach;
  int count = 0;
  std::array<IkSolution, kMaxPieperCandidates> solutions;
  std::array<double, kMaxPieperCandidates> distance;  // from the seed (0 without one)
  std::array<int, kMaxPieperCandidates> arm;          // the closed form's arm solution (lane)
  // Which candidates can be the same configuration (kDuplicateTolerance): the two wrist solutions of an arm, and
  // two arm solutions (a double root of the elbow, the shoulder's circle just touched).
  bool wrists_coincide[kLanes] = {};
  bool arms_coincide[kLanes][kLanes] = {};
  bool arm_has_twin[kLanes] = {};
  bool any_arms_coincide = false;
  bool any_wrists_coincide = false;  // of an arm with two wrist solutions
  bool all_converged = false;        // every candidate checked and converged
};

// Two joint angles closer than this (rad, modulo 2 pi) are the same: the wrist's two branches merging at
// sin(q5) = 0, the elbow's at a double root. Far above what refinement leaves (~1e-14), far below any real
// separation of branches that the tolerances can tell apart.
inline constexpr double kDuplicateTolerance = 1e-9;

// The candidates for frame 6 at X_06 and the tool point at p_0_tool, both in frame 0'; seed: joint angles (rad) to
// be nearest to, or null. One function per build, by name (RMC_SIMD_ENTRY), for the choice at run time in
// inverse_kinematics.cc: the baseline build always, the AVX2 one where core/CMakeLists.txt compiled it
// (RMC_HAVE_AVX2_BUILD).
void FindClosedFormCandidatesBaseline(const CandidateSetup& setup, const Frame<double>& X_06,
                                      const Vec3<double>& p_0_tool, const std::array<double, 6>* seed,
                                      ClosedFormCandidates* out);
void FindClosedFormCandidatesAvx2(const CandidateSetup& setup, const Frame<double>& X_06, const Vec3<double>& p_0_tool,
                                  const std::array<double, 6>* seed, ClosedFormCandidates* out);

}  // namespace rmc::internal

// Inverse kinematics of six-revolute arms whose last three axes intersect (Pieper, 1968; Craig, section 4.7),
// with a general first three joints, and its refinement for real (identified) geometries whose wrist axes no
// longer intersect exactly.
//
// The solver works on the modified-DH form of the robot (convention_conversion.h), in which the wrist centre is a
// function of the first three joints only. Targets are tool poses in the world frame: the base and tool
// transforms, the first link's (alpha_0, a_0) and the flange pair (a_6, alpha_6) are peeled off first.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "rmc/core/forward_kinematics.h"
#include "rmc/core/frame.h"
#include "rmc/core/robot_model.h"

namespace rmc {

using JointVector = std::array<double, 6>;

// Most solutions a 6R arm with a spherical wrist can have for one pose.
inline constexpr int kMaxIkSolutions = 8;

struct IkSolution {
  JointVector q{};              // rad, each wrapped into (-pi, pi] and then shifted by 2 pi into the limits if possible
                                // (SolveNearest / SolvePath: the representative q + 2 k pi within limits nearest
                                // the seed, which matters for joints whose range exceeds 2 pi)
  bool within_limits = false;   // every joint within the model's limits
  bool wrist_singular = false;  // axes 4 and 6 aligned: only q4 + q6 (or q4 - q6) is determined
  bool converged = false;       // both errors below IkOptions' tolerances (always so when the status is kOk)
  // |p_fk(q) - p_target| and the angle of R_fk(q)^T R_target, by forward kinematics of q. For the second wrist
  // solution of a perpendicular wrist on an ideal geometry, an upper bound: its partner's errors plus the rounding
  // that separates the two (about 1e-14; docs/kinematics-ik.md).
  double position_error_m = 0.0;
  double orientation_error_rad = 0.0;
};

enum class IkStatus {
  kOk,              // at least one converged solution within limits; only converged solutions are listed, sorted
                    // by distance to the seed if one was given (within limits first)
  kUnreachable,     // no real solution: the target is outside the workspace
  kNoSolutionWithinLimits,  // real solutions exist, none within the joint limits (solutions lists them)
  kNotConverged,    // refinement on the real geometry did not reach the tolerance (solutions lists the best)
  kInvalidInput,    // non-finite target or seed, or a rotation that is not orthonormal
};

const char* IkStatusName(IkStatus status);

struct IkResult {
  IkStatus status = IkStatus::kInvalidInput;
  std::string message = "not solved";
  std::vector<IkSolution> solutions;
};

struct IkOptions {
  // A solution is accepted when forward kinematics reproduces the target to these tolerances.
  double position_tolerance_m = 1e-12;
  double orientation_tolerance_rad = 1e-12;
  // Newton / Levenberg-Marquardt refinement on the real geometry: iterations per solution. Two or three do away from
  // singularities; within ~1e-2 rad of one (where the real geometry's solutions move furthest from the ideal ones)
  // some 20 to 30 are needed.
  int max_refinement_iterations = 50;
  // Below this sin(q5) the wrist is treated as singular (axes 4 and 6 aligned).
  double wrist_singularity_threshold = 1e-9;
  // SolveNearest and SolvePath keep at most this many solutions, nearest first. Candidates are checked (and on a
  // geometry that needs refinement, refined) nearest first until this many are found within limits, so 1 is the
  // fast choice when only the nearest solution is wanted.
  int max_nearest_solutions = kMaxIkSolutions;
  // The closed-form stage runs in a build for AVX2 where the processor has it, and in the baseline x86-64 build
  // otherwise; both give the same results to the last bit (docs/kinematics-ik.md). false keeps the baseline build
  // everywhere, for comparisons.
  bool use_avx2 = true;
};

class InverseKinematics {
 public:
  // Throws std::invalid_argument naming the reason when the robot is not a 6R arm whose ideal geometry has a
  // spherical wrist (after the idealisation described in docs/kinematics-ik.md) or is degenerate (a_1 = 0 and
  // sin(alpha_1) = 0 at once, sin(alpha_4) sin(alpha_5) = 0).
  explicit InverseKinematics(const RobotModel& model, IkOptions options = {});

  // True when the geometry itself has intersecting wrist axes (and nothing else was idealised), so Pieper's method
  // solves it directly; otherwise every solution is refined on the real geometry.
  bool is_ideal() const;

  // Which build of the closed-form stage this solver runs: "avx2" or "baseline" (IkOptions::use_avx2).
  const char* closed_form_build() const;

  // Every real solution (up to 8) for a tool pose in the world frame, each checked by forward kinematics on the
  // real geometry. status kOk means at least one solution lies within the joint limits.
  IkResult SolveAll(const Frame<double>& X_world_tool) const;

  // The solution nearest to `seed` (joint-space distance, angles compared modulo 2 pi except for joints whose range
  // exceeds 2 pi, which compare raw), preferring solutions within limits; solutions[0] is the choice, the others
  // follow by distance (at most IkOptions::max_nearest_solutions of them).
  IkResult SolveNearest(const Frame<double>& X_world_tool, const JointVector& seed) const;

  // Follows a path of targets from `start`, choosing each step's solution nearest the previous one. Returns one
  // result per target; the path stops at the first target whose status is not kOk, that is with no converged
  // solution within limits (its result says why and the rest are left out).
  std::vector<IkResult> SolvePath(const std::vector<Frame<double>>& targets, const JointVector& start) const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

}  // namespace rmc

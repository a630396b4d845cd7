// Inverse kinematics: Pieper's closed form on the ideal geometry (pieper.h), then every candidate checked by forward
// kinematics on the real geometry and, where the check fails, refined there by damped Newton steps.
// docs/kinematics-ik.md describes the method, the idealisation and the thresholds.
#include "rmc/core/inverse_kinematics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "pieper.h"
#include "rmc/core/convention_conversion.h"
#include "rmc/core/rigid_transform.h"

namespace rmc {

const char* IkStatusName(IkStatus status) {
  switch (status) {
    case IkStatus::kOk:
      return "ok";
    case IkStatus::kUnreachable:
      return "unreachable";
    case IkStatus::kNoSolutionWithinLimits:
      return "no_solution_within_limits";
    case IkStatus::kNotConverged:
      return "not_converged";
    case IkStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

// A candidate whose forward kinematics misses the target by more than this (m or rad) after refinement is not a
// solution at all (a spurious root, or a pose the real geometry cannot reach): it is dropped, never returned.
constexpr double kRejectTolerance = 1e-6;
// |R^T R - I| (largest entry) above this makes a target rotation invalid input. Poses computed in double are
// orthonormal to ~1e-15; a looser rotation could never be met to the default tolerances anyway.
constexpr double kOrthonormalityTolerance = 1e-9;
// Two solutions closer than this in every joint (rad, modulo 2 pi) are one: the wrist's two branches merging at
// sin(q5) = 0, the elbow's at a double root. Far above what refinement leaves (~1e-14), far below any real
// separation of branches that the tolerances can tell apart.
constexpr double kDuplicateTolerance = 1e-9;
// The idealisation zeroes the wrist offsets a4, a5, d5 and beta1..beta5. It is meant for calibration errors, not
// for a design offset: beyond these (relative to the arm's size, and in rad) Newton's method from the ideal
// solutions is no longer sure to land on the branch it started from, so such a robot is refused.
constexpr double kMaxIdealisedOffsetFraction = 0.01;
constexpr double kMaxIdealisedBeta = 0.01;
// A shoulder offset a1 below this fraction of the arm's size, or a sin(alpha1) below this, is a calibration error
// about a nominal zero and is zeroed too. Kept, it would call for the quartic with its roots in close pairs and
// theta2 from R / (2 a1), both ill-conditioned; zeroed, the nominal design's quadratic solves the ideal geometry.
constexpr double kNearZeroShoulder = 1e-3;
// On a geometry that needs refinement, poses just outside the ideal geometry's reach (whose boundary is off by about
// the idealised offsets) still give starting candidates: elbow roots whose imaginary part is up to this (in
// u = tan(psi / 2); about twice that in theta3), taken as two starts either side of their real part. Near a fold of
// the workspace (the stretched elbow) an offset of 1e-4 of the arm's size moves a root by ~0.03 rad and 1e-3 by
// ~0.1, so this leaves a margin; a start that leads nowhere is dropped after refinement (costing time only there).
constexpr double kNearMissAngle = 0.2;
// Damped Newton: the Marquardt damping lambda (a fraction of J^T J's own diagonal) taken when a Newton step fails
// to lower the error, which happens only near a singularity. Nielsen's rule then adapts lambda to how well the
// linear model predicted each step; below kDampingFloor it returns to 0, Newton's step and its quadratic
// convergence (set lower, a stretch of good steps is needed first: jumping back at once would only fail again).
constexpr double kFirstDamping = 1e-6;
constexpr double kDampingFloor = 1e-12;
// Damping this large means steps of almost nothing along the gradient: a local minimum of the error that is not a
// solution (a spurious start, or a pose the real geometry cannot reach). Refinement gives up there.
constexpr double kGiveUpDamping = 1e8;

double WrapAngle(double angle) {
  // Into (-pi, pi]; an angle already in range comes back unchanged. The angles here are almost always within a
  // few turns, where this is much cheaper than std::remainder; that takes anything further (a seed of many turns).
  if (std::abs(angle) > 8.0 * kPi) angle = std::remainder(angle, kTwoPi);
  while (angle > kPi) angle -= kTwoPi;
  while (angle <= -kPi) angle += kTwoPi;
  return angle;
}

// Below this sin(angle) the angle of a rotation is asin's series s + s^3/6 (the next term, 3 s^5/40, is below
// 1e-20 of s): the check of every solution meets tiny angles, and a library atan2 in each check is measurable.
constexpr double kSmallAngleSine = 1e-4;

// The angle of rotation E, from sin = |vee(E - E^T)| / 2 and cos = (trace E - 1) / 2.
double RotationAngle(const Mat3<double>& E) {
  const Vec3<double> twice_sin_axis(E(2, 1) - E(1, 2), E(0, 2) - E(2, 0), E(1, 0) - E(0, 1));
  const double s = 0.5 * twice_sin_axis.norm();
  const double c = 0.5 * (E.trace() - 1.0);
  if (s < kSmallAngleSine && c > 0.0) return s + s * s * s / 6.0;
  return std::atan2(s, c);
}

// Position error |p_fk - p_target| and the angle of R_fk^T R_target.
struct PoseError {
  double position_m = 0.0;
  double orientation_rad = 0.0;
};

PoseError Compare(const Frame<double>& fk, const Frame<double>& target) {
  PoseError error;
  error.position_m = (fk.p - target.p).norm();
  const Mat3<double> E = fk.R.transpose() * target.R;
  error.orientation_rad = RotationAngle(E);
  return error;
}

// Stable sort of at most 8 items in place: std::stable_sort would take a heap buffer for it.
template <typename T, typename Less>
void InsertionSort(T* items, int count, Less less) {
  for (int k = 1; k < count; ++k) {
    T item = items[k];
    int j = k;
    for (; j > 0 && less(item, items[j - 1]); --j) items[j] = items[j - 1];
    items[j] = item;
  }
}

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

void Require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument("InverseKinematics: " + message);
}

std::string Describe(const char* what, double value) {
  std::ostringstream out;
  out << what << " = " << value;
  return out.str();
}

}  // namespace

struct InverseKinematics::Impl {
  IkOptions options;
  bool ideal = true;
  // Forward kinematics of the real geometry in modified DH (the same elementary motions as the model as given,
  // so the same poses to the last bit): the check of every solution, and the joint frames for the refinement.
  Kinematics fk;
  internal::PieperGeometry pieper;
  Frame<double> X_0_world;  // frame 0' (after base and alpha_0, a_0, beta_0) from the world
  Frame<double> X_tool_6;   // frame 6 from the tool (inverse of the flange pair and the tool transform)
  std::array<double, 6> theta_offset{};
  std::array<JointLimit, 6> limits{};
  std::array<bool, 6> wide_joint{};  // range above 2 pi: representatives q + 2 k pi differ, compare raw angles
  std::array<int, 6> k_lowest{}, k_highest{};  // the turns k that can put some angle of (-pi, pi] into the limits

  Impl(const RobotModel& robot, const IkOptions& ik_options);

  IkResult Solve(const Frame<double>& X_world_tool, const JointVector* seed, int max_within_limits) const;

 private:
  struct Candidate {
    IkSolution solution;
    double distance = 0.0;
  };
  bool ChooseRepresentatives(const JointVector* seed, JointVector* q) const;
  double Distance(const JointVector& q, const JointVector& seed) const;
  bool Converged(const PoseError& error) const {
    return error.position_m <= options.position_tolerance_m && error.orientation_rad <= options.orientation_tolerance_rad;
  }
  PoseError Refine(const Frame<double>& target, JointVector* q) const;
};

namespace {

// The model, once it is known to be a valid 6-joint robot (before anything is prepared from it).
const RobotModel& SixJointRobot(const RobotModel& robot) {
  const std::string problem = ValidateRobotModel(robot);
  Require(problem.empty(), problem);
  Require(robot.num_joints() == 6, "robot '" + robot.name + "' has " + std::to_string(robot.num_joints()) +
                                       " joints; Pieper's method needs 6");
  return robot;
}

RobotModel ModifiedDH(const RobotModel& robot) {
  return robot.convention == Convention::kModifiedDH ? robot : ToModifiedDH(robot);
}

}  // namespace

InverseKinematics::Impl::Impl(const RobotModel& robot, const IkOptions& ik_options)
    : options(ik_options), fk(ModifiedDH(SixJointRobot(robot))) {
  Require(options.position_tolerance_m > 0.0 && options.orientation_tolerance_rad > 0.0 &&
              std::isfinite(options.position_tolerance_m) && std::isfinite(options.orientation_tolerance_rad),
          "tolerances must be finite and positive");
  Require(options.max_refinement_iterations >= 0, "max_refinement_iterations must not be negative");
  Require(options.wrist_singularity_threshold >= 0.0 && options.wrist_singularity_threshold < 1.0,
          "wrist_singularity_threshold must be in [0, 1)");
  Require(options.max_nearest_solutions >= 1, "max_nearest_solutions must be at least 1");

  const RobotModel mdh = ModifiedDH(robot);
  for (int i = 0; i < 6; ++i) {
    theta_offset[i] = mdh.links[i].theta_offset;
    limits[i] = robot.joint_limits[i];
    wide_joint[i] = limits[i].upper - limits[i].lower > kTwoPi;
    k_lowest[i] = static_cast<int>(std::ceil((limits[i].lower - kPi) / kTwoPi));
    k_highest[i] = static_cast<int>(std::floor((limits[i].upper + kPi) / kTwoPi));
  }

  // The ideal geometry: a spherical wrist (a4 = a5 = d5 = 0, beta3 = beta4 = beta5 = 0) and no beta in the arm
  // (beta1 = beta2 = 0, which Craig's position equations assume). Everything else is kept.
  RobotModel ideal_model = mdh;
  double length_scale = 0.0;
  for (const Link& link : mdh.links) length_scale += std::abs(link.a) + std::abs(link.d);
  auto idealise = [&](double* value, const char* name, double limit) {
    if (*value == 0.0) return;
    ideal = false;
    Require(std::abs(*value) <= limit,
            "robot '" + robot.name + "' has a non-spherical wrist that is not a calibration error (" +
                Describe(name, *value) + "); Pieper's method needs the last three axes to (nearly) intersect");
    *value = 0.0;
  };
  const double max_offset = kMaxIdealisedOffsetFraction * length_scale;
  idealise(&ideal_model.links[4].a, "a_4 (m)", max_offset);
  idealise(&ideal_model.links[5].a, "a_5 (m)", max_offset);
  idealise(&ideal_model.links[4].d, "d_5 (m)", max_offset);
  const char* beta_names[] = {"", "beta_1 (rad)", "beta_2 (rad)", "beta_3 (rad)", "beta_4 (rad)", "beta_5 (rad)"};
  for (int i = 1; i <= 5; ++i) idealise(&ideal_model.links[i].beta, beta_names[i], kMaxIdealisedBeta);
  Link& shoulder = ideal_model.links[1];  // alpha_1, a_1
  if (shoulder.a != 0.0 && std::abs(shoulder.a) <= kNearZeroShoulder * length_scale) {
    shoulder.a = 0.0;
    ideal = false;
  }
  if (std::sin(shoulder.alpha) != 0.0 && std::abs(std::sin(shoulder.alpha)) <= kNearZeroShoulder) {
    shoulder.alpha = std::cos(shoulder.alpha) > 0.0 ? 0.0 : kPi;
    ideal = false;
  }
  pieper = internal::MakePieperGeometry(ideal_model);

  // X_world_tool = X_world_0' * X_0'_6 * Tx(a6) Rx(alpha6) * X_flange_tool.
  Frame<double> X_world_0 = FrameOf(mdh.base);
  X_world_0.TranslateLocal(Axis::kX, mdh.links[0].a);
  X_world_0.RotateLocal(Axis::kX, MakeCosSin(mdh.links[0].alpha));
  X_world_0.RotateLocal(Axis::kY, MakeCosSin(mdh.links[0].beta));
  X_0_world = X_world_0.Inverse();
  Frame<double> X_6_tool;
  X_6_tool.TranslateLocal(Axis::kX, mdh.flange_a);
  X_6_tool.RotateLocal(Axis::kX, MakeCosSin(mdh.flange_alpha));
  X_6_tool = X_6_tool * FrameOf(mdh.tool);
  X_tool_6 = X_6_tool.Inverse();
}

// Wraps every angle into (-pi, pi], then moves it by whole turns into the limits where it is outside: to the
// representative nearest the seed (which matters for joints whose range exceeds 2 pi), or without a seed the one
// nearest zero. Returns whether every joint is within its limits.
bool InverseKinematics::Impl::ChooseRepresentatives(const JointVector* seed, JointVector* q) const {
  bool within = true;
  for (int i = 0; i < 6; ++i) {
    const double wrapped = WrapAngle((*q)[i]);
    const JointLimit& limit = limits[i];
    // First choice: the representative nearest the seed for a joint of more than a turn, otherwise the wrapped
    // angle (a joint of at most one turn has no other representative within its limits). Rounded by hand:
    // std::round is a library call here.
    double preferred = wrapped;
    if (seed != nullptr && wide_joint[i]) {
      const double turns = std::clamp(((*seed)[i] - wrapped) * (1.0 / kTwoPi), k_lowest[i] - 1.0, k_highest[i] + 1.0);
      preferred += kTwoPi * static_cast<int>(turns + (turns >= 0.0 ? 0.5 : -0.5));
    }
    if (limit.lower <= preferred && preferred <= limit.upper) {
      (*q)[i] = preferred;
      continue;
    }
    // The turns k that put wrapped + 2 k pi within the limits: k_min .. k_max, found from the few that can.
    int k_min = k_lowest[i];
    while (k_min <= k_highest[i] && wrapped + kTwoPi * k_min < limit.lower) ++k_min;
    int k_max = k_highest[i];
    while (k_max >= k_min && wrapped + kTwoPi * k_max > limit.upper) --k_max;
    if (k_min > k_max) {  // no representative within the limits
      (*q)[i] = wrapped;
      within = false;
      continue;
    }
    // The one nearest the seed (|wrapped + 2 k pi - seed| is convex in k, so clamping its unconstrained optimum
    // is right), or without a seed the one nearest zero.
    double turns = 0.0;
    if (seed != nullptr) turns = std::clamp(((*seed)[i] - wrapped) * (1.0 / kTwoPi), k_min - 1.0, k_max + 1.0);
    const int nearest = static_cast<int>(turns + (turns >= 0.0 ? 0.5 : -0.5));
    (*q)[i] = wrapped + kTwoPi * std::clamp(nearest, k_min, k_max);
  }
  return within;
}

double InverseKinematics::Impl::Distance(const JointVector& q, const JointVector& seed) const {
  double sum = 0.0;
  for (int i = 0; i < 6; ++i) {
    // A joint that can turn more than once around has to travel the raw difference; others compare modulo 2 pi.
    const double d = wide_joint[i] ? q[i] - seed[i] : WrapAngle(q[i] - seed[i]);
    sum += d * d;
  }
  return std::sqrt(sum);
}

// Newton's method with Levenberg-Marquardt damping on the 6-D pose error e = [p_target - p; w], w the small
// rotation taking R to R_target (w = vee(E - E^T) / 2 with E = R_target R^T, sin(angle) times the axis: the same
// first derivative as the exact rotation vector, so Newton still converges quadratically). The geometric Jacobian
// of the real geometry comes from the joint axes: joint i with axis z_i through o_i has the column
// [z_i x (p - o_i); z_i]. A step is the plain Newton step (J^T J)^-1 J^T e = J^-1 e while steps succeed; when one
// fails to lower |e| (near a singularity) it becomes (J^T J + lambda diag(J^T J))^-1 J^T e with a growing lambda.
// On return q holds the best configuration found and the result its errors, from forward kinematics at q.
PoseError InverseKinematics::Impl::Refine(const Frame<double>& target, JointVector* q) const {
  struct Evaluation {
    std::array<Frame<double>, 6> joints;  // frame i sits on axis i + 1 (modified DH)
    Frame<double> X;
    Vector6 e;
    double cost = 0.0;
  };
  auto evaluate = [&](const JointVector& at, Evaluation* out) {
    NoRecorder none;
    out->X = ToolPose(fk.chain(), at.data(), none, out->joints.data());
    out->e.head<3>() = target.p - out->X.p;
    const Mat3<double> E = target.R * out->X.R.transpose();
    out->e.tail<3>() = 0.5 * Vec3<double>(E(2, 1) - E(1, 2), E(0, 2) - E(2, 0), E(1, 0) - E(0, 1));
    out->cost = out->e.squaredNorm();
  };
  Evaluation current;
  Evaluation trial;
  evaluate(*q, &current);
  PoseError error = Compare(current.X, target);
  double damping = 0.0;  // lambda, a fraction of J^T J's diagonal: 0 is Newton's step
  double growth = 2.0;   // lambda's factor after a failed step, doubled after each failure in a row (Nielsen)
  auto fail = [&]() {
    damping = damping == 0.0 ? kFirstDamping : damping * growth;
    growth *= 2.0;
  };
  for (int iteration = 0; iteration < options.max_refinement_iterations && !Converged(error); ++iteration) {
    if (damping > kGiveUpDamping) break;
    Matrix6 J;
    for (int i = 0; i < 6; ++i) {
      const Vec3<double> z = current.joints[i].R.col(2);
      J.block<3, 1>(0, i) = z.cross(current.X.p - current.joints[i].p);
      J.block<3, 1>(3, i) = z;
    }
    // Normal equations by Cholesky: a third of the cost of a pivoted LU of J, and accurate enough, since each
    // step only needs a few correct digits for the error to keep shrinking quadratically.
    const Matrix6 A = J.transpose() * J;
    const Vector6 gradient = J.transpose() * current.e;
    Matrix6 damped = A;
    damped.diagonal() *= 1.0 + damping;
    const Eigen::LLT<Matrix6> cholesky(damped);
    if (cholesky.info() != Eigen::Success) {  // J singular to rounding: damp and retry
      fail();
      continue;
    }
    const Vector6 step = cholesky.solve(gradient);
    JointVector next = *q;
    for (int i = 0; i < 6; ++i) next[i] += step[i];
    evaluate(next, &trial);
    // Gain ratio: the actual decrease of |e|^2 over the decrease the linear model predicts for this step.
    const double predicted = 2.0 * step.dot(gradient) - step.dot(A * step);
    const double gain = (current.cost - trial.cost) / predicted;
    if (std::isfinite(trial.cost) && trial.cost < current.cost && gain > 0.0) {
      *q = next;
      std::swap(current, trial);
      error = Compare(current.X, target);
      // A good model (gain near 1) shrinks lambda by up to 3, a poor one (gain near 0) grows it by up to 2.
      damping *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * gain - 1.0, 3));
      if (damping < kDampingFloor) damping = 0.0;
      growth = 2.0;
    } else {
      fail();
    }
  }
  return error;
}

IkResult InverseKinematics::Impl::Solve(const Frame<double>& X_world_tool, const JointVector* seed,
                                        int max_within_limits) const {
  IkResult result;
  // Input: finite, and a proper rotation.
  if (!X_world_tool.R.allFinite() || !X_world_tool.p.allFinite()) {
    result.message = "target pose has a non-finite value";
    return result;
  }
  const double orthonormality =
      (X_world_tool.R.transpose() * X_world_tool.R - Mat3<double>::Identity()).cwiseAbs().maxCoeff();
  if (!(orthonormality <= kOrthonormalityTolerance) || X_world_tool.R.determinant() < 0.0) {
    result.message = Describe("target rotation is not a proper orthonormal matrix: |R^T R - I| max", orthonormality);
    return result;
  }
  if (seed != nullptr) {
    for (double angle : *seed) {
      if (!std::isfinite(angle)) {
        result.message = "seed has a non-finite joint angle";
        return result;
      }
    }
  }

  // Frame 6 in frame 0', and the values for the angles that a singular pose leaves free (the seed's, or q = 0).
  const Frame<double> X_06 = X_0_world * X_world_tool * X_tool_6;
  std::array<double, 6> free_theta = theta_offset;
  if (seed != nullptr) {
    for (int i = 0; i < 6; ++i) free_theta[i] += (*seed)[i];
  }
  internal::PieperSolutions pieper_solutions;
  internal::SolvePieper(pieper, X_06, free_theta, options.wrist_singularity_threshold, ideal ? 0.0 : kNearMissAngle,
                        &pieper_solutions);
  if (pieper_solutions.count == 0) {
    result.status = IkStatus::kUnreachable;
    result.message = pieper_solutions.outcome == internal::PieperOutcome::kOrientationOutOfReach
                         ? "no real solution: the wrist centre is reachable but the orientation is not"
                         : "no real solution: the wrist centre is out of reach";
    return result;
  }

  // Candidates as joint angles, nearest the seed first when there is one (within limits before the others).
  const int count = pieper_solutions.count;
  std::array<Candidate, internal::kMaxPieperCandidates> candidates;
  for (int k = 0; k < count; ++k) {
    const internal::PieperCandidate& from = pieper_solutions.candidates[k];
    IkSolution& solution = candidates[k].solution;
    for (int i = 0; i < 6; ++i) solution.q[i] = from.theta[i] - theta_offset[i];
    solution.within_limits = ChooseRepresentatives(seed, &solution.q);
    solution.wrist_singular = from.wrist_singular;
    candidates[k].distance = seed != nullptr ? Distance(solution.q, *seed) : 0.0;
  }
  auto nearer = [](const Candidate& a, const Candidate& b) {
    if (a.solution.within_limits != b.solution.within_limits) return a.solution.within_limits;
    return a.distance < b.distance;
  };
  if (seed != nullptr) InsertionSort(candidates.data(), count, nearer);

  // Check each by forward kinematics on the real geometry; refine where that misses the tolerances. A nearest
  // solve stops once it has as many converged solutions within limits as it was asked for.
  std::array<Candidate, internal::kMaxPieperCandidates> kept;
  int kept_count = 0;
  int accepted_within = 0;
  auto is_duplicate = [&](const JointVector& q) {
    for (int j = 0; j < kept_count; ++j) {
      int i = 0;
      while (i < 6 && std::abs(WrapAngle(q[i] - kept[j].solution.q[i])) < kDuplicateTolerance) ++i;
      if (i == 6) return true;
    }
    return false;
  };
  for (int k = 0; k < count && accepted_within < max_within_limits; ++k) {
    Candidate candidate = candidates[k];
    IkSolution& solution = candidate.solution;
    if (is_duplicate(solution.q)) continue;
    // On an ideal geometry the closed form is the answer unless rounding spoilt it; otherwise it is the start.
    PoseError error{kRejectTolerance * 2.0, kRejectTolerance * 2.0};
    if (ideal) error = Compare(fk.Tool(solution.q.data()), X_world_tool);
    if (!Converged(error)) {
      const JointVector start = solution.q;
      error = Refine(X_world_tool, &solution.q);
      if (is_duplicate(solution.q)) {
        // Near a fold of the workspace the real geometry's two solutions straddle the ideal ones, and this start
        // went to the one another start already found: the other lies about as far on the other side of it.
        JointVector mirrored;
        for (int i = 0; i < 6; ++i) mirrored[i] = 2.0 * start[i] - solution.q[i];
        solution.q = mirrored;
        error = Refine(X_world_tool, &solution.q);
        if (is_duplicate(solution.q)) continue;
      }
      const JointVector refined = solution.q;
      solution.within_limits = ChooseRepresentatives(seed, &solution.q);
      if (solution.q != refined) error = Compare(fk.Tool(solution.q.data()), X_world_tool);
      if (is_duplicate(solution.q)) continue;
      const double sin_q5 = std::sin(solution.q[4] + theta_offset[4]);
      solution.wrist_singular = solution.wrist_singular || std::abs(sin_q5) < options.wrist_singularity_threshold;
      if (seed != nullptr) candidate.distance = Distance(solution.q, *seed);
    }
    if (!(error.position_m <= kRejectTolerance && error.orientation_rad <= kRejectTolerance)) continue;
    solution.position_error_m = error.position_m;
    solution.orientation_error_rad = error.orientation_rad;
    solution.converged = Converged(error);
    if (solution.converged && solution.within_limits) ++accepted_within;
    kept[kept_count++] = candidate;
  }

  // Status, and which solutions are listed: with a converged solution within limits, the converged ones only.
  if (kept_count == 0) {
    result.status = IkStatus::kUnreachable;
    result.message = "no real solution: no candidate reproduces the target on the real geometry";
    return result;
  }
  int converged_count = 0;
  int within_count = 0;
  double best_position = kRejectTolerance, best_orientation = kRejectTolerance;
  for (int k = 0; k < kept_count; ++k) {
    const IkSolution& solution = kept[k].solution;
    converged_count += solution.converged ? 1 : 0;
    within_count += solution.within_limits ? 1 : 0;
    best_position = std::min(best_position, solution.position_error_m);
    best_orientation = std::min(best_orientation, solution.orientation_error_rad);
  }
  if (accepted_within > 0) {
    result.status = IkStatus::kOk;
    result.message = "ok";
  } else if (within_count > 0 || converged_count == 0) {
    result.status = IkStatus::kNotConverged;
    std::ostringstream message;
    message << "refinement did not reach the tolerances; best errors " << best_position << " m, " << best_orientation
            << " rad";
    result.message = message.str();
  } else {
    result.status = IkStatus::kNoSolutionWithinLimits;
    result.message = std::to_string(kept_count) + " solutions, none within the joint limits";
  }
  if (seed != nullptr) {
    InsertionSort(kept.data(), kept_count, [&](const Candidate& a, const Candidate& b) {
      if (a.solution.converged != b.solution.converged) return a.solution.converged;
      return nearer(a, b);
    });
  }
  result.solutions.reserve(kept_count);
  for (int k = 0; k < kept_count; ++k) {
    if (result.status == IkStatus::kOk && !kept[k].solution.converged) continue;
    if (seed != nullptr && static_cast<int>(result.solutions.size()) >= max_within_limits) break;
    result.solutions.push_back(kept[k].solution);
  }
  return result;
}

InverseKinematics::InverseKinematics(const RobotModel& model, IkOptions options)
    : impl_(std::make_shared<const Impl>(model, options)) {}

bool InverseKinematics::is_ideal() const { return impl_->ideal; }

IkResult InverseKinematics::SolveAll(const Frame<double>& X_world_tool) const {
  return impl_->Solve(X_world_tool, nullptr, kMaxIkSolutions);
}

IkResult InverseKinematics::SolveNearest(const Frame<double>& X_world_tool, const JointVector& seed) const {
  return impl_->Solve(X_world_tool, &seed, impl_->options.max_nearest_solutions);
}

std::vector<IkResult> InverseKinematics::SolvePath(const std::vector<Frame<double>>& targets,
                                                   const JointVector& start) const {
  std::vector<IkResult> results;
  results.reserve(targets.size());
  JointVector previous = start;
  for (const Frame<double>& target : targets) {
    results.push_back(SolveNearest(target, previous));
    if (results.back().status != IkStatus::kOk) break;
    previous = results.back().solutions.front().q;
  }
  return results;
}

}  // namespace rmc

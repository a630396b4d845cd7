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

#include <Eigen/LU>

#include "ik_candidates.h"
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

// A candidate whose forward kinematics misses the target by more than this (m or rad) after refinement is not a
// solution at all (a spurious root, or a pose the real geometry cannot reach): it is dropped, never returned.
constexpr double kRejectTolerance = 1e-6;
// |R^T R - I| (largest entry) above this makes a target rotation invalid input. Poses computed in double are
// orthonormal to ~1e-15; a looser rotation could never be met to the default tolerances anyway.
constexpr double kOrthonormalityTolerance = 1e-9;
// The idealisation zeroes the wrist offsets a4, a5, d5 and beta1..beta5. It is meant for calibration errors, not
// for a design offset: beyond these (relative to the arm's size, and in rad) Newton's method from the ideal
// solutions is no longer sure to land on the branch it started from, so such a robot is refused.
constexpr double kMaxIdealisedOffsetFraction = 0.01;
constexpr double kMaxIdealisedBeta = 0.01;
// A shoulder offset a1 below this fraction of the arm's size, or a sin(alpha1) below this, is a calibration error
// about a nominal zero and is zeroed too. Kept, it would call for the quartic with its roots in close pairs and
// theta2 from R / (2 a1), both ill-conditioned; zeroed, the nominal design's quadratic solves the ideal geometry.
constexpr double kNearZeroShoulder = 1e-3;
// A cosine or sine this small is a nominal zero given in double (cos(90 deg) comes out as 6e-17), not an error.
constexpr double kNominalZero = 1e-12;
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

// The angle of rotation E, from sin = |vee(E - E^T)| / 2 and cos = (trace E - 1) / 2.
double RotationAngle(const Mat3<double>& E) {
  const Vec3<double> twice_sin_axis(E(2, 1) - E(1, 2), E(0, 2) - E(2, 0), E(1, 0) - E(0, 1));
  return internal::AngleFromSineCosine(0.5 * twice_sin_axis.norm(), 0.5 * (E.trace() - 1.0));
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

// max |R^T R - I| (largest entry): the six distinct dot products of R's columns, written out (Eigen's product and
// reduction took a tenth of a whole solve).
double OrthonormalityError(const Mat3<double>& R) {
  const Vec3<double> x = R.col(0), y = R.col(1), z = R.col(2);
  const double diagonal = std::max({std::abs(x.dot(x) - 1.0), std::abs(y.dot(y) - 1.0), std::abs(z.dot(z) - 1.0)});
  const double off_diagonal = std::max({std::abs(x.dot(y)), std::abs(x.dot(z)), std::abs(y.dot(z))});
  return std::max(diagonal, off_diagonal);  // R is finite (checked first), so no NaN is lost here
}

double Determinant(const Mat3<double>& R) { return R.col(0).dot(R.col(1).cross(R.col(2))); }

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

// x = A^-1 b for a symmetric positive definite 6 x 6 A, by Cholesky (A = L L^T). Returns false where a pivot is
// not positive, as Eigen::LLT reports failure; written out because Eigen's general LLT and its triangular solves
// took four times the arithmetic for this fixed size, twice in every Newton step.
bool SolveCholesky(const Matrix6& A, const Vector6& b, Vector6* x) {
  double L[6][6];
  for (int j = 0; j < 6; ++j) {
    double pivot = A(j, j);
    for (int k = 0; k < j; ++k) pivot -= L[j][k] * L[j][k];
    if (!(pivot > 0.0)) return false;
    L[j][j] = std::sqrt(pivot);
    const double inverse = 1.0 / L[j][j];
    for (int i = j + 1; i < 6; ++i) {
      double v = A(i, j);
      for (int k = 0; k < j; ++k) v -= L[i][k] * L[j][k];
      L[i][j] = v * inverse;
    }
  }
  double y[6];
  for (int i = 0; i < 6; ++i) {  // L y = b
    double v = b[i];
    for (int k = 0; k < i; ++k) v -= L[i][k] * y[k];
    y[i] = v / L[i][i];
  }
  for (int i = 5; i >= 0; --i) {  // L^T x = y
    double v = y[i];
    for (int k = i + 1; k < 6; ++k) v -= L[k][i] * (*x)[k];
    (*x)[i] = v / L[i][i];
  }
  return true;
}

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
  Frame<double> X_0_world;  // frame 0' (after base and alpha_0, a_0, beta_0) from the world
  Frame<double> X_tool_6;   // frame 6 from the tool (inverse of the flange pair and the tool transform)
  bool base_is_frame_0 = false;  // X_0_world is exactly the identity (no base transform, alpha_0, a_0, beta_0)
  bool tool_is_frame_6 = false;  // X_tool_6 is exactly the identity
  // The closed-form stage (ik_candidates.h): what it needs of the robot, and the build for this processor.
  internal::CandidateSetup setup;
  decltype(&internal::FindClosedFormCandidatesBaseline) find_candidates = internal::FindClosedFormCandidatesBaseline;
  const char* build_name = "baseline";

  Impl(const RobotModel& robot, const IkOptions& ik_options);

  IkResult Solve(const Frame<double>& X_world_tool, const JointVector* seed, int max_within_limits) const;

 private:
  struct Candidate {
    IkSolution solution;
    double distance = 0.0;
    PoseError check;  // the closed form's errors, on an ideal geometry
    int arm = 0;      // the closed form's arm solution
    bool refined = false;
  };
  bool ListCheckedCandidates(const internal::ClosedFormCandidates& found, IkResult* result) const;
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
  // An arm with a shoulder offset (the quartic) whose axes 1, 2 are perpendicular and axes 2, 3 parallel but for a
  // calibration error: those errors are zeroed as well, which gives the quartic's known factors (pieper.h) instead
  // of Ferrari's method on roots that come in close pairs.
  Link& elbow = ideal_model.links[2];  // alpha_2
  const bool quartic_arm = shoulder.a != 0.0 && std::sin(shoulder.alpha) != 0.0;
  const double cos_alpha1 = std::cos(shoulder.alpha), sin_alpha2 = std::sin(elbow.alpha);
  if (quartic_arm && std::abs(cos_alpha1) <= kNearZeroShoulder && std::abs(sin_alpha2) <= kNearZeroShoulder &&
      (std::abs(cos_alpha1) > kNominalZero || std::abs(sin_alpha2) > kNominalZero)) {
    shoulder.alpha = std::sin(shoulder.alpha) > 0.0 ? kPi / 2.0 : -kPi / 2.0;
    elbow.alpha = std::cos(elbow.alpha) > 0.0 ? 0.0 : kPi;
    ideal = false;
  }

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
  auto is_identity = [](const Frame<double>& X) { return X.R == Mat3<double>::Identity() && X.p == Vec3<double>::Zero(); };
  base_is_frame_0 = is_identity(X_0_world);
  tool_is_frame_6 = is_identity(X_tool_6);
  setup = internal::MakeCandidateSetup(robot, mdh, ideal_model, fk.chain(), X_6_tool.p, ideal,
                                      ideal ? 0.0 : kNearMissAngle, options.wrist_singularity_threshold,
                                      std::min(options.position_tolerance_m, kRejectTolerance),
                                      std::min(options.orientation_tolerance_rad, kRejectTolerance));
#if defined(RMC_HAVE_AVX2_BUILD)
  // The AVX2 build of the closed-form stage gives the same results to the last bit (lanes.h), in about two thirds
  // of the time (docs/performance.md). SLEEF's AVX2 sincos, which it calls, needs FMA as well.
  if (options.use_avx2 && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
    find_candidates = internal::FindClosedFormCandidatesAvx2;
    build_name = "avx2";
  }
#endif
}

// The usual SolveAll on an ideal geometry: every candidate met the tolerances in its check and no two arm solutions
// coincide, so nothing is refined, sorted or compared one by one, and the candidates are the answer as they are
// (what the general path of Solve gives for them, in the same order). Returns false, leaving *result alone, where
// that does not hold.
bool InverseKinematics::Impl::ListCheckedCandidates(const internal::ClosedFormCandidates& found,
                                                    IkResult* result) const {
  // (The second wrist solution of an arm whose two wrists coincide is the first: the general path drops it.)
  if (!found.all_converged || found.any_arms_coincide || found.any_wrists_coincide) return false;
  bool any_within = false;
  for (int k = 0; k < found.count; ++k) any_within = any_within || found.solutions[k].within_limits;
  result->solutions.assign(found.solutions.begin(), found.solutions.begin() + found.count);
  if (any_within) {
    result->status = IkStatus::kOk;
    result->message = std::string("ok");  // moved in: assigning the literal took a library call
  } else {
    result->status = IkStatus::kNoSolutionWithinLimits;
    result->message = std::to_string(found.count) + " solutions, none within the joint limits";
  }
  return true;
}

bool InverseKinematics::Impl::ChooseRepresentatives(const JointVector* seed, JointVector* q) const {
  bool all_within = true;
  for (int i = 0; i < 6; ++i) {
    bool within = true;
    (*q)[i] = internal::Representative(setup.joints[i], (*q)[i], seed != nullptr ? &(*seed)[i] : nullptr, &within);
    all_within = all_within && within;
  }
  return all_within;
}

double InverseKinematics::Impl::Distance(const JointVector& q, const JointVector& seed) const {
  double sum = 0.0;
  for (int i = 0; i < 6; ++i) {
    // A joint that can turn more than once around has to travel the raw difference; others compare modulo 2 pi.
    const double d = setup.joints[i].wide ? q[i] - seed[i] : internal::WrapAngle(q[i] - seed[i]);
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
    PoseError error;  // what Compare gives, from the same E: the angle of E = R_target R^T is that of R^T R_target
  };
  auto evaluate = [&](const JointVector& at, Evaluation* out) {
    NoRecorder none;
    out->X = ToolPose(fk.chain(), at.data(), none, out->joints.data());
    out->e.head<3>() = target.p - out->X.p;
    const Mat3<double> E = target.R * out->X.R.transpose();
    out->e.tail<3>() = 0.5 * Vec3<double>(E(2, 1) - E(1, 2), E(0, 2) - E(2, 0), E(1, 0) - E(0, 1));
    out->cost = out->e.squaredNorm();
    out->error = {out->e.head<3>().norm(),
                  internal::AngleFromSineCosine(out->e.tail<3>().norm(), 0.5 * (E.trace() - 1.0))};
  };
  // Two evaluations, current and trial, swapped by pointer when a step is taken (each holds seven frames).
  Evaluation evaluations[2];
  Evaluation* current = &evaluations[0];
  Evaluation* trial = &evaluations[1];
  evaluate(*q, current);
  double damping = 0.0;  // lambda, a fraction of J^T J's diagonal: 0 is Newton's step
  double growth = 2.0;   // lambda's factor after a failed step, doubled after each failure in a row (Nielsen)
  auto fail = [&]() {
    damping = damping == 0.0 ? kFirstDamping : damping * growth;
    growth *= 2.0;
  };
  for (int iteration = 0; iteration < options.max_refinement_iterations && !Converged(current->error); ++iteration) {
    if (damping > kGiveUpDamping) break;
    Matrix6 J;
    for (int i = 0; i < 6; ++i) {
      const Vec3<double> z = current->joints[i].R.col(2);
      J.block<3, 1>(0, i) = z.cross(current->X.p - current->joints[i].p);
      J.block<3, 1>(3, i) = z;
    }
    // Normal equations by Cholesky: a third of the cost of a pivoted LU of J, and accurate enough, since each
    // step only needs a few correct digits for the error to keep shrinking quadratically.
    const Matrix6 A = J.transpose() * J;
    const Vector6 gradient = J.transpose() * current->e;
    Matrix6 damped = A;
    damped.diagonal() *= 1.0 + damping;
    Vector6 step;
    if (!SolveCholesky(damped, gradient, &step)) {  // J singular to rounding: damp and retry
      fail();
      continue;
    }
    JointVector next = *q;
    for (int i = 0; i < 6; ++i) next[i] += step[i];
    evaluate(next, trial);
    // Gain ratio: the actual decrease of |e|^2 over the decrease the linear model predicts for this step.
    const double predicted = 2.0 * step.dot(gradient) - step.dot(A * step);
    const double gain = (current->cost - trial->cost) / predicted;
    if (std::isfinite(trial->cost) && trial->cost < current->cost && gain > 0.0) {
      *q = next;
      std::swap(current, trial);
      // A good model (gain near 1) shrinks lambda by up to 3, a poor one (gain near 0) grows it by up to 2.
      damping *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * gain - 1.0, 3));
      if (damping < kDampingFloor) damping = 0.0;
      growth = 2.0;
    } else {
      fail();
    }
  }
  return current->error;
}

IkResult InverseKinematics::Impl::Solve(const Frame<double>& X_world_tool, const JointVector* seed,
                                        int max_within_limits) const {
  IkResult result;
  // Input: finite, and a proper rotation.
  if (!X_world_tool.R.allFinite() || !X_world_tool.p.allFinite()) {
    result.message = "target pose has a non-finite value";
    return result;
  }
  const double orthonormality = OrthonormalityError(X_world_tool.R);
  if (!(orthonormality <= kOrthonormalityTolerance) || Determinant(X_world_tool.R) < 0.0) {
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

  // Frame 6 and the tool in frame 0', then the closed form's candidates.
  // (References where a transform is the identity: copying a frame costs more than the rest of these lines.)
  Frame<double> X_0_tool_storage, X_06_storage;
  if (!base_is_frame_0) X_0_tool_storage = X_0_world * X_world_tool;
  const Frame<double>& X_0_tool = base_is_frame_0 ? X_world_tool : X_0_tool_storage;
  if (!tool_is_frame_6) X_06_storage = X_0_tool * X_tool_6;
  const Frame<double>& X_06 = tool_is_frame_6 ? X_0_tool : X_06_storage;
  internal::ClosedFormCandidates found;
  find_candidates(setup, X_06, X_0_tool.p, seed, &found);
  if (found.outcome != internal::PieperOutcome::kSolved) {
    result.status = IkStatus::kUnreachable;
    result.message = found.outcome == internal::PieperOutcome::kOrientationOutOfReach
                         ? "no real solution: the wrist centre is reachable but the orientation is not"
                         : "no real solution: the wrist centre is out of reach";
    return result;
  }
  if (seed == nullptr && ListCheckedCandidates(found, &result)) return result;

  std::array<Candidate, internal::kMaxPieperCandidates> candidates;
  const int count = found.count;
  for (int k = 0; k < count; ++k) {
    Candidate& candidate = candidates[k];
    candidate.solution = found.solutions[k];
    candidate.solution.converged = false;
    candidate.distance = found.distance[k];
    candidate.check = {found.solutions[k].position_error_m, found.solutions[k].orientation_error_rad};
    candidate.arm = found.arm[k];
  }
  auto nearer = [](const Candidate& a, const Candidate& b) {
    if (a.solution.within_limits != b.solution.within_limits) return a.solution.within_limits;
    return a.distance < b.distance;
  };
  std::array<int, internal::kMaxPieperCandidates> order;
  for (int k = 0; k < count; ++k) order[k] = k;
  if (seed != nullptr) {
    InsertionSort(order.data(), count, [&](int a, int b) { return nearer(candidates[a], candidates[b]); });
  }

  // Candidates of coinciding arms (found on the lanes), and every candidate that refinement moved, are compared
  // one by one.
  const auto& arms_coincide = found.arms_coincide;
  const auto& arm_has_twin = found.arm_has_twin;
  const auto& wrists_coincide = found.wrists_coincide;
  auto same_joints = [](const JointVector& a, const JointVector& b, int from, int to) {
    int i = from;
    while (i < to && std::abs(internal::WrapAngle(a[i] - b[i])) < internal::kDuplicateTolerance) ++i;
    return i == to;
  };
  std::array<int, internal::kMaxPieperCandidates> kept;  // indices into candidates
  int kept_count = 0;
  int refined_kept = 0;
  int kept_of_arm[internal::kLanes] = {-1, -1, -1, -1};  // an unrefined candidate kept from the arm
  auto is_duplicate = [&](const Candidate& candidate) {
    if (!candidate.refined && refined_kept == 0 && !arm_has_twin[candidate.arm]) {
      // The usual case: only the other wrist solution of its own arm can be the same.
      return kept_of_arm[candidate.arm] >= 0 && wrists_coincide[candidate.arm];
    }
    for (int j = 0; j < kept_count; ++j) {
      const Candidate& other = candidates[kept[j]];
      int from = 0;
      if (!candidate.refined && !other.refined) {
        if (candidate.arm == other.arm) {
          from = 3;
        } else if (!arms_coincide[candidate.arm][other.arm]) {
          continue;
        }
      }
      if (same_joints(candidate.solution.q, other.solution.q, from, 6)) return true;
    }
    return false;
  };

  // Check each by forward kinematics on the real geometry; refine where that misses the tolerances. A nearest
  // solve stops once it has as many converged solutions within limits as it was asked for.
  int accepted_within = 0;
  for (int n = 0; n < count && accepted_within < max_within_limits; ++n) {
    Candidate& candidate = candidates[order[n]];
    IkSolution& solution = candidate.solution;
    if (is_duplicate(candidate)) continue;
    // On an ideal geometry the closed form is the answer unless rounding spoilt it; otherwise it is the start.
    PoseError error{kRejectTolerance * 2.0, kRejectTolerance * 2.0};
    if (ideal) error = candidate.check;
    if (!Converged(error)) {
      const JointVector start = solution.q;
      candidate.refined = true;
      error = Refine(X_world_tool, &solution.q);
      if (is_duplicate(candidate)) {
        // Near a fold of the workspace the real geometry's two solutions straddle the ideal ones, and this start
        // went to the one another start already found: the other lies about as far on the other side of it.
        JointVector mirrored;
        for (int i = 0; i < 6; ++i) mirrored[i] = 2.0 * start[i] - solution.q[i];
        solution.q = mirrored;
        error = Refine(X_world_tool, &solution.q);
        if (is_duplicate(candidate)) continue;
      }
      const JointVector refined = solution.q;
      solution.within_limits = ChooseRepresentatives(seed, &solution.q);
      if (solution.q != refined) error = Compare(fk.Tool(solution.q.data()), X_world_tool);
      if (is_duplicate(candidate)) continue;
      const double sin_q5 = std::sin(solution.q[4] + setup.joints[4].theta_offset);
      solution.wrist_singular = solution.wrist_singular || std::abs(sin_q5) < options.wrist_singularity_threshold;
      if (seed != nullptr) candidate.distance = Distance(solution.q, *seed);
    }
    if (!(error.position_m <= kRejectTolerance && error.orientation_rad <= kRejectTolerance)) continue;
    solution.position_error_m = error.position_m;
    solution.orientation_error_rad = error.orientation_rad;
    solution.converged = Converged(error);
    if (solution.converged && solution.within_limits) ++accepted_within;
    kept[kept_count++] = order[n];
    if (candidate.refined) {
      ++refined_kept;
    } else {
      kept_of_arm[candidate.arm] = order[n];
    }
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
    const IkSolution& solution = candidates[kept[k]].solution;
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
    InsertionSort(kept.data(), kept_count, [&](int a, int b) {
      const IkSolution& sa = candidates[a].solution;
      const IkSolution& sb = candidates[b].solution;
      if (sa.converged != sb.converged) return sa.converged;
      return nearer(candidates[a], candidates[b]);
    });
  }
  result.solutions.reserve(kept_count);
  for (int k = 0; k < kept_count; ++k) {
    const IkSolution& solution = candidates[kept[k]].solution;
    if (result.status == IkStatus::kOk && !solution.converged) continue;
    if (seed != nullptr && static_cast<int>(result.solutions.size()) >= max_within_limits) break;
    result.solutions.push_back(solution);
  }
  return result;
}

InverseKinematics::InverseKinematics(const RobotModel& model, IkOptions options)
    : impl_(std::make_shared<const Impl>(model, options)) {}

bool InverseKinematics::is_ideal() const { return impl_->ideal; }

const char* InverseKinematics::closed_form_build() const { return impl_->build_name; }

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

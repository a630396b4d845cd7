// The closed-form stage of inverse kinematics (ik_candidates.h), in lanes: an arm solution and its two wrist
// solutions per lane. Compiled once per SIMD target (core/CMakeLists.txt).
#include "ik_candidates.h"

#include <cmath>
#include <limits>

namespace rmc::internal {

// Both builds read and write these plain structures; a member with an alignment above a double's (Eigen's vectorised
// fixed sizes align to 16 bytes, and to 32 under AVX) would give them different layouts in the two builds.
static_assert(alignof(CandidateSetup) == alignof(double) && alignof(ClosedFormCandidates) == alignof(double) &&
                  alignof(PieperGeometry) == alignof(double) && alignof(LaneChain) == alignof(double),
              "a structure shared by the SIMD builds needs more than a double's alignment");

inline namespace RMC_SIMD_NAMESPACE {

namespace {

// WrapAngle of four angles, to the same bits: within 3 pi of zero one turn up or down without a branch, anything
// further one by one.
Lanes WrapAngles(const Lanes& angle) {
  if (Any((angle >= 3.0 * kIkPi) | (angle <= -3.0 * kIkPi))) {
    return {WrapAngle(angle[0]), WrapAngle(angle[1]), WrapAngle(angle[2]), WrapAngle(angle[3])};
  }
  return angle + Select(angle > kIkPi, -kIkTwoPi, Select(angle <= -kIkPi, kIkTwoPi, 0.0));
}

// Representative of four angles of a joint of at most one turn whose limits lie within +-3 pi (seed or not, the
// seed does not matter there): the wrapped angle, or the one a turn up (below the lower limit) or down (above the
// upper) if that is within; *within is cleared where neither is.
inline Lanes SimpleRepresentatives(const Lanes& angle, const JointLimit& limit, LaneMask* within) {
  const Lanes wrapped = WrapAngles(angle);
  const Lanes shifted =
      wrapped + Select(wrapped < limit.lower, kIkTwoPi, Select(wrapped > limit.upper, -kIkTwoPi, 0.0));
  const LaneMask inside = (shifted >= limit.lower) & (shifted <= limit.upper);
  *within = *within & inside;
  return Select(inside, shifted, wrapped);
}

// Representative (ik_angles.h) for four angles at once, with the same results: a joint of more than a turn with a
// seed takes the turn nearest the seed, or one back where that is past a limit, without a branch; what is still
// outside goes through Representative one by one.
Lanes Representatives(const JointRange& joint, const Lanes& angle, const double* seed_angle, LaneMask* within) {
  const JointLimit& limit = joint.limit;
  const Lanes wrapped = WrapAngles(angle);
  if (seed_angle == nullptr || !joint.wide) {
    if (!Any((wrapped < limit.lower) | (wrapped > limit.upper))) return wrapped;
  } else {
    // A joint of more than a turn, with a seed: the representative nearest the seed, as Representative rounds it.
    Lanes turns = (Lanes(*seed_angle) - wrapped) * (1.0 / kIkTwoPi);
    turns = Min(Max(turns, joint.k_lowest - 1.0), Lanes(joint.k_highest + 1.0));
    double t[kLanes];
    (turns + Select(turns >= 0.0, 0.5, -0.5)).Store(t);
    Lanes k(static_cast<int>(t[0]), static_cast<int>(t[1]), static_cast<int>(t[2]), static_cast<int>(t[3]));
    const Lanes preferred = wrapped + kIkTwoPi * k;
    // Past a limit, the nearest turn within (its distance from the seed is convex in k) is one back: the range
    // exceeds a turn, so that one is past the other limit only if the first was more than a turn out.
    k = k + Select(preferred > limit.upper, -1.0, Select(preferred < limit.lower, 1.0, 0.0));
    const Lanes chosen = wrapped + kIkTwoPi * k;
    if (!Any((chosen < limit.lower) | (chosen > limit.upper))) return chosen;
  }
  double out[kLanes];
  for (int lane = 0; lane < kLanes; ++lane) {
    bool lane_within = true;
    out[lane] = Representative(joint, wrapped[lane], seed_angle, &lane_within);
    if (!lane_within) within->Clear(lane);
  }
  return Lanes(out[0], out[1], out[2], out[3]);
}

// Joint-space distances of four candidates from the seed: joints that can turn more than once around compare raw
// angles, the others modulo 2 pi.
Lanes Distances(const std::array<JointRange, 6>& joints, const Lanes q_arm[3], const Lanes q_wrist[3],
                const std::array<double, 6>& seed) {
  Lanes sum(0.0);
  for (int i = 0; i < 6; ++i) {
    const Lanes difference = (i < 3 ? q_arm[i] : q_wrist[i - 3]) - seed[i];
    const Lanes d = joints[i].wide ? difference : WrapAngles(difference);
    sum = sum + d * d;
  }
  return Sqrt(sum);
}

// Position error |p_fk - p_target| and the angle of R_fk^T R_target for the four poses of a lane check, against a
// target given in the same frame (frame 0'); the angle only in the lanes that hold a candidate (0 elsewhere: an empty
// lane's pose is far from the target, and its angle would cost a library atan2).
void CompareLanes(const LanePose& pose, const Vec3<double>& p_target, const Mat3<double>& R_target,
                  const LaneMask& candidates, double position_m[kLanes], double orientation_rad[kLanes]) {
  const Lanes dx = pose.p[0] - p_target.x(), dy = pose.p[1] - p_target.y(), dz = pose.p[2] - p_target.z();
  const Lanes distance = Sqrt(dx * dx + dy * dy + dz * dz);
  // E = R^T R_target, E_ij = (column i of R) . (column j of R_target).
  auto dot = [&](const Lanes* v, int column) {
    return v[0] * R_target(0, column) + v[1] * R_target(1, column) + v[2] * R_target(2, column);
  };
  const Lanes vee0 = dot(pose.z, 1) - dot(pose.y, 2);
  const Lanes vee1 = dot(pose.x, 2) - dot(pose.z, 0);
  const Lanes vee2 = dot(pose.y, 0) - dot(pose.x, 1);
  const Lanes sine = 0.5 * Sqrt(vee0 * vee0 + vee1 * vee1 + vee2 * vee2);
  const Lanes cosine = 0.5 * (dot(pose.x, 0) + dot(pose.y, 1) + dot(pose.z, 2) - 1.0);
  double s[kLanes], c[kLanes];
  distance.Store(position_m);
  sine.Store(s);
  cosine.Store(c);
  for (int lane = 0; lane < kLanes; ++lane) {
    orientation_rad[lane] = candidates[lane] ? AngleFromSineCosine(s[lane], c[lane]) : 0.0;
  }
}

// The errors of the closed form's candidates, (wrist, lane) as in PieperArms, by forward kinematics of their joint
// angles as they will be returned (after the representatives), four at a time. The second wrist of a mirrored arm
// (pieper.h) is not evaluated again: its rotation is the first's exactly, up to the rounding of its three wrist
// angles (the added pi, the turns of the representatives, the theta offset: each within 4 ulp of the angles' size)
// and the alpha4, alpha5 that are +-90 deg only to rounding. Its errors are the first's plus that bound; the tool
// point moves by at most the bound times its distance from the wrist centre, which both share.
void CheckWrists(const CandidateSetup& setup, const Lanes q_arm[3], const Lanes q_wrist[2][3], bool mirrored,
                 const LaneMask& candidates, const Vec3<double>& p_0_tool, const Mat3<double>& R_0_6,
                 double position_m[2][kLanes], double orientation_rad[2][kLanes]) {
  for (int w = 0; w < 2; ++w) {
    if (w == 1 && mirrored) break;
    const Lanes q[6] = {q_arm[0], q_arm[1], q_arm[2], q_wrist[w][0], q_wrist[w][1], q_wrist[w][2]};
    LanePose pose;
    LanePoses(setup.chain, q, &pose);
    CompareLanes(pose, p_0_tool, R_0_6, candidates, position_m[w], orientation_rad[w]);
  }
  if (!mirrored) return;
  constexpr double kUlp = std::numeric_limits<double>::epsilon();
  Lanes bound(setup.mirror_alpha_error_rad);
  for (int i = 0; i < 3; ++i) {
    bound = bound + 4.0 * kUlp * (Abs(q_wrist[1][i]) + (std::abs(setup.joints[3 + i].theta_offset) + kIkTwoPi));
  }
  double b[kLanes];
  bound.Store(b);
  for (int lane = 0; lane < kLanes; ++lane) {
    position_m[1][lane] = position_m[0][lane] + setup.wrist_to_tool_m * b[lane];
    orientation_rad[1][lane] = orientation_rad[0][lane] + b[lane];
  }
}

}  // namespace

void FindCandidates(const CandidateSetup& setup, const Frame<double>& X_06, const Vec3<double>& p_0_tool,
                    const std::array<double, 6>* seed, ClosedFormCandidates* out) {
  // The values for the angles that a singular pose leaves free: the seed's, or q = 0.
  std::array<double, 6> free_theta;
  for (int i = 0; i < 6; ++i) free_theta[i] = setup.joints[i].theta_offset + (seed != nullptr ? (*seed)[i] : 0.0);
  PieperArms arms;
  SolvePieper(setup.pieper, X_06, free_theta, setup.wrist_singularity_threshold, setup.near_miss, &arms);
  out->outcome = arms.outcome;
  out->count = 0;
  if (arms.outcome != PieperOutcome::kSolved) return;

  // The candidates as joint angles in the representation returned, lane by lane (an arm and its two wrists), with
  // their distances from the seed and, on an ideal geometry, their errors.
  Lanes q_arm[3], q_wrist[2][3];
  LaneMask within_arm = FirstLanes(kLanes);
  auto representatives = [&](int i, const Lanes& theta, LaneMask* within_limits) {
    const JointRange& joint = setup.joints[i];
    const Lanes angle = theta - joint.theta_offset;
    // Limits that hold a whole turn keep the wrapped angle, unless a seed picks another turn of a wide joint.
    if (joint.covers_a_turn && (seed == nullptr || !joint.wide)) return WrapAngles(angle);
    if (joint.simple) return SimpleRepresentatives(angle, joint.limit, within_limits);
    return Representatives(joint, angle, seed != nullptr ? &(*seed)[i] : nullptr, within_limits);
  };
  for (int i = 0; i < 3; ++i) q_arm[i] = representatives(i, arms.theta[i], &within_arm);
  LaneMask within[2] = {within_arm, within_arm};
  for (int w = 0; w < 2; ++w) {
    for (int i = 3; i < 6; ++i) q_wrist[w][i - 3] = representatives(i, arms.wrist_theta[w][i - 3], &within[w]);
  }
  double arm_out[3][kLanes], wrist_out[2][3][kLanes];
  double distance[2][kLanes] = {};
  double check_position[2][kLanes] = {};
  double check_orientation[2][kLanes] = {};
  for (int i = 0; i < 3; ++i) q_arm[i].Store(arm_out[i]);
  for (int w = 0; w < 2; ++w) {
    for (int i = 0; i < 3; ++i) q_wrist[w][i].Store(wrist_out[w][i]);
    if (seed != nullptr) Distances(setup.joints, q_arm, q_wrist[w], *seed).Store(distance[w]);
  }
  if (setup.check) {
    CheckWrists(setup, q_arm, q_wrist, arms.mirrored, arms.wrist, p_0_tool, X_06.R, check_position, check_orientation);
  }

  // Two closed-form candidates are the same configuration only where two arm solutions coincide (a double root
  // of the elbow, the shoulder's circle just touched) or where the two wrists of one arm do (only within the
  // singularity threshold). Both are found here on the lanes; the caller compares candidates of coinciding arms,
  // and every candidate that refinement moved, one by one.
  auto same = [](const Lanes& a, const Lanes& b) { return Abs(WrapAngles(a - b)) < kDuplicateTolerance; };
  const LaneMask wrists_coincide =
      same(q_wrist[0][0], q_wrist[1][0]) & same(q_wrist[0][1], q_wrist[1][1]) & same(q_wrist[0][2], q_wrist[1][2]);
  // Arm k against arm k + 1 and k + 2 (mod 4), both holding candidates.
  LaneMask next_coincides = arms.wrist & RotateLanesBy1(arms.wrist);
  LaneMask across_coincides = arms.wrist & RotateLanesBy2(arms.wrist);
  // Joint by joint, shoulder and elbow first, stopping where no pair is left (nearly always after the first).
  for (int i : {0, 2, 1}) {
    if (!Any(next_coincides | across_coincides)) break;
    next_coincides = next_coincides & same(q_arm[i], RotateLanesBy1(q_arm[i]));
    across_coincides = across_coincides & same(q_arm[i], RotateLanesBy2(q_arm[i]));
  }
  for (int a = 0; a < kLanes; ++a) {
    out->wrists_coincide[a] = wrists_coincide[a];
    out->arm_has_twin[a] = false;
    for (int b = 0; b < kLanes; ++b) out->arms_coincide[a][b] = false;
  }
  out->any_arms_coincide = Any(next_coincides | across_coincides);
  if (out->any_arms_coincide) {
    for (int a = 0; a < kLanes; ++a) {
      const int next = (a + 1) % kLanes, across = (a + 2) % kLanes;
      out->arms_coincide[a][next] = out->arms_coincide[next][a] = out->arms_coincide[a][next] || next_coincides[a];
      out->arms_coincide[a][across] = out->arms_coincide[across][a] =
          out->arms_coincide[a][across] || across_coincides[a];
    }
    for (int a = 0; a < kLanes; ++a) {
      for (int b = 0; b < kLanes; ++b) out->arm_has_twin[a] = out->arm_has_twin[a] || out->arms_coincide[a][b];
    }
  }

  out->any_wrists_coincide = Any(wrists_coincide & arms.wrist & !arms.singular);
  bool all_converged = true;
  for (int lane = 0; lane < kLanes; ++lane) {
    if (!arms.wrist[lane]) continue;
    for (int w = 0; w < (arms.singular[lane] ? 1 : 2); ++w) {
      const int k = out->count++;
      IkSolution& solution = out->solutions[k];
      for (int i = 0; i < 3; ++i) solution.q[i] = arm_out[i][lane];
      for (int i = 0; i < 3; ++i) solution.q[3 + i] = wrist_out[w][i][lane];
      solution.within_limits = within[w][lane];
      solution.wrist_singular = arms.singular[lane];
      solution.position_error_m = check_position[w][lane];
      solution.orientation_error_rad = check_orientation[w][lane];
      solution.converged = setup.check && solution.position_error_m <= setup.position_tolerance_m &&
                           solution.orientation_error_rad <= setup.orientation_tolerance_rad;
      all_converged = all_converged && solution.converged;
      out->distance[k] = distance[w][lane];
      out->arm[k] = lane;
    }
  }
  out->all_converged = all_converged;
}

}  // namespace RMC_SIMD_NAMESPACE

void RMC_SIMD_ENTRY(FindClosedFormCandidates)(const CandidateSetup& setup, const Frame<double>& X_06,
                                              const Vec3<double>& p_0_tool, const std::array<double, 6>* seed,
                                              ClosedFormCandidates* out) {
  FindCandidates(setup, X_06, p_0_tool, seed, out);
}

}  // namespace rmc::internal

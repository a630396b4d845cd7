// The closed-form stage of inverse kinematics is compiled twice, for the baseline x86-64 and for AVX2
// (core/CMakeLists.txt, core/src/ik_candidates.h), and InverseKinematics takes the AVX2 build where the processor
// has it. The two must give the same candidates to the last bit on any input: the same IEEE operations in the same
// order, no fused multiply-add, SLEEF's sincos of the same algorithm. Compared here field by field, bit for bit, on
// random and special targets of every robot, with and without a seed, with and without the check.
#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../core/src/ik_candidates.h"
#include "rmc/core/convention_conversion.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/inverse_kinematics.h"
#include "robot_fixtures.h"

namespace rmc {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

// What the solver prepares for a nominal robot (no base, no tool; its flange pair puts the tool point at
// (a6, 0, 0) in frame 6), and the frame-6 pose that a tool pose means.
struct Problem {
  internal::CandidateSetup setup;
  Kinematics fk;
  Frame<double> X_tool_6;
};

Problem MakeProblem(const std::string& name, bool check) {
  const RobotModel model = testing::LoadConfigRobot(name);
  const RobotModel mdh = ToModifiedDH(model);
  Problem problem{{}, Kinematics(mdh), {}};
  Frame<double> X_6_tool;
  X_6_tool.TranslateLocal(Axis::kX, mdh.flange_a);
  X_6_tool.RotateLocal(Axis::kX, MakeCosSin(mdh.flange_alpha));
  problem.X_tool_6 = X_6_tool.Inverse();
  // Without the check: the near misses that a real geometry's solve keeps.
  problem.setup = internal::MakeCandidateSetup(model, mdh, mdh, problem.fk.chain(), X_6_tool.p, check,
                                               check ? 0.0 : 0.2, 1e-9, 1e-12, 1e-12);
  return problem;
}

// Every field of the two results, bit for bit; an empty string when they agree.
std::string Differences(const internal::ClosedFormCandidates& a, const internal::ClosedFormCandidates& b) {
  std::ostringstream out;
  out.precision(17);
  if (a.outcome != b.outcome) out << " outcome";
  if (a.count != b.count) out << " count " << a.count << " vs " << b.count;
  if (a.any_arms_coincide != b.any_arms_coincide) out << " any_arms_coincide";
  if (a.any_wrists_coincide != b.any_wrists_coincide) out << " any_wrists_coincide";
  if (a.all_converged != b.all_converged) out << " all_converged";
  for (int lane = 0; lane < internal::kLanes; ++lane) {
    if (a.wrists_coincide[lane] != b.wrists_coincide[lane]) out << " wrists_coincide[" << lane << "]";
    if (a.arm_has_twin[lane] != b.arm_has_twin[lane]) out << " arm_has_twin[" << lane << "]";
    for (int other = 0; other < internal::kLanes; ++other) {
      if (a.arms_coincide[lane][other] != b.arms_coincide[lane][other]) out << " arms_coincide";
    }
  }
  if (a.outcome != internal::PieperOutcome::kSolved || a.count != b.count) return out.str();
  for (int k = 0; k < a.count; ++k) {
    const IkSolution& x = a.solutions[k];
    const IkSolution& y = b.solutions[k];
    for (int i = 0; i < 6; ++i) {
      if (!SameBits(x.q[i], y.q[i])) out << " q[" << k << "][" << i << "] " << x.q[i] << " vs " << y.q[i];
    }
    if (x.within_limits != y.within_limits) out << " within_limits[" << k << "]";
    if (x.wrist_singular != y.wrist_singular) out << " wrist_singular[" << k << "]";
    if (x.converged != y.converged) out << " converged[" << k << "]";
    if (!SameBits(x.position_error_m, y.position_error_m)) out << " position_error_m[" << k << "]";
    if (!SameBits(x.orientation_error_rad, y.orientation_error_rad)) out << " orientation_error_rad[" << k << "]";
    if (!SameBits(a.distance[k], b.distance[k])) out << " distance[" << k << "]";
    if (a.arm[k] != b.arm[k]) out << " arm[" << k << "]";
  }
  return out.str();
}

// The AVX2 build exists in optimised builds for x86-64 without sanitizers (core/CMakeLists.txt), and runs where
// the processor has AVX2 and FMA.
bool Avx2BuildRuns() {
#if defined(RMC_HAVE_AVX2_BUILD)
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

class SimdBuilds : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (!Avx2BuildRuns()) GTEST_SKIP() << "no AVX2 build here, or no AVX2 and FMA: only the baseline build runs";
  }
};

#if defined(RMC_HAVE_AVX2_BUILD)
void FindWithAvx2(const internal::CandidateSetup& setup, const Frame<double>& X_06, const Vec3<double>& p_0_tool,
                  const std::array<double, 6>* seed, internal::ClosedFormCandidates* out) {
  internal::FindClosedFormCandidatesAvx2(setup, X_06, p_0_tool, seed, out);
}
#else
void FindWithAvx2(const internal::CandidateSetup&, const Frame<double>&, const Vec3<double>&,
                  const std::array<double, 6>*, internal::ClosedFormCandidates*) {}
#endif

TEST_P(SimdBuilds, GiveTheSameCandidatesToTheLastBit) {
  std::mt19937 rng(71);
  std::uniform_real_distribution<double> nudge(-1e-3, 1e-3);
  int compared = 0, solved = 0, singular = 0;
  for (bool check : {true, false}) {
    const Problem problem = MakeProblem(GetParam(), check);
    const RobotModel model = testing::LoadConfigRobot(GetParam());
    for (int trial = 0; trial < 3000; ++trial) {
      std::vector<double> random = testing::RandomConfiguration(model, rng);
      std::array<double, 6> q;
      std::copy(random.begin(), random.end(), q.begin());
      // Special targets among the random ones: the wrist exactly singular, the elbow stretched, out of reach.
      if (trial % 10 == 1) q[4] = -model.links[4].theta_offset;
      if (trial % 10 == 2) q[2] = 0.0;
      Frame<double> X_world_tool = problem.fk.Tool(q.data());
      if (trial % 10 == 3) X_world_tool.p *= 3.0;
      const Frame<double> X_06 = X_world_tool * problem.X_tool_6;
      std::array<double, 6> seed = q;
      for (double& angle : seed) angle += nudge(rng) + (trial % 7 == 0 ? 4.0 * kPi : 0.0);
      const std::array<double, 6>* seeds[2] = {nullptr, &seed};
      for (const std::array<double, 6>* with : seeds) {
        internal::ClosedFormCandidates baseline, avx2;
        internal::FindClosedFormCandidatesBaseline(problem.setup, X_06, X_world_tool.p, with, &baseline);
        FindWithAvx2(problem.setup, X_06, X_world_tool.p, with, &avx2);
        const std::string differences = Differences(baseline, avx2);
        ASSERT_TRUE(differences.empty()) << GetParam() << " trial " << trial << (check ? " checked" : " unchecked")
                                         << (with ? " seeded" : "") << ":" << differences;
        ++compared;
        if (baseline.outcome == internal::PieperOutcome::kSolved) ++solved;
        for (int k = 0; k < baseline.count; ++k) singular += baseline.solutions[k].wrist_singular ? 1 : 0;
      }
    }
  }
  // The comparison covered solved targets, singular wrists and unreachable ones.
  EXPECT_GT(solved, compared / 2);
  EXPECT_LT(solved, compared);
  EXPECT_GT(singular, 0);
}

TEST_P(SimdBuilds, GiveTheSameSolutionsThroughThePublicInterface) {
  // The whole solve, refinement on a perturbed (identified-like) geometry included, with IkOptions::use_avx2 on and
  // off: the same status, message and solutions, bit for bit.
  std::mt19937 rng(72);
  RobotModel perturbed = testing::LoadConfigRobot(GetParam());
  perturbed = testing::PerturbedModel(perturbed, 1e-4, rng);
  for (const RobotModel& model : {testing::LoadConfigRobot(GetParam()), perturbed}) {
    IkOptions baseline_options;
    baseline_options.use_avx2 = false;
    const InverseKinematics avx2(model), baseline(model, baseline_options);
    // The comparison is between the two builds, not one build with itself.
    ASSERT_STREQ(avx2.closed_form_build(), "avx2");
    ASSERT_STREQ(baseline.closed_form_build(), "baseline");
    const Kinematics fk(model);
    for (int trial = 0; trial < 300; ++trial) {
      const std::vector<double> q = testing::RandomConfiguration(model, rng);
      std::array<double, 6> seed;
      for (int i = 0; i < 6; ++i) seed[i] = q[i] + 1e-3;
      const Frame<double> target = fk.Tool(q.data());
      const IkResult results[2][2] = {{avx2.SolveAll(target), baseline.SolveAll(target)},
                                      {avx2.SolveNearest(target, seed), baseline.SolveNearest(target, seed)}};
      for (const auto& pair : results) {
        ASSERT_EQ(pair[0].status, pair[1].status) << pair[0].message << " / " << pair[1].message;
        ASSERT_EQ(pair[0].message, pair[1].message);
        ASSERT_EQ(pair[0].solutions.size(), pair[1].solutions.size());
        for (size_t k = 0; k < pair[0].solutions.size(); ++k) {
          const IkSolution& x = pair[0].solutions[k];
          const IkSolution& y = pair[1].solutions[k];
          for (int i = 0; i < 6; ++i) ASSERT_TRUE(SameBits(x.q[i], y.q[i])) << trial << " " << k << " " << i;
          ASSERT_TRUE(SameBits(x.position_error_m, y.position_error_m));
          ASSERT_TRUE(SameBits(x.orientation_error_rad, y.orientation_error_rad));
          ASSERT_EQ(x.within_limits, y.within_limits);
          ASSERT_EQ(x.converged, y.converged);
          ASSERT_EQ(x.wrist_singular, y.wrist_singular);
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(ConfigRobots, SimdBuilds, ::testing::ValuesIn(testing::ConfigRobotNames()));

}  // namespace
}  // namespace rmc

// Inverse kinematics against independent truth: forward kinematics of the configuration a pose was made from
// (FK -> IK -> FK over thousands of random configurations), the Robotics Toolbox's Puma 560 poses, paths whose
// joint motion is known to be continuous, and targets known to be unreachable or invalid.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "../core/src/fast_atan2.h"
#include "../core/src/lane_kinematics.h"
#include "../core/src/pieper.h"
#include "../core/src/polynomial_roots.h"
#include "rmc/core/convention_conversion.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/inverse_kinematics.h"
#include "rmc/core/jacobian.h"
#include "rmc/core/rigid_transform.h"
#include "robot_fixtures.h"

namespace rmc {
namespace {

constexpr double kPi = 3.14159265358979323846;
// The generating configuration must be among the solutions to this (rad, modulo 2 pi): the solver's own
// tolerance is 1e-12 on the pose, so anything looser would hide a wrong branch that happens to be near.
constexpr double kSameConfiguration = 1e-9;
// Every returned solution reproduces its target to this on the nominal robots (m and rad). The solver itself aims
// at 1e-12; this test's own forward kinematics and error measure add rounding of their own.
constexpr double kReproduced = 1e-10;
// The refined solutions on perturbed geometries are held to the solver's own default tolerance.
constexpr double kRefinedTolerance = 1e-12;
// Configurations this close to the wrist singularity (|sin(theta5')|) are skipped in round trips: q4 and q6 are
// then not recoverable individually, only their sum or difference.
constexpr double kNearWristSingularity = 1e-6;
// Smallest singular value of the geometric Jacobian (m per rad for the position rows) below which a configuration
// counts as near a singularity: about 1e-2 rad from the stretched elbow or from q5 = 0 on these arms.
constexpr double kNearSingularSigma = 1e-2;

struct PoseError {
  double position_m;
  double orientation_rad;
};

// Independent of the solver's own error bookkeeping.
PoseError ErrorOf(const Frame<double>& fk, const Frame<double>& target) {
  const Mat3<double> E = fk.R.transpose() * target.R;
  const double s = 0.5 * Vec3<double>(E(2, 1) - E(1, 2), E(0, 2) - E(2, 0), E(1, 0) - E(0, 1)).norm();
  const double c = 0.5 * (E.trace() - 1.0);
  return {(fk.p - target.p).norm(), std::atan2(s, c)};
}

double AngleDifference(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * kPi)); }

double MaxAngleDifference(const JointVector& a, const JointVector& b) {
  double largest = 0.0;
  for (int i = 0; i < 6; ++i) largest = std::max(largest, AngleDifference(a[i], b[i]));
  return largest;
}

double MaxRawDifference(const JointVector& a, const JointVector& b) {
  double largest = 0.0;
  for (int i = 0; i < 6; ++i) largest = std::max(largest, std::abs(a[i] - b[i]));
  return largest;
}

JointVector RandomJoints(const RobotModel& model, std::mt19937& rng) {
  const std::vector<double> q = testing::RandomConfiguration(model, rng);
  JointVector out;
  std::copy(q.begin(), q.end(), out.begin());
  return out;
}

bool ContainsConfiguration(const IkResult& result, const JointVector& q) {
  for (const IkSolution& solution : result.solutions) {
    if (MaxAngleDifference(solution.q, q) < kSameConfiguration) return true;
  }
  return false;
}

// theta5' = q5 + theta_offset5: the wrist is singular where its sine vanishes.
double WristSine(const RobotModel& model, const JointVector& q) { return std::sin(q[4] + model.links[4].theta_offset); }

std::string Format(const JointVector& q) {
  std::ostringstream out;
  out.precision(17);
  out << "[";
  for (int i = 0; i < 6; ++i) out << (i ? ", " : "") << q[i];
  out << "]";
  return out.str();
}

// position_error_m and orientation_error_rad come from the solver's own check (and, for a mirrored wrist, its
// partner's errors plus a rounding bound): they must never be smaller than what an independent forward kinematics
// finds, beyond that computation's own rounding.
void ExpectReportedErrorsBound(const IkSolution& solution, const PoseError& truth) {
  EXPECT_LT(truth.position_m, solution.position_error_m + 2e-15) << Format(solution.q);
  EXPECT_LT(truth.orientation_rad, solution.orientation_error_rad + 2e-15) << Format(solution.q);
}

// A nominal table with every value moved by up to 1e-4 (m or rad), including the base and tool and the wrist
// offsets a4, a5, d5 that make the wrist non-spherical, plus Hayati betas of up to 1e-4 rad on joints 1 to 5.
RobotModel PerturbedRobot(const std::string& name, unsigned seed) {
  std::mt19937 rng(seed);
  RobotModel model = testing::PerturbedModel(testing::LoadConfigRobot(name), 1e-4, rng);
  std::uniform_real_distribution<double> beta(-1e-4, 1e-4);
  for (int i = 0; i < 5; ++i) model.links[i].beta = beta(rng);
  return model;
}

// ---------------------------------------------------------------------------------------------------------------
// The private numerical helpers.

TEST(PolynomialRoots, QuarticRecoversKnownRealRoots) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> root(-5.0, 5.0);
  std::uniform_real_distribution<double> scale(0.1, 10.0);
  double worst = 0.0;
  for (int trial = 0; trial < 20000; ++trial) {
    double r[4];
    for (double& x : r) x = root(rng);
    const double a = scale(rng) * (trial % 2 ? 1.0 : -1.0);
    // a (x - r0)(x - r1)(x - r2)(x - r3)
    const double e1 = r[0] + r[1] + r[2] + r[3];
    const double e2 = r[0] * r[1] + r[0] * r[2] + r[0] * r[3] + r[1] * r[2] + r[1] * r[3] + r[2] * r[3];
    const double e3 = r[0] * r[1] * r[2] + r[0] * r[1] * r[3] + r[0] * r[2] * r[3] + r[1] * r[2] * r[3];
    const double e4 = r[0] * r[1] * r[2] * r[3];
    const double c[5] = {a, -a * e1, a * e2, -a * e3, a * e4};
    double found[4];
    const int n = internal::RealRootsQuartic(c, found);
    ASSERT_EQ(n, 4) << "trial " << trial;
    for (double x : r) {
      double nearest = std::numeric_limits<double>::infinity();
      for (int k = 0; k < n; ++k) nearest = std::min(nearest, std::abs(found[k] - x));
      // The root's condition: rounding of the coefficients (eps sum |c_k x^k|) moves it by that over |p'(x)|.
      double slope = a;
      for (double y : r) {
        if (y != x) slope *= x - y;
      }
      double size = 0.0, power = 1.0;
      for (int k = 4; k >= 0; --k, power *= std::abs(x)) size += std::abs(c[k]) * power;
      const double condition = std::numeric_limits<double>::epsilon() * size / std::abs(slope);
      worst = std::max(worst, nearest / (condition + 1e-15));
    }
  }
  // Within a small factor of what the coefficients' own rounding allows.
  EXPECT_LT(worst, 10.0);
}

TEST(PolynomialRoots, QuarticWithAComplexPairHasTwoRealRoots) {
  // (x^2 + 1)(x - 2)(x + 3) = x^4 + x^3 - 5x^2 + x - 6
  const double c[5] = {1.0, 1.0, -5.0, 1.0, -6.0};
  double found[4];
  ASSERT_EQ(internal::RealRootsQuartic(c, found), 2);
  std::sort(found, found + 2);
  EXPECT_NEAR(found[0], -3.0, 1e-14);
  EXPECT_NEAR(found[1], 2.0, 1e-14);
  // x^4 + 1 has none.
  const double none[5] = {1.0, 0.0, 0.0, 0.0, 1.0};
  EXPECT_EQ(internal::RealRootsQuartic(none, found), 0);
  // Biquadratic x^4 - 5x^2 + 4 = (x^2 - 1)(x^2 - 4).
  const double biquadratic[5] = {1.0, 0.0, -5.0, 0.0, 4.0};
  ASSERT_EQ(internal::RealRootsQuartic(biquadratic, found), 4);
  std::sort(found, found + 4);
  EXPECT_NEAR(found[0], -2.0, 1e-14);
  EXPECT_NEAR(found[1], -1.0, 1e-14);
  EXPECT_NEAR(found[2], 1.0, 1e-14);
  EXPECT_NEAR(found[3], 2.0, 1e-14);
}

TEST(PolynomialRoots, QuadraticEdgeCases) {
  double x[2];
  ASSERT_EQ(internal::RealRootsQuadratic(0.0, 2.0, -4.0, x), 1);  // linear
  EXPECT_DOUBLE_EQ(x[0], 2.0);
  EXPECT_EQ(internal::RealRootsQuadratic(0.0, 0.0, 1.0, x), 0);
  EXPECT_EQ(internal::RealRootsQuadratic(1.0, 0.0, 1.0, x), 0);
  ASSERT_EQ(internal::RealRootsQuadratic(1.0, -2.0, 1.0, x), 2);  // double root
  EXPECT_DOUBLE_EQ(x[0], 1.0);
  EXPECT_DOUBLE_EQ(x[1], 1.0);
  // Roots 1e8 and 1e-8: the small one would lose all its digits to cancellation in the textbook formula.
  ASSERT_EQ(internal::RealRootsQuadratic(1.0, -(1e8 + 1e-8), 1.0, x), 2);
  EXPECT_NEAR(std::min(x[0], x[1]), 1e-8, 1e-22);
  EXPECT_NEAR(std::max(x[0], x[1]), 1e8, 1e-6);
}

TEST(FastAtan2, AgreesWithTheLibraryToAFewUlp) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> exponent(-20.0, 3.0);
  double worst = 0.0;
  for (int trial = 0; trial < 1000000; ++trial) {
    const double y = unit(rng) * std::pow(10.0, exponent(rng));
    const double x = unit(rng) * std::pow(10.0, exponent(rng));
    const double reference = std::atan2(y, x);
    const double ulp = std::nextafter(std::abs(reference), 4.0) - std::abs(reference);
    worst = std::max(worst, std::abs(internal::FastAtan2(y, x) - reference) / ulp);
  }
  EXPECT_LT(worst, 4.0);
  EXPECT_EQ(internal::FastAtan2(0.0, 0.0), 0.0);
  EXPECT_EQ(internal::FastAtan2(0.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(internal::FastAtan2(1.0, 0.0), kPi / 2.0);
  EXPECT_DOUBLE_EQ(internal::FastAtan2(-1.0, 0.0), -kPi / 2.0);
  // (-pi, pi]: the negative zero on the negative axis gives +pi.
  EXPECT_DOUBLE_EQ(internal::FastAtan2(0.0, -1.0), kPi);
  EXPECT_DOUBLE_EQ(internal::FastAtan2(-0.0, -1.0), kPi);
  EXPECT_DOUBLE_EQ(internal::FastAtan2(1.0, 1.0), kPi / 4.0);
}

TEST(FastAtan2, FourLanesGiveTheScalarResultToTheLastBit) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> exponent(-20.0, 3.0);
  std::vector<double> ys, xs;
  for (int trial = 0; trial < 100000; ++trial) {
    ys.push_back(unit(rng) * std::pow(10.0, exponent(rng)));
    xs.push_back(unit(rng) * std::pow(10.0, exponent(rng)));
  }
  // The axes, signed zeros and the diagonal, where the branches of the scalar form decide.
  const double special[] = {0.0, -0.0, 1.0, -1.0, 2.5, -2.5};
  for (double y : special) {
    for (double x : special) {
      ys.push_back(y);
      xs.push_back(x);
    }
  }
  while (ys.size() % internal::kLanes != 0) {
    ys.push_back(1.0);
    xs.push_back(1.0);
  }
  for (size_t k = 0; k < ys.size(); k += internal::kLanes) {
    const internal::Lanes y(ys[k], ys[k + 1], ys[k + 2], ys[k + 3]);
    const internal::Lanes x(xs[k], xs[k + 1], xs[k + 2], xs[k + 3]);
    const internal::Lanes angles = internal::FastAtan2(y, x);
    for (int lane = 0; lane < internal::kLanes; ++lane) {
      const double scalar = internal::FastAtan2(ys[k + lane], xs[k + lane]);
      // Bit for bit (a zero's sign included): the lanes must be the same function, not a close one.
      ASSERT_EQ(std::signbit(angles[lane]), std::signbit(scalar)) << ys[k + lane] << ", " << xs[k + lane];
      ASSERT_EQ(angles[lane], scalar) << ys[k + lane] << ", " << xs[k + lane];
    }
  }
}

// ---------------------------------------------------------------------------------------------------------------
// FK -> IK -> FK round trips on the nominal robots.

class NominalRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(NominalRoundTrip, EveryConfigurationIsAmongTheSolutions) {
  const RobotModel model = testing::LoadConfigRobot(GetParam());
  const Kinematics fk(model);
  const InverseKinematics ik(model);
  ASSERT_TRUE(ik.is_ideal());
  std::mt19937 rng(2024);
  constexpr int kConfigurations = 10000;
  int skipped = 0;
  std::map<size_t, int> counts;
  double worst_position = 0.0, worst_orientation = 0.0;
  for (int trial = 0; trial < kConfigurations; ++trial) {
    const JointVector q = RandomJoints(model, rng);
    if (std::abs(WristSine(model, q)) < kNearWristSingularity) {
      ++skipped;
      continue;
    }
    const Frame<double> target = fk.Tool(q.data());
    const IkResult result = ik.SolveAll(target);
    ASSERT_EQ(result.status, IkStatus::kOk) << result.message << " at q = " << Format(q);
    ASSERT_LE(result.solutions.size(), static_cast<size_t>(kMaxIkSolutions));
    ++counts[result.solutions.size()];
    EXPECT_TRUE(ContainsConfiguration(result, q)) << "q = " << Format(q);
    for (const IkSolution& solution : result.solutions) {
      const PoseError error = ErrorOf(fk.Tool(solution.q.data()), target);
      worst_position = std::max(worst_position, error.position_m);
      worst_orientation = std::max(worst_orientation, error.orientation_rad);
      ExpectReportedErrorsBound(solution, error);
      EXPECT_TRUE(solution.converged);
      EXPECT_EQ(solution.within_limits, WithinJointLimits(model, solution.q.data()));
      for (int i = 0; i < 6; ++i) EXPECT_TRUE(std::isfinite(solution.q[i]));
    }
    // No two solutions are the same configuration.
    for (size_t a = 0; a < result.solutions.size(); ++a) {
      for (size_t b = a + 1; b < result.solutions.size(); ++b) {
        EXPECT_GT(MaxAngleDifference(result.solutions[a].q, result.solutions[b].q), kSameConfiguration);
      }
    }
  }
  EXPECT_LT(worst_position, kReproduced);
  EXPECT_LT(worst_orientation, kReproduced);
  // Uniform angles land within 1e-6 of the singularity with probability ~1e-6 each.
  EXPECT_LE(skipped, 3);
  std::ostringstream histogram;
  for (const auto& [n, c] : counts) histogram << " " << n << " solutions: " << c << ";";
  std::cout << GetParam() << ": " << kConfigurations - skipped << " round trips, " << skipped
            << " skipped near the wrist singularity;" << histogram.str() << " worst errors " << worst_position
            << " m, " << worst_orientation << " rad\n";
}

INSTANTIATE_TEST_SUITE_P(ConfigRobots, NominalRoundTrip, ::testing::ValuesIn(testing::ConfigRobotNames()));

TEST(InverseKinematics, ElbowEquationOfEachRobot) {
  // The KR 15/2 has a shoulder offset a1 with alpha1 = -90 deg: r and z together give a quartic in theta3.
  // The Puma 560 and the A465 have a1 = 0: r alone gives a quadratic.
  auto elbow = [](const std::string& name) {
    return internal::MakePieperGeometry(ToModifiedDH(testing::LoadConfigRobot(name))).elbow;
  };
  EXPECT_EQ(elbow("kuka_kr15_2"), internal::ElbowEquation::kQuartic);
  EXPECT_EQ(elbow("puma560"), internal::ElbowEquation::kDistance);
  EXPECT_EQ(elbow("crs_a465"), internal::ElbowEquation::kDistance);
}

TEST(InverseKinematics, KukaPosesHaveTwoOrFourElbowAnglesFromTheQuartic) {
  // The quartic in theta3 has four real roots for a pose the arm reaches with the shoulder both in front of and
  // behind axis 1 (8 solutions), two for the rest (4 solutions); each elbow angle has two wrist solutions.
  const RobotModel model = testing::LoadConfigRobot("kuka_kr15_2");
  const Kinematics fk(model);
  const InverseKinematics ik(model);
  std::mt19937 rng(21);
  std::map<size_t, int> elbow_counts;
  int counted = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const JointVector q = RandomJoints(model, rng);
    if (std::abs(WristSine(model, q)) < kNearWristSingularity) continue;
    ++counted;
    const IkResult result = ik.SolveAll(fk.Tool(q.data()));
    ASSERT_EQ(result.status, IkStatus::kOk) << result.message;
    std::set<long> elbows;
    for (const IkSolution& solution : result.solutions) elbows.insert(std::lround(solution.q[2] * 1e6));
    EXPECT_EQ(result.solutions.size(), 2 * elbows.size()) << Format(q);
    ++elbow_counts[elbows.size()];
  }
  EXPECT_GT(elbow_counts[4], 100);
  EXPECT_GT(elbow_counts[2], 100);
  EXPECT_EQ(elbow_counts[2] + elbow_counts[4], counted);
}

// The candidates of one closed-form solve, as (theta1..6) rows, for comparing two solves.
std::vector<JointVector> ClosedFormCandidates(const internal::PieperArms& arms) {
  std::vector<JointVector> out;
  for (int lane = 0; lane < internal::kLanes; ++lane) {
    if (!arms.wrist[lane]) continue;
    for (int w = 0; w < (arms.singular[lane] ? 1 : 2); ++w) {
      JointVector theta;
      for (int i = 0; i < 3; ++i) theta[i] = arms.theta[i][lane];
      for (int i = 0; i < 3; ++i) theta[3 + i] = arms.wrist_theta[w][i][lane];
      out.push_back(theta);
    }
  }
  return out;
}

TEST(InverseKinematics, FactoredQuarticGivesTheQuarticsSolutions) {
  // On the KR 15/2 (cos(alpha1) = 0, axes 2 and 3 parallel) the quartic in theta3 is the product of two known
  // quadratics, one per branch of theta1. Solving the quartic itself (Ferrari) must give the same candidates.
  const RobotModel mdh = ToModifiedDH(testing::LoadConfigRobot("kuka_kr15_2"));
  ASSERT_EQ(mdh.links[0].a, 0.0);  // frame 0' is the world frame: no base, alpha_0 or a_0
  ASSERT_EQ(mdh.links[0].alpha, 0.0);
  const internal::PieperGeometry factored = internal::MakePieperGeometry(mdh);
  ASSERT_TRUE(factored.quartic_factors);
  ASSERT_EQ(factored.elbow, internal::ElbowEquation::kQuartic);
  internal::PieperGeometry quartic = factored;
  quartic.quartic_factors = false;
  const Kinematics fk(mdh);
  std::mt19937 rng(22);
  int compared = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const JointVector q = RandomJoints(mdh, rng);
    if (std::abs(WristSine(mdh, q)) < kNearWristSingularity) continue;
    const Frame<double> X_06 = fk.AllFrames(q.data())[6];
    const std::array<double, 6> free_theta{};
    internal::PieperArms a, b;
    internal::SolvePieper(factored, X_06, free_theta, 1e-9, 0.0, &a);
    internal::SolvePieper(quartic, X_06, free_theta, 1e-9, 0.0, &b);
    const std::vector<JointVector> from_factors = ClosedFormCandidates(a);
    const std::vector<JointVector> from_quartic = ClosedFormCandidates(b);
    ASSERT_EQ(from_factors.size(), from_quartic.size()) << Format(q);
    for (const JointVector& theta : from_factors) {
      double nearest = kPi;
      for (const JointVector& other : from_quartic) nearest = std::min(nearest, MaxAngleDifference(theta, other));
      EXPECT_LT(nearest, 1e-9) << Format(q);
    }
    ++compared;
  }
  EXPECT_GT(compared, 1900);
}

TEST(InverseKinematics, GeneralArmSolvedThroughTheQuartic) {
  // The KR 15/2 with alpha1 = -80 deg and alpha2 = 10 deg: a shoulder offset and neither perpendicular axes 1, 2
  // nor parallel axes 2, 3, so theta3 comes from the quartic itself (no factors), and the wrist is still
  // spherical: Pieper's method solves it directly, every candidate checked by forward kinematics.
  RobotModel model = testing::LoadConfigRobot("kuka_kr15_2");
  model.links[0].alpha = -80.0 * kPi / 180.0;
  model.links[1].alpha = 10.0 * kPi / 180.0;
  const internal::PieperGeometry geometry = internal::MakePieperGeometry(ToModifiedDH(model));
  ASSERT_EQ(geometry.elbow, internal::ElbowEquation::kQuartic);
  ASSERT_FALSE(geometry.quartic_factors);
  const Kinematics fk(model);
  const InverseKinematics ik(model);
  ASSERT_TRUE(ik.is_ideal());
  std::mt19937 rng(23);
  std::map<size_t, int> counts;
  for (int trial = 0; trial < 2000; ++trial) {
    const JointVector q = RandomJoints(model, rng);
    if (std::abs(WristSine(model, q)) < kNearWristSingularity) continue;
    const Frame<double> target = fk.Tool(q.data());
    const IkResult result = ik.SolveAll(target);
    ASSERT_EQ(result.status, IkStatus::kOk) << result.message << " at q = " << Format(q);
    EXPECT_TRUE(ContainsConfiguration(result, q)) << "q = " << Format(q);
    ++counts[result.solutions.size()];
    for (const IkSolution& solution : result.solutions) {
      EXPECT_TRUE(solution.converged);
      const PoseError error = ErrorOf(fk.Tool(solution.q.data()), target);
      EXPECT_LT(error.position_m, kReproduced);
      EXPECT_LT(error.orientation_rad, kReproduced);
    }
  }
  // Two or four real elbow angles, each with two wrists.
  for (const auto& [n, c] : counts) EXPECT_TRUE(n == 4 || n == 8) << n << " solutions " << c << " times";
}

TEST(InverseKinematics, ModifiedDHInputGivesTheSameSolutions) {
  const RobotModel standard = testing::LoadConfigRobot("kuka_kr15_2");
  const RobotModel modified = ToModifiedDH(standard);
  const Kinematics fk(standard);
  const InverseKinematics from_standard(standard);
  const InverseKinematics from_modified(modified);
  std::mt19937 rng(8);
  for (int trial = 0; trial < 200; ++trial) {
    const JointVector q = RandomJoints(standard, rng);
    const Frame<double> target = fk.Tool(q.data());
    const IkResult a = from_standard.SolveAll(target);
    const IkResult b = from_modified.SolveAll(target);
    ASSERT_EQ(a.solutions.size(), b.solutions.size());
    for (size_t k = 0; k < a.solutions.size(); ++k) {
      EXPECT_LT(MaxRawDifference(a.solutions[k].q, b.solutions[k].q), 1e-12);
    }
  }
}

TEST(InverseKinematics, BaseAndToolTransformsArePeeledOff) {
  RobotModel model = testing::LoadConfigRobot("kuka_kr15_2");
  model.base = {0.2, -0.1, 0.3, 0.1, -0.2, 0.7};
  model.tool = {0.05, 0.02, 0.18, 0.4, 0.3, -0.5};
  const Kinematics fk(model);
  const InverseKinematics ik(model);
  ASSERT_TRUE(ik.is_ideal());
  std::mt19937 rng(9);
  for (int trial = 0; trial < 2000; ++trial) {
    const JointVector q = RandomJoints(model, rng);
    if (std::abs(WristSine(model, q)) < kNearWristSingularity) continue;
    const Frame<double> target = fk.Tool(q.data());
    const IkResult result = ik.SolveAll(target);
    ASSERT_EQ(result.status, IkStatus::kOk) << result.message;
    EXPECT_TRUE(ContainsConfiguration(result, q)) << Format(q);
    for (const IkSolution& solution : result.solutions) {
      const PoseError error = ErrorOf(fk.Tool(solution.q.data()), target);
      EXPECT_LT(error.position_m, kReproduced);
      EXPECT_LT(error.orientation_rad, kReproduced);
      ExpectReportedErrorsBound(solution, error);  // with a tool lever: position errors from orientation errors
    }
  }
}

// ---------------------------------------------------------------------------------------------------------------
// The check of the closed-form candidates.

TEST(InverseKinematics, LaneForwardKinematicsIsTheForwardKinematics) {
  // The check evaluates four configurations at once from the last link inwards; it must be the same function as
  // Kinematics::Tool on any geometry (Hayati betas, wrist offsets, base and tool included), in frame 0'.
  std::mt19937 rng(24);
  for (const std::string& name : testing::ConfigRobotNames()) {
    RobotModel model = PerturbedRobot(name, 41);
    model.base = {0.2, -0.1, 0.3, 0.1, -0.2, 0.7};
    model.tool = {0.05, 0.02, 0.18, 0.4, 0.3, -0.5};
    const RobotModel mdh = ToModifiedDH(model);
    const Kinematics fk(mdh);
    Frame<double> X_world_0 = FrameOf(mdh.base);
    X_world_0.TranslateLocal(Axis::kX, mdh.links[0].a);
    X_world_0.RotateLocal(Axis::kX, MakeCosSin(mdh.links[0].alpha));
    X_world_0.RotateLocal(Axis::kY, MakeCosSin(mdh.links[0].beta));
    Frame<double> X_6_tool;
    X_6_tool.TranslateLocal(Axis::kX, mdh.flange_a);
    X_6_tool.RotateLocal(Axis::kX, MakeCosSin(mdh.flange_alpha));
    X_6_tool = X_6_tool * FrameOf(mdh.tool);
    const internal::LaneChain lanes = internal::MakeLaneChain(fk.chain(), X_6_tool.p);
    double worst = 0.0;
    for (int trial = 0; trial < 500; ++trial) {
      JointVector q[internal::kLanes];
      for (JointVector& one : q) one = RandomJoints(mdh, rng);
      internal::Lanes q_lanes[6];
      for (int i = 0; i < 6; ++i) q_lanes[i] = internal::Lanes(q[0][i], q[1][i], q[2][i], q[3][i]);
      internal::LanePose pose;
      internal::LanePoses(lanes, q_lanes, &pose);
      for (int lane = 0; lane < internal::kLanes; ++lane) {
        const Frame<double> X_0_tool = X_world_0.Inverse() * fk.Tool(q[lane].data());
        const Mat3<double> R_0_6 = X_0_tool.R * X_6_tool.R.transpose();
        for (int k = 0; k < 3; ++k) {
          worst = std::max(worst, std::abs(pose.p[k][lane] - X_0_tool.p[k]));
          worst = std::max(worst, std::abs(pose.x[k][lane] - R_0_6(k, 0)));
          worst = std::max(worst, std::abs(pose.y[k][lane] - R_0_6(k, 1)));
          worst = std::max(worst, std::abs(pose.z[k][lane] - R_0_6(k, 2)));
        }
      }
    }
    EXPECT_LT(worst, 1e-14) << name;
  }
}

TEST(InverseKinematics, MirroredWristGivesTheSameRotation) {
  // What the check relies on to skip the second wrist solution of a perpendicular wrist:
  // Rz(t4 + pi) Rx(a4) Rz(-t5) Rx(a5) Rz(t6 + pi) = Rz(t4) Rx(a4) Rz(t5) Rx(a5) Rz(t6) for a4, a5 = +-90 deg.
  std::mt19937 rng(25);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  auto wrist = [](double a4, double a5, double t4, double t5, double t6) {
    Frame<double> X;
    X.RotateLocal(Axis::kZ, MakeCosSin(t4));
    X.RotateLocal(Axis::kX, MakeCosSin(a4));
    X.RotateLocal(Axis::kZ, MakeCosSin(t5));
    X.RotateLocal(Axis::kX, MakeCosSin(a5));
    X.RotateLocal(Axis::kZ, MakeCosSin(t6));
    return X.R;
  };
  double worst = 0.0;
  for (double a4 : {kPi / 2.0, -kPi / 2.0}) {
    for (double a5 : {kPi / 2.0, -kPi / 2.0}) {
      for (int trial = 0; trial < 1000; ++trial) {
        const double t4 = angle(rng), t5 = angle(rng), t6 = angle(rng);
        const Mat3<double> difference = wrist(a4, a5, t4 + kPi, -t5, t6 + kPi) - wrist(a4, a5, t4, t5, t6);
        worst = std::max(worst, difference.cwiseAbs().maxCoeff());
      }
    }
  }
  EXPECT_LT(worst, 1e-14);
  // Not so for a wrist that is not perpendicular: there the second solution has its own angles.
  EXPECT_GT((wrist(1.0, kPi / 2.0, 0.3 + kPi, -0.7, 0.2 + kPi) - wrist(1.0, kPi / 2.0, 0.3, 0.7, 0.2)).norm(), 0.1);
}

// ---------------------------------------------------------------------------------------------------------------
// The Robotics Toolbox's Puma 560: poses computed by another program.

TEST(InverseKinematics, Puma560RoboticsToolboxPoses) {
  const RobotModel model = testing::LoadConfigRobot("puma560");
  const Kinematics fk(model);
  const InverseKinematics ik(model);
  const std::vector<testing::ReferencePose> poses = testing::ReadPumaReference();
  ASSERT_GE(poses.size(), 20u);
  int generic = 0;
  for (const testing::ReferencePose& ref : poses) {
    const bool singular = std::abs(WristSine(model, ref.q)) < kNearWristSingularity;
    // At the wrist singularity only q4 + q6 is determined: the seed supplies q4.
    const IkResult result = singular ? ik.SolveNearest(ref.X, ref.q) : ik.SolveAll(ref.X);
    ASSERT_FALSE(result.solutions.empty()) << result.message << " at q = " << Format(ref.q);
    EXPECT_TRUE(ContainsConfiguration(result, ref.q)) << "q = " << Format(ref.q);
    for (const IkSolution& solution : result.solutions) {
      // The reference pose is printed to 15 significant digits.
      const PoseError error = ErrorOf(fk.Flange(solution.q.data()), ref.X);
      EXPECT_LT(error.position_m, 1e-12) << Format(ref.q);
      EXPECT_LT(error.orientation_rad, 1e-12) << Format(ref.q);
    }
    if (!singular) {
      // A generic Puma pose has its 8 solutions: shoulder left / right, elbow up / down, wrist flipped or not.
      EXPECT_EQ(result.solutions.size(), 8u) << Format(ref.q);
      ++generic;
    }
  }
  EXPECT_GE(generic, 15);
}

// ---------------------------------------------------------------------------------------------------------------
// Refinement on perturbed (identified-like) geometries whose wrist axes do not intersect.

class RefinedRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(RefinedRoundTrip, EveryConfigurationIsRecoveredToTheTolerance) {
  const RobotModel model = PerturbedRobot(GetParam(), 31);
  const Kinematics fk(model);
  const InverseKinematics ik(model);
  ASSERT_FALSE(ik.is_ideal());
  std::mt19937 rng(77);
  constexpr int kConfigurations = 2000;
  int skipped = 0;
  int missed = 0;
  double worst_position = 0.0, worst_orientation = 0.0;
  for (int trial = 0; trial < kConfigurations; ++trial) {
    const JointVector q = RandomJoints(model, rng);
    if (std::abs(WristSine(model, q)) < kNearWristSingularity) {
      ++skipped;
      continue;
    }
    const Frame<double> target = fk.Tool(q.data());
    const IkResult result = ik.SolveAll(target);
    ASSERT_EQ(result.status, IkStatus::kOk) << result.message << " at q = " << Format(q);
    ASSERT_LE(result.solutions.size(), static_cast<size_t>(kMaxIkSolutions));
    for (const IkSolution& solution : result.solutions) {
      const PoseError error = ErrorOf(fk.Tool(solution.q.data()), target);
      worst_position = std::max(worst_position, error.position_m);
      worst_orientation = std::max(worst_orientation, error.orientation_rad);
      EXPECT_TRUE(solution.converged);
    }
    // Within about 1e-2 rad of a singularity two branches of the real geometry can lie closer together than the
    // ideal solutions are to them, and refinement may bring both starts to one of them: q may then be missing,
    // but only there (the Jacobian's smallest singular value says how near q is).
    const double sigma_min = Eigen::JacobiSVD<Eigen::MatrixXd>(GeometricJacobian(fk, q.data())).singularValues().minCoeff();
    if (!ContainsConfiguration(result, q)) {
      ++missed;
      EXPECT_LT(sigma_min, kNearSingularSigma) << "missed q = " << Format(q) << " far from singularities";
    }
    // The nearest solution to a seed is no further from it than q, which is a solution.
    JointVector seed = q;
    for (double& angle : seed) angle += 0.01;
    const IkResult nearest = ik.SolveNearest(target, seed);
    ASSERT_EQ(nearest.status, IkStatus::kOk) << nearest.message;
    if (sigma_min >= kNearSingularSigma) {
      EXPECT_LT(MaxRawDifference(nearest.solutions.front().q, q), kSameConfiguration) << Format(q);
    }
  }
  EXPECT_LE(worst_position, kRefinedTolerance);
  EXPECT_LE(worst_orientation, kRefinedTolerance);
  EXPECT_LE(skipped, 3);
  EXPECT_LE(missed, kConfigurations / 100);
  std::cout << GetParam() << " perturbed: " << kConfigurations - skipped << " refined round trips, " << missed
            << " without the generating configuration (all near a singularity), worst errors " << worst_position
            << " m, " << worst_orientation << " rad\n";
}

INSTANTIATE_TEST_SUITE_P(ConfigRobots, RefinedRoundTrip, ::testing::ValuesIn(testing::ConfigRobotNames()));

// ---------------------------------------------------------------------------------------------------------------
// Branch selection.

TEST(InverseKinematics, SolveNearestSortsByDistanceAndHonoursTheLimit) {
  const RobotModel model = testing::LoadConfigRobot("puma560");
  const Kinematics fk(model);
  const InverseKinematics all(model);
  IkOptions options;
  options.max_nearest_solutions = 1;
  const InverseKinematics one(model, options);
  std::mt19937 rng(4);
  for (int trial = 0; trial < 500; ++trial) {
    const JointVector q = RandomJoints(model, rng);
    const Frame<double> target = fk.Tool(q.data());
    JointVector seed = q;
    for (double& angle : seed) angle -= 0.05;
    const IkResult result = all.SolveNearest(target, seed);
    ASSERT_EQ(result.status, IkStatus::kOk);
    EXPECT_TRUE(ContainsConfiguration(result, q)) << Format(q);
    // Within limits first, then by distance to the seed (joint 6 of the Puma turns 532 deg: raw difference). The
    // first is no further from the seed than q, which is a solution (near a singularity another can be nearer).
    auto distance = [&](const JointVector& a) {
      double d = 0.0;
      for (int i = 0; i < 6; ++i) {
        const double delta = i == 5 ? a[i] - seed[i] : std::remainder(a[i] - seed[i], 2.0 * kPi);
        d += delta * delta;
      }
      return std::sqrt(d);
    };
    EXPECT_LE(distance(result.solutions.front().q), distance(q) + 1e-12);
    double previous = 0.0;
    bool within = true;
    for (const IkSolution& solution : result.solutions) {
      if (solution.within_limits == within) {
        EXPECT_GE(distance(solution.q), previous - 1e-12);
      }
      if (!solution.within_limits) within = false;
      previous = distance(solution.q);
    }
    const IkResult first = one.SolveNearest(target, seed);
    ASSERT_EQ(first.status, IkStatus::kOk);
    ASSERT_EQ(first.solutions.size(), 1u);
    EXPECT_LT(MaxRawDifference(first.solutions.front().q, result.solutions.front().q), 1e-12);
  }
}

TEST(InverseKinematics, WideJointTakesTheRepresentativeNearestTheSeed) {
  // KR 15/2 joints 4 and 6 turn +-350 deg: q4 = 5.5 rad and 5.5 - 2 pi are both within limits.
  const RobotModel model = testing::LoadConfigRobot("kuka_kr15_2");
  const Kinematics fk(model);
  const InverseKinematics ik(model);
  const JointVector q = {0.2, -1.0, 0.5, 5.5, 0.8, -5.0};
  const Frame<double> target = fk.Tool(q.data());
  const IkResult nearest = ik.SolveNearest(target, q);
  ASSERT_EQ(nearest.status, IkStatus::kOk);
  EXPECT_LT(MaxRawDifference(nearest.solutions.front().q, q), kSameConfiguration);
  // Without a seed the representative in (-pi, pi] is returned.
  const IkResult all = ik.SolveAll(target);
  ASSERT_TRUE(ContainsConfiguration(all, q));
  for (const IkSolution& solution : all.solutions) {
    if (MaxAngleDifference(solution.q, q) < kSameConfiguration) {
      EXPECT_NEAR(solution.q[3], 5.5 - 2.0 * kPi, kSameConfiguration);
      EXPECT_NEAR(solution.q[5], -5.0 + 2.0 * kPi, kSameConfiguration);
    }
  }
  // A seed on the other side picks the other representative.
  JointVector seed = q;
  seed[3] = -0.5;
  const IkResult other = ik.SolveNearest(target, seed);
  ASSERT_EQ(other.status, IkStatus::kOk);
  EXPECT_NEAR(other.solutions.front().q[3], 5.5 - 2.0 * kPi, kSameConfiguration);
}

TEST(InverseKinematics, EveryWideJointIsTheTurnNearestTheSeedWithinLimits) {
  // Random seeds anywhere within the limits, so that for some solutions the turn nearest the seed lies past a
  // limit: each returned angle of a joint of more than one turn must be, among its representatives q + 2 k pi
  // within the limits, the one nearest the seed (checked here by trying the turns one by one).
  for (const std::string& name : {std::string("kuka_kr15_2"), std::string("puma560")}) {
    const RobotModel model = testing::LoadConfigRobot(name);
    const Kinematics fk(model);
    const InverseKinematics ik(model);
    std::mt19937 rng(27);
    int compared = 0;
    for (int trial = 0; trial < 1000; ++trial) {
      const JointVector q = RandomJoints(model, rng);
      const JointVector seed = RandomJoints(model, rng);
      const IkResult result = ik.SolveNearest(fk.Tool(q.data()), seed);
      ASSERT_EQ(result.status, IkStatus::kOk) << result.message;
      for (const IkSolution& solution : result.solutions) {
        if (!solution.within_limits) continue;
        for (int i = 0; i < 6; ++i) {
          const JointLimit& limit = model.joint_limits[i];
          if (limit.upper - limit.lower <= 2.0 * kPi) continue;
          ASSERT_GE(solution.q[i], limit.lower);
          ASSERT_LE(solution.q[i], limit.upper);
          for (int k = -3; k <= 3; ++k) {
            const double other = solution.q[i] + 2.0 * kPi * k;
            if (k == 0 || other < limit.lower || other > limit.upper) continue;
            EXPECT_LE(std::abs(solution.q[i] - seed[i]), std::abs(other - seed[i]) + 1e-12)
                << name << " joint " << i + 1 << " seed " << seed[i];
            ++compared;
          }
        }
      }
    }
    EXPECT_GT(compared, 1000) << name;
  }
}

TEST(InverseKinematics, WristSingularPoseTakesQ4FromTheSeed) {
  const RobotModel model = testing::LoadConfigRobot("kuka_kr15_2");
  const Kinematics fk(model);
  const InverseKinematics ik(model);
  const JointVector q = {0.4, -1.1, 0.6, 0.7, 0.0, -0.3};  // q5 = 0: axes 4 and 6 aligned
  const Frame<double> target = fk.Tool(q.data());
  const IkResult all = ik.SolveAll(target);
  ASSERT_EQ(all.status, IkStatus::kOk) << all.message;
  int singular = 0;
  for (const IkSolution& solution : all.solutions) {
    const PoseError error = ErrorOf(fk.Tool(solution.q.data()), target);
    EXPECT_LT(error.position_m, kReproduced);
    EXPECT_LT(error.orientation_rad, kReproduced);
    singular += solution.wrist_singular ? 1 : 0;
  }
  EXPECT_GE(singular, 1);
  const IkResult nearest = ik.SolveNearest(target, q);
  ASSERT_EQ(nearest.status, IkStatus::kOk);
  EXPECT_TRUE(nearest.solutions.front().wrist_singular);
  EXPECT_LT(MaxRawDifference(nearest.solutions.front().q, q), kSameConfiguration);
  // Another seed for q4: q4 + q6 stays what the pose says (axes 4 and 6 turn the same way at q5 = 0 here).
  JointVector seed = q;
  seed[3] = 1.5;
  const IkResult shifted = ik.SolveNearest(target, seed);
  ASSERT_EQ(shifted.status, IkStatus::kOk);
  const IkSolution& s = shifted.solutions.front();
  EXPECT_NEAR(s.q[3], 1.5, kSameConfiguration);
  const PoseError error = ErrorOf(fk.Tool(s.q.data()), target);
  EXPECT_LT(error.position_m, kReproduced);
  EXPECT_LT(error.orientation_rad, kReproduced);
}

TEST(InverseKinematics, ShoulderSingularPoseTakesQ1FromTheSeed) {
  // The A465 standing straight up (q2 = q3 = 0) has its wrist centre on axis 1: q1 is free.
  const RobotModel model = testing::LoadConfigRobot("crs_a465");
  const Kinematics fk(model);
  const InverseKinematics ik(model);
  const JointVector q = {0.4, 0.0, 0.0, 0.3, 0.5, 0.2};
  const Frame<double> target = fk.Tool(q.data());
  const IkResult nearest = ik.SolveNearest(target, q);
  ASSERT_EQ(nearest.status, IkStatus::kOk) << nearest.message;
  EXPECT_LT(MaxRawDifference(nearest.solutions.front().q, q), kSameConfiguration);
  const IkResult all = ik.SolveAll(target);
  ASSERT_EQ(all.status, IkStatus::kOk) << all.message;
  for (const IkSolution& solution : all.solutions) {
    const PoseError error = ErrorOf(fk.Tool(solution.q.data()), target);
    EXPECT_LT(error.position_m, kReproduced);
    EXPECT_LT(error.orientation_rad, kReproduced);
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Paths. The paper (section 4.2) chose each joint's root separately, nearest the previous value, and could then
// not follow a joint through zero, where two roots mirrored through zero appear and the wrong one is nearer; it
// patched that by forcing the opposite sign. Choosing the whole configuration nearest the previous one needs no
// such rule: these paths cross zero in q3 and q5 and must stay on one branch with small steps.

struct PathCheck {
  double largest_step = 0.0;  // rad, largest joint change between consecutive targets
  double min_q = std::numeric_limits<double>::infinity();
  double max_q = -std::numeric_limits<double>::infinity();
  double worst_position = 0.0, worst_orientation = 0.0;
};

PathCheck CheckPath(const Kinematics& fk, const std::vector<Frame<double>>& targets,
                    const std::vector<IkResult>& results, int joint) {
  PathCheck check;
  EXPECT_EQ(results.size(), targets.size());
  for (size_t k = 0; k < results.size(); ++k) {
    EXPECT_EQ(results[k].status, IkStatus::kOk) << "step " << k << ": " << results[k].message;
    if (results[k].solutions.empty()) return check;
    const JointVector& q = results[k].solutions.front().q;
    const PoseError error = ErrorOf(fk.Tool(q.data()), targets[k]);
    check.worst_position = std::max(check.worst_position, error.position_m);
    check.worst_orientation = std::max(check.worst_orientation, error.orientation_rad);
    check.min_q = std::min(check.min_q, q[joint]);
    check.max_q = std::max(check.max_q, q[joint]);
    if (k > 0) check.largest_step = std::max(check.largest_step, MaxRawDifference(q, results[k - 1].solutions.front().q));
  }
  return check;
}

// Targets along a straight line through X0's position at X0's orientation: X0.p + s v for s = -before to +after
// (m) in `steps` equal steps; with before = after and steps even, target steps / 2 is X0 itself.
std::vector<Frame<double>> StraightLine(const Frame<double>& X0, const Vec3<double>& v, double before, double after,
                                        int steps) {
  std::vector<Frame<double>> targets(steps + 1);
  for (int k = 0; k <= steps; ++k) {
    targets[k].R = X0.R;
    const int from_middle = 2 * k - steps;  // exactly 0 at k = steps / 2
    targets[k].p = X0.p + v * (from_middle < 0 ? before * from_middle / steps : after * from_middle / steps);
  }
  return targets;
}

// Direction in which joint `joint` alone moves the wrist centre (origin of modified-DH frame 4) at q. At constant
// orientation the tool moves with the wrist centre, so along this line that joint moves and the others of the arm
// do not, to first order.
Vec3<double> WristCentreDirection(const RobotModel& model, JointVector q, int joint) {
  const Kinematics mdh(model.convention == Convention::kModifiedDH ? model : ToModifiedDH(model));
  constexpr double kStep = 1e-6;
  q[joint] += kStep;
  const Vec3<double> plus = mdh.AllFrames(q.data())[4].p;
  q[joint] -= 2.0 * kStep;
  const Vec3<double> minus = mdh.AllFrames(q.data())[4].p;
  return (plus - minus).normalized();
}

// Bound on a step's joint change: the paths below move the tool by 1 mm per step, away from any singularity other
// than the one crossed exactly, where joint rates stay well below 10 rad per m.
constexpr double kLargestPathStep = 0.05;

TEST(InverseKinematics, PathThroughQ3ZeroStaysOnOneBranch) {
  // On the KR 15/2, q3 = 0 has the forearm 14 deg short of stretched (q3 = 0.245 rad): the line runs 0.2 m into
  // the bent side and only 0.05 m towards the stretched one, which it would leave the workspace through.
  const RobotModel model = testing::LoadConfigRobot("kuka_kr15_2");
  const Kinematics fk(model);
  const InverseKinematics ik(model);
  const JointVector q0 = {0.3, -1.2, 0.0, 0.4, 0.8, 0.2};  // q3 = 0 halfway
  constexpr int kSteps = 250;                              // 0.25 m in 1 mm steps
  const std::vector<Frame<double>> targets =
      StraightLine(fk.Tool(q0.data()), WristCentreDirection(model, q0, 2), 0.2, 0.05, kSteps);
  const IkResult start = ik.SolveNearest(targets.front(), q0);
  ASSERT_EQ(start.status, IkStatus::kOk) << start.message;
  const std::vector<IkResult> results = ik.SolvePath(targets, start.solutions.front().q);
  const PathCheck check = CheckPath(fk, targets, results, 2);
  EXPECT_LT(check.largest_step, kLargestPathStep);
  EXPECT_LT(check.min_q, -0.1);  // q3 crosses zero
  EXPECT_GT(check.max_q, 0.1);
  EXPECT_LT(check.worst_position, kReproduced);
  EXPECT_LT(check.worst_orientation, kReproduced);
  ASSERT_EQ(results.size(), targets.size());
  EXPECT_LT(MaxRawDifference(results[kSteps / 2].solutions.front().q, q0), kSameConfiguration);
  EXPECT_LT(results.front().solutions.front().q[2] * results.back().solutions.front().q[2], 0.0);
}

TEST(InverseKinematics, PathExactlyThroughTheWristSingularityStaysOnOneBranch) {
  // The middle target is the pose of q5 = 0 itself. Moving the wrist centre by joint 2 at constant orientation
  // turns axis 4 against axis 6, so q5 passes through zero there while q4 and q6 stay put (to first order).
  const RobotModel model = testing::LoadConfigRobot("kuka_kr15_2");
  const Kinematics fk(model);
  const InverseKinematics ik(model);
  const JointVector q0 = {0.3, -1.2, -1.0, 0.7, 0.0, -0.4};
  constexpr int kSteps = 300;  // 0.3 m in 1 mm steps
  const std::vector<Frame<double>> targets =
      StraightLine(fk.Tool(q0.data()), WristCentreDirection(model, q0, 1), 0.15, 0.15, kSteps);
  ASSERT_EQ(targets[kSteps / 2].p, fk.Tool(q0.data()).p);
  const IkResult start = ik.SolveNearest(targets.front(), q0);
  ASSERT_EQ(start.status, IkStatus::kOk) << start.message;
  const std::vector<IkResult> results = ik.SolvePath(targets, start.solutions.front().q);
  const PathCheck check = CheckPath(fk, targets, results, 4);
  EXPECT_LT(check.largest_step, kLargestPathStep);
  EXPECT_LT(check.worst_position, kReproduced);
  EXPECT_LT(check.worst_orientation, kReproduced);
  ASSERT_EQ(results.size(), targets.size());
  const IkSolution& middle = results[kSteps / 2].solutions.front();
  EXPECT_TRUE(middle.wrist_singular);
  EXPECT_LT(std::abs(middle.q[4]), 1e-9);
  // There the arm is q0's, and of the wrist only q4 - q6 is determined (axes 4 and 6 point opposite ways at
  // q5 = 0 on the KR 15/2); which q4 the continuous branch has depends on the direction it crosses in.
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(middle.q[i], q0[i], 1e-9) << Format(middle.q);
  EXPECT_LT(AngleDifference(middle.q[3] - middle.q[5], q0[3] - q0[5]), 1e-9) << Format(middle.q);
  // q5 changes sign through the singularity (the continuous branch).
  const double first_q5 = results.front().solutions.front().q[4];
  const double last_q5 = results.back().solutions.front().q[4];
  EXPECT_LT(first_q5 * last_q5, 0.0) << first_q5 << " " << last_q5;
  EXPECT_GT(std::min(std::abs(first_q5), std::abs(last_q5)), 0.05);
}

TEST(InverseKinematics, RefinedPathThroughQ3ZeroStaysOnOneBranch) {
  const RobotModel model = PerturbedRobot("kuka_kr15_2", 5);
  const Kinematics fk(model);
  IkOptions options;
  options.max_nearest_solutions = 1;  // the fast mode a path needs
  const InverseKinematics ik(model, options);
  ASSERT_FALSE(ik.is_ideal());
  const JointVector q0 = {-0.5, -1.4, 0.0, -0.6, -0.7, 1.0};
  const std::vector<Frame<double>> targets =
      StraightLine(fk.Tool(q0.data()), WristCentreDirection(model, q0, 2), 0.2, 0.05, 250);
  const IkResult start = ik.SolveNearest(targets.front(), q0);
  ASSERT_EQ(start.status, IkStatus::kOk) << start.message;
  const std::vector<IkResult> results = ik.SolvePath(targets, start.solutions.front().q);
  const PathCheck check = CheckPath(fk, targets, results, 2);
  EXPECT_LT(check.largest_step, kLargestPathStep);
  EXPECT_LT(check.min_q, -0.1);
  EXPECT_GT(check.max_q, 0.1);
  EXPECT_LE(check.worst_position, kRefinedTolerance);
  EXPECT_LE(check.worst_orientation, kRefinedTolerance);
}

// ---------------------------------------------------------------------------------------------------------------
// Targets without solutions, and bad input.

TEST(InverseKinematics, LooseTolerancesStillDropCandidatesThatMissByMoreThanOneMicrometre) {
  // Tolerances looser than the solver's own limit for any returned solution (1e-6 m and rad): a candidate that meets
  // the tolerances but misses by more than that limit (here the wrist snapped to q5 = 0 within a 1e-3 singularity
  // threshold, 2e-5 rad away) is not returned by SolveAll, just as SolveNearest drops it. (The review of the direct
  // listing of checked candidates found SolveAll returning it, and one solution more than SolveNearest.)
  const RobotModel model = testing::LoadConfigRobot("puma560");
  IkOptions options;
  options.position_tolerance_m = 1e-4;
  options.orientation_tolerance_rad = 1e-4;
  options.wrist_singularity_threshold = 1e-3;
  const InverseKinematics ik(model, options);
  const JointVector q = {0.3, -0.5, 0.4, 0.2, 2e-5, 0.1};
  const Frame<double> target = Kinematics(model).Tool(q.data());
  const IkResult all = ik.SolveAll(target);
  const IkResult nearest = ik.SolveNearest(target, q);
  ASSERT_EQ(all.status, IkStatus::kOk) << all.message;
  ASSERT_EQ(nearest.status, IkStatus::kOk) << nearest.message;
  EXPECT_EQ(all.solutions.size(), nearest.solutions.size());
  for (const IkSolution& solution : all.solutions) {
    EXPECT_LE(solution.position_error_m, 1e-6) << Format(solution.q);
    EXPECT_LE(solution.orientation_error_rad, 1e-6) << Format(solution.q);
  }
}

TEST(InverseKinematics, TargetOutOfReachIsUnreachable) {
  for (const std::string& name : testing::ConfigRobotNames()) {
    const InverseKinematics ik(testing::LoadConfigRobot(name));
    Frame<double> target;
    target.p = Vec3<double>(5.0, 0.0, 0.5);
    const IkResult result = ik.SolveAll(target);
    EXPECT_EQ(result.status, IkStatus::kUnreachable) << name;
    EXPECT_TRUE(result.solutions.empty());
    EXPECT_FALSE(result.message.empty());
    const IkResult nearest = ik.SolveNearest(target, JointVector{});
    EXPECT_EQ(nearest.status, IkStatus::kUnreachable);
    const std::vector<IkResult> path = ik.SolvePath({target, target}, JointVector{});
    ASSERT_EQ(path.size(), 1u);  // stops at the first target
    EXPECT_EQ(path[0].status, IkStatus::kUnreachable);
  }
}

TEST(InverseKinematics, OrientationOutOfReachOfANonPerpendicularWrist) {
  // With alpha4 = alpha5 = 30 deg (modified DH) axis 6 stays within 60 deg of axis 4. The general wrist solves
  // its own poses, and a pose that needs axis 6 further from axis 4 than that has no solution.
  const RobotModel nominal = ToModifiedDH(testing::LoadConfigRobot("kuka_kr15_2"));
  RobotModel model = nominal;
  model.links[4].alpha = 30.0 * kPi / 180.0;
  model.links[5].alpha = 30.0 * kPi / 180.0;
  const Kinematics fk(model);
  const InverseKinematics ik(model);
  std::mt19937 rng(12);
  for (int trial = 0; trial < 1000; ++trial) {
    const JointVector q = RandomJoints(model, rng);
    if (std::abs(WristSine(model, q)) < kNearWristSingularity) continue;
    const Frame<double> target = fk.Tool(q.data());
    const IkResult result = ik.SolveAll(target);
    ASSERT_EQ(result.status, IkStatus::kOk) << result.message;
    EXPECT_TRUE(ContainsConfiguration(result, q)) << Format(q);
  }
  // The arm is the nominal robot's, so the nominal robot's solutions give every arm configuration that reaches a
  // wrist centre p_w, and with them every direction axis 4 can have there.
  const Kinematics nominal_fk(nominal);
  const InverseKinematics nominal_ik(nominal);
  const JointVector q = {0.1, -1.0, -1.0, 0.2, 0.5, 0.0};
  const Vec3<double> p_w = nominal_fk.AllFrames(q.data())[4].p;  // origin of frames 4, 5 and 6
  Frame<double> X_6_tool;
  X_6_tool.TranslateLocal(Axis::kX, nominal.flange_a);
  X_6_tool.RotateLocal(Axis::kX, MakeCosSin(nominal.flange_alpha));
  auto tool_pose = [&](const Mat3<double>& R_6) {
    Frame<double> X_6;
    X_6.R = R_6;
    X_6.p = p_w + nominal.links[5].d * R_6.col(2);
    return X_6 * X_6_tool;
  };
  const IkResult arms = nominal_ik.SolveAll(tool_pose(Mat3<double>::Identity()));
  ASSERT_GE(arms.solutions.size(), 4u);  // two or four arm configurations, each with two wrists
  std::vector<Vec3<double>> axis4;
  for (const IkSolution& solution : arms.solutions) {
    const Frame<double> frame4 = nominal_fk.AllFrames(solution.q.data())[4];
    ASSERT_LT((frame4.p - p_w).norm(), 1e-12);
    axis4.push_back(frame4.R.col(2));
  }
  std::normal_distribution<double> normal(0.0, 1.0);
  int unreachable = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Quaterniond random(normal(rng), normal(rng), normal(rng), normal(rng));
    const Mat3<double> R_6 = random.normalized().toRotationMatrix();
    double nearest = kPi;
    for (const Vec3<double>& z4 : axis4) nearest = std::min(nearest, std::acos(std::clamp(z4.dot(R_6.col(2)), -1.0, 1.0)));
    if (nearest < 60.0 * kPi / 180.0 + 1e-3) continue;  // reachable, or too close to the edge to tell
    ++unreachable;
    const IkResult result = ik.SolveAll(tool_pose(R_6));
    EXPECT_EQ(result.status, IkStatus::kUnreachable) << result.message;
    EXPECT_TRUE(result.solutions.empty());
    EXPECT_NE(result.message.find("orientation"), std::string::npos) << result.message;
  }
  EXPECT_GE(unreachable, 10);
}

TEST(InverseKinematics, TargetReachableOnlyOutsideTheLimits) {
  RobotModel model = testing::LoadConfigRobot("kuka_kr15_2");
  const Kinematics fk(model);
  const JointVector q = {0.3, -1.2, 0.4, 0.5, 0.9, -0.6};
  const Frame<double> target = fk.Tool(q.data());
  const IkResult free_result = InverseKinematics(model).SolveAll(target);
  ASSERT_EQ(free_result.status, IkStatus::kOk);
  // Joint 1 limited to [0.8, 1.2] rad, where none of the solutions' q1 lies.
  for (const IkSolution& solution : free_result.solutions) {
    ASSERT_TRUE(solution.q[0] < 0.8 || solution.q[0] > 1.2) << solution.q[0];
  }
  model.joint_limits[0] = {0.8, 1.2};
  const InverseKinematics ik(model);
  const IkResult result = ik.SolveAll(target);
  EXPECT_EQ(result.status, IkStatus::kNoSolutionWithinLimits) << result.message;
  EXPECT_EQ(result.solutions.size(), free_result.solutions.size());
  for (const IkSolution& solution : result.solutions) {
    EXPECT_FALSE(solution.within_limits);
    EXPECT_TRUE(solution.converged);
    const PoseError error = ErrorOf(fk.Tool(solution.q.data()), target);
    EXPECT_LT(error.position_m, kReproduced);
  }
  EXPECT_EQ(ik.SolveNearest(target, q).status, IkStatus::kNoSolutionWithinLimits);
  const std::vector<IkResult> path = ik.SolvePath({target, target}, q);
  ASSERT_EQ(path.size(), 1u);
  EXPECT_EQ(path[0].status, IkStatus::kNoSolutionWithinLimits);
}

TEST(InverseKinematics, InvalidInputIsRefused) {
  const RobotModel model = testing::LoadConfigRobot("puma560");
  const InverseKinematics ik(model);
  const JointVector q = {0.1, 0.2, -0.3, 0.4, 0.5, 0.6};
  const Frame<double> good = Kinematics(model).Tool(q.data());
  Frame<double> bad = good;
  bad.p.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ik.SolveAll(bad).status, IkStatus::kInvalidInput);
  bad = good;
  bad.R(1, 2) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ik.SolveAll(bad).status, IkStatus::kInvalidInput);
  bad = good;
  bad.R *= 1.001;  // not orthonormal
  EXPECT_EQ(ik.SolveAll(bad).status, IkStatus::kInvalidInput);
  bad = good;
  bad.R.col(2) = -bad.R.col(2);  // a reflection
  EXPECT_EQ(ik.SolveAll(bad).status, IkStatus::kInvalidInput);
  JointVector nan_seed = q;
  nan_seed[3] = std::numeric_limits<double>::quiet_NaN();
  const IkResult result = ik.SolveNearest(good, nan_seed);
  EXPECT_EQ(result.status, IkStatus::kInvalidInput);
  EXPECT_TRUE(result.solutions.empty());
  EXPECT_FALSE(result.message.empty());
  EXPECT_EQ(ik.SolveNearest(good, q).status, IkStatus::kOk);
  EXPECT_STREQ(IkStatusName(IkStatus::kInvalidInput), "invalid_input");
}

TEST(InverseKinematics, SeedsManyTurnsAwayStillWork) {
  const RobotModel model = testing::LoadConfigRobot("kuka_kr15_2");
  const Kinematics fk(model);
  const InverseKinematics ik(model);
  const JointVector q = {0.1, -1.0, 0.5, 0.4, 0.9, -0.2};
  const Frame<double> target = fk.Tool(q.data());
  for (double turns : {1e3, 1e9, 1e15}) {
    JointVector seed = q;
    for (double& angle : seed) angle += 2.0 * kPi * turns;
    const IkResult result = ik.SolveNearest(target, seed);
    ASSERT_EQ(result.status, IkStatus::kOk) << turns;
    EXPECT_TRUE(ContainsConfiguration(result, q)) << turns;
    for (const IkSolution& solution : result.solutions) {
      EXPECT_TRUE(solution.within_limits);
      EXPECT_TRUE(WithinJointLimits(model, solution.q.data()));
    }
  }
}

TEST(InverseKinematics, ConstructorRefusesRobotsPiepersMethodCannotSolve) {
  const RobotModel kuka = testing::LoadConfigRobot("kuka_kr15_2");
  RobotModel five = kuka;
  five.links.pop_back();
  five.joint_limits.pop_back();
  EXPECT_THROW(InverseKinematics{five}, std::invalid_argument);
  // alpha_4 (modified DH) = 0: axes 4 and 5 parallel, the wrist cannot reach every orientation.
  RobotModel parallel_wrist = kuka;
  parallel_wrist.links[3].alpha = 0.0;  // standard-DH alpha of joint 4 is modified-DH alpha_4
  try {
    InverseKinematics{parallel_wrist};
    ADD_FAILURE() << "accepted a degenerate wrist";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("wrist"), std::string::npos) << error.what();
  }
  RobotModel parallel_axis6 = kuka;
  parallel_axis6.links[4].alpha = 0.0;
  EXPECT_THROW(InverseKinematics{parallel_axis6}, std::invalid_argument);
  // A 10 cm wrist offset is a design, not a calibration error: no ideal spherical wrist to start from.
  RobotModel offset_wrist = kuka;
  offset_wrist.links[4].d = 0.1;
  EXPECT_THROW(InverseKinematics{offset_wrist}, std::invalid_argument);
  // a_1 = 0 and alpha_1 = 0 (modified DH): axes 1 and 2 coincide.
  RobotModel coincident = testing::LoadConfigRobot("puma560");
  coincident.links[0].alpha = 0.0;
  EXPECT_THROW(InverseKinematics{coincident}, std::invalid_argument);
  IkOptions options;
  options.max_nearest_solutions = 0;
  EXPECT_THROW((InverseKinematics{kuka, options}), std::invalid_argument);
  // A calibration-sized offset is accepted and refined.
  RobotModel identified = kuka;
  identified.links[4].d = 2e-4;
  EXPECT_FALSE(InverseKinematics{identified}.is_ideal());
}

}  // namespace
}  // namespace rmc

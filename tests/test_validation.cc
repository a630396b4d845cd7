// Validation and compensation against ground truth: a model that is the real robot predicts it exactly and its
// joint commands reach the targets; the nominal model's do not, by the deviations' effect.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "rmc/core/deviations.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/validation.h"
#include "robot_fixtures.h"

namespace rmc {
namespace {

struct Robots {
  RobotModel nominal;
  RobotModel actual;
};

Robots A465WithDeviations() {
  Robots r;
  r.nominal = testing::LoadConfigRobot("crs_a465");
  r.actual = ApplyDeviations(r.nominal, RandomDeviations(r.nominal, {1e-4, 1e-4}, 11));
  return r;
}

TEST(Validation, TheRealRobotAsModelHasNoErrorAndTheNominalOneHasSome) {
  const Robots r = A465WithDeviations();
  const ValidationReport report = ValidateAccuracy(r.nominal, r.actual, r.actual);
  EXPECT_EQ(report.configurations, 1000);
  EXPECT_LT(report.calibrated.max_m, 1e-12);
  // 0.1 mm / 0.1 mrad per parameter move the tool by a few tenths of a millimetre over the workspace.
  EXPECT_GT(report.nominal.rms_m, 1e-4);
  EXPECT_GE(report.nominal.max_m, report.nominal.rms_m);
  EXPECT_DOUBLE_EQ(report.repeatability_m, r.actual.repeatability_m);
}

TEST(Validation, OneReferencePointRemovesABaseTranslationExactly) {
  const Robots r = A465WithDeviations();
  RobotModel shifted = r.actual;
  shifted.base.x += 0.003;
  shifted.base.z -= 0.002;
  ValidationOptions aligned;
  EXPECT_LT(ValidateAccuracy(r.nominal, shifted, r.actual, aligned).calibrated.max_m, 1e-12);
  ValidationOptions raw;
  raw.alignment = GaugeAlignment::kNone;
  EXPECT_NEAR(ValidateAccuracy(r.nominal, shifted, r.actual, raw).calibrated.rms_m, std::hypot(0.003, 0.002), 1e-12);
  // AlignedToReferencePoint moves the prediction at q onto the measured point.
  const JointVector q = {0.2, 0.3, -0.4, 0.5, 0.6, -0.7};
  const Vec3<double> measured = Kinematics(r.actual).Tool(q.data()).p;
  const RobotModel fixed = AlignedToReferencePoint(shifted, q, measured);
  EXPECT_LT((Kinematics(fixed).Tool(q.data()).p - measured).norm(), 1e-15);
}

TEST(Compensation, JointCommandsOfTheTrueModelReachTheTargets) {
  const Robots r = A465WithDeviations();
  const Kinematics fk(r.nominal);
  std::mt19937 rng(5);
  std::vector<Frame<double>> targets;
  for (int k = 0; k < 200; ++k) {
    const std::vector<double> q = testing::RandomConfiguration(r.nominal, rng);
    targets.push_back(fk.Tool(q.data()));
  }
  const JointVector seed = {0.0, 0.3, 1.2, 0.0, 1.0, 0.0};
  const CompensationReport report = EvaluateCompensation(r.nominal, r.actual, r.actual, targets, seed);
  EXPECT_EQ(report.targets, 200);
  // Targets near a joint limit of the nominal robot can lie just outside the real one's: a few are refused.
  EXPECT_GE(report.reached, 195) << report.reached;
  EXPECT_LT(report.compensated.max_m, 1e-10);
  EXPECT_GT(report.uncompensated.rms_m, 1e-4);
}

}  // namespace
}  // namespace rmc

// How a calibration checks its own answer (docs/calibration.md, "How rmc checks its answer"): the statistical
// tests against their closed forms and tables, the error covariance against the closed form of one parameter, the
// predicted accuracy against the truth of simulated campaigns over several seeds, the prior keeping weak designs no
// worse than nominal, and misread graduations found, named and corrected.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "campaign_fixtures.h"
#include "robot_fixtures.h"
#include "rmc/core/campaign_plan.h"
#include "rmc/core/campaign_simulation.h"
#include "rmc/core/ceres_calibration.h"
#include "rmc/core/deviations.h"
#include "rmc/core/outlier_detection.h"
#include "rmc/core/predicted_accuracy.h"
#include "rmc/core/robot_file.h"
#include "rmc/core/statistical_tests.h"
#include "rmc/core/validation.h"

namespace rmc {
namespace {

using testing::LoadConfigRobot;
using testing::WithCamera;

// ---------------------------------------------------------------------------------------------------------------
// Statistics against tables.

TEST(StatisticalTests, NormalQuantilesAreTheTables) {
  EXPECT_NEAR(NormalQuantile(0.975), 1.959964, 1e-6);
  EXPECT_NEAR(NormalQuantile(0.9995), 3.290527, 1e-6);  // Baarda's critical value for alpha 0.001
  EXPECT_NEAR(NormalQuantile(0.5), 0.0, 1e-12);
  EXPECT_NEAR(NormalQuantile(0.025), -1.959964, 1e-6);
}

TEST(StatisticalTests, ChiSquareQuantilesAreTheTables) {
  // chi-square tables: 100 degrees of freedom, 5 % and 95 %: 77.929 and 124.342; 99.9 %: 149.449.
  EXPECT_NEAR(ChiSquareQuantile(0.05, 100), 77.929, 0.05);
  EXPECT_NEAR(ChiSquareQuantile(0.95, 100), 124.342, 0.05);
  EXPECT_NEAR(ChiSquareQuantile(0.999, 100), 149.449, 0.3);
}

TEST(StatisticalTests, VarianceFactorBandOf800DegreesOfFreedom) {
  // The reference notes: for n - u = 800 the 99.9 % band is about 0.84-1.18.
  const VarianceFactorTest test = TestVarianceFactor(1.0, 800);
  EXPECT_NEAR(test.lower, 0.84, 0.01);
  EXPECT_NEAR(test.upper, 1.18, 0.01);
  EXPECT_TRUE(test.passed);
  EXPECT_FALSE(TestVarianceFactor(1.3, 800).passed);
  EXPECT_FALSE(TestVarianceFactor(0.7, 800).passed);
  EXPECT_FALSE(TestVarianceFactor(233.0, 2000).passed);
}

// ---------------------------------------------------------------------------------------------------------------
// The error covariance of one parameter, z = a delta + n: closed forms.

TEST(EstimationErrorCovariance, OneParameterClosedForms) {
  const double a = 3.0, sigma = 0.5;
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, a);
  const Eigen::VectorXd prior = Eigen::VectorXd::Constant(1, sigma);
  // MAP: the posterior variance 1 / (a^2 + 1 / sigma^2).
  const Eigen::MatrixXd information = Eigen::MatrixXd::Constant(1, 1, 1.0 / (sigma * sigma));
  EXPECT_NEAR(EstimationErrorCovariance(R, {0}, prior, information, 1.0)(0, 0),
              1.0 / (a * a + 1.0 / (sigma * sigma)), 1e-12);
  // Least squares: 1 / a^2, whatever the prior; scaled by the variance factor.
  EXPECT_NEAR(EstimationErrorCovariance(R, {0}, prior, {}, 1.0)(0, 0), 1.0 / (a * a), 1e-12);
  EXPECT_NEAR(EstimationErrorCovariance(R, {0}, prior, {}, 4.0)(0, 0), 4.0 / (a * a), 1e-12);
  // Held at nominal: off by its whole deviation.
  EXPECT_NEAR(EstimationErrorCovariance(R, {}, prior, {}, 1.0)(0, 0), sigma * sigma, 1e-12);
}

TEST(EstimationErrorCovariance, AHeldParameterIsAbsorbedByItsTwin) {
  // Two equal columns (d[2] and d[3] at parallel axes): with the second held, the first takes the sum, so the error
  // of the first is the second's deviation and the error of the sum is only noise.
  Eigen::MatrixXd R(2, 2);
  R << 1.0, 1.0, 0.0, 0.0;
  const Eigen::VectorXd prior = Eigen::VectorXd::Constant(2, 0.1);
  const Eigen::MatrixXd C = EstimationErrorCovariance(R, {0}, prior, {}, 1.0);
  EXPECT_NEAR(C(0, 0), 1.0 + 0.01, 1e-12);
  EXPECT_NEAR(C(1, 1), 0.01, 1e-12);
  const double sum_variance = C(0, 0) + C(1, 1) + 2.0 * C(0, 1);
  EXPECT_NEAR(sum_variance, 1.0, 1e-12);
  // The prior of what the kept one stands for is that of the sum: 0.01 + 0.01.
  const Eigen::MatrixXd regrouped = RegroupedPriorCovariance({0}, prior, {{1, {{0, 1.0}}}});
  EXPECT_NEAR(regrouped(0, 0), 0.02, 1e-15);
}

TEST(PredictedAccuracy, NothingLearnedPredictsTheNominalError) {
  const RobotModel robot = WithCamera(LoadConfigRobot("crs_a465"));
  const std::vector<int> candidates = ModelParameterIndices(robot);
  const Eigen::VectorXd sigma = PriorSigmas(robot, candidates);
  const Eigen::MatrixXd prior = sigma.array().square().matrix().asDiagonal();
  const PredictedAccuracy p = PredictAccuracy(robot, candidates, prior, {}, 300);
  ASSERT_TRUE(p.valid);
  EXPECT_NEAR(p.calibrated.rms_m, p.nominal.rms_m, 1e-15);
  EXPECT_FALSE(p.Improves());
  // Half the prior's variance everywhere: the error shrinks by sqrt 2.
  const PredictedAccuracy half = PredictAccuracy(robot, candidates, 0.5 * prior, {}, 300);
  EXPECT_NEAR(half.calibrated.rms_m, p.nominal.rms_m / std::sqrt(2.0), 1e-12);
}

// The robot file's tolerances: the documented default, read, written back, refused when not positive.
TEST(ManufacturingTolerances, DefaultReadWrittenAndRefused) {
  RobotModel robot = LoadConfigRobot("crs_a465");
  EXPECT_FALSE(robot.tolerances.stated);
  EXPECT_EQ(robot.tolerances.length_m, 1e-4);
  EXPECT_EQ(robot.tolerances.angle_rad, 1e-4);
  EXPECT_EQ(RobotToYaml(robot).find("tolerances"), std::string::npos);
  robot.tolerances = {0.5e-3, 1e-3, true};
  const RobotModel again = ParseRobotYaml(RobotToYaml(robot), "again.yaml");
  EXPECT_TRUE(again.tolerances.stated);
  EXPECT_DOUBLE_EQ(again.tolerances.length_m, 0.5e-3);
  EXPECT_DOUBLE_EQ(again.tolerances.angle_rad, 1e-3);
  const Eigen::VectorXd sigma =
      PriorSigmas(again, {FindGeometryIndex(again, "d[1]"), FindGeometryIndex(again, "alpha[2]")});
  EXPECT_DOUBLE_EQ(sigma[0], 0.5e-3);
  EXPECT_DOUBLE_EQ(sigma[1], 1e-3);
  std::string text = RobotToYaml(robot);
  const std::string stated = "length_m: 5e-04";
  ASSERT_NE(text.find(stated), std::string::npos) << text;
  text.replace(text.find(stated), stated.size(), "length_m: 0");
  EXPECT_THROW(ParseRobotYaml(text, "zero.yaml"), RobotFileError);
}

// ---------------------------------------------------------------------------------------------------------------
// Simulated campaigns: the prediction against the truth, never worse than nominal.

struct Outcome {
  double nominal_m = 0.0;     // validation, taught work frame
  double calibrated_m = 0.0;
  PredictedAccuracy predicted;
  CheckedCalibration checked;
};

Outcome SolveAndValidate(const RobotModel& nominal, const RobotModel& actual, const Campaign& campaign) {
  Outcome out;
  out.checked = CalibrateWithOutlierDetection(nominal, campaign);
  const CalibrationResult& result = out.checked.result;
  EXPECT_TRUE(result.success) << result.message;
  std::vector<int> candidates;
  for (const ParameterEstimate& p : result.parameters) candidates.push_back(p.index);
  const std::vector<JointVector> frame = WorkFrameConfigurations(out.checked.cleaned);
  out.predicted = PredictAccuracy(nominal, candidates, result.error_covariance, frame);
  ValidationOptions options;
  options.frame_configurations = frame;
  const ValidationReport v = ValidateAccuracy(nominal, result.calibrated, actual, options);
  out.nominal_m = v.nominal.rms_m;
  out.calibrated_m = v.calibrated.rms_m;
  return out;
}

CampaignPlan Plan(const std::string& name) {
  return LoadCampaignPlan(std::string(RMC_SOURCE_DIR) + "/config/campaigns/" + name);
}

// The project's quick campaign (the end-to-end test's): worse than nominal on every seed before the prior.
TEST(CalibrationChecks, QuickCampaignIsNeverWorseThanNominalAndPredicted) {
  CampaignPlan plan = Plan("a465_lab_quick.yaml");
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    plan.simulation.seed = seed;
    const SimulatedCampaign sim = SimulateRulerCampaign(plan.nominal, plan.actual, plan.placements, plan.simulation);
    const Outcome o = SolveAndValidate(plan.nominal, plan.actual, sim.campaign);
    std::printf("quick seed %llu: nominal %.1f um, calibrated %.1f um, predicted %.1f um (nominal %.1f um)\n",
                static_cast<unsigned long long>(seed), o.nominal_m * 1e6, o.calibrated_m * 1e6,
                o.predicted.calibrated.rms_m * 1e6, o.predicted.nominal.rms_m * 1e6);
    EXPECT_LE(o.calibrated_m, 1.05 * o.nominal_m) << "seed " << seed;
    EXPECT_LE(o.predicted.calibrated.rms_m, 2.0 * o.calibrated_m) << "seed " << seed;
    EXPECT_GE(o.predicted.calibrated.rms_m, 0.5 * o.calibrated_m) << "seed " << seed;
    EXPECT_TRUE(o.checked.outliers.empty()) << "seed " << seed;
  }
}

// A single placement of the quick campaign: the weakest design a careless user would run.
TEST(CalibrationChecks, SinglePlacementIsNeverWorseThanNominal) {
  CampaignPlan plan = Plan("a465_lab_quick.yaml");
  for (size_t which = 0; which < plan.placements.size(); ++which) {
    for (uint64_t seed = 1; seed <= 2; ++seed) {
      plan.simulation.seed = seed;
      const SimulatedCampaign sim =
          SimulateRulerCampaign(plan.nominal, plan.actual, {plan.placements[which]}, plan.simulation);
      const Outcome o = SolveAndValidate(plan.nominal, plan.actual, sim.campaign);
      std::printf("single placement %zu seed %llu: nominal %.1f um, calibrated %.1f um, predicted %.1f um\n", which + 1,
                  static_cast<unsigned long long>(seed), o.nominal_m * 1e6, o.calibrated_m * 1e6,
                  o.predicted.calibrated.rms_m * 1e6);
      EXPECT_LE(o.calibrated_m, 1.05 * o.nominal_m) << "placement " << which + 1 << " seed " << seed;
      EXPECT_LE(o.predicted.calibrated.rms_m, 2.0 * o.calibrated_m) << "placement " << which + 1 << " seed " << seed;
      EXPECT_GE(o.predicted.calibrated.rms_m, 0.5 * o.calibrated_m) << "placement " << which + 1 << " seed " << seed;
    }
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Misread graduations on a KUKA KR 15/2: six placements of 38 steps and 8 pivot turns (282 images).

std::vector<RulerPlacement> Kr15Placements(int count) {
  std::vector<RulerPlacement> placements;
  for (int i = 0; i < count; ++i) {
    const double heading = -0.8 + 1.6 * i / std::max(1, count - 1);
    const double c = std::cos(heading), s = std::sin(heading);
    RulerPlacement p;
    p.name = "kr-" + std::to_string(i + 1);
    // A chord 1.0 m out, graduation 0 0.19 m to the side, stepping across the robot's front.
    p.nominal_pose = {c * 1.0 + s * 0.19, s * 1.0 - c * 0.19, 0.5, 0.0, 0.0, heading + 1.5707963267948966};
    p.steps = 38;
    p.camera_roll_rad = 0.5 * i;
    p.pivot_step = 19;
    p.pivot_turns_rad = {{0.7, 0.0, 0.0}, {-0.7, 0.0, 0.0}, {1.2, 0.0, 0.0}, {0.0, 0.15, 0.0}, {0.0, -0.15, 0.0},
                         {0.0, 0.0, 0.15}, {0.0, 0.0, -0.15}, {0.7, 0.1, -0.1}};
    placements.push_back(p);
  }
  return placements;
}

TEST(CalibrationChecks, MisreadGraduationsAreFoundNamedAndCorrected) {
  RobotModel nominal = WithCamera(LoadConfigRobot("kuka_kr15_2"));
  nominal.tool_is_parameter = true;
  const RobotModel actual = ApplyDeviations(nominal, RandomDeviations(nominal, {1e-4, 1e-4}, 21));
  SimulationOptions options;
  options.noise.offset_xy_m = options.noise.offset_z_m = 10e-6;
  options.noise.joint_repeatability_rad = 2.5e-5;
  options.teach_posture = {0.0, -1.5707963267948966, 1.5707963267948966, 0.0, 1.5707963267948966, 0.0};
  for (uint64_t seed = 1; seed <= 2; ++seed) {
    options.seed = seed;
    const SimulatedCampaign sim = SimulateRulerCampaign(nominal, actual, Kr15Placements(6), options);
    ASSERT_EQ(sim.campaign.ruler.size(), 282u);
    const Outcome clean = SolveAndValidate(nominal, actual, sim.campaign);
    EXPECT_TRUE(clean.checked.outliers.empty()) << "seed " << seed;
    // About 2 % of the rows with the graduation index one too high, at images chosen by a generator of their own.
    Campaign misread = sim.campaign;
    std::mt19937 pick(static_cast<unsigned>(100 + seed));
    std::vector<int> chosen;
    while (chosen.size() < 6) {
      const int i = std::uniform_int_distribution<int>(0, static_cast<int>(misread.ruler.size()) - 1)(pick);
      if (std::find(chosen.begin(), chosen.end(), i) != chosen.end()) continue;
      chosen.push_back(i);
      misread.ruler[static_cast<size_t>(i)].graduation += 1;
    }
    const Outcome o = SolveAndValidate(nominal, actual, misread);
    std::printf("KR 15/2 seed %llu: clean %.1f um, with 6 misreads %.1f um (nominal %.1f um), %zu outliers\n",
                static_cast<unsigned long long>(seed), clean.calibrated_m * 1e6, o.calibrated_m * 1e6,
                o.nominal_m * 1e6, o.checked.outliers.size());
    ASSERT_EQ(o.checked.outliers.size(), chosen.size()) << "seed " << seed;
    for (const Outlier& outlier : o.checked.outliers) {
      EXPECT_NE(std::find(chosen.begin(), chosen.end(), outlier.observation), chosen.end());
      EXPECT_EQ(outlier.reason, OutlierReason::kGraduationMisread);
      EXPECT_TRUE(outlier.corrected);
      EXPECT_EQ(outlier.graduation_shift, 1);  // named one too high
      EXPECT_EQ(outlier.step, sim.campaign.ruler[static_cast<size_t>(outlier.observation)].step);
    }
    // Corrected, the campaign is the clean one: the same calibrated robot.
    EXPECT_NEAR(o.calibrated_m, clean.calibrated_m, 0.02 * clean.calibrated_m + 1e-6) << "seed " << seed;
    EXPECT_TRUE(o.checked.variance_test.passed) << o.checked.variance_test.variance_factor;
  }
}

TEST(CalibrationChecks, AGrossErrorIsExcludedAsAResidual) {
  CampaignPlan plan = Plan("a465_lab_quick.yaml");
  plan.simulation.seed = 5;
  const SimulatedCampaign sim = SimulateRulerCampaign(plan.nominal, plan.actual, plan.placements, plan.simulation);
  Campaign bad = sim.campaign;
  bad.ruler[7].offset_m[1] += 0.5e-3;  // half a millimetre across: no misread, a bad image
  const CheckedCalibration checked = CalibrateWithOutlierDetection(plan.nominal, bad);
  ASSERT_TRUE(checked.result.success) << checked.result.message;
  ASSERT_EQ(checked.outliers.size(), 1u);
  EXPECT_EQ(checked.outliers[0].observation, 7);
  EXPECT_EQ(checked.outliers[0].reason, OutlierReason::kResidual);
  EXPECT_FALSE(checked.outliers[0].corrected);
  EXPECT_EQ(checked.cleaned.ruler.size(), bad.ruler.size() - 1);
  EXPECT_TRUE(checked.variance_test.passed) << checked.variance_test.variance_factor;
}

}  // namespace
}  // namespace rmc

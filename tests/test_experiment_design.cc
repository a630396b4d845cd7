// Experiment design against independent truth: information adds over placements as the solver's own projected
// Jacobian says, the predicted standard deviations are those Ceres' covariance reports for the same campaign, a
// placement the robot cannot perform is refused with the reason, the planner's choices improve its index and beat
// the hand-made plan, and a written plan loads back with exactly the chosen placements.
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "rmc/core/campaign_plan.h"
#include "rmc/core/ceres_calibration.h"
#include "rmc/core/campaign_simulation.h"
#include "rmc/core/experiment_design.h"
#include "test_files.h"

namespace rmc {
namespace {

using ::testing::HasSubstr;

CampaignPlan NineHoles() {
  return LoadCampaignPlan(std::string(RMC_SOURCE_DIR) + "/config/campaigns/a465_nine_holes.yaml");
}

DesignOptions OptionsOf(const CampaignPlan& plan) {
  DesignOptions options;
  options.simulation = plan.simulation;
  options.validation_configurations = 100;
  return options;
}

TEST(ExperimentDesign, InformationOfPlacementsAddsUpToThatOfTheirCampaign) {
  const CampaignPlan plan = NineHoles();
  const DesignEvaluator evaluator(plan.nominal, OptionsOf(plan));
  const CandidateInformation a = evaluator.Evaluate(plan.placements[0]);
  const CandidateInformation b = evaluator.Evaluate(plan.placements[4]);
  ASSERT_TRUE(a.feasible) << a.problem;
  ASSERT_TRUE(b.feasible) << b.problem;
  EXPECT_EQ(a.images, 1 + plan.placements[0].steps + static_cast<int>(plan.placements[0].pivot_turns_rad.size()));

  // The two placements simulated as one campaign, as rmc-sim would (without noise, at the nominal placement).
  SimulationOptions simulation = plan.simulation;
  simulation.placement_position_error_m = simulation.placement_angle_error_rad = 0.0;
  NoiseModel noise = simulation.noise;
  simulation.noise = NoiseModel{};
  SimulatedCampaign both = SimulateRulerCampaign(plan.nominal, plan.nominal,
                                                 {plan.placements[0], plan.placements[4]}, simulation);
  both.campaign.noise = noise;
  const Eigen::MatrixXd R =
      ProjectedInformationFactor(plan.nominal, both.campaign, evaluator.parameter_indices(), CalibrationOptions{});
  const Eigen::MatrixXd together = R.transpose() * R;
  const Eigen::MatrixXd sum = a.information + b.information;
  EXPECT_LT((together - sum).norm(), 1e-9 * sum.norm());
}

TEST(ExperimentDesign, PredictedSigmasAreThoseOfTheSolversCovariance) {
  // Noise-free data of the nine-hole plan at its nominal placements: Ceres' covariance at the solution is the
  // linearised one the design predicts, for every parameter the data determine far better than the prior.
  const CampaignPlan plan = NineHoles();
  const DesignEvaluator evaluator(plan.nominal, OptionsOf(plan));
  Eigen::MatrixXd information = Eigen::MatrixXd::Zero(static_cast<int>(evaluator.parameter_indices().size()),
                                                      static_cast<int>(evaluator.parameter_indices().size()));
  for (const RulerPlacement& p : plan.placements) information += evaluator.Evaluate(p).information;
  const DesignFigures figures = evaluator.Figures(information);

  SimulationOptions simulation = plan.simulation;
  simulation.placement_position_error_m = simulation.placement_angle_error_rad = 0.0;
  NoiseModel noise = simulation.noise;
  simulation.noise = NoiseModel{};
  SimulatedCampaign simulated = SimulateRulerCampaign(plan.nominal, plan.nominal, plan.placements, simulation);
  simulated.campaign.noise = noise;
  // Least squares, as the design predicts it: the prior on the geometry (on by default) would make every sigma the
  // posterior's, smaller than what the data alone give.
  CalibrationOptions least_squares;
  least_squares.geometry_prior = false;
  const CalibrationResult result = CalibrateWithCeres(plan.nominal, simulated.campaign, least_squares);
  ASSERT_TRUE(result.success) << result.message;
  int compared = 0;
  for (const ParameterEstimate& p : result.parameters) {
    if (!p.identifiable) continue;
    int k = 0;
    while (evaluator.parameter_names()[k] != p.name) ++k;
    const double plausible = evaluator.plausible()[k];
    const double predicted = figures.predicted_sigma[k];
    if (predicted > 0.2 * plausible) continue;  // the prior matters there; the solve has none on the geometry
    // The design projects every ruler coordinate out and linearises at the nominal placements; the solve holds
    // unseen ones, puts a weak prior on poorly determined ones and linearises at its own ruler estimates. Within
    // 10 % of each other.
    EXPECT_LE(p.sigma, predicted * 1.1) << p.name;
    EXPECT_GE(p.sigma, predicted * 0.7) << p.name;
    ++compared;
  }
  EXPECT_GE(compared, 10);
  EXPECT_GT(figures.predicted_rms_m, 0.0);
}

TEST(ExperimentDesign, APlacementOutOfReachIsInfeasibleWithTheReason) {
  const CampaignPlan plan = NineHoles();
  const DesignEvaluator evaluator(plan.nominal, OptionsOf(plan));
  RulerPlacement far = plan.placements[0];
  far.nominal_pose.x = 3.0;  // 3 m from the base: beyond the A465's reach
  const CandidateInformation c = evaluator.Evaluate(far);
  EXPECT_FALSE(c.feasible);
  EXPECT_THAT(c.problem, HasSubstr("cannot be reached"));
  EXPECT_EQ(c.information.size(), 0);
}

// A placement whose images need a larger joint move than the daemon allows is infeasible, with the joint named: the
// first placement's largest move (the return from the line's end to its pivot step, or a turn) against a limit just
// below it, then just above it.
TEST(ExperimentDesign, APlacementThatNeedsALargerJointMoveThanAllowedIsInfeasible) {
  const CampaignPlan plan = NineHoles();
  DesignOptions options = OptionsOf(plan);
  const DesignEvaluator unlimited(plan.nominal, options);
  const CandidateInformation reference = unlimited.Evaluate(plan.placements[0]);
  ASSERT_TRUE(reference.feasible) << reference.problem;
  const SimulatedCampaign simulated = SimulateRulerCampaign(plan.nominal, plan.nominal, {plan.placements[0]}, {});
  double largest = 0.0;
  size_t joint = 0;
  for (size_t k = 1; k < simulated.campaign.ruler.size(); ++k) {
    for (size_t j = 0; j < 6; ++j) {
      const double change = std::abs(simulated.campaign.ruler[k].q[j] - simulated.campaign.ruler[k - 1].q[j]);
      if (change > largest) largest = change, joint = j;
    }
  }
  options.max_joint_step_rad.fill(10.0);
  options.max_joint_step_rad[joint] = 0.9 * largest;
  const CandidateInformation refused = DesignEvaluator(plan.nominal, options).Evaluate(plan.placements[0]);
  EXPECT_FALSE(refused.feasible);
  EXPECT_THAT(refused.problem, HasSubstr("joint " + std::to_string(joint + 1) + " would move by"));
  options.max_joint_step_rad[joint] = 1.1 * largest;
  EXPECT_TRUE(DesignEvaluator(plan.nominal, options).Evaluate(plan.placements[0]).feasible);
}

TEST(ExperimentDesign, ThePlannerImprovesItsIndexAtEveryPickAndBeatsTheHandMadePlan) {
  const CampaignPlan plan = NineHoles();
  const DesignEvaluator evaluator(plan.nominal, OptionsOf(plan));
  std::vector<CandidateInformation> candidates;
  const int n = static_cast<int>(evaluator.parameter_indices().size());
  Eigen::MatrixXd hand_made = Eigen::MatrixXd::Zero(n, n);
  for (const RulerPlacement& p : plan.placements) {
    candidates.push_back(evaluator.Evaluate(p));
    hand_made += candidates.back().information;
    // The same hole with the camera rolled a further 90 degrees and a rise line.
    RulerPlacement rolled = p;
    rolled.camera_roll_rad += 1.5707963267948966;
    rolled.name += "-rolled";
    candidates.push_back(evaluator.Evaluate(rolled));
    RulerPlacement rise = p;
    rise.steps = 20;
    rise.step_m = {0.0, 0.0, 0.002};
    rise.pivot_step = 0;
    rise.name += "-rise";
    candidates.push_back(evaluator.Evaluate(rise));
  }
  const PlacementChoice choice = ChoosePlacements(evaluator, candidates, 9, DesignObjective::kDOptimality);
  ASSERT_EQ(choice.chosen.size(), 9u);
  for (size_t i = 1; i < choice.figures.size(); ++i) {
    EXPECT_GT(choice.figures[i].d_optimality, choice.figures[i - 1].d_optimality);
  }
  // The first pick is the best single candidate.
  double best_single = -1e300;
  for (const CandidateInformation& c : candidates) {
    if (c.feasible) best_single = std::max(best_single, evaluator.Figures(c.information).d_optimality);
  }
  EXPECT_DOUBLE_EQ(choice.figures[0].d_optimality, best_single);
  // Nine chosen placements see more than the nine hand-made ones, and predict a more accurate robot.
  const DesignFigures hand = evaluator.Figures(hand_made);
  EXPECT_GT(choice.figures.back().d_optimality, hand.d_optimality);
  EXPECT_LT(choice.figures.back().predicted_rms_m, hand.predicted_rms_m);

  // Required candidates come first; an infeasible one is refused.
  const PlacementChoice with_required = ChoosePlacements(evaluator, candidates, 3, DesignObjective::kDOptimality, {4});
  EXPECT_EQ(with_required.chosen.front(), 4);
  RulerPlacement far = plan.placements[0];
  far.nominal_pose.x = 3.0;
  candidates.push_back(evaluator.Evaluate(far));
  EXPECT_THROW(ChoosePlacements(evaluator, candidates, 3, DesignObjective::kDOptimality,
                                {static_cast<int>(candidates.size()) - 1}),
               std::invalid_argument);
  EXPECT_THROW(ChoosePlacements(evaluator, candidates, 0, DesignObjective::kDOptimality), std::invalid_argument);
}

class PlanWriterTest : public testing::FolderTest {
 protected:
  PlanWriterTest() : FolderTest("rmc_test_experiment_design_") {}
};

TEST_F(PlanWriterTest, AWrittenPlanLoadsBackWithExactlyTheChosenPlacements) {
  const std::string source = std::string(RMC_SOURCE_DIR) + "/config/campaigns/a465_nine_holes.yaml";
  const CampaignPlan plan = LoadCampaignPlan(source);
  std::vector<RulerPlacement> chosen = {plan.placements[2], plan.placements[7]};
  chosen[0].camera_roll_rad = 0.1 + 1.0 / 3.0;  // not a short decimal
  chosen[1].step_m = {0.0, 0.0, 0.002};
  chosen[1].name = "hole-8/rise";
  const std::string out = Path("chosen.yaml");
  SavePlanWithPlacements(source, chosen, "made by a test\nsecond line", out);
  const CampaignPlan loaded = LoadCampaignPlan(out);
  ASSERT_EQ(loaded.placements.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    const RulerPlacement& a = chosen[k];
    const RulerPlacement& b = loaded.placements[k];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.nominal_pose.x, b.nominal_pose.x);
    EXPECT_EQ(a.nominal_pose.yaw, b.nominal_pose.yaw);
    EXPECT_EQ(a.camera_roll_rad, b.camera_roll_rad);
    EXPECT_EQ(a.step_m, b.step_m);
    EXPECT_EQ(a.steps, b.steps);
    EXPECT_EQ(a.pivot_step, b.pivot_step);
    EXPECT_EQ(a.pivot_turns_rad, b.pivot_turns_rad);
  }
  // Everything else as the source has it: the same robot, deviations and noise.
  EXPECT_EQ(loaded.nominal.name, plan.nominal.name);
  ASSERT_EQ(loaded.deviations.size(), plan.deviations.size());
  for (size_t k = 0; k < plan.deviations.size(); ++k) EXPECT_EQ(loaded.deviations[k].value, plan.deviations[k].value);
  EXPECT_EQ(loaded.simulation.noise.offset_xy_m, plan.simulation.noise.offset_xy_m);
  EXPECT_THAT(Read(out), HasSubstr("# made by a test\n# second line\n"));
  // A source that is not a plan is refused and nothing is written.
  const std::string bad = Write("bad.yaml", "schema: rmc-plan/1\nrobot: nowhere.yaml\n");
  EXPECT_THROW(SavePlanWithPlacements(bad, chosen, "", Path("never.yaml")), CampaignPlanError);
  EXPECT_FALSE(std::filesystem::exists(Path("never.yaml")));
}

}  // namespace
}  // namespace rmc

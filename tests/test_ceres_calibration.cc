// The Ceres identification against the ground truth of simulated campaigns: exact recovery from noise-free data,
// and what the data cannot identify reported as such and left at nominal.
#include <cmath>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "campaign_fixtures.h"
#include "rmc/core/campaign_simulation.h"
#include "rmc/core/ceres_calibration.h"
#include "rmc/core/deviations.h"
#include "robot_fixtures.h"

namespace rmc {
namespace {

using ::testing::Contains;
using ::testing::HasSubstr;

// Deviations of 0.1 mm and 0.1 mrad (one sigma) per parameter: a robot with a few millimetres of error at the tool.
constexpr RandomDeviationSizes kDeviationSizes{1e-4, 1e-4};

struct Scenario {
  RobotModel nominal;
  RobotModel actual;
  SimulatedCampaign simulated;
};

Scenario A465Scenario(uint64_t seed, bool noisy, int placements, bool pivot_turns) {
  Scenario s;
  s.nominal = testing::WithCamera(testing::LoadConfigRobot("crs_a465"));
  s.nominal.tool_is_parameter = true;
  s.actual = ApplyDeviations(s.nominal, RandomDeviations(s.nominal, kDeviationSizes, seed));
  SimulationOptions options;
  options.seed = seed + 1000;
  options.teach_posture = testing::A465TeachPosture();
  if (noisy) {
    options.noise.offset_xy_m = 10e-6;
    options.noise.offset_z_m = 10e-6;
    // About 17 um of tool position per joint at the A465's reach: ISO 9283 repeatability (mean + 3 sigma of the
    // distance) near the stated +-0.05 mm.
    options.noise.joint_repeatability_rad = 2.5e-5;
  }
  s.simulated = SimulateRulerCampaign(s.nominal, s.actual, testing::A465Placements(placements, pivot_turns), options);
  return s;
}

// The nominal model with the true deviations of the given parameters: fixing the gauge at the truth, so that what
// the data can identify has an exact true value to compare with.
RobotModel NominalWithTruthAt(const Scenario& s, const std::vector<ParameterEstimate>& parameters) {
  std::vector<double> g = PackGeometry(s.nominal);
  const std::vector<double> truth = PackGeometry(s.actual);
  for (const ParameterEstimate& p : parameters) {
    if (!p.identifiable) g[p.index] = truth[p.index];
  }
  RobotModel out = s.nominal;
  UnpackGeometry(g, &out);
  return out;
}

std::vector<std::string> UnidentifiableNames(const CalibrationResult& result) {
  std::vector<std::string> names;
  for (const ParameterEstimate& p : result.parameters)
    if (!p.identifiable) names.push_back(p.name);
  return names;
}

TEST(CeresCalibration, ConstantOrientationCannotSeeTheToolOrTheBase) {
  // The paper's campaign shape: straight lines at constant camera orientation per placement.
  const Scenario s = A465Scenario(1, /*noisy=*/false, 3, /*pivot_turns=*/false);
  const CalibrationResult result = CalibrateWithCeres(s.nominal, s.simulated.campaign);
  ASSERT_TRUE(result.success) << result.message;
  const std::vector<std::string> missing = UnidentifiableNames(result);
  // Base yaw and height (theta[1], d[1]) are absorbed by the rulers' unknown poses; the parallel axes 2 and 3
  // leave d[2] + d[3] only; a constant tool offset is absorbed by each ruler's unknown position.
  EXPECT_THAT(missing, Contains("theta[1]"));
  EXPECT_THAT(missing, Contains("d[1]"));
  EXPECT_THAT(missing, Contains("tool.x"));
  EXPECT_THAT(missing, Contains("tool.y"));
  EXPECT_THAT(missing, Contains("tool.z"));
  // An unidentifiable parameter stays exactly at nominal, with no sigma: never an absurd correction.
  for (const ParameterEstimate& p : result.parameters) {
    if (!p.identifiable) {
      EXPECT_EQ(p.deviation, 0.0) << p.name;
      EXPECT_EQ(p.sigma, 0.0) << p.name;
    }
  }
}

TEST(CeresCalibration, PivotTurnsMakeTheToolObservable) {
  const Scenario still = A465Scenario(2, /*noisy=*/false, 3, /*pivot_turns=*/false);
  const Scenario turned = A465Scenario(2, /*noisy=*/false, 3, /*pivot_turns=*/true);
  const CalibrationResult a = CalibrateWithCeres(still.nominal, still.simulated.campaign);
  const CalibrationResult b = CalibrateWithCeres(turned.nominal, turned.simulated.campaign);
  ASSERT_TRUE(a.success) << a.message;
  ASSERT_TRUE(b.success) << b.message;
  // Turning the camera makes its offset from the flange visible: three more directions (the tool translation).
  EXPECT_EQ(a.observability.rank, 17);
  EXPECT_EQ(b.observability.rank, 20);
  EXPECT_THAT(UnidentifiableNames(a), Contains("tool.x"));
  // What stays unseen with the turns: the gauge of relative measurements and the parallel-axis pair among them.
  const std::vector<std::string> missing = UnidentifiableNames(b);
  EXPECT_THAT(missing, Contains("theta[1]"));
  EXPECT_THAT(missing, Contains("d[1]"));
}

TEST(CeresCalibration, NoiseFreeDataRecoverEveryIdentifiableParameter) {
  const Scenario s = A465Scenario(3, /*noisy=*/false, 3, /*pivot_turns=*/true);
  const CalibrationResult first = CalibrateWithCeres(s.nominal, s.simulated.campaign);
  ASSERT_TRUE(first.success) << first.message;
  // Fix what cannot be identified at the truth, and solve again: every identifiable value must come back.
  const RobotModel gauge_fixed = NominalWithTruthAt(s, first.parameters);
  CalibrationOptions tight;
  tight.function_tolerance = tight.parameter_tolerance = tight.gradient_tolerance = 1e-20;
  tight.max_iterations = 200;
  // No prior on poorly determined ruler coordinates: with exact data it could only pull the solution off the truth.
  tight.ruler_priors = false;
  // Nor on the geometry, for the same reason.
  tight.geometry_prior = false;
  // The same subset as the first solve (a second analysis could pick another member of a dependent pair).
  for (const ParameterEstimate& p : first.parameters)
    if (p.identifiable) tight.free_parameters.push_back(p.name);
  const CalibrationResult result = CalibrateWithCeres(gauge_fixed, s.simulated.campaign, tight);
  ASSERT_TRUE(result.success) << result.message;
  const std::vector<double> truth = PackGeometry(s.actual);
  const std::vector<double> nominal = PackGeometry(s.nominal);
  int checked = 0;
  for (const ParameterEstimate& p : result.parameters) {
    if (!p.identifiable) continue;
    const double true_deviation = truth[p.index] - nominal[p.index];
    const double error = p.estimate - truth[p.index];
    // 1e-13 absolute: the rounding floor of a least-squares solve over metre-sized lengths in double.
    EXPECT_LE(std::abs(error), 1e-9 * std::abs(true_deviation) + 1e-13) << p.name << " deviation " << true_deviation;
    ++checked;
  }
  // 30 candidates (24 DH, 6 tool); 10 are not identifiable from pierce points and distances: the gauge (theta[1],
  // d[1]), the parallel pair d[2] / d[3], the last link against the tool (4), the camera's turn about its optical
  // axis, and its tilt about the point it looks at (2).
  EXPECT_EQ(checked, 20);
  EXPECT_LT(result.final_cost, 1e-12);
}

TEST(CeresCalibration, RefusesWhatItCannotSolve) {
  const Scenario s = A465Scenario(9, false, 1, false);
  Campaign few = s.simulated.campaign;
  few.ruler.resize(3);
  const CalibrationResult result = CalibrateWithCeres(s.nominal, few);
  EXPECT_FALSE(result.success);
  EXPECT_THAT(result.message, HasSubstr("fewer measurements"));
  Campaign bad = s.simulated.campaign;
  bad.ruler[5].placement = 7;
  EXPECT_THAT(CalibrateWithCeres(s.nominal, bad).message, HasSubstr("placement 8"));
  bad = s.simulated.campaign;
  bad.ruler[4].offset_m[1] = std::nan("");
  EXPECT_THAT(CalibrateWithCeres(s.nominal, bad).message, HasSubstr("non-finite offset"));
  CalibrationOptions options;
  options.robust_loss = "tukey";
  EXPECT_THAT(CalibrateWithCeres(s.nominal, s.simulated.campaign, options).message, HasSubstr("robust_loss"));
}

}  // namespace
}  // namespace rmc

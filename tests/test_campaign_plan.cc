// Campaign plans: the shipped plans hold the designs they claim to, and a bad plan is refused with
// "FILE:LINE: KEY: problem".
#include "rmc/core/campaign_plan.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "campaign_fixtures.h"
#include "rmc/core/parameters.h"
#include "robot_fixtures.h"

namespace rmc {
namespace {

using ::testing::HasSubstr;

const std::string kCampaigns = std::string(RMC_SOURCE_DIR) + "/config/campaigns/";
const std::string kRobots = std::string(RMC_SOURCE_DIR) + "/config/robots/";

TEST(CampaignPlan, LabPlanIsTheFixturesDesign) {
  const CampaignPlan plan = LoadCampaignPlan(kCampaigns + "a465_lab.yaml");
  const RobotModel camera = testing::WithCamera(testing::LoadConfigRobot("crs_a465"));
  EXPECT_EQ(plan.nominal.name, "crs_a465");
  EXPECT_EQ(plan.nominal.tool.x, camera.tool.x);
  EXPECT_EQ(plan.nominal.tool.y, camera.tool.y);
  EXPECT_EQ(plan.nominal.tool.z, camera.tool.z);
  EXPECT_TRUE(plan.nominal.tool_is_parameter);
  EXPECT_EQ(plan.deviations.size(), 30u);  // every model parameter, the tool's six too
  const NoiseModel& noise = plan.simulation.noise;
  EXPECT_EQ(noise.offset_xy_m, 10e-6);
  EXPECT_EQ(noise.offset_z_m, 10e-6);
  EXPECT_EQ(noise.joint_repeatability_rad, 2.5e-5);
  EXPECT_EQ(plan.simulation.teach_posture, testing::A465TeachPosture());
  const std::vector<RulerPlacement> fixture = testing::A465Placements(3, /*pivot_turns=*/true);
  ASSERT_EQ(plan.placements.size(), fixture.size());
  for (size_t i = 0; i < fixture.size(); ++i) {
    const RulerPlacement& p = plan.placements[i];
    const RulerPlacement& f = fixture[i];
    EXPECT_EQ(p.name, f.name);
    // The plan gives the holes to 0.01 mm.
    EXPECT_NEAR(p.nominal_pose.x, f.nominal_pose.x, 1e-5) << p.name;
    EXPECT_NEAR(p.nominal_pose.y, f.nominal_pose.y, 1e-5) << p.name;
    EXPECT_EQ(p.nominal_pose.z, f.nominal_pose.z) << p.name;
    EXPECT_NEAR(p.nominal_pose.yaw, f.nominal_pose.yaw, 1e-15) << p.name;
    EXPECT_EQ(p.steps, f.steps);
    EXPECT_EQ(p.pitch_m, f.pitch_m);
    EXPECT_EQ(p.step_m, f.step_m);
    EXPECT_EQ(p.standoff_m, f.standoff_m);
    EXPECT_NEAR(p.camera_roll_rad, f.camera_roll_rad, 1e-15);
    EXPECT_EQ(p.pivot_step, f.pivot_step);
    EXPECT_EQ(p.pivot_turns_rad, f.pivot_turns_rad);
  }
}

TEST(CampaignPlan, PaperPlanUsesTable3) {
  const CampaignPlan plan = LoadCampaignPlan(kCampaigns + "kr15_paper.yaml");
  EXPECT_EQ(plan.nominal.name, "kuka_kr15_2");
  ASSERT_EQ(plan.deviations.size(), 24u);
  // The table's names (theta1, alpha6) become the model's (theta[1], alpha[6]); micro-units become SI.
  EXPECT_EQ(plan.deviations.front().parameter, "theta[1]");
  EXPECT_DOUBLE_EQ(plan.deviations.front().value, 16e-6);
  EXPECT_EQ(plan.deviations.back().parameter, "alpha[6]");
  EXPECT_DOUBLE_EQ(plan.deviations.back().value, 14e-6);
  const std::vector<double> difference = GeometryDifference(plan.actual, plan.nominal);
  EXPECT_DOUBLE_EQ(difference[static_cast<size_t>(FindGeometryIndex(plan.nominal, "d[2]"))], -14e-6);
  ASSERT_EQ(plan.placements.size(), 3u);
  for (const RulerPlacement& p : plan.placements) {
    EXPECT_EQ(p.steps, 80);
    EXPECT_EQ(p.step_m[0], 0.010);
  }
}

// A small valid plan, with `extra` appended inside the first placement's map.
std::string Plan(const std::string& extra = "") {
  return "schema: rmc-plan/1\n"
         "robot: " + kRobots + "crs_a465.yaml\n"
         "deviations: {random: {length_mm: 0.1, angle_deg: 0.005, seed: 1}}\n"
         "noise: {offset_xy_m: 1e-5}\n"
         "placements:\n"
         "  - name: a\n"
         "    x_m: 0.4\n"
         "    y_m: 0.1\n"
         "    z_m: 0.1\n"
         "    yaw_deg: 90\n"
         "    pitch_mm: 10\n"
         "    steps: 5\n"
         "    standoff_mm: 50\n" + extra;
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseCampaignPlan(text, "plan.yaml", "");
  } catch (const CampaignPlanError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CampaignPlan, DefaultsAndUnits) {
  const CampaignPlan plan = ParseCampaignPlan(Plan(), "plan.yaml", "");
  ASSERT_EQ(plan.placements.size(), 1u);
  const RulerPlacement& p = plan.placements[0];
  EXPECT_EQ(p.pitch_m, 0.010);
  EXPECT_EQ(p.standoff_m, 0.050);
  EXPECT_EQ(p.nominal_pose.yaw, 3.14159265358979323846 / 2);
  EXPECT_EQ(p.step_m, (std::array<double, 3>{0.010, 0.0, 0.0}));  // one pitch along the ruler
  EXPECT_TRUE(p.pivot_turns_rad.empty());
  EXPECT_EQ(plan.simulation.seed, 1u);
  EXPECT_EQ(plan.simulation.noise.offset_z_m, 0.0);
  EXPECT_FALSE(plan.nominal.tool_is_parameter);  // the robot file's own tool
  EXPECT_EQ(plan.deviations.size(), 24u);
}

TEST(CampaignPlan, ErrorsNameFileLineAndKey) {
  EXPECT_EQ(ErrorOf(Plan("    steps_m: 3\n")),
            "plan.yaml:14: placements[1].steps_m: unknown key; expected one of name, x_m, x_mm, y_m, y_mm, z_m, "
            "z_mm, roll_deg, roll_rad, pitch_deg, pitch_rad, yaw_deg, yaw_rad, pitch_m, pitch_mm, steps, step_m, "
            "step_mm, standoff_m, standoff_mm, camera_roll_deg, camera_roll_rad, camera_tilt_x_deg, "
            "camera_tilt_x_rad, camera_tilt_y_deg, camera_tilt_y_rad, pivot_step, pivot_turns_deg, pivot_turns_rad");
  EXPECT_EQ(ErrorOf(Plan("    camera_roll_deg: .inf\n")),
            "plan.yaml:14: placements[1].camera_roll_deg: must be a finite number, got '.inf'");
  EXPECT_EQ(ErrorOf(Plan("    step_mm: [10, 0]\n")),
            "plan.yaml:14: placements[1].step_mm: must be a list of 3 numbers, got a list of 2");
  EXPECT_EQ(ErrorOf(Plan("    pivot_turns_deg: [[1, 2, x]]\n")),
            "plan.yaml:14: placements[1].pivot_turns_deg[1][3]: must be a number, got 'x'");
  EXPECT_EQ(ErrorOf(Plan("    name: b\n")), "plan.yaml:14: placements[1].name: appears twice");
  EXPECT_THAT(ErrorOf("schema: rmc-plan/2\n"), HasSubstr("plan.yaml:1: schema: is 'rmc-plan/2'"));
  EXPECT_THAT(ErrorOf(",\n"), HasSubstr("plan.yaml:1: (syntax)"));  // returns: no YAML::LoadAll hang
  EXPECT_THAT(ErrorOf(Plan() + "---\nschema: rmc-plan/1\n"), HasSubstr("more than one YAML document"));
  EXPECT_THAT(ErrorOf(Plan("    steps: 5\n")), HasSubstr("placements[1].steps: appears twice"));
  const std::string no_noise = "schema: rmc-plan/1\nrobot: " + kRobots + "crs_a465.yaml\n" +
                               "deviations: {random: {length_m: 0, angle_rad: 0, seed: 1}}\nplacements: []\n";
  EXPECT_EQ(ErrorOf(no_noise), "plan.yaml:1: noise: missing; give offset_xy_m, offset_z_m, joint_repeatability_rad "
                               "(standard deviations)");
  EXPECT_THAT(ErrorOf("schema: rmc-plan/1\nrobot: " + kRobots + "nope.yaml\n"),
              HasSubstr("plan.yaml:2: robot: the robot file cannot be used"));
}

}  // namespace
}  // namespace rmc

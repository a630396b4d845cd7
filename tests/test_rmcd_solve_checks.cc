// rmcd's solve checks its answer as rmc-solve does (docs/calibration.md, "How rmc checks its answer"): solve.json
// carries the predicted accuracy, the variance-factor test, the outliers and the warnings, and a result its own
// prediction says is not better than nominal is not published as a calibration (no robot file, success false).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "rmc/core/campaign_plan.h"
#include "rmc/core/campaign_simulation.h"
#include "rmc/rmcd/campaign_solve.h"
#include "test_files.h"

namespace rmc::lab {
namespace {

class RmcdSolveChecks : public rmc::testing::FolderTest {
 protected:
  RmcdSolveChecks() : FolderTest("rmc_test_rmcd_solve_checks_") {}

  // The quick lab plan simulated with `seed`; its noise model as the campaign states it.
  static Campaign QuickCampaign(RmcdConfig* config, uint64_t seed) {
    CampaignPlan plan = LoadCampaignPlan(std::string(RMC_SOURCE_DIR) + "/config/campaigns/a465_lab_quick.yaml");
    plan.simulation.seed = seed;
    config->nominal = plan.nominal;
    return SimulateRulerCampaign(plan.nominal, plan.actual, plan.placements, plan.simulation).campaign;
  }

  nlohmann::json SolveJsonFile() const {
    std::ifstream in(Path(kSolveReportFileName));
    return nlohmann::json::parse(in);
  }
};

TEST_F(RmcdSolveChecks, AGoodSolveIsPublishedWithItsPredictedAccuracy) {
  RmcdConfig config;
  const Campaign campaign = QuickCampaign(&config, 2);
  const rmc_lcm::calibration_result_t message = SolveAndWrite("good", config, campaign, folder_.string());
  EXPECT_TRUE(message.success) << message.message;
  EXPECT_FALSE(message.robot_file.empty());
  EXPECT_TRUE(std::filesystem::exists(Path(kCalibratedRobotFileName)));
  const nlohmann::json j = SolveJsonFile();
  ASSERT_TRUE(j["predicted_accuracy"].is_object());
  EXPECT_LT(j["predicted_accuracy"]["calibrated"]["rms_m"].get<double>(),
            j["predicted_accuracy"]["nominal"]["rms_m"].get<double>());
  EXPECT_TRUE(j["variance_test"]["passed"].get<bool>());
  EXPECT_TRUE(j["outliers"].empty());
  EXPECT_FALSE(j["not_better_than_nominal"].get<bool>());
}

// A noise model 30 times too optimistic (the repeatability and the image noise mis-stated in the configuration):
// the data outweigh what they are worth, the variance factor is about a hundred, and the prediction, scaled by it,
// says the calibrated robot is no better than nominal (the truth agrees: 1007 um against 570 um for rmc-solve).
TEST_F(RmcdSolveChecks, AResultNotBetterThanNominalIsNotPublished) {
  RmcdConfig config;
  Campaign campaign = QuickCampaign(&config, 1);
  campaign.noise.offset_xy_m = campaign.noise.offset_z_m = 3e-7;
  campaign.noise.joint_repeatability_rad = 7e-7;
  const rmc_lcm::calibration_result_t message = SolveAndWrite("worse", config, campaign, folder_.string());
  EXPECT_FALSE(message.success);
  EXPECT_NE(message.message.find("not published as a calibration"), std::string::npos) << message.message;
  EXPECT_NE(message.message.find("WARNING"), std::string::npos) << message.message;
  EXPECT_TRUE(message.robot_file.empty());
  EXPECT_FALSE(std::filesystem::exists(Path(kCalibratedRobotFileName)));
  const nlohmann::json j = SolveJsonFile();
  EXPECT_TRUE(j["not_better_than_nominal"].get<bool>());
  EXPECT_FALSE(j["variance_test"]["passed"].get<bool>());
  EXPECT_FALSE(j["warnings"].empty());
}

}  // namespace
}  // namespace rmc::lab

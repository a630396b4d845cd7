// What rmc-status prints of a campaign status: the progress bar, the text and the JSON.
#include "rmc/rmcd/status_view.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace rmc::lab {
namespace {

using ::testing::HasSubstr;

rmc_lcm::campaign_status_t Stepping() {
  rmc_lcm::campaign_status_t s{};
  s.schema_version = rmc_lcm::campaign_status_t::SCHEMA_VERSION;
  s.state = rmc_lcm::campaign_status_t::STATE_STEPPING;
  s.campaign = "lab-1";
  s.kind = "calibration";
  s.placement_index = 1;
  s.num_placements = 3;
  s.step_index = 3;
  s.num_steps = 70;
  s.measurements_done = 74;
  s.measurements_total = 211;
  s.last_command_id = 17;
  s.last_command_result = "ok";
  s.reason = "stepping along placement 1 ('hole-2')";
  s.errors = {"placement 0 ('hole-1'), step 12: timeout: no frame within 5 s"};
  s.num_errors = 1;
  return s;
}

TEST(RmcdStatus, ProgressBar) {
  EXPECT_EQ(ProgressBar(0, 10, 10), "[..........]   0%");
  EXPECT_EQ(ProgressBar(5, 10, 10), "[#####.....]  50%");
  EXPECT_EQ(ProgressBar(10, 10, 10), "[##########] 100%");
  EXPECT_EQ(ProgressBar(74, 211, 20), "[#######.............]  35%");  // 7.01 of 20, 35.07 %
  EXPECT_EQ(ProgressBar(3, 0, 4), "[....]   0%");                     // no total: nothing done
  EXPECT_EQ(ProgressBar(12, 10, 4), "[####] 100%");                   // clamped
}

TEST(RmcdStatus, TextHasStateProgressMeasurementAndErrors) {
  rmc_lcm::ruler_measurement_t m{};
  m.status = rmc_lcm::ruler_measurement_t::STATUS_OK;
  m.placement_index = 1;
  m.step_index = 2;
  m.graduation_index = 20;
  m.along_offset_m = 3.21e-6;
  m.across_offset_m = -12.4e-6;
  m.distance_m = 0.050012;
  m.quality = 0.97;
  const std::string text = StatusText(Stepping(), m);
  EXPECT_THAT(text, HasSubstr("STEPPING  calibration campaign 'lab-1'"));
  EXPECT_THAT(text, HasSubstr("74/211 measurements; placement 1 of 3, step 3 of 70"));
  EXPECT_THAT(text, HasSubstr("last command 17: ok"));
  EXPECT_THAT(text, HasSubstr("graduation 20: along 3.21 um, across -12.40 um, distance 50.012 mm, quality 0.97"));
  EXPECT_THAT(text, HasSubstr("error: placement 0 ('hole-1'), step 12: timeout"));
  m.status = rmc_lcm::ruler_measurement_t::STATUS_BLURRED;
  m.reason = "blurred: too soft";
  EXPECT_THAT(StatusText(Stepping(), m), HasSubstr("step 2 failed: blurred: too soft"));
  rmc_lcm::campaign_status_t idle{};
  idle.state = rmc_lcm::campaign_status_t::STATE_IDLE;
  idle.placement_index = -1;
  EXPECT_EQ(StatusText(idle, std::nullopt).rfind("IDLE\n", 0), 0u);
}

TEST(RmcdStatus, Json) {
  const nlohmann::json j = StatusJson(Stepping(), std::nullopt);
  EXPECT_EQ(j["state"], "STEPPING");
  EXPECT_EQ(j["measurements_done"], 74);
  EXPECT_EQ(j["errors"].size(), 1u);
  EXPECT_TRUE(j["last_measurement"].is_null());
  rmc_lcm::ruler_measurement_t failed{};
  failed.status = rmc_lcm::ruler_measurement_t::STATUS_NO_EDGE;
  failed.along_offset_m = 0.0;
  const nlohmann::json k = StatusJson(Stepping(), failed);
  EXPECT_EQ(k["last_measurement"]["ok"], false);
  EXPECT_TRUE(k["last_measurement"]["along_offset_m"].is_null());  // no number for a failed frame
}

}  // namespace
}  // namespace rmc::lab

// The report shows what a solve says about its own answer: a banner for every failed test above everything else,
// and the checks in report.json (docs/calibration.md, "How rmc checks its answer").
#include <gtest/gtest.h>

#include <string>

#include "rmc/report/report_data.h"

namespace rmc::report {
namespace {

ReportData WithChecks(bool failed) {
  ReportData d;
  d.title = "checks";
  d.robot = "crs_a465";
  CalibrationChecks checks;
  checks.variance_test = TestVarianceFactor(failed ? 3.0 : 1.0, 500);
  if (failed) {
    checks.not_better_than_nominal = true;
    checks.warnings = {"the calibrated robot is predicted to be no better than nominal"};
  }
  PredictedAccuracy predicted;
  predicted.valid = true;
  predicted.configurations = 1000;
  predicted.nominal = {500e-6, 700e-6};
  predicted.calibrated = {failed ? 600e-6 : 50e-6, 80e-6};
  checks.predicted = predicted;
  d.checks = checks;
  return d;
}

TEST(ReportChecks, AFailedTestIsABannerAboveEverything) {
  const std::string page = ReportHtml(WithChecks(true));
  const size_t banner = page.find("do not install this calibration");
  ASSERT_NE(banner, std::string::npos);
  EXPECT_LT(banner, page.find("The solve"));
  EXPECT_NE(page.find("predicted to be no better than nominal"), std::string::npos);
  EXPECT_NE(page.find("600.00"), std::string::npos);  // the predicted calibrated RMS, um
  const nlohmann::json j = ReportJson(WithChecks(true));
  EXPECT_TRUE(j["checks"]["not_better_than_nominal"].get<bool>());
  EXPECT_EQ(j["checks"]["warnings"].size(), 1u);
  EXPECT_DOUBLE_EQ(j["checks"]["predicted_accuracy"]["calibrated"]["rms_m"].get<double>(), 600e-6);
  EXPECT_FALSE(j["checks"]["variance_test"]["passed"].get<bool>());
}

TEST(ReportChecks, NoBannerWhenEveryTestPasses) {
  const std::string page = ReportHtml(WithChecks(false));
  EXPECT_EQ(page.find("class=\"warning\""), std::string::npos);
  EXPECT_NE(page.find("How good is this calibration"), std::string::npos);
}

}  // namespace
}  // namespace rmc::report

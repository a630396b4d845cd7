// What a solve says about its own answer, gathered once for every place that shows it (rmc-solve's text and JSON,
// the report, rmcd): the predicted accuracy, the variance-factor test, the outliers and the images nothing can
// check, the warnings, and whether the result may be handed over as a calibration (docs/calibration.md, "How rmc
// checks its answer").
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rmc/core/calibration.h"
#include "rmc/core/campaign.h"
#include "rmc/core/outlier_detection.h"
#include "rmc/core/predicted_accuracy.h"
#include "rmc/core/robot_model.h"
#include "rmc/core/statistical_tests.h"

namespace rmc::report {

struct CalibrationChecks {
  std::optional<PredictedAccuracy> predicted;
  VarianceFactorTest variance_test;
  std::vector<Outlier> outliers;
  std::vector<UncontrolledImage> uncontrolled;
  std::vector<int> lines;  // campaign-file line of each input ruler observation, 0 where unknown
  bool gave_up = false;    // too many outliers to go on removing
  // The calibrated robot is not predicted to be better than nominal: not to be installed.
  bool not_better_than_nominal = false;
  // One sentence per failed test, for JSON `warnings`, stderr and the report's banner.
  std::vector<std::string> warnings;
};

// The checks of `result` (the final solve of `detection.cleaned`, by whichever method) against the input campaign.
CalibrationChecks CheckCalibration(const RobotModel& nominal, const CheckedCalibration& detection,
                                   const CalibrationResult& result, const std::vector<int>& lines);

// The line of every ruler observation in a campaign file (0 where the file does not say: an LCM log): found by
// the (placement, step) of its row, so that the loader's order does not matter.
std::vector<int> CampaignFileRulerLines(const std::string& path, const Campaign& campaign);

// {"nominal": {"rms_m", "max_m"}, "calibrated": {...}, "alignment": "taught work frame", "configurations": N}.
nlohmann::json PredictedAccuracyJson(const PredictedAccuracy& predicted);
// [{"placement": P (1-based), "step", "line", "normalized_residual", "reason", "action", "graduation_shift"}].
nlohmann::json OutliersJson(const CalibrationChecks& checks, const Campaign& campaign);
nlohmann::json UncontrolledJson(const CalibrationChecks& checks);
nlohmann::json VarianceTestJson(const VarianceFactorTest& test);

// "placement 2 step 7 (line 93): graduation misread by +1, corrected (w = 812.4)".
std::string OutlierText(const CalibrationChecks& checks, const Outlier& outlier);

}  // namespace rmc::report

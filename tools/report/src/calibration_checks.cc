#include "rmc/report/calibration_checks.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <utility>

namespace rmc::report {

namespace {

std::string Format(const char* format, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char text[512];
  std::snprintf(text, sizeof(text), format, a, b, c, d);
  return text;
}

}  // namespace

CalibrationChecks CheckCalibration(const RobotModel& nominal, const CheckedCalibration& detection,
                                   const CalibrationResult& result, const std::vector<int>& lines) {
  CalibrationChecks checks;
  checks.outliers = detection.outliers;
  checks.uncontrolled = detection.uncontrolled;
  checks.lines = lines;
  checks.gave_up = detection.gave_up;
  checks.variance_test = TestVarianceFactor(result.variance_factor, result.degrees_of_freedom);
  std::vector<int> candidates;
  for (const ParameterEstimate& p : result.parameters) candidates.push_back(p.index);
  const Eigen::Index n = static_cast<Eigen::Index>(candidates.size());
  if (result.error_covariance.rows() == n && result.error_covariance.cols() == n && n > 0) {
    checks.predicted = PredictAccuracy(nominal, candidates, result.error_covariance,
                                       WorkFrameConfigurations(detection.cleaned));
  }
  const VarianceFactorTest& t = checks.variance_test;
  if (!t.passed) {
    checks.warnings.push_back(
        Format("the variance factor %.3g is outside its 99.9 %% band %.3f-%.3f (%.0f degrees of freedom): the "
               "residuals do not fit the noise model, so the noise model (image noise, repeatability) or the "
               "kinematic model is wrong, and every sigma and the predicted accuracy are in doubt",
               t.variance_factor, t.lower, t.upper, t.dof));
  }
  if (!checks.outliers.empty()) {
    int corrected = 0;
    for (const Outlier& o : checks.outliers) corrected += o.corrected ? 1 : 0;
    checks.warnings.push_back(Format("%.0f image(s) failed the outlier test (%.0f misread graduation(s) corrected, "
                                     "%.0f excluded): see outliers",
                                     static_cast<double>(checks.outliers.size()), corrected,
                                     static_cast<double>(checks.outliers.size()) - corrected));
  }
  if (checks.gave_up) {
    checks.warnings.push_back("more than a tenth of the images fail the outlier test: the campaign or the model is "
                              "wrong; the outlier search stopped");
  }
  if (!checks.predicted || !checks.predicted->valid) {
    checks.not_better_than_nominal = true;
    checks.warnings.push_back("no accuracy could be predicted for the calibrated robot");
  } else if (!checks.predicted->Improves()) {
    checks.not_better_than_nominal = true;
    checks.warnings.push_back(Format("the calibrated robot is predicted to be no better than nominal: %.1f um RMS "
                                     "against %.1f um (taught work frame)",
                                     checks.predicted->calibrated.rms_m * 1e6, checks.predicted->nominal.rms_m * 1e6));
  }
  return checks;
}

std::vector<int> CampaignFileRulerLines(const std::string& path, const Campaign& campaign) {
  std::vector<int> lines(campaign.ruler.size(), 0);
  std::ifstream file(path);
  if (!file) return lines;
  std::map<std::pair<int, int>, int> by_row;  // (placement 1-based, step) -> line
  std::string text;
  for (int number = 1; std::getline(file, text); ++number) {
    if (text.rfind("ruler,", 0) != 0) continue;
    std::stringstream cells(text.substr(6));
    std::string placement, step;
    if (!std::getline(cells, placement, ',') || !std::getline(cells, step, ',')) continue;
    try {
      size_t used_p = 0, used_s = 0;
      const int p = std::stoi(placement, &used_p);
      const int s = std::stoi(step, &used_s);
      if (used_p == placement.size() && used_s == step.size()) by_row[{p, s}] = number;
    } catch (const std::exception&) {
      continue;  // the header
    }
  }
  for (size_t i = 0; i < campaign.ruler.size(); ++i) {
    const auto found = by_row.find({campaign.ruler[i].placement + 1, campaign.ruler[i].step});
    if (found != by_row.end()) lines[i] = found->second;
  }
  return lines;
}

nlohmann::json PredictedAccuracyJson(const PredictedAccuracy& predicted) {
  return {{"nominal", {{"rms_m", predicted.nominal.rms_m}, {"max_m", predicted.nominal.max_m}}},
          {"calibrated", {{"rms_m", predicted.calibrated.rms_m}, {"max_m", predicted.calibrated.max_m}}},
          {"alignment", GaugeAlignmentName(predicted.alignment)},
          {"configurations", predicted.configurations}};
}

namespace {

int LineOf(const CalibrationChecks& checks, int observation) {
  return observation >= 0 && observation < static_cast<int>(checks.lines.size())
             ? checks.lines[static_cast<size_t>(observation)]
             : 0;
}

nlohmann::json LineJson(int line) { return line > 0 ? nlohmann::json(line) : nlohmann::json(nullptr); }

}  // namespace

nlohmann::json OutliersJson(const CalibrationChecks& checks, const Campaign&) {
  nlohmann::json out = nlohmann::json::array();
  for (const Outlier& o : checks.outliers) {
    out.push_back({{"placement", o.placement + 1},
                   {"step", o.step},
                   {"line", LineJson(LineOf(checks, o.observation))},
                   {"normalized_residual", o.normalized_residual},
                   {"reason", OutlierReasonName(o.reason)},
                   {"action", o.corrected ? "corrected" : "excluded"},
                   {"graduation_shift", o.graduation_shift}});
  }
  return out;
}

nlohmann::json UncontrolledJson(const CalibrationChecks& checks) {
  nlohmann::json out = nlohmann::json::array();
  for (const UncontrolledImage& u : checks.uncontrolled) {
    out.push_back({{"placement", u.placement + 1},
                   {"step", u.step},
                   {"line", LineJson(LineOf(checks, u.observation))},
                   {"redundancy", u.redundancy},
                   {"misread_detectable_m", std::isfinite(u.misread_detectable_m)
                                                ? nlohmann::json(u.misread_detectable_m)
                                                : nlohmann::json(nullptr)},
                   {"misread_undetectable", u.misread_undetectable}});
  }
  return out;
}

nlohmann::json VarianceTestJson(const VarianceFactorTest& test) {
  return {{"variance_factor", test.variance_factor}, {"degrees_of_freedom", test.dof}, {"alpha", test.alpha},
          {"lower", test.lower},                     {"upper", test.upper},             {"passed", test.passed}};
}

std::string OutlierText(const CalibrationChecks& checks, const Outlier& o) {
  std::string text = "placement " + std::to_string(o.placement + 1) + " step " + std::to_string(o.step);
  const int line = LineOf(checks, o.observation);
  if (line > 0) text += " (line " + std::to_string(line) + ")";
  if (o.reason == OutlierReason::kGraduationMisread) {
    text += ": graduation misread by " + std::string(o.graduation_shift > 0 ? "+" : "") +
            std::to_string(o.graduation_shift) + (o.corrected ? ", corrected" : ", ambiguous: excluded");
  } else {
    text += ": residual, excluded";
  }
  return text + Format(" (w = %.1f)", o.normalized_residual);
}

}  // namespace rmc::report

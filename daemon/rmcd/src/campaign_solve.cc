#include "rmc/rmcd/campaign_solve.h"

#include <chrono>
#include <exception>
#include <filesystem>
#include <string>

#include "rmc/core/campaign_file.h"
#include "rmc/core/ceres_calibration.h"
#include "rmc/core/outlier_detection.h"
#include "rmc/core/parameters.h"
#include "rmc/core/robot_file.h"
#include "rmc/report/calibration_checks.h"
#include "rmc/report/calibration_report.h"
#include "text_files.h"

namespace rmc::lab {
namespace {

int64_t NowUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string In(const std::string& directory, const char* name) {
  return (std::filesystem::path(directory) / name).string();
}

}  // namespace

nlohmann::json SolveJson(const std::string& campaign_name, const RobotModel& nominal, const Campaign& campaign,
                         const CalibrationResult& result) {
  nlohmann::json j;
  j["robot"] = nominal.name;
  j["campaign"] = campaign_name;
  j["method"] = "ceres";
  j["success"] = result.success;
  j["message"] = result.message;
  j["placements"] = campaign.placements.size();
  j["ruler_observations"] = campaign.ruler.size();
  j["iterations"] = result.iterations;
  j["initial_cost"] = result.initial_cost;
  j["final_cost"] = result.final_cost;
  j["num_residuals"] = result.num_residuals;
  j["num_estimated"] = result.num_estimated;
  j["variance_factor"] = result.variance_factor;
  j["parameters"] = nlohmann::json::array();
  int identifiable = 0;
  for (const ParameterEstimate& p : result.parameters) {
    identifiable += p.identifiable ? 1 : 0;
    j["parameters"].push_back({{"name", p.name},
                               {"unit", UnitSymbol(p.unit)},
                               {"nominal", p.nominal},
                               {"estimate", p.estimate},
                               {"deviation", p.deviation},
                               {"sigma", p.sigma},
                               {"identifiable", p.identifiable}});
  }
  j["identifiable_count"] = identifiable;
  j["poorly_determined"] = result.poorly_determined;
  j["fixed_nuisance"] = result.fixed_nuisance;
  j["ruler_poses"] = nlohmann::json::array();
  for (size_t p = 0; p < result.ruler_poses.size(); ++p) {
    const RigidTransformParameters& t = result.ruler_poses[p];
    j["ruler_poses"].push_back({{"placement", p + 1},
                                {"name", p < campaign.placements.size() ? campaign.placements[p].name : ""},
                                {"x_m", t.x},
                                {"y_m", t.y},
                                {"z_m", t.z},
                                {"roll_rad", t.roll},
                                {"pitch_rad", t.pitch},
                                {"yaw_rad", t.yaw}});
  }
  return j;
}

rmc_lcm::calibration_result_t ResultMessage(const std::string& campaign_name, const RobotModel& nominal,
                                            const Campaign& campaign, const CalibrationResult& result,
                                            int64_t now) {
  rmc_lcm::calibration_result_t m;
  m.schema_version = rmc_lcm::calibration_result_t::SCHEMA_VERSION;
  m.utime = now;
  m.campaign = campaign_name;
  m.robot = nominal.name;
  m.success = result.success;
  m.message = result.message;
  for (const ParameterEstimate& p : result.parameters) {
    m.names.push_back(p.name);
    m.units.push_back(UnitSymbol(p.unit));
    m.nominal.push_back(p.nominal);
    m.estimate.push_back(p.estimate);
    m.deviation.push_back(p.deviation);
    m.sigma.push_back(p.identifiable ? p.sigma : 0.0);
    m.identifiable.push_back(p.identifiable);
    m.reasons.push_back(p.identifiable ? "" : "not identifiable from these data (solve.json: observability)");
  }
  m.num_parameters = static_cast<int32_t>(m.names.size());
  m.iterations = result.iterations;
  m.initial_cost = result.initial_cost;
  m.final_cost = result.final_cost;
  m.variance_factor = result.variance_factor;
  m.num_measurements = static_cast<int32_t>(campaign.ruler.size());
  // No absolute reference in the lab: validation figures need a truth (rmc-solve --truth) and are 0 here.
  m.num_validation_poses = 0;
  m.rms_before_m = m.max_before_m = m.rms_after_m = m.max_after_m = 0.0;
  m.repeatability_m = nominal.repeatability_m;
  return m;
}

void AddChecksJson(const report::CalibrationChecks& checks, const Campaign& campaign, nlohmann::json* j) {
  (*j)["predicted_accuracy"] =
      checks.predicted ? report::PredictedAccuracyJson(*checks.predicted) : nlohmann::json(nullptr);
  (*j)["variance_test"] = report::VarianceTestJson(checks.variance_test);
  (*j)["outliers"] = report::OutliersJson(checks, campaign);
  (*j)["uncontrolled_images"] = report::UncontrolledJson(checks);
  (*j)["warnings"] = checks.warnings;
  (*j)["not_better_than_nominal"] = checks.not_better_than_nominal;
}

rmc_lcm::calibration_result_t SolveAndWrite(const std::string& campaign_name, const RmcdConfig& config,
                                            const Campaign& campaign, const std::string& directory) {
  CheckedCalibration detection;
  CalibrationResult& result = detection.result;
  report::CalibrationChecks checks;
  try {
    const std::string campaign_file = In(directory, kCampaignFileName);
    SaveCampaignFile(campaign, campaign_file);
    // As rmc-solve: robust first, bad images found and named (lines of campaign.csv), then the checks.
    detection = CalibrateWithOutlierDetection(config.nominal, campaign);
    if (result.success) {
      checks = report::CheckCalibration(config.nominal, detection, result,
                                        report::CampaignFileRulerLines(campaign_file, campaign));
    }
  } catch (const std::exception& e) {
    result.success = false;
    result.message = e.what();
  }
  const Campaign& solved = detection.cleaned.placements.empty() ? campaign : detection.cleaned;
  rmc_lcm::calibration_result_t message = ResultMessage(campaign_name, config.nominal, solved, result, NowUtime());
  // A result its own checks do not trust is not a calibration: no robot file, and the campaign ends FAILED with
  // the reason; every other failed test is said in the message.
  const bool publish = result.success && !checks.not_better_than_nominal;
  if (result.success) {
    std::string warnings;
    for (const std::string& warning : checks.warnings) warnings += "; WARNING: " + warning;
    message.message = (publish ? result.message : "not published as a calibration: " + result.message) + warnings;
    message.success = publish;
  }
  try {
    if (publish) {
      RobotModel calibrated = result.calibrated;
      calibrated.sources["calibration"] = "rmcd campaign " + campaign_name + " (" +
                                          std::to_string(campaign.ruler.size()) + " images), ceres";
      SaveRobotFile(calibrated, In(directory, kCalibratedRobotFileName));
      message.robot_file = In(directory, kCalibratedRobotFileName);
    }
    nlohmann::json solve_json = SolveJson(campaign_name, config.nominal, solved, result);
    if (result.success) AddChecksJson(checks, campaign, &solve_json);
    text_files::SaveTextAtomically("solve report", solve_json.dump(2) + "\n", In(directory, kSolveReportFileName));
    message.report_file = In(directory, kSolveReportFileName);
    if (result.success) {
      // The calibration report a person looks at (docs/report.md): the same as rmc-solve --report of this campaign.
      report::ReportInputs inputs;
      inputs.title = "Calibration of " + config.nominal.name + ", rmcd campaign " + campaign_name;
      inputs.campaign = solved;
      inputs.nominal = config.nominal;
      inputs.result = result;
      inputs.checks = checks;
      report::WriteCalibrationReport(inputs, In(directory, kReportDirectoryName));
      message.report_file = (std::filesystem::path(In(directory, kReportDirectoryName)) / "index.html").string();
    }
  } catch (const std::exception& e) {
    message.success = false;
    message.message = std::string("solved, but a result file cannot be written: ") + e.what();
  }
  return message;
}

void WriteRepeatabilityFile(const std::string& campaign_name, const RepeatabilityResult& result,
                            const std::string& path) {
  nlohmann::json j;
  j["campaign"] = campaign_name;
  j["standard"] = "ISO 9283 position repeatability RP = l_mean + 3 S_l, as the camera sees it";
  j["approaches"] = result.positions_m.size();
  j["rp_m"] = result.rp_m;
  j["mean_distance_m"] = result.mean_distance_m;
  j["sigma_distance_m"] = result.sigma_distance_m;
  j["mean_position_m"] = result.mean_m;
  j["positions_m"] = result.positions_m;
  text_files::SaveTextAtomically("repeatability report", j.dump(2) + "\n", path);
}

}  // namespace rmc::lab

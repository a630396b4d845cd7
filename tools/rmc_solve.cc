// rmc-solve: identifies a robot's geometry from a campaign file (docs/formats.md) and reports the paper-style table
// of deviations, what the data can and cannot identify, and, given the truth of a simulated campaign, how close the
// result is and how accurate the calibrated robot is.
// Exit codes: 0 done, 1 failure (the solve did not succeed, the checks say the calibrated robot is not better than
// nominal, a file that cannot be written), 2 bad input.
// Output: docs/cli.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "finite_output.h"
#include "library_logs.h"
#include "rmc/core/calibration.h"
#include "rmc/core/campaign_file.h"
#include "rmc/core/campaign_simulation.h"
#include "rmc/core/ceres_calibration.h"
#include "rmc/core/deviations.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/observability.h"
#include "rmc/core/outlier_detection.h"
#include "rmc/core/predicted_accuracy.h"
#include "rmc/core/parameters.h"
#include "rmc/core/rigid_transform.h"
#include "rmc/core/robot_file.h"
#include "rmc/core/ruler_model.h"
#include "rmc/core/validation.h"
#include "rmc/rmcd/campaign_log.h"
#include "rmc/rmcd/rmcd_config.h"
#include "rmc/report/calibration_checks.h"
#include "rmc/report/calibration_report.h"
#include "rmc/report/report_data.h"
#include "rmc/report/validation_json.h"
#ifdef RMC_HAVE_SVD_CALIBRATION
#include "rmc/core/svd_calibration.h"
#endif

namespace rmc {
namespace {

constexpr double kPi = 3.14159265358979323846;
using cli::BadInput;

struct Options {
  std::string campaign_path;
  std::string robot_path;  // with --lcm-log optional: the rmcd configuration's nominal robot
  bool lcm_log = false;    // campaign_path is rmcd's LCM log (docs/rmcd.md), read with rmcd_config_path
  std::string rmcd_config_path;
  std::string truth_path;  // optional
  std::string method = "ceres";
  std::string out_robot_path;  // optional
  std::string report_dir;      // optional: the HTML report (docs/report.md)
  int validate = 1000;
  bool json = false;
  bool progress = false;
  bool accept_worse = false;  // write --out-robot and exit 0 even when the checks say the result is not better
};

bool SvdAvailable() {
#ifdef RMC_HAVE_SVD_CALIBRATION
  return true;
#else
  return false;
#endif
}

// What rmc-solve read, checked against each other.
struct Inputs {
  Campaign campaign;
  RobotModel nominal;
  std::optional<CampaignTruth> truth;
  std::optional<RobotModel> actual;  // nominal + the truth's deviations
};

// One row of the parameter table, with the truth when there is one.
struct Row {
  const ParameterEstimate* estimate;
  bool has_truth = false;
  double true_deviation = 0.0;  // actual - nominal
  // What the data can identify of the truth: the deviation the same solve finds from noise-free measurements at the
  // campaign's joint angles (the true robot, the true ruler poses). It differs from the true deviation where a
  // parameter absorbs others the data cannot tell from it (d[2] takes d[2] + d[3] when d[3] is held at nominal);
  // 0 for a parameter held at nominal.
  bool has_noise_free = false;
  double noise_free_deviation = 0.0;
  double error = 0.0;  // deviation - noise_free_deviation: the effect of the measurement noise, to compare with sigma
};

// Everything printed besides the solver's result.
struct Report {
  std::vector<Row> rows;
  std::string noise_free_problem;  // why there is no noise-free comparison, when there is a truth but none
  std::optional<ValidationReport> validation;
  std::optional<CompensationReport> compensation;
  std::optional<report::ReportData> data;  // with --report or --json: the figures' data (docs/report.md)
  report::CalibrationChecks checks;        // what the solve says about its own answer
};

void CheckMethod(const Options& options) {
  if (options.method == "ceres") return;
  if (options.method == "svd") {
    if (SvdAvailable()) return;
    throw BadInput("--method svd: the truncated-SVD solver is not part of this build (no "
                   "core/src/svd_calibration.cc when it was configured); use --method ceres");
  }
  throw BadInput("--method: '" + options.method + "' is not a method; use ceres" +
                 (SvdAvailable() ? " or svd" : ""));
}

// A calibrated robot file that cannot be written is better found before a long solve than after it.
void CheckOutputFolder(const std::string& path) {
  if (path.empty()) return;
  std::filesystem::path folder = std::filesystem::path(path).parent_path();
  if (folder.empty()) folder = ".";
  std::error_code error;
  if (!std::filesystem::is_directory(folder, error)) {
    throw BadInput("--out-robot " + path + ": the folder '" + folder.string() + "' does not exist");
  }
  if (std::filesystem::is_directory(path, error)) throw BadInput("--out-robot " + path + ": is a folder");
}

// The campaign of an rmcd log, exactly as the daemon solved it (rmc::lab::CampaignFromLog), and the nominal robot
// of rmcd's configuration.
void LoadFromLog(const Options& options, Inputs* in) {
  lab::RmcdConfig config;
  try {
    config = lab::LoadRmcdConfig(options.rmcd_config_path);
  } catch (const lab::RmcdConfigError& e) {
    throw BadInput(std::string("--rmcd-config: ") + e.what());
  }
  try {
    in->campaign = lab::CampaignFromLog(options.campaign_path, config);
  } catch (const lab::CampaignLogError& e) {
    throw BadInput(e.what());
  }
  in->nominal = config.nominal;
}

Inputs LoadInputs(const Options& options) {
  Inputs in;
  if (options.lcm_log) LoadFromLog(options, &in);
  if (!options.robot_path.empty()) {
    try {
      in.nominal = LoadRobotFile(options.robot_path);
    } catch (const RobotFileError& e) {
      throw BadInput(e.what());
    }
  } else if (!options.lcm_log) {
    throw BadInput("--robot is required (it may be left out only with --lcm-log)");
  }
  if (!options.lcm_log) {
    // Read against the robot, so that a joint angle beyond its limits is refused at its line.
    try {
      in.campaign = LoadCampaignFile(options.campaign_path, in.nominal);
    } catch (const CampaignFileError& e) {
      throw BadInput(e.what());
    }
  }
  if (in.campaign.robot_name != in.nominal.name) {
    throw BadInput(options.campaign_path + ": the campaign is of robot '" + in.campaign.robot_name +
                   "', but the robot file " + options.robot_path + " is robot '" + in.nominal.name + "'");
  }
  if (options.truth_path.empty()) return in;
  try {
    in.truth = LoadTruthFile(options.truth_path);
  } catch (const CampaignFileError& e) {
    throw BadInput(e.what());
  }
  if (in.truth->robot_name != in.nominal.name) {
    throw BadInput(options.truth_path + ": the truth is of robot '" + in.truth->robot_name + "', but the robot file " +
                   options.robot_path + " is robot '" + in.nominal.name + "'");
  }
  if (in.truth->ruler_poses.size() != in.campaign.placements.size()) {
    throw BadInput(options.truth_path + ": " + std::to_string(in.truth->ruler_poses.size()) +
                   " ruler poses, but the campaign " + options.campaign_path + " has " +
                   std::to_string(in.campaign.placements.size()) + " placements: the truth of another campaign?");
  }
  try {
    in.actual = ApplyDeviations(in.nominal, in.truth->deviations);
  } catch (const std::invalid_argument& e) {
    throw BadInput(options.truth_path + ": " + e.what());
  }
  return in;
}

// The solve with its outlier search: the bad images are found by the Ceres path's data snooping (robust first,
// then the normalised residuals of every image), whichever method then solves the cleaned campaign: the SVD path's
// rows mix the images of a placement and cannot be tested image by image.
struct Solved {
  CheckedCalibration detection;
  CalibrationResult result;
};

Solved Solve(const Options& options, const Inputs& in) {
  CalibrationOptions calibration;
  if (options.progress) {
    calibration.progress = [](int iteration, double cost) {
      std::fprintf(stderr, "rmc-solve: iteration %3d  cost %.6e\n", iteration, cost);
    };
  }
  Solved solved;
  solved.detection = CalibrateWithOutlierDetection(in.nominal, in.campaign, calibration);
  solved.result = solved.detection.result;
  if (options.method == "svd") {
#ifdef RMC_HAVE_SVD_CALIBRATION
    if (options.progress) std::fprintf(stderr, "rmc-solve: --method svd reports no progress\n");
    solved.result = CalibrateWithTruncatedSvd(in.nominal, solved.detection.cleaned);
#endif
  }
  return solved;
}

// The same solve of the noise-free campaign, with exactly the parameters the real solve identified free.
std::optional<CalibrationResult> NoiseFreeSolve(const Options& options, const Inputs& in,
                                                const CalibrationResult& result) {
  const std::optional<Campaign> campaign = NoiseFreeRemeasurement(in.campaign, *in.actual, in.truth->ruler_poses);
  if (!campaign) return std::nullopt;
  std::vector<std::string> free;
  for (const ParameterEstimate& p : result.parameters)
    if (p.identifiable) free.push_back(p.name);
  CalibrationResult noise_free;
  if (options.method == "svd") {
#ifdef RMC_HAVE_SVD_CALIBRATION
    SvdCalibrationOptions svd;
    svd.free_parameters = free;
    noise_free = CalibrateWithTruncatedSvd(in.nominal, *campaign, svd);
#endif
  } else {
    CalibrationOptions calibration;
    calibration.free_parameters = free;
    calibration.fix_unidentifiable = false;  // the subset is the real solve's; no second choice of it
    // And its prior: what a kept parameter stands for (d[2] carrying d[2] + d[3]) depends on what was held.
    calibration.geometry_prior_covariance = result.prior_covariance;
    noise_free = CalibrateWithCeres(in.nominal, *campaign, calibration);
  }
  if (!noise_free.success) return std::nullopt;
  return noise_free;
}

std::vector<Row> MakeRows(const Options& options, const Inputs& in, const CalibrationResult& result,
                          std::string* noise_free_problem) {
  std::vector<Row> rows;
  for (const ParameterEstimate& p : result.parameters) rows.push_back({&p});
  if (!in.actual) return rows;
  const std::vector<double> actual = PackGeometry(*in.actual);
  const std::vector<double> nominal = PackGeometry(in.nominal);
  for (Row& row : rows) {
    row.has_truth = true;
    const size_t index = static_cast<size_t>(row.estimate->index);
    row.true_deviation = actual[index] - nominal[index];
  }
  const std::optional<CalibrationResult> noise_free = NoiseFreeSolve(options, in, result);
  if (!noise_free) {
    *noise_free_problem = "the noise-free solve of the truth did not succeed (is the truth file this campaign's?)";
    return rows;
  }
  for (Row& row : rows) {
    const int k = FindEstimate(*noise_free, row.estimate->name);
    row.has_noise_free = k >= 0;
    row.noise_free_deviation = k >= 0 ? noise_free->parameters[static_cast<size_t>(k)].deviation : 0.0;
    row.error = row.estimate->deviation - row.noise_free_deviation;
  }
  return rows;
}

std::string ColumnName(const CalibrationResult& result, int column) {
  if (column >= 0 && column < static_cast<int>(result.parameters.size())) return result.parameters[column].name;
  return "column " + std::to_string(column);
}

// "yes", "no", or "poor": identifiable in principle, but too poorly determined by the data to be estimated.
const char* Identifiability(const CalibrationResult& result, const Row& row) {
  if (row.estimate->identifiable) return "yes";
  const int column = static_cast<int>(row.estimate - result.parameters.data());
  const std::vector<int>& structural = result.observability.identifiable_columns;
  return std::find(structural.begin(), structural.end(), column) != structural.end() ? "poor" : "no";
}

// ---------------------------------------------------------------------------------------------------------------
// JSON (SI units).

nlohmann::json Finite(double value) { return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr); }

nlohmann::json ObservabilityJson(const CalibrationResult& result) {
  const ObservabilityReport& o = result.observability;
  nlohmann::json j;
  j["rows"] = o.rows;
  j["columns"] = o.columns;
  j["rank"] = o.rank;
  j["pivot_rank"] = o.pivot_rank;
  j["condition_number"] = Finite(o.condition_number);
  j["o1"] = o.o1;
  j["o2"] = o.o2;
  j["o3"] = o.o3;
  j["o4"] = o.o4;
  j["o5"] = o.o5;
  j["cutoff"] = o.cutoff;
  const Eigen::VectorXd& s = o.singular_values;
  j["singular_values"] = std::vector<double>(s.data(), s.data() + s.size());
  j["unidentifiable"] = nlohmann::json::array();
  for (const NullDirection& d : o.unidentifiable) {
    nlohmann::json direction;
    direction["name"] = d.name;
    direction["scaled_singular_value"] = d.scaled_singular_value;
    direction["components"] = nlohmann::json::array();
    for (const auto& [column, coefficient] : d.components) {
      direction["components"].push_back({{"parameter", ColumnName(result, column)}, {"coefficient", coefficient}});
    }
    j["unidentifiable"].push_back(direction);
  }
  j["regroupings"] = nlohmann::json::array();
  for (const Regrouping& r : o.regroupings) {
    nlohmann::json absorbed = nlohmann::json::array();
    for (const auto& [column, coefficient] : r.absorbed_into) {
      absorbed.push_back({{"parameter", ColumnName(result, column)}, {"coefficient", coefficient}});
    }
    j["regroupings"].push_back({{"parameter", ColumnName(result, r.column)}, {"absorbed_into", absorbed}});
  }
  return j;
}

// What the report adds to the JSON output: the data of its figures that the rest of the document does not have.
void AddReportJson(const report::ReportData& data, nlohmann::json* j) {
  const nlohmann::json r = report::ReportJson(data);
  nlohmann::json& parameters = (*j)["parameters"];
  for (size_t k = 0; k < parameters.size() && k < r["parameters"].size(); ++k) {
    parameters[k]["interval_95"] = r["parameters"][k]["interval_95"];
    parameters[k]["reason"] = r["parameters"][k]["reason"];
  }
  (*j)["placement_geometry"] = r["placements"];
  (*j)["residuals"] = r["residuals"];
  if (r["validation"].is_object() && j->contains("validation") && (*j)["validation"].is_object()) {
    for (const char* key : {"per_pose_alignment", "per_pose_nominal_error_m", "per_pose_calibrated_error_m"}) {
      (*j)["validation"][key] = r["validation"][key];
    }
  }
}

// The calibrated robot is written only when its own checks say it is better than nominal, or the user insists.
bool WritesRobot(const Options& options, const Report& report) {
  return !options.out_robot_path.empty() && (!report.checks.not_better_than_nominal || options.accept_worse);
}

nlohmann::json ResultJson(const Options& options, const Inputs& in, const CalibrationResult& result,
                          const Report& report) {
  const std::vector<Row>& rows = report.rows;
  const std::optional<ValidationReport>& validation = report.validation;
  nlohmann::json j;
  j["robot"] = in.nominal.name;
  j["campaign"] = options.campaign_path;
  j["robot_file"] = options.robot_path;
  j["truth_file"] = options.truth_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(options.truth_path);
  j["method"] = options.method;
  j["success"] = result.success;
  j["message"] = result.message;
  j["placements"] = in.campaign.placements.size();
  j["ruler_observations"] = in.campaign.ruler.size();
  j["absolute_observations"] = in.campaign.absolute.size();
  j["iterations"] = result.iterations;
  j["initial_cost"] = result.initial_cost;
  j["final_cost"] = result.final_cost;
  j["num_residuals"] = result.num_residuals;
  j["num_estimated"] = result.num_estimated;
  j["variance_factor"] = result.variance_factor;
  int identifiable = 0;
  j["parameters"] = nlohmann::json::array();
  for (const Row& row : rows) {
    const ParameterEstimate& p = *row.estimate;
    identifiable += p.identifiable ? 1 : 0;
    nlohmann::json jp = {{"name", p.name},           {"unit", UnitSymbol(p.unit)}, {"nominal", p.nominal},
                         {"estimate", p.estimate},   {"deviation", p.deviation},   {"sigma", p.sigma},
                         {"identifiable", p.identifiable},
                         {"poorly_determined", std::string(Identifiability(result, row)) == "poor"}};
    if (row.has_truth) {
      jp["true_deviation"] = row.true_deviation;
      jp["noise_free_deviation"] =
          row.has_noise_free ? nlohmann::json(row.noise_free_deviation) : nlohmann::json(nullptr);
      jp["error"] = row.has_noise_free ? nlohmann::json(row.error) : nlohmann::json(nullptr);
    }
    j["parameters"].push_back(jp);
  }
  j["identifiable_count"] = identifiable;
  std::vector<std::string> identified;
  for (const Row& row : rows)
    if (row.estimate->identifiable) identified.push_back(row.estimate->name);
  nlohmann::json correlation;
  correlation["parameters"] = identified;
  correlation["matrix"] = nlohmann::json::array();
  for (Eigen::Index r = 0; r < result.correlation.rows(); ++r) {
    std::vector<double> line(static_cast<size_t>(result.correlation.cols()));
    for (Eigen::Index c = 0; c < result.correlation.cols(); ++c) {
      line[static_cast<size_t>(c)] = result.correlation(r, c);
    }
    correlation["matrix"].push_back(line);
  }
  j["correlation"] = correlation;
  j["observability"] = ObservabilityJson(result);
  j["poorly_determined"] = result.poorly_determined;
  j["fixed_nuisance"] = result.fixed_nuisance;
  j["noise_free_problem"] =
      report.noise_free_problem.empty() ? nlohmann::json(nullptr) : nlohmann::json(report.noise_free_problem);
  auto pose_json = [](const RigidTransformParameters& t) {
    return nlohmann::json{{"x_m", t.x},          {"y_m", t.y},           {"z_m", t.z},
                          {"roll_rad", t.roll}, {"pitch_rad", t.pitch}, {"yaw_rad", t.yaw}};
  };
  j["ruler_poses"] = nlohmann::json::array();
  for (size_t p = 0; p < result.ruler_poses.size(); ++p) {
    nlohmann::json pose = pose_json(result.ruler_poses[p]);
    pose["placement"] = p + 1;
    pose["name"] = p < in.campaign.placements.size() ? in.campaign.placements[p].name : "";
    pose["true"] = in.truth && p < in.truth->ruler_poses.size() ? pose_json(in.truth->ruler_poses[p]) : nullptr;
    j["ruler_poses"].push_back(pose);
  }
  j["validation"] = validation ? report::ValidationJson(*validation) : nlohmann::json(nullptr);
  j["compensation"] = report.compensation ? report::CompensationJson(*report.compensation) : nlohmann::json(nullptr);
  const report::CalibrationChecks& checks = report.checks;
  j["predicted_accuracy"] =
      checks.predicted ? report::PredictedAccuracyJson(*checks.predicted) : nlohmann::json(nullptr);
  j["variance_test"] = report::VarianceTestJson(checks.variance_test);
  j["outliers"] = report::OutliersJson(checks, in.campaign);
  j["uncontrolled_images"] = report::UncontrolledJson(checks);
  j["warnings"] = checks.warnings;
  j["not_better_than_nominal"] = checks.not_better_than_nominal;
  j["prior_dominated"] = result.prior_dominated;
  j["out_robot"] = options.out_robot_path.empty() || !WritesRobot(options, report)
                       ? nlohmann::json(nullptr)
                       : nlohmann::json(options.out_robot_path);
  j["report"] = options.report_dir.empty() ? nlohmann::json(nullptr) : nlohmann::json(options.report_dir);
  if (report.data) AddReportJson(*report.data, &j);
  return j;
}

// ---------------------------------------------------------------------------------------------------------------
// The human report: nominal values in mm and deg, deviations in um and urad.

bool IsLength(const ParameterEstimate& p) { return p.unit == ParameterUnit::kMetre; }
double Micro(double value) { return value * 1e6; }

std::string NominalText(const ParameterEstimate& p) {
  char buffer[64];
  if (IsLength(p)) {
    std::snprintf(buffer, sizeof buffer, "%.4f mm", p.nominal * 1e3);
  } else {
    std::snprintf(buffer, sizeof buffer, "%.4f deg", p.nominal * 180.0 / kPi);
  }
  return buffer;
}

void PrintParameters(const CalibrationResult& result, const Report& report) {
  const bool truth = !report.rows.empty() && report.rows.front().has_truth;
  std::printf("Parameters: nominal in mm or deg; deviation, sigma%s in um (lengths) or urad (angles)\n",
              truth ? ", truth and error" : "");
  std::printf("  %-10s %14s  %-4s %10s %9s  %-5s", "parameter", "nominal", "unit", "deviation", "sigma", "ident");
  if (truth) std::printf(" %10s %10s %9s %7s", "true dev", "noise-free", "error", "err/sig");
  std::printf("\n");
  for (const Row& row : report.rows) {
    const ParameterEstimate& p = *row.estimate;
    std::printf("  %-10s %14s  %-4s %10.3f ", p.name.c_str(), NominalText(p).c_str(), IsLength(p) ? "um" : "urad",
                Micro(p.deviation));
    if (p.identifiable) {
      std::printf("%9.3f", Micro(p.sigma));
    } else {
      std::printf("%9s", "-");
    }
    std::printf("  %-5s", Identifiability(result, row));
    if (truth) {
      std::printf(" %10.3f", Micro(row.true_deviation));
      if (p.identifiable && row.has_noise_free) {
        std::printf(" %10.3f %9.3f", Micro(row.noise_free_deviation), Micro(row.error));
        if (p.sigma > 0.0) {
          std::printf(" %7.2f", row.error / p.sigma);
        } else {
          std::printf(" %7s", "-");
        }
      } else {
        std::printf(" %10s %9s %7s", "-", "-", "-");
      }
    }
    std::printf("\n");
  }
  std::printf("  ident: yes identified; no: not identifiable (see below), held at nominal; poor: identifiable in\n"
              "  principle but too poorly determined by these data (sigma above the plausible deviation), held at\n"
              "  nominal.\n");
  if (truth) {
    std::printf("  noise-free: the deviation this solve finds from the same campaign measured without noise (true\n"
                "  robot, true ruler poses): what the data can identify of the truth, which differs from the true\n"
                "  deviation where a parameter absorbs those held at nominal. error = deviation - noise-free.\n");
    if (!report.noise_free_problem.empty()) {
      std::printf("  (no noise-free column: %s)\n", report.noise_free_problem.c_str());
    }
  }
}

void PrintObservability(const CalibrationResult& result) {
  const ObservabilityReport& o = result.observability;
  std::printf("\nObservability (ruler poses projected out): %d candidate parameters, rank %d (QR pivot rank %d)\n",
              o.columns, o.rank, o.pivot_rank);
  std::printf("  condition number %.4g; O1 %.4g  O2 %.4g  O3 %.4g  O4 %.4g  O5 %.4g\n", o.condition_number, o.o1,
              o.o2, o.o3, o.o4, o.o5);
  if (o.unidentifiable.empty()) {
    std::printf("  every candidate parameter is identifiable\n");
  } else {
    std::printf("  not identifiable, %zu direction(s) the data cannot see (left at nominal):\n",
                o.unidentifiable.size());
    for (const NullDirection& d : o.unidentifiable) std::printf("    %s\n", d.name.c_str());
  }
  if (!result.poorly_determined.empty()) {
    std::printf("  identifiable in principle but too poorly determined (held at nominal; predicted sigma):\n");
    for (const std::string& text : result.poorly_determined) std::printf("    %s\n", text.c_str());
  }
  if (result.fixed_nuisance.empty()) {
    std::printf("  fixed ruler coordinates: none\n");
  } else {
    std::printf("  fixed ruler coordinates (no measurement sees them; held at their first estimate):\n");
    for (const std::string& name : result.fixed_nuisance) std::printf("    %s\n", name.c_str());
  }
}

void PrintRulerPoses(const Inputs& in, const CalibrationResult& result) {
  if (result.ruler_poses.empty()) return;
  const bool truth = in.truth.has_value();
  std::printf("\nRuler poses, estimated%s: position [mm], roll/pitch/yaw [mrad]\n",
              truth ? " (and estimated - true)" : "");
  for (size_t p = 0; p < result.ruler_poses.size(); ++p) {
    const RigidTransformParameters& t = result.ruler_poses[p];
    const std::string name = p < in.campaign.placements.size() ? in.campaign.placements[p].name : "";
    std::printf("  %2zu %-14s %9.3f %9.3f %9.3f  %9.3f %9.3f %9.3f\n", p + 1, name.c_str(), t.x * 1e3, t.y * 1e3,
                t.z * 1e3, t.roll * 1e3, t.pitch * 1e3, t.yaw * 1e3);
    if (truth && p < in.truth->ruler_poses.size()) {
      const RigidTransformParameters& u = in.truth->ruler_poses[p];
      std::printf("  %2s %-14s %9.3f %9.3f %9.3f  %9.3f %9.3f %9.3f\n", "", "  - true", (t.x - u.x) * 1e3,
                  (t.y - u.y) * 1e3, (t.z - u.z) * 1e3, (t.roll - u.roll) * 1e3, (t.pitch - u.pitch) * 1e3,
                  (t.yaw - u.yaw) * 1e3);
    }
  }
}

void PrintValidation(const ValidationReport& v) {
  std::printf("\nValidation: tool position error at %d random configurations within the joint limits, the gauge\n"
              "fixed as a user would (docs/calibration.md): the work frame taught at the campaign's reference poses;\n"
              "one taught point and the best rigid fit over the validation positions for comparison\n",
              v.configurations);
  std::printf("  %-24s %12s %12s %12s %12s\n", "gauge fixed by", "nominal RMS", "max", "calibr. RMS", "max");
  for (const AlignedAccuracy& a : v.by_alignment) {
    std::printf("  %-24s %9.2f um %9.2f um %9.2f um %9.2f um\n", GaugeAlignmentName(a.alignment),
                Micro(a.nominal.rms_m), Micro(a.nominal.max_m), Micro(a.calibrated.rms_m), Micro(a.calibrated.max_m));
  }
  std::printf("  stated repeatability: +-%.2f um\n", Micro(v.repeatability_m));
}

void PrintCompensation(const CompensationReport& c) {
  std::printf("\nCompensation: %d target poses (the real robot's tool poses at random configurations, in the taught\n"
              "work frame); joint commands by the nominal and by the calibrated model, then where the real robot\n"
              "goes: %d reached\n",
              c.targets, c.reached);
  std::printf("  %-24s %9.2f um RMS %9.2f um max\n", "nominal commands", Micro(c.uncompensated.rms_m),
              Micro(c.uncompensated.max_m));
  std::printf("  %-24s %9.2f um RMS %9.2f um max\n", "compensated commands", Micro(c.compensated.rms_m),
              Micro(c.compensated.max_m));
}

void PrintChecks(const CalibrationResult& result, const report::CalibrationChecks& checks) {
  std::printf("\nChecks (docs/calibration.md, \"How rmc checks its answer\")\n");
  if (checks.predicted) {
    std::printf("  predicted position error, taught work frame, %d random configurations: nominal %.2f um RMS "
                "(%.2f max), calibrated %.2f um RMS (%.2f max)\n",
                checks.predicted->configurations, Micro(checks.predicted->nominal.rms_m),
                Micro(checks.predicted->nominal.max_m), Micro(checks.predicted->calibrated.rms_m),
                Micro(checks.predicted->calibrated.max_m));
  }
  const VarianceFactorTest& t = checks.variance_test;
  std::printf("  variance factor %.3f, 99.9 %% band %.3f-%.3f for %d degrees of freedom: %s\n", t.variance_factor,
              t.lower, t.upper, t.dof, t.passed ? "passed" : "FAILED");
  if (checks.outliers.empty()) {
    std::printf("  outliers: none\n");
  } else {
    std::printf("  outliers (%zu):\n", checks.outliers.size());
    for (const Outlier& o : checks.outliers) std::printf("    %s\n", report::OutlierText(checks, o).c_str());
  }
  if (!checks.uncontrolled.empty()) {
    std::printf("  %zu image(s) whose errors this design cannot detect (redundancy near 0, or a misread graduation "
                "below what the test can see)\n",
                checks.uncontrolled.size());
  }
  if (!result.prior_dominated.empty()) {
    std::printf("  determined mostly by the prior (stay near nominal):\n");
    for (const std::string& text : result.prior_dominated) std::printf("    %s\n", text.c_str());
  }
  for (const std::string& warning : checks.warnings) std::printf("  WARNING: %s\n", warning.c_str());
}

void PrintReport(const Options& options, const Inputs& in, const CalibrationResult& result, const Report& report) {
  const int identifiable = static_cast<int>(std::count_if(report.rows.begin(), report.rows.end(),
                                                          [](const Row& r) { return r.estimate->identifiable; }));
  std::printf("campaign %s: robot %s, %zu placements, %zu ruler images, %zu absolute measurements\n",
              options.campaign_path.c_str(), in.nominal.name.c_str(), in.campaign.placements.size(),
              in.campaign.ruler.size(), in.campaign.absolute.size());
  std::printf("method %s: %s after %d iterations; cost %.6g -> %.6g (%d residuals, %d unknowns, variance factor "
              "%.3f)\n",
              options.method.c_str(), result.message.c_str(), result.iterations, result.initial_cost,
              result.final_cost, result.num_residuals, result.num_estimated, result.variance_factor);
  std::printf("identified %d of %zu parameters\n\n", identifiable, report.rows.size());
  PrintParameters(result, report);
  PrintObservability(result);
  PrintRulerPoses(in, result);
  if (report.validation) PrintValidation(*report.validation);
  if (report.compensation) PrintCompensation(*report.compensation);
  PrintChecks(result, report.checks);
  if (WritesRobot(options, report)) {
    std::printf("\nwrote the calibrated robot to %s\n", options.out_robot_path.c_str());
  } else if (!options.out_robot_path.empty()) {
    std::printf("\ndid NOT write %s: the calibrated robot is not predicted to be better than nominal "
                "(--accept-worse writes it anyway)\n",
                options.out_robot_path.c_str());
  }
  if (!options.report_dir.empty()) {
    std::printf("wrote the report to %s/index.html (and report.json)\n", options.report_dir.c_str());
  }
}

// ---------------------------------------------------------------------------------------------------------------

// Compensation in the taught work frame: both models are first aligned as the validation's work frame aligns them, then asked for the joint commands of the real robot's tool poses at random configurations.
CompensationReport Compensation(const Options& options, const Inputs& in, const CalibrationResult& result,
                                const ValidationReport& validation) {
  const int count = std::min(options.validate, 200);  // each target is two refined IK solves
  const std::vector<JointVector> configurations = RandomConfigurations(*in.actual, count, 4242);
  const Kinematics actual(*in.actual);
  std::vector<Frame<double>> targets;
  for (const JointVector& q : configurations) targets.push_back(actual.Tool(q.data()));
  const std::vector<JointVector>& frame = validation.frame_configurations;
  const RobotModel nominal = AlignedToWorkFrame(in.nominal, *in.actual, frame);
  const RobotModel calibrated = AlignedToWorkFrame(result.calibrated, *in.actual, frame);
  return EvaluateCompensation(nominal, calibrated, *in.actual, targets, configurations.front());
}

// The report's inputs: the solve, and with a truth what the data can identify of it (the noise-free column).
report::ReportData MakeReportData(const Options& options, const Inputs& in, const CalibrationResult& result,
                                  const Report& report) {
  report::ReportInputs inputs;
  inputs.title = "Calibration of " + in.nominal.name + " from " + options.campaign_path + " (rmc-solve --method " +
                 options.method + ")";
  inputs.method = options.method;
  inputs.campaign = in.campaign;
  inputs.nominal = in.nominal;
  inputs.result = result;
  inputs.actual = in.actual;
  for (const Row& row : report.rows) {
    if (row.has_noise_free && row.estimate->identifiable) {
      inputs.noise_free_deviations[row.estimate->name] = row.noise_free_deviation;
    }
  }
  inputs.validation = report.validation;
  inputs.compensation = report.compensation;
  inputs.checks = report.checks;
  report::ReportProgress progress;
  if (options.progress) {
    progress = [](const std::string& line) { std::fprintf(stderr, "rmc-solve: %s\n", line.c_str()); };
  }
  return report::BuildReportData(inputs, progress);
}

void SaveCalibrated(const Options& options, const CalibrationResult& result) {
  RobotModel calibrated = result.calibrated;
  int identifiable = 0;
  for (const ParameterEstimate& p : result.parameters) identifiable += p.identifiable ? 1 : 0;
  calibrated.sources["calibration"] = "rmc-solve --method " + options.method + " from the campaign " +
                                      options.campaign_path + " and the nominal robot " + options.robot_path + ": " +
                                      std::to_string(identifiable) + " of " +
                                      std::to_string(result.parameters.size()) + " parameters identified.";
  SaveRobotFile(calibrated, options.out_robot_path);
}

int Run(const Options& options) {
  CheckMethod(options);
  cli::RequireOutputsApart({{options.lcm_log ? "the LCM log" : "the campaign", options.campaign_path},
                            {"--robot", options.robot_path},
                            {"--truth", options.truth_path},
                            {"--rmcd-config", options.rmcd_config_path}},
                           {{"--out-robot", options.out_robot_path}, {"--report", options.report_dir}});
  CheckOutputFolder(options.out_robot_path);
  if (!options.report_dir.empty()) {
    try {
      report::CheckReportDirectory(options.report_dir);
    } catch (const report::ReportDirectoryError& e) {
      throw BadInput(std::string("--report: ") + e.what());
    }
  }
  const Inputs loaded = LoadInputs(options);
  const Solved solved = Solve(options, loaded);
  const CalibrationResult& result = solved.result;
  // Everything after the solve sees the campaign it solved: misread graduations corrected, outliers out.
  Inputs in = loaded;
  in.campaign = solved.detection.cleaned;
  if (!result.success) {
    std::cerr << "rmc-solve: " << options.campaign_path << ": the solve did not succeed: " << result.message << "\n";
    if (options.json) {
      nlohmann::json j = {{"robot", in.nominal.name}, {"campaign", options.campaign_path},
                          {"method", options.method}, {"success", false},
                          {"message", result.message}};
      std::cout << j.dump(2) << "\n";
    }
    return cli::kExitFailure;
  }
  Report report;
  const std::vector<int> lines =
      options.lcm_log ? std::vector<int>(loaded.campaign.ruler.size(), 0)
                      : report::CampaignFileRulerLines(options.campaign_path, loaded.campaign);
  report.checks = report::CheckCalibration(in.nominal, solved.detection, result, lines);
  for (const std::string& warning : report.checks.warnings) std::cerr << "rmc-solve: WARNING: " << warning << "\n";
  report.rows = MakeRows(options, in, result, &report.noise_free_problem);
  if (in.actual && options.validate > 0) {
    ValidationOptions validation_options;
    validation_options.configurations = options.validate;
    validation_options.frame_configurations = WorkFrameConfigurations(in.campaign);
    report.validation = ValidateAccuracy(in.nominal, result.calibrated, *in.actual, validation_options);
    report.compensation = Compensation(options, in, result, *report.validation);
  }
  // No inf or nan reaches the user or a file (docs/cli.md): the numbers of both outputs, before anything is written.
  cli::RequireFinite(ResultJson(options, in, result, report), "rmc-solve");
  if (WritesRobot(options, report)) {
    try {
      SaveCalibrated(options, result);
    } catch (const std::exception& e) {
      std::cerr << "rmc-solve: " << e.what() << "\n";
      return cli::kExitFailure;
    }
  }
  if (options.json || !options.report_dir.empty()) report.data = MakeReportData(options, in, result, report);
  if (!options.report_dir.empty()) {
    if (options.progress) std::fprintf(stderr, "rmc-solve: writing the report to %s\n", options.report_dir.c_str());
    try {
      report::WriteReportFiles(*report.data, options.report_dir);
    } catch (const report::ReportDirectoryError& e) {
      throw BadInput(std::string("--report: ") + e.what());
    } catch (const std::exception& e) {
      std::cerr << "rmc-solve: --report: " << e.what() << "\n";
      return cli::kExitFailure;
    }
  }
  if (options.json) {
    const nlohmann::json j = ResultJson(options, in, result, report);
    cli::RequireFinite(j, "rmc-solve");  // with the report's figures now
    std::cout << j.dump(2) << "\n";
  } else {
    PrintReport(options, in, result, report);
  }
  if (report.checks.not_better_than_nominal && !options.accept_worse) {
    std::cerr << "rmc-solve: the calibrated robot is not predicted to be better than nominal"
              << (options.out_robot_path.empty() ? "" : "; " + options.out_robot_path + " not written")
              << " (--accept-worse overrides)\n";
    return cli::kExitFailure;
  }
  return 0;
}

int Main(int argc, char** argv) {
  cli::RouteLibraryLogs("rmc-solve");  // before any library can log
  CLI::App app{"rmc-solve: identifies a robot's geometry from a campaign file (docs/formats.md). Exit codes: 0 done, "
               "1 failure (the solve did not succeed, the calibrated robot is not predicted to be better than "
               "nominal, an unwritable file), 2 bad input."};
  Options options;
  app.add_option("campaign", options.campaign_path,
                 "campaign file (CSV, rmc-campaign/1), or with --lcm-log rmcd's campaign.lcmlog")->required();
  app.add_option("--robot", options.robot_path,
                 "the nominal robot file the campaign was taken with (with --lcm-log: default the rmcd configuration's)");
  CLI::Option* lcm_log = app.add_flag("--lcm-log", options.lcm_log,
                                      "the campaign is rmcd's LCM log: solve what the daemon solved (docs/rmcd.md)");
  app.add_option("--rmcd-config", options.rmcd_config_path,
                 "with --lcm-log: the rmcd configuration the campaign ran with (its plan, camera, ruler, noise)")
      ->needs(lcm_log);
  lcm_log->needs("--rmcd-config");
  CLI::Option* truth = app.add_option("--truth", options.truth_path,
                                      "truth file of a simulated campaign: compare with it and validate");
  app.add_option("--method", options.method,
                 std::string("solver: ceres") + (SvdAvailable() ? " or svd (the paper's truncated SVD)" : ""));
  app.add_flag("--json", options.json, "JSON output (docs/cli.md)");
  app.add_option("--out-robot", options.out_robot_path, "write the calibrated robot file (atomically)");
  app.add_option("--validate", options.validate,
                 "with --truth: random configurations to validate the calibrated robot at (default 1000, 0: none)")
      ->check(CLI::NonNegativeNumber)
      ->needs(truth);
  app.add_option("--report", options.report_dir,
                 "write the calibration report into this folder (index.html and report.json, created if missing; "
                 "docs/report.md)");
  app.add_flag("--progress", options.progress, "print each solver iteration and its cost on stderr");
  app.add_flag("--accept-worse", options.accept_worse,
               "write --out-robot and exit 0 even when the calibrated robot is not predicted to be better than "
               "nominal");
  if (const std::optional<int> exit_code = cli::Parse(app, "rmc-solve", argc, argv)) return *exit_code;
  return cli::RunReporting("rmc-solve", [&] { return Run(options); });
}

}  // namespace
}  // namespace rmc

int main(int argc, char** argv) { return rmc::Main(argc, argv); }

// What the report shows, computed once from the inputs: the HTML page and the JSON are two views of this. SI units
// (m, rad) throughout; the views convert to um, urad, mm, deg and say so.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "rmc/core/frame.h"
#include "rmc/core/inverse_kinematics.h"
#include "rmc/report/calibration_report.h"

namespace rmc::report {

// Figure 1: where the robot stood for each placement (the paper's Figure 3).
struct PlacementGeometry {
  std::string name;
  RigidTransformParameters ruler_pose;     // estimated
  std::array<Vec3<double>, 2> ruler_ends;  // the stretch of ruler the images cover, in the world
  JointVector reference_q{};               // the taught reference image (step 0)
  std::vector<Vec3<double>> joint_origins; // calibrated model at reference_q: base, each link frame, tool
  std::vector<Vec3<double>> camera_path;   // tool position at every image of the placement
};

// Along, across, distance.
using Components = std::array<double, 3>;

struct PlacementResiduals {
  std::string name;
  int images = 0;
  Components before_rms_m{};
  Components after_rms_m{};
};

// Figure 2. Before: the nominal model with each ruler pose fitted to it (so that what is left is the geometry's
// doing, not the ruler's placement); after: the calibrated model with the solve's ruler poses.
struct Residuals {
  std::vector<int> placement;  // of each ruler image, 0-based
  std::vector<Components> before_m, after_m;  // one per ruler image; NaN where the camera missed the ruler
  std::vector<PlacementResiduals> per_placement;
  PlacementResiduals all;
};

enum class Identification { kIdentified, kNotIdentifiable, kPoorlyDetermined };

// Figure 3: one candidate parameter.
struct ParameterRow {
  std::string name;
  bool is_length = true;  // m (shown in um) or rad (shown in urad)
  double nominal = 0.0;
  double deviation = 0.0;
  double sigma = 0.0;
  double half_interval_95 = 0.0;  // 1.96 sigma
  Identification status = Identification::kIdentified;
  std::string reason;  // why it is not identified, empty when it is
  std::optional<double> noise_free_deviation;
};

// Figure 4.
struct Spectrum {
  std::vector<double> singular_values;  // of the column-scaled Jacobian, descending
  double cutoff = 0.0;
  int rank = 0;
  double condition_number = 0.0;
};

// Figure 5.
struct Correlation {
  std::vector<std::string> names;  // the identified parameters
  Eigen::MatrixXd matrix;
};

// Figure 6: tool position error at each validation configuration, the gauge fixed by the taught work frame.
struct ValidationPoses {
  std::vector<double> nominal_error_m;
  std::vector<double> calibrated_error_m;
};

struct ReportData {
  std::string title;
  std::string robot;
  std::string method;
  int placements = 0;
  int ruler_images = 0;
  int absolute_measurements = 0;
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  double variance_factor = 0.0;
  std::vector<PlacementGeometry> geometry;
  Residuals residuals;
  std::vector<ParameterRow> parameters;
  std::vector<std::string> fixed_nuisance;
  Spectrum spectrum;
  Correlation correlation;
  std::optional<ValidationReport> validation;
  ValidationPoses validation_poses;  // empty without the true robot
  std::optional<CompensationReport> compensation;
  double repeatability_m = 0.0;  // the nominal robot file's stated repeatability
  std::optional<CalibrationChecks> checks;  // the banner and section 0
};

// Throws std::invalid_argument when the result is not a successful solve of the campaign.
ReportData BuildReportData(const ReportInputs& inputs, const ReportProgress& progress = {});

// report.json: every number of the page, SI units, keys with their unit (docs/report.md).
nlohmann::json ReportJson(const ReportData& data);

// index.html.
std::string ReportHtml(const ReportData& data);

// Writes dir/index.html and dir/report.json of `data` as WriteCalibrationReport does (which is BuildReportData and
// this): for a caller that uses the data for more than the files.
void WriteReportFiles(const ReportData& data, const std::string& dir, const ReportProgress& progress = {});

}  // namespace rmc::report

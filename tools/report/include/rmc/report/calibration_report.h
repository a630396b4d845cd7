// The calibration report (docs/report.md): one self-contained HTML page (index.html, inline SVG, no network, no
// JavaScript) and the same data as JSON (report.json), written atomically into a folder. rmc-solve --report and
// the daemon call WriteCalibrationReport with what a solve produced; everything else is derived here.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>

#include "rmc/core/calibration.h"
#include "rmc/core/campaign.h"
#include "rmc/core/robot_model.h"
#include "rmc/core/validation.h"
#include "rmc/report/calibration_checks.h"

namespace rmc::report {

struct ReportInputs {
  std::string title;            // the page's heading: "calibration of crs_a465 from lab.csv"
  std::string method = "ceres";  // which solver produced `result`
  Campaign campaign;
  RobotModel nominal;
  CalibrationResult result;     // must be a successful solve of `campaign` from `nominal`
  // A simulated campaign's truth, when there is one: the true robot (for the validation error per pose) and what
  // the data can identify of the true deviations (rmc-solve's noise-free solve), by parameter name.
  std::optional<RobotModel> actual;
  std::map<std::string, double> noise_free_deviations;
  // The validation of the calibrated robot against `actual` and the seed it drew its configurations with: the
  // per-pose errors are recomputed at the same configurations, in the taught work frame.
  std::optional<ValidationReport> validation;
  uint64_t validation_seed = ValidationOptions{}.seed;
  std::optional<CompensationReport> compensation;
  // What the solve says about its own answer (predicted accuracy, tests, outliers, warnings): a banner and a section.
  std::optional<CalibrationChecks> checks;
};

// The report folder is unusable: it exists and is not a folder. Bad input for a tool.
class ReportDirectoryError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Throws ReportDirectoryError when `dir` exists and is not a folder: to check before a long solve.
void CheckReportDirectory(const std::string& dir);

// Called with a line of progress ("report: residuals before calibration ...").
using ReportProgress = std::function<void(const std::string&)>;

// Writes dir/index.html and dir/report.json, each atomically (a temporary file, then a rename); creates dir if it
// is missing. Throws ReportDirectoryError (see above), std::invalid_argument for inputs that do not fit together
// (an unsuccessful result, a result of another campaign), std::runtime_error when the folder cannot be created or
// a file cannot be written.
void WriteCalibrationReport(const ReportInputs& inputs, const std::string& dir, const ReportProgress& progress = {});

}  // namespace rmc::report

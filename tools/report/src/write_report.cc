// WriteCalibrationReport: the report folder, and its two files written atomically.
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "rmc/report/calibration_report.h"
#include "rmc/report/report_data.h"
#include "text_files.h"

namespace rmc::report {

void CheckReportDirectory(const std::string& dir) {
  if (dir.empty()) throw ReportDirectoryError("report folder: an empty path");
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(dir, error);
  if (std::filesystem::exists(status) && !std::filesystem::is_directory(status)) {
    throw ReportDirectoryError("report folder " + dir + ": exists and is not a folder");
  }
}

void WriteReportFiles(const ReportData& data, const std::string& dir, const ReportProgress& progress) {
  CheckReportDirectory(dir);
  if (progress) progress("report: drawing the plots");
  const std::string html = ReportHtml(data);
  const std::string json = ReportJson(data).dump(1) + "\n";
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error || !std::filesystem::is_directory(dir)) {
    // Permissions, a full disk: the input is fine, the output cannot be written.
    throw std::runtime_error("report folder " + dir + ": cannot be created: " + error.message());
  }
  const std::filesystem::path folder(dir);
  text_files::SaveTextAtomically("report", json, (folder / "report.json").string());
  text_files::SaveTextAtomically("report", html, (folder / "index.html").string());
  if (progress) progress("report: wrote " + (folder / "index.html").string() + " and report.json");
}

void WriteCalibrationReport(const ReportInputs& inputs, const std::string& dir, const ReportProgress& progress) {
  CheckReportDirectory(dir);
  // The data first: inputs that do not fit together leave no folder behind.
  WriteReportFiles(BuildReportData(inputs, progress), dir, progress);
}

}  // namespace rmc::report

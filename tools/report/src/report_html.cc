// index.html: the six figures of the report, each with its numbers beside it (docs/report.md). Self-contained: the
// style sheet is inline, the plots are inline SVG, long tables fold into <details>; no script, no network.
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "html_table.h"
#include "report_figures.h"
#include "rmc/report/report_data.h"

namespace rmc::report {
namespace {

using html::Escape;
using html::Number;
using html::Scientific;
using html::Table;

constexpr double kPi = 3.14159265358979323846;
constexpr double kMicro = 1e6;
constexpr double kMm = 1e3;
constexpr double kDeg = 180.0 / kPi;
constexpr size_t kStrongestCorrelations = 12;

const char* const kStyle = R"(
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; margin: 24px; color: #222; max-width: 1500px; }
h1 { font-size: 22px; } h2 { font-size: 18px; margin-top: 36px; border-bottom: 1px solid #ccc; }
p.how { color: #444; max-width: 1100px; }
.row { display: flex; flex-wrap: wrap; gap: 24px; align-items: flex-start; }
.plots { display: flex; flex-wrap: wrap; gap: 8px; }
table { border-collapse: collapse; font-size: 12px; margin-bottom: 12px; }
caption { text-align: left; font-weight: bold; padding-bottom: 4px; }
th, td { border: 1px solid #ddd; padding: 2px 6px; } th { background: #f2f2f2; }
td.n { text-align: right; font-variant-numeric: tabular-nums; }
tr.not-identified td { color: #888; } tr.total td { font-weight: bold; }
details { margin: 8px 0; } summary { cursor: pointer; }
div.warning { background: #fde2e1; border: 2px solid #c0392b; padding: 8px 12px; margin: 12px 0; max-width: 1100px; }
div.warning li { margin: 4px 0; }
)";

std::string Section(const std::string& id, const std::string& heading, const std::string& how,
                    const std::string& plots, const std::string& tables) {
  return "<section id=\"" + id + "\"><h2>" + Escape(heading) + "</h2>\n<p class=\"how\">" + Escape(how) +
         "</p>\n<div class=\"row\"><div class=\"plots\">" + plots + "</div><div class=\"tables\">" + tables +
         "</div></div></section>\n";
}

// An HTML list of plain-text items, each escaped.
std::string BulletList(const std::vector<std::string>& items) {
  std::string list = "<ul>";
  for (const std::string& text : items) list += "<li>" + Escape(text) + "</li>";
  return list + "</ul>";
}

std::string Folded(const std::string& summary, const std::string& content) {
  return "<details><summary>" + Escape(summary) + "</summary>" + content + "</details>\n";
}

std::string Um(double metres) { return Number(metres * kMicro, 2); }

std::string SummaryTable(const ReportData& d) {
  Table t("The solve", {"", ""});
  t.Row({"robot", d.robot});
  t.Row({"method", d.method});
  t.Row({"placements", std::to_string(d.placements)});
  t.Row({"ruler images", std::to_string(d.ruler_images)});
  t.Row({"absolute measurements", std::to_string(d.absolute_measurements)});
  t.Row({"iterations", std::to_string(d.iterations)});
  t.Row({"cost before / after", Scientific(d.initial_cost) + " / " + Scientific(d.final_cost)});
  t.Row({"variance factor (about 1 when the noise model is right)", Number(d.variance_factor, 3)});
  int identified = 0;
  for (const ParameterRow& p : d.parameters) identified += p.status == Identification::kIdentified ? 1 : 0;
  t.Row({"parameters identified", std::to_string(identified) + " of " + std::to_string(d.parameters.size())});
  t.Row({"stated repeatability [um]", Um(d.repeatability_m)});
  return t.Finish();
}

std::string GeometrySection(const ReportData& d) {
  Table t("Placements: estimated ruler pose, reference joint angles",
          {"#", "placement", "ruler x [mm]", "y [mm]", "z [mm]", "yaw [deg]", "q1 [deg]", "q2", "q3", "q4", "q5",
           "q6", "images"});
  for (size_t p = 0; p < d.geometry.size(); ++p) {
    const PlacementGeometry& g = d.geometry[p];
    std::vector<std::string> row = {std::to_string(p + 1), g.name, Number(g.ruler_pose.x * kMm, 1),
                                    Number(g.ruler_pose.y * kMm, 1), Number(g.ruler_pose.z * kMm, 1),
                                    Number(g.ruler_pose.yaw * kDeg, 2)};
    for (double q : g.reference_q) row.push_back(Number(q * kDeg, 1));
    row.push_back(std::to_string(g.camera_path.size()));
    t.Row(row);
  }
  std::string tables = t.Finish();
  if (!d.fixed_nuisance.empty()) {
    tables += Folded(std::to_string(d.fixed_nuisance.size()) +
                         " ruler coordinates held (no image sees them, or held near the placement by a prior)",
                     BulletList(d.fixed_nuisance));
  }
  return Section("placements", "1. Placements: poses and joint origins",
                 "The robot at the reference image of every placement (the calibrated model's joint frame origins, "
                 "base to tool, one colour per placement), seen from above and from the side, with each ruler as "
                 "far as the images cover it (black) and the camera's path over all images (grey): the paper's "
                 "Figure 3. Lengths in mm, in the robot's base frame.",
                 PlacementViewSvg(d, View::kTop) + PlacementViewSvg(d, View::kSide), tables);
}

std::string ResidualSection(const ReportData& d) {
  Table t("RMS residual per placement [um]", {"#", "placement", "images", "before along", "across", "distance",
                                               "after along", "across", "distance"});
  auto row = [&](const std::string& number, const PlacementResiduals& r, const std::string& row_class) {
    t.Row({number, r.name, std::to_string(r.images), Um(r.before_rms_m[0]), Um(r.before_rms_m[1]),
           Um(r.before_rms_m[2]), Um(r.after_rms_m[0]), Um(r.after_rms_m[1]), Um(r.after_rms_m[2])},
          row_class);
  };
  for (size_t p = 0; p < d.residuals.per_placement.size(); ++p) {
    row(std::to_string(p + 1), d.residuals.per_placement[p], "");
  }
  row("", d.residuals.all, "total");
  std::string plots;
  for (int c = 0; c < 3; ++c) plots += ResidualBarsSvg(d, c);
  for (int c = 0; c < 3; ++c) plots += ResidualHistogramSvg(d, c, false) + ResidualHistogramSvg(d, c, true);
  return Section("residuals", "2. Measurement residuals before and after calibration",
                 "Measured minus predicted offset of every ruler image, along the ruler, across it and the "
                 "displacement sensor's distance, in um. Before: the nominal model, each ruler's pose fitted to it by "
                 "least squares from where the table puts it (what is left is the geometry errors' doing, not where "
                 "the ruler lay). After: the "
                 "calibrated model with the solve's ruler poses; with the right noise model these are about the "
                 "measurement noise plus the repeatability's effect, and the histograms centred on zero.",
                 plots, t.Finish());
}

std::string DeviationSection(const ReportData& d) {
  Table t("Deviations from nominal: lengths in um, angles in urad",
          {"parameter", "nominal", "deviation", "95 % low", "95 % high", "sigma", "identified", "noise-free truth"});
  std::string reasons;
  for (const ParameterRow& p : d.parameters) {
    const double scale = kMicro;
    const std::string nominal = p.is_length ? Number(p.nominal * kMm, 4) + " mm" : Number(p.nominal * kDeg, 4) + " deg";
    const std::string unit = p.is_length ? " um" : " urad";
    const bool identified = p.status == Identification::kIdentified;
    const std::string status = identified ? "yes" : p.status == Identification::kPoorlyDetermined ? "poor" : "no";
    t.Row({p.name, nominal, Number(p.deviation * scale, 2) + unit,
           identified ? Number((p.deviation - p.half_interval_95) * scale, 2) : "-",
           identified ? Number((p.deviation + p.half_interval_95) * scale, 2) : "-",
           identified ? Number(p.sigma * scale, 2) : "-", status,
           p.noise_free_deviation ? Number(*p.noise_free_deviation * scale, 2) : "-"},
          identified ? "" : "not-identified");
    if (!identified) reasons += "<li><b>" + Escape(p.name) + "</b>: " + Escape(p.reason) + "</li>\n";
  }
  std::string tables = t.Finish();
  if (!reasons.empty()) tables += "<p><b>Not identified</b> (held at nominal):</p><ul>" + reasons + "</ul>";
  return Section("deviations", "3. Identified deviations with 95 % intervals",
                 "Every candidate parameter's identified deviation from nominal (estimate - nominal) with its 95 % "
                 "interval (1.96 sigma, the ruler poses estimated too). Grey points at zero: not identified, held at "
                 "nominal (listed below the table with the reason). Green rings, for a simulated campaign: what the "
                 "data can identify of the truth (the same solve of noise-free measurements).",
                 DeviationSvg(d, true) + DeviationSvg(d, false), tables);
}

std::string SpectrumSection(const ReportData& d) {
  Table t("Singular values", {"index", "singular value", "relative to the first"});
  const std::vector<double>& s = d.spectrum.singular_values;
  for (size_t k = 0; k < s.size(); ++k) {
    t.Row({std::to_string(k + 1), Scientific(s[k]), Scientific(s.empty() || s[0] == 0.0 ? 0.0 : s[k] / s[0])});
  }
  if (!s.empty() && s.back() == 0.0) {
    t.Row({"", "exact zeros are left out of the log plot", ""});
  }
  Table figures("", {"", ""});
  figures.Row({"rank (above the cut-off)", std::to_string(d.spectrum.rank)});
  figures.Row({"cut-off", Scientific(d.spectrum.cutoff)});
  figures.Row({"condition number", Scientific(d.spectrum.condition_number)});
  return Section("spectrum", "4. Singular value spectrum",
                 "Singular values of the identification Jacobian, columns scaled to unit length and the ruler poses "
                 "projected out (log scale), with the cut-off below which a direction counts as not seen by the "
                 "data. Each value at or below the line is one unidentifiable combination (section 3); a long slope "
                 "down to the line means weakly identified directions.",
                 SpectrumSvg(d), figures.Finish() + t.Finish());
}

std::string CorrelationSection(const ReportData& d) {
  const Correlation& c = d.correlation;
  std::vector<std::pair<double, std::pair<size_t, size_t>>> pairs;
  for (Eigen::Index r = 0; r < c.matrix.rows(); ++r) {
    for (Eigen::Index k = r + 1; k < c.matrix.cols(); ++k) {
      pairs.push_back({c.matrix(r, k), {static_cast<size_t>(r), static_cast<size_t>(k)}});
    }
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const auto& a, const auto& b) { return std::abs(a.first) > std::abs(b.first); });
  Table strongest("The strongest correlations", {"parameter", "parameter", "correlation"});
  for (size_t k = 0; k < std::min(kStrongestCorrelations, pairs.size()); ++k) {
    strongest.Row({c.names[pairs[k].second.first], c.names[pairs[k].second.second], Number(pairs[k].first, 3)});
  }
  std::vector<std::string> header = {""};
  header.insert(header.end(), c.names.begin(), c.names.end());
  Table full("", header);
  for (Eigen::Index r = 0; r < c.matrix.rows(); ++r) {
    std::vector<std::string> row = {c.names[static_cast<size_t>(r)]};
    for (Eigen::Index k = 0; k < c.matrix.cols(); ++k) row.push_back(Number(c.matrix(r, k), 2));
    full.Row(row);
  }
  const std::string plot = c.names.empty() ? "<p>No parameter was identified.</p>" : CorrelationSvg(d);
  return Section("correlation", "5. Correlation of the identified parameters",
                 "Correlation coefficients of the identified parameters' estimates (from their covariance): red "
                 "+1, blue -1, white 0. Strongly correlated pairs are told apart by the data only through their "
                 "difference; their individual sigmas are large even when the robot's accuracy is good.",
                 plot, strongest.Finish() + Folded("the whole matrix", full.Finish()));
}

std::string ValidationSection(const ReportData& d) {
  const std::string heading = "6. Validation accuracy before and after";
  if (!d.validation) {
    return Section("validation", heading,
                   "No validation: it needs the true robot of a simulated campaign (rmc-solve --truth) or validation "
                   "measurements.",
                   "", "");
  }
  const ValidationReport& v = *d.validation;
  Table t("Tool position error over " + std::to_string(v.configurations) + " configurations [um]",
          {"gauge fixed by", "nominal RMS", "nominal max", "calibrated RMS", "calibrated max"});
  for (const AlignedAccuracy& a : v.by_alignment) {
    t.Row({GaugeAlignmentName(a.alignment), Um(a.nominal.rms_m), Um(a.nominal.max_m), Um(a.calibrated.rms_m),
           Um(a.calibrated.max_m)});
  }
  t.Row({"stated repeatability", Um(v.repeatability_m), "", "", ""}, "total");
  std::string tables = t.Finish();
  if (d.compensation) {
    const CompensationReport& c = *d.compensation;
    Table compensation("Compensation: " + std::to_string(c.reached) + " of " + std::to_string(c.targets) +
                           " targets reached [um]",
                       {"joint commands", "RMS", "max"});
    compensation.Row({"nominal model", Um(c.uncompensated.rms_m), Um(c.uncompensated.max_m)});
    compensation.Row({"calibrated model", Um(c.compensated.rms_m), Um(c.compensated.max_m)});
    tables += compensation.Finish();
  }
  Table poses("", {"configuration", "nominal [um]", "calibrated [um]"});
  for (size_t k = 0; k < d.validation_poses.nominal_error_m.size(); ++k) {
    poses.Row({std::to_string(k + 1), Um(d.validation_poses.nominal_error_m[k]),
               Um(d.validation_poses.calibrated_error_m[k])});
  }
  if (!d.validation_poses.nominal_error_m.empty()) tables += Folded("every configuration", poses.Finish());
  const std::string plots =
      (d.validation_poses.nominal_error_m.empty() ? "" : ValidationPosesSvg(d)) + ValidationSummarySvg(d);
  return Section("validation", heading,
                 "Tool position error of the nominal and of the calibrated model against the real robot at random "
                 "configurations within the joint limits, the gauge fixed as a user would (the work frame taught at "
                 "the campaign's reference poses; one taught point; the best rigid fit as the lower bound), against "
                 "the robot's stated repeatability (dashed): a calibration is as good as it gets when the "
                 "calibrated errors reach that line.",
                 plots, tables);
}

// Every failed test, above everything else: a user who reads nothing else must see it.
std::string WarningBanner(const ReportData& d) {
  if (!d.checks || d.checks->warnings.empty()) return "";
  std::string banner = "<div class=\"warning\"><strong>Warning";
  if (d.checks->not_better_than_nominal) banner += ": do not install this calibration";
  return banner + "</strong>" + BulletList(d.checks->warnings) + "</div>\n";
}

std::string ChecksSection(const ReportData& d) {
  if (!d.checks) return "";
  const CalibrationChecks& c = *d.checks;
  std::string tables;
  if (c.predicted) {
    Table t("Predicted position error, taught work frame [um], " + std::to_string(c.predicted->configurations) +
                " random configurations",
            {"", "RMS", "largest per-configuration RMS"});
    t.Row({"nominal robot (its manufacturing tolerances)", Um(c.predicted->nominal.rms_m),
           Um(c.predicted->nominal.max_m)});
    t.Row({"calibrated robot", Um(c.predicted->calibrated.rms_m), Um(c.predicted->calibrated.max_m)});
    if (d.validation) {
      t.Row({"measured against the truth: nominal / calibrated", Um(d.validation->nominal.rms_m),
             Um(d.validation->calibrated.rms_m)});
    }
    tables += t.Finish();
  }
  Table v("Variance factor test", {"variance factor", "99.9 % band", "degrees of freedom", "passed"});
  v.Row({Number(c.variance_test.variance_factor, 3),
         Number(c.variance_test.lower, 3) + " - " + Number(c.variance_test.upper, 3),
         std::to_string(c.variance_test.dof), c.variance_test.passed ? "yes" : "NO"});
  tables += v.Finish();
  std::vector<std::string> outliers;
  for (const Outlier& o : c.outliers) outliers.push_back(OutlierText(c, o));
  tables += c.outliers.empty() ? "<p>No image failed the outlier test.</p>"
                               : "<p>Outliers (" + std::to_string(c.outliers.size()) + "):</p>" + BulletList(outliers);
  if (!c.uncontrolled.empty()) {
    std::vector<std::string> images;
    for (const UncontrolledImage& u : c.uncontrolled) {
      images.push_back("placement " + std::to_string(u.placement + 1) + " step " + std::to_string(u.step) +
                       ": redundancy " + Number(u.redundancy, 3) +
                       (u.misread_undetectable ? ", a misread graduation would not be detected" : ""));
    }
    tables += Folded(std::to_string(c.uncontrolled.size()) +
                         " image(s) whose errors this design cannot detect (redundancy near 0)",
                     BulletList(images));
  }
  return Section("checks", "0. How good is this calibration",
                 "Predicted from the solve itself, without ground truth: the posterior covariance of the geometry "
                 "(the robot file's manufacturing tolerances where the data say nothing) propagated to the tool "
                 "position at random configurations, the gauge removed by the taught work frame; the nominal "
                 "robot's from the tolerances alone. The variance factor test says whether the residuals fit the "
                 "noise model; data snooping (normalised residuals against the normal distribution) finds bad "
                 "images, and names misread graduations (an along residual of a whole number of pitches).",
                 "", tables);
}

}  // namespace

std::string ReportHtml(const ReportData& d) {
  std::string page = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + Escape(d.title) +
                     "</title><style>" + kStyle + "</style></head><body>\n";
  page += "<h1>" + Escape(d.title) + "</h1>\n" + WarningBanner(d) + SummaryTable(d);
  page += ChecksSection(d) + GeometrySection(d) + ResidualSection(d) + DeviationSection(d) + SpectrumSection(d) + CorrelationSection(d) +
          ValidationSection(d);
  page += "<p class=\"how\">Written by rmc (docs/report.md); the same numbers, in SI units, are in report.json.</p>\n";
  page += "</body></html>\n";
  return page;
}

}  // namespace rmc::report

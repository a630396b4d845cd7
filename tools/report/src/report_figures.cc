#include "report_figures.h"

#include <algorithm>
#include <cmath>

#include "rmc/report/plot/colours.h"
#include "rmc/report/plot/heat_map.h"
#include "rmc/report/plot/histogram.h"
#include "rmc/report/plot/xy_chart.h"

namespace rmc::report {
namespace {

using plot::Axis;
using plot::Bar;
using plot::Point;
using plot::XYChart;

constexpr double kMm = 1e3;     // m -> mm
constexpr double kMicro = 1e6;  // m -> um, rad -> urad
constexpr int kHistogramBins = 30;
constexpr double kHistogramShare = 0.995;  // of the residuals inside a histogram's axis

double Coordinate(const Vec3<double>& p, int axis) { return p[axis] * kMm; }

}  // namespace

const char* ComponentName(int component) {
  static const char* const kNames[3] = {"along", "across", "distance"};
  return kNames[std::clamp(component, 0, 2)];
}

std::string PlacementViewSvg(const ReportData& data, View view) {
  const int vertical = view == View::kTop ? 1 : 2;
  const std::string vertical_name = view == View::kTop ? "y [mm]" : "z [mm]";
  XYChart chart(view == View::kTop ? "Top view (x-y): robot at each placement's reference image, rulers"
                                   : "Side view (x-z): robot at each placement's reference image, rulers",
                Axis{"x [mm]", false, {}, {}, {}}, Axis{vertical_name, false, {}, {}, {}}, 600, 520);
  chart.SetEqualAspect();
  for (size_t p = 0; p < data.geometry.size(); ++p) {
    const PlacementGeometry& g = data.geometry[p];
    const char* colour = plot::SeriesColour(static_cast<int>(p));
    std::vector<Point> path;
    for (const Vec3<double>& q : g.camera_path) path.push_back({Coordinate(q, 0), Coordinate(q, vertical)});
    chart.AddLine("", "#c8c8c8", path, false, 1.0);
    std::vector<Point> arm;
    for (const Vec3<double>& q : g.joint_origins) arm.push_back({Coordinate(q, 0), Coordinate(q, vertical)});
    chart.AddLine("", colour, arm, false, 1.5);
    chart.AddScatter("", colour, arm, 2.5);
    chart.AddLine(p == 0 ? "ruler" : "", "#222222",
                  {{Coordinate(g.ruler_ends[0], 0), Coordinate(g.ruler_ends[0], vertical)},
                   {Coordinate(g.ruler_ends[1], 0), Coordinate(g.ruler_ends[1], vertical)}},
                  false, 3.0);
  }
  chart.AddScatter("joint origins (calibrated model)", plot::SeriesColour(0), {}, 2.5);
  chart.AddLine("camera path", "#c8c8c8", {}, false, 1.0);
  return chart.ToSvg();
}

std::string ResidualBarsSvg(const ReportData& data, int component) {
  std::vector<std::string> names;
  std::vector<Bar> before, after;
  for (size_t p = 0; p < data.residuals.per_placement.size(); ++p) {
    const PlacementResiduals& r = data.residuals.per_placement[p];
    // Numbers, not names: the table beside the plot gives the name of each, and names are too long to fit.
    names.push_back(std::to_string(p + 1));
    const double x = static_cast<double>(p);
    const double b = r.before_rms_m[static_cast<size_t>(component)] * kMicro;
    const double a = r.after_rms_m[static_cast<size_t>(component)] * kMicro;
    before.push_back({x - 0.4, x, 0.0, b, r.name + " before: " + std::to_string(b) + " um"});
    after.push_back({x, x + 0.4, 0.0, a, r.name + " after: " + std::to_string(a) + " um"});
  }
  XYChart chart(std::string("RMS residual ") + ComponentName(component) + ", per placement",
                Axis{"placement (#, see the table)", false, {}, {}, names},
                Axis{"RMS residual [um]", false, 0.0, {}, {}}, 600, 320);
  chart.AddBars("before (nominal model)", plot::kBefore, before);
  chart.AddBars("after (calibrated)", plot::kAfter, after);
  return chart.ToSvg();
}

std::string ResidualHistogramSvg(const ReportData& data, int component, bool after) {
  const std::vector<Components>& residuals = after ? data.residuals.after_m : data.residuals.before_m;
  std::vector<double> values;
  for (const Components& c : residuals) {
    if (std::isfinite(c[static_cast<size_t>(component)])) values.push_back(c[static_cast<size_t>(component)] * kMicro);
  }
  // Symmetric about zero, so that a bias shows at a glance, over all but the few largest residuals (a long tail
  // would squeeze the rest into a few bins); how many lie beyond is said in the title.
  std::vector<double> sizes;
  for (double v : values) sizes.push_back(std::abs(v));
  std::sort(sizes.begin(), sizes.end());
  double extent = sizes.empty() ? 1.0 : sizes[static_cast<size_t>(kHistogramShare * (sizes.size() - 1))];
  if (!(extent > 0.0)) extent = 1.0;
  double low = -extent, high = extent;
  plot::WidenToNiceRange(&low, &high, 6);
  const plot::Histogram h = plot::MakeHistogram(values, low, high, kHistogramBins);
  std::string x_label = std::string("residual ") + ComponentName(component) + " [um]";
  if (h.outside > 0) x_label += "; " + std::to_string(h.outside) + " beyond the axis";
  XYChart chart(std::string(ComponentName(component)) + (after ? ", after calibration" : ", before calibration"),
                Axis{x_label, false, low, high, {}},
                Axis{"images", false, 0.0, {}, {}}, 400, 260);
  chart.AddBars("", after ? plot::kAfter : plot::kBefore, plot::HistogramBars(h));
  return chart.ToSvg();
}

std::string DeviationSvg(const ReportData& data, bool lengths) {
  std::vector<std::string> names;
  std::vector<Point> identified, not_identified, truth;
  std::vector<double> half_widths;
  for (const ParameterRow& p : data.parameters) {
    if (p.is_length != lengths) continue;
    const double x = static_cast<double>(names.size());
    names.push_back(p.name);
    if (p.status == Identification::kIdentified) {
      identified.push_back({x, p.deviation * kMicro});
      half_widths.push_back(p.half_interval_95 * kMicro);
    } else {
      not_identified.push_back({x, 0.0});
    }
    if (p.noise_free_deviation) truth.push_back({x, *p.noise_free_deviation * kMicro});
  }
  const std::string unit = lengths ? "um" : "urad";
  XYChart chart(lengths ? "Length deviations, 95 % intervals" : "Angle deviations, 95 % intervals",
                Axis{"parameter", false, {}, {}, names}, Axis{"deviation [" + unit + "]", false, {}, {}, {}}, 600, 380);
  chart.AddHorizontalLine("", "#888888", 0.0);
  chart.AddErrorBars("identified +- 1.96 sigma", plot::kAfter, identified, half_widths);
  chart.AddScatter("not identified (held at nominal)", plot::kMuted, not_identified, 4.0);
  if (!truth.empty()) chart.AddRings("noise-free truth", plot::kReference, truth, 4.5);
  return chart.ToSvg();
}

std::string SpectrumSvg(const ReportData& data) {
  std::vector<Point> values;
  for (size_t k = 0; k < data.spectrum.singular_values.size(); ++k) {
    values.push_back({static_cast<double>(k + 1), data.spectrum.singular_values[k]});
  }
  XYChart chart("Singular values of the scaled identification Jacobian", Axis{"index", false, {}, {}, {}},
                Axis{"singular value (scaled, log)", true, {}, {}, {}}, 600, 380);
  chart.AddLine("", plot::kAfter, values, false, 1.0);
  chart.AddScatter("singular value", plot::kAfter, values, 3.0);
  chart.AddHorizontalLine("cut-off", plot::kBefore, data.spectrum.cutoff);
  return chart.ToSvg();
}

std::string CorrelationSvg(const ReportData& data) {
  const double cell = data.correlation.names.size() > 24 ? 14.0 : 18.0;
  return plot::HeatMapSvg("Correlation of the identified parameters", data.correlation.names, data.correlation.matrix,
                          cell);
}

std::string ValidationPosesSvg(const ReportData& data) {
  std::vector<Point> nominal, calibrated;
  const ValidationPoses& v = data.validation_poses;
  for (size_t k = 0; k < v.nominal_error_m.size(); ++k) {
    nominal.push_back({static_cast<double>(k + 1), v.nominal_error_m[k] * kMicro});
    calibrated.push_back({static_cast<double>(k + 1), v.calibrated_error_m[k] * kMicro});
  }
  XYChart chart("Position error per validation configuration (taught work frame)",
                Axis{"validation configuration", false, {}, {}, {}},
                Axis{"position error [um] (log)", true, {}, {}, {}}, 600, 380);
  chart.AddScatter("nominal model", plot::kBefore, nominal, 1.8);
  chart.AddScatter("calibrated model", plot::kAfter, calibrated, 1.8);
  chart.AddHorizontalLine("repeatability", plot::kReference, data.repeatability_m * kMicro);
  return chart.ToSvg();
}

std::string ValidationSummarySvg(const ReportData& data) {
  std::vector<std::string> names;
  std::vector<Bar> nominal, calibrated;
  if (data.validation) {
    for (const AlignedAccuracy& a : data.validation->by_alignment) {
      const double x = static_cast<double>(names.size());
      names.push_back(std::string(GaugeAlignmentName(a.alignment)) + " RMS");
      nominal.push_back({x - 0.4, x, 0.0, a.nominal.rms_m * kMicro, "nominal RMS"});
      calibrated.push_back({x, x + 0.4, 0.0, a.calibrated.rms_m * kMicro, "calibrated RMS"});
      names.push_back(std::string(GaugeAlignmentName(a.alignment)) + " max");
      nominal.push_back({x + 0.6, x + 1.0, 0.0, a.nominal.max_m * kMicro, "nominal max"});
      calibrated.push_back({x + 1.0, x + 1.4, 0.0, a.calibrated.max_m * kMicro, "calibrated max"});
    }
  }
  XYChart chart("Validation accuracy: RMS and max by how the gauge is fixed", Axis{"", false, {}, {}, names},
                Axis{"position error [um] (log)", true, {}, {}, {}}, 600, 420);
  chart.AddBars("nominal model", plot::kBefore, nominal);
  chart.AddBars("calibrated model", plot::kAfter, calibrated);
  chart.AddHorizontalLine("repeatability", plot::kReference, data.repeatability_m * kMicro);
  return chart.ToSvg();
}

}  // namespace rmc::report

// BuildReportData: the numbers of every figure, from the solve's own result and the campaign.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "rmc/core/campaign_simulation.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/parameters.h"
#include "rmc/core/rigid_transform.h"
#include "rmc/report/report_data.h"
#include "ruler_residuals.h"

namespace rmc::report {
namespace {

constexpr double kInterval95 = 1.96;  // half-width of a 95 % normal interval, in sigmas

void Check(const ReportInputs& in) {
  const CalibrationResult& r = in.result;
  if (!r.success) throw std::invalid_argument("calibration report: the solve did not succeed: " + r.message);
  if (r.ruler_poses.size() != in.campaign.placements.size()) {
    throw std::invalid_argument("calibration report: the result has " + std::to_string(r.ruler_poses.size()) +
                                " ruler poses for " + std::to_string(in.campaign.placements.size()) +
                                " placements: the result of another campaign?");
  }
  for (const RulerObservation& o : in.campaign.ruler) {
    if (o.placement < 0 || o.placement >= static_cast<int>(in.campaign.placements.size())) {
      throw std::invalid_argument("calibration report: a ruler image of placement " + std::to_string(o.placement) +
                                  " which the campaign does not have");
    }
  }
  int identified = 0;
  for (const ParameterEstimate& p : r.parameters) identified += p.identifiable ? 1 : 0;
  if (r.correlation.rows() != identified || r.correlation.cols() != identified) {
    throw std::invalid_argument("calibration report: the correlation matrix is " +
                                std::to_string(r.correlation.rows()) + " x " + std::to_string(r.correlation.cols()) +
                                " for " + std::to_string(identified) + " identified parameters");
  }
}

std::vector<PlacementGeometry> Geometry(const ReportInputs& in) {
  const Kinematics calibrated(in.result.calibrated);
  std::vector<PlacementGeometry> out(in.campaign.placements.size());
  std::vector<double> along_low(out.size(), std::numeric_limits<double>::infinity());
  std::vector<double> along_high(out.size(), -std::numeric_limits<double>::infinity());
  for (size_t p = 0; p < out.size(); ++p) {
    out[p].name = in.campaign.placements[p].name;
    out[p].ruler_pose = in.result.ruler_poses[p];
  }
  for (const RulerObservation& o : in.campaign.ruler) {
    const size_t p = static_cast<size_t>(o.placement);
    out[p].camera_path.push_back(calibrated.Tool(o.q.data()).p);
    const double along = o.graduation * in.campaign.placements[p].pitch_m + o.offset_m[0];
    along_low[p] = std::min(along_low[p], along);
    along_high[p] = std::max(along_high[p], along);
    if (o.step == 0) {
      out[p].reference_q = o.q;
      for (const Frame<double>& f : calibrated.AllFrames(o.q.data())) out[p].joint_origins.push_back(f.p);
    }
  }
  for (size_t p = 0; p < out.size(); ++p) {
    const Frame<double> X = FrameOf(out[p].ruler_pose);
    const double low = std::isfinite(along_low[p]) ? along_low[p] : 0.0;
    const double high = std::isfinite(along_high[p]) ? along_high[p] : 0.0;
    out[p].ruler_ends = {X * Vec3<double>(low, 0.0, 0.0), X * Vec3<double>(high, 0.0, 0.0)};
  }
  return out;
}

// RMS per component over the finite entries; `count` gets how many images had all three.
Components Rms(const std::vector<Components>& values, const std::vector<int>& placement, int which, int* count) {
  Components sum{};
  int n = 0;
  for (size_t k = 0; k < values.size(); ++k) {
    if (which >= 0 && placement[k] != which) continue;
    if (!(std::isfinite(values[k][0]) && std::isfinite(values[k][1]) && std::isfinite(values[k][2]))) continue;
    for (int c = 0; c < 3; ++c) sum[c] += values[k][c] * values[k][c];
    ++n;
  }
  if (count) *count = n;
  Components rms{};
  for (int c = 0; c < 3; ++c) rms[c] = n > 0 ? std::sqrt(sum[c] / n) : std::numeric_limits<double>::quiet_NaN();
  return rms;
}

Residuals MakeResiduals(const ReportInputs& in, const ReportProgress& progress) {
  const Campaign& campaign = in.campaign;
  const Kinematics nominal(in.nominal), calibrated(in.result.calibrated);
  if (progress) progress("report: fitting each ruler's pose to the nominal model (residuals before calibration)");
  std::vector<Frame<double>> before_rulers, after_rulers;
  for (size_t p = 0; p < campaign.placements.size(); ++p) {
    after_rulers.push_back(FrameOf(in.result.ruler_poses[p]));
    // From where the table puts the ruler, not from the solve's pose: "before" must not depend on the solve (the
    // fit has local minima a few micrometres apart, and a start from another solver's pose may find another).
    RigidTransformParameters start = in.result.ruler_poses[p];
    for (const RulerObservation& o : campaign.ruler) {
      if (o.placement == static_cast<int>(p) && o.step == 0) {
        start = RulerPoseFromReferenceImage(nominal, campaign.placements[p], o);
        break;
      }
    }
    before_rulers.push_back(FrameOf(FitRulerPose(nominal, campaign, static_cast<int>(p), start)));
  }
  Residuals out;
  for (const RulerObservation& o : campaign.ruler) {
    const size_t p = static_cast<size_t>(o.placement);
    out.placement.push_back(o.placement);
    out.before_m.push_back(RulerResidual(nominal, campaign.placements[p], o, before_rulers[p]));
    out.after_m.push_back(RulerResidual(calibrated, campaign.placements[p], o, after_rulers[p]));
  }
  for (size_t p = 0; p < campaign.placements.size(); ++p) {
    PlacementResiduals r;
    r.name = campaign.placements[p].name;
    const int which = static_cast<int>(p);
    r.before_rms_m = Rms(out.before_m, out.placement, which, &r.images);
    r.after_rms_m = Rms(out.after_m, out.placement, which, nullptr);
    out.per_placement.push_back(r);
  }
  out.all.name = "all";
  out.all.before_rms_m = Rms(out.before_m, out.placement, -1, &out.all.images);
  out.all.after_rms_m = Rms(out.after_m, out.placement, -1, nullptr);
  return out;
}

// Why a parameter is not identified: the null directions it is part of, or the solver's word on a poor one.
std::string Reason(const CalibrationResult& result, int column, Identification status) {
  const std::string& name = result.parameters[static_cast<size_t>(column)].name;
  if (status == Identification::kPoorlyDetermined) {
    for (const std::string& text : result.poorly_determined) {
      if (text.rfind(name + ":", 0) == 0) return "too poorly determined by these data (" + text + "); held at nominal";
    }
    return "too poorly determined by these data; held at nominal";
  }
  std::string directions;
  for (const NullDirection& d : result.observability.unidentifiable) {
    for (const auto& [c, coefficient] : d.components) {
      if (c != column) continue;
      directions += (directions.empty() ? "" : "; ") + d.name;
      break;
    }
  }
  if (directions.empty()) return "not identifiable from these data; held at nominal";
  return "the data cannot see a change of " + directions + "; held at nominal";
}

std::vector<ParameterRow> Parameters(const ReportInputs& in) {
  const CalibrationResult& result = in.result;
  const std::vector<int>& structural = result.observability.identifiable_columns;
  std::vector<ParameterRow> rows;
  for (size_t k = 0; k < result.parameters.size(); ++k) {
    const ParameterEstimate& p = result.parameters[k];
    ParameterRow row;
    row.name = p.name;
    row.is_length = p.unit == ParameterUnit::kMetre;
    row.nominal = p.nominal;
    row.deviation = p.deviation;
    row.sigma = p.sigma;
    row.half_interval_95 = kInterval95 * p.sigma;
    const int column = static_cast<int>(k);
    if (p.identifiable) {
      row.status = Identification::kIdentified;
    } else {
      const bool in_principle = std::find(structural.begin(), structural.end(), column) != structural.end();
      row.status = in_principle ? Identification::kPoorlyDetermined : Identification::kNotIdentifiable;
      row.reason = Reason(result, column, row.status);
    }
    const auto truth = in.noise_free_deviations.find(p.name);
    if (truth != in.noise_free_deviations.end()) row.noise_free_deviation = truth->second;
    rows.push_back(row);
  }
  return rows;
}

// The validation's configurations again, each model's base moved as the taught work frame moves it: the same
// figures ValidateAccuracy summarises, one per configuration.
ValidationPoses PerPose(const ReportInputs& in) {
  ValidationPoses out;
  if (!in.actual || !in.validation || in.validation->frame_configurations.size() < 3) return out;
  const ValidationReport& v = *in.validation;
  const RobotModel& actual = *in.actual;
  const Kinematics truth(actual);
  const Kinematics nominal(AlignedToWorkFrame(in.nominal, actual, v.frame_configurations));
  const Kinematics calibrated(AlignedToWorkFrame(in.result.calibrated, actual, v.frame_configurations));
  for (const JointVector& q : RandomConfigurations(actual, v.configurations, in.validation_seed)) {
    const Vec3<double> p = truth.Tool(q.data()).p;
    out.nominal_error_m.push_back((nominal.Tool(q.data()).p - p).norm());
    out.calibrated_error_m.push_back((calibrated.Tool(q.data()).p - p).norm());
  }
  return out;
}

}  // namespace

ReportData BuildReportData(const ReportInputs& in, const ReportProgress& progress) {
  Check(in);
  const CalibrationResult& r = in.result;
  ReportData d;
  d.title = in.title;
  d.robot = in.nominal.name;
  d.method = in.method;
  d.placements = static_cast<int>(in.campaign.placements.size());
  d.ruler_images = static_cast<int>(in.campaign.ruler.size());
  d.absolute_measurements = static_cast<int>(in.campaign.absolute.size());
  d.iterations = r.iterations;
  d.initial_cost = r.initial_cost;
  d.final_cost = r.final_cost;
  d.variance_factor = r.variance_factor;
  d.geometry = Geometry(in);
  d.residuals = MakeResiduals(in, progress);
  d.parameters = Parameters(in);
  d.fixed_nuisance = r.fixed_nuisance;
  const Eigen::VectorXd& s = r.observability.singular_values;
  d.spectrum.singular_values.assign(s.data(), s.data() + s.size());
  d.spectrum.cutoff = r.observability.cutoff;
  d.spectrum.rank = r.observability.rank;
  d.spectrum.condition_number = r.observability.condition_number;
  for (const ParameterEstimate& p : r.parameters) {
    if (p.identifiable) d.correlation.names.push_back(p.name);
  }
  d.correlation.matrix = r.correlation;
  d.validation = in.validation;
  if (progress && in.actual && in.validation) progress("report: validation error per configuration");
  d.validation_poses = PerPose(in);
  d.compensation = in.compensation;
  d.checks = in.checks;
  d.repeatability_m = in.validation ? in.validation->repeatability_m : in.nominal.repeatability_m;
  return d;
}

}  // namespace rmc::report

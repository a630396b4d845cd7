// report.json: the report's data, SI units, each key naming its unit (docs/report.md).
#include <cmath>

#include "rmc/report/report_data.h"
#include "rmc/report/validation_json.h"

namespace rmc::report {
namespace {

nlohmann::json Finite(double value) { return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr); }

nlohmann::json Point(const Vec3<double>& p) { return nlohmann::json::array({p.x(), p.y(), p.z()}); }

nlohmann::json Components3(const Components& c) {
  return {{"along_m", Finite(c[0])}, {"across_m", Finite(c[1])}, {"distance_m", Finite(c[2])}};
}

const char* StatusName(Identification status) {
  switch (status) {
    case Identification::kIdentified: return "identified";
    case Identification::kNotIdentifiable: return "not_identifiable";
    case Identification::kPoorlyDetermined: return "poorly_determined";
  }
  return "identified";
}

nlohmann::json GeometryJson(const std::vector<PlacementGeometry>& geometry) {
  nlohmann::json out = nlohmann::json::array();
  for (const PlacementGeometry& g : geometry) {
    nlohmann::json origins = nlohmann::json::array(), path = nlohmann::json::array();
    for (const Vec3<double>& p : g.joint_origins) origins.push_back(Point(p));
    for (const Vec3<double>& p : g.camera_path) path.push_back(Point(p));
    const RigidTransformParameters& t = g.ruler_pose;
    out.push_back({{"name", g.name},
                   {"ruler_pose", {{"x_m", t.x}, {"y_m", t.y}, {"z_m", t.z}, {"roll_rad", t.roll},
                                   {"pitch_rad", t.pitch}, {"yaw_rad", t.yaw}}},
                   {"ruler_ends_m", {Point(g.ruler_ends[0]), Point(g.ruler_ends[1])}},
                   {"reference_q_rad", g.reference_q},
                   {"joint_origins_m", origins},
                   {"camera_path_m", path}});
  }
  return out;
}

nlohmann::json ResidualsJson(const Residuals& r) {
  nlohmann::json per_placement = nlohmann::json::array();
  for (const PlacementResiduals& p : r.per_placement) {
    per_placement.push_back({{"name", p.name}, {"images", p.images}, {"before_rms", Components3(p.before_rms_m)},
                             {"after_rms", Components3(p.after_rms_m)}});
  }
  auto list = [](const std::vector<Components>& values) {
    nlohmann::json out = nlohmann::json::array();
    for (const Components& c : values) out.push_back({Finite(c[0]), Finite(c[1]), Finite(c[2])});
    return out;
  };
  return {{"definition",
           "measured - predicted offset (along, across, distance) of every ruler image; before: nominal model, each "
           "ruler pose fitted to it; after: calibrated model, the solve's ruler poses"},
          {"per_placement", per_placement},
          {"all", {{"images", r.all.images}, {"before_rms", Components3(r.all.before_rms_m)},
                   {"after_rms", Components3(r.all.after_rms_m)}}},
          {"image_placement", r.placement},
          {"before_m", list(r.before_m)},
          {"after_m", list(r.after_m)}};
}

nlohmann::json ParametersJson(const std::vector<ParameterRow>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const ParameterRow& p : rows) {
    const std::string unit = p.is_length ? "m" : "rad";
    nlohmann::json j = {{"name", p.name},
                        {"unit", unit},
                        {"nominal", p.nominal},
                        {"deviation", p.deviation},
                        {"sigma", p.sigma},
                        {"interval_95", {p.deviation - p.half_interval_95, p.deviation + p.half_interval_95}},
                        {"status", StatusName(p.status)},
                        {"reason", p.reason}};
    j["noise_free_deviation"] = p.noise_free_deviation ? nlohmann::json(*p.noise_free_deviation) : nullptr;
    out.push_back(j);
  }
  return out;
}

// rmc-solve's validation figures, and the error at every configuration.
nlohmann::json ValidationWithPoses(const ReportData& d) {
  if (!d.validation) return nullptr;
  nlohmann::json j = ValidationJson(*d.validation);
  j["per_pose_alignment"] = GaugeAlignmentName(GaugeAlignment::kTaughtWorkFrame);
  j["per_pose_nominal_error_m"] = d.validation_poses.nominal_error_m;
  j["per_pose_calibrated_error_m"] = d.validation_poses.calibrated_error_m;
  if (d.compensation) j["compensation"] = CompensationJson(*d.compensation);
  return j;
}

}  // namespace

nlohmann::json ReportJson(const ReportData& d) {
  nlohmann::json j;
  j["schema"] = "rmc-report/1";
  j["title"] = d.title;
  j["robot"] = d.robot;
  j["method"] = d.method;
  j["solve"] = {{"placements", d.placements},         {"ruler_images", d.ruler_images},
                {"absolute_measurements", d.absolute_measurements}, {"iterations", d.iterations},
                {"initial_cost", d.initial_cost},     {"final_cost", d.final_cost},
                {"variance_factor", d.variance_factor}};
  j["placements"] = GeometryJson(d.geometry);
  if (d.checks) {
    j["checks"] = {{"warnings", d.checks->warnings},
                   {"not_better_than_nominal", d.checks->not_better_than_nominal},
                   {"variance_test", VarianceTestJson(d.checks->variance_test)},
                   {"outliers", OutliersJson(*d.checks, {})},
                   {"uncontrolled", UncontrolledJson(*d.checks)},
                   {"predicted_accuracy", d.checks->predicted ? PredictedAccuracyJson(*d.checks->predicted)
                                                               : nlohmann::json(nullptr)}};
  }
  j["residuals"] = ResidualsJson(d.residuals);
  j["parameters"] = ParametersJson(d.parameters);
  j["fixed_nuisance"] = d.fixed_nuisance;
  j["singular_values"] = {{"values", d.spectrum.singular_values},
                          {"cutoff", d.spectrum.cutoff},
                          {"rank", d.spectrum.rank},
                          {"condition_number", Finite(d.spectrum.condition_number)}};
  nlohmann::json matrix = nlohmann::json::array();
  for (Eigen::Index r = 0; r < d.correlation.matrix.rows(); ++r) {
    nlohmann::json line = nlohmann::json::array();
    for (Eigen::Index c = 0; c < d.correlation.matrix.cols(); ++c) line.push_back(Finite(d.correlation.matrix(r, c)));
    matrix.push_back(line);
  }
  j["correlation"] = {{"parameters", d.correlation.names}, {"matrix", matrix}};
  j["validation"] = ValidationWithPoses(d);
  j["repeatability_m"] = d.repeatability_m;
  return j;
}

}  // namespace rmc::report

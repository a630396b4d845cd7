#include "rmc/report/validation_json.h"

namespace rmc::report {
namespace {

nlohmann::json Figures(const AccuracyFigures& f) { return {{"rms_m", f.rms_m}, {"max_m", f.max_m}}; }

}  // namespace

nlohmann::json ValidationJson(const ValidationReport& v) {
  nlohmann::json by_alignment = nlohmann::json::array();
  for (const AlignedAccuracy& a : v.by_alignment) {
    by_alignment.push_back({{"alignment", GaugeAlignmentName(a.alignment)},
                            {"nominal", Figures(a.nominal)},
                            {"calibrated", Figures(a.calibrated)}});
  }
  nlohmann::json frame = nlohmann::json::array();
  for (const JointVector& q : v.frame_configurations) frame.push_back(q);
  return {{"configurations", v.configurations},
          {"alignment", GaugeAlignmentName(v.alignment)},
          {"nominal", Figures(v.nominal)},
          {"calibrated", Figures(v.calibrated)},
          {"by_alignment", by_alignment},
          {"frame_configurations_rad", frame},
          {"repeatability_m", v.repeatability_m}};
}

nlohmann::json CompensationJson(const CompensationReport& c) {
  return {{"targets", c.targets},
          {"reached", c.reached},
          {"uncompensated", Figures(c.uncompensated)},
          {"compensated", Figures(c.compensated)}};
}

}  // namespace rmc::report

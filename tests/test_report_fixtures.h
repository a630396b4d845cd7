// The report tests' small solve: the A465 with the lab's camera, three ruler placements with pivot turns, noisy
// measurements, a Ceres solve and its validation against the true robot; what rmc-solve --report starts from.
// (Not test_*.cc: tests/CMakeLists.txt builds each of those as a program.)
#pragma once

#include <string>
#include <vector>

#include "campaign_fixtures.h"
#include "rmc/core/campaign_file.h"
#include "rmc/core/campaign_simulation.h"
#include "rmc/core/ceres_calibration.h"
#include "rmc/core/deviations.h"
#include "rmc/report/calibration_report.h"
#include "robot_fixtures.h"

namespace rmc::testing {

// The inputs of a report of a simulated campaign (seeded: the same every run); *truth, if given, gets the
// simulation's truth, as rmc-sim would write it.
inline report::ReportInputs SmallReportInputs(bool noisy = true, CampaignTruth* truth = nullptr) {
  report::ReportInputs in;
  in.nominal = WithCamera(LoadConfigRobot("crs_a465"));
  in.nominal.tool_is_parameter = true;
  const std::vector<Deviation> deviations = RandomDeviations(in.nominal, {1e-4, 1e-4}, 5);
  RobotModel actual = ApplyDeviations(in.nominal, deviations);
  SimulationOptions simulation;
  simulation.seed = 1005;
  simulation.teach_posture = A465TeachPosture();
  if (noisy) {
    simulation.noise.offset_xy_m = 10e-6;
    simulation.noise.offset_z_m = 10e-6;
    simulation.noise.joint_repeatability_rad = 2.5e-5;
  }
  const SimulatedCampaign simulated = SimulateRulerCampaign(in.nominal, actual, A465Placements(3, true), simulation);
  in.campaign = simulated.campaign;
  if (truth != nullptr) *truth = {in.nominal.name, deviations, simulated.true_ruler_poses};
  in.result = CalibrateWithCeres(in.nominal, in.campaign);
  in.title = "report test";
  ValidationOptions validation;
  validation.configurations = 200;
  for (const RulerObservation& o : in.campaign.ruler) {
    if (o.step == 0) validation.frame_configurations.push_back(o.q);
  }
  in.validation = ValidateAccuracy(in.nominal, in.result.calibrated, actual, validation);
  in.validation_seed = validation.seed;
  in.actual = actual;
  return in;
}

// Single quotes for the shell: every path of a command goes through here.
inline std::string ShellQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// How often `what` occurs in `text`.
inline int CountOccurrences(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace rmc::testing

// The Ceres identification of simulated A465 ruler campaigns, one core. Results: docs/performance.md.
//   BM_CeresRelative/P/S/T: P placements of S steps each (constant camera orientation along each line, the camera's
//   roll differing between placements), noise 10 um and joint repeatability 2.5e-5 rad; T = 1: each line ends with
//   eight pivot turns of the camera about its middle graduation (the design docs/experiment-design.md recommends),
//   T = 0: the paper's lines alone, at constant orientation (ill-conditioned: many parameters poorly determined).
//   BM_Lab16/C: the lab's 16-placement plan (config/campaigns/a465_lab_16.yaml, seed 1003); C = 0: the solve alone as
//   it was before the checks (least squares with the practical-identifiability cut, no prior); C = 1: the solve with
//   its checks (MAP prior, robust first pass, data snooping with redundancy numbers, predicted accuracy).
#include <cmath>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "rmc/core/campaign_plan.h"
#include "rmc/core/campaign_simulation.h"
#include "rmc/core/ceres_calibration.h"
#include "rmc/core/deviations.h"
#include "rmc/core/outlier_detection.h"
#include "rmc/core/predicted_accuracy.h"
#include "rmc/core/robot_file.h"

namespace rmc {
namespace {

struct Problem {
  RobotModel nominal;
  Campaign campaign;
};

// Placements on chords 450 mm from the base, headings spread over 2 rad, a 600 mm line split into `steps` steps.
Problem MakeProblem(int placements, int steps, bool pivot_turns) {
  Problem problem;
  problem.nominal = LoadRobotFile(std::string(RMC_SOURCE_DIR) + "/config/robots/crs_a465.yaml");
  problem.nominal.tool = {0.020, 0.010, 0.150, 0.0, 0.0, 0.0};
  const RobotModel actual = ApplyDeviations(problem.nominal, RandomDeviations(problem.nominal, {1e-4, 1e-4}, 5));
  std::vector<RulerPlacement> plan;
  for (int i = 0; i < placements; ++i) {
    const double heading = placements == 1 ? -0.6 : -1.6 + 2.0 * i / (placements - 1);
    const double c = std::cos(heading), s = std::sin(heading);
    RulerPlacement p;
    p.name = "p" + std::to_string(i + 1);
    p.nominal_pose = {c * -0.3 - s * 0.45, s * -0.3 + c * 0.45, 0.10 + 0.04 * (i % 3), 0.0, 0.0, heading};
    p.steps = steps;
    p.pitch_m = 0.6 / steps;
    p.step_m = {p.pitch_m, 0.0, 0.0};
    p.camera_roll_rad = 0.3 * (i % 5);
    if (pivot_turns) {
      p.pivot_step = steps / 2;
      p.pivot_turns_rad = {{0.7, 0.0, 0.0},  {-0.7, 0.0, 0.0}, {1.2, 0.0, 0.0},  {0.0, 0.15, 0.0},
                           {0.0, -0.15, 0.0}, {0.0, 0.0, 0.15}, {0.0, 0.0, -0.15}, {0.7, 0.1, -0.1}};
    }
    plan.push_back(p);
  }
  SimulationOptions options;
  options.seed = 9;
  options.teach_posture = {0.0, 0.3, 1.2, 0.0, 1.0, 0.0};
  options.noise.offset_xy_m = options.noise.offset_z_m = 10e-6;
  options.noise.joint_repeatability_rad = 2.5e-5;
  problem.campaign = SimulateRulerCampaign(problem.nominal, actual, plan, options).campaign;
  return problem;
}

void BM_CeresRelative(benchmark::State& state) {
  const Problem problem =
      MakeProblem(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), state.range(2) != 0);
  int iterations = 0;
  for (auto _ : state) {
    const CalibrationResult result = CalibrateWithCeres(problem.nominal, problem.campaign);
    if (!result.success) state.SkipWithError(result.message.c_str());
    iterations = result.iterations;
    benchmark::DoNotOptimize(result.final_cost);
  }
  state.counters["images"] = static_cast<double>(problem.campaign.ruler.size());
  state.counters["solver_iterations"] = iterations;
  state.SetComplexityN(static_cast<int64_t>(problem.campaign.ruler.size()));
}
BENCHMARK(BM_CeresRelative)
    ->Args({3, 80, 1})
    ->Args({10, 100, 1})
    ->Args({30, 100, 1})
    ->Args({100, 100, 1})
    ->Args({3, 80, 0})
    ->Args({10, 100, 0})
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

void BM_Lab16(benchmark::State& state) {
  const CampaignPlan plan = LoadCampaignPlan(std::string(RMC_SOURCE_DIR) + "/config/campaigns/a465_lab_16.yaml");
  const Campaign campaign = SimulateRulerCampaign(plan.nominal, plan.actual, plan.placements, plan.simulation).campaign;
  const bool checks = state.range(0) != 0;
  int solves = 1;
  for (auto _ : state) {
    if (checks) {
      const CheckedCalibration checked = CalibrateWithOutlierDetection(plan.nominal, campaign);
      if (!checked.result.success) state.SkipWithError(checked.result.message.c_str());
      std::vector<int> candidates;
      for (const ParameterEstimate& p : checked.result.parameters) candidates.push_back(p.index);
      const PredictedAccuracy predicted = PredictAccuracy(plan.nominal, candidates, checked.result.error_covariance,
                                                          WorkFrameConfigurations(checked.cleaned));
      solves = checked.solves;
      benchmark::DoNotOptimize(predicted.calibrated.rms_m);
    } else {
      CalibrationOptions options;
      options.geometry_prior = false;
      const CalibrationResult result = CalibrateWithCeres(plan.nominal, campaign, options);
      if (!result.success) state.SkipWithError(result.message.c_str());
      benchmark::DoNotOptimize(result.final_cost);
    }
  }
  state.counters["images"] = static_cast<double>(campaign.ruler.size());
  state.counters["solves"] = solves;
}
BENCHMARK(BM_Lab16)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rmc

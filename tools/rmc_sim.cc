// rmc-sim: simulates the ruler campaign of a campaign plan (docs/plan-format.md) and writes its campaign file and
// its truth file (docs/formats.md), ready for rmc-solve.
// Exit codes: 0 done, 1 failure (a placement the robot cannot reach, a file that cannot be written), 2 bad input.
// Output: docs/cli.md.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "finite_output.h"
#include "library_logs.h"
#include "rmc/core/campaign_file.h"
#include "rmc/core/campaign_plan.h"
#include "rmc/core/campaign_simulation.h"
#include "rmc/core/parameters.h"
#include "rmc/core/robot_file.h"

namespace rmc {
namespace {

constexpr double kPi = 3.14159265358979323846;
using cli::BadInput;

struct Options {
  std::string plan_path;
  std::string campaign_path;
  std::string truth_path;
  std::string nominal_path;  // optional
  bool has_seed = false;
  std::uint64_t seed = 0;
  bool json = false;
};

int Images(const RulerPlacement& p) { return 1 + p.steps + static_cast<int>(p.pivot_turns_rad.size()); }

// No output may name an input (the plan, its robot file, its deviation table) or another output.
void CheckOutputsApart(const Options& options, const CampaignPlan& plan) {
  cli::RequireOutputsApart({{"the plan", options.plan_path},
                            {"the plan's robot file", plan.robot_path},
                            {"the plan's deviation table", plan.deviation_table_path}},
                           {{"--out", options.campaign_path},
                            {"--truth", options.truth_path},
                            {"--nominal-robot", options.nominal_path}});
}

// Writes every output, each atomically; when one fails, the ones this run already wrote are removed, so that a
// campaign file is never left without the truth it was simulated with.
void WriteOutputs(const Options& options, const CampaignPlan& plan, const SimulatedCampaign& simulated,
                  const CampaignTruth& truth) {
  std::vector<std::string> written;
  try {
    SaveCampaignFile(simulated.campaign, options.campaign_path);
    written.push_back(options.campaign_path);
    SaveTruthFile(truth, options.truth_path);
    written.push_back(options.truth_path);
    if (!options.nominal_path.empty()) {
      RobotModel nominal = plan.nominal;
      nominal.sources["plan"] = "The robot file " + plan.robot_path + " with the tool of the campaign plan " +
                                options.plan_path + " (written by rmc-sim).";
      SaveRobotFile(nominal, options.nominal_path);
    }
  } catch (const std::exception&) {
    for (const std::string& path : written) std::remove(path.c_str());
    throw;
  }
}

nlohmann::json SummaryJson(const Options& options, const CampaignPlan& plan, const SimulatedCampaign& simulated) {
  const RobotModel& nominal = plan.nominal;
  const NoiseModel& noise = plan.simulation.noise;
  nlohmann::json j;
  j["plan"] = options.plan_path;
  j["robot"] = nominal.name;
  j["robot_file"] = plan.robot_path;
  j["tool"] = {{"x_m", nominal.tool.x},       {"y_m", nominal.tool.y},         {"z_m", nominal.tool.z},
               {"roll_rad", nominal.tool.roll}, {"pitch_rad", nominal.tool.pitch}, {"yaw_rad", nominal.tool.yaw},
               {"identify", nominal.tool_is_parameter}};
  j["deviations"] = {{"source", plan.deviation_source}, {"count", plan.deviations.size()}};
  j["noise"] = {{"offset_xy_m", noise.offset_xy_m},
                {"offset_z_m", noise.offset_z_m},
                {"joint_repeatability_rad", noise.joint_repeatability_rad}};
  j["simulation"] = {{"seed", plan.simulation.seed},
                     {"placement_position_error_m", plan.simulation.placement_position_error_m},
                     {"placement_angle_error_rad", plan.simulation.placement_angle_error_rad}};
  j["placements"] = nlohmann::json::array();
  for (size_t p = 0; p < plan.placements.size(); ++p) {
    const RulerPlacement& placement = plan.placements[p];
    j["placements"].push_back({{"index", p + 1},
                               {"name", placement.name},
                               {"steps", placement.steps},
                               {"pivot_turns", placement.pivot_turns_rad.size()},
                               {"images", Images(placement)}});
  }
  j["images"] = simulated.campaign.ruler.size();
  j["files"] = {{"campaign", options.campaign_path},
                {"truth", options.truth_path},
                {"nominal_robot",
                 options.nominal_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(options.nominal_path)}};
  return j;
}

void PrintSummary(const Options& options, const CampaignPlan& plan, const SimulatedCampaign& simulated) {
  const RobotModel& nominal = plan.nominal;
  const NoiseModel& noise = plan.simulation.noise;
  const RigidTransformParameters& tool = nominal.tool;
  std::printf("plan %s: robot %s (%s)\n", options.plan_path.c_str(), nominal.name.c_str(), plan.robot_path.c_str());
  std::printf("tool [mm, deg]: %.3f %.3f %.3f  roll/pitch/yaw %.4f %.4f %.4f  (%s)\n", tool.x * 1e3, tool.y * 1e3,
              tool.z * 1e3, tool.roll * 180.0 / kPi, tool.pitch * 180.0 / kPi, tool.yaw * 180.0 / kPi,
              nominal.tool_is_parameter ? "identified" : "not identified");
  std::printf("deviations: %zu values, %s\n", plan.deviations.size(), plan.deviation_source.c_str());
  std::printf("noise (1 sigma): image offsets %.2f um, displacement sensor %.2f um, joint repeatability %.2f urad\n",
              noise.offset_xy_m * 1e6, noise.offset_z_m * 1e6, noise.joint_repeatability_rad * 1e6);
  std::printf("simulation seed %llu; ruler placement errors (1 sigma) %.3f mm, %.3f mrad\n",
              static_cast<unsigned long long>(plan.simulation.seed), plan.simulation.placement_position_error_m * 1e3,
              plan.simulation.placement_angle_error_rad * 1e3);
  std::printf("\n   #  %-16s %6s %8s %12s %7s\n", "placement", "steps", "step mm", "pivot turns", "images");
  for (size_t p = 0; p < plan.placements.size(); ++p) {
    const RulerPlacement& placement = plan.placements[p];
    const std::array<double, 3>& s = placement.step_m;
    const double step = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    std::printf("  %2zu  %-16s %6d %8.3f %12zu %7d\n", p + 1, placement.name.c_str(), placement.steps, step * 1e3,
                placement.pivot_turns_rad.size(), Images(placement));
  }
  std::printf("  total: %zu placements, %zu images\n\n", plan.placements.size(), simulated.campaign.ruler.size());
  std::printf("wrote %s (campaign), %s (truth: %zu deviations, %zu ruler poses)", options.campaign_path.c_str(),
              options.truth_path.c_str(), plan.deviations.size(), simulated.true_ruler_poses.size());
  if (!options.nominal_path.empty()) std::printf(", %s (nominal robot)", options.nominal_path.c_str());
  std::printf("\n");
}

int Run(const Options& options) {
  CampaignPlan plan;
  try {
    plan = LoadCampaignPlan(options.plan_path);
  } catch (const CampaignPlanError& e) {
    throw BadInput(e.what());
  }
  CheckOutputsApart(options, plan);
  if (options.has_seed) plan.simulation.seed = options.seed;
  SimulatedCampaign simulated;
  try {
    simulated = SimulateRulerCampaign(plan.nominal, plan.actual, plan.placements, plan.simulation);
  } catch (const std::invalid_argument& e) {
    // The simulator's own refusal of its input (a robot its inverse kinematics cannot handle, say).
    throw BadInput(options.plan_path + ": " + e.what());
  } catch (const std::runtime_error& e) {
    std::cerr << "rmc-sim: " << options.plan_path << ": " << e.what() << "\n";
    return cli::kExitFailure;
  }
  CampaignTruth truth;
  truth.robot_name = simulated.campaign.robot_name;
  truth.deviations = plan.deviations;
  truth.ruler_poses = simulated.true_ruler_poses;
  try {
    WriteOutputs(options, plan, simulated, truth);
  } catch (const std::exception& e) {
    std::cerr << "rmc-sim: " << e.what() << "\n";
    return cli::kExitFailure;
  }
  if (options.json) {
    const nlohmann::json j = SummaryJson(options, plan, simulated);
    cli::RequireFinite(j, "rmc-sim");
    std::cout << j.dump(2) << "\n";
  } else {
    PrintSummary(options, plan, simulated);
  }
  return 0;
}

int Main(int argc, char** argv) {
  cli::RouteLibraryLogs("rmc-sim");  // before any library can log
  CLI::App app{"rmc-sim: simulates the ruler campaign of a campaign plan (docs/plan-format.md) and writes the "
               "campaign and truth files (docs/formats.md). Exit codes: 0 done, 1 failure (unreachable placement, "
               "unwritable file), 2 bad input."};
  Options options;
  app.add_option("plan", options.plan_path, "campaign plan (config/campaigns/*.yaml)")->required();
  app.add_option("--out", options.campaign_path, "campaign file to write (CSV)")->required();
  app.add_option("--truth", options.truth_path, "truth file to write: deviations and true ruler poses (CSV)")
      ->required();
  app.add_option("--nominal-robot", options.nominal_path,
                 "also write the nominal robot file the simulation used (the plan's robot with its tool): the "
                 "--robot that rmc-solve needs");
  CLI::Option* seed =
      app.add_option("--seed", options.seed, "simulation seed (noise and placement errors), replacing the plan's");
  app.add_flag("--json", options.json, "JSON summary (docs/cli.md)");
  if (const std::optional<int> exit_code = cli::Parse(app, "rmc-sim", argc, argv)) return *exit_code;
  options.has_seed = seed->count() > 0;
  return cli::RunReporting("rmc-sim", [&] { return Run(options); });
}

}  // namespace
}  // namespace rmc

int main(int argc, char** argv) { return rmc::Main(argc, argv); }

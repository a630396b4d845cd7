// rmc-design: the experiment-design planner. From a campaign plan whose placements are the ruler positions on the
// table, it makes candidate placements (camera rolls, tilts, pivot steps and turn sets, lines along the ruler and
// "rise" lines along its normal), simulates each on the nominal robot to see whether it can be performed, and picks
// the ones that maximise an observability index (core/include/rmc/core/experiment_design.h); it writes the chosen
// placements as a new plan, ready for rmc-sim or the lab.
// Exit codes: 0 done, 1 failure (no feasible candidate, a file that cannot be written), 2 bad input.
// Output: docs/cli.md; the method: docs/experiment-design.md.
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "finite_output.h"
#include "library_logs.h"
#include "rmc/core/campaign_plan.h"
#include "rmc/core/experiment_design.h"

namespace rmc {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadPerDeg = kPi / 180.0;
using cli::BadInput;

struct Options {
  std::string plan_path;
  std::string out_path;
  int choose = 0;
  std::string objective = "d-optimal";
  std::vector<double> camera_rolls_deg = {0.0};
  std::vector<double> tilts_deg = {0.0};
  std::vector<int> pivot_steps;          // empty: each placement's own
  std::vector<double> pivot_tilts_deg;   // empty: each placement's own turns
  int rise_steps = 0;                    // 0: no rise lines
  double rise_step_mm = 2.0;
  int validation = 300;
  bool json = false;
  bool progress = false;
};

// The turn set of a pivot with tilts of `tilt` rad: three rolls about the optical axis, the four tilts, two mixed.
std::vector<std::array<double, 3>> StandardTurns(double tilt) {
  return {{0.7, 0.0, 0.0},         {-0.7, 0.0, 0.0},       {1.2, 0.0, 0.0},
          {0.0, tilt, 0.0},        {0.0, -tilt, 0.0},      {0.0, 0.0, tilt},
          {0.0, 0.0, -tilt},       {0.7, 0.7 * tilt, -0.7 * tilt}, {-0.7, -0.7 * tilt, 0.7 * tilt}};
}

// `text` with every decimal number ("6.2499", "-1.5e-3") replaced by "...". (No std::regex: GCC 12 warns inside
// <regex> in the sanitizer build, and warnings are errors.)
std::string WithoutDecimals(const std::string& text) {
  std::string out;
  size_t i = 0;
  while (i < text.size()) {
    size_t j = i;
    if (j < text.size() && (text[j] == '-' || text[j] == '+')) ++j;
    const size_t digits = j;
    while (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j]))) ++j;
    if (j > digits && j + 1 < text.size() && text[j] == '.' && std::isdigit(static_cast<unsigned char>(text[j + 1]))) {
      ++j;
      while (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j]))) ++j;
      if (j < text.size() && text[j] == 'e') {
        size_t k = j + 1;
        if (k < text.size() && (text[k] == '-' || text[k] == '+')) ++k;
        if (k < text.size() && std::isdigit(static_cast<unsigned char>(text[k]))) {
          j = k;
          while (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j]))) ++j;
        }
      }
      out += "...";
      i = j;
    } else {
      out += text[i];
      ++i;
    }
  }
  return out;
}

std::string Label(double value) {
  std::ostringstream s;
  s << value;
  return s.str();
}

// Every combination of the variations, for every placement of the plan.
std::vector<RulerPlacement> MakeCandidates(const CampaignPlan& plan, const Options& options) {
  std::vector<std::array<double, 2>> tilts;
  for (double t : options.tilts_deg) {
    if (t == 0.0) {
      tilts.push_back({0.0, 0.0});
    } else {
      const double r = t * kRadPerDeg;
      tilts.insert(tilts.end(), {{r, 0.0}, {-r, 0.0}, {0.0, r}, {0.0, -r}});
    }
  }
  std::vector<RulerPlacement> out;
  for (const RulerPlacement& base : plan.placements) {
    const std::vector<int> pivot_steps = options.pivot_steps.empty() ? std::vector<int>{base.pivot_step}
                                                                     : options.pivot_steps;
    std::vector<std::pair<std::string, std::vector<std::array<double, 3>>>> turn_sets;
    if (options.pivot_tilts_deg.empty()) {
      turn_sets.push_back({"", base.pivot_turns_rad});
    } else {
      for (double a : options.pivot_tilts_deg) turn_sets.push_back({"/turns" + Label(a), StandardTurns(a * kRadPerDeg)});
    }
    for (double roll_deg : options.camera_rolls_deg) {
      for (const std::array<double, 2>& tilt : tilts) {
        for (const auto& [turns_label, turns] : turn_sets) {
          RulerPlacement p = base;
          p.camera_roll_rad = base.camera_roll_rad + roll_deg * kRadPerDeg;
          p.camera_tilt_x_rad = tilt[0];
          p.camera_tilt_y_rad = tilt[1];
          p.pivot_turns_rad = turns;
          const std::string name = base.name + "/roll" + Label(roll_deg) + "/tilt" + Label(tilt[0] / kRadPerDeg) +
                                   "x" + Label(tilt[1] / kRadPerDeg) + "y" + turns_label;
          for (int step : pivot_steps) {
            if (step < 0 || step > base.steps) continue;
            RulerPlacement line = p;
            line.pivot_step = step;
            line.name = name + "/pivot" + std::to_string(step);
            out.push_back(line);
          }
          if (options.rise_steps > 0) {
            // A line along the ruler's normal: the standoff changes, which shows the camera's tilt and the tool's
            // position along its axis (docs/experiment-design.md).
            RulerPlacement rise = p;
            rise.steps = options.rise_steps;
            rise.step_m = {0.0, 0.0, options.rise_step_mm * 1e-3};
            rise.pivot_step = 0;
            rise.name = name + "/rise";
            out.push_back(rise);
          }
        }
      }
    }
  }
  return out;
}

void CheckOptions(const Options& options) {
  if (options.choose < 1) throw BadInput("--choose must be at least 1");
  if (options.objective != "d-optimal" && options.objective != "accuracy") {
    throw BadInput("--objective must be d-optimal or accuracy, not '" + options.objective + "'");
  }
  if (options.rise_steps < 0) throw BadInput("--rise-steps must be 0 or more");
  if (!(options.rise_step_mm > 0.0)) throw BadInput("--rise-step-mm must be positive");
  if (options.validation < 1) throw BadInput("--validation must be at least 1");
  for (int step : options.pivot_steps) {
    if (step < 0) throw BadInput("--pivot-steps: " + std::to_string(step) + " is not a step of a line");
  }
  // An output that cannot be written is better found before the candidates are simulated than after.
  if (!options.out_path.empty()) {
    std::filesystem::path folder = std::filesystem::path(options.out_path).parent_path();
    if (folder.empty()) folder = ".";
    std::error_code error;
    if (!std::filesystem::is_directory(folder, error)) {
      throw BadInput("--out " + options.out_path + ": the folder '" + folder.string() + "' does not exist");
    }
    if (std::filesystem::is_directory(options.out_path, error)) throw BadInput("--out " + options.out_path + ": is a folder");
  }
  for (const std::vector<double>* list : {&options.camera_rolls_deg, &options.tilts_deg, &options.pivot_tilts_deg}) {
    for (double v : *list) {
      if (!std::isfinite(v)) throw BadInput("a variation angle is not a finite number");
    }
  }
}

int Run(const Options& options) {
  CheckOptions(options);
  CampaignPlan plan;
  try {
    plan = LoadCampaignPlan(options.plan_path);
  } catch (const CampaignPlanError& e) {
    throw BadInput(e.what());
  }
  cli::RequireOutputsApart({{"the plan", options.plan_path},
                            {"the plan's robot file", plan.robot_path},
                            {"the plan's deviation table", plan.deviation_table_path}},
                           {{"--out", options.out_path}});
  DesignOptions design;
  design.simulation = plan.simulation;
  design.validation_configurations = options.validation;
  const DesignEvaluator evaluator(plan.nominal, design);
  const int n = static_cast<int>(evaluator.parameter_indices().size());

  // The plan as it is, for comparison.
  Eigen::MatrixXd as_is = Eigen::MatrixXd::Zero(n, n);
  int as_is_feasible = 0;
  for (const RulerPlacement& p : plan.placements) {
    const CandidateInformation c = evaluator.Evaluate(p);
    if (c.feasible) {
      as_is += c.information;
      ++as_is_feasible;
    }
  }
  const DesignFigures as_is_figures = evaluator.Figures(as_is);

  const std::vector<RulerPlacement> placements = MakeCandidates(plan, options);
  std::vector<CandidateInformation> candidates;
  std::map<std::string, int> reasons;
  for (size_t k = 0; k < placements.size(); ++k) {
    candidates.push_back(evaluator.Evaluate(placements[k]));
    if (!candidates.back().feasible) {
      // "placement 1 ('x'), step 12: the commanded pose cannot be reached: ..." -> what follows the step.
      // and with the numbers left out, so that one kind of reason is one line.
      const std::string& why = candidates.back().problem;
      const size_t colon = why.find(": ");
      const std::string reason = colon == std::string::npos ? why : why.substr(colon + 2);
      ++reasons[WithoutDecimals(reason)];
    }
    if (options.progress && (k + 1) % 50 == 0) {
      std::fprintf(stderr, "\rrmc-design: simulated %zu of %zu candidates", k + 1, placements.size());
    }
  }
  if (options.progress) std::fprintf(stderr, "\n");
  int feasible = 0;
  for (const CandidateInformation& c : candidates) feasible += c.feasible ? 1 : 0;
  if (feasible == 0) {
    std::cerr << "rmc-design: " << options.plan_path << ": none of the " << candidates.size()
              << " candidate placements can be performed by the robot\n";
    return cli::kExitFailure;
  }
  const DesignObjective objective =
      options.objective == "accuracy" ? DesignObjective::kPredictedAccuracy : DesignObjective::kDOptimality;
  const PlacementChoice choice = ChoosePlacements(evaluator, candidates, options.choose, objective);

  std::vector<RulerPlacement> chosen;
  for (int k : choice.chosen) chosen.push_back(candidates[k].placement);
  std::ostringstream comment;
  comment << "Written by rmc-design from " << options.plan_path << ": " << chosen.size() << " of " << feasible
          << " feasible candidate placements (" << candidates.size() << " made), chosen by the " << options.objective
          << " objective.\nPredicted validation RMS (tool position, rigid motion removed): "
          << as_is_figures.predicted_rms_m * 1e6 << " um for the source plan, "
          << choice.figures.back().predicted_rms_m * 1e6 << " um for this one (docs/experiment-design.md).";
  nlohmann::json j;
  {
    j["plan"] = options.plan_path;
    j["objective"] = options.objective;
    j["candidates"] = candidates.size();
    j["feasible"] = feasible;
    j["infeasible_reasons"] = reasons;
    j["source_plan"] = {{"placements", plan.placements.size()},
                        {"feasible", as_is_feasible},
                        {"rank", as_is_figures.rank},
                        {"d_optimality", as_is_figures.d_optimality},
                        {"predicted_rms_m", as_is_figures.predicted_rms_m}};
    j["chosen"] = nlohmann::json::array();
    for (size_t i = 0; i < choice.chosen.size(); ++i) {
      const CandidateInformation& c = candidates[choice.chosen[i]];
      j["chosen"].push_back({{"name", c.placement.name},
                             {"images", c.images},
                             {"rank", choice.figures[i].rank},
                             {"d_optimality", choice.figures[i].d_optimality},
                             {"predicted_rms_m", choice.figures[i].predicted_rms_m}});
    }
    nlohmann::json sigma;
    for (int k = 0; k < n; ++k) sigma[evaluator.parameter_names()[k]] = choice.figures.back().predicted_sigma[k];
    j["predicted_sigma"] = sigma;
    j["out"] = options.out_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(options.out_path);
  }
  // Every number printed below, in whichever form, is one of these; checked before the plan is written.
  cli::RequireFinite(j, "rmc-design");
  if (!options.out_path.empty()) SavePlanWithPlacements(options.plan_path, chosen, comment.str(), options.out_path);
  if (options.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("plan %s: robot %s, %zu placements\n", options.plan_path.c_str(), plan.nominal.name.c_str(),
              plan.placements.size());
  std::printf("source plan: %d feasible placements, rank %d, D-optimality %.3f, predicted RMS %.1f um\n",
              as_is_feasible, as_is_figures.rank, as_is_figures.d_optimality, as_is_figures.predicted_rms_m * 1e6);
  std::printf("candidates: %zu made, %d feasible\n", candidates.size(), feasible);
  for (const auto& [why, count] : reasons) std::printf("  %5d infeasible: %s\n", count, why.c_str());
  std::printf("\nchosen by the %s objective (predicted RMS: validation tool position error, rigid motion removed)\n",
              options.objective.c_str());
  std::printf("   #  %-48s %6s %5s %8s %12s\n", "placement", "images", "rank", "D-opt", "pred. RMS um");
  for (size_t i = 0; i < choice.chosen.size(); ++i) {
    const CandidateInformation& c = candidates[choice.chosen[i]];
    std::printf("  %2zu  %-48s %6d %5d %8.3f %12.1f\n", i + 1, c.placement.name.c_str(), c.images,
                choice.figures[i].rank, choice.figures[i].d_optimality, choice.figures[i].predicted_rms_m * 1e6);
  }
  std::printf("\npredicted standard deviations (the plausible deviation where the data see nothing):\n");
  for (int k = 0; k < n; ++k) {
    const bool length = evaluator.parameter_units()[k] == ParameterUnit::kMetre;
    std::printf("  %-12s %10.2f %s\n", evaluator.parameter_names()[k].c_str(),
                choice.figures.back().predicted_sigma[k] * 1e6, length ? "um" : "urad");
  }
  if (!options.out_path.empty()) std::printf("\nwrote the plan to %s\n", options.out_path.c_str());
  return 0;
}

int Main(int argc, char** argv) {
  cli::RouteLibraryLogs("rmc-design");  // before any library can log
  CLI::App app{"rmc-design: chooses ruler placements that maximise an observability index and writes them as a "
               "campaign plan (docs/experiment-design.md). Exit codes: 0 done, 1 failure, 2 bad input."};
  Options options;
  app.add_option("plan", options.plan_path, "campaign plan whose placements are the candidate ruler positions")
      ->required();
  app.add_option("--choose", options.choose, "how many placements to choose")->required();
  app.add_option("--out", options.out_path, "write the chosen placements as a campaign plan here");
  app.add_option("--objective", options.objective,
                 "d-optimal (maximise the observability index, default) or accuracy (minimise the predicted "
                 "validation RMS)");
  app.add_option("--camera-rolls-deg", options.camera_rolls_deg,
                 "camera rolls added to each placement's, deg (default 0)")->delimiter(',');
  app.add_option("--tilts-deg", options.tilts_deg,
                 "camera tilts at the taught pose, deg; each t gives four candidates (+-t about x and y), 0 the "
                 "perpendicular camera (default 0)")->delimiter(',');
  app.add_option("--pivot-steps", options.pivot_steps, "steps to pivot about (default: each placement's own; a step beyond a placement's line is left out for it)")
      ->delimiter(',');
  app.add_option("--pivot-tilts-deg", options.pivot_tilts_deg,
                 "replace each placement's pivot turns by the standard set with these tilts, deg")->delimiter(',');
  app.add_option("--rise-steps", options.rise_steps, "also a rise line of this many steps along the ruler normal");
  app.add_option("--rise-step-mm", options.rise_step_mm, "step of the rise lines, mm (default 2)");
  app.add_option("--validation", options.validation, "validation configurations of the predicted accuracy (300)");
  app.add_flag("--json", options.json, "print the result as JSON (docs/cli.md)");
  app.add_flag("--progress", options.progress, "show progress on stderr");
  if (const std::optional<int> exit = cli::Parse(app, "rmc-design", argc, argv)) return *exit;
  return cli::RunReporting("rmc-design", [&] { return Run(options); });
}

}  // namespace
}  // namespace rmc

int main(int argc, char** argv) { return rmc::Main(argc, argv); }

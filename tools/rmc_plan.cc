// rmc-plan: off-line programming from rmc's models (docs/exports.md).
//   rmc-plan ruler PLAN.yaml --robot R.yaml --taught-joints-deg q1,..,q6 --placement i --out prog.r3
//     one placement's ruler steps as a RAPL-3 program for the A465's C500C controller;
//   rmc-plan compensate --robot NOMINAL.yaml --calibrated CAL.yaml POSES.csv --out targets.csv
//     the compensated joint targets of a list of tool poses.
// Exit codes: 0 done, 1 no result (a step or pose that cannot be reached, a file that cannot be written), 2 bad
// input.
#include <array>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "finite_output.h"
#include "library_logs.h"
#include "rmc/core/campaign_plan.h"
#include "rmc/core/campaign_simulation.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/rigid_transform.h"
#include "rmc/core/robot_file.h"
#include "rmc/exports/compensated_targets.h"
#include "rmc/exports/controller_joints.h"
#include "rmc/exports/pose_csv.h"
#include "rmc/exports/rapl3_program.h"
#include "text_files.h"
#include "tool_inputs.h"

namespace rmc {
namespace {

using cli::BadInput;
using exports::ControllerDegrees;
using exports::ControllerJoints;
constexpr double kPi = 3.14159265358979323846;

struct Options {
  std::string robot_path;
  std::string out_path;
  bool json = false;
  std::vector<double> joint_signs;        // empty: all +1
  std::vector<double> joint_offsets_deg;  // empty: all 0
  // ruler
  std::string plan_path;
  std::vector<double> taught_joints_deg;
  int placement = 0;
  int speed_percent = 10;
  int pause_ms = 1000;
  // compensate
  std::string calibrated_path;
  std::string poses_path;
  std::vector<double> seed_deg;
};

ControllerDegrees SixFinite(const std::vector<double>& values, const std::string& option) {
  if (values.size() != 6) {
    throw BadInput(option + ": give 6 values separated by commas, got " + std::to_string(values.size()));
  }
  ControllerDegrees out{};
  for (int j = 0; j < 6; ++j) {
    if (!std::isfinite(values[j])) throw BadInput(option + ": value " + std::to_string(j + 1) + " is not finite");
    out[j] = values[j];
  }
  return out;
}

ControllerJoints JointConventionOf(const Options& options) {
  ControllerJoints joints;
  if (!options.joint_signs.empty()) joints.sign = SixFinite(options.joint_signs, "--joint-signs");
  if (!options.joint_offsets_deg.empty()) {
    joints.offset_deg = SixFinite(options.joint_offsets_deg, "--joint-offsets-deg");
  }
  const std::string problem = joints.Check();
  if (!problem.empty()) throw BadInput("joint convention: " + problem);
  return joints;
}

void RequireSixJoints(const RobotModel& model, const std::string& path) {
  if (model.num_joints() != 6) {
    throw BadInput(path + ": robot '" + model.name + "' has " + std::to_string(model.num_joints()) +
                   " joints; rmc-plan handles six-joint arms");
  }
}

std::string LimitsViolation(const RobotModel& model, const JointVector& q) {
  for (int j = 0; j < 6; ++j) {
    if (q[j] < model.joint_limits[j].lower || q[j] > model.joint_limits[j].upper) {
      return "joint " + std::to_string(j + 1) + " at " + std::to_string(q[j] * 180.0 / kPi) +
             " deg (model) is outside its limits [" + std::to_string(model.joint_limits[j].lower * 180.0 / kPi) +
             ", " + std::to_string(model.joint_limits[j].upper * 180.0 / kPi) + "] deg";
    }
  }
  return "";
}

bool IsIdentity(const RigidTransformParameters& t) {
  return t.x == 0.0 && t.y == 0.0 && t.z == 0.0 && t.roll == 0.0 && t.pitch == 0.0 && t.yaw == 0.0;
}

nlohmann::json DegreesJson(const ControllerDegrees& deg) { return std::vector<double>(deg.begin(), deg.end()); }

int RunRuler(const Options& options) {
  CampaignPlan plan;
  try {
    plan = LoadCampaignPlan(options.plan_path);
  } catch (const CampaignPlanError& e) {
    throw BadInput(e.what());
  }
  cli::RequireOutputsApart({{"the plan", options.plan_path},
                            {"the plan's robot file", plan.robot_path},
                            {"--robot", options.robot_path}},
                           {{"--out", options.out_path}});
  const RobotModel robot = exports::LoadRobotOrBadInput(options.robot_path);
  RequireSixJoints(robot, options.robot_path);
  if (robot.name != plan.nominal.name) {
    throw BadInput(options.robot_path + ": robot '" + robot.name + "' is not the plan's robot '" + plan.nominal.name +
                   "'");
  }
  // A robot file without the plan's camera would step the flange, not the camera, along the ruler: a silently
  // wrong program. (A calibrated robot's tool differs from the plan's a little, which is right.)
  if (IsIdentity(robot.tool) && !IsIdentity(plan.nominal.tool)) {
    throw BadInput(options.robot_path + ": robot '" + robot.name +
                   "' has no tool but the plan's camera is one; give the robot file with the camera as its tool "
                   "(rmc-sim --nominal-robot writes it, rmc-solve --out-robot the calibrated one)");
  }
  const int count = static_cast<int>(plan.placements.size());
  if (options.placement < 1 || options.placement > count) {
    throw BadInput("--placement " + std::to_string(options.placement) + ": the plan has placements 1 to " +
                   std::to_string(count));
  }
  const ControllerJoints joints = JointConventionOf(options);
  const JointVector q0 = joints.ToModelRad(SixFinite(options.taught_joints_deg, "--taught-joints-deg"));
  const std::string outside = LimitsViolation(robot, q0);
  if (!outside.empty()) throw BadInput("--taught-joints-deg: " + outside);

  const RulerPlacement& placement = plan.placements[options.placement - 1];
  const std::string label = "placement " + std::to_string(options.placement) +
                            (placement.name.empty() ? "" : " ('" + placement.name + "')");
  // A runtime_error here (a step the nominal controller cannot reach) is a failure, exit code 1.
  exports::RulerProgram program;
  program.path = CommandedRulerPath(robot, placement, q0, label);
  program.robot = robot.name;
  program.plan = options.plan_path;
  program.placement_number = options.placement;
  program.placement_name = placement.name;
  program.line_steps = placement.steps;
  program.joints = joints;
  program.speed_percent = options.speed_percent;
  program.pause_ms = options.pause_ms;
  std::string text;
  try {
    text = exports::RulerProgramRapl3(program);
  } catch (const std::invalid_argument& e) {
    throw BadInput(e.what());
  }
  text_files::SaveTextAtomically("RAPL-3 program", text, options.out_path);

  // How far the taught pose is from the one the plan expects over the nominal ruler: a large distance means the
  // taught joints belong to another placement (or another joint convention).
  const Frame<double> planned = TaughtCameraPose(placement, FrameOf(placement.nominal_pose));
  const double taught_offset_m = (Kinematics(robot).Tool(q0.data()).p - planned.p).norm();
  const int turns = static_cast<int>(program.path.size()) - 1 - placement.steps;
  if (options.json) {
    nlohmann::json j;
    j["robot"] = robot.name;
    j["plan"] = options.plan_path;
    j["placement"] = options.placement;
    j["placement_name"] = placement.name;
    j["out"] = options.out_path;
    j["images"] = program.path.size();
    j["line_steps"] = placement.steps;
    j["pivot_turns"] = turns;
    j["taught_offset_from_plan_m"] = taught_offset_m;
    j["joints_deg"] = nlohmann::json::array();
    for (const JointVector& q : program.path) j["joints_deg"].push_back(DegreesJson(joints.ToControllerDeg(q)));
    cli::RequireFinite(j, "rmc-plan");
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("wrote %s: %s, %zu images (reference, %d steps along the ruler, %d pivot turns)\n",
                options.out_path.c_str(), label.c_str(), program.path.size(), placement.steps, turns);
    std::printf("taught pose %.1f mm from the plan's nominal taught pose\n", taught_offset_m * 1000.0);
  }
  return 0;
}

int RunCompensate(const Options& options) {
  cli::RequireOutputsApart(
      {{"--robot", options.robot_path}, {"--calibrated", options.calibrated_path}, {"the poses", options.poses_path}},
      {{"--out", options.out_path}});
  const RobotModel nominal = exports::LoadRobotOrBadInput(options.robot_path);
  const RobotModel calibrated = exports::LoadRobotOrBadInput(options.calibrated_path);
  RequireSixJoints(nominal, options.robot_path);
  RequireSixJoints(calibrated, options.calibrated_path);
  const ControllerJoints joints = JointConventionOf(options);
  JointVector seed{};
  if (options.seed_deg.empty()) {
    // The middle of every joint's range, as validation's default reference (validation.h).
    for (int j = 0; j < 6; ++j) seed[j] = 0.5 * (calibrated.joint_limits[j].lower + calibrated.joint_limits[j].upper);
  } else {
    seed = joints.ToModelRad(SixFinite(options.seed_deg, "--seed-deg"));
  }
  std::vector<exports::PoseRow> poses;
  try {
    poses = exports::LoadPoseCsv(options.poses_path);
  } catch (const exports::PoseCsvError& e) {
    throw BadInput(e.what());
  }
  std::vector<exports::CompensatedTarget> targets;
  try {
    targets = exports::CompensateTargets(nominal, calibrated, poses, seed, options.poses_path);
  } catch (const std::invalid_argument& e) {
    throw BadInput(e.what());
  }
  // An UnreachablePoseError leaves here: exit code 1, no output file.
  text_files::SaveTextAtomically("compensated targets", exports::CompensatedTargetsCsv(targets, joints),
                                 options.out_path);
  double worst_m = 0.0;
  for (const exports::CompensatedTarget& t : targets) worst_m = std::max(worst_m, t.position_error_m);
  if (options.json) {
    nlohmann::json j;
    j["robot"] = nominal.name;
    j["calibrated"] = options.calibrated_path;
    j["out"] = options.out_path;
    j["targets"] = nlohmann::json::array();
    for (const exports::CompensatedTarget& t : targets) {
      const RigidTransformParameters& l = t.nominal_location;
      j["targets"].push_back({{"line", t.line},
                              {"q_deg", DegreesJson(joints.ToControllerDeg(t.q))},
                              {"nominal_location", {{"x_mm", l.x * 1000.0}, {"y_mm", l.y * 1000.0},
                                                    {"z_mm", l.z * 1000.0}, {"yaw_deg", l.yaw * 180.0 / kPi},
                                                    {"pitch_deg", l.pitch * 180.0 / kPi},
                                                    {"roll_deg", l.roll * 180.0 / kPi}}},
                              {"position_error_m", t.position_error_m},
                              {"orientation_error_rad", t.orientation_error_rad}});
    }
    cli::RequireFinite(j, "rmc-plan");
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("wrote %s: %zu compensated targets (inverse kinematics of the calibrated robot to %.1e m)\n",
                options.out_path.c_str(), targets.size(), worst_m);
  }
  return 0;
}

void AddJointConvention(CLI::App* sub, Options& options) {
  sub->add_option("--joint-signs", options.joint_signs,
                  "controller joint signs s1,..,s6 (+1/-1): model_rad = s * controller_deg * pi/180 + offset")
      ->delimiter(',')
      ->expected(6);
  sub->add_option("--joint-offsets-deg", options.joint_offsets_deg, "controller joint offsets o1,..,o6 in deg")
      ->delimiter(',')
      ->expected(6);
  sub->add_flag("--json", options.json, "print the result as JSON (docs/exports.md)");
}

int Main(int argc, char** argv) {
  cli::RouteLibraryLogs("rmc-plan");  // before any library can log
  CLI::App app{"rmc-plan: off-line programs from rmc's models (docs/exports.md). Exit codes: 0 done, 1 no result "
               "(unreachable step or pose, unwritable file), 2 bad input."};
  app.require_subcommand(1);
  Options options;
  CLI::App* ruler = app.add_subcommand("ruler", "one placement's ruler steps as a RAPL-3 program for the A465");
  ruler->add_option("plan", options.plan_path, "campaign plan (docs/plan-format.md)")->required();
  ruler->add_option("--robot", options.robot_path,
                    "the controller's robot file, with the camera as its tool (rmc-sim --nominal-robot)")
      ->required();
  ruler->add_option("--taught-joints-deg", options.taught_joints_deg,
                    "the taught joint angles q1,..,q6 as the controller shows them, deg")
      ->delimiter(',')
      ->expected(6)
      ->required();
  ruler->add_option("--placement", options.placement, "the plan's placement, 1-based")->required();
  ruler->add_option("--out", options.out_path, "the RAPL-3 program to write (.r3)")->required();
  ruler->add_option("--speed-percent", options.speed_percent, "speed_set for the moves, 1 .. 100")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  ruler->add_option("--pause-ms", options.pause_ms, "pause after each move for the image, ms")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  AddJointConvention(ruler, options);

  CLI::App* compensate = app.add_subcommand("compensate", "compensated joint targets of a list of tool poses");
  compensate->add_option("--robot", options.robot_path, "the nominal robot file (the controller's model)")->required();
  compensate->add_option("--calibrated", options.calibrated_path, "the calibrated robot file (rmc-solve --out-robot)")
      ->required();
  compensate->add_option("poses", options.poses_path, "CSV of tool poses: x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg")
      ->required();
  compensate->add_option("--out", options.out_path, "the CSV of joint targets to write")->required();
  compensate->add_option("--seed-deg", options.seed_deg,
                         "joint angles q1,..,q6 (controller, deg) to choose the nearest solution to; default the "
                         "middle of every joint's range")
      ->delimiter(',')
      ->expected(6);
  AddJointConvention(compensate, options);

  if (const std::optional<int> exit_code = cli::Parse(app, "rmc-plan", argc, argv)) return *exit_code;
  return cli::RunReporting("rmc-plan", [&] { return ruler->parsed() ? RunRuler(options) : RunCompensate(options); });
}

}  // namespace
}  // namespace rmc

int main(int argc, char** argv) { return rmc::Main(argc, argv); }

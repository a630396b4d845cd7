// rmc-kin: forward kinematics, inverse kinematics and Jacobians of a robot file, from the command line.
// Exit codes: 0 done, 1 no answer (an unreachable pose), 2 bad input. Output: docs/cli.md.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "library_logs.h"
#include "finite_output.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/input_bounds.h"
#include "rmc/core/inverse_kinematics.h"
#include "rmc/core/jacobian.h"
#include "rmc/core/parameters.h"
#include "rmc/core/rigid_transform.h"
#include "rmc/core/robot_file.h"

namespace rmc {
namespace {

constexpr double kPi = 3.14159265358979323846;
using cli::BadInput;
// rmc-kin's failure is an unreachable pose: no answer.
constexpr int kExitNoAnswer = cli::kExitFailure;

struct Options {
  std::string robot_path;
  bool degrees = false;
  bool millimetres = false;
  bool json = false;
  std::vector<double> values;
  // fk
  bool pose_only = false;
  // ik
  std::vector<double> seed;
  // jacobian
  bool identification = false;
  bool position_only = false;
};

// Angles and lengths cross the command line in the units the user asked for, labelled.
struct Units {
  bool degrees;
  bool millimetres;
  double AngleIn(double v) const { return degrees ? v * kPi / 180.0 : v; }
  double AngleOut(double v) const { return degrees ? v * 180.0 / kPi : v; }
  double LengthIn(double v) const { return millimetres ? v / 1000.0 : v; }
  double LengthOut(double v) const { return millimetres ? v * 1000.0 : v; }
  const char* angle() const { return degrees ? "deg" : "rad"; }
  const char* length() const { return millimetres ? "mm" : "m"; }
};

RobotModel LoadRobot(const std::string& path) {
  try {
    return LoadRobotFile(path);
  } catch (const RobotFileError& e) {
    throw BadInput(e.what());
  }
}

std::vector<double> JointAngles(const RobotModel& model, const std::vector<double>& values, const Units& units,
                                const char* what) {
  if (static_cast<int>(values.size()) != model.num_joints()) {
    throw BadInput(std::string(what) + ": robot '" + model.name + "' has " + std::to_string(model.num_joints()) +
                   " joints but " + std::to_string(values.size()) + " angles were given");
  }
  std::vector<double> q(values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) throw BadInput(std::string(what) + ": joint " + std::to_string(i + 1) + " is not a finite number");
    q[i] = units.AngleIn(values[i]);
    // Beyond the limits (and their small margin, input_bounds.h) is no pose of this robot.
    const std::string problem = JointAngleProblem(model, static_cast<int>(i), q[i]);
    if (!problem.empty()) throw BadInput(std::string(what) + ": q" + std::to_string(i + 1) + ": " + problem);
  }
  return q;
}

nlohmann::json FrameJson(const Frame<double>& frame, const Units& units) {
  const Vec3<double> rpy = RollPitchYaw(frame.R);
  nlohmann::json j;
  j["position"] = {units.LengthOut(frame.p.x()), units.LengthOut(frame.p.y()), units.LengthOut(frame.p.z())};
  j["rpy"] = {units.AngleOut(rpy.x()), units.AngleOut(rpy.y()), units.AngleOut(rpy.z())};
  j["rotation"] = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) j["rotation"].push_back({frame.R(r, 0), frame.R(r, 1), frame.R(r, 2)});
  return j;
}

void PrintFrame(const char* label, const Frame<double>& frame, const Units& units) {
  const Vec3<double> rpy = RollPitchYaw(frame.R);
  std::printf("%-8s position [%s]: %14.9f %14.9f %14.9f   roll/pitch/yaw [%s]: %12.7f %12.7f %12.7f\n", label,
              units.length(), units.LengthOut(frame.p.x()), units.LengthOut(frame.p.y()), units.LengthOut(frame.p.z()),
              units.angle(), units.AngleOut(rpy.x()), units.AngleOut(rpy.y()), units.AngleOut(rpy.z()));
}

int RunFk(const Options& options, const Units& units) {
  const RobotModel model = LoadRobot(options.robot_path);
  const std::vector<double> q = JointAngles(model, options.values, units, "fk");
  const Kinematics fk(model);
  const Frame<double> flange = fk.Flange(q.data());
  const Frame<double> tool = fk.Tool(q.data());
  const std::vector<Frame<double>> frames = fk.AllFrames(q.data());
  nlohmann::json j;
  j["robot"] = model.name;
  j["units"] = {{"length", units.length()}, {"angle", units.angle()}};
  j["q"] = options.values;
  j["flange"] = FrameJson(flange, units);
  j["tool"] = FrameJson(tool, units);
  j["within_limits"] = WithinJointLimits(model, q.data());
  j["joint_origins"] = nlohmann::json::array();
  for (const Frame<double>& f : frames)
    j["joint_origins"].push_back({units.LengthOut(f.p.x()), units.LengthOut(f.p.y()), units.LengthOut(f.p.z())});
  // Every number printed below, in whichever form, is one of these.
  cli::RequireFinite(j, "fk");
  if (options.pose_only) {
    const Vec3<double> rpy = RollPitchYaw(tool.R);
    std::printf("%.17g %.17g %.17g %.17g %.17g %.17g\n", units.LengthOut(tool.p.x()), units.LengthOut(tool.p.y()),
                units.LengthOut(tool.p.z()), units.AngleOut(rpy.x()), units.AngleOut(rpy.y()), units.AngleOut(rpy.z()));
    return 0;
  }
  if (options.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("robot %s (%s), %s joint limits\n", model.name.c_str(), ConventionName(model.convention),
              WithinJointLimits(model, q.data()) ? "within" : "OUTSIDE");
  PrintFrame("flange", flange, units);
  PrintFrame("tool", tool, units);
  std::printf("frame origins [%s] (base, links 1..%d, tool):\n", units.length(), model.num_joints());
  for (size_t i = 0; i < frames.size(); ++i) {
    std::printf("  %2zu %14.9f %14.9f %14.9f\n", i, units.LengthOut(frames[i].p.x()), units.LengthOut(frames[i].p.y()),
                units.LengthOut(frames[i].p.z()));
  }
  return 0;
}

Frame<double> TargetFrame(const std::vector<double>& values, const Units& units) {
  if (values.size() != 6) {
    throw BadInput("ik: give the tool pose as 6 numbers X Y Z ROLL PITCH YAW (got " + std::to_string(values.size()) + ")");
  }
  for (size_t i = 0; i < 6; ++i) {
    if (!std::isfinite(values[i])) throw BadInput("ik: pose value " + std::to_string(i + 1) + " is not a finite number");
  }
  RigidTransformParameters t;
  t.x = units.LengthIn(values[0]);
  t.y = units.LengthIn(values[1]);
  t.z = units.LengthIn(values[2]);
  t.roll = units.AngleIn(values[3]);
  t.pitch = units.AngleIn(values[4]);
  t.yaw = units.AngleIn(values[5]);
  return FrameOf(t);
}

int RunIk(const Options& options, const Units& units) {
  const RobotModel model = LoadRobot(options.robot_path);
  const Frame<double> target = TargetFrame(options.values, units);
  std::unique_ptr<InverseKinematics> ik;
  try {
    ik = std::make_unique<InverseKinematics>(model);
  } catch (const std::invalid_argument& e) {
    throw BadInput(std::string("ik: ") + e.what());
  }
  IkResult result;
  if (!options.seed.empty()) {
    const std::vector<double> seed = JointAngles(model, options.seed, units, "ik --seed");
    JointVector s{};
    for (int i = 0; i < 6; ++i) s[i] = seed[i];
    result = ik->SolveNearest(target, s);
  } else {
    result = ik->SolveAll(target);
  }
  {
    nlohmann::json j;
    j["robot"] = model.name;
    j["units"] = {{"length", units.length()}, {"angle", units.angle()}};
    j["status"] = IkStatusName(result.status);
    j["message"] = result.message;
    j["solutions"] = nlohmann::json::array();
    for (const IkSolution& s : result.solutions) {
      nlohmann::json js;
      std::vector<double> q;
      for (int i = 0; i < 6; ++i) q.push_back(units.AngleOut(s.q[i]));
      js["q"] = q;
      js["within_limits"] = s.within_limits;
      js["wrist_singular"] = s.wrist_singular;
      js["position_error_m"] = s.position_error_m;
      js["orientation_error_rad"] = s.orientation_error_rad;
      j["solutions"].push_back(js);
    }
    // Every number printed below, in whichever form, is one of these.
    cli::RequireFinite(j, "ik");
    if (options.json) std::cout << j.dump(2) << "\n";
  }
  if (!options.json) {
    std::printf("robot %s: %s (%s), %zu solution(s)\n", model.name.c_str(), IkStatusName(result.status),
                result.message.c_str(), result.solutions.size());
    if (!result.solutions.empty()) {
      std::printf("   #");
      for (int i = 1; i <= 6; ++i) std::printf("    q%d [%s]", i, units.angle());
      std::printf("  limits  pos err [m]  rot err [rad]\n");
    }
    for (size_t k = 0; k < result.solutions.size(); ++k) {
      const IkSolution& s = result.solutions[k];
      std::printf("  %2zu", k + 1);
      for (int i = 0; i < 6; ++i) std::printf(" %12.7f", units.AngleOut(s.q[i]));
      std::printf("  %-6s  %11.2e  %13.2e%s\n", s.within_limits ? "in" : "OUT", s.position_error_m,
                  s.orientation_error_rad, s.wrist_singular ? "  wrist singular" : "");
    }
  }
  const bool answered = result.status == IkStatus::kOk;
  return answered ? 0 : (result.status == IkStatus::kInvalidInput ? cli::kExitBadInput : kExitNoAnswer);
}

int RunJacobian(const Options& options, const Units& units) {
  const RobotModel model = LoadRobot(options.robot_path);
  const std::vector<double> q = JointAngles(model, options.values, units, "jacobian");
  Eigen::MatrixXd J;
  std::vector<std::string> columns;
  const MeasuredQuantity quantity = options.position_only ? MeasuredQuantity::kPosition : MeasuredQuantity::kPose;
  if (options.identification) {
    const std::vector<int> indices = ModelParameterIndices(model);
    IdentificationJacobian(model, indices).Compute(q.data(), quantity, &J);
    const std::vector<ParameterInfo> info = DescribeGeometry(model);
    for (int index : indices) columns.push_back(info[index].name + " [" + UnitSymbol(info[index].unit) + "]");
  } else {
    J = GeometricJacobian(Kinematics(model), q.data()).topRows(RowsOf(quantity));
    for (int i = 1; i <= model.num_joints(); ++i) columns.push_back("q" + std::to_string(i) + " [rad]");
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
  const Eigen::VectorXd sv = svd.singularValues();
  // Numerical rank: singular values above max(rows, cols) * eps * s_max, as numpy.linalg.matrix_rank does.
  const double tolerance = std::max(J.rows(), J.cols()) * 2.220446049250313e-16 * (sv.size() > 0 ? sv[0] : 0.0);
  int rank = 0;
  for (int i = 0; i < sv.size(); ++i) rank += sv[i] > tolerance ? 1 : 0;
  const char* rows[] = {"dx [m]", "dy [m]", "dz [m]", "rx [rad]", "ry [rad]", "rz [rad]"};
  {
    nlohmann::json j;
    j["robot"] = model.name;
    j["kind"] = options.identification ? "identification" : "geometric";
    j["rows"] = std::vector<std::string>(rows, rows + J.rows());
    j["columns"] = columns;
    j["matrix"] = nlohmann::json::array();
    for (int r = 0; r < J.rows(); ++r) {
      std::vector<double> row(J.cols());
      for (int c = 0; c < J.cols(); ++c) row[c] = J(r, c);
      j["matrix"].push_back(row);
    }
    j["singular_values"] = std::vector<double>(sv.data(), sv.data() + sv.size());
    j["rank"] = rank;
    // Every number printed below, in whichever form, is one of these.
    cli::RequireFinite(j, "jacobian");
    if (options.json) {
      std::cout << j.dump(2) << "\n";
      return 0;
    }
  }
  std::printf("robot %s: %s Jacobian, %d x %d, rank %d (singular values above %.1e)\n", model.name.c_str(),
              options.identification ? "identification" : "geometric", static_cast<int>(J.rows()),
              static_cast<int>(J.cols()), rank, tolerance);
  for (int c = 0; c < J.cols(); ++c) {
    std::printf("  %-16s", columns[c].c_str());
    for (int r = 0; r < J.rows(); ++r) std::printf(" %12.6f", J(r, c));
    std::printf("\n");
  }
  std::printf("  %-16s", "(columns above)");
  for (int r = 0; r < J.rows(); ++r) std::printf(" %12s", rows[r]);
  std::printf("\n  singular values:");
  for (int i = 0; i < sv.size(); ++i) std::printf(" %.3e", sv[i]);
  std::printf("\n");
  return 0;
}

int Main(int argc, char** argv) {
  cli::RouteLibraryLogs("rmc-kin");  // before any library can log
  CLI::App app{"rmc-kin: kinematics of a robot file (forward, inverse, Jacobians). Exit codes: 0 done, "
               "1 no answer (unreachable), 2 bad input."};
  app.require_subcommand(1);
  Options options;
  auto add_common = [&](CLI::App* sub) {
    sub->add_option("--robot", options.robot_path, "robot file (config/robots/*.yaml)")->required();
    sub->add_flag("--deg", options.degrees, "angles in degrees (default radians), in and out");
    sub->add_flag("--mm", options.millimetres, "lengths in millimetres (default metres), in and out");
    sub->add_flag("--json", options.json, "JSON output (docs/cli.md)");
  };
  CLI::App* fk = app.add_subcommand("fk", "flange and tool pose, and frame origins, of joint angles");
  add_common(fk);
  fk->add_flag("--pose-only", options.pose_only, "print only the tool pose: X Y Z ROLL PITCH YAW");
  fk->add_option("q", options.values, "joint angles q1 .. qn")->required()->expected(1, kMaxJoints);
  CLI::App* ik = app.add_subcommand("ik", "every inverse-kinematics solution of a tool pose");
  add_common(ik);
  ik->add_option("--seed", options.seed, "joint angles to choose the nearest solution to")->expected(1, 8);
  ik->add_option("pose", options.values, "tool pose X Y Z ROLL PITCH YAW (Rz(yaw) Ry(pitch) Rx(roll))")
      ->required()
      ->expected(1, 6);
  CLI::App* jacobian = app.add_subcommand("jacobian", "geometric or identification Jacobian at joint angles");
  add_common(jacobian);
  jacobian->add_flag("--identification", options.identification,
                     "d(tool pose)/d(model parameters) instead of d(tool pose)/d(joint angles)");
  jacobian->add_flag("--position-only", options.position_only, "only the 3 position rows");
  jacobian->add_option("q", options.values, "joint angles q1 .. qn")->required()->expected(1, kMaxJoints);
  if (const std::optional<int> exit_code = cli::Parse(app, "rmc-kin", argc, argv)) return *exit_code;
  const Units units{options.degrees, options.millimetres};
  return cli::RunReporting("rmc-kin", [&] {
    if (fk->parsed()) return RunFk(options, units);
    if (ik->parsed()) return RunIk(options, units);
    return RunJacobian(options, units);
  });
}

}  // namespace
}  // namespace rmc

int main(int argc, char** argv) { return rmc::Main(argc, argv); }

// The emulated controller's shells and motions (ash_shell.h).
#include "ash_shell.h"

#include <algorithm>
#include <cmath>

#include "rmc/core/rigid_transform.h"

namespace rmc::lab {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Straight-line moves are followed through the controller's inverse kinematics at this spacing along the path.
constexpr double kStraightStepM = 0.002;
constexpr double kStraightStepRad = 0.01;
constexpr int kMaxStraightSteps = 500;

double Lerp(double a, double b, double s) { return a + (b - a) * s; }

JointVector LerpJoints(const JointVector& a, const JointVector& b, double s) {
  JointVector q{};
  for (int i = 0; i < 6; ++i) q[i] = Lerp(a[i], b[i], s);
  return q;
}

RigidTransformParameters LerpLocation(const RigidTransformParameters& a, const RigidTransformParameters& b,
                                      double s) {
  return RigidTransformParameters{Lerp(a.x, b.x, s),         Lerp(a.y, b.y, s),         Lerp(a.z, b.z, s),
                                  Lerp(a.roll, b.roll, s), Lerp(a.pitch, b.pitch, s), Lerp(a.yaw, b.yaw, s)};
}

// Shortest signed difference b - a of two angles.
double AngleDifference(double a, double b) { return std::remainder(b - a, 2.0 * kPi); }

}  // namespace

AshShell::AshShell(EmulatedArm& arm, const EmulatorOptions& options)
    : arm_(arm),
      options_(options),
      mode_(options.start_in_ash ? Mode::kAsh : Mode::kCros),
      speed_percent_(options.speed_percent),
      commanded_rest_(options.initial_joints_rad),
      actual_rest_(options.initial_joints_rad) {}

std::string AshShell::Prompt() const {
  switch (mode_) {
    case Mode::kCros: return std::string(a465::kCrosPrompt);
    case Mode::kAsh: return a465::AshPrompt(options_.app);
    case Mode::kExitQuestion: return std::string(a465::kExitQuestionText);
  }
  return std::string(a465::kCrosPrompt);
}

std::string AshShell::ErrorReply(const std::string& code) const {
  return a465::FormatErrorReply(process_, code) + Prompt();
}

std::string AshShell::Error(a465::ErrorKind kind, int joint) const {
  return a465::FormatErrorReply(process_, a465::ErrorCode(kind, joint));
}

std::string AshShell::Execute(const std::string& line, double now_s) {
  Advance(now_s);
  const a465::CommandLine command = a465::SplitCommandLine(line);
  std::string reply;
  switch (mode_) {
    case Mode::kCros:
      reply = ExecuteCros(command);
      break;
    case Mode::kAsh:
      reply = ExecuteAsh(command, now_s);
      break;
    case Mode::kExitQuestion:
      mode_ = command.verb == "y" || command.verb == "Y" ? Mode::kCros : Mode::kAsh;
      break;
  }
  return reply + Prompt();
}

std::string AshShell::ExecuteCros(const a465::CommandLine& command) {
  if (command.verb.empty()) return "";
  if (command.verb == "ash") {
    if (command.arguments.size() == 1 && command.arguments[0] == options_.app) {
      mode_ = Mode::kAsh;
      return "";
    }
    const std::string app = command.arguments.empty() ? "" : command.arguments[0];
    return std::string("ash: cannot open application '") + app + "'" + std::string(a465::kLineEnd);
  }
  return command.verb + ": not found" + std::string(a465::kLineEnd);
}

std::string AshShell::ExecuteAsh(const a465::CommandLine& command, double now_s) {
  using a465::ErrorKind;
  const std::string& verb = command.verb;
  const std::vector<std::string>& args = command.arguments;
  if (verb.empty()) return "";
  if (verb == "w0" || verb == "wcmd") return Where(a465::Where::kCommanded);
  if (verb == "w2" || verb == "wact") return Where(a465::Where::kActual);
  if (verb == "w4" || verb == "wend") return Where(a465::Where::kEndPoint);
  if (verb == "robotver") return a465::FormatVersionReply();
  if (verb == "halt") {
    // Assumed: the shell's halt stops the motion under way where the set point is, and drops what was queued.
    if (!args.empty()) return Error(ErrorKind::kBadArguments);
    Halt();
    return "";
  }
  if (verb == "exit") {
    mode_ = Mode::kExitQuestion;
    return "";
  }
  if (verb == "here") {
    // "here" reports, "here p" stores, what the encoders say.
    const RigidTransformParameters world = arm_.ControllerForward(Actual());
    if (args.empty()) return a465::FormatHereReply(a465::ToWire(world));
    if (args.size() != 1 || !a465::IsValidVariableName(args[0])) return Error(ErrorKind::kBadArguments);
    variables_[args[0]] = Variable{world, Actual()};
    return "";
  }
  if (verb == "speed") {
    if (args.empty()) return a465::FormatSpeedReply(speed_percent_);
    const std::optional<double> percent = args.size() == 1 ? a465::ParseWireNumber(args[0]) : std::nullopt;
    if (!percent || *percent < 1 || *percent > 100 || *percent != std::floor(*percent)) {
      return Error(ErrorKind::kBadArguments);
    }
    speed_percent_ = static_cast<int>(*percent);
    return "";
  }
  if (verb == "online") {
    if (args.size() != 1 || (args[0] != "on" && args[0] != "off")) return Error(ErrorKind::kBadArguments);
    online_ = args[0] == "on";
    return "";
  }
  if (verb == "wshift") {
    if (args.size() != 7) return Error(ErrorKind::kBadArguments);
    auto variable = variables_.find(args[0]);
    if (variable == variables_.end()) return Error(ErrorKind::kUnknownVariable);
    double delta[6];
    for (int i = 0; i < 6; ++i) {
      const std::optional<double> value = a465::ParseWireNumber(args[i + 1]);
      if (!value) return Error(ErrorKind::kBadArguments);
      delta[i] = *value;
    }
    const RigidTransformParameters shift = a465::ToSi(a465::WireLocation{delta[0], delta[1], delta[2], delta[3],
                                                                        delta[4], delta[5]});
    RigidTransformParameters& world = variable->second.world;
    world.x += shift.x;
    world.y += shift.y;
    world.z += shift.z;
    world.yaw += shift.yaw;
    world.pitch += shift.pitch;
    world.roll += shift.roll;
    return "";
  }
  if (verb == "joint") {
    const std::optional<double> joint = args.size() == 2 ? a465::ParseWireNumber(args[0]) : std::nullopt;
    const std::optional<double> delta_deg = args.size() == 2 ? a465::ParseWireNumber(args[1]) : std::nullopt;
    if (!joint || !delta_deg || *joint < 1 || *joint > 6 || *joint != std::floor(*joint)) {
      return Error(ErrorKind::kBadArguments);
    }
    const int index = static_cast<int>(*joint) - 1;
    JointVector target = EndPoint();
    target[index] += options_.joints.sign[index] * *delta_deg * kPi / 180.0;
    return StartMotion({EndPoint(), target}, false, now_s);
  }
  if (verb == "ready") {
    if (!args.empty()) return Error(ErrorKind::kBadArguments);
    return StartMotion({EndPoint(), options_.ready_joints_rad}, false, now_s);
  }
  if (verb == "move" || verb == "moves") {
    if (args.size() != 1) return Error(ErrorKind::kBadArguments);
    auto variable = variables_.find(args[0]);
    if (variable == variables_.end()) return Error(ErrorKind::kUnknownVariable);
    if (!arm_power_) return Error(ErrorKind::kArmPowerOff);
    const JointVector start = EndPoint();
    if (verb == "move") {
      const std::optional<JointVector> target =
          arm_.ControllerInverse(variable->second.world, variable->second.joints_hint);
      if (!target) return Error(ErrorKind::kOutOfReach);
      return StartMotion({start, *target}, false, now_s);
    }
    if (!online_) return Error(ErrorKind::kNotOnline);
    // The controller interpolates the location linearly and follows it with its inverse kinematics.
    const RigidTransformParameters from = arm_.ControllerForward(start);
    // The target's angles taken the short way from the start's, so the interpolation does not turn around.
    RigidTransformParameters to = variable->second.world;
    to.yaw = from.yaw + AngleDifference(from.yaw, to.yaw);
    to.pitch = from.pitch + AngleDifference(from.pitch, to.pitch);
    to.roll = from.roll + AngleDifference(from.roll, to.roll);
    const double distance = std::hypot(to.x - from.x, to.y - from.y, to.z - from.z);
    const double turn = std::max({std::abs(to.yaw - from.yaw), std::abs(to.pitch - from.pitch),
                                  std::abs(to.roll - from.roll)});
    const int steps = std::clamp(static_cast<int>(std::ceil(std::max(distance / kStraightStepM,
                                                                     turn / kStraightStepRad))),
                                 1, kMaxStraightSteps);
    std::vector<JointVector> path{start};
    for (int k = 1; k <= steps; ++k) {
      const std::optional<JointVector> q =
          arm_.ControllerInverse(LerpLocation(from, to, static_cast<double>(k) / steps), path.back());
      if (!q) return Error(ErrorKind::kOutOfReach);
      path.push_back(*q);
    }
    return StartMotion(std::move(path), true, now_s);
  }
  return a465::FormatUnknownCommandReply(verb);
}

std::string AshShell::StartMotion(std::vector<JointVector> path, bool straight, double now_s) {
  if (!arm_power_) return Error(a465::ErrorKind::kArmPowerOff);
  const std::array<JointLimit, 6> limits = arm_.Limits();
  for (const JointVector& q : path) {
    for (int i = 0; i < 6; ++i) {
      if (!(q[i] >= limits[i].lower && q[i] <= limits[i].upper)) return Error(a465::ErrorKind::kJointLimit, i + 1);
    }
  }
  // Constant pace: the slowest of the joints' and (straight line) the tool's speed limits sets the duration.
  const double fraction = speed_percent_ / 100.0;
  double duration = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k) {
    for (int i = 0; i < 6; ++i) {
      duration = std::max(duration, std::abs(path[k][i] - path[k - 1][i]) * static_cast<double>(path.size() - 1) /
                                        (options_.max_joint_speed_rad_s[i] * fraction));
    }
  }
  if (straight) {
    const RigidTransformParameters from = arm_.ControllerForward(path.front());
    const RigidTransformParameters to = arm_.ControllerForward(path.back());
    const double distance = std::hypot(to.x - from.x, to.y - from.y, to.z - from.z);
    const double turn = std::max({std::abs(AngleDifference(from.yaw, to.yaw)),
                                  std::abs(AngleDifference(from.pitch, to.pitch)),
                                  std::abs(AngleDifference(from.roll, to.roll))});
    duration = std::max({duration, distance / (options_.max_linear_speed_m_s * fraction),
                         turn / (options_.max_angular_speed_rad_s * fraction)});
  }
  if (segments_.empty()) set_point_ = path.front();
  Segment segment;
  segment.start_s = segments_.empty() ? now_s : segments_.back().start_s + segments_.back().duration_s;
  segment.duration_s = duration;
  segment.waypoints = std::move(path);
  segments_.push_back(std::move(segment));
  return "";
}

void AshShell::Advance(double now_s) {
  while (!segments_.empty() && segments_.front().start_s + segments_.front().duration_s <= now_s) {
    commanded_rest_ = segments_.front().waypoints.back();
    actual_rest_ = arm_.Settle(commanded_rest_);
    finished_.push_back(actual_rest_);
    segments_.erase(segments_.begin());
  }
  if (!segments_.empty()) {
    // The running segment's set point, for Commanded() and Actual().
    const Segment& segment = segments_.front();
    const double s = segment.duration_s > 0.0 ? std::clamp((now_s - segment.start_s) / segment.duration_s, 0.0, 1.0)
                                              : 1.0;
    const double position = s * static_cast<double>(segment.waypoints.size() - 1);
    const std::size_t k = std::min(static_cast<std::size_t>(position), segment.waypoints.size() - 2);
    set_point_ = LerpJoints(segment.waypoints[k], segment.waypoints[k + 1], position - static_cast<double>(k));
  }
}

void AshShell::Halt() {
  if (segments_.empty()) return;
  commanded_rest_ = set_point_;
  actual_rest_ = arm_.Settle(commanded_rest_);
  finished_.push_back(actual_rest_);
  segments_.clear();
}

std::vector<JointVector> AshShell::TakeFinished() {
  std::vector<JointVector> finished;
  finished.swap(finished_);
  return finished;
}

double AshShell::MotionEnd() const {
  return segments_.empty() ? -1.0 : segments_.front().start_s + segments_.front().duration_s;
}

JointVector AshShell::Commanded() const { return segments_.empty() ? commanded_rest_ : set_point_; }
JointVector AshShell::Actual() const { return segments_.empty() ? actual_rest_ : set_point_; }
JointVector AshShell::EndPoint() const {
  return segments_.empty() ? commanded_rest_ : segments_.back().waypoints.back();
}

std::string AshShell::Where(a465::Where where) const {
  JointVector q{};
  switch (where) {
    case a465::Where::kCommanded: q = Commanded(); break;
    case a465::Where::kActual: q = Actual(); break;
    case a465::Where::kEndPoint: q = EndPoint(); break;
  }
  return a465::FormatWhereReply(where, a465::WhereReading{a465::ToWire(arm_.ControllerForward(q)), Wire(q)});
}

}  // namespace rmc::lab

// Limits and plausibility of the arm's motions (motion_limits.h).
#include "rmc/lab/motion_limits.h"

#include <cmath>
#include <cstdio>

namespace rmc::lab {

namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;
// What the wire's four decimals and the controller's rounding may add to any difference of two readings, rad.
constexpr double kReadingSlackRad = 0.01 / kDegPerRad;

std::string Number(double value) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.4f", value);
  return text;
}

std::string Joint(int i) { return "joint " + std::to_string(i + 1); }

bool PositiveFinite(double value) { return std::isfinite(value) && value > 0.0; }

}  // namespace

std::string MotionLimits::Check() const {
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(joints[i].lower) || !std::isfinite(joints[i].upper) ||
        !(joints[i].upper - joints[i].lower > 2.0 * command_margin_rad)) {
      return Joint(i) + ": limits must be finite, lower below upper by more than twice the command margin";
    }
    if (!PositiveFinite(max_step_rad[i])) return Joint(i) + ": the largest step must be a positive number";
    if (!PositiveFinite(max_speed_rad_s[i])) return Joint(i) + ": the top speed must be a positive number";
  }
  if (!(command_margin_rad >= 0.0) || !std::isfinite(command_margin_rad)) return "command margin: must be >= 0";
  if (!(reading_margin_rad >= 0.0) || !std::isfinite(reading_margin_rad)) return "reading margin: must be >= 0";
  if (!PositiveFinite(max_straight_step_m)) return "largest straight-line step: must be a positive number";
  if (!PositiveFinite(max_straight_turn_rad)) return "largest straight-line turn: must be a positive number";
  return "";
}

std::string MotionLimits::CheckTarget(const JointVector& target_rad) const {
  for (int i = 0; i < 6; ++i) {
    const double q = target_rad[i];
    if (!std::isfinite(q)) return Joint(i) + ": the target is not a finite number";
    const double lower = joints[i].lower + command_margin_rad;
    const double upper = joints[i].upper - command_margin_rad;
    if (q < lower || q > upper) {
      return Joint(i) + ": " + Number(q) + " rad (" + Number(q * kDegPerRad) + " deg) is beyond its limits [" +
             Number(lower) + ", " + Number(upper) + "] rad (the robot file's less " +
             Number(command_margin_rad * kDegPerRad) + " deg)";
    }
  }
  return "";
}

std::string MotionLimits::CheckStep(const JointVector& from_rad, const JointVector& target_rad) const {
  for (int i = 0; i < 6; ++i) {
    const double step = std::abs(target_rad[i] - from_rad[i]);
    if (!(step <= max_step_rad[i])) {
      return Joint(i) + ": a step of " + Number(step) + " rad is larger than the largest step of one move, " +
             Number(max_step_rad[i]) + " rad";
    }
  }
  return "";
}

std::string MotionLimits::CheckStraightStep(const RigidTransformParameters& delta) const {
  const double length = std::sqrt(delta.x * delta.x + delta.y * delta.y + delta.z * delta.z);
  if (!std::isfinite(length) || !std::isfinite(delta.yaw) || !std::isfinite(delta.pitch) ||
      !std::isfinite(delta.roll)) {
    return "the straight-line step is not finite";
  }
  if (length > max_straight_step_m) {
    return "a straight-line step of " + Number(length) + " m is longer than the largest, " +
           Number(max_straight_step_m) + " m";
  }
  for (double turn : {delta.yaw, delta.pitch, delta.roll}) {
    if (std::abs(turn) > max_straight_turn_rad) {
      return "a straight-line turn of " + Number(turn) + " rad is larger than the largest, " +
             Number(max_straight_turn_rad) + " rad";
    }
  }
  return "";
}

ReadingGuard::ReadingGuard(MotionLimits limits) : limits_(std::move(limits)) {}

std::string ReadingGuard::Check(a465::Where where, const JointVector& joints_rad, Clock::time_point sent,
                                Clock::time_point received) {
  const MotionLimits& l = limits_;
  for (int i = 0; i < 6; ++i) {
    const double q = joints_rad[i];
    if (!std::isfinite(q) || q < l.joints[i].lower - l.reading_margin_rad ||
        q > l.joints[i].upper + l.reading_margin_rad) {
      return Joint(i) + " reads " + Number(q * kDegPerRad) + " deg, beyond its limits [" +
             Number(l.joints[i].lower * kDegPerRad) + ", " + Number(l.joints[i].upper * kDegPerRad) + "] deg by more "
             "than " + Number(l.reading_margin_rad * kDegPerRad) + " deg";
    }
  }
  std::optional<Last>& last = last_[static_cast<int>(where)];
  if (last) {
    // The longest the arm can have moved: from the start of the last exchange to the end of this one.
    const double seconds = std::chrono::duration<double>(received - last->sent).count();
    for (int i = 0; i < 6; ++i) {
      const double change = std::abs(joints_rad[i] - last->joints_rad[i]);
      const double reachable = l.max_speed_rad_s[i] * std::max(seconds, 0.0) + last->extra_rad[i] + kReadingSlackRad;
      if (change > reachable) {
        return Joint(i) + " (" + a465::WhereName(where) + ") moved by " + Number(change * kDegPerRad) + " deg in " +
               Number(seconds) + " s, more than the arm can (" + Number(reachable * kDegPerRad) + " deg)";
      }
    }
  }
  last = Last{joints_rad, sent, JointVector{}};
  return "";
}

void ReadingGuard::Commanded(const JointVector& step_rad) {
  std::optional<Last>& end = last_[static_cast<int>(a465::Where::kEndPoint)];
  if (!end) return;
  for (int i = 0; i < 6; ++i) end->extra_rad[i] += std::abs(step_rad[i]);
}

void ReadingGuard::ForgetEndPoint() { last_[static_cast<int>(a465::Where::kEndPoint)].reset(); }

void ReadingGuard::Reset() {
  for (std::optional<Last>& last : last_) last.reset();
}

}  // namespace rmc::lab

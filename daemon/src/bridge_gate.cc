// Which move commands may move the arm (bridge_gate.h).
#include "rmc/lab/bridge_gate.h"

#include <cmath>
#include <cstdio>

namespace rmc::lab {

namespace {

using Command = rmc_lcm::move_command_t;

bool Finite(const double* values, int count) {
  for (int i = 0; i < count; ++i) {
    if (!std::isfinite(values[i])) return false;
  }
  return true;
}

bool JointKind(const Command& command) {
  return command.kind == Command::KIND_JOINT_ABSOLUTE || command.kind == Command::KIND_JOINT_RELATIVE;
}

std::string Seconds(double seconds) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3f", seconds);
  return text;
}

}  // namespace

JointVector CommandJoints(const Command& command) {
  JointVector q{};
  for (int i = 0; i < 6; ++i) q[i] = command.joint_rad[static_cast<std::size_t>(i)];
  return q;
}

RigidTransformParameters CommandStraightStep(const Command& command) {
  RigidTransformParameters delta;
  delta.x = command.delta_xyz_m[0];
  delta.y = command.delta_xyz_m[1];
  delta.z = command.delta_xyz_m[2];
  delta.yaw = command.delta_yaw_pitch_roll_rad[0];
  delta.pitch = command.delta_yaw_pitch_roll_rad[1];
  delta.roll = command.delta_yaw_pitch_roll_rad[2];
  return delta;
}

std::string CheckMoveCommand(const Command& command) {
  if (command.schema_version != Command::SCHEMA_VERSION) {
    return "schema_version " + std::to_string(command.schema_version) + " is not " +
           std::to_string(Command::SCHEMA_VERSION);
  }
  if (command.command_id <= 0) return "command_id must be positive, got " + std::to_string(command.command_id);
  const bool joint_kind = JointKind(command);
  if (!joint_kind && command.kind != Command::KIND_STRAIGHT_RELATIVE && command.kind != Command::KIND_READY) {
    return "kind " + std::to_string(command.kind) + " is not one of KIND_JOINT_ABSOLUTE (1), KIND_JOINT_RELATIVE (2), "
           "KIND_STRAIGHT_RELATIVE (3), KIND_READY (4)";
  }
  if (joint_kind && command.num_joints != 6) {
    return "num_joints must be 6 for a joint move, got " + std::to_string(command.num_joints);
  }
  if (!joint_kind && command.num_joints != 0) {
    return "num_joints must be 0 for this kind, got " + std::to_string(command.num_joints);
  }
  if (joint_kind && !Finite(command.joint_rad.data(), 6)) return "joint_rad holds a value that is not finite";
  if (!Finite(command.delta_xyz_m, 3) || !Finite(command.delta_yaw_pitch_roll_rad, 3)) {
    return "delta_xyz_m or delta_yaw_pitch_roll_rad holds a value that is not finite";
  }
  const double speed = command.speed_percent;
  if (!(speed == 0.0 || (speed >= 1.0 && speed <= 100.0 && speed == std::floor(speed)))) {
    return "speed_percent must be 0 (keep) or a whole number from 1 to 100";
  }
  if (!(command.timeout_s >= 0.0 && command.timeout_s <= 3600.0)) {
    return "timeout_s must be 0 (the bridge's default) or a number of seconds up to 3600";
  }
  return "";
}

std::string CheckMoveAgainstLimits(const Command& command, const MotionLimits& limits) {
  switch (command.kind) {
    case Command::KIND_JOINT_ABSOLUTE:
      return limits.CheckTarget(CommandJoints(command));
    case Command::KIND_JOINT_RELATIVE:
      return limits.CheckStep(JointVector{}, CommandJoints(command));
    case Command::KIND_STRAIGHT_RELATIVE:
      return limits.CheckStraightStep(CommandStraightStep(command));
    default:
      return "";
  }
}

BridgeGate::BridgeGate(AuthKey key, std::string sender, int64_t session_id, double max_command_age_s,
                       MotionLimits limits)
    : key_(key),
      sender_(std::move(sender)),
      session_id_(session_id),
      max_command_age_s_(max_command_age_s),
      limits_(std::move(limits)) {}

std::string BridgeGate::Admit(const Command& command, int64_t now_utime) {
  // Who sent it first: nothing of an unauthenticated command is looked at further.
  if (!VerifyMoveCommand(command, key_)) return "not signed with this bridge's key (auth_tag)";
  if (command.sender != sender_) return "sender '" + command.sender + "' is not '" + sender_ + "', the one allowed";
  if (command.bridge_session != session_id_) {
    return "for bridge session " + std::to_string(command.bridge_session) + "; this bridge's session is " +
           std::to_string(session_id_) + " (bridge_session_t)";
  }
  if (command.sender_session <= 0) return "sender_session must be positive";
  if (retired_.count(command.sender_session) > 0) {
    return "from sender session " + std::to_string(command.sender_session) + ", retired by session " +
           std::to_string(sender_session_);
  }
  const bool new_sender_session = command.sender_session != sender_session_;
  if (!new_sender_session && command.command_id <= last_command_id_) {
    return "command_id " + std::to_string(command.command_id) + " is not above " +
           std::to_string(last_command_id_) + ", the last one executed";
  }
  // In double: the difference of two arbitrary int64 would overflow.
  const double age_s = (static_cast<double>(now_utime) - static_cast<double>(command.utime)) * 1e-6;
  if (!(std::abs(age_s) <= max_command_age_s_)) {
    return "stale: sent " + Seconds(age_s) + " s ago by the bridge's clock (at most " +
           Seconds(max_command_age_s_) + " s)";
  }
  std::string problem = CheckMoveCommand(command);
  if (problem.empty()) problem = CheckMoveAgainstLimits(command, limits_);
  if (!problem.empty()) return problem;
  if (new_sender_session) {
    if (sender_session_ != 0) retired_.insert(sender_session_);
    sender_session_ = command.sender_session;
  }
  last_command_id_ = command.command_id;
  return "";
}

}  // namespace rmc::lab

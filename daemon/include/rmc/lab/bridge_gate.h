// The door of a465-bridge: which move_command_t may move the arm (docs/a465-protocol.md, "Safety"). A command is
// admitted only when it is well-formed, within the limits, signed with the configured key by the configured sender,
// for this bridge session, from the current sender session with an id above every one admitted before, and recent.
// Pure: no I/O, the time is given; one thread.
#pragma once

#include <cstdint>
#include <set>
#include <string>

#include "rmc/lab/motion_limits.h"
#include "rmc/lab/move_auth.h"
#include "rmc_lcm/move_command_t.hpp"

namespace rmc::lab {

// A joint move's six values (joint_rad; num_joints must be 6), and a straight-line move's step, as the session takes
// them.
JointVector CommandJoints(const rmc_lcm::move_command_t& command);
RigidTransformParameters CommandStraightStep(const rmc_lcm::move_command_t& command);

// What is wrong with a move command on its own (kind, joint count, finite numbers, speed, timeout), "" when it
// reads. Pure: for tests.
std::string CheckMoveCommand(const rmc_lcm::move_command_t& command);

// What is wrong with it against the limits that need no reading of the arm: an absolute target beyond the joint
// limits (less the command margin), a relative step or straight-line step larger than the largest of one move.
std::string CheckMoveAgainstLimits(const rmc_lcm::move_command_t& command, const MotionLimits& limits);

class BridgeGate {
 public:
  BridgeGate(AuthKey key, std::string sender, int64_t session_id, double max_command_age_s, MotionLimits limits);

  // "" when `command` may be executed (and it is then the last admitted); otherwise why not, for move_status_t's
  // reason. `now_utime`: the bridge's clock, us since the Unix epoch.
  std::string Admit(const rmc_lcm::move_command_t& command, int64_t now_utime);
  // Whether the tag is right: only then may the bridge answer for the command id at all.
  bool Authentic(const rmc_lcm::move_command_t& command) const { return VerifyMoveCommand(command, key_); }

  int64_t session_id() const { return session_id_; }
  const std::string& sender() const { return sender_; }
  int64_t sender_session() const { return sender_session_; }
  int64_t last_command_id() const { return last_command_id_; }
  const AuthKey& key() const { return key_; }

 private:
  AuthKey key_;
  std::string sender_;
  int64_t session_id_;
  double max_command_age_s_;
  MotionLimits limits_;
  int64_t sender_session_ = 0;      // the current sender session, 0 before the first admitted command
  int64_t last_command_id_ = 0;     // the highest id admitted in it
  std::set<int64_t> retired_;       // sender sessions replaced by a newer one: never admitted again
};

}  // namespace rmc::lab

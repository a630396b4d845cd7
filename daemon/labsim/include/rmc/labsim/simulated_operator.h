// The simulated operator: asked for placement i (by rmcd's campaign_status_t in auto mode, by a person's "place i"
// in manual mode), puts the ruler on the table at its true pose, jogs the real arm with the teach pendant to the
// taught pose (SimulatedLab::TaughtJoints), waits until the arm is at rest there (and the bridge's joint_state_t
// shows it), and then confirms with campaign_command_t COMMAND_CONFIRM_PLACEMENT index i. A state machine polled
// by the simulator's loop: it never blocks.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rmc/lab/c500c_emulator.h"
#include "rmc/labsim/labsim_config.h"
#include "rmc/labsim/simulated_lab.h"
#include "rmc_lcm/campaign_command_t.hpp"
#include "rmc_lcm/campaign_status_t.hpp"
#include "rmc_lcm/joint_state_t.hpp"

namespace rmc::lab {

class SimulatedOperator {
 public:
  using Clock = std::chrono::steady_clock;

  SimulatedOperator(SimulatedLab& lab, C500cEmulator& emulator, OperatorSettings settings);

  // Auto mode: a status WAITING_FOR_PLACEMENT i asks for placement i (again, if the last confirmation of i is older
  // than confirm_retry_s); anything else is only noted. Manual mode ignores statuses.
  void OnStatus(const rmc_lcm::campaign_status_t& status, Clock::time_point now);
  void OnJointState(const rmc_lcm::joint_state_t& state);
  // Places ruler i, teaches, confirms (manual "place i", or from OnStatus). "" when under way, otherwise why not
  // (no such placement, busy with another).
  std::string Request(int placement, Clock::time_point now);

  // Advances the work; returns the confirmation to publish when one is due. `events` gets a line per step.
  std::optional<rmc_lcm::campaign_command_t> Poll(Clock::time_point now, std::vector<std::string>* events);

  bool busy() const { return stage_ != Stage::kIdle; }
  int confirmations() const { return static_cast<int>(next_command_id_ - 1); }

 private:
  enum class Stage {
    kIdle,
    kWaitForArm,         // the arm is moving (rmcd's move); jog when it stops
    kJogging,            // the pendant's motion runs
    kWaitForJointState,  // at rest at the taught pose; waiting for the bridge to report it
  };

  bool AtTarget(const JointVector& q) const;

  SimulatedLab& lab_;
  C500cEmulator& emulator_;
  const OperatorSettings settings_;
  Stage stage_ = Stage::kIdle;
  int placement_ = -1;
  JointVector target_{};
  JointVector at_rest_{};
  std::optional<rmc_lcm::joint_state_t> last_joint_state_;
  int64_t joint_states_seen_ = 0;
  int64_t joint_states_at_rest_ = 0;  // joint_states_seen_ when the arm came to rest
  int last_confirmed_ = -1;
  Clock::time_point last_confirmed_at_{};
  int64_t next_command_id_ = 1;
};

}  // namespace rmc::lab

// The simulated operator (simulated_operator.h).
#include "rmc/labsim/simulated_operator.h"

#include <cmath>
#include <stdexcept>

namespace rmc::lab {

namespace {

// The wire carries joint angles to 0.00005 deg (0.87 urad): what the bridge reports of a joint at rest.
constexpr double kWireJointResolutionRad = 1e-6;

int64_t NowUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

SimulatedOperator::SimulatedOperator(SimulatedLab& lab, C500cEmulator& emulator, OperatorSettings settings)
    : lab_(lab), emulator_(emulator), settings_(settings) {}

bool SimulatedOperator::AtTarget(const JointVector& q) const {
  // The jog ends within the wire's resolution of the target, then the joints settle with the repeatability noise:
  // six sigma of it is "there"; anything further means the arm was moved by someone else.
  const double tolerance = 2.0 * kWireJointResolutionRad + 6.0 * lab_.arm()->repeatability_rad();
  for (int j = 0; j < 6; ++j) {
    if (!(std::abs(q[j] - target_[j]) <= tolerance)) return false;
  }
  return true;
}

void SimulatedOperator::OnStatus(const rmc_lcm::campaign_status_t& status, Clock::time_point now) {
  if (settings_.mode != OperatorMode::kAuto) return;
  if (status.state != rmc_lcm::campaign_status_t::STATE_WAITING_FOR_PLACEMENT) return;
  if (busy()) return;  // one placement at a time; rmcd's next status asks again if it still waits
  const int placement = status.placement_index;
  if (placement == last_confirmed_ && now - last_confirmed_at_ < std::chrono::duration<double>(settings_.confirm_retry_s)) {
    return;  // confirmed a moment ago: rmcd's status may simply be older than our confirmation
  }
  Request(placement, now);
}

void SimulatedOperator::OnJointState(const rmc_lcm::joint_state_t& state) {
  if (state.num_joints != 6 || state.actual_rad.size() != 6) return;
  last_joint_state_ = state;
  ++joint_states_seen_;
}

std::string SimulatedOperator::Request(int placement, Clock::time_point /*now*/) {
  if (busy()) return "busy with placement " + std::to_string(placement_);
  if (placement < 0 || placement >= lab_.num_placements()) {
    return "placement " + std::to_string(placement) + " does not exist (the plan has " +
           std::to_string(lab_.num_placements()) + ", from 0)";
  }
  try {
    target_ = lab_.TaughtJoints(placement);
  } catch (const std::exception& error) {
    return error.what();
  }
  lab_.PlaceRuler(placement);
  placement_ = placement;
  stage_ = Stage::kWaitForArm;
  return "";
}

std::optional<rmc_lcm::campaign_command_t> SimulatedOperator::Poll(Clock::time_point now,
                                                                     std::vector<std::string>* events) {
  const std::string which = "operator, placement " + std::to_string(placement_);
  switch (stage_) {
    case Stage::kIdle:
      return std::nullopt;
    case Stage::kWaitForArm: {
      if (emulator_.moving()) return std::nullopt;
      const std::string problem = emulator_.Jog(target_);
      if (!problem.empty()) {
        events->push_back(which + ": the jog to the taught pose was refused: " + problem);
        stage_ = Stage::kIdle;
        return std::nullopt;
      }
      events->push_back(which + ": ruler placed, jogging to the taught pose");
      stage_ = Stage::kJogging;
      return std::nullopt;
    }
    case Stage::kJogging: {
      if (emulator_.moving()) return std::nullopt;
      const JointVector q = emulator_.actual_joints();
      if (!AtTarget(q)) {
        events->push_back(which + ": the arm is not at the taught pose after the jog; jogging again");
        stage_ = Stage::kWaitForArm;
        return std::nullopt;
      }
      at_rest_ = q;
      joint_states_at_rest_ = joint_states_seen_;
      stage_ = Stage::kWaitForJointState;
      events->push_back(which + ": at the taught pose" +
                        (settings_.wait_for_joint_state ? ", waiting for the joint state to show it" : ""));
      [[fallthrough]];
    }
    case Stage::kWaitForJointState: {
      if (emulator_.moving()) {
        stage_ = Stage::kWaitForArm;  // moved away before the confirmation: teach again
        return std::nullopt;
      }
      if (settings_.wait_for_joint_state) {
        if (joint_states_seen_ <= joint_states_at_rest_ || !last_joint_state_ || last_joint_state_->moving) {
          return std::nullopt;
        }
        for (int j = 0; j < 6; ++j) {
          if (!(std::abs(last_joint_state_->actual_rad[j] - at_rest_[j]) <= kWireJointResolutionRad)) {
            return std::nullopt;
          }
        }
      }
      rmc_lcm::campaign_command_t command;
      command.schema_version = rmc_lcm::campaign_command_t::SCHEMA_VERSION;
      command.utime = NowUtime();
      command.command_id = next_command_id_++;
      command.sender = "rmc-labsim";
      command.command = rmc_lcm::campaign_command_t::COMMAND_CONFIRM_PLACEMENT;
      command.index = placement_;
      command.argument = "";
      events->push_back(which + ": confirmed (command " + std::to_string(command.command_id) + ")");
      last_confirmed_ = placement_;
      last_confirmed_at_ = now;
      stage_ = Stage::kIdle;
      return command;
    }
  }
  return std::nullopt;
}

}  // namespace rmc::lab

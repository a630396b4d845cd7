#include "rmc/rmcd/campaign_machine.h"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <exception>
#include <string>
#include <utility>

#include "rmc/core/campaign_simulation.h"
#include "rmc/core/inverse_kinematics.h"
#include "rmc/core/parameters.h"
#include "rmc/core/rigid_transform.h"
#include "rmc/core/ruler_model.h"
#include "rmc/lab/lcm_channels.h"
#include "rmc_lcm/capture_request_t.hpp"
#include "rmc_lcm/move_command_t.hpp"

namespace rmc::lab {
namespace {

using StatusMsg = rmc_lcm::campaign_status_t;
using Command = rmc_lcm::campaign_command_t;

constexpr size_t kMaxErrors = 10;
constexpr char kSender[] = "rmcd";

int64_t Micros(double seconds) { return static_cast<int64_t>(std::llround(seconds * 1e6)); }

std::string Number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.6g", value);
  return text;
}

// "placement 2 ('hole-2'), step 14"
std::string Where(const RmcdConfig& config, int placement, int step) {
  std::string out = "placement " + std::to_string(placement);
  if (placement >= 0 && placement < static_cast<int>(config.placements.size())) {
    out += " ('" + config.placements[static_cast<size_t>(placement)].name + "')";
  }
  if (step >= 0) out += ", step " + std::to_string(step);
  return out;
}

int ImagesOf(const RulerPlacement& placement) {
  return 1 + placement.steps + static_cast<int>(placement.pivot_turns_rad.size());
}

}  // namespace

RepeatabilityResult ComputeRepeatability(const std::vector<std::array<double, 3>>& positions_m) {
  RepeatabilityResult r;
  r.positions_m = positions_m;
  const double n = static_cast<double>(positions_m.size());
  if (positions_m.size() < 2) return r;
  for (const auto& p : positions_m)
    for (size_t i = 0; i < 3; ++i) r.mean_m[i] += p[i] / n;
  std::vector<double> distances;
  for (const auto& p : positions_m) {
    distances.push_back(std::hypot(p[0] - r.mean_m[0], p[1] - r.mean_m[1], p[2] - r.mean_m[2]));
  }
  for (double l : distances) r.mean_distance_m += l / n;
  double sum = 0.0;
  for (double l : distances) sum += (l - r.mean_distance_m) * (l - r.mean_distance_m);
  r.sigma_distance_m = std::sqrt(sum / (n - 1.0));
  r.rp_m = r.mean_distance_m + 3.0 * r.sigma_distance_m;
  return r;
}

CampaignMachine::CampaignMachine(RmcdConfig config)
    : config_(std::move(config)), fk_nominal_(config_.nominal), state_(StatusMsg::STATE_IDLE) {}

template <typename Message>
void CampaignMachine::Emit(const std::string& channel, const Message& message) {
  OutMessage out;
  out.channel = channel;
  out.bytes.resize(static_cast<size_t>(message.getEncodedSize()));
  message.encode(out.bytes.data(), 0, static_cast<int>(out.bytes.size()));
  outbox_.push_back(std::move(out));
}

std::vector<OutMessage> CampaignMachine::TakeMessages() { return std::exchange(outbox_, {}); }

std::optional<MeasureRequest> CampaignMachine::TakeMeasureRequest() { return std::exchange(measure_request_, {}); }

bool CampaignMachine::TakeSolveRequest() { return std::exchange(solve_request_, false); }

bool CampaignMachine::Finished() const {
  return state_ == StatusMsg::STATE_DONE || state_ == StatusMsg::STATE_ABORTED || state_ == StatusMsg::STATE_FAILED;
}

bool CampaignMachine::CanStart() const { return state_ == StatusMsg::STATE_IDLE || Finished(); }

bool CampaignMachine::WantsRequest(int64_t request_id) const {
  return request_id != 0 && request_id == request_id_ && phase_ == Phase::kCapturing;
}

int64_t CampaignMachine::NextId(int64_t now) {
  // Ids start from the clock so that they keep increasing over restarts and campaigns: the bridge answers a
  // repeated id from its memory instead of moving.
  next_id_ = std::max(next_id_, now);
  return next_id_++;
}

void CampaignMachine::Error(const std::string& error) {
  errors_.push_back(error);
  while (errors_.size() > kMaxErrors) errors_.pop_front();
}

void CampaignMachine::NoteError(const std::string& error, int64_t now) {
  Error(error);
  EmitStatusIfChanged(now);
}

void CampaignMachine::Fail(const std::string& reason, int64_t now) {
  if (Active()) {
    Error(reason);
    Finish(StatusMsg::STATE_FAILED, reason);
  }
  EmitStatusIfChanged(now);
}

void CampaignMachine::Acknowledge(const Command& command, const std::string& result) {
  last_command_id_ = command.command_id;
  last_command_result_ = result;
}

void CampaignMachine::Refuse(const Command& command, const std::string& reason, int64_t now) {
  Acknowledge(command, reason);
  EmitStatusIfChanged(now);
}

StatusMsg CampaignMachine::Status(int64_t now) const {
  StatusMsg s;
  s.schema_version = StatusMsg::SCHEMA_VERSION;
  s.utime = now;
  s.state = state_;
  s.campaign = campaign_name_;
  s.kind = campaign_name_.empty() ? "" : (repeatability_ ? "repeatability" : "calibration");
  s.placement_index = placement_;
  s.num_placements = campaign_name_.empty() ? 0 : (repeatability_ ? 1 : static_cast<int>(config_.placements.size()));
  const bool stepping = !targets_.empty() && cursor_ < targets_.size();
  s.step_index = stepping ? targets_[cursor_].step : -1;
  s.num_steps = 0;
  if (placement_ >= 0 && placement_ < static_cast<int>(config_.placements.size())) {
    s.num_steps = repeatability_ ? 6 * config_.repeatability.cycles
                                 : ImagesOf(config_.placements[static_cast<size_t>(placement_)]);
  }
  s.measurements_done =
      static_cast<int>(repeatability_ ? repeat_positions_m_.size() : observations_.size());
  s.measurements_total = measurements_total_;
  s.last_command_id = last_command_id_;
  s.last_command_result = last_command_result_;
  s.reason = holding_.empty() ? reason_ : reason_ + " (" + holding_ + ")";
  s.errors.assign(errors_.begin(), errors_.end());
  s.num_errors = static_cast<int>(s.errors.size());
  return s;
}

void CampaignMachine::EmitStatusIfChanged(int64_t now) {
  StatusMsg s = Status(now);
  if (last_status_) {
    StatusMsg previous = *last_status_;
    previous.utime = s.utime;
    if (previous.getEncodedSize() == s.getEncodedSize()) {
      std::vector<uint8_t> a(static_cast<size_t>(s.getEncodedSize())), b(a.size());
      previous.encode(a.data(), 0, static_cast<int>(a.size()));
      s.encode(b.data(), 0, static_cast<int>(b.size()));
      if (a == b) return;
    }
  }
  last_status_ = s;
  Emit(channels::kCampaignStatus, s);
}

// ---------------------------------------------------------------------------------------------------------------
// Commands.

void CampaignMachine::OnCampaignCommand(const Command& command, int64_t now) {
  Advance(now);
  switch (command.command) {
    case Command::COMMAND_START:
    case Command::COMMAND_START_REPEATABILITY: {
      const bool repeat = command.command == Command::COMMAND_START_REPEATABILITY;
      if (!CanStart()) {
        Acknowledge(command, "refused: campaign '" + campaign_name_ + "' is under way (abort it first)");
      } else if (command.argument.empty()) {
        Acknowledge(command, "refused: a start needs the campaign's name as its argument");
      } else {
        Start(command, repeat, now);
      }
      break;
    }
    case Command::COMMAND_CONFIRM_PLACEMENT:
      Confirm(command, now);
      break;
    case Command::COMMAND_PAUSE:
      if (state_ != StatusMsg::STATE_STEPPING) {
        Acknowledge(command, "refused: nothing to pause (not stepping)");
      } else {
        Acknowledge(command, "ok");
        pause_requested_ = true;
        // Nothing is moving or being measured: hold at once.
        if (phase_ == Phase::kNeedMove) Pause("paused by the operator", now);
      }
      break;
    case Command::COMMAND_RESUME:
      if (state_ != StatusMsg::STATE_PAUSED && state_ != StatusMsg::STATE_ESTOPPED) {
        Acknowledge(command, "refused: nothing to resume (not paused or e-stopped)");
      } else {
        Acknowledge(command, "ok");
        state_ = StatusMsg::STATE_STEPPING;
        reason_ = "stepping along " + Where(config_, placement_, -1);
        phase_ = Phase::kNeedMove;
        pause_requested_ = false;
        move_failures_ = 0;
        capture_failures_ = 0;
      }
      break;
    case Command::COMMAND_ABORT:
      if (!Active()) {
        Acknowledge(command, "refused: no campaign under way");
      } else {
        Acknowledge(command, "ok");
        Finish(StatusMsg::STATE_ABORTED, "aborted by the operator (" + command.sender + ")");
      }
      break;
    case Command::COMMAND_ESTOP:
      // At once, whatever the state: forget the move in flight, command nothing further.
      Acknowledge(command, "ok");
      if (Active()) {
        state_ = StatusMsg::STATE_ESTOPPED;
        reason_ = "e-stop by " + command.sender + ": no move is commanded until RESUME";
        phase_ = Phase::kNone;
        move_id_ = 0;
        request_id_ = 0;
        measure_request_.reset();
        holding_.clear();
      }
      break;
    default:
      Acknowledge(command, "refused: unknown command " + std::to_string(static_cast<int>(command.command)));
  }
  Advance(now);
  EmitStatusIfChanged(now);
}

void CampaignMachine::Start(const Command& command, bool repeatability, int64_t now) {
  Acknowledge(command, "ok");
  campaign_name_ = command.argument;
  repeatability_ = repeatability;
  state_ = StatusMsg::STATE_WAITING_FOR_PLACEMENT;
  placement_ = 0;
  targets_.clear();
  cursor_ = 0;
  phase_ = Phase::kNone;
  pause_requested_ = false;
  holding_.clear();
  observations_.clear();
  reference_axis_x_m_.assign(config_.placements.size(), 0.0);
  repeat_positions_m_.clear();
  repeatability_result_.reset();
  errors_.clear();
  measurements_total_ = 0;
  if (repeatability) {
    measurements_total_ = 6 * config_.repeatability.cycles;
  } else {
    for (const RulerPlacement& p : config_.placements) measurements_total_ += ImagesOf(p);
  }
  next_id_ = std::max(next_id_, now);
  reason_ = "waiting for placement 0: put the ruler, teach the reference pose, then CONFIRM_PLACEMENT 0";
}

void CampaignMachine::Confirm(const Command& command, int64_t now) {
  if (state_ != StatusMsg::STATE_WAITING_FOR_PLACEMENT) {
    Acknowledge(command, "refused: not waiting for a placement");
    return;
  }
  if (command.index != placement_) {
    Acknowledge(command, "refused: waiting for placement " + std::to_string(placement_) + ", not " +
                             std::to_string(command.index));
    return;
  }
  if (!joint_state_ || now - joint_state_utime_ > Micros(config_.timeouts.joint_state_s)) {
    Acknowledge(command, "refused: no joint state from the controller in the last " +
                             Number(config_.timeouts.joint_state_s) + " s, so the taught pose is unknown");
    return;
  }
  if (joint_state_->num_joints != 6) {
    Acknowledge(command, "refused: the joint state has " + std::to_string(joint_state_->num_joints) + " joints");
    return;
  }
  JointVector q_taught{};
  std::copy(joint_state_->actual_rad.begin(), joint_state_->actual_rad.end(), q_taught.begin());
  const std::string problem = PlanTargets(q_taught);
  if (!problem.empty()) {
    Acknowledge(command, "refused: " + problem);
    Error(problem);
    return;
  }
  Acknowledge(command, "ok");
  state_ = StatusMsg::STATE_STEPPING;
  reason_ = "stepping along " + Where(config_, placement_, -1);
  phase_ = Phase::kNeedMove;
  move_failures_ = 0;
  capture_failures_ = 0;
}

std::string CampaignMachine::PlanTargets(const JointVector& q_taught) {
  const RulerPlacement& placement = config_.placements[static_cast<size_t>(placement_)];
  const std::string label = Where(config_, placement_, -1);
  std::vector<Target> targets;
  try {
    if (repeatability_) {
      // ISO 9283: the taught pose approached from offset poses along +-x, +-y, +-z of the world, by the nominal IK.
      const InverseKinematics ik(config_.nominal);
      const Frame<double> taught = fk_nominal_.Tool(q_taught.data());
      const double d = config_.repeatability.approach_m;
      const double offsets[6][3] = {{d, 0, 0}, {-d, 0, 0}, {0, d, 0}, {0, -d, 0}, {0, 0, d}, {0, 0, -d}};
      int step = 0;
      for (int cycle = 0; cycle < config_.repeatability.cycles; ++cycle) {
        for (const auto& offset : offsets) {
          Frame<double> approach = taught;
          approach.p += Vec3<double>(offset[0], offset[1], offset[2]);
          const IkResult ik_result = ik.SolveNearest(approach, q_taught);
          if (ik_result.status != IkStatus::kOk) {
            return label + ": an approach pose cannot be reached: " + ik_result.message;
          }
          targets.push_back({ik_result.solutions.front().q, false, step});
          targets.push_back({q_taught, true, step});
          ++step;
        }
      }
    } else {
      const std::vector<JointVector> path = CommandedRulerPath(config_.nominal, placement, q_taught, label);
      for (size_t k = 0; k < path.size(); ++k) targets.push_back({path[k], true, static_cast<int>(k)});
    }
  } catch (const std::exception& e) {
    return e.what();
  }
  for (const Target& t : targets) {
    const std::string problem = CheckTarget(t.q, false);
    if (!problem.empty()) return Where(config_, placement_, t.step) + ": " + problem;
  }
  targets_ = std::move(targets);
  cursor_ = 0;
  return "";
}

// ---------------------------------------------------------------------------------------------------------------
// Safety.

std::string CampaignMachine::CheckTarget(const JointVector& q, bool check_step) const {
  for (size_t j = 0; j < 6; ++j) {
    const JointLimit& limit = config_.nominal.joint_limits[j];
    if (!std::isfinite(q[j]) || q[j] < limit.lower || q[j] > limit.upper) {
      return "joint " + std::to_string(j + 1) + " target " + Number(q[j]) + " rad is outside its limits [" +
             Number(limit.lower) + ", " + Number(limit.upper) + "]";
    }
  }
  const Vec3<double> p = fk_nominal_.Tool(q.data()).p;
  const SafetyLimits& s = config_.safety;
  for (int i = 0; i < 3; ++i) {
    if (!(p[i] >= s.workspace_min_m[static_cast<size_t>(i)] && p[i] <= s.workspace_max_m[static_cast<size_t>(i)])) {
      return std::string("the tool would be at ") + "xyz"[i] + " = " + Number(p[i]) +
             " m, outside the workspace box [" + Number(s.workspace_min_m[static_cast<size_t>(i)]) + ", " +
             Number(s.workspace_max_m[static_cast<size_t>(i)]) + "]";
    }
  }
  if (check_step) {
    if (!position_) return "the joints' position is unknown (no joint state)";
    for (size_t j = 0; j < 6; ++j) {
      const double change = std::abs(q[j] - (*position_)[j]);
      if (change > s.max_joint_step_rad[j]) {
        return "joint " + std::to_string(j + 1) + " would move by " + Number(change) + " rad, more than " +
               "max_joint_step_rad " + Number(s.max_joint_step_rad[j]);
      }
    }
  }
  return "";
}

bool CampaignMachine::BridgeFresh(int64_t now, std::string* why) const {
  if (bridge_heartbeat_utime_ == 0 || now - bridge_heartbeat_utime_ > Micros(config_.safety.heartbeat_stale_s)) {
    *why = "waiting for a heartbeat of " + config_.bridge_source + " (none in the last " +
           Number(config_.safety.heartbeat_stale_s) + " s)";
    return false;
  }
  if (bridge_health_ == rmc_lcm::heartbeat_t::HEALTH_FAULT) {
    *why = config_.bridge_source + " reports a fault: " + bridge_detail_;
    return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------------------------
// Stepping.

void CampaignMachine::Advance(int64_t now) {
  if (state_ != StatusMsg::STATE_STEPPING) {
    holding_.clear();
    return;
  }
  if ((phase_ == Phase::kMoving || phase_ == Phase::kCapturing) && now > deadline_) {
    if (phase_ == Phase::kMoving) {
      MoveFailed("no FINISHED status for move " + std::to_string(move_id_) + " within " +
                     Number(config_.timeouts.move_s) + " s",
                 now);
    } else {
      CaptureFailed(std::string("timeout: ") + (frame_ ? "" : "no frame") + (!frame_ && !reading_ ? ", " : "") +
                        (reading_ ? "" : "no displacement reading") + " within " +
                        Number(config_.timeouts.capture_s) + " s",
                    now);
    }
  }
  if (state_ == StatusMsg::STATE_STEPPING && phase_ == Phase::kNeedMove) {
    if (pause_requested_) {
      Pause("paused by the operator", now);
      return;
    }
    std::string why;
    if (!BridgeFresh(now, &why)) {
      holding_ = why;
      return;
    }
    if (now < move_not_before_) {
      holding_ = "the move again in " + Number(static_cast<double>(move_not_before_ - now) * 1e-6) + " s";
      return;
    }
    holding_.clear();
    CommandMove(now);
  }
}

void CampaignMachine::CommandMove(int64_t now) {
  const Target& target = targets_[cursor_];
  const std::string problem = CheckTarget(target.q, true);
  if (!problem.empty()) {
    Pause("safety: move of " + Where(config_, placement_, target.step) + " refused: " + problem, now);
    return;
  }
  rmc_lcm::move_command_t command;
  command.schema_version = rmc_lcm::move_command_t::SCHEMA_VERSION;
  command.utime = now;
  command.command_id = NextId(now);
  command.sender = kSender;
  command.kind = rmc_lcm::move_command_t::KIND_JOINT_ABSOLUTE;
  command.num_joints = 6;
  command.joint_rad.assign(target.q.begin(), target.q.end());
  for (int i = 0; i < 3; ++i) command.delta_xyz_m[i] = command.delta_yaw_pitch_roll_rad[i] = 0.0;
  command.speed_percent = config_.move_speed_percent;
  command.timeout_s = config_.timeouts.move_s;
  // The daemon fills these when it publishes (it holds the key and knows the bridge's session).
  command.bridge_session = 0;
  command.sender_session = 0;
  for (auto& byte : command.auth_tag) byte = 0;
  move_id_ = command.command_id;
  deadline_ = now + Micros(config_.timeouts.move_s);
  phase_ = Phase::kMoving;
  Emit(channels::kMoveCommand, command);
}

// Notes a failure of the current step's move or capture; true when it has failed more than `retries` times, and the
// campaign is then paused.
bool CampaignMachine::TooManyFailures(const char* what, int* failures, int retries, const std::string& why,
                                      int64_t now) {
  const std::string where = Where(config_, placement_, targets_[cursor_].step);
  Error(where + ": " + why);
  ++*failures;
  if (*failures <= retries) return false;
  Pause(std::string(what) + " of " + where + " failed " + std::to_string(*failures) + " times; last: " + why, now);
  return true;
}

void CampaignMachine::MoveFailed(const std::string& why, int64_t now) {
  move_id_ = 0;
  if (TooManyFailures("move", &move_failures_, config_.retries.move, why, now)) return;
  phase_ = Phase::kNeedMove;  // commanded again (a new id) by Advance, after the delay
  move_not_before_ = now + Micros(config_.retries.move_delay_s);
}

void CampaignMachine::RequestCapture(int64_t now) {
  rmc_lcm::capture_request_t request;
  request.schema_version = rmc_lcm::capture_request_t::SCHEMA_VERSION;
  request.utime = now;
  request.request_id = NextId(now);
  request.want_frame = true;
  request.want_displacement = true;
  request.exposure_s = 0.0;
  request_id_ = request.request_id;
  deadline_ = now + Micros(config_.timeouts.capture_s);
  frame_.reset();
  reading_.reset();
  phase_ = Phase::kCapturing;
  Emit(channels::kCaptureRequest, request);
}

void CampaignMachine::CaptureFailed(const std::string& why, int64_t now) {
  request_id_ = 0;
  if (TooManyFailures("frame", &capture_failures_, config_.retries.capture, why, now)) return;
  RequestCapture(now);
}

void CampaignMachine::Pause(const std::string& reason, int64_t now) {
  state_ = StatusMsg::STATE_PAUSED;
  reason_ = reason;
  phase_ = Phase::kNone;
  pause_requested_ = false;
  holding_.clear();
  move_id_ = 0;
  request_id_ = 0;
  (void)now;
}

void CampaignMachine::Finish(State state, const std::string& reason) {
  state_ = state;
  reason_ = reason;
  phase_ = Phase::kNone;
  holding_.clear();
  move_id_ = 0;
  request_id_ = 0;
  measure_request_.reset();
}

void CampaignMachine::OnMoveStatus(const rmc_lcm::move_status_t& status, int64_t now) {
  Advance(now);
  if (phase_ == Phase::kMoving && status.command_id == move_id_) {
    if (status.state == rmc_lcm::move_status_t::STATE_FINISHED) {
      if (status.num_joints == 6) {
        JointVector q{};
        std::copy(status.final_actual_rad.begin(), status.final_actual_rad.end(), q.begin());
        position_ = q;
      }
      move_id_ = 0;
      move_failures_ = 0;
      if (targets_[cursor_].capture) {
        capture_failures_ = 0;
        RequestCapture(now);
      } else {
        ++cursor_;  // an approach pose: nothing to measure
        phase_ = Phase::kNeedMove;
      }
    } else if (status.state == rmc_lcm::move_status_t::STATE_REJECTED) {
      // Not executed: a controller error, the bridge busy or its link down. Retried like a failure, since a
      // transient refusal must not stop a night's campaign; a target the controller will never take pauses it
      // once the retries are used.
      MoveFailed("move " + std::to_string(status.command_id) + " rejected: " +
                     (status.controller_error.empty() ? status.reason
                                                      : status.controller_error + " (" + status.reason + ")"),
                 now);
    } else if (status.state == rmc_lcm::move_status_t::STATE_FAILED) {
      MoveFailed("move " + std::to_string(status.command_id) + " failed: " + status.reason, now);
    }
  }
  Advance(now);
  EmitStatusIfChanged(now);
}

void CampaignMachine::OnJointState(const rmc_lcm::joint_state_t& state, int64_t now) {
  Advance(now);
  joint_state_ = state;
  joint_state_utime_ = now;
  if (state.num_joints == 6 && !state.moving) {
    JointVector q{};
    std::copy(state.actual_rad.begin(), state.actual_rad.end(), q.begin());
    position_ = q;
  }
  Advance(now);
  EmitStatusIfChanged(now);
}

void CampaignMachine::OnHeartbeat(const rmc_lcm::heartbeat_t& heartbeat, int64_t now) {
  Advance(now);
  if (heartbeat.source == config_.bridge_source) {
    bridge_heartbeat_utime_ = now;
    bridge_health_ = heartbeat.health;
    bridge_detail_ = heartbeat.detail;
  }
  Advance(now);
  EmitStatusIfChanged(now);
}

void CampaignMachine::OnTime(int64_t now) {
  Advance(now);
  EmitStatusIfChanged(now);
}

void CampaignMachine::OnCameraFrame(const rmc_lcm::camera_frame_t& frame, int64_t now) {
  Advance(now);
  if (WantsRequest(frame.request_id) && !frame_) {
    frame_ = frame;
    TryMeasure();
  }
  EmitStatusIfChanged(now);
}

void CampaignMachine::OnDisplacement(const rmc_lcm::displacement_reading_t& reading, int64_t now) {
  Advance(now);
  if (WantsRequest(reading.request_id) && !reading_) {
    if (reading.status != rmc_lcm::displacement_reading_t::STATUS_OK || !std::isfinite(reading.distance_m)) {
      CaptureFailed("displacement reading " + std::to_string(reading.sequence) + " not OK: " +
                        (reading.reason.empty() ? "status " + std::to_string(static_cast<int>(reading.status))
                                                : reading.reason),
                    now);
    } else {
      reading_ = reading;
      TryMeasure();
    }
  }
  Advance(now);
  EmitStatusIfChanged(now);
}

void CampaignMachine::TryMeasure() {
  if (phase_ != Phase::kCapturing || !frame_ || !reading_) return;
  phase_ = Phase::kMeasuring;
  const Target& target = targets_[cursor_];
  MeasureRequest request;
  request.request_id = request_id_;
  request.placement = placement_;
  request.step = target.step;
  request.first_of_placement = cursor_ == 0 || repeatability_;
  request.frame = std::move(*frame_);
  frame_.reset();
  request.distance_m = reading_->distance_m;
  if (repeatability_) {
    // The taught pose is centred on graduation 0.
    request.prior_axis_x_m = 0.0;
  } else if (target.step == 0) {
    request.prior_axis_x_m = 0.0;
  } else {
    // The reference image's measured position plus the commanded displacement since it, along the nominal ruler.
    const RulerPlacement& placement = config_.placements[static_cast<size_t>(placement_)];
    const Frame<double> X_world_ruler = FrameOf(placement.nominal_pose);
    Vec3<double> now_offset, reference_offset;
    if (RulerOffset(fk_nominal_.Tool(target.q.data()), X_world_ruler, 0.0, &now_offset) &&
        RulerOffset(fk_nominal_.Tool(targets_.front().q.data()), X_world_ruler, 0.0, &reference_offset)) {
      request.prior_axis_x_m =
          reference_axis_x_m_[static_cast<size_t>(placement_)] + now_offset.x() - reference_offset.x();
    }
  }
  measure_request_ = std::move(request);
}

void CampaignMachine::OnRulerMeasurement(const rmc_lcm::ruler_measurement_t& m, int64_t now) {
  Advance(now);
  if (phase_ != Phase::kMeasuring || m.request_id != request_id_) {
    EmitStatusIfChanged(now);
    return;
  }
  if (m.status != rmc_lcm::ruler_measurement_t::STATUS_OK) {
    phase_ = Phase::kCapturing;  // CaptureFailed asks again
    CaptureFailed("frame " + std::to_string(m.frame_sequence) + " not measured: " + m.reason, now);
    Advance(now);
    EmitStatusIfChanged(now);
    return;
  }
  const Target& target = targets_[cursor_];
  // The pierce point's position along the ruler from graduation 0 (the vision graduation's pitch is the ruler's).
  const double axis_x_m = m.graduation_index * config_.ruler.pitch_m + m.along_offset_m;
  if (repeatability_) {
    repeat_positions_m_.push_back({axis_x_m, m.across_offset_m, m.distance_m});
  } else {
    const RulerPlacement& placement = config_.placements[static_cast<size_t>(placement_)];
    if (target.step == 0) reference_axis_x_m_[static_cast<size_t>(placement_)] = axis_x_m;
    RulerObservation o;
    o.placement = placement_;
    o.step = target.step;
    // core's convention (ruler_model.h): the offset from the placement's graduation nearest the pierce point.
    o.graduation = static_cast<int>(std::lround(axis_x_m / placement.pitch_m));
    o.q = target.q;
    o.offset_m = {axis_x_m - o.graduation * placement.pitch_m, m.across_offset_m, m.distance_m};
    observations_.push_back(o);
  }
  request_id_ = 0;
  capture_failures_ = 0;
  StepMeasured(now);
  Advance(now);
  EmitStatusIfChanged(now);
}

void CampaignMachine::StepMeasured(int64_t now) {
  ++cursor_;
  phase_ = Phase::kNeedMove;
  if (cursor_ < targets_.size()) {
    if (pause_requested_) Pause("paused by the operator", now);
    return;
  }
  targets_.clear();
  cursor_ = 0;
  phase_ = Phase::kNone;
  if (repeatability_) {
    repeatability_result_ = ComputeRepeatability(repeat_positions_m_);
    Finish(StatusMsg::STATE_DONE, "repeatability RP = " + Number(repeatability_result_->rp_m * 1e6) + " um over " +
                                   std::to_string(repeat_positions_m_.size()) + " approaches (ISO 9283)");
    return;
  }
  if (placement_ + 1 < static_cast<int>(config_.placements.size())) {
    ++placement_;
    state_ = StatusMsg::STATE_WAITING_FOR_PLACEMENT;
    reason_ = "waiting for placement " + std::to_string(placement_) + " ('" +
              config_.placements[static_cast<size_t>(placement_)].name +
              "'): put the ruler, teach the reference pose, then CONFIRM_PLACEMENT " + std::to_string(placement_);
    return;
  }
  state_ = StatusMsg::STATE_SOLVING;
  reason_ = "solving: " + std::to_string(observations_.size()) + " measurements";
  solve_request_ = true;
}

void CampaignMachine::OnCalibrationResult(const rmc_lcm::calibration_result_t& result, int64_t now) {
  Advance(now);
  if (state_ == StatusMsg::STATE_SOLVING && result.campaign == campaign_name_) {
    solve_request_ = false;
    if (result.success) {
      Finish(StatusMsg::STATE_DONE, "done: " + result.message);
    } else {
      Error("solve: " + result.message);
      Finish(StatusMsg::STATE_FAILED, "the solve did not succeed: " + result.message);
    }
  }
  EmitStatusIfChanged(now);
}

void CampaignMachine::OnResume(int64_t now) {
  next_id_ = std::max(next_id_, now);
  if (state_ == StatusMsg::STATE_STEPPING && (phase_ == Phase::kMoving || phase_ == Phase::kCapturing ||
                                           phase_ == Phase::kMeasuring)) {
    // Whatever was in flight is done again, under a new id: the move (to the same target), then its capture.
    Error("rmcd restarted during " + Where(config_, placement_, targets_[cursor_].step) + ": done again");
    move_id_ = 0;
    request_id_ = 0;
    frame_.reset();
    reading_.reset();
    measure_request_.reset();
    phase_ = Phase::kNeedMove;
  }
  if (state_ == StatusMsg::STATE_SOLVING) solve_request_ = true;
  Advance(now);
  EmitStatusIfChanged(now);
}

Campaign CampaignMachine::MeasuredCampaign() const {
  Campaign campaign;
  campaign.robot_name = config_.nominal.name;
  campaign.placements = config_.placements;
  campaign.ruler = observations_;
  campaign.noise = config_.noise;
  return campaign;
}

bool CampaignMachine::Reconfigure(const RmcdConfig& config, std::string* why) {
  if (Active()) {
    bool same = config.nominal.name == config_.nominal.name &&
                PackGeometry(config.nominal) == PackGeometry(config_.nominal) &&
                config.placements.size() == config_.placements.size();
    for (size_t p = 0; same && p < config.placements.size(); ++p) {
      same = config.placements[p].name == config_.placements[p].name;
    }
    if (!same) {
      *why = "campaign '" + campaign_name_ + "' is under way and the new configuration has another robot or " +
             "other placements; kept the old configuration";
      return false;
    }
  }
  config_ = config;
  fk_nominal_ = Kinematics(config_.nominal);
  return true;
}

}  // namespace rmc::lab

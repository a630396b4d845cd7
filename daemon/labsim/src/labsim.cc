// rmc-labsim's loop (labsim.h).
#include "rmc/labsim/labsim.h"

#include <algorithm>
#include <cmath>

#include "rmc/core/campaign_file.h"
#include "rmc/core/robot_file.h"
#include "rmc/lab/lcm_channels.h"
#include "rmc/lab/lcm_decode.h"
#include "rmc/labsim/control_command.h"
#include "rmc_lcm/campaign_command_t.hpp"
#include "rmc_lcm/campaign_status_t.hpp"
#include "rmc_lcm/heartbeat_t.hpp"
#include "rmc_lcm/joint_state_t.hpp"

namespace rmc::lab {

namespace {

int64_t NowUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::chrono::milliseconds Milliseconds(double seconds) {
  return std::chrono::milliseconds(std::llround(seconds * 1000.0));
}

// The controller's emulator, with the real robot's arm behind it; the pseudo-terminal opens here.
std::unique_ptr<C500cEmulator> MakeEmulator(SimulatedLab& lab, const LabsimConfig& config) {
  return std::make_unique<C500cEmulator>(lab.arm(), config.emulator);
}

}  // namespace

Labsim::Labsim(lcm::LCM& lcm, const LabsimConfig& config, Log log)
    : lcm_(lcm),
      config_(config),
      log_(std::move(log)),
      lab_(config),
      emulator_(MakeEmulator(lab_, config)),
      camera_(config),
      operator_(lab_, *emulator_, config.op),
      pending_faults_(config.controller_faults),
      start_(Clock::now()),
      start_utime_(NowUtime()),
      next_heartbeat_(start_) {
  if (!config.truth_path.empty()) SaveTruthFile(lab_.Truth(), config.truth_path);
  if (!config.nominal_robot_path.empty()) {
    RobotModel nominal = config.plan.nominal;
    nominal.sources["labsim"] = "The robot file " + config.plan.robot_path + " with the tool of the campaign plan " +
                                config.plan_path + " (written by rmc-labsim from " + config.source + ").";
    SaveRobotFile(nominal, config.nominal_robot_path);
  }
  std::stable_sort(pending_faults_.begin(), pending_faults_.end(),
                   [](const ControllerFault& a, const ControllerFault& b) { return a.at_s < b.at_s; });
  subscriptions_.push_back(std::make_unique<LcmSubscription>(
      lcm_, channels::kCaptureRequest,
      [this](const void* data, int size, const std::string& channel) { OnCaptureRequest(data, size, channel); }));
  subscriptions_.push_back(std::make_unique<LcmSubscription>(
      lcm_, channels::kCampaignStatus, [this](const void* data, int size, const std::string& channel) {
        std::string error;
        if (auto status = DecodeMessage<rmc_lcm::campaign_status_t>(channel, data, size, &error)) {
          operator_.OnStatus(*status, Clock::now());
        } else {
          last_bad_message_ = error;
          Note("ignored: " + error);
        }
      }));
  subscriptions_.push_back(std::make_unique<LcmSubscription>(
      lcm_, channels::kJointState, [this](const void* data, int size, const std::string& channel) {
        std::string error;
        if (auto state = DecodeMessage<rmc_lcm::joint_state_t>(channel, data, size, &error)) {
          operator_.OnJointState(*state);
        } else {
          last_bad_message_ = error;
          Note("ignored: " + error);
        }
      }));
  subscriptions_.push_back(std::make_unique<LcmSubscription>(
      lcm_, kLabsimControlChannel, [this](const void* data, int size, const std::string& channel) {
        std::string error;
        if (auto command = DecodeMessage<rmc_lcm::campaign_command_t>(channel, data, size, &error)) {
          controls_.push_back(command->argument);
        } else {
          last_bad_message_ = error;
          Note("ignored: " + error);
        }
      }));
  Note("controller on " + emulator_->device_path() + "; " + std::to_string(lab_.num_placements()) +
       " placements; truth: " + config.deviation_source);
}

Labsim::~Labsim() = default;

void Labsim::OnCaptureRequest(const void* data, int size, const std::string& channel) {
  std::string error;
  std::optional<rmc_lcm::capture_request_t> request = DecodeMessage<rmc_lcm::capture_request_t>(channel, data, size, &error);
  if (!request) {
    last_bad_message_ = error;
    Note("ignored: " + error);
    return;
  }
  if (request->request_id <= 0) {
    last_bad_message_ = "capture request with request_id " + std::to_string(request->request_id) + " (must be > 0)";
    Note("ignored: " + last_bad_message_);
    return;
  }
  requests_.push_back(*request);
}

void Labsim::Answer(const rmc_lcm::capture_request_t& request) {
  // The camera is where the real arm is now: the encoders' joints through the real robot's kinematics.
  const JointVector q = emulator_->actual_joints();
  const CaptureAnswer answer = camera_.Capture(request, lab_.CameraInRuler(q), Clock::now());
  if (answer.frame) lcm_.publish(channels::kCameraFrame, &*answer.frame);
  if (answer.reading) lcm_.publish(channels::kDisplacement, &*answer.reading);
  for (const std::string& line : answer.events) Note(line);
}

void Labsim::ArmControllerFault(const ControllerFault& fault) {
  using Kind = ControllerFault::Kind;
  C500cEmulator& emulator = *emulator_;
  const std::string verb = fault.verb.empty() ? "any command" : "'" + fault.verb + "'";
  switch (fault.kind) {
    case Kind::kDropReplies:
      emulator.DropReplies(fault.count, fault.verb);
      Note("fault: the replies to the next " + std::to_string(fault.count) + " " + verb + " are lost");
      break;
    case Kind::kDelayReplies:
      emulator.DelayReplies(fault.count, Milliseconds(fault.delay_s), fault.verb);
      Note("fault: the replies to the next " + std::to_string(fault.count) + " " + verb + " come " +
           std::to_string(fault.delay_s) + " s late");
      break;
    case Kind::kLoseCommands:
      emulator.LoseCommands(fault.count, fault.verb);
      Note("fault: the next " + std::to_string(fault.count) + " " + verb + " are lost on the line");
      break;
    case Kind::kFailCommands:
      emulator.FailCommands(fault.count, fault.code, fault.verb);
      Note("fault: the next " + std::to_string(fault.count) + " " + verb + " answer '" + fault.code + "'");
      break;
    case Kind::kNoise:
      emulator.InjectNoise(fault.bytes, fault.printable);
      Note("fault: " + std::to_string(fault.bytes) + " bytes of line noise before the next reply");
      break;
    case Kind::kDisconnect:
      Note("fault: the serial line goes down for " + std::to_string(fault.down_s) + " s");
      emulator.Disconnect(Milliseconds(fault.down_s));
      break;
    case Kind::kArmPower:
      emulator.SetArmPower(fault.power_on);
      Note(std::string("fault: arm power ") + (fault.power_on ? "on" : "off"));
      break;
  }
}

std::string Labsim::Control(const std::string& text) {
  std::string problem;
  const std::optional<ControlCommand> command = ParseControlCommand(text, &problem);
  if (!command) return problem;
  using Kind = ControlCommand::Kind;
  const FaultRule& rule = command->rule;
  const std::string rule_text = std::to_string(rule.count) + " (probability " + std::to_string(rule.probability) +
                                ", after " + std::to_string(rule.after) + ")";
  switch (command->kind) {
    case Kind::kPlace:
      return operator_.Request(command->placement, Clock::now());
    case Kind::kDropFrames:
      camera_.SetDropFrames(rule);
      Note("fault: drop_frames " + rule_text);
      return "";
    case Kind::kCorruptFrames:
      camera_.SetCorruptFrames(rule);
      Note("fault: corrupt_frames " + rule_text);
      return "";
    case Kind::kDropReadings:
      camera_.SetDropReadings(rule);
      Note("fault: drop_readings " + rule_text);
      return "";
    case Kind::kStallCamera:
      camera_.Stall(Milliseconds(command->stall_s), Clock::now());
      Note("fault: the camera stalls for " + std::to_string(command->stall_s) + " s");
      return "";
    case Kind::kController:
      ArmControllerFault(command->controller);
      return "";
  }
  return "";
}

void Labsim::PublishHeartbeat() {
  // The simulator itself works; the faults it injects are the simulated devices', for rmcd to find out. Only a
  // message it could not read makes it DEGRADED, until the next heartbeat.
  using Heartbeat = rmc_lcm::heartbeat_t;
  const bool ok = last_bad_message_.empty();
  const Heartbeat heartbeat{Heartbeat::SCHEMA_VERSION,  NowUtime(),
                            "rmc-labsim",               heartbeat_sequence_++,
                            start_utime_,               ok ? Heartbeat::HEALTH_OK : Heartbeat::HEALTH_DEGRADED,
                            ok ? "" : "bad message: " + last_bad_message_};
  last_bad_message_.clear();
  lcm_.publish(channels::kHeartbeat, &heartbeat);
}

void Labsim::Turn(int timeout_ms) {
  lcm_.handleTimeout(timeout_ms);
  while (!controls_.empty()) {
    const std::string command = controls_.front();
    controls_.pop_front();
    const std::string problem = Control(command);
    Note("control '" + command + "': " + (problem.empty() ? "ok" : problem));
  }
  while (!requests_.empty()) {
    const rmc_lcm::capture_request_t request = requests_.front();
    requests_.pop_front();
    Answer(request);
  }
  const Clock::time_point now = Clock::now();
  std::vector<std::string> events;
  if (const std::optional<rmc_lcm::campaign_command_t> confirmation = operator_.Poll(now, &events)) {
    lcm_.publish(channels::kCampaignCommand, &*confirmation);
  }
  for (const std::string& line : events) Note(line);
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  while (!pending_faults_.empty() && pending_faults_.front().at_s <= elapsed_s) {
    const ControllerFault fault = pending_faults_.front();
    pending_faults_.erase(pending_faults_.begin());
    ArmControllerFault(fault);
  }
  if (now >= next_heartbeat_) {
    next_heartbeat_ = now + Milliseconds(config_.heartbeat_period_s);
    PublishHeartbeat();
  }
}

void Labsim::Run(const volatile std::sig_atomic_t& stop) {
  while (stop == 0) Turn(operator_.busy() ? 5 : 20);
}

}  // namespace rmc::lab

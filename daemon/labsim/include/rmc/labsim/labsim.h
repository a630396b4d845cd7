// rmc-labsim's work: the C500C emulator on a pseudo-terminal with the real robot behind it, the camera and the
// displacement sensor answering capture_request_t on LCM, the operator, the heartbeat, the injected faults and the
// run-time control channel (docs/labsim.md). One thread (besides the emulator's): LCM handlers queue, Turn() works.
#pragma once

#include <chrono>
#include <csignal>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "rmc/lab/c500c_emulator.h"
#include "rmc/lab/lcm_subscription.h"
#include "rmc/labsim/labsim_config.h"
#include "rmc/labsim/simulated_camera.h"
#include "rmc/labsim/simulated_lab.h"
#include "rmc/labsim/simulated_operator.h"
#include "rmc_lcm/capture_request_t.hpp"

namespace rmc::lab {

// The channel of the simulator's own commands: campaign_command_t whose `argument` is one text command
// ("place 2", "fault drop_frames 3", ...; docs/labsim.md). Nothing else of the message counts.
inline constexpr char kLabsimControlChannel[] = "RMC_LABSIM_CONTROL";

class Labsim {
 public:
  using Clock = std::chrono::steady_clock;
  // Gets one line per event (for --verbose); may be empty.
  using Log = std::function<void(const std::string& line)>;

  // Builds the lab (throws std::runtime_error when a placement cannot be taught or stepped), opens the controller's
  // pseudo-terminal (std::runtime_error when it cannot), writes the truth and nominal robot files when configured
  // (std::runtime_error when they cannot be written), and subscribes. `config` and `lcm` must outlive it.
  Labsim(lcm::LCM& lcm, const LabsimConfig& config, Log log);
  ~Labsim();
  Labsim(const Labsim&) = delete;
  Labsim& operator=(const Labsim&) = delete;

  // One turn: waits up to timeout_ms for LCM messages, then answers requests, runs the operator, arms due faults,
  // sends the heartbeat.
  void Turn(int timeout_ms);
  // Turns until `stop` becomes non-zero.
  void Run(const volatile std::sig_atomic_t& stop);

  // A text command of the control channel; "" when done, otherwise why not.
  std::string Control(const std::string& command);

  std::string device_path() const { return emulator_->device_path(); }
  SimulatedLab& lab() { return lab_; }
  C500cEmulator& emulator() { return *emulator_; }
  SimulatedCamera& camera() { return camera_; }
  SimulatedOperator& op() { return operator_; }

 private:
  void OnCaptureRequest(const void* data, int size, const std::string& channel);
  void Answer(const rmc_lcm::capture_request_t& request);
  void ArmControllerFault(const ControllerFault& fault);
  void PublishHeartbeat();
  void Note(const std::string& line) {
    if (log_) log_(line);
  }

  lcm::LCM& lcm_;
  const LabsimConfig& config_;
  Log log_;
  SimulatedLab lab_;
  std::unique_ptr<C500cEmulator> emulator_;
  SimulatedCamera camera_;
  SimulatedOperator operator_;
  std::vector<std::unique_ptr<LcmSubscription>> subscriptions_;
  std::deque<rmc_lcm::capture_request_t> requests_;
  std::deque<std::string> controls_;
  std::vector<ControllerFault> pending_faults_;  // not yet armed, by at_s
  const Clock::time_point start_;
  const int64_t start_utime_;
  Clock::time_point next_heartbeat_;
  int64_t heartbeat_sequence_ = 0;
  std::string last_bad_message_;
};

}  // namespace rmc::lab

// a465-bridge's work, between LCM and the controller session: executes move_command_t messages that its gate admits
// (one at a time, each command id once) and answers them with move_status_t, publishes joint_state_t, heartbeat_t
// and bridge_session_t, and reopens a lost serial line. docs/messages.md and docs/a465-protocol.md describe the
// behaviour.
//
// Two threads. The main thread (Run) owns LCM: it decodes and admits commands, publishes what the line thread
// posts, and publishes the heartbeat on its own timer, so that nothing the controller does (or fails to do) can
// starve it. The line thread owns the controller session: it connects, starts and follows the admitted move, and
// reads the joint state. Stopping cancels every wait on the line and halts a motion under way.
#pragma once

#include <condition_variable>
#include <csignal>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <lcm/lcm-cpp.hpp>

#include "rmc/lab/bridge_config.h"
#include "rmc/lab/bridge_gate.h"
#include "rmc/lab/controller_session.h"
#include "rmc/lab/lcm_subscription.h"
#include "rmc/lab/move_auth.h"
#include "rmc_lcm/joint_state_t.hpp"
#include "rmc_lcm/move_command_t.hpp"
#include "rmc_lcm/move_status_t.hpp"

namespace rmc::lab {

class A465Bridge {
 public:
  // `port` is the line `session` talks over (cancelled on the way out). Starts the line thread.
  A465Bridge(lcm::LCM& lcm, SerialLink& port, ControllerSession& session, BridgeConfig config, AuthKey key);
  ~A465Bridge();
  A465Bridge(const A465Bridge&) = delete;
  A465Bridge& operator=(const A465Bridge&) = delete;

  // Works until `stop` becomes non-zero (a signal handler sets it); then cancels the line, halts a motion under
  // way, reports it FAILED and returns, within about 0.3 s.
  void Run(const volatile std::sig_atomic_t& stop);

  int64_t session_id() const { return gate_.session_id(); }

 private:
  using Clock = std::chrono::steady_clock;
  using Command = rmc_lcm::move_command_t;

  // A move handed to the line thread.
  struct Job {
    Command command;
    Clock::time_point deadline;  // start and finish by then
  };
  // What the line thread hands back for publishing.
  struct Posted {
    std::optional<rmc_lcm::move_status_t> status;
    std::optional<rmc_lcm::joint_state_t> joint_state;
  };
  // The line's health for the heartbeat, written by the line thread.
  struct Health {
    bool connected = false;
    std::string link_problem = "not connected yet";
    int queries = 0;          // exchanges since the last heartbeat
    int failed_queries = 0;   // of them, timed out, garbled, implausible or disconnected
    std::string last_failure;
    Clock::time_point last_progress;  // when the line thread last finished a step of its loop or an exchange
    Clock::time_point last_answer;    // when the controller last answered an exchange well
  };

  // ---- Main thread.
  void OnMoveCommand(const void* data, int size, const std::string& channel);
  void Reject(const Command& command, const std::string& reason);
  void Publish(rmc_lcm::move_status_t status);
  void DrainPosted();
  void PublishHeartbeat(Clock::time_point now);
  void PublishSession();

  // ---- Line thread.
  void LineLoop();
  void StartMove(const Job& job);
  void FollowMove();
  void ReadJointState();
  void TryReconnect();
  void HaltOnTheWayOut();
  void PostStatus(int64_t command_id, int8_t state, const std::string& reason,
                  const std::optional<a465::ControllerError>& error = std::nullopt,
                  const JointVector* final_joints = nullptr, double duration_s = 0.0);
  template <typename T>
  void Note(const Outcome<T>& outcome);
  bool Stopping();
  void WaitFor(Clock::time_point until);

  lcm::LCM& lcm_;
  SerialLink& port_;
  ControllerSession& session_;
  const BridgeConfig config_;
  BridgeGate gate_;
  std::unique_ptr<LcmSubscription> subscription_;
  const int64_t start_utime_;

  // Main thread's own.
  std::string last_bad_message_;  // the last undecodable or refused message, until the next heartbeat
  int64_t heartbeat_sequence_ = 0;
  int64_t in_flight_id_ = 0;      // the admitted command not answered FINISHED / REJECTED / FAILED yet, 0 if none
  std::map<int64_t, rmc_lcm::move_status_t> statuses_;  // the last status of each command id answered
  int wake_fd_ = -1;              // eventfd: the line thread posted something
  int ignored_unsigned_ = 0;      // unsigned move commands since the last heartbeat

  // Shared, under mutex_.
  std::mutex mutex_;
  std::condition_variable changed_;
  bool stop_ = false;
  std::optional<Job> job_;
  std::deque<Posted> posted_;
  Health health_;

  // Line thread's own.
  struct Active {
    Command command;
    Clock::time_point accepted;
    Clock::time_point deadline;
  };
  std::optional<Active> active_;
  bool sending_ = false;  // a move's lines are being written: on the way out, halt
  Clock::time_point next_joint_state_;
  Clock::time_point next_reconnect_;
  std::thread line_thread_;
};

}  // namespace rmc::lab

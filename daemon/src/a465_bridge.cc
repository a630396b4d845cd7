// a465-bridge's two threads (a465_bridge.h).
#include "rmc/lab/a465_bridge.h"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "rmc/lab/lcm_channels.h"
#include "rmc/lab/lcm_decode.h"
#include "rmc_lcm/bridge_session_t.hpp"
#include "rmc_lcm/heartbeat_t.hpp"

namespace rmc::lab {

namespace {

using Clock = std::chrono::steady_clock;
using Command = rmc_lcm::move_command_t;
using Status = rmc_lcm::move_status_t;

// Command ids remembered for answering repeats; the oldest are forgotten first.
constexpr std::size_t kRememberedCommands = 1000;
// The main loop's longest wait: how soon it sees the stop flag after a signal.
constexpr std::chrono::milliseconds kMainTick{50};

int64_t NowUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

Clock::duration Seconds(double seconds) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

bool Terminal(int8_t state) { return state != Status::STATE_ACCEPTED; }

}  // namespace

A465Bridge::A465Bridge(lcm::LCM& lcm, SerialLink& port, ControllerSession& session, BridgeConfig config,
                       AuthKey key)
    : lcm_(lcm),
      port_(port),
      session_(session),
      config_(std::move(config)),
      gate_(key, config_.sender, RandomSessionId(), config_.max_command_age_s, config_.session.limits),
      start_utime_(NowUtime()) {
  wake_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (wake_fd_ < 0) throw std::runtime_error("a465-bridge: eventfd failed");
  subscription_ = std::make_unique<LcmSubscription>(
      lcm_, channels::kMoveCommand,
      [this](const void* data, int size, const std::string& channel) { OnMoveCommand(data, size, channel); });
  const Clock::time_point now = Clock::now();
  next_joint_state_ = now;
  next_reconnect_ = now;
  health_.last_progress = now;
  health_.last_answer = now;
  session_.set_exchange_observer([this](bool failed, const std::string& what) {
    std::lock_guard<std::mutex> lock(mutex_);
    health_.last_progress = Clock::now();
    ++health_.queries;
    if (failed) {
      ++health_.failed_queries;
      health_.last_failure = what;
    } else {
      health_.last_answer = health_.last_progress;
    }
  });
  line_thread_ = std::thread([this] { LineLoop(); });
}

A465Bridge::~A465Bridge() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  port_.Cancel();
  changed_.notify_all();
  if (line_thread_.joinable()) line_thread_.join();
  session_.set_exchange_observer(nullptr);
  ::close(wake_fd_);
}

// ---- Main thread -------------------------------------------------------------------------------------------------

void A465Bridge::Publish(Status status) {
  status.utime = NowUtime();
  lcm_.publish(channels::kMoveStatus, &status);
  if (status.command_id <= 0) return;
  statuses_[status.command_id] = status;
  if (statuses_.size() > kRememberedCommands) statuses_.erase(statuses_.begin());
  if (status.command_id == in_flight_id_ && Terminal(status.state)) in_flight_id_ = 0;
}

void A465Bridge::Reject(const Command& command, const std::string& reason) {
  last_bad_message_ = "move command " + std::to_string(command.command_id) + " refused: " + reason;
  std::cerr << "a465-bridge: " << last_bad_message_ << "\n";
  Status status;
  status.schema_version = Status::SCHEMA_VERSION;
  status.command_id = command.command_id;
  status.state = Status::STATE_REJECTED;
  status.reason = reason;
  status.num_joints = 0;
  status.duration_s = 0.0;
  Publish(status);
}

void A465Bridge::OnMoveCommand(const void* data, int size, const std::string& channel) {
  std::string error;
  const std::optional<Command> command = DecodeMessage<Command>(channel, data, size, &error);
  if (!command) {
    std::cerr << "a465-bridge: " << error << "\n";
    last_bad_message_ = error;
    return;
  }
  // Nothing of an unsigned message is answered: no status (which could stand for a real command's id in its
  // sender's eyes), no "busy", nothing remembered. It is counted for the heartbeat.
  if (!gate_.Authentic(*command)) {
    if (ignored_unsigned_++ == 0) {
      std::cerr << "a465-bridge: ignored a move command that is not signed with this bridge's key (id "
                << command->command_id << ", sender '" << command->sender << "')\n";
    }
    return;
  }
  // A repeat of the move in flight: its answers will come.
  if (command->command_id == in_flight_id_ && in_flight_id_ != 0) return;
  const auto known = statuses_.find(command->command_id);
  if (known != statuses_.end()) {
    // A repeat (its sender missed the answer): the answer again, never the move again.
    Status again = known->second;
    lcm_.publish(channels::kMoveStatus, &again);
    return;
  }
  if (in_flight_id_ != 0) {
    Reject(*command, "busy with move command " + std::to_string(in_flight_id_) + "; send one move at a time");
    return;
  }
  bool connected = false;
  std::string link_problem;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    connected = health_.connected;
    link_problem = health_.link_problem;
  }
  const std::string refused = gate_.Admit(*command, NowUtime());
  if (!refused.empty()) {
    Reject(*command, refused);
    return;
  }
  if (!connected) {
    Reject(*command, "the controller is not connected: " + link_problem);
    return;
  }
  // The time it spent on its way counts: the deadline is its sender's (by the bridge's clock), never later.
  const double timeout_s = command->timeout_s > 0.0 ? command->timeout_s : config_.move_timeout_s;
  const double age_s = std::max(0.0, (static_cast<double>(NowUtime()) - static_cast<double>(command->utime)) * 1e-6);
  in_flight_id_ = command->command_id;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = Job{*command, Clock::now() + Seconds(std::max(0.0, timeout_s - age_s))};
  }
  changed_.notify_all();
}

void A465Bridge::DrainPosted() {
  std::uint64_t ignored = 0;
  [[maybe_unused]] const ssize_t drained = ::read(wake_fd_, &ignored, sizeof(ignored));
  std::deque<Posted> posted;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    posted.swap(posted_);
  }
  for (Posted& item : posted) {
    if (item.status) Publish(*item.status);
    if (item.joint_state) {
      item.joint_state->active_command_id = in_flight_id_;
      item.joint_state->moving = in_flight_id_ != 0 ? 1 : 0;
      lcm_.publish(channels::kJointState, &*item.joint_state);
    }
  }
}

void A465Bridge::PublishHeartbeat(Clock::time_point now) {
  Health health;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    health = health_;
    health_.queries = 0;
    health_.failed_queries = 0;
  }
  rmc_lcm::heartbeat_t heartbeat;
  heartbeat.schema_version = rmc_lcm::heartbeat_t::SCHEMA_VERSION;
  heartbeat.utime = NowUtime();
  heartbeat.source = "a465-bridge";
  heartbeat.sequence = heartbeat_sequence_++;
  heartbeat.process_start_utime = start_utime_;
  // The line thread is stuck when one step of its loop takes longer than any exchange can (every wait is bounded).
  const double stalled_s = std::chrono::duration<double>(now - health.last_progress).count();
  const double stall_limit_s =
      3.0 * (static_cast<double>(config_.session.reply_timeout.count()) * 1e-3 * config_.session.attempts) + 1.0;
  // The joint state is read every joint_state_period_s: a good answer is overdue after one period and a reply
  // timeout.
  const double quiet_limit_s = config_.joint_state_period_s +
                               static_cast<double>(config_.session.reply_timeout.count()) * 1e-3 + 0.5;
  std::string detail;
  heartbeat.health = rmc_lcm::heartbeat_t::HEALTH_OK;
  if (!health.connected) {
    heartbeat.health = rmc_lcm::heartbeat_t::HEALTH_FAULT;
    detail = "controller not connected: " + health.link_problem;
  } else if (stalled_s > stall_limit_s) {
    heartbeat.health = rmc_lcm::heartbeat_t::HEALTH_FAULT;
    detail = "the controller has not answered for " + std::to_string(static_cast<int>(stalled_s)) + " s";
  } else if (std::chrono::duration<double>(now - health.last_answer).count() > quiet_limit_s) {
    heartbeat.health = rmc_lcm::heartbeat_t::HEALTH_DEGRADED;
    char quiet[32];
    std::snprintf(quiet, sizeof(quiet), "%.1f", std::chrono::duration<double>(now - health.last_answer).count());
    detail = std::string("no good answer from the controller for ") + quiet + " s" +
             (health.last_failure.empty() ? "" : "; last: " + health.last_failure);
  } else if (health.failed_queries > 0 && health.failed_queries >= health.queries) {
    heartbeat.health = rmc_lcm::heartbeat_t::HEALTH_FAULT;
    detail = "every controller query failed since the last heartbeat (" + std::to_string(health.failed_queries) +
             "); last: " + health.last_failure;
  } else if (health.failed_queries > 0) {
    heartbeat.health = rmc_lcm::heartbeat_t::HEALTH_DEGRADED;
    detail = std::to_string(health.failed_queries) + " of " + std::to_string(health.queries) +
             " controller queries failed since the last heartbeat; last: " + health.last_failure;
  }
  if (ignored_unsigned_ > 0) {
    last_bad_message_ += (last_bad_message_.empty() ? "" : "; ") + std::to_string(ignored_unsigned_) +
                         " unsigned move command(s) ignored";
    ignored_unsigned_ = 0;
  }
  if (!last_bad_message_.empty()) {
    if (heartbeat.health == rmc_lcm::heartbeat_t::HEALTH_OK) heartbeat.health = rmc_lcm::heartbeat_t::HEALTH_DEGRADED;
    detail += (detail.empty() ? "" : "; ") + std::string("bad message: ") + last_bad_message_;
  }
  heartbeat.detail = detail;
  last_bad_message_.clear();
  lcm_.publish(channels::kHeartbeat, &heartbeat);
}

void A465Bridge::PublishSession() {
  rmc_lcm::bridge_session_t session;
  session.schema_version = rmc_lcm::bridge_session_t::SCHEMA_VERSION;
  session.utime = NowUtime();
  session.source = "a465-bridge";
  session.session_id = gate_.session_id();
  session.process_start_utime = start_utime_;
  session.sender = gate_.sender();
  session.sender_session = gate_.sender_session();
  session.last_command_id = gate_.last_command_id();
  SignBridgeSession(session, gate_.key());
  lcm_.publish(channels::kBridgeSession, &session);
}

void A465Bridge::Run(const volatile std::sig_atomic_t& stop) {
  Clock::time_point next_heartbeat = Clock::now();
  while (stop == 0) {
    DrainPosted();
    const Clock::time_point now = Clock::now();
    if (now >= next_heartbeat) {
      next_heartbeat = now + Seconds(config_.heartbeat_period_s);
      // The session first: a sender that moves on a healthy heartbeat knows the session by then.
      PublishSession();
      PublishHeartbeat(now);
    }
    const auto until_heartbeat = std::chrono::duration_cast<std::chrono::milliseconds>(next_heartbeat - now);
    const int wait_ms = static_cast<int>(std::clamp(until_heartbeat, std::chrono::milliseconds(0), kMainTick).count());
    pollfd fds[2] = {{lcm_.getFileno(), POLLIN, 0}, {wake_fd_, POLLIN, 0}};
    if (::poll(fds, 2, wait_ms) > 0 && (fds[0].revents & POLLIN) != 0) lcm_.handleTimeout(0);
  }
  // On the way out: every wait on the line ends at once, the line thread halts a motion under way and reports it.
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  port_.Cancel();
  changed_.notify_all();
  if (line_thread_.joinable()) line_thread_.join();
  DrainPosted();
  std::optional<Job> never_started;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    never_started.swap(job_);
  }
  if (never_started) Reject(never_started->command, "a465-bridge stopped before the move started; not executed");
}

// ---- Line thread -------------------------------------------------------------------------------------------------

bool A465Bridge::Stopping() {
  std::lock_guard<std::mutex> lock(mutex_);
  return stop_;
}

void A465Bridge::WaitFor(Clock::time_point until) {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait_until(lock, until, [&] { return stop_ || (job_.has_value() && !active_); });
}

template <typename T>
void A465Bridge::Note(const Outcome<T>& outcome) {
  // Every exchange is counted for the heartbeat by the session's observer; here only the link's state.
  std::lock_guard<std::mutex> lock(mutex_);
  health_.last_progress = Clock::now();
  if (outcome.status == SessionStatus::kDisconnected) {
    if (health_.connected) std::cerr << "a465-bridge: controller link lost: " << outcome.message << "\n";
    health_.connected = false;
    health_.link_problem = outcome.message;
    next_reconnect_ = Clock::now();
  }
}

void A465Bridge::PostStatus(int64_t command_id, int8_t state, const std::string& reason,
                            const std::optional<a465::ControllerError>& error, const JointVector* final_joints,
                            double duration_s) {
  Status status;
  status.schema_version = Status::SCHEMA_VERSION;
  status.command_id = command_id;
  status.state = state;
  status.controller_error = error ? error->code : "";
  status.reason = reason;
  status.num_joints = final_joints != nullptr ? 6 : 0;
  if (final_joints != nullptr) status.final_actual_rad.assign(final_joints->begin(), final_joints->end());
  status.duration_s = duration_s;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    posted_.push_back(Posted{status, std::nullopt});
  }
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t written = ::write(wake_fd_, &one, sizeof(one));
}

void A465Bridge::TryReconnect() {
  next_reconnect_ = Clock::now() + Seconds(config_.reconnect_period_s);
  const Outcome<std::string> connected = session_.Reconnect();
  std::lock_guard<std::mutex> lock(mutex_);
  health_.last_progress = Clock::now();
  if (!connected.ok()) {
    health_.link_problem = connected.message;
    return;
  }
  health_.connected = true;
  health_.link_problem.clear();
  health_.last_answer = Clock::now();
  std::cerr << "a465-bridge: connected to the controller on " << config_.serial.device << " ("
            << config_.serial.Describe() << "): " << connected.value << "\n";
}

void A465Bridge::StartMove(const Job& job) {
  const Command& command = job.command;
  sending_ = true;
  if (command.speed_percent > 0.0) {
    const Outcome<Done> speed = session_.SetSpeed(static_cast<int>(command.speed_percent));
    Note(speed);
    if (!speed.ok()) {
      sending_ = false;
      const int8_t state = speed.status == SessionStatus::kControllerError ? Status::STATE_REJECTED
                                                                            : Status::STATE_FAILED;
      PostStatus(command.command_id, state, "setting the speed: " + speed.message, speed.error);
      return;
    }
  }
  Outcome<Done> sent;
  switch (command.kind) {
    case Command::KIND_JOINT_ABSOLUTE:
      sent = session_.MoveJointsTo(CommandJoints(command), job.deadline);
      break;
    case Command::KIND_JOINT_RELATIVE:
      sent = session_.MoveJointsBy(CommandJoints(command), job.deadline);
      break;
    case Command::KIND_STRAIGHT_RELATIVE:
      sent = session_.MoveStraightBy(CommandStraightStep(command), job.deadline);
      break;
    default:
      sent = session_.Ready(job.deadline);
      break;
  }
  Note(sent);
  if (sent.status == SessionStatus::kCancelled) return;  // HaltOnTheWayOut reports it
  sending_ = false;
  if (!sent.ok()) {
    // Refused (by the controller, by the limits, or too late to start) means not executed; anything else leaves
    // it unknown.
    const bool refused = sent.status == SessionStatus::kControllerError ||
                         sent.status == SessionStatus::kInvalidRequest || sent.status == SessionStatus::kExpired;
    PostStatus(command.command_id, refused ? Status::STATE_REJECTED : Status::STATE_FAILED, sent.message, sent.error);
    return;
  }
  const Clock::time_point now = Clock::now();
  active_ = Active{command, now, job.deadline};
  PostStatus(command.command_id, Status::STATE_ACCEPTED, "");
}

void A465Bridge::FollowMove() {
  const int64_t id = active_->command.command_id;
  // No query of the move's state may hold a halt back past its deadline.
  session_.set_exchange_deadline(active_->deadline);
  const Outcome<bool> moving = session_.Moving();
  session_.set_exchange_deadline(std::nullopt);
  Note(moving);
  if (moving.status == SessionStatus::kCancelled) return;
  if (moving.ok() && !moving.value) {
    const Outcome<ControllerPosition> actual = session_.Read(a465::Where::kActual);
    Note(actual);
    if (actual.ok()) {
      const double duration = std::chrono::duration<double>(Clock::now() - active_->accepted).count();
      PostStatus(id, Status::STATE_FINISHED, "", std::nullopt, &actual.value.joints_rad, duration);
      active_.reset();
      next_joint_state_ = Clock::now();  // where it came to rest, at once
      return;
    }
  }
  if (moving.status == SessionStatus::kDisconnected) {
    PostStatus(id, Status::STATE_FAILED, "the controller link was lost during the move: " + moving.message);
    active_.reset();
    return;
  }
  if (Clock::now() >= active_->deadline) {
    // A move that runs past its time is stopped: nothing moves the arm later than its sender allowed.
    const Outcome<Done> halted = session_.Halt();
    Note(halted);
    const double timeout_s = std::chrono::duration<double>(active_->deadline - active_->accepted).count();
    PostStatus(id, Status::STATE_FAILED, "the move did not finish within " + std::to_string(timeout_s) + " s; " +
                                             (halted.ok() ? "halted" : "halt failed: " + halted.message));
    active_.reset();
  }
}

void A465Bridge::ReadJointState() {
  next_joint_state_ = Clock::now() + Seconds(config_.joint_state_period_s);
  const Outcome<ControllerPosition> actual = session_.Read(a465::Where::kActual);
  Note(actual);
  if (!actual.ok()) return;
  const Outcome<ControllerPosition> commanded = session_.Read(a465::Where::kCommanded);
  Note(commanded);
  if (!commanded.ok()) return;
  rmc_lcm::joint_state_t state;
  state.schema_version = rmc_lcm::joint_state_t::SCHEMA_VERSION;
  state.utime = NowUtime();
  state.num_joints = 6;
  state.actual_rad.assign(actual.value.joints_rad.begin(), actual.value.joints_rad.end());
  state.commanded_rad.assign(commanded.value.joints_rad.begin(), commanded.value.joints_rad.end());
  const RigidTransformParameters& world = actual.value.world;
  state.world_xyz_m[0] = world.x;
  state.world_xyz_m[1] = world.y;
  state.world_xyz_m[2] = world.z;
  state.world_yaw_pitch_roll_rad[0] = world.yaw;
  state.world_yaw_pitch_roll_rad[1] = world.pitch;
  state.world_yaw_pitch_roll_rad[2] = world.roll;
  state.moving = active_ ? 1 : 0;
  state.active_command_id = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    posted_.push_back(Posted{std::nullopt, state});
  }
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t written = ::write(wake_fd_, &one, sizeof(one));
}

void A465Bridge::HaltOnTheWayOut() {
  const int64_t id = active_ ? active_->command.command_id : 0;
  if (!active_ && !sending_) return;
  const Outcome<Done> halted = session_.Halt();
  std::cerr << "a465-bridge: stopping during a move: " << (halted.ok() ? "halt sent" : "halt failed: " + halted.message)
            << "\n";
  if (id != 0) {
    PostStatus(id, Status::STATE_FAILED, std::string("a465-bridge stopped during the move; ") +
                                             (halted.ok() ? "halted" : "halt failed: " + halted.message));
  }
}

void A465Bridge::LineLoop() {
  std::optional<Job> starting;
  while (!Stopping()) {
    bool connected = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      connected = health_.connected;
      health_.last_progress = Clock::now();
      if (!active_ && job_) {
        starting = job_;
        job_.reset();
      }
    }
    if (!connected) {
      if (starting) {
        PostStatus(starting->command.command_id, Status::STATE_REJECTED,
                   "the controller is not connected: " + health_.link_problem);
        starting.reset();
      }
      if (active_) {
        PostStatus(active_->command.command_id, Status::STATE_FAILED,
                   "the controller link was lost during the move: " + health_.link_problem);
        active_.reset();
      }
      if (Clock::now() >= next_reconnect_) {
        TryReconnect();
      } else {
        WaitFor(next_reconnect_);
      }
      continue;
    }
    if (starting) {
      const Job job = *starting;
      starting.reset();
      StartMove(job);
      if (sending_) {
        // Cancelled while sending: the motion may have begun.
        active_ = Active{job.command, Clock::now(), job.deadline};
        break;
      }
      continue;
    }
    if (active_) {
      FollowMove();
      if (Stopping()) break;
      WaitFor(Clock::now() + session_.options().move_poll_interval);
    }
    if (Clock::now() >= next_joint_state_) ReadJointState();
    if (!active_) WaitFor(next_joint_state_);
  }
  HaltOnTheWayOut();
}

}  // namespace rmc::lab

// A conversation with the C500C over a serial port: send a command, wait for its reply up to the prompt, and turn
// the reply into a typed result (joint angles in rad, locations in m and rad, a move accepted or finished, the
// controller's error). It resynchronises after a lost or late reply, retries what is safe to repeat, checks
// whether a move whose answer was lost was executed, and reopens the port after a disconnect.
//
// All bytes come from a465_protocol.h; this class only decides when to send what. Not thread-safe: one thread
// talks to the controller.
#pragma once

#include <chrono>
#include <functional>
#include <optional>
#include <string>

#include "rmc/core/inverse_kinematics.h"
#include "rmc/core/robot_model.h"
#include "rmc/lab/a465_protocol.h"
#include "rmc/lab/motion_limits.h"
#include "rmc/lab/serial_port.h"

namespace rmc::lab {

enum class SessionStatus {
  kOk,
  kControllerError,  // the controller answered with an error (Outcome::error)
  kTimeout,          // no complete reply in time, also after resynchronising
  kGarbled,          // a reply that does not read (Outcome::message quotes it)
  kDisconnected,     // the serial line is gone; Reconnect()
  kInvalidRequest,   // the request itself is wrong (a non-finite angle, beyond the limits, a speed of 0); nothing
                     // was sent
  kExpired,          // the move's deadline passed before any of it was sent; nothing was sent
  kCancelled,        // the line was cancelled (the bridge is stopping)
};
const char* SessionStatusName(SessionStatus status);

template <typename T>
struct Outcome {
  SessionStatus status = SessionStatus::kTimeout;
  std::string message;                         // what went wrong, for a person; "" when ok
  std::optional<a465::ControllerError> error;  // kControllerError
  T value{};                                   // kOk

  bool ok() const { return status == SessionStatus::kOk; }
};

struct Done {};

// One reading of a "where" command, in the model's units.
struct ControllerPosition {
  JointVector joints_rad{};         // the robot model's joint angles (after JointConvention)
  RigidTransformParameters world;   // the tool in the controller's world frame, m and rad (its own kinematics)
};

struct SessionOptions {
  std::string app = "test";  // application shell to start when the controller is at the CROS prompt
  std::string prompt;        // ash's prompt; empty: a465::AshPrompt(app)
  // The controller echoes each command line: a reply is complete at a prompt after this command's echo, and a
  // prompt before it ends an earlier, late reply (which is dropped). Without an echo, a late reply cannot be told
  // from the answer to the next command.
  bool expect_echo = true;
  std::chrono::milliseconds reply_timeout{2000};  // for one command's complete reply
  std::chrono::milliseconds write_timeout{1000};
  // After a prompt, the line must stay quiet this long before a resynchronisation counts as done (a late reply to
  // an earlier command would otherwise be taken for the answer to the next).
  std::chrono::milliseconds resync_quiet{50};
  int attempts = 3;  // for commands that are safe to repeat (queries, speed, "here p", ready)
  std::chrono::milliseconds move_poll_interval{20};
  // A motion is done when the set point (w0) is within this of the end point (w4), in every joint.
  double finished_tolerance_deg = 0.002;
  // Whether a move whose answer was lost was executed is decided by comparing the end point with the expected one
  // to within these.
  double end_point_tolerance_deg = 0.002;
  double end_point_tolerance_mm = 0.005;
  std::string location_variable = "rmc_p";  // the ash variable of straight-line moves
  a465::JointConvention joints;
  // What the arm may be commanded to do, and what a reading may say (motion_limits.h). Required: the robot file's
  // joint limits at least.
  MotionLimits limits;
  // Reconnect() keeps trying to reopen the port for this long.
  std::chrono::milliseconds reconnect_timeout{5000};

  // Empty when usable; otherwise which field is wrong.
  std::string Check() const;
};

// Counts for logs and heartbeats.
struct SessionCounters {
  int commands = 0;
  int refused_lines = 0;   // commands the last gate stopped (CheckCommandLine): never written
  int implausible = 0;     // readings refused as impossible (beyond the limits, faster than the arm)
  int timeouts = 0;
  int resyncs = 0;
  int garbled = 0;
  int retries = 0;
  int reconnects = 0;
  long noise_bytes = 0;   // not text, in replies (each such reply was refused whole)
  long overflow_bytes = 0;  // of lines too long or too many (each such reply refused whole)
  long stale_bytes = 0;   // received between commands (late replies, noise) and discarded
  int stale_replies = 0;  // late replies to earlier commands, read before this command's echo and dropped
};

// Where the session's time comes from: the steady clock, or a test's virtual clock (a scripted line then runs its
// timeouts without waiting).
class SessionClock {
 public:
  virtual ~SessionClock() = default;
  virtual std::chrono::steady_clock::time_point Now() = 0;
  virtual void SleepFor(std::chrono::milliseconds duration) = 0;
};
SessionClock& SteadySessionClock();

class ControllerSession {
 public:
  using TimePoint = std::chrono::steady_clock::time_point;

  // `port` and `clock` are used, not owned; the port may be closed (Connect opens it with `serial`).
  ControllerSession(SerialLink& port, SerialSettings serial, SessionOptions options,
                    SessionClock& clock = SteadySessionClock());

  // Opens the port if needed and brings the controller to the ash prompt (starting "ash APP" from the CROS
  // prompt). The value is what "robotver" prints.
  Outcome<std::string> Connect();
  // Closes and reopens the port until it opens or reconnect_timeout passes, then Connect().
  Outcome<std::string> Reconnect();

  Outcome<ControllerPosition> Read(a465::Where where);
  Outcome<RigidTransformParameters> Here();
  Outcome<int> Speed();
  Outcome<Done> SetSpeed(int percent);
  Outcome<Done> SetOnline(bool on);

  // Motions: each returns once the controller has accepted the motion (not when it has ended; see
  // WaitUntilFinished). Every motion is checked against options().limits first (kInvalidRequest, nothing sent), and
  // no line of it is written at or after `deadline`: kExpired when nothing was sent by then, kTimeout ("executed in
  // part") when some was. A joint target is reached by one relative "joint" move per joint that changes.
  Outcome<Done> MoveJointsTo(const JointVector& target_rad, TimePoint deadline);
  Outcome<Done> MoveJointsBy(const JointVector& delta_rad, TimePoint deadline);
  // Straight line of the tool by `delta` (m, rad; world frame, added to the location's six numbers): "here p",
  // "wshift p,...", "moves p". From rest: "here p" stores where the arm is now, not where a queued motion ends. The
  // controller checks the path's joint limits itself.
  Outcome<Done> MoveStraightBy(const RigidTransformParameters& delta, TimePoint deadline);
  Outcome<Done> Ready(TimePoint deadline);
  // Stops the motion under way ("halt"): written at once, its answer read once (no retry, no resynchronisation), so
  // that nothing holds it back. After the line was cancelled it is still written (once, within 200 ms) and not
  // waited for.
  Outcome<Done> Halt();

  // Waits until the set point has reached the end point (or `timeout`), then returns the actual position.
  Outcome<ControllerPosition> WaitUntilFinished(std::chrono::milliseconds timeout);
  // Whether a motion is running (the set point differs from the end point).
  Outcome<bool> Moving();

  const SessionCounters& counters() const { return counters_; }
  // Told after every exchange with the controller: whether it failed (no reply, a reply that does not read or is
  // not believed, an error reply, a lost line) and what happened. For a heartbeat that must know at once.
  using ExchangeObserver = std::function<void(bool failed, const std::string& what)>;
  // While set, no exchange waits past `deadline` (a reply, a retry, a resynchronisation): the bridge follows a move
  // with it, so that a dead line cannot hold the halt at the move's deadline back.
  void set_exchange_deadline(std::optional<TimePoint> deadline) { exchange_deadline_ = deadline; }
  void set_exchange_observer(ExchangeObserver observer) { observer_ = std::move(observer); }
  const SessionOptions& options() const { return options_; }

 private:
  // One command and its reply (echo, body, error). The command passes the last gate (a465::CheckCommandLine) or
  // nothing is written (kInvalidRequest). Tells the observer.
  Outcome<a465::Reply> Exchange(const std::string& command);
  Outcome<a465::Reply> ExchangeOnce(const std::string& command);
  void Observe(bool failed, const std::string& what) {
    if (observer_) observer_(failed, what);
  }
  // The gate and the write, for every byte the session sends.
  SerialLink::Status WriteLine(const std::string& bytes, std::string* problem);
  // Exchange, repeated up to options_.attempts times on a timeout or a reply `parse` refuses.
  template <typename T, typename Parse>
  Outcome<T> Query(const std::string& command, Parse parse);
  // A command that prints nothing when it works; not repeated.
  Outcome<Done> Silent(const std::string& command);
  // After a timeout: an empty line, until the prompt comes and the line stays quiet.
  bool Resync();
  // MoveJointsBy (relative) and MoveJointsTo: one "joint" step per joint that changes, from the end point.
  Outcome<Done> MoveJoints(bool relative, const JointVector& values_rad, TimePoint deadline);
  // One relative joint move, checked against the expected end point when its answer is lost.
  Outcome<Done> JointStep(int joint_index, double delta_deg, a465::WireJointsDeg* end_point_deg, TimePoint deadline);
  // A "where" reading, parsed and then believed only when the ReadingGuard finds it plausible.
  Outcome<a465::WhereReading> ReadWire(a465::Where where);
  bool SameJoints(const a465::WireJointsDeg& a, const a465::WireJointsDeg& b, double tolerance_deg) const;
  bool Expired(TimePoint deadline) { return clock_.Now() >= deadline; }

  SerialLink& port_;
  SerialSettings serial_;
  SessionOptions options_;
  SessionClock& clock_;
  ReadingGuard guard_;
  std::string prompt_;
  SessionCounters counters_;
  TimePoint last_sent_{};  // when the last exchange's command was written
  ExchangeObserver observer_;
  std::optional<TimePoint> exchange_deadline_;
  bool PastExchangeDeadline() { return exchange_deadline_ && clock_.Now() >= *exchange_deadline_; }
};

}  // namespace rmc::lab

// The conversation with the C500C (controller_session.h).
#include "rmc/lab/controller_session.h"

#include <cmath>
#include <thread>

#include "rmc/lab/a465_protocol.h"

namespace rmc::lab {

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// Joint increments smaller than this are not sent: the wire carries four decimals.
constexpr double kSmallestStepDeg = 0.00005;

// What the controller receives of a number written with four decimals.
double AsWritten(double value) { return std::round(value * 1e4) / 1e4; }

milliseconds Left(Clock::time_point now, Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<milliseconds>(deadline - now);
  return left.count() > 0 ? left : milliseconds(0);
}

class SteadyClock final : public SessionClock {
 public:
  Clock::time_point Now() override { return Clock::now(); }
  void SleepFor(milliseconds duration) override { std::this_thread::sleep_for(duration); }
};

Outcome<Done> ExpiredOutcome(const std::string& what) {
  Outcome<Done> out;
  out.status = SessionStatus::kExpired;
  out.message = what + ": its deadline passed before it was sent; nothing was sent";
  return out;
}

std::string Quoted(const std::string& command) {
  std::string text = command;
  while (!text.empty() && (text.back() == '\r' || text.back() == '\n')) text.pop_back();
  return "'" + text + "'";
}

template <typename T, typename U>
Outcome<T> Failed(const Outcome<U>& from) {
  Outcome<T> out;
  out.status = from.status;
  out.message = from.message;
  out.error = from.error;
  return out;
}

template <typename T>
Outcome<T> Failure(SessionStatus status, std::string message) {
  Outcome<T> out;
  out.status = status;
  out.message = std::move(message);
  return out;
}

template <typename T>
Outcome<T> Success(T value) {
  Outcome<T> out;
  out.status = SessionStatus::kOk;
  out.value = std::move(value);
  return out;
}

// The reading of a command that prints nothing when it works, for Query.
std::optional<Done> NothingPrinted(const a465::Reply& reply, std::string* problem) {
  return a465::ParseSilent(reply, problem) ? std::optional<Done>(Done{}) : std::nullopt;
}

bool AllFinite(const double* values, int count) {
  for (int i = 0; i < count; ++i) {
    if (!std::isfinite(values[i])) return false;
  }
  return true;
}

bool SameAngleDeg(double a, double b, double tolerance) { return std::abs(std::remainder(a - b, 360.0)) <= tolerance; }

bool SameLocation(const a465::WireLocation& a, const a465::WireLocation& b, double tolerance_mm,
                  double tolerance_deg) {
  return std::abs(a.x_mm - b.x_mm) <= tolerance_mm && std::abs(a.y_mm - b.y_mm) <= tolerance_mm &&
         std::abs(a.z_mm - b.z_mm) <= tolerance_mm && SameAngleDeg(a.yaw_deg, b.yaw_deg, tolerance_deg) &&
         SameAngleDeg(a.pitch_deg, b.pitch_deg, tolerance_deg) && SameAngleDeg(a.roll_deg, b.roll_deg, tolerance_deg);
}

// Whether an outcome leaves it open if the command was executed: its answer was lost or not understood.
template <typename T>
bool Unclear(const Outcome<T>& outcome) {
  return outcome.status == SessionStatus::kTimeout || outcome.status == SessionStatus::kGarbled;
}

SessionStatus FromLink(SerialLink::Status status) {
  switch (status) {
    case SerialLink::Status::kOk: return SessionStatus::kOk;
    case SerialLink::Status::kTimeout: return SessionStatus::kTimeout;
    case SerialLink::Status::kDisconnected: return SessionStatus::kDisconnected;
    case SerialLink::Status::kCancelled: return SessionStatus::kCancelled;
  }
  return SessionStatus::kDisconnected;
}

}  // namespace

SessionClock& SteadySessionClock() {
  static SteadyClock clock;
  return clock;
}

const char* SessionStatusName(SessionStatus status) {
  switch (status) {
    case SessionStatus::kOk: return "ok";
    case SessionStatus::kControllerError: return "controller error";
    case SessionStatus::kTimeout: return "timeout";
    case SessionStatus::kGarbled: return "garbled reply";
    case SessionStatus::kDisconnected: return "disconnected";
    case SessionStatus::kInvalidRequest: return "invalid request";
    case SessionStatus::kExpired: return "deadline passed";
    case SessionStatus::kCancelled: return "cancelled";
  }
  return "unknown";
}

std::string SessionOptions::Check() const {
  if (!a465::IsValidVariableName(app)) return "app: '" + app + "' is not a name";
  if (!a465::IsValidVariableName(location_variable)) {
    return "location_variable: '" + location_variable + "' is not an ash variable name";
  }
  if (reply_timeout.count() <= 0) return "reply_timeout: must be positive";
  if (write_timeout.count() <= 0) return "write_timeout: must be positive";
  if (resync_quiet.count() < 0) return "resync_quiet: must not be negative";
  if (attempts < 1) return "attempts: must be at least 1";
  if (move_poll_interval.count() <= 0) return "move_poll_interval: must be positive";
  if (!(finished_tolerance_deg > 0.0)) return "finished_tolerance_deg: must be positive";
  if (!(end_point_tolerance_deg > 0.0)) return "end_point_tolerance_deg: must be positive";
  if (!(end_point_tolerance_mm > 0.0)) return "end_point_tolerance_mm: must be positive";
  if (reconnect_timeout.count() < 0) return "reconnect_timeout: must not be negative";
  const std::string convention = joints.Check();
  if (!convention.empty()) return "joints: " + convention;
  const std::string motion = limits.Check();
  if (!motion.empty()) return "limits: " + motion;
  return "";
}

ControllerSession::ControllerSession(SerialLink& port, SerialSettings serial, SessionOptions options,
                                     SessionClock& clock)
    : port_(port), serial_(std::move(serial)), options_(std::move(options)), clock_(clock), guard_(options_.limits) {
  const std::string problem = options_.Check();
  if (!problem.empty()) throw std::invalid_argument("controller session options: " + problem);
  prompt_ = options_.prompt.empty() ? a465::AshPrompt(options_.app) : options_.prompt;
}

// ---- Connection ------------------------------------------------------------------------------------------------

Outcome<std::string> ControllerSession::Connect() {
  if (!port_.is_open()) {
    try {
      port_.Open(serial_);
    } catch (const SerialError& error) {
      return Failure<std::string>(SessionStatus::kDisconnected, error.what());
    }
  }
  if (!Resync()) {
    return Failure<std::string>(SessionStatus::kTimeout, "the controller does not answer on '" + serial_.device +
                                                             "' (" + serial_.Describe() + ")");
  }
  return Query<std::string>(a465::VersionCommand(), [](const a465::Reply& reply, std::string*) {
    std::string text;
    for (const std::string& line : reply.body) text += (text.empty() ? "" : "\n") + line;
    return std::optional<std::string>(text);
  });
}

Outcome<std::string> ControllerSession::Reconnect() {
  ++counters_.reconnects;
  // The arm may have been jogged while the line was down: nothing read before counts.
  guard_.Reset();
  const auto deadline = clock_.Now() + options_.reconnect_timeout;
  std::string last_problem;
  while (true) {
    try {
      port_.Open(serial_);
      break;
    } catch (const SerialError& error) {
      last_problem = error.what();
    }
    if (port_.cancelled()) return Failure<std::string>(SessionStatus::kCancelled, "cancelled");
    if (clock_.Now() >= deadline) {
      return Failure<std::string>(SessionStatus::kDisconnected,
                                  "could not reopen within " + std::to_string(options_.reconnect_timeout.count()) +
                                      " ms: " + last_problem);
    }
    clock_.SleepFor(milliseconds(50));
  }
  return Connect();
}

// ---- One exchange ----------------------------------------------------------------------------------------------

namespace {

// Reads into `reader` until a prompt ends what arrived, or the deadline.
SerialLink::Status ReadUntilPrompt(SerialLink& port, SessionClock& clock, a465::ReplyReader& reader,
                                   Clock::time_point deadline, std::string* problem) {
  while (reader.prompt() == a465::PromptKind::kNone) {
    const milliseconds left = Left(clock.Now(), deadline);
    if (left.count() == 0) return SerialLink::Status::kTimeout;
    SerialLink::ReadResult result = port.Read(left);
    if (result.status == SerialLink::Status::kDisconnected || result.status == SerialLink::Status::kCancelled) {
      *problem = result.status == SerialLink::Status::kCancelled ? "cancelled" : result.problem;
      return result.status;
    }
    if (result.status == SerialLink::Status::kOk) reader.Feed(result.bytes);
  }
  return SerialLink::Status::kOk;
}

}  // namespace

SerialLink::Status ControllerSession::WriteLine(const std::string& bytes, std::string* problem) {
  std::string refused;
  if (!a465::CheckCommandLine(bytes, &refused)) {
    ++counters_.refused_lines;
    *problem = "refused to write a command outside the protocol's grammar (" + refused + ")";
    return SerialLink::Status::kDisconnected;  // Exchange checks the gate first; only Resync's lines reach here
  }
  last_sent_ = clock_.Now();
  return port_.Write(bytes, options_.write_timeout, problem);
}

bool ControllerSession::Resync() {
  ++counters_.resyncs;
  std::string problem;
  for (int round = 0; round < 3 * options_.attempts; ++round) {
    if (PastExchangeDeadline()) return false;
    counters_.stale_bytes += static_cast<long>(port_.DiscardInput());
    if (WriteLine(a465::WakeCommand(), &problem) != SerialLink::Status::kOk) return false;
    a465::ReplyReader reader(prompt_);
    const SerialLink::Status status =
        ReadUntilPrompt(port_, clock_, reader, clock_.Now() + options_.reply_timeout, &problem);
    if (status == SerialLink::Status::kDisconnected || status == SerialLink::Status::kCancelled) return false;
    if (status == SerialLink::Status::kTimeout) continue;
    // A late reply still on its way would end in a prompt too: only a quiet line is in step.
    const SerialLink::ReadResult more = port_.Read(options_.resync_quiet);
    if (more.status == SerialLink::Status::kDisconnected || more.status == SerialLink::Status::kCancelled) return false;
    if (more.status == SerialLink::Status::kOk) {
      counters_.stale_bytes += static_cast<long>(more.bytes.size());
      continue;
    }
    switch (reader.prompt()) {
      case a465::PromptKind::kAsh:
        return true;
      case a465::PromptKind::kCros:
        // The controller is at the system shell (restarted, or ash was left): start the application shell.
        WriteLine(a465::StartAshCommand(options_.app), &problem);
        break;
      case a465::PromptKind::kExitQuestion:
        WriteLine(a465::AnswerExitQuestion(false), &problem);
        break;
      case a465::PromptKind::kNone:
        break;
    }
  }
  return false;
}

Outcome<a465::Reply> ControllerSession::Exchange(const std::string& command) {
  Outcome<a465::Reply> out = ExchangeOnce(command);
  if (out.status != SessionStatus::kCancelled && out.status != SessionStatus::kInvalidRequest) {
    Observe(!out.ok(), out.message);
  }
  return out;
}

Outcome<a465::Reply> ControllerSession::ExchangeOnce(const std::string& command) {
  ++counters_.commands;
  if (!port_.is_open()) return Failure<a465::Reply>(SessionStatus::kDisconnected, "serial port is not open");
  std::string refused;
  if (!a465::CheckCommandLine(command, &refused)) {
    ++counters_.refused_lines;
    return Failure<a465::Reply>(SessionStatus::kInvalidRequest,
                                "refused to write a command outside the protocol's grammar (" + refused + ")");
  }
  if (PastExchangeDeadline()) return Failure<a465::Reply>(SessionStatus::kTimeout, "the move's deadline passed");
  counters_.stale_bytes += static_cast<long>(port_.DiscardInput());
  std::string problem;
  const SerialLink::Status written = WriteLine(command, &problem);
  if (written == SerialLink::Status::kDisconnected || written == SerialLink::Status::kCancelled) {
    return Failure<a465::Reply>(FromLink(written), problem);
  }
  a465::ReplyReader reader(prompt_);
  SerialLink::Status status = written;
  auto deadline = clock_.Now() + options_.reply_timeout;
  if (exchange_deadline_ && *exchange_deadline_ < deadline) deadline = *exchange_deadline_;
  while (status == SerialLink::Status::kOk) {
    status = ReadUntilPrompt(port_, clock_, reader, deadline, &problem);
    if (status != SerialLink::Status::kOk || !options_.expect_echo || a465::FindEcho(command, reader.lines()) >= 0 ||
        reader.prompt() != a465::PromptKind::kAsh) {
      break;
    }
    // A prompt before this command's echo ends a late reply to an earlier command: not this answer.
    ++counters_.stale_replies;
    counters_.noise_bytes += static_cast<long>(reader.noise_bytes());
    counters_.overflow_bytes += static_cast<long>(reader.overflow_bytes());
    reader.Clear();
  }
  counters_.noise_bytes += static_cast<long>(reader.noise_bytes());
  counters_.overflow_bytes += static_cast<long>(reader.overflow_bytes());
  if (status == SerialLink::Status::kDisconnected || status == SerialLink::Status::kCancelled) {
    return Failure<a465::Reply>(FromLink(status), problem);
  }
  if (status == SerialLink::Status::kTimeout) {
    ++counters_.timeouts;
    const std::string what = "no reply to " + Quoted(command) + " within " +
                             std::to_string(options_.reply_timeout.count()) + " ms";
    if (!Resync()) return Failure<a465::Reply>(SessionStatus::kTimeout, what + ", and no prompt after it");
    return Failure<a465::Reply>(SessionStatus::kTimeout, what);
  }
  if (reader.prompt() != a465::PromptKind::kAsh) {
    // Not in the application shell: whatever the command was, it did not run there.
    ++counters_.garbled;
    Resync();
    return Failure<a465::Reply>(SessionStatus::kGarbled, "the controller answered " + Quoted(command) +
                                                             " outside the application shell (prompt '" +
                                                             reader.partial_line() + "'); ash started again");
  }
  if (!reader.clean()) {
    // A reply with a byte that is not text, or a line too long, is not read at all: a number with a byte taken out
    // of it is another number.
    ++counters_.garbled;
    return Failure<a465::Reply>(SessionStatus::kGarbled,
                                "the reply to " + Quoted(command) + " held " + std::to_string(reader.noise_bytes()) +
                                    " byte(s) that are not text and " + std::to_string(reader.overflow_bytes()) +
                                    " byte(s) of over-long lines; not read");
  }
  Outcome<a465::Reply> out = Success(a465::ParseReply(command, reader.lines()));
  if (!out.value.problem.empty()) {
    ++counters_.garbled;
    return Failure<a465::Reply>(SessionStatus::kGarbled, "reply to " + Quoted(command) + ": " + out.value.problem);
  }
  if (out.value.error) {
    out.status = SessionStatus::kControllerError;
    out.error = out.value.error;
    out.message = "the controller refused " + Quoted(command) + ": " + out.value.error->code;
  }
  return out;
}

template <typename T, typename Parse>
Outcome<T> ControllerSession::Query(const std::string& command, Parse parse) {
  Outcome<T> last;
  for (int attempt = 0; attempt < options_.attempts; ++attempt) {
    if (attempt > 0 && PastExchangeDeadline()) break;
    if (attempt > 0) ++counters_.retries;
    const Outcome<a465::Reply> reply = Exchange(command);
    if (reply.ok()) {
      std::string problem;
      std::optional<T> value = parse(reply.value, &problem);
      if (value) return Success(std::move(*value));
      ++counters_.garbled;
      last = Failure<T>(SessionStatus::kGarbled, "reply to " + Quoted(command) + ": " + problem);
      Observe(true, last.message);
      continue;
    }
    last = Failed<T>(reply);
    if (!Unclear(reply)) return last;
  }
  return last;
}

Outcome<Done> ControllerSession::Silent(const std::string& command) {
  const Outcome<a465::Reply> reply = Exchange(command);
  if (!reply.ok()) return Failed<Done>(reply);
  std::string problem;
  if (!a465::ParseSilent(reply.value, &problem)) {
    ++counters_.garbled;
    return Failure<Done>(SessionStatus::kGarbled, "reply to " + Quoted(command) + ": " + problem);
  }
  return Success(Done{});
}

// ---- Queries ---------------------------------------------------------------------------------------------------

Outcome<a465::WhereReading> ControllerSession::ReadWire(a465::Where where) {
  return Query<a465::WhereReading>(a465::WhereCommand(where), [&](const a465::Reply& reply, std::string* problem) {
    std::optional<a465::WhereReading> reading = a465::ParseWhere(where, reply, problem);
    if (!reading) return reading;
    const std::string implausible =
        guard_.Check(where, options_.joints.ToModel(reading->joints_deg), last_sent_, clock_.Now());
    if (!implausible.empty()) {
      ++counters_.implausible;
      *problem = "not believed: " + implausible;
      return std::optional<a465::WhereReading>();
    }
    return reading;
  });
}

Outcome<ControllerPosition> ControllerSession::Read(a465::Where where) {
  const Outcome<a465::WhereReading> wire = ReadWire(where);
  if (!wire.ok()) return Failed<ControllerPosition>(wire);
  return Success(ControllerPosition{options_.joints.ToModel(wire.value.joints_deg), a465::ToSi(wire.value.world)});
}

Outcome<RigidTransformParameters> ControllerSession::Here() {
  const Outcome<a465::WireLocation> wire = Query<a465::WireLocation>(
      a465::HereCommand(), [](const a465::Reply& reply, std::string* problem) { return a465::ParseHere(reply, problem); });
  if (!wire.ok()) return Failed<RigidTransformParameters>(wire);
  return Success(a465::ToSi(wire.value));
}

Outcome<int> ControllerSession::Speed() {
  return Query<int>(a465::SpeedQueryCommand(),
                    [](const a465::Reply& reply, std::string* problem) { return a465::ParseSpeed(reply, problem); });
}

Outcome<Done> ControllerSession::SetSpeed(int percent) {
  if (percent < 1 || percent > 100) {
    return Failure<Done>(SessionStatus::kInvalidRequest, "speed " + std::to_string(percent) + " % is not 1 to 100");
  }
  // Setting the same speed twice is harmless: repeated when the answer is lost.
  return Query<Done>(a465::SpeedCommand(percent), NothingPrinted);
}

Outcome<Done> ControllerSession::SetOnline(bool on) {
  return Query<Done>(a465::OnlineCommand(on), NothingPrinted);
}

bool ControllerSession::SameJoints(const a465::WireJointsDeg& a, const a465::WireJointsDeg& b,
                                   double tolerance_deg) const {
  for (int i = 0; i < a465::kNumJoints; ++i) {
    if (!(std::abs(a[i] - b[i]) <= tolerance_deg)) return false;
  }
  return true;
}

Outcome<bool> ControllerSession::Moving() {
  const Outcome<a465::WhereReading> end = ReadWire(a465::Where::kEndPoint);
  if (!end.ok()) return Failed<bool>(end);
  const Outcome<a465::WhereReading> set_point = ReadWire(a465::Where::kCommanded);
  if (!set_point.ok()) return Failed<bool>(set_point);
  return Success(!SameJoints(set_point.value.joints_deg, end.value.joints_deg, options_.finished_tolerance_deg));
}

// ---- Motions ---------------------------------------------------------------------------------------------------

Outcome<Done> ControllerSession::JointStep(int joint_index, double delta_deg, a465::WireJointsDeg* end_point_deg,
                                          TimePoint deadline) {
  const std::optional<std::string> built = a465::JointCommand(joint_index + 1, delta_deg);
  if (!built) {
    return Failure<Done>(SessionStatus::kInvalidRequest, "joint " + std::to_string(joint_index + 1) +
                                                             ": the increment cannot be written on the wire");
  }
  const std::string& command = *built;
  a465::WireJointsDeg expected = *end_point_deg;
  expected[joint_index] += AsWritten(delta_deg);
  JointVector step_rad{};
  step_rad[joint_index] = std::abs(delta_deg) * 3.14159265358979323846 / 180.0;
  for (int attempt = 0; attempt < 2; ++attempt) {
    // Never sent at or after the deadline, a retry included. After a first attempt the end point said it was not
    // executed; still, it was written once: not "nothing sent".
    if (Expired(deadline)) {
      if (attempt == 0) return Failure<Done>(SessionStatus::kExpired, Quoted(command) + ": deadline passed");
      return Failure<Done>(SessionStatus::kTimeout, Quoted(command) + " was not executed (by the end point), and the "
                                                                      "deadline passed before it could be sent again");
    }
    guard_.Commanded(step_rad);
    const Outcome<Done> sent = Silent(command);
    if (sent.ok()) {
      *end_point_deg = expected;
      return sent;
    }
    if (!Unclear(sent)) return sent;
    // The answer was lost or not understood: the end point says whether the motion was queued.
    const Outcome<a465::WhereReading> end = ReadWire(a465::Where::kEndPoint);
    if (!end.ok()) return Failed<Done>(end);
    if (SameJoints(end.value.joints_deg, expected, options_.end_point_tolerance_deg)) {
      *end_point_deg = expected;
      return Success(Done{});
    }
    if (!SameJoints(end.value.joints_deg, *end_point_deg, options_.end_point_tolerance_deg)) {
      return Failure<Done>(SessionStatus::kGarbled, "after " + Quoted(command) + " (" + sent.message +
                                                        ") the end point is neither the old nor the expected one");
    }
    ++counters_.retries;  // not executed: safe to send again
  }
  return Failure<Done>(SessionStatus::kTimeout, Quoted(command) + " was not executed after two attempts");
}

Outcome<Done> ControllerSession::MoveJoints(bool relative, const JointVector& values_rad, TimePoint deadline) {
  const char* what = relative ? "joint increment" : "joint target";
  if (!AllFinite(values_rad.data(), a465::kNumJoints)) {
    return Failure<Done>(SessionStatus::kInvalidRequest, std::string(what) + " is not finite");
  }
  // What can be checked without the arm, before anything is written: an absolute target within the limits, a
  // relative step within the largest step.
  const std::string alone = relative ? options_.limits.CheckStep(JointVector{}, values_rad)
                                     : options_.limits.CheckTarget(values_rad);
  if (!alone.empty()) return Failure<Done>(SessionStatus::kInvalidRequest, std::string(what) + ": " + alone);
  if (Expired(deadline)) return ExpiredOutcome(what);
  const Outcome<a465::WhereReading> end = ReadWire(a465::Where::kEndPoint);
  if (!end.ok()) return Failed<Done>(end);
  a465::WireJointsDeg end_point = end.value.joints_deg;
  const JointVector from_rad = options_.joints.ToModel(end_point);
  JointVector target_rad = values_rad;
  if (relative) {
    for (int i = 0; i < a465::kNumJoints; ++i) target_rad[i] = from_rad[i] + values_rad[i];
  }
  // The whole target is checked before the first line is written: a move is sent whole or not at all.
  std::string refused = options_.limits.CheckTarget(target_rad);
  if (refused.empty()) refused = options_.limits.CheckStep(from_rad, target_rad);
  if (!refused.empty()) return Failure<Done>(SessionStatus::kInvalidRequest, std::string(what) + ": " + refused);
  const a465::WireJointsDeg target = options_.joints.ToWire(target_rad);
  bool sent_any = false;
  for (int i = 0; i < a465::kNumJoints; ++i) {
    const double delta_deg = target[i] - end_point[i];
    if (std::abs(delta_deg) < kSmallestStepDeg) continue;
    if (Expired(deadline)) {
      if (!sent_any) return ExpiredOutcome(what);
      return Failure<Done>(SessionStatus::kTimeout, std::string(what) + ": the deadline passed after joint " +
                                                        std::to_string(i) + "; executed in part");
    }
    const Outcome<Done> step = JointStep(i, delta_deg, &end_point, deadline);
    if (step.status == SessionStatus::kExpired && sent_any) {
      return Failure<Done>(SessionStatus::kTimeout, step.message + "; executed in part");
    }
    if (!step.ok()) return step;
    sent_any = true;
  }
  return Success(Done{});
}

Outcome<Done> ControllerSession::MoveJointsBy(const JointVector& delta_rad, TimePoint deadline) {
  return MoveJoints(true, delta_rad, deadline);
}

Outcome<Done> ControllerSession::MoveJointsTo(const JointVector& target_rad, TimePoint deadline) {
  return MoveJoints(false, target_rad, deadline);
}

Outcome<Done> ControllerSession::MoveStraightBy(const RigidTransformParameters& delta, TimePoint deadline) {
  const std::string refused = options_.limits.CheckStraightStep(delta);
  if (!refused.empty()) return Failure<Done>(SessionStatus::kInvalidRequest, refused);
  const std::string& name = options_.location_variable;
  const a465::WireLocation shift = a465::ToWire(delta);
  const std::optional<std::string> shift_command = a465::ShiftCommand(name, shift);
  if (!shift_command) {
    return Failure<Done>(SessionStatus::kInvalidRequest, "the straight-line step cannot be written on the wire");
  }
  if (Expired(deadline)) return ExpiredOutcome("straight-line step");
  // "here p" stores the actual location: the shifted location is the expected end point.
  const Outcome<a465::WhereReading> before = ReadWire(a465::Where::kActual);
  if (!before.ok()) return Failed<Done>(before);
  const Outcome<a465::WhereReading> end_before = ReadWire(a465::Where::kEndPoint);
  if (!end_before.ok()) return Failed<Done>(end_before);
  // The arm must be where the limits allow before a line starts there (the controller checks the path itself).
  const std::string start_refused = options_.limits.CheckTarget(options_.joints.ToModel(end_before.value.joints_deg));
  if (!start_refused.empty()) {
    return Failure<Done>(SessionStatus::kInvalidRequest, "straight-line step from outside the limits: " + start_refused);
  }
  const a465::WireLocation& from = before.value.world;
  const a465::WireLocation expected{from.x_mm + AsWritten(shift.x_mm),          from.y_mm + AsWritten(shift.y_mm),
                                    from.z_mm + AsWritten(shift.z_mm),          from.yaw_deg + AsWritten(shift.yaw_deg),
                                    from.pitch_deg + AsWritten(shift.pitch_deg), from.roll_deg + AsWritten(shift.roll_deg)};
  // "here p" then "wshift p": together they are safe to repeat (here resets p), so a lost answer repeats both.
  Outcome<Done> prepared;
  for (int attempt = 0; attempt < options_.attempts; ++attempt) {
    if (attempt > 0) ++counters_.retries;
    if (Expired(deadline)) return ExpiredOutcome("straight-line step");
    prepared = Silent(a465::StoreHereCommand(name));
    if (prepared.ok()) prepared = Silent(*shift_command);
    if (prepared.ok() || !Unclear(prepared)) break;
  }
  if (!prepared.ok()) return prepared;
  const std::string command = a465::StraightMoveCommand(name);
  // A straight line of at most max_straight_step_m moves no joint faster than the arm can: the end point may move by
  // up to the largest step of one move.
  guard_.Commanded(options_.limits.max_step_rad);
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (Expired(deadline)) {
      if (attempt == 0) return ExpiredOutcome("straight-line step");
      return Failure<Done>(SessionStatus::kTimeout, Quoted(command) + " was not executed (by the end point), and the "
                                                                      "deadline passed before it could be sent again");
    }
    const Outcome<Done> sent = Silent(command);
    if (sent.ok() || !Unclear(sent)) return sent;
    const Outcome<a465::WhereReading> end = ReadWire(a465::Where::kEndPoint);
    if (!end.ok()) return Failed<Done>(end);
    if (SameLocation(end.value.world, expected, options_.end_point_tolerance_mm, options_.end_point_tolerance_deg)) {
      return Success(Done{});
    }
    if (!SameJoints(end.value.joints_deg, end_before.value.joints_deg, options_.end_point_tolerance_deg)) {
      return Failure<Done>(SessionStatus::kGarbled, "after " + Quoted(command) + " (" + sent.message +
                                                        ") the end point is neither the old nor the expected one");
    }
    ++counters_.retries;  // not executed; p still holds the shifted location
  }
  return Failure<Done>(SessionStatus::kTimeout, Quoted(command) + " was not executed after two attempts");
}

Outcome<Done> ControllerSession::Ready(TimePoint deadline) {
  if (Expired(deadline)) return ExpiredOutcome("ready");
  // The ready position is the controller's own; its joints are not known here: the end point may move anywhere
  // within the limits.
  guard_.Reset();
  // Going to the ready position twice ends in the same place: repeated when the answer is lost, but never at or
  // after the deadline.
  Outcome<Done> last;
  for (int attempt = 0; attempt < options_.attempts; ++attempt) {
    if (Expired(deadline)) {
      if (attempt == 0) return ExpiredOutcome("ready");
      return Failure<Done>(SessionStatus::kTimeout,
                           "'ready': " + last.message + "; the deadline passed before it could be sent again");
    }
    if (attempt > 0) ++counters_.retries;
    last = Silent(a465::ReadyCommand());
    if (last.ok() || !Unclear(last)) return last;
  }
  return last;
}

Outcome<Done> ControllerSession::Halt() {
  // The end point comes back to where the arm stops: anywhere between the old end point and here.
  guard_.ForgetEndPoint();
  std::string problem;
  if (port_.cancelled()) {
    const SerialLink::Status written = port_.WriteAfterCancel(a465::HaltCommand(), milliseconds(200), &problem);
    if (written != SerialLink::Status::kOk) return Failure<Done>(FromLink(written), "halt: " + problem);
    return Success(Done{});
  }
  // At once, whatever came before: no deadline, no retry, no resynchronisation before it.
  exchange_deadline_.reset();
  counters_.stale_bytes += static_cast<long>(port_.DiscardInput());
  const SerialLink::Status written = WriteLine(a465::HaltCommand(), &problem);
  if (written != SerialLink::Status::kOk) return Failure<Done>(FromLink(written), "halt: " + problem);
  a465::ReplyReader reader(prompt_);
  const SerialLink::Status read =
      ReadUntilPrompt(port_, clock_, reader, clock_.Now() + options_.reply_timeout, &problem);
  if (read != SerialLink::Status::kOk) {
    return Failure<Done>(FromLink(read), "halt written; no answer to it within " +
                                             std::to_string(options_.reply_timeout.count()) + " ms");
  }
  const a465::Reply reply = a465::ParseReply(a465::HaltCommand(), reader.lines());
  if (!reader.clean() || !reply.problem.empty() || reply.error || !reply.body.empty()) {
    return Failure<Done>(SessionStatus::kGarbled, "halt written; its answer does not read as done");
  }
  return Success(Done{});
}

Outcome<ControllerPosition> ControllerSession::WaitUntilFinished(milliseconds timeout) {
  const auto deadline = clock_.Now() + timeout;
  const Outcome<a465::WhereReading> end = ReadWire(a465::Where::kEndPoint);
  if (!end.ok()) return Failed<ControllerPosition>(end);
  while (true) {
    const Outcome<a465::WhereReading> set_point = ReadWire(a465::Where::kCommanded);
    if (!set_point.ok()) return Failed<ControllerPosition>(set_point);
    if (SameJoints(set_point.value.joints_deg, end.value.joints_deg, options_.finished_tolerance_deg)) break;
    if (clock_.Now() >= deadline) {
      return Failure<ControllerPosition>(SessionStatus::kTimeout, "the motion did not finish within " +
                                                                      std::to_string(timeout.count()) + " ms");
    }
    clock_.SleepFor(std::min(options_.move_poll_interval, Left(clock_.Now(), deadline)));
  }
  return Read(a465::Where::kActual);
}

}  // namespace rmc::lab

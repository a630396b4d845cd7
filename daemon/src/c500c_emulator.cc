// The C500C emulator's terminal, thread and faults (c500c_emulator.h); the shell itself is ash_shell.cc.
#include "rmc/lab/c500c_emulator.h"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/eventfd.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <random>
#include <stdexcept>
#include <thread>

#include "ash_shell.h"

namespace rmc::lab {

namespace {

using Clock = std::chrono::steady_clock;

// A line longer than this is not a command: it is dropped, as a line buffer would overflow.
constexpr std::size_t kMaxLineLength = 1024;
// Output for a terminal nobody reads is kept up to this much, then dropped (bytes lost on an open line).
constexpr std::size_t kMaxPendingOutput = 1 << 16;

std::string SystemReason() { return std::strerror(errno); }

void MakeRaw(int fd) {
  termios options{};
  if (::tcgetattr(fd, &options) == 0) {
    ::cfmakeraw(&options);
    ::tcsetattr(fd, TCSANOW, &options);
  }
}

}  // namespace

std::string EmulatorOptions::Check() const {
  if (!a465::IsValidVariableName(app)) return "app: '" + app + "' is not a name";
  if (!(time_scale > 0.0) || !std::isfinite(time_scale)) return "time_scale: must be a positive number";
  for (int i = 0; i < 6; ++i) {
    if (!(max_joint_speed_rad_s[i] > 0.0) || !std::isfinite(max_joint_speed_rad_s[i])) {
      return "max_joint_speed_rad_s[" + std::to_string(i) + "]: must be a positive number";
    }
  }
  if (!(max_linear_speed_m_s > 0.0) || !std::isfinite(max_linear_speed_m_s)) {
    return "max_linear_speed_m_s: must be a positive number";
  }
  if (!(max_angular_speed_rad_s > 0.0) || !std::isfinite(max_angular_speed_rad_s)) {
    return "max_angular_speed_rad_s: must be a positive number";
  }
  if (speed_percent < 1 || speed_percent > 100) return "speed_percent: must be 1 to 100";
  const std::string convention = joints.Check();
  if (!convention.empty()) return "joints: " + convention;
  return "";
}

namespace {

// The next `count` lines whose verb is `verb` ("" for any line).
struct Fault {
  int count = 0;
  std::string verb;

  // Whether the fault hits a line of this verb; counts it if so.
  bool Takes(const std::string& line_verb) {
    if (count <= 0 || (!verb.empty() && verb != line_verb)) return false;
    --count;
    return true;
  }
};

}  // namespace

struct C500cEmulator::State {
  State(std::shared_ptr<EmulatedArm> arm_in, EmulatorOptions options_in)
      : arm(std::move(arm_in)), options(std::move(options_in)), shell(*arm, options), noise(options.noise_seed) {}

  // ---- Shared with the public functions, under `mutex`.
  std::shared_ptr<EmulatedArm> arm;
  const EmulatorOptions options;
  mutable std::mutex mutex;
  AshShell shell;
  std::condition_variable disconnected;  // notified when a disconnect has closed the terminal
  int noise_bytes = 0;
  bool noise_printable = false;
  Fault drop;
  Fault lose;
  Fault delay;
  std::chrono::milliseconds reply_delay{0};
  Fault fail;
  std::string failure_code;
  Fault corrupt;
  std::function<std::string(const std::string&)> corruption;
  std::vector<std::string> lines_received;
  std::optional<std::chrono::milliseconds> disconnect_request;
  std::string unasked;  // SendUnasked's bytes, for the thread to queue
  int commands = 0;
  bool connected = false;
  std::string slave_path;
  bool stop = false;

  // ---- The thread's own.
  std::thread thread;
  int wake_fd = -1;
  int master_fd = -1;
  int held_slave_fd = -1;  // kept open so that the master does not see a hang-up between two host connections
  std::optional<Clock::time_point> reopen_at;
  const Clock::time_point start = Clock::now();
  struct Pending {
    Clock::time_point due;
    std::string bytes;
  };
  std::deque<Pending> replies;  // waiting for their time, in order
  std::string output;           // to be written now
  std::string line;
  bool last_was_cr = false;
  std::mt19937_64 noise;

  double EmulatedNow() const {
    return std::chrono::duration<double>(Clock::now() - start).count() * options.time_scale;
  }

  void OpenTerminal();
  void CloseTerminal();
  void Run();
  void HandleInput(const char* bytes, std::size_t count);
  void CompleteLine();
  std::string NoiseBytes(int count, bool printable);
  void Queue(std::string bytes);
};

void C500cEmulator::State::OpenTerminal() {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master < 0) throw std::runtime_error("C500C emulator: posix_openpt: " + SystemReason());
  char name[128];
  if (::grantpt(master) != 0 || ::unlockpt(master) != 0 || ::ptsname_r(master, name, sizeof(name)) != 0) {
    const std::string reason = SystemReason();
    ::close(master);
    throw std::runtime_error("C500C emulator: cannot set up the pseudo-terminal: " + reason);
  }
  const int slave = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (slave < 0) {
    const std::string reason = SystemReason();
    ::close(master);
    throw std::runtime_error(std::string("C500C emulator: cannot open ") + name + ": " + reason);
  }
  // Raw from the start: no echo or line editing by the terminal; the controller echoes by itself.
  MakeRaw(slave);
  ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
  if (!options.link_path.empty()) {
    // Replaced atomically, so a host reopening the link finds the old terminal or the new one, never nothing
    // half-made.
    const std::string temporary = options.link_path + ".new";
    ::unlink(temporary.c_str());
    if (::symlink(name, temporary.c_str()) != 0 || ::rename(temporary.c_str(), options.link_path.c_str()) != 0) {
      const std::string reason = SystemReason();
      ::close(slave);
      ::close(master);
      throw std::runtime_error("C500C emulator: cannot link " + options.link_path + " to " + name + ": " + reason);
    }
  }
  master_fd = master;
  held_slave_fd = slave;
  std::lock_guard<std::mutex> lock(mutex);
  slave_path = name;
  connected = true;
}

void C500cEmulator::State::CloseTerminal() {
  if (!options.link_path.empty()) ::unlink(options.link_path.c_str());
  if (master_fd >= 0) ::close(master_fd);
  if (held_slave_fd >= 0) ::close(held_slave_fd);
  master_fd = -1;
  held_slave_fd = -1;
  replies.clear();
  output.clear();
  line.clear();
  std::lock_guard<std::mutex> lock(mutex);
  connected = false;
  disconnected.notify_all();
}

std::string C500cEmulator::State::NoiseBytes(int count, bool printable) {
  std::string bytes;
  std::uniform_int_distribution<int> any(0, 255);
  while (static_cast<int>(bytes.size()) < count) {
    const int value = any(noise);
    const bool is_text = (value >= 0x20 && value < 0x7f) || value == '\t';
    // Never line ends: noise must not make lines of its own that end a reply early.
    if (value == '\r' || value == '\n' || (is_text && !printable)) continue;
    bytes += static_cast<char>(value);
  }
  return bytes;
}

void C500cEmulator::State::Queue(std::string bytes) {
  if (output.size() + bytes.size() > kMaxPendingOutput) return;
  output += bytes;
}

void C500cEmulator::State::HandleInput(const char* bytes, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) {
    const char c = bytes[i];
    if (c == '\n' && last_was_cr) {
      last_was_cr = false;
      continue;  // CR LF from the host is one line end
    }
    last_was_cr = c == '\r';
    if (c == '\r' || c == '\n') {
      CompleteLine();
    } else if (line.size() < kMaxLineLength) {
      line += c;
    }
  }
}

void C500cEmulator::State::CompleteLine() {
  std::string command;
  command.swap(line);
  const std::string verb = a465::SplitCommandLine(command).verb;
  std::string reply;
  Clock::time_point due = Clock::now();
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (lose.Takes(verb)) return;
    ++commands;
    if (lines_received.size() < 100000) lines_received.push_back(command);
    // The echo is the terminal's: it comes at once, whatever becomes of the reply. Echoed as a whole line, which
    // over a pseudo-terminal the host cannot tell from a byte-by-byte echo.
    if (options.echo) Queue(command + std::string(a465::kLineEnd));
    reply = fail.Takes(verb) ? shell.ErrorReply(failure_code) : shell.Execute(command, EmulatedNow());
    if (drop.Takes(verb)) return;
    if (corrupt.Takes(verb) && corruption) reply = corruption(reply);
    if (noise_bytes > 0) {
      reply = NoiseBytes(noise_bytes, noise_printable) + reply;
      noise_bytes = 0;
    }
    if (delay.Takes(verb)) due += reply_delay;
  }
  // In order: a reply never overtakes a delayed one before it.
  if (!replies.empty() && replies.back().due > due) due = replies.back().due;
  replies.push_back(Pending{due, std::move(reply)});
}

void C500cEmulator::State::Run() {
  while (true) {
    std::optional<std::chrono::milliseconds> disconnect;
    std::string unasked_now;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (stop) break;
      disconnect.swap(disconnect_request);
      unasked_now.swap(unasked);
    }
    if (!unasked_now.empty()) Queue(std::move(unasked_now));
    Clock::time_point now = Clock::now();
    if (disconnect) {
      CloseTerminal();
      reopen_at = now + *disconnect;
    }
    if (reopen_at && now >= *reopen_at) {
      reopen_at.reset();
      try {
        OpenTerminal();
      } catch (const std::exception&) {
        reopen_at = now + std::chrono::milliseconds(100);  // try again; the host keeps seeing a dead line
      }
    }
    while (!replies.empty() && replies.front().due <= now) {
      Queue(std::move(replies.front().bytes));
      replies.pop_front();
    }

    // Sleep until input, the next reply's time, the end of the running motion or a reopening; never long, so
    // that motions end (MotionFinished) close to their time.
    std::chrono::milliseconds wait(200);
    auto sooner = [&](Clock::time_point when) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(when - now) + std::chrono::milliseconds(1);
      wait = std::clamp(left, std::chrono::milliseconds(0), wait);
    };
    if (!replies.empty()) sooner(replies.front().due);
    if (reopen_at) sooner(*reopen_at);
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (shell.moving()) wait = std::min(wait, std::chrono::milliseconds(5));
    }
    pollfd fds[2] = {{wake_fd, POLLIN, 0}, {master_fd, static_cast<short>(POLLIN | (output.empty() ? 0 : POLLOUT)), 0}};
    const int count = master_fd >= 0 ? 2 : 1;
    if (::poll(fds, count, static_cast<int>(wait.count())) < 0 && errno != EINTR) break;
    if (fds[0].revents & POLLIN) {
      std::uint64_t ignored = 0;
      [[maybe_unused]] const ssize_t drained = ::read(wake_fd, &ignored, sizeof(ignored));
    }
    if (count == 2 && (fds[1].revents & POLLIN)) {
      char buffer[512];
      const ssize_t received = ::read(master_fd, buffer, sizeof(buffer));
      if (received > 0) HandleInput(buffer, static_cast<std::size_t>(received));
    }
    if (count == 2 && !output.empty()) {
      const ssize_t written = ::write(master_fd, output.data(), output.size());
      if (written > 0) output.erase(0, static_cast<std::size_t>(written));
    }
    std::vector<JointVector> finished;
    {
      std::lock_guard<std::mutex> lock(mutex);
      shell.Advance(EmulatedNow());
      finished = shell.TakeFinished();
    }
    for (const JointVector& at_rest : finished) arm->MotionFinished(at_rest);
  }
  CloseTerminal();
}

C500cEmulator::C500cEmulator(std::shared_ptr<EmulatedArm> arm, EmulatorOptions options) {
  if (!arm) throw std::invalid_argument("C500C emulator: no arm");
  const std::string problem = options.Check();
  if (!problem.empty()) throw std::invalid_argument("C500C emulator options: " + problem);
  state_ = std::make_unique<State>(std::move(arm), std::move(options));
  state_->wake_fd = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (state_->wake_fd < 0) throw std::runtime_error("C500C emulator: eventfd: " + SystemReason());
  try {
    state_->OpenTerminal();
  } catch (...) {
    ::close(state_->wake_fd);
    throw;
  }
  state_->thread = std::thread([state = state_.get()] { state->Run(); });
}

C500cEmulator::~C500cEmulator() {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->stop = true;
  }
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t written = ::write(state_->wake_fd, &one, sizeof(one));
  state_->thread.join();
  ::close(state_->wake_fd);
}

std::string C500cEmulator::device_path() const {
  if (!state_->options.link_path.empty()) return state_->options.link_path;
  std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->slave_path;
}

void C500cEmulator::InjectNoise(int bytes, bool printable) {
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->noise_bytes = bytes;
  state_->noise_printable = printable;
}

void C500cEmulator::DropReplies(int count, const std::string& verb) {
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->drop = Fault{count, verb};
}

void C500cEmulator::LoseCommands(int count, const std::string& verb) {
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->lose = Fault{count, verb};
}

void C500cEmulator::DelayReplies(int count, std::chrono::milliseconds delay, const std::string& verb) {
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->delay = Fault{count, verb};
  state_->reply_delay = delay;
}

void C500cEmulator::FailCommands(int count, const std::string& code, const std::string& verb) {
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->fail = Fault{count, verb};
  state_->failure_code = code;
}

void C500cEmulator::CorruptReplies(int count, std::function<std::string(const std::string&)> transform,
                                   const std::string& verb) {
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->corrupt = Fault{count, verb};
  state_->corruption = std::move(transform);
}

void C500cEmulator::SendUnasked(const std::string& bytes) {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    state_->unasked += bytes;
    if (state_->unasked.size() > kMaxPendingOutput) state_->unasked.resize(kMaxPendingOutput);
  }
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t written = ::write(state_->wake_fd, &one, sizeof(one));
}

void C500cEmulator::SetArmPower(bool on) {
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->shell.set_arm_power(on);
}

void C500cEmulator::Disconnect(std::chrono::milliseconds down_time) {
  std::unique_lock<std::mutex> lock(state_->mutex);
  state_->disconnect_request = down_time;
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t written = ::write(state_->wake_fd, &one, sizeof(one));
  // Returns once the line is down, so that what the caller does next meets a dead line.
  state_->disconnected.wait_for(lock, std::chrono::seconds(2), [&] { return !state_->connected; });
}

std::string C500cEmulator::Jog(const JointVector& target_rad) {
  std::string problem;
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    AshShell& shell = state_->shell;
    const double now = state_->EmulatedNow();
    const a465::JointConvention& convention = state_->options.joints;
    // The limits first, so that a refused jog leaves every joint where it is (the shell checks one motion at a time).
    const std::array<JointLimit, 6> limits = state_->arm->Limits();
    for (int j = 0; j < 6; ++j) {
      if (!(target_rad[j] >= limits[j].lower && target_rad[j] <= limits[j].upper)) {
        const std::string reply = shell.ErrorReply(a465::ErrorCode(a465::ErrorKind::kJointLimit, j + 1));
        return reply.substr(0, reply.size() - shell.Prompt().size());
      }
    }
    for (int j = 0; j < 6 && problem.empty(); ++j) {
      // From the end of what is queued, so that successive jogs do not accumulate the wire's rounding.
      const double delta_deg = convention.ToWire(target_rad)[j] - convention.ToWire(shell.EndPoint())[j];
      if (std::abs(delta_deg) < 0.00005) continue;
      std::string line = a465::JointCommand(j + 1, delta_deg).value_or("joint");
      while (!line.empty() && (line.back() == '\r' || line.back() == '\n')) line.pop_back();
      const std::string reply = shell.Execute(line, now);
      if (reply != shell.Prompt()) problem = reply.substr(0, reply.size() - shell.Prompt().size());
    }
  }
  // Wakes the thread, so that it follows the motion (and tells its end) from now on.
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t written = ::write(state_->wake_fd, &one, sizeof(one));
  return problem;
}

JointVector C500cEmulator::actual_joints() const {
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->shell.Advance(state_->EmulatedNow());
  return state_->shell.Actual();
}

bool C500cEmulator::moving() const {
  std::lock_guard<std::mutex> lock(state_->mutex);
  state_->shell.Advance(state_->EmulatedNow());
  return state_->shell.moving();
}

std::vector<std::string> C500cEmulator::lines_received() const {
  std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->lines_received;
}

int C500cEmulator::commands_received() const {
  std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->commands;
}

bool C500cEmulator::connected() const {
  std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->connected;
}

}  // namespace rmc::lab

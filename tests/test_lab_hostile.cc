// The controller session (ControllerSession over SerialPort) against a hostile C500C emulator on a pseudo-terminal,
// one test per case of issue 13: a noise byte inside a joint reading, readings of 1e308 and 1.2e19, replies cut
// short, a line that never ends, moves beyond the limits, and a halt during a long move. Each test asserts what went
// out on the line (the emulator's lines_received(), against the test's own grammar from docs/a465-protocol.md) and
// where the emulated arm is (actual_joints(), the emulator's physics).
// GCC 12 at -O1 under the sanitizers (the sanitizer pass of scripts/test) warns inside <regex>'s own templates: a
// false -Wmaybe-uninitialized in std::function's move, in code this file only instantiates.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <mutex>
#include <random>
#include <regex>

#include <string>
#include <thread>
#include <vector>

#include "rmc/lab/a465_protocol.h"
#include "rmc/lab/c500c_emulator.h"
#include "rmc/lab/controller_session.h"
#include "rmc/lab/emulated_arm.h"
#include "rmc/lab/motion_limits.h"
#include "rmc/lab/serial_port.h"
#include "lab_fixtures.h"
#include "robot_fixtures.h"

namespace rmc::lab {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using testing::kRadPerDeg;

constexpr double kTimeScale = 20.0;
constexpr double kDegPerRad = 1.0 / kRadPerDeg;
// The wire's four decimals of a degree, and the emulator's settling: where a joint ends after a commanded move.
constexpr double kJointToleranceDeg = 0.0002;

// Joint 1 at 10 deg: its reading is "10.0000" on the wire, the number of the issue.
const JointVector kStart{10.0 * kRadPerDeg, -0.4, 0.9, 0.3, 0.8, -0.5};

// ---- The test's own grammar of what the host may write (docs/a465-protocol.md, "Commands") --------------------

bool IsCommandLine(const std::string& line) {
  static const std::string n = "-?[0-9]{1,4}\\.[0-9]{4}";
  static const std::regex grammar(
      "(|w0|w2|w4|here|speed|ready|robotver|halt|y|n|ash test|online (on|off)|speed ([1-9]|[1-9][0-9]|100)|"
      "here rmc_p|move rmc_p|moves rmc_p|joint [1-6]," +
      n + "|wshift rmc_p(," + n + "){6})");
  for (char c : line) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u > 0x7e) return false;
  }
  return std::regex_match(line, grammar);
}

bool IsMotionLine(const std::string& line) {
  const std::string verb = line.substr(0, line.find(' '));
  return verb == "joint" || verb == "move" || verb == "moves" || verb == "ready" || verb == "wshift";
}

bool IsJointLine(const std::string& line) { return line.rfind("joint ", 0) == 0; }

std::vector<std::string> JointLines(const std::vector<std::string>& lines, std::size_t from = 0) {
  std::vector<std::string> out;
  for (std::size_t i = from; i < lines.size(); ++i) {
    if (IsJointLine(lines[i])) out.push_back(lines[i]);
  }
  return out;
}

void ExpectAllInGrammar(const std::vector<std::string>& lines) {
  for (const std::string& line : lines) EXPECT_TRUE(IsCommandLine(line)) << "written: '" << line << "'";
}

// The resident memory of this process, bytes (/proc/self/statm's second field, in pages).
long ResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return resident * ::sysconf(_SC_PAGESIZE);
}

// Every line the emulator received, with when it was first seen there (polled every millisecond).
class LineWatcher {
 public:
  struct Seen {
    std::string line;
    Clock::time_point at;
  };
  explicit LineWatcher(const C500cEmulator& emulator) : emulator_(emulator), thread_([this] { Run(); }) {}
  ~LineWatcher() {
    stop_ = true;
    thread_.join();
  }
  std::vector<Seen> seen() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return seen_;
  }

 private:
  void Run() {
    while (!stop_) {
      const std::vector<std::string> lines = emulator_.lines_received();
      const Clock::time_point now = Clock::now();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        for (std::size_t i = seen_.size(); i < lines.size(); ++i) seen_.push_back(Seen{lines[i], now});
      }
      std::this_thread::sleep_for(milliseconds(1));
    }
  }

  const C500cEmulator& emulator_;
  mutable std::mutex mutex_;
  std::vector<Seen> seen_;
  std::atomic<bool> stop_{false};
  std::thread thread_;  // last: started once the rest is made
};

Clock::time_point SecondsFromNow(double seconds) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

class LabHostile : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = rmc::testing::LoadConfigRobot("crs_a465");
    arm_ = std::make_shared<NominalArm>(model_);
    EmulatorOptions options;
    options.time_scale = kTimeScale;
    options.initial_joints_rad = kStart;
    options.link_path = directory_.File("c500c");
    emulator_ = std::make_unique<C500cEmulator>(arm_, options);
    settings_.device = emulator_->device_path();
    SessionOptions session_options;
    session_options.reply_timeout = milliseconds(250);
    session_options.resync_quiet = milliseconds(20);
    session_options.reconnect_timeout = milliseconds(2000);
    session_options.move_poll_interval = milliseconds(5);
    for (int i = 0; i < 6; ++i) session_options.limits.joints[i] = model_.joint_limits[static_cast<std::size_t>(i)];
    // The emulator runs kTimeScale times faster than the A465: its readings change that much faster.
    for (double& speed : session_options.limits.max_speed_rad_s) speed *= kTimeScale;
    session_ = std::make_unique<ControllerSession>(port_, settings_, session_options);
    const Outcome<std::string> connected = session_->Connect();
    ASSERT_TRUE(connected.ok()) << connected.message;
  }

  // Waits until the emulated arm is at rest; its joints.
  JointVector AtRest() {
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    while (emulator_->moving() && Clock::now() < deadline) std::this_thread::sleep_for(milliseconds(5));
    EXPECT_FALSE(emulator_->moving());
    return emulator_->actual_joints();
  }

  void ExpectArmAt(const JointVector& expected) {
    const JointVector actual = AtRest();
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(actual[i] * kDegPerRad, expected[i] * kDegPerRad, kJointToleranceDeg) << "joint " << i + 1;
    }
  }

  // A 5 deg move of joint 1 with a deadline 5 s ahead.
  Outcome<Done> FiveDegreesOfJointOne() {
    JointVector delta{};
    delta[0] = 5.0 * kRadPerDeg;
    return session_->MoveJointsBy(delta, SecondsFromNow(5.0));
  }

  testing::TempDirectory directory_{{"c500c", "c500c.new"}};
  RobotModel model_;
  std::shared_ptr<NominalArm> arm_;
  std::unique_ptr<C500cEmulator> emulator_;
  SerialSettings settings_;
  SerialPort port_;
  std::unique_ptr<ControllerSession> session_;
};

// The first number of the joints line of a "where" reply, as [begin, end) in `reply`.
std::pair<std::size_t, std::size_t> FirstJointNumber(const std::string& reply) {
  const std::size_t begin = reply.find("joints: #{");
  if (begin == std::string::npos) return {std::string::npos, std::string::npos};
  const std::size_t start = begin + 10;
  return {start, reply.find(',', start)};
}

// ---- A noise byte inside "10.0000" ----------------------------------------------------------------------------

TEST_F(LabHostile, NoiseByteInsideAJointReadingIsRefusedAndTheMoveGoesOutExact) {
  // As measured (issue 13): the noise byte where the point was, "10\x01" "0000", which read without it is 100000.
  // Then a noise byte inserted into the number, "1\x01" "0.0000".
  const std::vector<std::function<std::string(const std::string&)>> transforms = {
      [](const std::string& reply) {
        std::string out = reply;
        const auto [begin, end] = FirstJointNumber(out);
        if (begin == std::string::npos) return out;
        out[out.find('.', begin)] = '\x01';
        return out;
      },
      [](const std::string& reply) {
        std::string out = reply;
        const auto [begin, end] = FirstJointNumber(out);
        if (begin == std::string::npos) return out;
        out.insert(begin + 1, "\x01");
        return out;
      }};
  JointVector expected = kStart;
  for (std::size_t t = 0; t < transforms.size(); ++t) {
    SCOPED_TRACE("transform " + std::to_string(t));
    const std::size_t lines_before = emulator_->lines_received().size();
    const int garbled_before = session_->counters().garbled;
    const long noise_before = session_->counters().noise_bytes;
    emulator_->CorruptReplies(1, transforms[t], "w4");
    const Outcome<Done> moved = FiveDegreesOfJointOne();
    ASSERT_TRUE(moved.ok()) << moved.message;
    const std::vector<std::string> lines = emulator_->lines_received();
    // The corrupted w4 was refused whole and asked again; the move is exactly the 5 deg asked for.
    EXPECT_GT(session_->counters().garbled, garbled_before);
    EXPECT_GT(session_->counters().noise_bytes, noise_before);
    int w4 = 0;
    for (std::size_t i = lines_before; i < lines.size(); ++i) w4 += lines[i] == "w4";
    EXPECT_GE(w4, 2);
    EXPECT_EQ(JointLines(lines, lines_before), std::vector<std::string>{"joint 1,5.0000"});
    ExpectAllInGrammar(lines);
    expected[0] += 5.0 * kRadPerDeg;
    ExpectArmAt(expected);
  }
}

// ---- Readings of 1e308 and 1.2e19 -----------------------------------------------------------------------------

TEST_F(LabHostile, HugeReadingsAreRefusedAndNeverBecomeAMove) {
  JointVector expected = kStart;
  for (const std::string huge : {"1e308", "1.2e19", "12345678901234567168.0000", "100000.0000"}) {
    for (int corrupted : {1, 3}) {
      SCOPED_TRACE(huge + ", " + std::to_string(corrupted) + " reply(ies) corrupted");
      const std::size_t lines_before = emulator_->lines_received().size();
      emulator_->CorruptReplies(
          corrupted,
          [huge](const std::string& reply) {
            std::string out = reply;
            const auto [begin, end] = FirstJointNumber(out);
            if (begin != std::string::npos) out.replace(begin, end - begin, huge);
            return out;
          },
          "w4");
      const Outcome<Done> moved = FiveDegreesOfJointOne();
      const std::vector<std::string> lines = emulator_->lines_received();
      ExpectAllInGrammar(lines);
      const std::vector<std::string> joints = JointLines(lines, lines_before);
      if (corrupted == 1) {
        // Refused, asked again, then the move exactly as asked.
        ASSERT_TRUE(moved.ok()) << moved.message;
        EXPECT_EQ(joints, std::vector<std::string>{"joint 1,5.0000"});
        expected[0] += 5.0 * kRadPerDeg;
      } else {
        // Every attempt refused: no motion at all.
        EXPECT_FALSE(moved.ok());
        EXPECT_TRUE(moved.status == SessionStatus::kGarbled || moved.status == SessionStatus::kTimeout)
            << SessionStatusName(moved.status) << ": " << moved.message;
        EXPECT_TRUE(joints.empty()) << joints.front();
      }
      ExpectArmAt(expected);
    }
  }
}

// ---- Replies cut short ----------------------------------------------------------------------------------------

TEST_F(LabHostile, PartialRepliesNeverMakeAMoveAfterItsDeadline) {
  const JointVector start = AtRest();
  LineWatcher watcher(*emulator_);
  // 65 % of the replies (prompt included) cut short at a random point, seeded; the emulator's thread calls this.
  auto rng = std::make_shared<std::mt19937>(65);
  auto rng_mutex = std::make_shared<std::mutex>();
  emulator_->CorruptReplies(1000000, [rng, rng_mutex](const std::string& reply) {
    std::lock_guard<std::mutex> lock(*rng_mutex);
    if (std::uniform_real_distribution<double>(0.0, 1.0)(*rng) >= 0.65 || reply.empty()) return reply;
    return reply.substr(0, std::uniform_int_distribution<std::size_t>(0, reply.size() - 1)(*rng));
  });
  struct Call {
    Clock::time_point begin, end, deadline;
    SessionStatus status;
  };
  std::vector<Call> calls;
  const auto& options = session_->options();
  // The longest a move may run past its deadline: its last exchange (a "w4" to check a lost answer, repeated) and
  // the resynchronisations after them.
  const double round_s = (options.reply_timeout.count() + options.resync_quiet.count()) * 1e-3;
  const double resync_s = 3.0 * options.attempts * round_s;
  const double bound_s = 3.0 * options.attempts * (options.reply_timeout.count() * 1e-3 + resync_s) + 1.0;
  for (int n = 0; n < 8; ++n) {
    JointVector delta{};
    delta[n % 3] = (n % 2 == 0 ? 2.0 : -1.5) * kRadPerDeg;
    Call call;
    call.begin = Clock::now();
    call.deadline = call.begin + milliseconds(2000);
    call.status = session_->MoveJointsBy(delta, call.deadline).status;
    call.end = Clock::now();
    calls.push_back(call);
    EXPECT_LT(std::chrono::duration<double>(call.end - call.deadline).count(), bound_s)
        << "move " << n << " returned long after its deadline";
  }
  emulator_->CorruptReplies(0, nullptr);
  std::this_thread::sleep_for(milliseconds(50));
  const std::vector<LineWatcher::Seen> seen = watcher.seen();
  // No joint line arrived after the deadline of the move that was running (50 ms for the emulator to take it and the
  // watcher to see it).
  int joint_lines = 0;
  for (const LineWatcher::Seen& s : seen) {
    if (!IsJointLine(s.line)) continue;
    ++joint_lines;
    for (const Call& call : calls) {
      if (s.at >= call.begin && s.at <= call.end + milliseconds(50)) {
        EXPECT_LT(s.at, call.deadline + milliseconds(50))
            << "'" << s.line << "' arrived "
            << std::chrono::duration<double>(s.at - call.deadline).count() << " s after its move's deadline";
      }
    }
  }
  const std::vector<std::string> lines = emulator_->lines_received();
  ExpectAllInGrammar(lines);
  // The arm made exactly the joint lines it received: nothing else moved it.
  JointVector expected = start;
  for (const std::string& line : JointLines(lines)) {
    const int joint = line[6] - '1';
    expected[static_cast<std::size_t>(joint)] += std::stod(line.substr(8)) * kRadPerDeg;
  }
  ExpectArmAt(expected);
  // And the line is usable again once the replies are whole.
  Outcome<ControllerPosition> read = session_->Read(a465::Where::kActual);
  if (!read.ok()) read = session_->Read(a465::Where::kActual);
  EXPECT_TRUE(read.ok()) << read.message;
  std::cout << joint_lines << " joint line(s) over " << calls.size() << " moves; statuses:";
  for (const Call& call : calls) std::cout << " " << SessionStatusName(call.status);
  std::cout << "\n";
}

// ---- A line that never ends -----------------------------------------------------------------------------------

TEST_F(LabHostile, EndlessLineIsDroppedWithBoundedMemoryAndTime) {
  const long resident_before = ResidentBytes();
  const long overflow_before = session_->counters().overflow_bytes;
  std::atomic<bool> stop{false};
  // 4 KiB blocks without a line end (and never a prompt), for 5 s.
  std::thread sender([&] {
    std::string block(4096, 'x');
    for (std::size_t i = 0; i < block.size(); ++i) block[i] = static_cast<char>('a' + i % 26);
    const auto until = Clock::now() + std::chrono::seconds(5);
    while (!stop && Clock::now() < until) {
      emulator_->SendUnasked(block);
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });
  const auto& options = session_->options();
  // One query at most: attempts x (its reply timeout + a resynchronisation of 3 x attempts rounds), and slack.
  const double round_s = (options.reply_timeout.count() + options.resync_quiet.count()) * 1e-3;
  const double bound_s =
      options.attempts * (options.reply_timeout.count() * 1e-3 + 3.0 * options.attempts * round_s) + 1.0;
  int queries = 0, answered = 0;
  const auto end = Clock::now() + std::chrono::seconds(5);
  while (Clock::now() < end) {
    const auto begin = Clock::now();
    const Outcome<ControllerPosition> read = session_->Read(a465::Where::kActual);
    const double took = std::chrono::duration<double>(Clock::now() - begin).count();
    ++queries;
    answered += read.ok();
    EXPECT_LT(took, bound_s) << "a query took " << took << " s";
    if (read.ok()) {
      for (int i = 0; i < 6; ++i) EXPECT_NEAR(read.value.joints_rad[i], kStart[i], 1e-6);
    }
  }
  stop = true;
  sender.join();
  EXPECT_GT(session_->counters().overflow_bytes, overflow_before);
  const long grown = ResidentBytes() - resident_before;
  if (testing::kResidentMemoryMeaningful) {
    EXPECT_LT(grown, 20L << 20) << "resident memory grew by " << grown << " bytes";
  }
  // Once the line is quiet, the session answers again.
  std::this_thread::sleep_for(milliseconds(100));
  Outcome<ControllerPosition> read = session_->Read(a465::Where::kActual);
  if (!read.ok()) read = session_->Read(a465::Where::kActual);
  EXPECT_TRUE(read.ok()) << read.message;
  ExpectAllInGrammar(emulator_->lines_received());
  EXPECT_TRUE(JointLines(emulator_->lines_received()).empty());
  ExpectArmAt(kStart);
  std::cout << queries << " queries, " << answered << " answered, overflow "
            << session_->counters().overflow_bytes - overflow_before << " bytes, resident +" << grown << " bytes\n";
}

// ---- Moves beyond the limits ----------------------------------------------------------------------------------

struct BadMove {
  std::string what;
  bool absolute;
  JointVector values;
};

std::vector<BadMove> BadMoves() {
  std::vector<BadMove> moves;
  JointVector v = kStart;
  v[0] = 1000.0;
  moves.push_back({"joint 1 to 1000 rad", true, v});
  v = kStart;
  v[1] = 91.0 * kRadPerDeg;  // 1 deg past joint 2's +90 deg (config/robots/crs_a465.yaml)
  moves.push_back({"joint 2 to 91 deg", true, v});
  v = kStart;
  v[5] = 1e300;
  moves.push_back({"joint 6 to 1e300 rad", true, v});
  JointVector d{};
  d[0] = 1000.0;
  moves.push_back({"joint 1 by 1000 rad", false, d});
  d = JointVector{};
  d[2] = 1e300;
  moves.push_back({"joint 3 by 1e300 rad", false, d});
  return moves;
}

TEST_F(LabHostile, MovesBeyondTheLimitsAreInvalidAndMoveNothing) {
  for (const BadMove& move : BadMoves()) {
    SCOPED_TRACE(move.what);
    const std::size_t lines_before = emulator_->lines_received().size();
    const Outcome<Done> out = move.absolute ? session_->MoveJointsTo(move.values, SecondsFromNow(5))
                                            : session_->MoveJointsBy(move.values, SecondsFromNow(5));
    EXPECT_EQ(out.status, SessionStatus::kInvalidRequest) << out.message;
    const std::vector<std::string> lines = emulator_->lines_received();
    for (std::size_t i = lines_before; i < lines.size(); ++i) {
      EXPECT_FALSE(IsMotionLine(lines[i])) << "written: '" << lines[i] << "'";
    }
    ExpectAllInGrammar(lines);
  }
  RigidTransformParameters step;
  step.z = 1e300;
  const std::size_t lines_before = emulator_->lines_received().size();
  EXPECT_EQ(session_->MoveStraightBy(step, SecondsFromNow(5)).status, SessionStatus::kInvalidRequest);
  EXPECT_EQ(emulator_->lines_received().size(), lines_before);
  ExpectArmAt(kStart);
}

// controller_session.h: "Every motion is checked against options().limits first (kInvalidRequest, nothing sent)";
// none of these needs a reading of the arm (an absolute target beyond the limits, a relative step larger than
// max_step_rad, 1e300): not a byte is written.
TEST_F(LabHostile, MovesBeyondTheLimitsWriteNothing) {
  for (const BadMove& move : BadMoves()) {
    SCOPED_TRACE(move.what);
    const std::vector<std::string> before = emulator_->lines_received();
    const Outcome<Done> out = move.absolute ? session_->MoveJointsTo(move.values, SecondsFromNow(5))
                                            : session_->MoveJointsBy(move.values, SecondsFromNow(5));
    EXPECT_EQ(out.status, SessionStatus::kInvalidRequest) << out.message;
    const std::vector<std::string> after = emulator_->lines_received();
    EXPECT_EQ(after.size(), before.size())
        << "first line written: '" << (after.size() > before.size() ? after[before.size()] : "") << "'";
  }
  ExpectArmAt(kStart);
}

// ---- Halt during a long move ----------------------------------------------------------------------------------

TEST_F(LabHostile, HaltStopsALongJointMoveBetweenStartAndTarget) {
  // 90 deg of joint 1 at 2 % of 180 deg/s: 25 s emulated, 1.25 s real.
  ASSERT_TRUE(session_->SetSpeed(2).ok());
  JointVector target = kStart;
  target[0] += 90.0 * kRadPerDeg;
  const Outcome<Done> accepted = session_->MoveJointsTo(target, SecondsFromNow(5));
  ASSERT_TRUE(accepted.ok()) << accepted.message;
  std::this_thread::sleep_for(milliseconds(300));
  ASSERT_TRUE(emulator_->moving());
  const auto halt_at = Clock::now();
  const Outcome<Done> halted = session_->Halt();
  EXPECT_TRUE(halted.ok()) << halted.message;
  while (emulator_->moving() && Clock::now() - halt_at < std::chrono::seconds(2)) {
    std::this_thread::sleep_for(milliseconds(2));
  }
  const double stopped_after = std::chrono::duration<double>(Clock::now() - halt_at).count();
  EXPECT_LT(stopped_after, 0.5);
  const JointVector at = emulator_->actual_joints();
  // Between start and target, clear of both.
  EXPECT_GT(at[0], kStart[0] + 1.0 * kRadPerDeg);
  EXPECT_LT(at[0], target[0] - 1.0 * kRadPerDeg);
  for (int i = 1; i < 6; ++i) EXPECT_NEAR(at[i], kStart[i], kJointToleranceDeg * kRadPerDeg);
  // And it stays there.
  std::this_thread::sleep_for(milliseconds(200));
  EXPECT_NEAR(emulator_->actual_joints()[0], at[0], 1e-9);
  const std::vector<std::string> lines = emulator_->lines_received();
  EXPECT_EQ(lines.back(), "halt");
  ExpectAllInGrammar(lines);
}

// The bridge's SIGTERM: the line cancelled first, then the halt is still written, and the arm stops.
TEST_F(LabHostile, HaltAfterCancelStillStopsTheArm) {
  ASSERT_TRUE(session_->SetSpeed(2).ok());
  JointVector target = kStart;
  target[0] -= 90.0 * kRadPerDeg;
  ASSERT_TRUE(session_->MoveJointsTo(target, SecondsFromNow(5)).ok());
  std::this_thread::sleep_for(milliseconds(300));
  ASSERT_TRUE(emulator_->moving());
  port_.Cancel();
  const auto halt_at = Clock::now();
  const Outcome<Done> halted = session_->Halt();
  EXPECT_TRUE(halted.ok()) << halted.message;
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - halt_at).count(), 0.25);
  while (emulator_->moving() && Clock::now() - halt_at < std::chrono::seconds(2)) {
    std::this_thread::sleep_for(milliseconds(2));
  }
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - halt_at).count(), 0.5);
  const JointVector at = emulator_->actual_joints();
  EXPECT_LT(at[0], kStart[0] - 1.0 * kRadPerDeg);
  EXPECT_GT(at[0], target[0] + 1.0 * kRadPerDeg);
  // After the cancel nothing but the halt: every other wait on the line ends at once.
  EXPECT_EQ(session_->Read(a465::Where::kActual).status, SessionStatus::kCancelled);
  EXPECT_EQ(emulator_->lines_received().back(), "halt");
}

// After a halt the end point is where the arm stopped, not the target: the session must still read it (a true
// reading). At the A465's real speed (time scale 1), 60 deg of joint 1 at 10 %: 3.3 s; halted after 0.4 s, right
// after a reading of the end point (as a465-bridge does at a move's deadline), and the end point read at once.
TEST(LabHostileRealTime, EndPointReadsAfterAHalt) {
  testing::TempDirectory directory({"c500c", "c500c.new"});
  const RobotModel model = rmc::testing::LoadConfigRobot("crs_a465");
  EmulatorOptions options;
  options.time_scale = 1.0;
  options.initial_joints_rad = kStart;
  options.link_path = directory.File("c500c");
  C500cEmulator emulator(std::make_shared<NominalArm>(model), options);
  SerialSettings settings;
  settings.device = emulator.device_path();
  SessionOptions session_options;
  session_options.reply_timeout = milliseconds(250);
  session_options.resync_quiet = milliseconds(20);
  for (int i = 0; i < 6; ++i) session_options.limits.joints[i] = model.joint_limits[static_cast<std::size_t>(i)];
  SerialPort port;
  ControllerSession session(port, settings, session_options);
  ASSERT_TRUE(session.Connect().ok());
  ASSERT_TRUE(session.SetSpeed(10).ok());
  JointVector target = kStart;
  target[0] += 60.0 * kRadPerDeg;
  ASSERT_TRUE(session.MoveJointsTo(target, SecondsFromNow(5)).ok());
  std::this_thread::sleep_for(milliseconds(400));
  // The bridge follows a move by reading the end point (Moving()) until its deadline, then halts: the last reading
  // before the halt is the target.
  const Outcome<bool> moving = session.Moving();
  ASSERT_TRUE(moving.ok()) << moving.message;
  EXPECT_TRUE(moving.value);
  ASSERT_TRUE(session.Halt().ok());
  const JointVector stopped = emulator.actual_joints();
  EXPECT_FALSE(emulator.moving());
  const Outcome<ControllerPosition> after = session.Read(a465::Where::kEndPoint);
  ASSERT_TRUE(after.ok()) << after.message;
  EXPECT_NEAR(after.value.joints_rad[0], stopped[0], 1e-6);
  EXPECT_EQ(emulator.lines_received().back(), "w4");
}

}  // namespace
}  // namespace rmc::lab

// The a465-bridge program end to end: the test runs the C500C emulator on a pseudo-terminal, starts the bridge as a
// separate process on it, and talks to the bridge over LCM (udpm with ttl=0: memq:// does not cross processes).
// Skipped, saying why, when this host has no multicast route for LCM.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "rmc/lab/c500c_emulator.h"
#include "rmc/lab/emulated_arm.h"
#include "rmc/lab/lcm_channels.h"
#include "rmc/lab/lcm_decode.h"
#include "rmc/lab/lcm_subscription.h"
#include "rmc/lab/move_auth.h"
#include "rmc_lcm/bridge_session_t.hpp"
#include "rmc_lcm/heartbeat_t.hpp"
#include "rmc_lcm/joint_state_t.hpp"
#include "rmc_lcm/move_command_t.hpp"
#include "rmc_lcm/move_status_t.hpp"
#include "lab_fixtures.h"
#include "robot_fixtures.h"

namespace rmc::lab {
namespace {

using std::chrono::milliseconds;
using Command = rmc_lcm::move_command_t;
using Status = rmc_lcm::move_status_t;

using testing::ExpectJointsNear;
using testing::kRadPerDeg;
using testing::kStart;
using testing::kWireJointTolerance;

const std::string kBridge = std::string(RMC_BINARY_DIR) + "/daemon/a465-bridge";

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Runs a program with its standard error in a file; kills it on destruction. The program also dies with this
// process (PR_SET_PDEATHSIG): a bridge left running after a crashed test would keep reopening its terminal link,
// and a later test's emulator may get the same /dev/pts number.
class Child {
 public:
  Child(const std::vector<std::string>& arguments, const std::string& stderr_path) {
    std::vector<char*> argv;
    for (const std::string& argument : arguments) argv.push_back(const_cast<char*>(argument.c_str()));
    argv.push_back(nullptr);
    const pid_t parent = ::getpid();
    pid_ = ::fork();
    if (pid_ == 0) {
      // Only async-signal-safe calls between fork and exec: the emulator's thread may hold locks.
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(127);
      const int err = ::open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int out = ::open("/dev/null", O_WRONLY);
      if (err >= 0) ::dup2(err, 2);
      if (out >= 0) ::dup2(out, 1);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
  }
  ~Child() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool started() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  void Terminate() { ::kill(pid_, SIGTERM); }
  // The exit code, or -1 when the program did not end within `timeout` (or ended by a signal).
  int Wait(milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(milliseconds(10));
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
};

// Everything the bridge publishes, decoded.
class Listener {
 public:
  explicit Listener(lcm::LCM& lcm)
      : lcm_(lcm),
        status_(lcm, channels::kMoveStatus, Collect(&statuses)),
        joint_state_(lcm, channels::kJointState, Collect(&joint_states)),
        heartbeat_(lcm, channels::kHeartbeat, Collect(&heartbeats)),
        session_(lcm, channels::kBridgeSession, Collect(&sessions)) {}

  // Handles messages until `done` holds or `timeout` passes; whether it held.
  bool WaitFor(const std::function<bool()>& done, milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!done()) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      lcm_.handleTimeout(20);
    }
    return true;
  }

  // The statuses of one command, in order.
  std::vector<Status> StatusesOf(int64_t id) const {
    std::vector<Status> found;
    for (const Status& status : statuses) {
      if (status.command_id == id) found.push_back(status);
    }
    return found;
  }
  bool Has(int64_t id, int8_t state) const {
    for (const Status& status : statuses) {
      if (status.command_id == id && status.state == state) return true;
    }
    return false;
  }

  std::vector<Status> statuses;
  std::vector<rmc_lcm::joint_state_t> joint_states;
  std::vector<rmc_lcm::heartbeat_t> heartbeats;
  std::vector<rmc_lcm::bridge_session_t> sessions;
  std::vector<std::string> errors;

 private:
  // A handler that decodes each message into `into` (heartbeats of the bridge only) and keeps what fails.
  template <typename Message>
  LcmSubscription::Handler Collect(std::vector<Message>* into) {
    return [this, into](const void* data, int size, const std::string& channel) {
      std::string error;
      std::optional<Message> message = DecodeMessage<Message>(channel, data, size, &error);
      if (!message) {
        errors.push_back(error);
        return;
      }
      if constexpr (std::is_same_v<Message, rmc_lcm::heartbeat_t>) {
        if (message->source != "a465-bridge") return;
      }
      into->push_back(*message);
    };
  }

  lcm::LCM& lcm_;
  LcmSubscription status_;
  LcmSubscription joint_state_;
  LcmSubscription heartbeat_;
  LcmSubscription session_;
};

int64_t NowUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

Command MakeCommand(int64_t id, int8_t kind) {
  Command command;
  command.schema_version = Command::SCHEMA_VERSION;
  command.utime = NowUtime();
  command.command_id = id;
  command.sender = "test";
  command.bridge_session = 0;
  command.sender_session = 1;
  for (auto& byte : command.auth_tag) byte = 0;
  command.kind = kind;
  command.num_joints = 0;
  for (int i = 0; i < 3; ++i) {
    command.delta_xyz_m[i] = 0.0;
    command.delta_yaw_pitch_roll_rad[i] = 0.0;
  }
  command.speed_percent = 0;
  command.timeout_s = 0;
  return command;
}

Command JointCommand(int64_t id, int8_t kind, const JointVector& q) {
  Command command = MakeCommand(id, kind);
  command.num_joints = 6;
  command.joint_rad.assign(q.begin(), q.end());
  return command;
}

class LabBridge : public ::testing::Test {
 protected:
  void SetUp() override {
    // A port of this process's own, so that tests running at the same time on this host do not hear each other.
    url_ = "udpm://239.255.76.67:" + std::to_string(20000 + ::getpid() % 20000) + "?ttl=0";
    lcm_ = std::make_unique<lcm::LCM>(url_);
    if (!lcm_->good()) GTEST_SKIP() << "LCM cannot start " << url_ << ": no multicast route (docs/messages.md)";
    if (!LoopbackWorks()) GTEST_SKIP() << "LCM messages on " << url_ << " do not come back on this host";
    listener_ = std::make_unique<Listener>(*lcm_);
    arm_ = std::make_shared<NominalArm>(rmc::testing::LoadConfigRobot("crs_a465"));
    EmulatorOptions options;
    options.time_scale = 20.0;
    options.initial_joints_rad = kStart;
    options.link_path = directory_.File("c500c");
    emulator_ = std::make_unique<C500cEmulator>(arm_, options);
    WriteNewAuthKey(directory_.File("bridge.key"));
    key_ = LoadAuthKey(directory_.File("bridge.key"));
    std::ofstream config(directory_.File("bridge.yaml"));
    // The emulator runs 20 times faster than the A465: so may its joint readings change.
    config << "schema: rmc-a465-bridge/1\n"
           << "serial:\n  device: " << options.link_path << "\n  baud_rate: 57600\n  framing: 8N1\n"
           << "controller:\n  app: test\n  reply_timeout_s: 0.3\n  move_timeout_s: 10\n"
           << "robot: " << RMC_SOURCE_DIR << "/config/robots/crs_a465.yaml\n"
           << "limits:\n  max_joint_speed_deg_s: [3600, 3600, 3600, 3420, 3460, 3420]\n"
           << "auth:\n  key_file: " << directory_.File("bridge.key") << "\n  sender: test\n"
           << "lcm_url: \"" << url_ << "\"\n"
           << "joint_state_period_s: 0.05\nheartbeat_period_s: 0.1\nreconnect_period_s: 0.1\n";
  }

  // The bridge's session, from its signed bridge_session_t (waits for one).
  int64_t BridgeSession() {
    listener_->WaitFor([&] { return !listener_->sessions.empty(); }, milliseconds(5000));
    if (listener_->sessions.empty()) return 0;
    EXPECT_TRUE(VerifyBridgeSession(listener_->sessions.back(), key_));
    return listener_->sessions.back().session_id;
  }

  // Whether a message published here comes back here (multicast loopback).
  bool LoopbackWorks() {
    bool received = false;
    const LcmSubscription loopback(*lcm_, "RMC_TEST_LOOPBACK",
                                   [&received](const void*, int, const std::string&) { received = true; });
    const uint8_t byte = 0;
    for (int attempt = 0; attempt < 10 && !received; ++attempt) {
      lcm_->publish("RMC_TEST_LOOPBACK", &byte, 1);
      lcm_->handleTimeout(50);
    }
    return received;
  }

  std::unique_ptr<Child> StartBridge() {
    auto child = std::make_unique<Child>(std::vector<std::string>{kBridge, directory_.File("bridge.yaml")},
                                         directory_.File("stderr.txt"));
    EXPECT_TRUE(child->started()) << kBridge;
    return child;
  }

  bool HealthyHeartbeat() {
    return !listener_->heartbeats.empty() &&
           listener_->heartbeats.back().health == rmc_lcm::heartbeat_t::HEALTH_OK;
  }

  // Stamped now, for the bridge's session, signed with the test's key (as rmcd does).
  void Publish(const Command& unsigned_command) {
    Command command = unsigned_command;
    command.utime = NowUtime();
    if (command.bridge_session == 0) command.bridge_session = BridgeSession();
    SignMoveCommand(command, key_);
    lcm_->publish(channels::kMoveCommand, &command);
  }
  // As it is: whatever the test made of it.
  void PublishRaw(const Command& command) { lcm_->publish(channels::kMoveCommand, &command); }

  // The motion commands the emulator received (what moved the arm, or would have).
  std::vector<std::string> MotionLines() {
    std::vector<std::string> motions;
    for (const std::string& line : emulator_->lines_received()) {
      for (const char* verb : {"joint", "moves", "move ", "ready", "wshift"}) {
        if (line.rfind(verb, 0) == 0) motions.push_back(line);
      }
    }
    return motions;
  }

  // Publishes `command` until `done` holds, again every 0.5 s: a datagram may be lost on a loaded host, and a
  // repeated command id is answered, not executed again (which the tests check too).
  bool PublishUntil(const Command& command, const std::function<bool()>& done, milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      Publish(command);
      if (listener_->WaitFor(done, milliseconds(500))) return true;
    }
    return false;
  }

  // The bridge's standard error and every status received, for failure messages.
  std::string BridgeLog() {
    std::string text = "bridge stderr:\n" + ReadFile(directory_.File("stderr.txt")) + "statuses received:";
    for (const Status& status : listener_->statuses) {
      text += " " + std::to_string(status.command_id) + ":" + std::to_string(status.state) +
              (status.reason.empty() ? "" : " (" + status.reason + ")");
    }
    return text;
  }

  testing::TempDirectory directory_{{"c500c", "c500c.new", "bridge.yaml", "stderr.txt", "bridge.key"}};
  AuthKey key_{};
  std::string url_;
  std::unique_ptr<lcm::LCM> lcm_;
  std::unique_ptr<Listener> listener_;
  std::shared_ptr<NominalArm> arm_;
  std::unique_ptr<C500cEmulator> emulator_;
};

TEST_F(LabBridge, ExecutesMovesOnceAndAnswersEveryCommand) {
  std::unique_ptr<Child> bridge = StartBridge();
  ASSERT_TRUE(listener_->WaitFor([&] { return HealthyHeartbeat(); }, milliseconds(5000))) << BridgeLog();
  ASSERT_TRUE(listener_->WaitFor([&] { return !listener_->joint_states.empty(); }, milliseconds(2000)));
  ExpectJointsNear(listener_->joint_states.back().actual_rad, kStart, kWireJointTolerance);

  // A joint move: ACCEPTED, then FINISHED where the joints came to rest.
  JointVector delta{};
  delta[0] = 3.0 * kRadPerDeg;
  ASSERT_TRUE(PublishUntil(JointCommand(1, Command::KIND_JOINT_RELATIVE, delta),
                           [&] { return listener_->Has(1, Status::STATE_FINISHED); }, milliseconds(5000)))
      << BridgeLog();
  const std::vector<Status> first = listener_->StatusesOf(1);
  ASSERT_GE(first.size(), 2u);
  EXPECT_EQ(first[0].state, Status::STATE_ACCEPTED);
  JointVector expected = kStart;
  expected[0] += delta[0];
  ExpectJointsNear(first[1].final_actual_rad, expected, kWireJointTolerance);

  // The same command id again: answered again, not executed again.
  const std::size_t answers = listener_->StatusesOf(1).size();
  ASSERT_TRUE(PublishUntil(JointCommand(1, Command::KIND_JOINT_RELATIVE, delta),
                           [&] { return listener_->StatusesOf(1).size() > answers; }, milliseconds(3000)))
      << BridgeLog();
  EXPECT_EQ(listener_->StatusesOf(1).back().state, Status::STATE_FINISHED);
  std::this_thread::sleep_for(milliseconds(100));
  const JointVector now = emulator_->actual_joints();
  EXPECT_NEAR(now[0], expected[0], kWireJointTolerance);

  // A command that cannot be executed, and one the controller refuses.
  Command short_command = MakeCommand(3, Command::KIND_JOINT_ABSOLUTE);
  short_command.num_joints = 3;
  short_command.joint_rad = {0, 0, 0};
  ASSERT_TRUE(PublishUntil(short_command, [&] { return listener_->Has(3, Status::STATE_REJECTED); },
                           milliseconds(3000)))
      << BridgeLog();
  EXPECT_EQ(listener_->StatusesOf(3)[0].reason, "num_joints must be 6 for a joint move, got 3");
  ASSERT_TRUE(PublishUntil(JointCommand(2, Command::KIND_JOINT_ABSOLUTE, kStart),
                           [&] { return listener_->Has(2, Status::STATE_FINISHED); }, milliseconds(5000)))
      << BridgeLog();
  // Beyond joint 2's limit: the bridge's own limits refuse it before the controller sees anything.
  JointVector too_far{};
  too_far[1] = 200.0 * kRadPerDeg;
  const std::size_t motions_before = MotionLines().size();
  ASSERT_TRUE(PublishUntil(JointCommand(4, Command::KIND_JOINT_RELATIVE, too_far),
                           [&] { return listener_->Has(4, Status::STATE_REJECTED); }, milliseconds(3000)))
      << BridgeLog();
  EXPECT_NE(listener_->StatusesOf(4)[0].reason.find("joint 2: "), std::string::npos)
      << listener_->StatusesOf(4)[0].reason;
  EXPECT_EQ(MotionLines().size(), motions_before);

  // A message of the wrong type on the command channel: reported in the heartbeat, and the bridge carries on.
  // (The fingerprint of a heartbeat_t is enough for that: it is all the bridge reads of such a message.)
  uint8_t stray[16] = {};
  const auto fingerprint = static_cast<uint64_t>(rmc_lcm::heartbeat_t::getHash());
  for (int i = 0; i < 8; ++i) stray[i] = static_cast<uint8_t>(fingerprint >> (56 - 8 * i));
  auto stray_reported = [&] {
    return !listener_->heartbeats.empty() &&
           listener_->heartbeats.back().detail.find("expected type rmc_lcm.move_command_t, got rmc_lcm.heartbeat_t") !=
               std::string::npos;
  };
  bool reported = false;
  for (int attempt = 0; attempt < 6 && !reported; ++attempt) {
    lcm_->publish(channels::kMoveCommand, stray, sizeof(stray));
    reported = listener_->WaitFor(stray_reported, milliseconds(500));
  }
  ASSERT_TRUE(reported) << BridgeLog();
  Command straight = MakeCommand(5, Command::KIND_STRAIGHT_RELATIVE);
  straight.delta_xyz_m[2] = 0.002;
  straight.speed_percent = 20;
  ASSERT_TRUE(PublishUntil(straight, [&] { return listener_->Has(5, Status::STATE_FINISHED); }, milliseconds(5000)))
      << BridgeLog();
  EXPECT_TRUE(listener_->errors.empty());

  bridge->Terminate();
  EXPECT_EQ(bridge->Wait(milliseconds(3000)), 0) << BridgeLog();
}

TEST_F(LabBridge, ReconnectsAfterTheLineWasLost) {
  std::unique_ptr<Child> bridge = StartBridge();
  ASSERT_TRUE(listener_->WaitFor([&] { return HealthyHeartbeat(); }, milliseconds(5000))) << BridgeLog();
  emulator_->Disconnect(milliseconds(400));
  ASSERT_TRUE(listener_->WaitFor(
      [&] {
        return !listener_->heartbeats.empty() &&
               listener_->heartbeats.back().health == rmc_lcm::heartbeat_t::HEALTH_FAULT;
      },
      milliseconds(3000)))
      << BridgeLog();
  ASSERT_TRUE(listener_->WaitFor([&] { return HealthyHeartbeat(); }, milliseconds(5000))) << BridgeLog();
  ASSERT_TRUE(PublishUntil(MakeCommand(7, Command::KIND_READY),
                           [&] { return listener_->Has(7, Status::STATE_FINISHED); }, milliseconds(5000)))
      << BridgeLog();
  ExpectJointsNear(listener_->StatusesOf(7).back().final_actual_rad, JointVector{}, kWireJointTolerance);
  bridge->Terminate();
  EXPECT_EQ(bridge->Wait(milliseconds(3000)), 0);
}

// Issue 13: nobody but the configured, signing sender of this bridge session moves the arm, and nothing outside the
// limits moves it at all. Every refusal is REJECTED with its reason, and the emulator receives no motion line.
TEST_F(LabBridge, RefusesEveryMoveNobodyMayMakeOrNobodyMayAskFor) {
  std::unique_ptr<Child> bridge = StartBridge();
  ASSERT_TRUE(listener_->WaitFor([&] { return HealthyHeartbeat(); }, milliseconds(5000))) << BridgeLog();
  const int64_t session = BridgeSession();
  ASSERT_NE(session, 0);
  JointVector small{};
  small[0] = 1.0 * kRadPerDeg;

  struct Case {
    std::string what;
    Command command;
    bool sign;
    std::string reason;  // a part of move_status_t.reason
  };
  std::vector<Case> cases;
  auto joint = [&](int64_t id, int8_t kind, const JointVector& q) {
    Command command = JointCommand(id, kind, q);
    command.bridge_session = session;
    return command;
  };
  {
    Command c = joint(101, Command::KIND_JOINT_RELATIVE, small);
    c.utime = NowUtime();
    cases.push_back({"unsigned", c, false, "not signed with this bridge's key"});
  }
  {
    Command c = joint(102, Command::KIND_JOINT_RELATIVE, small);
    c.utime = NowUtime();
    AuthKey other = key_;
    other[0] ^= 1;
    SignMoveCommand(c, other);
    cases.push_back({"signed with another key", c, false, "not signed with this bridge's key"});
  }
  {
    Command c = joint(103, Command::KIND_JOINT_RELATIVE, small);
    c.sender = "intruder";
    cases.push_back({"another sender", c, true, "sender 'intruder' is not 'test'"});
  }
  {
    Command c = joint(104, Command::KIND_JOINT_RELATIVE, small);
    c.bridge_session = session + 1;
    cases.push_back({"another bridge session", c, true, "for bridge session"});
  }
  {
    JointVector q = kStart;
    q[2] = std::nan("");
    cases.push_back({"NaN", joint(105, Command::KIND_JOINT_ABSOLUTE, q), true, "not finite"});
  }
  {
    JointVector q = kStart;
    q[0] = 1e300;
    cases.push_back({"1e300", joint(106, Command::KIND_JOINT_ABSOLUTE, q), true, "joint 1: "});
  }
  {
    JointVector q = kStart;
    q[0] = 1000.0;
    cases.push_back({"1000 rad", joint(107, Command::KIND_JOINT_ABSOLUTE, q), true, "beyond its limits"});
  }
  {
    JointVector q = kStart;
    q[1] = 91.0 * kRadPerDeg;  // joint 2's limit is 90 deg
    cases.push_back({"1 deg past joint 2's limit", joint(108, Command::KIND_JOINT_ABSOLUTE, q), true, "joint 2: "});
  }
  {
    JointVector q{};
    q[0] = 1e300;
    cases.push_back({"a relative step of 1e300", joint(109, Command::KIND_JOINT_RELATIVE, q), true, "joint 1: "});
  }
  {
    Command c = MakeCommand(110, Command::KIND_STRAIGHT_RELATIVE);
    c.bridge_session = session;
    c.delta_xyz_m[0] = 1e300;
    cases.push_back({"a straight line of 1e300 m", c, true, "straight-line step"});
  }
  for (Case& c : cases) {
    if (c.sign) {
      Publish(c.command);
    } else {
      for (int attempt = 0; attempt < 3; ++attempt) PublishRaw(c.command);
    }
  }
  // Unsigned ones get no answer at all (an answer could stand for a real command's id); the heartbeat counts them.
  ASSERT_TRUE(listener_->WaitFor(
      [&] {
        for (const rmc_lcm::heartbeat_t& heartbeat : listener_->heartbeats) {
          if (heartbeat.detail.find("unsigned move command(s) ignored") != std::string::npos) return true;
        }
        return false;
      },
      milliseconds(3000)))
      << BridgeLog();
  for (const Case& c : cases) {
    const int64_t id = c.command.command_id;
    if (!c.sign) {
      EXPECT_TRUE(listener_->StatusesOf(id).empty()) << c.what;
      continue;
    }
    ASSERT_TRUE(listener_->WaitFor([&] { return listener_->Has(id, Status::STATE_REJECTED); }, milliseconds(3000)))
        << c.what << "\n" << BridgeLog();
    const std::string reason = listener_->StatusesOf(id).front().reason;
    EXPECT_NE(reason.find(c.reason), std::string::npos) << c.what << ": " << reason;
    EXPECT_FALSE(listener_->Has(id, Status::STATE_ACCEPTED)) << c.what;
  }
  // A stale command (sent 60 s ago by its clock), and one whose id is not above the last executed.
  ASSERT_TRUE(PublishUntil(JointCommand(200, Command::KIND_JOINT_RELATIVE, small),
                           [&] { return listener_->Has(200, Status::STATE_FINISHED); }, milliseconds(5000)))
      << BridgeLog();
  const std::size_t motions = MotionLines().size();
  EXPECT_EQ(motions, 1u);
  // An unsigned copy of that id does not change what the bridge answers for it.
  Command forged = JointCommand(200, Command::KIND_JOINT_RELATIVE, small);
  forged.bridge_session = session;
  for (int attempt = 0; attempt < 3; ++attempt) PublishRaw(forged);
  listener_->WaitFor([] { return false; }, milliseconds(300));
  const std::size_t answers = listener_->StatusesOf(200).size();
  ASSERT_TRUE(PublishUntil(JointCommand(200, Command::KIND_JOINT_RELATIVE, small),
                           [&] { return listener_->StatusesOf(200).size() > answers; }, milliseconds(3000)));
  EXPECT_EQ(listener_->StatusesOf(200).back().state, Status::STATE_FINISHED);
  for (const Status& status : listener_->StatusesOf(200)) EXPECT_NE(status.state, Status::STATE_REJECTED);
  Command old_id = JointCommand(150, Command::KIND_JOINT_RELATIVE, small);
  Publish(old_id);
  ASSERT_TRUE(listener_->WaitFor([&] { return listener_->Has(150, Status::STATE_REJECTED); }, milliseconds(3000)));
  EXPECT_NE(listener_->StatusesOf(150).front().reason.find("is not above 200"), std::string::npos);
  Command stale = JointCommand(201, Command::KIND_JOINT_RELATIVE, small);
  stale.bridge_session = session;
  stale.utime = NowUtime() - 60000000;
  SignMoveCommand(stale, key_);
  PublishRaw(stale);
  ASSERT_TRUE(listener_->WaitFor([&] { return listener_->Has(201, Status::STATE_REJECTED); }, milliseconds(3000)));
  EXPECT_NE(listener_->StatusesOf(201).front().reason.find("stale"), std::string::npos);
  // A new sender session (the sender restarted) retires the old one for good.
  Command restarted = JointCommand(5, Command::KIND_JOINT_RELATIVE, small);
  restarted.sender_session = 2;
  ASSERT_TRUE(PublishUntil(restarted, [&] { return listener_->Has(5, Status::STATE_FINISHED); }, milliseconds(5000)))
      << BridgeLog();
  Command retired = JointCommand(300, Command::KIND_JOINT_RELATIVE, small);
  retired.sender_session = 1;
  Publish(retired);
  ASSERT_TRUE(listener_->WaitFor([&] { return listener_->Has(300, Status::STATE_REJECTED); }, milliseconds(3000)));
  EXPECT_NE(listener_->StatusesOf(300).front().reason.find("retired"), std::string::npos);
  // Two moves were asked for by the one allowed sender; two were made, and nothing else.
  EXPECT_EQ(MotionLines(), (std::vector<std::string>{"joint 1,1.0000", "joint 1,1.0000"}));
  bridge->Terminate();
  EXPECT_EQ(bridge->Wait(milliseconds(3000)), 0) << BridgeLog();
}

// SIGTERM during a long move: the bridge halts the arm and is gone within a second.
TEST_F(LabBridge, StopsWithinASecondAndHaltsTheMoveUnderWay) {
  std::unique_ptr<Child> bridge = StartBridge();
  ASSERT_TRUE(listener_->WaitFor([&] { return HealthyHeartbeat(); }, milliseconds(5000))) << BridgeLog();
  JointVector delta{};
  delta[0] = 90.0 * kRadPerDeg;
  Command slow = JointCommand(1, Command::KIND_JOINT_RELATIVE, delta);
  slow.speed_percent = 1;  // 90 deg at 1.8 deg/s x 20: 2.5 s
  ASSERT_TRUE(PublishUntil(slow, [&] { return listener_->Has(1, Status::STATE_ACCEPTED); }, milliseconds(5000)))
      << BridgeLog();
  ASSERT_TRUE(emulator_->moving());
  const auto sent = std::chrono::steady_clock::now();
  bridge->Terminate();
  const int code = bridge->Wait(milliseconds(1000));
  const double stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  EXPECT_EQ(code, 0) << BridgeLog();
  EXPECT_LT(stop_s, 1.0);
  std::this_thread::sleep_for(milliseconds(100));
  EXPECT_FALSE(emulator_->moving()) << "the arm still moves after the bridge stopped";
  const JointVector at = emulator_->actual_joints();
  EXPECT_GT(at[0], kStart[0]);
  EXPECT_LT(at[0], kStart[0] + delta[0] - 5.0 * kRadPerDeg) << "the move ran to its end: not halted";
  const std::vector<std::string> lines = emulator_->lines_received();
  EXPECT_NE(std::find(lines.begin(), lines.end(), "halt"), lines.end());
  listener_->WaitFor([&] { return listener_->Has(1, Status::STATE_FAILED); }, milliseconds(500));
  ASSERT_TRUE(listener_->Has(1, Status::STATE_FAILED)) << BridgeLog();
  EXPECT_NE(listener_->StatusesOf(1).back().reason.find("halted"), std::string::npos);
}

// A move still running at its deadline is halted then, even when the controller has stopped answering: no query of
// a dead line holds the halt back.
TEST_F(LabBridge, HaltsAtTheDeadlineEvenWhenTheControllerStopsAnswering) {
  std::unique_ptr<Child> bridge = StartBridge();
  ASSERT_TRUE(listener_->WaitFor([&] { return HealthyHeartbeat(); }, milliseconds(5000))) << BridgeLog();
  JointVector delta{};
  delta[0] = 90.0 * kRadPerDeg;
  Command slow = JointCommand(1, Command::KIND_JOINT_RELATIVE, delta);
  slow.speed_percent = 1;  // 2.5 s of motion
  slow.timeout_s = 1.0;
  ASSERT_TRUE(PublishUntil(slow, [&] { return listener_->Has(1, Status::STATE_ACCEPTED); }, milliseconds(5000)))
      << BridgeLog();
  const auto accepted = std::chrono::steady_clock::now();
  emulator_->DropReplies(1000000);  // executed, never answered
  ASSERT_TRUE(listener_->WaitFor([&] { return listener_->Has(1, Status::STATE_FAILED); }, milliseconds(5000)))
      << BridgeLog();
  const double failed_after_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - accepted).count();
  // The deadline (1 s), then the halt and at most one reply timeout (0.3 s) for its answer, and some slack.
  EXPECT_LT(failed_after_s, 2.0) << BridgeLog();
  EXPECT_FALSE(emulator_->moving()) << "not halted";
  const std::vector<std::string> lines = emulator_->lines_received();
  EXPECT_NE(std::find(lines.begin(), lines.end(), "halt"), lines.end());
  EXPECT_NE(listener_->StatusesOf(1).back().reason.find("did not finish within"), std::string::npos);
  emulator_->DropReplies(0);
  bridge->Terminate();
  EXPECT_EQ(bridge->Wait(milliseconds(1000)), 0) << BridgeLog();
}

// The heartbeat keeps its rate whatever the controller does, and says when the controller's answers fail.
TEST_F(LabBridge, HeartbeatsKeepTheirRateAndTellFailingQueries) {
  std::unique_ptr<Child> bridge = StartBridge();
  ASSERT_TRUE(listener_->WaitFor([&] { return HealthyHeartbeat(); }, milliseconds(5000))) << BridgeLog();
  // Every reply cut short in its middle (no prompt): every query times out.
  emulator_->CorruptReplies(100000, [](const std::string& reply) { return reply.substr(0, reply.size() / 2); });
  std::this_thread::sleep_for(milliseconds(300));
  const std::size_t before = listener_->heartbeats.size();
  const auto start = std::chrono::steady_clock::now();
  listener_->WaitFor([] { return false; }, milliseconds(3000));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::size_t received = listener_->heartbeats.size() - before;
  // 10 a second are configured; a loaded host may lose a datagram now and then.
  EXPECT_GE(static_cast<double>(received), 0.7 * seconds / 0.1) << BridgeLog();
  ASSERT_FALSE(listener_->heartbeats.empty());
  const rmc_lcm::heartbeat_t& last = listener_->heartbeats.back();
  EXPECT_NE(last.health, rmc_lcm::heartbeat_t::HEALTH_OK) << last.detail;
  EXPECT_TRUE(last.detail.find("failed") != std::string::npos ||
              last.detail.find("no good answer from the controller") != std::string::npos ||
              last.detail.find("has not answered") != std::string::npos)
      << last.detail;
  // And it said so within a second or two of the first failing query, not only at the end.
  int unhealthy = 0;
  for (std::size_t i = before; i < listener_->heartbeats.size(); ++i) {
    unhealthy += listener_->heartbeats[i].health != rmc_lcm::heartbeat_t::HEALTH_OK ? 1 : 0;
  }
  EXPECT_GE(unhealthy, static_cast<int>(received) / 2) << "heartbeats said OK while no query was answered";
  emulator_->CorruptReplies(0, nullptr);
  ASSERT_TRUE(listener_->WaitFor([&] { return HealthyHeartbeat(); }, milliseconds(10000))) << BridgeLog();
  bridge->Terminate();
  EXPECT_EQ(bridge->Wait(milliseconds(1000)), 0) << BridgeLog();
}

// A reply line that never ends: the bridge drops and counts it, its memory stays bounded, it goes on working.
TEST_F(LabBridge, AnEndlessLineKeepsMemoryBounded) {
  std::unique_ptr<Child> bridge = StartBridge();
  ASSERT_TRUE(listener_->WaitFor([&] { return HealthyHeartbeat(); }, milliseconds(5000))) << BridgeLog();
  auto resident_mb = [&] {
    std::ifstream statm("/proc/" + std::to_string(bridge->pid()) + "/statm");
    long pages = 0;
    long resident = 0;
    statm >> pages >> resident;
    return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) / 1e6;
  };
  const double before = resident_mb();
  const std::string block(4096, 'x');
  const auto end = std::chrono::steady_clock::now() + milliseconds(5000);
  while (std::chrono::steady_clock::now() < end) {
    emulator_->SendUnasked(block);
    lcm_->handleTimeout(1);
  }
  const double after = resident_mb();
  if (testing::kResidentMemoryMeaningful) {
    EXPECT_LT(after - before, 10.0) << "resident " << before << " MB before, " << after << " MB after";
  }
  EXPECT_GT(listener_->heartbeats.size(), 20u);
  ASSERT_TRUE(listener_->WaitFor([&] { return HealthyHeartbeat(); }, milliseconds(10000))) << BridgeLog();
  bridge->Terminate();
  EXPECT_EQ(bridge->Wait(milliseconds(1000)), 0) << BridgeLog();
}

// ---- The command line and the configuration: no LCM needed -------------------------------------------------------

int RunBridge(const std::vector<std::string>& arguments, const std::string& stderr_path) {
  std::vector<std::string> full{kBridge};
  full.insert(full.end(), arguments.begin(), arguments.end());
  Child child(full, stderr_path);
  return child.Wait(milliseconds(5000));
}

TEST(LabBridgeProgram, BadConfigurationExitsWithTwo) {
  testing::TempDirectory directory{{"bridge.yaml", "stderr.txt"}};
  const std::string config = directory.File("bridge.yaml");
  const std::string log = directory.File("stderr.txt");
  {
    std::ofstream out(config);
    out << "schema: rmc-a465-bridge/1\nserial:\n  device: /dev/ttyS0\n  baud: 57600\n";
  }
  EXPECT_EQ(RunBridge({config}, log), 2);
  EXPECT_NE(ReadFile(log).find(config + ":4: serial.baud: "), std::string::npos) << ReadFile(log);
  {
    std::ofstream out(config);
    out << "schema: rmc-a465-bridge/1\nserial:\n  device: /dev/ttyS0\n  framing: 9N1\n";
  }
  EXPECT_EQ(RunBridge({config}, log), 2);
  EXPECT_NE(ReadFile(log).find("framing '9N1' is not"), std::string::npos) << ReadFile(log);
  EXPECT_EQ(RunBridge({directory.File("missing.yaml")}, log), 2);
  EXPECT_EQ(RunBridge({config, "--no-such-option"}, log), 2);
  EXPECT_EQ(RunBridge({"--help"}, log), 0);
}

}  // namespace
}  // namespace rmc::lab

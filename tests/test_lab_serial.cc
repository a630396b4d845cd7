// The controller session over real serial I/O against the C500C emulator on a pseudo-terminal
// (daemon/include/rmc/lab/controller_session.h, c500c_emulator.h): exact bytes on the line, joint state, moves,
// error replies, a dropped or late reply and the recovery, line noise, a disconnect and the reconnection.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <thread>

#include "rmc/core/rigid_transform.h"
#include "rmc/lab/a465_protocol.h"
#include "rmc/lab/c500c_emulator.h"
#include "rmc/lab/controller_session.h"
#include "rmc/lab/emulated_arm.h"
#include "rmc/lab/serial_port.h"
#include "lab_fixtures.h"
#include "robot_fixtures.h"

namespace rmc::lab {
namespace {

using std::chrono::milliseconds;
using testing::ExpectJointsNear;
using testing::kRadPerDeg;
using testing::kStart;
using testing::kWireJointTolerance;
using testing::kWireLengthTolerance;

// Records every motion end the emulator reports, on top of the nominal arm.
class RecordingArm : public NominalArm {
 public:
  using NominalArm::NominalArm;
  void MotionFinished(const JointVector& at_rest) override {
    std::lock_guard<std::mutex> lock(mutex_);
    finished_.push_back(at_rest);
  }
  std::vector<JointVector> finished() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return finished_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<JointVector> finished_;
};

class LabSerial : public ::testing::Test {
 protected:
  void SetUp() override { StartEmulator(EmulatorOptions{}); }

  void StartEmulator(EmulatorOptions options) {
    session_.reset();
    emulator_.reset();
    model_ = rmc::testing::LoadConfigRobot("crs_a465");
    arm_ = std::make_shared<RecordingArm>(model_);
    options.time_scale = time_scale_;
    options.initial_joints_rad = kStart;
    options.link_path = directory_.File("c500c");
    emulator_ = std::make_unique<C500cEmulator>(arm_, options);
    settings_.device = emulator_->device_path();
    SessionOptions session_options;
    session_options.reply_timeout = milliseconds(300);
    session_options.resync_quiet = milliseconds(20);
    session_options.reconnect_timeout = milliseconds(3000);
    session_options.move_poll_interval = milliseconds(5);
    session_options.limits = testing::LimitsFor(model_, time_scale_);
    session_ = std::make_unique<ControllerSession>(port_, settings_, session_options);
  }

  void Connect() {
    const Outcome<std::string> connected = session_->Connect();
    ASSERT_TRUE(connected.ok()) << connected.message;
  }

  ControllerPosition ReadActual() {
    const Outcome<ControllerPosition> position = session_->Read(a465::Where::kActual);
    EXPECT_TRUE(position.ok()) << position.message;
    return position.value;
  }

  ControllerPosition WaitFinished() {
    const Outcome<ControllerPosition> done = session_->WaitUntilFinished(milliseconds(5000));
    EXPECT_TRUE(done.ok()) << done.message;
    return done.value;
  }

  // Writes raw bytes and returns everything up to and including the ash prompt.
  std::string RawExchange(const std::string& bytes) {
    std::string problem;
    EXPECT_EQ(port_.Write(bytes, milliseconds(500), &problem), SerialPort::Status::kOk) << problem;
    std::string received;
    const auto deadline = std::chrono::steady_clock::now() + milliseconds(1000);
    while (received.size() < 6 || received.compare(received.size() - 6, 6, "test> ") != 0) {
      if (std::chrono::steady_clock::now() > deadline) break;
      const SerialPort::ReadResult result = port_.Read(milliseconds(50));
      if (result.status == SerialPort::Status::kOk) received += result.bytes;
    }
    return received;
  }

  double time_scale_ = 20.0;
  testing::TempDirectory directory_{{"c500c", "c500c.new"}};
  RobotModel model_;
  std::shared_ptr<RecordingArm> arm_;
  std::unique_ptr<C500cEmulator> emulator_;
  SerialSettings settings_;
  SerialPort port_;
  std::unique_ptr<ControllerSession> session_;
};

// ---- Bytes on the line -----------------------------------------------------------------------------------------

TEST_F(LabSerial, ExactBytesOfRepliesAndErrors) {
  port_.Open(settings_);
  EXPECT_EQ(RawExchange("\r"), "\r\ntest> ");
  EXPECT_EQ(RawExchange("speed\r"), "speed\r\nSpeed: 50\r\ntest> ");
  EXPECT_EQ(RawExchange("speed 30\r"), "speed 30\r\ntest> ");
  EXPECT_EQ(RawExchange("speed\r"), "speed\r\nSpeed: 30\r\ntest> ");
  EXPECT_EQ(RawExchange("joint 7,1\r"), "joint 7,1\r\nProcess 31: exception raised (code = 'Invalid arguments')\r\ntest> ");
  EXPECT_EQ(RawExchange("jmove 1\r"), "jmove 1\r\nash: Unknown command 'jmove'\r\ntest> ");
  EXPECT_EQ(RawExchange("moves nowhere\r"),
            "moves nowhere\r\nProcess 31: exception raised (code = 'Location variable not found')\r\ntest> ");
  EXPECT_EQ(RawExchange("joint 2,-200\r"),
            "joint 2,-200\r\nProcess 31: exception raised (code = 'Joint 2 limit exceeded')\r\ntest> ");
  emulator_->SetArmPower(false);
  EXPECT_EQ(RawExchange("joint 1,5\r"), "joint 1,5\r\nProcess 31: exception raised (code = 'Arm power is OFF')\r\ntest> ");
  // CR LF from the host is one line end.
  EXPECT_EQ(RawExchange("speed\r\n"), "speed\r\nSpeed: 30\r\ntest> ");
}

TEST_F(LabSerial, WhereReplyBytesCarryTheJointsAndTheControllersKinematics) {
  port_.Open(settings_);
  const std::string reply = RawExchange("w2\r");
  const a465::WireJointsDeg wire = a465::JointConvention{}.ToWire(kStart);
  a465::WhereReading expected{a465::ToWire(arm_->ControllerForward(kStart)), wire};
  EXPECT_EQ(reply, "w2\r\n" + a465::FormatWhereReply(a465::Where::kActual, expected) + "test> ");
  // The joint line written out: 0.2 rad = 11.4592 deg, -0.4 rad = -22.9183 deg, ...
  EXPECT_NE(reply.find("Actual joints: #{11.4592, -22.9183, 51.5662, 17.1887, 45.8366, -28.6479}\r\n"),
            std::string::npos)
      << reply;
}

// ---- Reading and moving ----------------------------------------------------------------------------------------

TEST_F(LabSerial, ConnectReadsVersionAndJointState) {
  const Outcome<std::string> connected = session_->Connect();
  ASSERT_TRUE(connected.ok()) << connected.message;
  EXPECT_EQ(connected.value, "Robot: A465, controller: C500C (rmc emulator)");
  const ControllerPosition actual = ReadActual();
  ExpectJointsNear(actual.joints_rad, kStart, kWireJointTolerance);
  // The world location is the controller's forward kinematics of those joints, in m and rad.
  const Frame<double> X_world_tool = Kinematics(model_).Tool(kStart.data());
  EXPECT_NEAR(actual.world.x, X_world_tool.p.x(), kWireLengthTolerance);
  EXPECT_NEAR(actual.world.y, X_world_tool.p.y(), kWireLengthTolerance);
  EXPECT_NEAR(actual.world.z, X_world_tool.p.z(), kWireLengthTolerance);
  const Frame<double> X_read = FrameOf(actual.world);
  EXPECT_LT((X_read.R - X_world_tool.R).norm(), 1e-5);
  const Outcome<RigidTransformParameters> here = session_->Here();
  ASSERT_TRUE(here.ok()) << here.message;
  EXPECT_NEAR(here.value.z, X_world_tool.p.z(), kWireLengthTolerance);
  const Outcome<int> speed = session_->Speed();
  ASSERT_TRUE(speed.ok());
  EXPECT_EQ(speed.value, 50);
}

TEST_F(LabSerial, ConnectStartsTheApplicationShellFromTheSystemPrompt) {
  EmulatorOptions options;
  options.start_in_ash = false;
  StartEmulator(options);
  Connect();
  ExpectJointsNear(ReadActual().joints_rad, kStart, kWireJointTolerance);
}

TEST_F(LabSerial, JointMoveRunsInTimeAndEndsAtTheTarget) {
  time_scale_ = 5.0;
  StartEmulator(EmulatorOptions{});
  Connect();
  ASSERT_TRUE(session_->SetSpeed(10).ok());
  // 60 deg of joint 1 at 10 % of 180 deg/s: 3.3 s emulated, 0.67 s real.
  JointVector target = kStart;
  target[0] += 60.0 * kRadPerDeg;
  target[3] -= 0.25;
  const Outcome<Done> accepted = session_->MoveJointsTo(target, testing::SecondsFromNow(5));
  ASSERT_TRUE(accepted.ok()) << accepted.message;
  const Outcome<bool> moving = session_->Moving();
  ASSERT_TRUE(moving.ok());
  EXPECT_TRUE(moving.value);
  EXPECT_TRUE(emulator_->moving());
  const ControllerPosition done = WaitFinished();
  ExpectJointsNear(done.joints_rad, target, kWireJointTolerance);
  ExpectJointsNear(emulator_->actual_joints(), target, kWireJointTolerance);
  EXPECT_FALSE(emulator_->moving());
  // One "joint" command per joint that changes, each one motion.
  EXPECT_EQ(arm_->finished().size(), 2u);
}

TEST_F(LabSerial, RelativeJointMoveAndReady) {
  Connect();
  JointVector delta{};
  delta[4] = -5.0 * kRadPerDeg;
  ASSERT_TRUE(session_->MoveJointsBy(delta, testing::SecondsFromNow(5)).ok());
  JointVector expected = kStart;
  expected[4] += delta[4];
  ExpectJointsNear(WaitFinished().joints_rad, expected, kWireJointTolerance);
  ASSERT_TRUE(session_->Ready(testing::SecondsFromNow(5)).ok());
  ExpectJointsNear(WaitFinished().joints_rad, JointVector{}, kWireJointTolerance);
}

TEST_F(LabSerial, StraightLineMoveFollowsTheLine) {
  Connect();
  const ControllerPosition before = ReadActual();
  RigidTransformParameters step;
  step.x = 0.010;
  step.z = -0.004;
  ASSERT_TRUE(session_->SetSpeed(5).ok());
  const Outcome<Done> accepted = session_->MoveStraightBy(step, testing::SecondsFromNow(5));
  ASSERT_TRUE(accepted.ok()) << accepted.message;
  // Wherever the arm is during the motion, the tool is on the segment (the controller follows the line through
  // its inverse kinematics at 2 mm spacing, so between the points it may leave it by a few micrometres).
  const Kinematics kinematics(model_);
  const Eigen::Vector3d start(before.world.x, before.world.y, before.world.z);
  const Eigen::Vector3d direction = Eigen::Vector3d(step.x, step.y, step.z).normalized();
  int samples = 0;
  while (emulator_->moving() && samples < 1000) {
    const JointVector q = emulator_->actual_joints();
    const Eigen::Vector3d p = kinematics.Tool(q.data()).p - start;
    EXPECT_LT((p - direction * p.dot(direction)).norm(), 20e-6);
    ++samples;
    std::this_thread::sleep_for(milliseconds(2));
  }
  const ControllerPosition after = WaitFinished();
  EXPECT_NEAR(after.world.x, before.world.x + step.x, 2 * kWireLengthTolerance);
  EXPECT_NEAR(after.world.y, before.world.y, 2 * kWireLengthTolerance);
  EXPECT_NEAR(after.world.z, before.world.z + step.z, 2 * kWireLengthTolerance);
  EXPECT_LT((FrameOf(after.world).R - FrameOf(before.world).R).norm(), 1e-5);
}

// ---- Errors ----------------------------------------------------------------------------------------------------

TEST_F(LabSerial, ControllerErrorsAreTyped) {
  Connect();
  // Beyond joint 2's limit (+-90 deg in the robot file): refused by the session's limits before anything is sent.
  JointVector delta{};
  delta[1] = 200.0 * kRadPerDeg;
  const int commands_before = emulator_->commands_received();
  const Outcome<Done> beyond = session_->MoveJointsBy(delta, testing::SecondsFromNow(5));
  ASSERT_EQ(beyond.status, SessionStatus::kInvalidRequest) << beyond.message;
  EXPECT_NE(beyond.message.find("joint 2: "), std::string::npos) << beyond.message;
  EXPECT_EQ(emulator_->commands_received(), commands_before);  // nothing written at all
  // The controller's own refusal (a limit of its own) is typed.
  delta[1] = 1.0 * kRadPerDeg;
  emulator_->FailCommands(1, "Joint 2 limit exceeded", "joint");
  const Outcome<Done> limit = session_->MoveJointsBy(delta, testing::SecondsFromNow(5));
  ASSERT_EQ(limit.status, SessionStatus::kControllerError) << limit.message;
  ASSERT_TRUE(limit.error.has_value());
  EXPECT_EQ(limit.error->kind, a465::ErrorKind::kJointLimit);
  EXPECT_EQ(limit.error->joint, 2);
  EXPECT_EQ(limit.message, "the controller refused 'joint 2,1.0000': Joint 2 limit exceeded");
  ExpectJointsNear(ReadActual().joints_rad, kStart, kWireJointTolerance);

  emulator_->SetArmPower(false);
  RigidTransformParameters step;
  step.y = 0.001;
  const Outcome<Done> power = session_->MoveStraightBy(step, testing::SecondsFromNow(5));
  ASSERT_EQ(power.status, SessionStatus::kControllerError);
  EXPECT_EQ(power.error->kind, a465::ErrorKind::kArmPowerOff);
  emulator_->SetArmPower(true);

  ASSERT_TRUE(session_->SetOnline(false).ok());
  const Outcome<Done> offline = session_->MoveStraightBy(step, testing::SecondsFromNow(5));
  ASSERT_EQ(offline.status, SessionStatus::kControllerError);
  EXPECT_EQ(offline.error->kind, a465::ErrorKind::kNotOnline);
  ASSERT_TRUE(session_->SetOnline(true).ok());

  // A query answered with an error is not repeated: the error is the answer.
  emulator_->FailCommands(1, "Not homed or not calibrated", "w2");
  const Outcome<ControllerPosition> not_homed = session_->Read(a465::Where::kActual);
  ASSERT_EQ(not_homed.status, SessionStatus::kControllerError);
  EXPECT_EQ(not_homed.error->kind, a465::ErrorKind::kNotHomed);
  EXPECT_EQ(session_->counters().retries, 0);
  ExpectJointsNear(ReadActual().joints_rad, kStart, kWireJointTolerance);

  EXPECT_EQ(session_->SetSpeed(0).status, SessionStatus::kInvalidRequest);
  JointVector bad = kStart;
  bad[2] = std::nan("");
  EXPECT_EQ(session_->MoveJointsTo(bad, testing::SecondsFromNow(5)).status, SessionStatus::kInvalidRequest);
}

TEST_F(LabSerial, OutOfReachStraightLine) {
  Connect();
  RigidTransformParameters step;
  step.x = 2.0;  // far outside the A465's 1 m reach: longer than a straight-line step may be
  EXPECT_EQ(session_->MoveStraightBy(step, testing::SecondsFromNow(5)).status, SessionStatus::kInvalidRequest);
  // Within the step limit, out of reach from a posture at the edge of the workspace: the controller says so.
  const Outcome<Done> stretched = session_->MoveJointsTo(JointVector{0.2, 0.0, 0.0, 0.3, 0.8, -0.5},
                                                          testing::SecondsFromNow(5));
  ASSERT_TRUE(stretched.ok()) << stretched.message;
  WaitFinished();
  step.x = 0.0;
  step.z = 0.04;
  const Outcome<Done> far = session_->MoveStraightBy(step, testing::SecondsFromNow(5));
  ASSERT_EQ(far.status, SessionStatus::kControllerError) << far.message;
  EXPECT_EQ(far.error->kind, a465::ErrorKind::kOutOfReach);
  ExpectJointsNear(ReadActual().joints_rad, JointVector{0.2, 0.0, 0.0, 0.3, 0.8, -0.5}, kWireJointTolerance);
}

// ---- Faults on the line ----------------------------------------------------------------------------------------

TEST_F(LabSerial, DroppedQueryReplyTimesOutThenRecovers) {
  Connect();
  emulator_->DropReplies(1, "w2");
  const ControllerPosition actual = ReadActual();  // the repeat gets through
  ExpectJointsNear(actual.joints_rad, kStart, kWireJointTolerance);
  EXPECT_EQ(session_->counters().timeouts, 1);
  EXPECT_GE(session_->counters().retries, 1);
}

TEST_F(LabSerial, TimeoutIsReportedWhenEveryAttemptIsDropped) {
  Connect();
  emulator_->DropReplies(3, "w2");
  const Outcome<ControllerPosition> lost = session_->Read(a465::Where::kActual);
  EXPECT_EQ(lost.status, SessionStatus::kTimeout);
  EXPECT_EQ(lost.message, "no reply to 'w2' within 300 ms");
  // And the line is in step again for the next command.
  ExpectJointsNear(ReadActual().joints_rad, kStart, kWireJointTolerance);
}

TEST_F(LabSerial, LostMoveAnswerIsNotExecutedTwice) {
  Connect();
  // The joint command runs but its answer is lost: the end point shows it ran, so it is not sent again.
  emulator_->DropReplies(1, "joint");
  JointVector delta{};
  delta[0] = 3.0 * kRadPerDeg;
  const Outcome<Done> accepted = session_->MoveJointsBy(delta, testing::SecondsFromNow(5));
  ASSERT_TRUE(accepted.ok()) << accepted.message;
  JointVector expected = kStart;
  expected[0] += delta[0];
  ExpectJointsNear(WaitFinished().joints_rad, expected, kWireJointTolerance);
  EXPECT_EQ(arm_->finished().size(), 1u);

  // The command itself is lost: the end point shows it did not run, so it is sent again, once.
  emulator_->LoseCommands(1, "joint");
  const Outcome<Done> resent = session_->MoveJointsBy(delta, testing::SecondsFromNow(5));
  ASSERT_TRUE(resent.ok()) << resent.message;
  expected[0] += delta[0];
  ExpectJointsNear(WaitFinished().joints_rad, expected, kWireJointTolerance);
  EXPECT_EQ(arm_->finished().size(), 2u);

  // The same for a straight line.
  const ControllerPosition before = ReadActual();
  emulator_->DropReplies(1, "moves");
  RigidTransformParameters step;
  step.y = 0.002;
  ASSERT_TRUE(session_->MoveStraightBy(step, testing::SecondsFromNow(5)).ok());
  EXPECT_NEAR(WaitFinished().world.y, before.world.y + step.y, 2 * kWireLengthTolerance);
  EXPECT_EQ(arm_->finished().size(), 3u);
}

TEST_F(LabSerial, LateReplyIsNotTakenForTheNextAnswer) {
  Connect();
  // "speed" answers 400 ms late, after the session gave up at 300 ms; the next command must not read it.
  emulator_->DelayReplies(1, milliseconds(400), "speed");
  const Outcome<int> speed = session_->Speed();
  ASSERT_TRUE(speed.ok()) << speed.message;
  EXPECT_EQ(speed.value, 50);
  EXPECT_EQ(session_->counters().timeouts, 1);
  ExpectJointsNear(ReadActual().joints_rad, kStart, kWireJointTolerance);
}

TEST_F(LabSerial, SurvivesNoiseBytes) {
  Connect();
  emulator_->InjectNoise(40);
  ExpectJointsNear(ReadActual().joints_rad, kStart, kWireJointTolerance);
  EXPECT_EQ(session_->counters().noise_bytes, 40);
  // Printable noise cannot be told from text: the reply then fits no grammar (not even its echo), and is read
  // again.
  for (int round = 0; round < 5; ++round) {
    emulator_->InjectNoise(12, true);
    const Outcome<ControllerPosition> read = session_->Read(a465::Where::kActual);
    ASSERT_TRUE(read.ok()) << read.message;
    ExpectJointsNear(read.value.joints_rad, kStart, kWireJointTolerance);
  }
}

TEST_F(LabSerial, ReconnectsAfterADisconnect) {
  Connect();
  JointVector delta{};
  delta[5] = 2.0 * kRadPerDeg;
  ASSERT_TRUE(session_->MoveJointsBy(delta, testing::SecondsFromNow(5)).ok());
  JointVector expected = kStart;
  expected[5] += delta[5];
  WaitFinished();
  emulator_->Disconnect(milliseconds(300));
  const Outcome<ControllerPosition> gone = session_->Read(a465::Where::kActual);
  EXPECT_EQ(gone.status, SessionStatus::kDisconnected) << gone.message;
  const Outcome<std::string> back = session_->Reconnect();
  ASSERT_TRUE(back.ok()) << back.message;
  EXPECT_TRUE(emulator_->connected());
  // The controller kept its state across the cable's absence.
  ExpectJointsNear(ReadActual().joints_rad, expected, kWireJointTolerance);
  EXPECT_EQ(session_->counters().reconnects, 1);
}

TEST_F(LabSerial, MoveTimeoutThenFinish) {
  time_scale_ = 2.0;
  StartEmulator(EmulatorOptions{});
  Connect();
  ASSERT_TRUE(session_->SetSpeed(10).ok());
  JointVector delta{};
  delta[0] = 20.0 * kRadPerDeg;  // 1.1 s emulated, 0.56 s real
  ASSERT_TRUE(session_->MoveJointsBy(delta, testing::SecondsFromNow(5)).ok());
  const Outcome<ControllerPosition> early = session_->WaitUntilFinished(milliseconds(20));
  EXPECT_EQ(early.status, SessionStatus::kTimeout);
  EXPECT_EQ(early.message, "the motion did not finish within 20 ms");
  JointVector expected = kStart;
  expected[0] += delta[0];
  ExpectJointsNear(WaitFinished().joints_rad, expected, kWireJointTolerance);
}

// ---- The port itself -------------------------------------------------------------------------------------------

TEST(LabSerialPort, SettingsAreChecked) {
  SerialSettings settings;
  settings.device = "/dev/ttyS0";
  EXPECT_EQ(settings.Check(), "");
  EXPECT_EQ(settings.Describe(), "57600 8N1");
  settings.baud_rate = 12345;
  EXPECT_EQ(settings.Check().substr(0, 35), "baud_rate: 12345 is not one of 1200");
  settings.baud_rate = 19200;
  std::string problem;
  EXPECT_TRUE(ParseFraming("7E2", &settings, &problem));
  EXPECT_EQ(settings.Describe(), "19200 7E2");
  EXPECT_FALSE(ParseFraming("8X1", &settings, &problem));
  EXPECT_EQ(problem, "framing '8X1' is not data bits (5-8), parity (N, E, O) and stop bits (1, 2), as in 8N1");
  settings.parity = 'X';
  EXPECT_EQ(settings.Check(), "parity: 'X' is not N (none), E (even) or O (odd)");
  settings.device.clear();
  EXPECT_EQ(settings.Check(), "device: empty (a path such as /dev/ttyS0)");
}

// The message of opening `device`, or "" if it opened.
std::string OpenError(SerialPort& port, const std::string& device) {
  SerialSettings settings;
  settings.device = device;
  try {
    port.Open(settings);
  } catch (const SerialError& error) {
    return error.what();
  }
  return "";
}

TEST(LabSerialPort, OpeningWhatIsNotASerialLineFailsClearly) {
  SerialPort port;
  EXPECT_EQ(OpenError(port, "/nonexistent/ttyX"),
            "cannot open serial port '/nonexistent/ttyX': No such file or directory");
  EXPECT_EQ(OpenError(port, "/dev/null"), "cannot use serial port '/dev/null': it is not a terminal (serial) device");
  EXPECT_FALSE(port.is_open());
  EXPECT_EQ(port.Read(milliseconds(0)).status, SerialPort::Status::kDisconnected);
}

}  // namespace
}  // namespace rmc::lab

// rmc-labsim as a process, with a465-bridge doing real serial I/O on the simulator's pseudo-terminal, over udpm
// (ttl=0; memq:// does not cross processes): the operator, told on the control channel, places ruler 0 and teaches
// it; a straight-line step through the bridge moves the simulated arm; the frame then shows the graduation that pose
// should show, at the offset core's RulerOffset gives from the truth file. Skipped, saying why, without a multicast
// route.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "rmc/core/campaign_file.h"
#include "rmc/core/campaign_plan.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/rigid_transform.h"
#include "rmc/core/ruler_model.h"
#include "rmc/lab/lcm_channels.h"
#include "rmc/lab/lcm_decode.h"
#include "rmc/lab/lcm_subscription.h"
#include "rmc/labsim/labsim.h"
#include "rmc/labsim/simulated_camera.h"
#include "rmc/vision/camera_file.h"
#include "rmc/vision/ruler_measurement.h"
#include "rmc/vision/vision_files.h"
#include "rmc_lcm/camera_frame_t.hpp"
#include "rmc_lcm/campaign_command_t.hpp"
#include "rmc_lcm/capture_request_t.hpp"
#include "rmc_lcm/displacement_reading_t.hpp"
#include "rmc_lcm/heartbeat_t.hpp"
#include "rmc_lcm/joint_state_t.hpp"
#include "rmc/lab/move_auth.h"
#include "rmc_lcm/bridge_session_t.hpp"
#include "rmc_lcm/move_command_t.hpp"
#include "rmc_lcm/move_status_t.hpp"
#include "lab_fixtures.h"

extern char** environ;

namespace rmc::lab {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;
using Move = rmc_lcm::move_command_t;
using MoveStatus = rmc_lcm::move_status_t;

const std::string kSource = RMC_SOURCE_DIR;
const std::string kLabsim = std::string(RMC_BINARY_DIR) + "/daemon/labsim/rmc-labsim";
const std::string kBridge = std::string(RMC_BINARY_DIR) + "/daemon/a465-bridge";

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// A program started with posix_spawn, its standard error in a file; SIGKILLed if still running at destruction.
class Process {
 public:
  Process(std::vector<std::string> arguments, const std::string& stderr_path) : arguments_(std::move(arguments)) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> argv;
    for (std::string& argument : arguments_) argv.push_back(argument.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Process() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool running() const { return pid_ > 0 && !reaped_; }
  // SIGTERM, then the exit code within `timeout` (-1: still running or killed by a signal).
  int Stop(milliseconds timeout) {
    ::kill(pid_, SIGTERM);
    return Wait(timeout);
  }
  // The exit code within `timeout` (-1: still running or killed by a signal).
  int Wait(milliseconds timeout) {
    for (const Clock::time_point end = Clock::now() + timeout; Clock::now() < end;) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        reaped_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(milliseconds(10));
    }
    return -1;
  }

 private:
  std::vector<std::string> arguments_;
  pid_t pid_ = -1;
  bool reaped_ = false;
};

class LabsimProcess : public ::testing::Test {
 protected:
  void SetUp() override {
    // A port of this process's own (tests run at once on one host must not hear each other).
    url_ = "udpm://239.255.76.67:" + std::to_string(40000 + ::getpid() % 20000) + "?ttl=0";
    // The frames (584 kB, some 400 datagrams) need a receive buffer larger than the kernel's default to arrive
    // whole on a loaded host (docs/labsim.md, "Measured").
    lcm_ = std::make_unique<lcm::LCM>(url_ + "&recv_buf_size=4194304");
    if (!lcm_->good()) GTEST_SKIP() << "LCM cannot start " << url_ << ": no multicast route (docs/messages.md)";
    bool echoed = false;
    const LcmSubscription echo(*lcm_, "RMC_TEST_LABSIM_ECHO", [&echoed](const void*, int, const std::string&) {
      echoed = true;
    });
    const uint8_t byte = 0;
    for (int attempt = 0; attempt < 10 && !echoed; ++attempt) {
      lcm_->publish("RMC_TEST_LABSIM_ECHO", &byte, 1);
      lcm_->handleTimeout(50);
    }
    if (!echoed) GTEST_SKIP() << "LCM messages on " << url_ << " do not come back on this host";
    Collect<rmc_lcm::camera_frame_t>(channels::kCameraFrame, &frames_);
    Collect<rmc_lcm::displacement_reading_t>(channels::kDisplacement, &readings_);
    Collect<rmc_lcm::campaign_command_t>(channels::kCampaignCommand, &confirmations_);
    Collect<rmc_lcm::heartbeat_t>(channels::kHeartbeat, &heartbeats_);
    Collect<rmc_lcm::joint_state_t>(channels::kJointState, &joint_states_);
    Collect<MoveStatus>(channels::kMoveStatus, &statuses_);
    Collect<rmc_lcm::bridge_session_t>(channels::kBridgeSession, &sessions_);

    // The lab's files, the operator in manual mode, emulated time 20 times faster.
    std::ofstream labsim(directory_.File("labsim.yaml"));
    labsim << "schema: rmc-labsim/1\n"
           << "plan: " << kSource << "/config/campaigns/a465_lab.yaml\n"
           << "camera: " << kSource << "/config/cameras/pulnix_1x.yaml\n"
           << "ruler: " << kSource << "/config/rulers/lab_600mm_1mm.yaml\n"
           << "sensor: " << kSource << "/config/sensors/lab_laser_triangulation.yaml\n"
           << "seed: 11\n"
           << "controller: {link: " << directory_.File("tty") << ", time_scale: 20, speed_percent: 50}\n"
           << "lcm_url: \"" << url_ << "\"\n"
           << "heartbeat_period_s: 0.2\n"
           << "truth_file: " << directory_.File("truth.csv") << "\n"
           << "operator: {mode: manual}\n";
    WriteNewAuthKey(directory_.File("bridge.key"));
    key_ = LoadAuthKey(directory_.File("bridge.key"));
    std::ofstream bridge(directory_.File("bridge.yaml"));
    bridge << "schema: rmc-a465-bridge/1\n"
           << "serial: {device: " << directory_.File("tty") << "}\n"
           << "controller: {reply_timeout_s: 0.5, move_timeout_s: 20}\n"
           << "robot: " << kSource << "/config/robots/crs_a465.yaml\n"
           << "limits: {max_joint_speed_deg_s: [3600, 3600, 3600, 3420, 3460, 3420]}\n"
           << "auth: {key_file: " << directory_.File("bridge.key") << ", sender: test}\n"
           << "lcm_url: \"" << url_ << "\"\n"
           << "joint_state_period_s: 0.05\nheartbeat_period_s: 0.2\nreconnect_period_s: 0.2\n";
  }

  template <typename Message>
  void Collect(const char* channel, std::vector<Message>* into) {
    subscriptions_.push_back(std::make_unique<LcmSubscription>(
        *lcm_, channel, [this, into](const void* data, int size, const std::string& name) {
          std::string error;
          if (std::optional<Message> message = DecodeMessage<Message>(name, data, size, &error)) {
            into->push_back(*message);
          } else {
            errors_.push_back(error);
          }
        }));
  }

  bool WaitFor(const std::function<bool()>& done, milliseconds timeout) {
    for (const Clock::time_point end = Clock::now() + timeout; !done();) {
      if (Clock::now() > end) return false;
      lcm_->handleTimeout(20);
    }
    return true;
  }

  bool HeartbeatFrom(const std::string& source) const {
    for (const rmc_lcm::heartbeat_t& heartbeat : heartbeats_) {
      if (heartbeat.source == source && heartbeat.health == rmc_lcm::heartbeat_t::HEALTH_OK) return true;
    }
    return false;
  }

  std::string Logs() {
    return "rmc-labsim stderr:\n" + Slurp(directory_.File("labsim.txt")) + "a465-bridge stderr:\n" +
           Slurp(directory_.File("bridge.txt"));
  }

  void Control(const std::string& text) {
    rmc_lcm::campaign_command_t command{};
    command.schema_version = rmc_lcm::campaign_command_t::SCHEMA_VERSION;
    command.command_id = ++control_id_;
    command.sender = "test";
    command.command = rmc_lcm::campaign_command_t::COMMAND_START;
    command.argument = text;
    lcm_->publish(kLabsimControlChannel, &command);
  }

  testing::TempDirectory directory_{{"labsim.yaml", "bridge.yaml", "tty", "tty.new", "truth.csv", "labsim.txt",
                                     "bridge.txt", "bridge.key"}};
  AuthKey key_{};
  std::string url_;
  std::unique_ptr<lcm::LCM> lcm_;
  std::vector<std::unique_ptr<LcmSubscription>> subscriptions_;
  std::vector<rmc_lcm::camera_frame_t> frames_;
  std::vector<rmc_lcm::displacement_reading_t> readings_;
  std::vector<rmc_lcm::campaign_command_t> confirmations_;
  std::vector<rmc_lcm::heartbeat_t> heartbeats_;
  std::vector<rmc_lcm::joint_state_t> joint_states_;
  std::vector<MoveStatus> statuses_;
  std::vector<rmc_lcm::bridge_session_t> sessions_;
  std::vector<std::string> errors_;
  int64_t control_id_ = 0;
};

TEST_F(LabsimProcess, AStepThroughTheBridgeShowsTheGraduationOfThatPose) {
  Process labsim({kLabsim, "--config", directory_.File("labsim.yaml"), "--verbose"}, directory_.File("labsim.txt"));
  ASSERT_TRUE(labsim.running());
  ASSERT_TRUE(WaitFor([&] { return HeartbeatFrom("rmc-labsim"); }, milliseconds(10000))) << Logs();
  struct stat link {};
  ASSERT_EQ(::lstat(directory_.File("tty").c_str(), &link), 0) << Logs();
  Process bridge({kBridge, directory_.File("bridge.yaml")}, directory_.File("bridge.txt"));
  ASSERT_TRUE(WaitFor([&] { return HeartbeatFrom("a465-bridge") && !joint_states_.empty(); }, milliseconds(10000)))
      << Logs();

  // The operator places ruler 0, jogs to the taught pose, and confirms once the bridge's joint state shows it.
  Control("place 0");
  ASSERT_TRUE(WaitFor([&] { return !confirmations_.empty(); }, milliseconds(20000))) << Logs();
  EXPECT_EQ(confirmations_[0].index, 0);
  EXPECT_EQ(confirmations_[0].command, rmc_lcm::campaign_command_t::COMMAND_CONFIRM_PLACEMENT);

  // The truth the simulator wrote, and the robot it makes.
  const CampaignPlan plan = LoadCampaignPlan(kSource + "/config/campaigns/a465_lab.yaml");
  const CampaignTruth truth = LoadTruthFile(directory_.File("truth.csv"));
  ASSERT_EQ(truth.ruler_poses.size(), plan.placements.size());
  const Kinematics actual(ApplyDeviations(plan.nominal, truth.deviations));

  // One straight-line step of 10 mm along the nominal ruler, as rmcd commands it.
  const Vec3<double> step = FrameOf(plan.placements[0].nominal_pose).R * Vec3<double>(0.010, 0.0, 0.0);
  Move move{};
  move.schema_version = Move::SCHEMA_VERSION;
  move.command_id = 1;
  move.sender = "test";
  ASSERT_TRUE(WaitFor([&] { return !sessions_.empty(); }, milliseconds(5000))) << Logs();
  move.bridge_session = sessions_.back().session_id;
  move.sender_session = 1;
  move.kind = Move::KIND_STRAIGHT_RELATIVE;
  move.num_joints = 0;
  for (int i = 0; i < 3; ++i) {
    move.delta_xyz_m[i] = step[i];
    move.delta_yaw_pitch_roll_rad[i] = 0.0;
  }
  auto finished = [&] {
    for (const MoveStatus& status : statuses_) {
      if (status.command_id == 1 && status.state != MoveStatus::STATE_ACCEPTED) return true;
    }
    return false;
  };
  for (int attempt = 0; attempt < 20 && !finished(); ++attempt) {
    move.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                     std::chrono::system_clock::now().time_since_epoch())
                     .count();
    SignMoveCommand(move, key_);
    lcm_->publish(channels::kMoveCommand, &move);  // a repeated id is answered, never executed twice
    WaitFor(finished, milliseconds(1000));
  }
  ASSERT_TRUE(finished()) << Logs();
  const MoveStatus& done = statuses_.back();
  ASSERT_EQ(done.state, MoveStatus::STATE_FINISHED) << done.reason << "\n" << Logs();
  JointVector q{};
  for (int j = 0; j < 6; ++j) q[j] = done.final_actual_rad[j];

  rmc_lcm::capture_request_t request{};
  request.schema_version = rmc_lcm::capture_request_t::SCHEMA_VERSION;
  request.request_id = 1;
  request.want_frame = true;
  request.want_displacement = true;
  auto answered = [&] { return !frames_.empty() && !readings_.empty(); };
  for (int attempt = 0; attempt < 10 && !answered(); ++attempt) {
    lcm_->publish(channels::kCaptureRequest, &request);
    WaitFor(answered, milliseconds(2000));
  }
  ASSERT_TRUE(answered()) << Logs();
  EXPECT_EQ(frames_[0].request_id, 1);
  ASSERT_EQ(readings_[0].status, rmc_lcm::displacement_reading_t::STATUS_OK) << readings_[0].reason;

  std::string error;
  const std::optional<cv::Mat> image = DecodeFrameImage(frames_[0], &error);
  ASSERT_TRUE(image) << error;
  const vision::RulerSpec ruler = vision::LoadRulerFile(kSource + "/config/rulers/lab_600mm_1mm.yaml");
  const vision::CameraModel camera = vision::LoadCameraFile(kSource + "/config/cameras/pulnix_1x.yaml");
  Vec3<double> expected;
  ASSERT_TRUE(RulerOffset(actual.Tool(q.data()), FrameOf(truth.ruler_poses[0]), 10 * ruler.pitch_m, &expected));
  vision::RulerMeasurer measurer(ruler, camera);
  vision::MeasurementPrior prior;
  prior.axis_x_m = 0.010;
  prior.distance_m = readings_[0].distance_m;
  const vision::RulerMeasurement m = measurer.Measure(*image, prior);
  ASSERT_TRUE(m.ok()) << m.reason;
  EXPECT_EQ(m.graduation, 10);
  // The joints come over the wire to 0.00005 deg (0.9 urad, about 0.5 um at the camera) and the sensor's 10 um
  // noise scales the image's offsets by 2e-4 of themselves: 2 um.
  EXPECT_NEAR(m.along_m, expected.x(), 2e-6);
  EXPECT_NEAR(m.edge_m, expected.y(), 2e-6);
  EXPECT_NEAR(readings_[0].distance_m, expected.z(), 50e-6);

  // A clean exit on SIGTERM is the point, not its speed: rmc-labsim finishes the frame it renders first, which under
  // the sanitizers on a loaded machine took more than 3 s once.
  EXPECT_EQ(bridge.Stop(milliseconds(15000)), 0) << Logs();
  EXPECT_EQ(labsim.Stop(milliseconds(15000)), 0) << Logs();
  EXPECT_NE(Slurp(directory_.File("labsim.txt")).find("operator, placement 0: confirmed"), std::string::npos);
}

}  // namespace
}  // namespace rmc::lab

namespace rmc::lab {
namespace {

// Bad input needs no network: exit code 2 and the file, line and key on stderr.
TEST(LabsimProgram, BadConfigurationExitsWithTwoAndNamesTheLine) {
  const testing::TempDirectory directory({"bad.yaml", "stderr.txt"});
  std::ofstream(directory.File("bad.yaml")) << "schema: rmc-labsim/1\n"
                                            << "plan: " << kSource << "/config/campaigns/a465_lab.yaml\n"
                                            << "camera: " << kSource << "/config/cameras/pulnix_1x.yaml\n"
                                            << "ruler: " << kSource << "/config/rulers/lab_600mm_1mm.yaml\n"
                                            << "sensor: " << kSource << "/config/sensors/lab_laser_triangulation.yaml\n"
                                            << "lcm_url: \"pigeon://loft\"\n";
  Process labsim({kLabsim, "--config", directory.File("bad.yaml")}, directory.File("stderr.txt"));
  EXPECT_EQ(labsim.Wait(milliseconds(10000)), 2);
  const std::string said = Slurp(directory.File("stderr.txt"));
  EXPECT_NE(said.find("bad.yaml:6: lcm_url: 'pigeon://loft' names no LCM provider"), std::string::npos) << said;

  Process unknown({kLabsim, "--config", directory.File("bad.yaml"), "--colour"}, directory.File("stderr.txt"));
  EXPECT_EQ(unknown.Wait(milliseconds(10000)), 2);
}

}  // namespace
}  // namespace rmc::lab

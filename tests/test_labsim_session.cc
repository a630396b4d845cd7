// The lab simulator in one process over memq:// (no network): what a capture request yields (a frame that the
// vision measurement reads as core's RulerOffset at the real arm's pose over the true ruler, a displacement
// reading of the true distance), sequence numbers, each camera fault, the operator's placement and confirmation,
// the heartbeat and the control channel.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "rmc/core/campaign_simulation.h"
#include "rmc/core/rigid_transform.h"
#include "rmc/core/ruler_model.h"
#include "rmc/lab/lcm_channels.h"
#include "rmc/lab/lcm_decode.h"
#include "rmc/lab/lcm_subscription.h"
#include "rmc/labsim/labsim.h"
#include "rmc/labsim/labsim_config.h"
#include "rmc/vision/ruler_measurement.h"
#include "rmc_lcm/campaign_command_t.hpp"
#include "rmc_lcm/campaign_status_t.hpp"
#include "rmc_lcm/heartbeat_t.hpp"
#include "rmc_lcm/joint_state_t.hpp"
#include "vision_fixtures.h"

namespace rmc::lab {
namespace {

using Clock = std::chrono::steady_clock;
using Reading = rmc_lcm::displacement_reading_t;

// The lab's configuration with the three-placement lab plan (config/campaigns/a465_lab.yaml: a perpendicular camera
// at the taught poses) instead of the lab file's twelve placements, a camera cut to 640 x 512 (fast renders, four
// graduations and the edge in view at the taught pose), no terminal link or output files, emulated time 50 times
// faster.
LabsimConfig TestConfig() {
  const std::string folder = std::string(RMC_SOURCE_DIR) + "/config/labsim";
  std::ifstream file(folder + "/a465_lab.yaml");
  std::stringstream text;
  text << file.rdbuf();
  std::string yaml = text.str();
  const std::string twelve = "plan: ../campaigns/a465_lab_16.yaml";
  EXPECT_NE(yaml.find(twelve), std::string::npos);
  if (yaml.find(twelve) != std::string::npos) yaml.replace(yaml.find(twelve), twelve.size(), "plan: ../campaigns/a465_lab.yaml");
  LabsimConfig config = ParseLabsimConfig(yaml, folder + "/a465_lab.yaml", folder);
  config.camera = rmc::testing::LabLikeCamera(640, 512);
  config.camera.read_noise_grey = 1.0;
  config.emulator.link_path = "";
  config.emulator.time_scale = 50.0;
  config.truth_path = "";
  config.nominal_robot_path = "";
  config.lcm_url = "memq://";
  config.op.wait_for_joint_state = false;
  return config;
}

// Everything the simulator publishes, as the test hears it on the same memq:// instance.
class Listener {
 public:
  explicit Listener(lcm::LCM& lcm) {
    Subscribe<rmc_lcm::camera_frame_t>(lcm, channels::kCameraFrame, &frames);
    Subscribe<Reading>(lcm, channels::kDisplacement, &readings);
    Subscribe<rmc_lcm::campaign_command_t>(lcm, channels::kCampaignCommand, &confirmations);
    Subscribe<rmc_lcm::heartbeat_t>(lcm, channels::kHeartbeat, &heartbeats);
  }
  std::vector<rmc_lcm::camera_frame_t> frames;
  std::vector<Reading> readings;
  std::vector<rmc_lcm::campaign_command_t> confirmations;
  std::vector<rmc_lcm::heartbeat_t> heartbeats;

 private:
  template <typename Message>
  void Subscribe(lcm::LCM& lcm, const char* channel, std::vector<Message>* into) {
    subscriptions_.push_back(std::make_unique<LcmSubscription>(
        lcm, channel, [into](const void* data, int size, const std::string& name) {
          std::string error;
          std::optional<Message> message = DecodeMessage<Message>(name, data, size, &error);
          ASSERT_TRUE(message) << error;
          into->push_back(*message);
        }));
  }
  std::vector<std::unique_ptr<LcmSubscription>> subscriptions_;
};

class LabsimSession : public ::testing::Test {
 protected:
  explicit LabsimSession(LabsimConfig config = TestConfig())
      : config_(std::move(config)), lcm_("memq://"), listener_(lcm_), labsim_(lcm_, config_, {}) {}

  // Turns the simulator until `done` or `timeout`; whether `done` became true.
  template <typename Done>
  bool TurnUntil(Done done, std::chrono::milliseconds timeout = std::chrono::milliseconds(10000)) {
    const Clock::time_point end = Clock::now() + timeout;
    while (!done()) {
      if (Clock::now() > end) return false;
      labsim_.Turn(5);
    }
    return true;
  }

  void Request(int64_t id, bool frame = true, bool displacement = true) {
    rmc_lcm::capture_request_t request;
    request.schema_version = rmc_lcm::capture_request_t::SCHEMA_VERSION;
    request.utime = 0;
    request.request_id = id;
    request.want_frame = frame;
    request.want_displacement = displacement;
    request.exposure_s = 0.0;
    lcm_.publish(channels::kCaptureRequest, &request);
  }

  // Places ruler `placement` and teaches it through the control channel, as a person in manual mode would.
  void PlaceAndTeach(int placement) {
    ASSERT_EQ(labsim_.Control("place " + std::to_string(placement)), "");
    const std::size_t before = listener_.confirmations.size();
    ASSERT_TRUE(TurnUntil([&] { return listener_.confirmations.size() > before; }));
    EXPECT_EQ(listener_.confirmations.back().index, placement);
  }

  // Core's truth at the arm's pose now: the offset from graduation k of the real camera over the true ruler.
  Vec3<double> TrueOffset(int placement, int k) {
    const JointVector q = labsim_.emulator().actual_joints();
    Vec3<double> offset;
    EXPECT_TRUE(RulerOffset(labsim_.lab().ActualCamera(q), FrameOf(labsim_.lab().TrueRulerPose(placement)),
                            k * config_.ruler.pitch_m, &offset));
    return offset;
  }

  // The vision measurement of `image` (prior: the commanded position axis_x_m and the true distance) finds graduation
  // `graduation` at core's offset `truth`. The vision pipeline's accuracy on clean frames is a few thousandths of a
  // pixel (10 nm); 0.5 um leaves room for the noise and blur of these frames and still catches any error of pose,
  // sign or frame convention.
  void ExpectMeasuredAs(const cv::Mat& image, double axis_x_m, int graduation, const Vec3<double>& truth) {
    vision::RulerMeasurer measurer(config_.ruler, config_.camera);
    vision::MeasurementPrior prior;
    prior.axis_x_m = axis_x_m;
    prior.distance_m = truth.z();
    const vision::RulerMeasurement m = measurer.Measure(image, prior);
    ASSERT_TRUE(m.ok()) << m.reason;
    EXPECT_EQ(m.graduation, graduation);
    EXPECT_NEAR(m.along_m, truth.x(), 0.5e-6);
    EXPECT_NEAR(m.edge_m, truth.y(), 0.5e-6);
  }

  LabsimConfig config_;
  lcm::LCM lcm_;
  Listener listener_;
  Labsim labsim_;
};

TEST_F(LabsimSession, FrameAtTheTaughtPoseMeasuresAsCoreTruth) {
  PlaceAndTeach(0);
  Request(7);
  ASSERT_TRUE(TurnUntil([&] { return !listener_.frames.empty() && !listener_.readings.empty(); }));
  const rmc_lcm::camera_frame_t& frame = listener_.frames[0];
  EXPECT_EQ(frame.sequence, 1);
  EXPECT_EQ(frame.request_id, 7);
  EXPECT_EQ(frame.camera, "flange");
  EXPECT_EQ(frame.encoding, rmc_lcm::camera_frame_t::ENCODING_PNG);
  std::string error;
  const std::optional<cv::Mat> image = DecodeFrameImage(frame, &error);
  ASSERT_TRUE(image) << error;
  ASSERT_EQ(image->cols, 640);

  const Reading& reading = listener_.readings[0];
  EXPECT_EQ(reading.sequence, 1);
  EXPECT_EQ(reading.request_id, 7);
  ASSERT_EQ(reading.status, Reading::STATUS_OK) << reading.reason;

  // Taught on graduation 0 with the real robot: the axis pierces the ruler there, up to the repeatability.
  const Vec3<double> truth = TrueOffset(0, 0);
  EXPECT_LT(std::hypot(truth.x(), truth.y()), 100e-6);
  EXPECT_NEAR(reading.distance_m, truth.z(), 5.0 * config_.sensor.noise_sigma_m + config_.sensor.resolution_m);
  EXPECT_DOUBLE_EQ(reading.sigma_m, config_.sensor.noise_sigma_m);

  ExpectMeasuredAs(*image, 0.0, 0, truth);
}

TEST_F(LabsimSession, AfterAStepTheFrameShowsTheGraduationOfThatPose) {
  PlaceAndTeach(1);
  const JointVector q0 = labsim_.emulator().actual_joints();
  // The controller's first step along the ruler (10 mm), as rmcd commands it: graduation 10 of the 1 mm ruler.
  const std::vector<JointVector> path =
      CommandedRulerPath(config_.plan.nominal, config_.plan.placements[1], q0, "test");
  ASSERT_EQ(labsim_.emulator().Jog(path[1]), "");
  ASSERT_TRUE(TurnUntil([&] { return !labsim_.emulator().moving(); }));
  Request(1, true, false);
  ASSERT_TRUE(TurnUntil([&] { return !listener_.frames.empty(); }));
  EXPECT_TRUE(listener_.readings.empty());  // not asked for

  std::string error;
  const std::optional<cv::Mat> image = DecodeFrameImage(listener_.frames[0], &error);
  ASSERT_TRUE(image) << error;
  const Vec3<double> truth = TrueOffset(1, 10);
  ExpectMeasuredAs(*image, 0.010, 10, truth);  // 0.010: the commanded position along the nominal ruler
  // The real robot is not the nominal one: the step is not exactly 10 mm along the true ruler, by far more than the
  // measurement's accuracy (which is what the calibration feeds on).
  EXPECT_GT(std::hypot(truth.x(), truth.y()), 2e-6);
}

TEST_F(LabsimSession, SequenceNumbersCountUpAndDroppedFramesNeverArrive) {
  PlaceAndTeach(0);
  ASSERT_EQ(labsim_.Control("fault drop_frames 1 1 1"), "");  // the second frame asked for is dropped
  for (int64_t id = 1; id <= 4; ++id) Request(id, true, true);
  ASSERT_TRUE(TurnUntil([&] { return listener_.readings.size() == 4; }));
  labsim_.Turn(20);
  ASSERT_EQ(listener_.frames.size(), 3u);
  // Request 2's frame never comes; it was lost after the camera numbered it, so the receiver sees the gap.
  EXPECT_EQ(listener_.frames[0].request_id, 1);
  EXPECT_EQ(listener_.frames[1].request_id, 3);
  EXPECT_EQ(listener_.frames[2].request_id, 4);
  EXPECT_EQ(listener_.frames[0].sequence, 1);
  EXPECT_EQ(listener_.frames[1].sequence, 3);
  EXPECT_EQ(listener_.frames[2].sequence, 4);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(listener_.readings[i].sequence, static_cast<int64_t>(i + 1));
    EXPECT_EQ(listener_.readings[i].request_id, static_cast<int64_t>(i + 1));
  }
}

TEST_F(LabsimSession, CorruptFramesFailToDecodeWithAClearError) {
  PlaceAndTeach(0);
  ASSERT_EQ(labsim_.Control("fault corrupt_frames 1"), "");
  Request(1, true, false);
  Request(2, true, false);
  ASSERT_TRUE(TurnUntil([&] { return listener_.frames.size() == 2; }));
  std::string error;
  EXPECT_FALSE(DecodeFrameImage(listener_.frames[0], &error));
  EXPECT_NE(error.find("camera frame 1: "), std::string::npos) << error;
  EXPECT_NE(error.find("do not decode as a PNG image"), std::string::npos) << error;
  EXPECT_TRUE(DecodeFrameImage(listener_.frames[1], &error)) << error;
}

TEST_F(LabsimSession, DroppedReadingsNeverArrive) {
  PlaceAndTeach(0);
  ASSERT_EQ(labsim_.Control("fault drop_readings 1"), "");
  Request(1);
  Request(2);
  ASSERT_TRUE(TurnUntil([&] { return listener_.frames.size() == 2 && !listener_.readings.empty(); }));
  labsim_.Turn(20);
  ASSERT_EQ(listener_.readings.size(), 1u);
  EXPECT_EQ(listener_.readings[0].request_id, 2);
  EXPECT_EQ(listener_.readings[0].sequence, 1);
}

TEST_F(LabsimSession, AStalledCameraAnswersNothingUntilItRecovers) {
  PlaceAndTeach(0);
  ASSERT_EQ(labsim_.Control("fault stall_camera 0.4"), "");
  const Clock::time_point stalled = Clock::now();
  Request(1);
  TurnUntil([] { return false; }, std::chrono::milliseconds(150));
  EXPECT_TRUE(listener_.frames.empty());
  EXPECT_TRUE(listener_.readings.empty());
  std::this_thread::sleep_until(stalled + std::chrono::milliseconds(450));
  Request(2);
  ASSERT_TRUE(TurnUntil([&] { return !listener_.frames.empty() && !listener_.readings.empty(); }));
  EXPECT_EQ(listener_.frames[0].request_id, 2);
  EXPECT_EQ(listener_.frames[0].sequence, 1);
}

TEST_F(LabsimSession, WithoutARulerTheFrameIsDarkAndTheSensorOutOfRange) {
  Request(1);
  ASSERT_TRUE(TurnUntil([&] { return !listener_.frames.empty() && !listener_.readings.empty(); }));
  std::string error;
  const std::optional<cv::Mat> image = DecodeFrameImage(listener_.frames[0], &error);
  ASSERT_TRUE(image) << error;
  double low = 0.0, high = 0.0;
  cv::minMaxLoc(*image, &low, &high);
  EXPECT_EQ(high, config_.camera.black_level_grey);
  EXPECT_EQ(listener_.readings[0].status, Reading::STATUS_OUT_OF_RANGE);
}

TEST_F(LabsimSession, HeartbeatsComeFromRmcLabsimAndCountUp) {
  ASSERT_TRUE(TurnUntil([&] { return listener_.heartbeats.size() >= 2; }, std::chrono::milliseconds(3000)));
  EXPECT_EQ(listener_.heartbeats[0].source, "rmc-labsim");
  EXPECT_EQ(listener_.heartbeats[0].sequence, 0);
  EXPECT_EQ(listener_.heartbeats[1].sequence, 1);
  EXPECT_EQ(listener_.heartbeats[0].health, rmc_lcm::heartbeat_t::HEALTH_OK);
}

TEST_F(LabsimSession, BadControlCommandsAreRefusedWithTheirReason) {
  EXPECT_NE(labsim_.Control("place 7").find("does not exist"), std::string::npos);
  EXPECT_NE(labsim_.Control("place x").find("place: give one placement index"), std::string::npos);
  EXPECT_NE(labsim_.Control("fault drop_frames 1 2").find("probability: must be 0 to 1"), std::string::npos);
  EXPECT_NE(labsim_.Control("fault sing 1").find("unknown command"), std::string::npos);
  EXPECT_NE(labsim_.Control("fault delay_replies 1 x").find("give COUNT DELAY_S"), std::string::npos);
  EXPECT_EQ(labsim_.Control("fault delay_replies 1 0.5 moves"), "");
}

// What the controller answers on its terminal to one command line, as a host reading for `wait` would see it.
std::string Exchange(const std::string& device, const std::string& line, std::chrono::milliseconds wait) {
  const int fd = ::open(device.c_str(), O_RDWR | O_NOCTTY);
  if (fd < 0) return "cannot open " + device;
  const std::string bytes = line + "\r";
  std::string received;
  if (::write(fd, bytes.data(), bytes.size()) == static_cast<ssize_t>(bytes.size())) {
    for (const Clock::time_point end = Clock::now() + wait; Clock::now() < end;) {
      pollfd in{fd, POLLIN, 0};
      if (::poll(&in, 1, 20) <= 0) continue;
      char buffer[256];
      const ssize_t got = ::read(fd, buffer, sizeof(buffer));
      if (got <= 0) break;
      received.append(buffer, static_cast<std::size_t>(got));
    }
  }
  ::close(fd);
  return received;
}

TEST_F(LabsimSession, ControllerFaultsReachTheEmulatedController) {
  ASSERT_EQ(labsim_.Control("fault fail_commands 1 w2 Joint 3 limit exceeded"), "");
  const std::string failed = Exchange(labsim_.device_path(), "w2", std::chrono::milliseconds(300));
  EXPECT_NE(failed.find("exception raised (code = 'Joint 3 limit exceeded')"), std::string::npos) << failed;
  const std::string next = Exchange(labsim_.device_path(), "w2", std::chrono::milliseconds(300));
  EXPECT_EQ(next.find("exception"), std::string::npos) << next;  // one command only

  // A lost acknowledgement: the echo comes, the reply and prompt never do; a delayed one comes late.
  ASSERT_EQ(labsim_.Control("fault drop_replies 1 w2"), "");
  const std::string dropped = Exchange(labsim_.device_path(), "w2", std::chrono::milliseconds(300));
  EXPECT_EQ(dropped, "w2\r\n");
  ASSERT_EQ(labsim_.Control("fault delay_replies 1 0.5 w2"), "");
  const std::string early = Exchange(labsim_.device_path(), "w2", std::chrono::milliseconds(250));
  EXPECT_EQ(early, "w2\r\n");
  ASSERT_EQ(labsim_.Control("fault noise 12"), "");
  const std::string noisy = Exchange(labsim_.device_path(), "w0", std::chrono::milliseconds(300));
  EXPECT_GE(noisy.size(), next.size() + 12) << noisy;

  ASSERT_EQ(labsim_.Control("fault arm_power off"), "");
  EXPECT_NE(labsim_.emulator().Jog(labsim_.lab().TaughtJoints(0)).find("Arm power is OFF"), std::string::npos);
  ASSERT_EQ(labsim_.Control("fault arm_power on"), "");

  ASSERT_EQ(labsim_.Control("fault disconnect 0.3"), "");
  EXPECT_FALSE(labsim_.emulator().connected());
  EXPECT_TRUE(TurnUntil([&] { return labsim_.emulator().connected(); }, std::chrono::milliseconds(3000)));
}

TEST(LabsimScheduledFaults, ControllerFaultsOfTheConfigurationArmAtTheirTime) {
  LabsimConfig config = TestConfig();
  ControllerFault power_off;
  power_off.kind = ControllerFault::Kind::kArmPower;
  power_off.power_on = false;
  power_off.at_s = 1.0;  // well after the start, also on a loaded host
  config.controller_faults = {power_off};
  lcm::LCM lcm("memq://");
  Labsim labsim(lcm, config, {});
  const JointVector taught = labsim.lab().TaughtJoints(0);
  labsim.Turn(1);
  // Before its time the arm has power (the jog starts), after it not.
  EXPECT_EQ(labsim.emulator().Jog(taught), "");
  const Clock::time_point end = Clock::now() + std::chrono::milliseconds(1100);
  while (Clock::now() < end) labsim.Turn(5);
  EXPECT_NE(labsim.emulator().Jog(config.emulator.initial_joints_rad).find("Arm power is OFF"), std::string::npos);
}

// The operator in auto mode: rmcd's status asks for a placement; the confirmation waits for the bridge's joint
// state to show the arm at rest at the taught pose.
class LabsimAutoOperator : public LabsimSession {
 protected:
  static LabsimConfig AutoConfig() {
    LabsimConfig config = TestConfig();
    config.op.mode = OperatorMode::kAuto;
    config.op.wait_for_joint_state = true;
    return config;
  }
  LabsimAutoOperator() : LabsimSession(AutoConfig()) {}

  void PublishStatus(int8_t state, int placement) {
    rmc_lcm::campaign_status_t status{};
    status.schema_version = rmc_lcm::campaign_status_t::SCHEMA_VERSION;
    status.state = state;
    status.campaign = "test";
    status.kind = "calibration";
    status.placement_index = placement;
    status.num_placements = 3;
    status.step_index = -1;
    status.num_errors = 0;
    lcm_.publish(channels::kCampaignStatus, &status);
  }
  // What the bridge would publish now.
  void PublishJointState() {
    rmc_lcm::joint_state_t state{};
    state.schema_version = rmc_lcm::joint_state_t::SCHEMA_VERSION;
    state.num_joints = 6;
    const JointVector q = labsim_.emulator().actual_joints();
    state.actual_rad.assign(q.begin(), q.end());
    state.commanded_rad = state.actual_rad;
    state.moving = labsim_.emulator().moving();
    lcm_.publish(channels::kJointState, &state);
  }
};

TEST_F(LabsimAutoOperator, ConfirmsPlacementAfterJoggingToTheTaughtPose) {
  PublishStatus(rmc_lcm::campaign_status_t::STATE_STEPPING, 0);  // not a request
  PublishStatus(rmc_lcm::campaign_status_t::STATE_WAITING_FOR_PLACEMENT, 2);
  // The arm gets there, but without a joint state saying so there is no confirmation.
  ASSERT_TRUE(TurnUntil([&] { return labsim_.op().busy() && !labsim_.emulator().moving(); }));
  TurnUntil([] { return false; }, std::chrono::milliseconds(200));
  EXPECT_TRUE(listener_.confirmations.empty());
  ASSERT_EQ(labsim_.lab().placed(), std::optional<int>(2));

  PublishJointState();
  ASSERT_TRUE(TurnUntil([&] { return !listener_.confirmations.empty(); }));
  const rmc_lcm::campaign_command_t& confirmation = listener_.confirmations[0];
  EXPECT_EQ(confirmation.command, rmc_lcm::campaign_command_t::COMMAND_CONFIRM_PLACEMENT);
  EXPECT_EQ(confirmation.index, 2);
  EXPECT_EQ(confirmation.sender, "rmc-labsim");
  EXPECT_EQ(confirmation.command_id, 1);

  // At the pose core's teaching gives on the real robot (the plan's teach posture, the true ruler), to the wire's
  // resolution plus the repeatability the arm settles with.
  const JointVector expected =
      TaughtJoints(config_.actual, config_.plan.placements[2], FrameOf(labsim_.lab().TrueRulerPose(2)),
                   config_.plan.simulation.teach_posture, "test");
  const JointVector q = labsim_.emulator().actual_joints();
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(q[j], expected[j], 2e-6 + 6.0 * config_.joint_repeatability_rad) << j;

  // rmcd's next status, sent before it read the confirmation, does not make the operator teach again.
  PublishStatus(rmc_lcm::campaign_status_t::STATE_WAITING_FOR_PLACEMENT, 2);
  TurnUntil([] { return false; }, std::chrono::milliseconds(100));
  EXPECT_FALSE(labsim_.op().busy());
  EXPECT_EQ(listener_.confirmations.size(), 1u);
}

}  // namespace
}  // namespace rmc::lab

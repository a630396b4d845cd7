// rmcd's campaign machine with scripted events, no LCM: the joint angles it commands are CommandedRulerPath's, the
// operator's commands (pause, resume, abort, e-stop), each safety refusal, retries then a pause, and the log: a log
// cut after any event resumes to the same observations as an uninterrupted run, none lost, none twice.
#include "rmc/rmcd/campaign_machine.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "rmc/core/campaign_plan.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "rmc/core/campaign_simulation.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/rigid_transform.h"
#include "rmc/core/ruler_model.h"
#include "rmc/lab/lcm_channels.h"
#include "rmc/lab/lcm_decode.h"
#include "rmc/rmcd/campaign_log.h"
#include "rmc/rmcd/frame_measurement.h"
#include "rmc_lcm/capture_request_t.hpp"
#include "rmc_lcm/move_command_t.hpp"

namespace rmc::lab {
namespace {

using ::testing::HasSubstr;
using S = rmc_lcm::campaign_status_t;
using Command = rmc_lcm::campaign_command_t;

constexpr int64_t kStart = 1'800'000'000'000'000;  // us since the epoch

// The lab configuration, cut to two short placements (5 steps and 2 pivot turns each) for speed.
RmcdConfig ShortConfig() {
  RmcdConfig config = LoadRmcdConfig(std::string(RMC_SOURCE_DIR) + "/config/daemon/rmcd.yaml");
  // The three-placement lab plan (config/campaigns/a465_lab.yaml: perpendicular camera at the taught poses, the
  // same robot and camera tool) rather than the lab file's twelve placements: short lines of it keep this quick.
  config.plan_path = std::string(RMC_SOURCE_DIR) + "/config/campaigns/a465_lab.yaml";
  config.placements = LoadCampaignPlan(config.plan_path).placements;
  config.placements.resize(2);
  for (RulerPlacement& p : config.placements) {
    p.steps = 5;
    p.pivot_step = 2;
    p.pivot_turns_rad = {{0.3, 0.0, 0.0}, {0.0, 0.1, 0.0}};
  }
  config.repeatability.cycles = 2;
  return config;
}

const JointVector kTeachPosture = {0.0, 0.3, 1.2, 0.0, 1.0, 0.0};

// The taught joints of placement p: the nominal robot centred on the nominal ruler.
JointVector Taught(const RmcdConfig& config, int p) {
  const RulerPlacement& placement = config.placements[static_cast<size_t>(p)];
  return TaughtJoints(config.nominal, placement, FrameOf(placement.nominal_pose), kTeachPosture, "test");
}

template <typename Message>
std::vector<uint8_t> Encode(const Message& message) {
  std::vector<uint8_t> bytes(static_cast<size_t>(message.getEncodedSize()));
  message.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

template <typename Message>
Message Decoded(const OutMessage& out) {
  std::string error;
  std::optional<Message> m = DecodeMessage<Message>(out.channel, out.bytes.data(), static_cast<int>(out.bytes.size()),
                                                    &error);
  EXPECT_TRUE(m.has_value()) << error;
  return m.value_or(Message{});
}

// The world around the machine, as scripted as the test wants: a bridge that finishes every move where it was
// commanded, a camera and sensor that answer every request, an operator that confirms every placement, and a
// "measurement" of a frame that is the nominal robot's RulerOffset at the commanded joints (so that it depends on
// the step alone, not on ids or time). Everything the daemon would log is kept in `log`.
class World {
 public:
  explicit World(const RmcdConfig& config) : config_(config), fk_(config.nominal) {
    machine = std::make_unique<CampaignMachine>(config);
  }

  std::unique_ptr<CampaignMachine> machine;
  int64_t now = kStart;
  std::vector<LogEvent> log;
  std::vector<OutMessage> sent;  // every message the machine emitted
  std::deque<std::pair<std::string, std::vector<uint8_t>>> inbox;
  // Switches of the scripted world.
  bool bridge_alive = true;
  bool answer_moves = true;
  int8_t move_state = rmc_lcm::move_status_t::STATE_FINISHED;  // how the bridge answers moves
  bool answer_captures = true;
  int8_t reading_status = rmc_lcm::displacement_reading_t::STATUS_OK;
  bool auto_confirm = true;
  JointVector taught_offset{};  // added to the taught joints the operator reports

  void Feed(const std::string& channel, const std::vector<uint8_t>& bytes) {
    now += 1000;
    log.push_back({now, channel, bytes});
    FeedInbound(*machine, channel, bytes.data(), static_cast<int>(bytes.size()), now);
    Collect();
  }
  void Tick(int64_t us) {
    now += us;
    machine->OnTime(now);
    Collect();
  }
  void Send(const Command& c) { Feed(channels::kCampaignCommand, Encode(c)); }
  void Command(int8_t kind, int index = 0, const std::string& argument = "") {
    rmc_lcm::campaign_command_t c;
    c.schema_version = Command::SCHEMA_VERSION;
    c.utime = now;
    c.command_id = ++command_id_;
    c.sender = "test";
    c.command = kind;
    c.index = index;
    c.argument = argument;
    Send(c);
  }
  void Heartbeat(int8_t health = rmc_lcm::heartbeat_t::HEALTH_OK) {
    rmc_lcm::heartbeat_t h;
    h.schema_version = rmc_lcm::heartbeat_t::SCHEMA_VERSION;
    h.utime = now;
    h.source = "a465-bridge";
    h.sequence = 0;
    h.process_start_utime = kStart;
    h.health = health;
    Feed(channels::kHeartbeat, Encode(h));
  }
  void JointState(const JointVector& q) {
    rmc_lcm::joint_state_t j;
    j.schema_version = rmc_lcm::joint_state_t::SCHEMA_VERSION;
    j.utime = now;
    j.num_joints = 6;
    j.actual_rad.assign(q.begin(), q.end());
    j.commanded_rad = j.actual_rad;
    for (int i = 0; i < 3; ++i) j.world_xyz_m[i] = j.world_yaw_pitch_roll_rad[i] = 0.0;
    j.moving = false;
    j.active_command_id = 0;
    Feed(channels::kJointState, Encode(j));
  }
  void Confirm(int p) {
    JointVector q = Taught(config_, p);
    for (size_t j = 0; j < 6; ++j) q[j] += taught_offset[j];
    JointState(q);
    Command(Command::COMMAND_CONFIRM_PLACEMENT, p);
  }

  // Runs the world until nothing is left to do or `steps` events have been handled.
  void Run(int steps = 100000) {
    for (int i = 0; i < steps; ++i) {
      if (inbox.empty()) {
        if (auto_confirm && machine->state() == S::STATE_WAITING_FOR_PLACEMENT &&
            machine->Status(now).placement_index != confirmed_) {
          confirmed_ = machine->Status(now).placement_index;
          Confirm(confirmed_);
          continue;
        }
        return;
      }
      auto [channel, bytes] = std::move(inbox.front());
      inbox.pop_front();
      if (bridge_alive && channel == channels::kMoveStatus) Heartbeat();
      Feed(channel, bytes);
    }
  }

  // What the machine recorded, in order.
  std::vector<RulerObservation> Observations() const { return machine->MeasuredCampaign().ruler; }
  std::vector<rmc_lcm::move_command_t> Moves() const {
    std::vector<rmc_lcm::move_command_t> out;
    for (const OutMessage& m : sent)
      if (m.channel == channels::kMoveCommand) out.push_back(Decoded<rmc_lcm::move_command_t>(m));
    return out;
  }
  S LastStatus() const {
    for (auto it = sent.rbegin(); it != sent.rend(); ++it)
      if (it->channel == channels::kCampaignStatus) return Decoded<S>(*it);
    return S{};
  }
  void ForgetConfirmations() { confirmed_ = -1; }

  // The scripted measurement of the frame of `request`.
  rmc_lcm::ruler_measurement_t Measure(const MeasureRequest& request) const {
    const RulerPlacement& placement = config_.placements[static_cast<size_t>(request.placement)];
    // The target of this request: the frame's camera field carries its joints (set by the scripted camera).
    JointVector q{};
    std::sscanf(request.frame.camera.c_str(), "%lf %lf %lf %lf %lf %lf", &q[0], &q[1], &q[2], &q[3], &q[4], &q[5]);
    Vec3<double> c;
    EXPECT_TRUE(RulerOffset(fk_.Tool(q.data()), FrameOf(placement.nominal_pose), 0.0, &c));
    rmc_lcm::ruler_measurement_t m;
    m.schema_version = rmc_lcm::ruler_measurement_t::SCHEMA_VERSION;
    m.utime = now;
    m.frame_sequence = request.frame.sequence;
    m.request_id = request.request_id;
    m.placement_index = request.placement;
    m.step_index = request.step;
    m.status = measurement_status;
    m.graduation_index = static_cast<int>(std::lround(c.x() / config_.ruler.pitch_m));
    m.along_offset_m = c.x() - m.graduation_index * config_.ruler.pitch_m;
    m.across_offset_m = c.y();
    m.distance_m = request.distance_m;
    m.rotation_rad = m.along_offset_px = m.across_offset_px = 0.0;
    m.quality = 1.0;
    m.processing_time_s = 0.0;
    return m;
  }
  int8_t measurement_status = rmc_lcm::ruler_measurement_t::STATUS_OK;

 private:
  // Takes the machine's actions: logs its messages, answers them as the world does.
  void Collect() {
    for (;;) {
      for (OutMessage& m : machine->TakeMessages()) {
        log.push_back({now, m.channel, m.bytes});
        Answer(m);
        sent.push_back(std::move(m));
      }
      std::optional<MeasureRequest> request = machine->TakeMeasureRequest();
      if (!request) break;
      const rmc_lcm::ruler_measurement_t measured = Measure(*request);
      log.push_back({now, channels::kRulerMeasurement, Encode(measured)});
      machine->OnRulerMeasurement(measured, now);
    }
    machine->TakeSolveRequest();
  }
  void Answer(const OutMessage& m) {
    if (m.channel == channels::kMoveCommand && answer_moves) {
      const auto command = Decoded<rmc_lcm::move_command_t>(m);
      last_target_ = command.joint_rad;
      rmc_lcm::move_status_t s;
      s.schema_version = rmc_lcm::move_status_t::SCHEMA_VERSION;
      s.utime = now;
      s.command_id = command.command_id;
      s.state = move_state;
      if (move_state != rmc_lcm::move_status_t::STATE_FINISHED) s.controller_error = "Joint 2 limit exceeded";
      s.num_joints = 6;
      s.final_actual_rad = command.joint_rad;
      s.duration_s = 0.5;
      inbox.emplace_back(channels::kMoveStatus, Encode(s));
    } else if (m.channel == channels::kCaptureRequest && answer_captures) {
      const auto request = Decoded<rmc_lcm::capture_request_t>(m);
      rmc_lcm::camera_frame_t f;
      f.schema_version = rmc_lcm::camera_frame_t::SCHEMA_VERSION;
      f.utime = now;
      f.sequence = ++frame_sequence_;
      f.request_id = request.request_id;
      char joints[200];
      std::snprintf(joints, sizeof(joints), "%.17g %.17g %.17g %.17g %.17g %.17g", last_target_[0], last_target_[1],
                    last_target_[2], last_target_[3], last_target_[4], last_target_[5]);
      f.camera = joints;
      f.exposure_start_utime = now;
      f.exposure_s = 0.005;
      f.gain_db = 0.0;
      f.width = f.height = 2;
      f.stride = 2;
      f.encoding = rmc_lcm::camera_frame_t::ENCODING_MONO8;
      f.data = {1, 2, 3, 4};
      f.data_size = 4;
      inbox.emplace_back(channels::kCameraFrame, Encode(f));
      rmc_lcm::displacement_reading_t d;
      d.schema_version = rmc_lcm::displacement_reading_t::SCHEMA_VERSION;
      d.utime = now;
      d.sequence = frame_sequence_;
      d.request_id = request.request_id;
      d.sensor = "test";
      d.sample_utime = now;
      d.distance_m = 0.05;
      d.sigma_m = 1e-5;
      d.status = reading_status;
      d.reason = reading_status == rmc_lcm::displacement_reading_t::STATUS_OK ? "" : "spot lost";
      inbox.emplace_back(channels::kDisplacement, Encode(d));
    }
  }

  RmcdConfig config_;
  Kinematics fk_;
  int64_t command_id_ = 0;
  int64_t frame_sequence_ = 0;
  int confirmed_ = -1;
  std::vector<double> last_target_ = std::vector<double>(6, 0.0);
};

// A world with a fresh bridge heartbeat and a started campaign.
void Begin(World& w, const std::string& name = "c1", bool repeatability = false) {
  w.Heartbeat();
  w.Command(repeatability ? Command::COMMAND_START_REPEATABILITY : Command::COMMAND_START, 0, name);
}

// The operator resumes (with the bridge alive) and the world runs the campaign to its end: all 16 images.
void ResumeToTheEnd(World& w) {
  w.Heartbeat();
  w.Command(Command::COMMAND_RESUME);
  w.Run();
  EXPECT_EQ(w.machine->state(), S::STATE_SOLVING) << w.LastStatus().reason;
  EXPECT_EQ(w.Observations().size(), 16u);
}

TEST(RmcdMachine, CommandsExactlyTheCommandedRulerPath) {
  const RmcdConfig config = ShortConfig();
  World w(config);
  Begin(w);
  EXPECT_EQ(w.machine->state(), S::STATE_WAITING_FOR_PLACEMENT);
  w.Run();
  EXPECT_EQ(w.machine->state(), S::STATE_SOLVING);
  std::vector<JointVector> expected;
  for (int p = 0; p < 2; ++p) {
    const auto path = CommandedRulerPath(config.nominal, config.placements[static_cast<size_t>(p)], Taught(config, p),
                                         "test");
    expected.insert(expected.end(), path.begin(), path.end());
  }
  const auto moves = w.Moves();
  ASSERT_EQ(moves.size(), expected.size());
  int64_t previous_id = 0;
  for (size_t k = 0; k < moves.size(); ++k) {
    EXPECT_EQ(moves[k].kind, rmc_lcm::move_command_t::KIND_JOINT_ABSOLUTE);
    EXPECT_GT(moves[k].command_id, previous_id);
    previous_id = moves[k].command_id;
    for (size_t j = 0; j < 6; ++j) EXPECT_EQ(moves[k].joint_rad[j], expected[k][j]) << "move " << k;
  }
  // The observations: one per image, the commanded joints, the offset in core's convention.
  const std::vector<RulerObservation> obs = w.Observations();
  ASSERT_EQ(obs.size(), expected.size());
  const Kinematics fk(config.nominal);
  for (size_t k = 0; k < obs.size(); ++k) {
    EXPECT_EQ(obs[k].q, expected[k]);
    const RulerPlacement& placement = config.placements[static_cast<size_t>(obs[k].placement)];
    Vec3<double> truth;
    ASSERT_TRUE(RulerOffset(fk.Tool(obs[k].q.data()), FrameOf(placement.nominal_pose),
                            obs[k].graduation * placement.pitch_m, &truth));
    EXPECT_NEAR(obs[k].offset_m[0], truth.x(), 1e-12);
    EXPECT_NEAR(obs[k].offset_m[1], truth.y(), 1e-12);
    EXPECT_LT(std::abs(obs[k].offset_m[0]), 0.5 * placement.pitch_m);
  }
  EXPECT_EQ(obs[0].step, 0);
  EXPECT_EQ(obs[3].graduation, 3);  // step 3 of 10 mm on a 10 mm pitch
  EXPECT_EQ(w.LastStatus().measurements_done, static_cast<int>(expected.size()));
  EXPECT_EQ(w.LastStatus().measurements_total, static_cast<int>(expected.size()));
}

// The measurement's promise that the camera only translated since the placement's earlier images (vision's
// MeasurementPrior::same_orientation, set by FrameMeasurement): against the nominal tool's orientation along
// CommandedRulerPath itself, for the line steps (a rise line too) and the pivot turns.
TEST(RmcdMachine, SameOrientationIsPromisedForLineStepsAndNotForPivotTurns) {
  RmcdConfig config = ShortConfig();
  config.placements[1].step_m = {0.01, 0.0, 0.002};  // a rise along the line: still a translation
  const Kinematics fk(config.nominal);
  for (int p = 0; p < 2; ++p) {
    const RulerPlacement& placement = config.placements[static_cast<size_t>(p)];
    const auto path = CommandedRulerPath(config.nominal, placement, Taught(config, p), "test");
    ASSERT_EQ(path.size(), 1u + placement.steps + placement.pivot_turns_rad.size());
    for (size_t k = 0; k < path.size(); ++k) {
      // Translated only: every earlier image of the placement had this orientation.
      bool same = k > 0;
      const auto R = fk.Tool(path[k].data()).R;
      for (size_t j = 0; j < k; ++j) {
        const auto earlier = fk.Tool(path[j].data()).R;
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) same = same && std::abs(R(r, c) - earlier(r, c)) < 1e-9;
        }
      }
      EXPECT_EQ(OnlyTranslatedSinceEarlierImages(placement, static_cast<int>(k)), same)
          << "placement " << p << ", image " << k;
    }
    EXPECT_FALSE(OnlyTranslatedSinceEarlierImages(placement, placement.steps + 1)) << "the first pivot turn";
    EXPECT_TRUE(OnlyTranslatedSinceEarlierImages(placement, placement.steps)) << "the line's last step";
  }
}

TEST(RmcdMachine, RefusesStartsAndConfirmsOutOfTurn) {
  World w(ShortConfig());
  w.auto_confirm = false;
  w.Command(Command::COMMAND_START, 0, "");
  EXPECT_THAT(w.LastStatus().last_command_result, HasSubstr("name"));
  Begin(w);
  w.Command(Command::COMMAND_START, 0, "c2");
  EXPECT_THAT(w.LastStatus().last_command_result, HasSubstr("under way"));
  w.Command(Command::COMMAND_CONFIRM_PLACEMENT, 1);
  EXPECT_THAT(w.LastStatus().last_command_result, HasSubstr("waiting for placement 0, not 1"));
  w.Command(Command::COMMAND_CONFIRM_PLACEMENT, 0);  // no joint state yet
  EXPECT_THAT(w.LastStatus().last_command_result, HasSubstr("no joint state"));
  w.JointState(Taught(ShortConfig(), 0));
  w.Tick(2'000'000);  // older than joint_state_s
  w.Command(Command::COMMAND_CONFIRM_PLACEMENT, 0);
  EXPECT_THAT(w.LastStatus().last_command_result, HasSubstr("no joint state"));
  EXPECT_EQ(w.machine->state(), S::STATE_WAITING_FOR_PLACEMENT);
  EXPECT_TRUE(w.Moves().empty());
}

TEST(RmcdMachine, EstopStopsAtOnceAndResumeContinues) {
  World w(ShortConfig());
  Begin(w);
  w.Run(20);  // part of placement 0
  ASSERT_EQ(w.machine->state(), S::STATE_STEPPING);
  const size_t moves = w.Moves().size();
  w.Command(Command::COMMAND_ESTOP);
  EXPECT_EQ(w.machine->state(), S::STATE_ESTOPPED);
  w.Run();  // the answers in flight change nothing
  w.Tick(100'000'000);
  EXPECT_EQ(w.Moves().size(), moves);
  EXPECT_EQ(w.machine->state(), S::STATE_ESTOPPED);
  const size_t measured = w.Observations().size();
  w.Heartbeat();
  w.Command(Command::COMMAND_RESUME);
  EXPECT_EQ(w.machine->state(), S::STATE_STEPPING);
  EXPECT_EQ(w.Moves().size(), moves + 1);  // the interrupted step, commanded again
  w.Run();
  EXPECT_EQ(w.machine->state(), S::STATE_SOLVING);
  EXPECT_GT(w.Observations().size(), measured);
  std::set<std::pair<int, int>> steps;
  for (const RulerObservation& o : w.Observations()) EXPECT_TRUE(steps.insert({o.placement, o.step}).second);
  EXPECT_EQ(steps.size(), 16u);
}

TEST(RmcdMachine, PauseFinishesTheStepThenHolds) {
  World w(ShortConfig());
  Begin(w);
  w.Run(20);
  ASSERT_EQ(w.machine->state(), S::STATE_STEPPING);
  const size_t measured = w.Observations().size();
  w.Command(Command::COMMAND_PAUSE);
  w.Run();
  EXPECT_EQ(w.machine->state(), S::STATE_PAUSED);
  EXPECT_THAT(w.LastStatus().reason, HasSubstr("paused by the operator"));
  EXPECT_EQ(w.Observations().size(), measured + 1);  // the step under way was finished
  const size_t moves = w.Moves().size();
  w.Tick(10'000'000);
  EXPECT_EQ(w.Moves().size(), moves);
  ResumeToTheEnd(w);
}

TEST(RmcdMachine, AbortKeepsWhatWasRecorded) {
  World w(ShortConfig());
  Begin(w);
  w.Run(30);
  const size_t measured = w.Observations().size();
  ASSERT_GT(measured, 0u);
  w.Command(Command::COMMAND_ABORT);
  EXPECT_EQ(w.machine->state(), S::STATE_ABORTED);
  EXPECT_TRUE(w.machine->Finished());
  w.Run();
  EXPECT_EQ(w.Observations().size(), measured);
  EXPECT_TRUE(w.machine->CanStart());
}

TEST(RmcdMachine, NoMoveWhileTheBridgeHeartbeatIsStale) {
  World w(ShortConfig());
  Begin(w);
  w.bridge_alive = false;
  w.Tick(3'000'000);  // heartbeat_stale_s is 2
  w.Confirm(0);
  EXPECT_EQ(w.machine->state(), S::STATE_STEPPING);
  EXPECT_TRUE(w.Moves().empty());
  EXPECT_THAT(w.LastStatus().reason, HasSubstr("waiting for a heartbeat of a465-bridge"));
  w.Heartbeat(rmc_lcm::heartbeat_t::HEALTH_FAULT);
  EXPECT_TRUE(w.Moves().empty());
  EXPECT_THAT(w.LastStatus().reason, HasSubstr("reports a fault"));
  w.Heartbeat();
  EXPECT_EQ(w.Moves().size(), 1u);
}

TEST(RmcdMachine, RefusesTargetsOutsideTheLimitsOrTheBox) {
  RmcdConfig config = ShortConfig();
  // Joint limits: the operator's taught pose (the joint state) 5 mrad beyond joint 1's upper limit.
  RmcdConfig limits = config;
  limits.nominal.joint_limits[0].upper = Taught(config, 0)[0] + 0.005;
  World w1(limits);
  w1.taught_offset[0] = 0.01;
  Begin(w1);
  w1.Run();
  EXPECT_EQ(w1.machine->state(), S::STATE_WAITING_FOR_PLACEMENT);
  EXPECT_THAT(w1.LastStatus().last_command_result, HasSubstr("joint 1 target"));
  EXPECT_THAT(w1.LastStatus().last_command_result, HasSubstr("outside its limits"));
  EXPECT_TRUE(w1.Moves().empty());
  // The workspace box: its floor above the camera.
  RmcdConfig box = config;
  box.safety.workspace_min_m[2] = 0.5;
  World w2(box);
  Begin(w2);
  w2.Run();
  EXPECT_THAT(w2.LastStatus().last_command_result, HasSubstr("outside the workspace box"));
  EXPECT_TRUE(w2.Moves().empty());
}

TEST(RmcdMachine, RefusesAStepLargerThanTheMaximum) {
  RmcdConfig config = ShortConfig();
  config.safety.max_joint_step_rad.fill(0.05);
  World w(config);
  Begin(w);
  w.auto_confirm = false;
  // The arm is 0.1 rad off the taught pose on joint 1 when the operator confirms (the joint state reports it, and
  // the taught pose is where it is): no change. Then the controller reports it moved away before the first move.
  w.Confirm(0);
  ASSERT_EQ(w.Moves().size(), 1u);  // step 0: to where it is
  w.Run(2);                         // FINISHED of step 0 (with its heartbeat), capture...
  JointVector away = Taught(config, 0);
  away[0] += 0.1;
  w.JointState(away);
  w.Run();
  EXPECT_EQ(w.machine->state(), S::STATE_PAUSED);
  EXPECT_THAT(w.LastStatus().reason, HasSubstr("safety: move of placement 0"));
  EXPECT_THAT(w.LastStatus().reason, HasSubstr("joint 1 would move by"));
}

TEST(RmcdMachine, CaptureRetriesThenPauses) {
  RmcdConfig config = ShortConfig();
  config.retries.capture = 2;
  World w(config);
  w.reading_status = rmc_lcm::displacement_reading_t::STATUS_OUT_OF_RANGE;
  Begin(w);
  w.Run();
  EXPECT_EQ(w.machine->state(), S::STATE_PAUSED);
  EXPECT_THAT(w.LastStatus().reason, HasSubstr("frame of placement 0"));
  EXPECT_THAT(w.LastStatus().reason, HasSubstr("failed 3 times"));
  EXPECT_THAT(w.LastStatus().reason, HasSubstr("spot lost"));
  int requests = 0;
  for (const OutMessage& m : w.sent) requests += m.channel == channels::kCaptureRequest ? 1 : 0;
  EXPECT_EQ(requests, 3);  // the first and two retries
  EXPECT_TRUE(w.Observations().empty());
  // A stalled camera: timeouts, then the same.
  World stalled(config);
  stalled.answer_captures = false;
  Begin(stalled);
  stalled.Run();
  for (int i = 0; i < 4; ++i) stalled.Tick(6'000'000);
  EXPECT_EQ(stalled.machine->state(), S::STATE_PAUSED);
  EXPECT_THAT(stalled.LastStatus().reason, HasSubstr("timeout: no frame, no displacement reading"));
  // A measurement that fails: retried too; then resumed with a working camera, the campaign completes.
  World blurred(config);
  blurred.measurement_status = rmc_lcm::ruler_measurement_t::STATUS_BLURRED;
  Begin(blurred);
  blurred.Run();
  EXPECT_EQ(blurred.machine->state(), S::STATE_PAUSED);
  blurred.measurement_status = rmc_lcm::ruler_measurement_t::STATUS_OK;
  ResumeToTheEnd(blurred);
}

TEST(RmcdMachine, MoveFailuresAreRetriedWithNewIds) {
  RmcdConfig config = ShortConfig();
  World w(config);
  w.answer_moves = false;
  Begin(w);
  w.Run();
  for (int i = 0; i < 3; ++i) {
    w.Tick(31'000'000);  // move_s is 30: the first try and two retries time out
    w.Heartbeat();
    w.Tick(1'100'000);  // retries.move_delay_s is 1
  }
  EXPECT_EQ(w.machine->state(), S::STATE_PAUSED);
  EXPECT_THAT(w.LastStatus().reason, HasSubstr("failed 3 times"));
  const auto moves = w.Moves();
  ASSERT_EQ(moves.size(), 3u);
  EXPECT_LT(moves[0].command_id, moves[1].command_id);
  EXPECT_EQ(moves[0].joint_rad, moves[2].joint_rad);
}

TEST(RmcdMachine, RejectedMovesAreRetriedAfterTheDelayThenPause) {
  World w(ShortConfig());
  w.move_state = rmc_lcm::move_status_t::STATE_REJECTED;
  Begin(w);
  w.Run();
  EXPECT_EQ(w.Moves().size(), 1u);
  EXPECT_THAT(w.LastStatus().reason, HasSubstr("the move again in 1 s"));
  w.Tick(500'000);  // not yet
  EXPECT_EQ(w.Moves().size(), 1u);
  w.Tick(600'000);  // 1.1 s after the rejection: the second try, rejected too
  w.Run();
  w.Tick(1'100'000);  // the third
  w.Run();
  EXPECT_EQ(w.Moves().size(), 3u);  // the first and two retries
  EXPECT_EQ(w.machine->state(), S::STATE_PAUSED);
  EXPECT_THAT(w.LastStatus().reason, HasSubstr("move of placement 0 ('hole-1'), step 0 failed 3 times"));
  EXPECT_THAT(w.LastStatus().reason, HasSubstr("rejected: Joint 2 limit exceeded"));
  // Accepted again after a resume.
  w.move_state = rmc_lcm::move_status_t::STATE_FINISHED;
  ResumeToTheEnd(w);
}

TEST(RmcdMachine, RepeatabilityApproachesFromSixDirections) {
  RmcdConfig config = ShortConfig();
  World w(config);
  Begin(w, "r1", /*repeatability=*/true);
  w.Run();
  EXPECT_EQ(w.machine->state(), S::STATE_DONE) << w.LastStatus().reason << "; " << w.LastStatus().last_command_result;
  const auto moves = w.Moves();
  ASSERT_EQ(moves.size(), 24u);  // 2 cycles x 6 directions x (approach, taught)
  const Kinematics fk(config.nominal);
  const Vec3<double> taught = fk.Tool(Taught(config, 0).data()).p;
  for (size_t k = 0; k < moves.size(); k += 2) {
    const Vec3<double> approach = fk.Tool(moves[k].joint_rad.data()).p;
    EXPECT_NEAR((approach - taught).norm(), config.repeatability.approach_m, 1e-9);
    EXPECT_NEAR((fk.Tool(moves[k + 1].joint_rad.data()).p - taught).norm(), 0.0, 1e-12);
  }
  // The scripted measurement sees the same point every time: RP 0.
  ASSERT_TRUE(w.machine->repeatability_result().has_value());
  EXPECT_EQ(w.machine->repeatability_result()->positions_m.size(), 12u);
  EXPECT_NEAR(w.machine->repeatability_result()->rp_m, 0.0, 1e-12);
}

TEST(RmcdMachine, RepeatabilityIsIso9283) {
  // Positions at distance 1, 1, 2, 2 from their mean (0, 0, 0): l-bar 1.5, S_l = sqrt(1/3).
  const RepeatabilityResult r = ComputeRepeatability({{1, 0, 0}, {-1, 0, 0}, {0, 2, 0}, {0, -2, 0}});
  EXPECT_DOUBLE_EQ(r.mean_distance_m, 1.5);
  EXPECT_DOUBLE_EQ(r.sigma_distance_m, std::sqrt(1.0 / 3.0));
  EXPECT_DOUBLE_EQ(r.rp_m, 1.5 + 3.0 * std::sqrt(1.0 / 3.0));
}

// ---------------------------------------------------------------------------------------------------------------
// The log.

std::string TempLog(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("rmcd_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

void WriteLog(const std::string& path, const std::vector<LogEvent>& events, size_t count) {
  std::filesystem::remove(path);
  CampaignLogWriter writer(path, 0, 0);
  for (size_t i = 0; i < count; ++i) {
    writer.Write(events[i].channel, events[i].data.data(), static_cast<int>(events[i].data.size()), events[i].utime);
  }
}

void ExpectSameObservations(const std::vector<RulerObservation>& a, const std::vector<RulerObservation>& b,
                            const std::string& label) {
  ASSERT_EQ(a.size(), b.size()) << label;
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].placement, b[k].placement) << label << " observation " << k;
    EXPECT_EQ(a[k].step, b[k].step) << label << " observation " << k;
    EXPECT_EQ(a[k].graduation, b[k].graduation) << label << " observation " << k;
    EXPECT_EQ(a[k].q, b[k].q) << label << " observation " << k;
    EXPECT_EQ(a[k].offset_m, b[k].offset_m) << label << " observation " << k;
  }
}

TEST(RmcdMachine, ReplayOfTheWholeLogIsTheRun) {
  const RmcdConfig config = ShortConfig();
  World w(config);
  Begin(w);
  w.Run();
  ASSERT_EQ(w.machine->state(), S::STATE_SOLVING);
  const std::string path = TempLog("whole.lcmlog");
  WriteLog(path, w.log, w.log.size());
  // The replay emits exactly what the run emitted, byte for byte (ids and times included).
  std::vector<OutMessage> emitted;
  const ReplayResult replay = ReplayCampaignLog(path, config, [&](const OutMessage& m) { emitted.push_back(m); });
  ASSERT_EQ(emitted.size(), w.sent.size());
  for (size_t k = 0; k < emitted.size(); ++k) {
    EXPECT_EQ(emitted[k].channel, w.sent[k].channel) << "message " << k;
    EXPECT_EQ(emitted[k].bytes, w.sent[k].bytes) << "message " << k << " on " << w.sent[k].channel;
  }
  EXPECT_EQ(replay.read.events, static_cast<int64_t>(w.log.size()));
  EXPECT_TRUE(replay.read.warning.empty());
  EXPECT_EQ(replay.machine->state(), S::STATE_SOLVING);
  ExpectSameObservations(replay.machine->MeasuredCampaign().ruler, w.Observations(), "replay");
  const Campaign campaign = CampaignFromLog(path, config);
  EXPECT_EQ(campaign.placements.size(), 2u);
  EXPECT_EQ(campaign.robot_name, "crs_a465");
  ExpectSameObservations(campaign.ruler, w.Observations(), "CampaignFromLog");
  std::filesystem::remove(path);
}

TEST(RmcdMachine, LogCutAfterEveryEventResumesToTheSameObservations) {
  const RmcdConfig config = ShortConfig();
  World reference(config);
  Begin(reference);
  reference.Run();
  ASSERT_EQ(reference.machine->state(), S::STATE_SOLVING);
  // The daemon's log starts with the START command (the bridge's heartbeat before it is not in it).
  // The daemon's log holds the bridge's heartbeat it knew of, then the START command: cuts from there on.
  size_t start = 0;
  while (reference.log[start].channel != channels::kCampaignCommand) ++start;
  const std::vector<RulerObservation> expected = reference.Observations();
  ASSERT_EQ(expected.size(), 16u);
  std::printf("cutting a log of %zu events after each from event %zu\n", reference.log.size(), start + 1);
  const std::string path = TempLog("cut.lcmlog");
  for (size_t cut = start + 1; cut <= reference.log.size(); ++cut) {
    WriteLog(path, reference.log, cut);
    ReplayResult replay = ReplayCampaignLog(path, config);
    World resumed(config);
    resumed.machine = std::move(replay.machine);
    resumed.now = replay.last_utime + 5'000'000;  // the restart takes a while: the bridge's heartbeat is stale
    resumed.machine->OnResume(resumed.now);
    resumed.Heartbeat();
    resumed.Run();
    const std::string label = "cut after event " + std::to_string(cut);
    ASSERT_EQ(resumed.machine->state(), S::STATE_SOLVING) << label << ": " << resumed.LastStatus().reason;
    ExpectSameObservations(resumed.machine->MeasuredCampaign().ruler, expected, label);
    // Command ids keep increasing over the restart.
    if (!resumed.Moves().empty() && !reference.Moves().empty()) {
      EXPECT_GT(resumed.Moves().front().command_id, 0);
    }
  }
  std::filesystem::remove(path);
}

TEST(RmcdMachine, TruncatedLastEventIsDroppedWithAWarning) {
  const RmcdConfig config = ShortConfig();
  World w(config);
  Begin(w);
  w.Run(40);
  const std::string path = TempLog("truncated.lcmlog");
  WriteLog(path, w.log, w.log.size());
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size - 3);
  const ReplayResult replay = ReplayCampaignLog(path, config);
  EXPECT_EQ(replay.read.events, static_cast<int64_t>(w.log.size()) - 1);
  EXPECT_THAT(replay.read.warning, HasSubstr("a truncated last event"));
  // Garbage is no log at all.
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    std::fputs("not a log", f);
    std::fclose(f);
  }
  EXPECT_THROW(ReplayCampaignLog(path, config), CampaignLogError);
  std::filesystem::remove(path);
  EXPECT_THROW(ReplayCampaignLog(path, config), CampaignLogError);
}

}  // namespace
}  // namespace rmc::lab

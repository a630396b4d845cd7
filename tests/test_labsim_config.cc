// rmc-labsim's configuration (strict YAML, every problem named by file, line and key), the truth it writes (core's
// truth file, round trip, and the placement errors core's simulation draws), the fault rules and the arm's
// repeatability.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "rmc/core/campaign_file.h"
#include "rmc/core/campaign_simulation.h"
#include "rmc/labsim/control_command.h"
#include "rmc/labsim/fault_rule.h"
#include "rmc/labsim/labsim_config.h"
#include "rmc/labsim/simulated_lab.h"
#include "lab_fixtures.h"

namespace rmc::lab {
namespace {

const std::string kFolder = std::string(RMC_SOURCE_DIR) + "/config/labsim";

// The shipped configuration's required part, for variations.
const std::string kMinimal =
    "schema: rmc-labsim/1\n"
    "plan: ../campaigns/a465_lab.yaml\n"
    "camera: ../cameras/pulnix_1x.yaml\n"
    "ruler: ../rulers/lab_600mm_1mm.yaml\n"
    "sensor: ../sensors/lab_laser_triangulation.yaml\n";

LabsimConfig Parse(const std::string& text) { return ParseLabsimConfig(text, "lab.yaml", kFolder); }

// The message of the LabsimConfigError that parsing `text` throws ("" when it does not throw).
std::string ErrorOf(const std::string& text) {
  try {
    Parse(text);
  } catch (const LabsimConfigError& error) {
    return error.what();
  }
  return "";
}

TEST(LabsimConfig, TheShippedLabConfigurationLoads) {
  const LabsimConfig config = LoadLabsimConfig(kFolder + "/a465_lab.yaml");
  EXPECT_EQ(config.plan.placements.size(), 16u);  // config/campaigns/a465_lab_16.yaml
  EXPECT_EQ(config.plan.nominal.name, "crs_a465");
  EXPECT_EQ(config.camera.width_px, 1280);
  EXPECT_DOUBLE_EQ(config.ruler.pitch_m, 1e-3);
  EXPECT_DOUBLE_EQ(config.sensor.noise_sigma_m, 10e-6);
  EXPECT_DOUBLE_EQ(config.joint_repeatability_rad, 2.5e-5);
  EXPECT_EQ(config.seed, 1003u);
  EXPECT_EQ(config.emulator.link_path, "/tmp/rmc-labsim-a465");
  EXPECT_DOUBLE_EQ(config.emulator.time_scale, 1.0);
  EXPECT_EQ(config.lcm_url, "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304");
  EXPECT_EQ(config.op.mode, OperatorMode::kAuto);
  EXPECT_TRUE(config.png);
  // The plan's deviations are the truth unless replaced.
  EXPECT_EQ(config.deviations.size(), config.plan.deviations.size());
  for (double difference : GeometryDifference(config.actual, config.plan.actual)) EXPECT_EQ(difference, 0.0);
}

TEST(LabsimConfig, DefaultsWhereTheFileIsSilent) {
  const LabsimConfig config = Parse(kMinimal);
  EXPECT_EQ(config.lcm_url, "udpm://239.255.76.67:7667?ttl=0");
  EXPECT_EQ(config.seed, 1u);
  EXPECT_EQ(config.emulator.link_path, "");
  EXPECT_EQ(config.op.mode, OperatorMode::kAuto);
  EXPECT_DOUBLE_EQ(config.render.blur_sigma_px, 0.7);
  EXPECT_EQ(config.render.blur_subpixels, 1);  // the defocus on the pixel grid: fast, and exact enough for 10 um noise
  // The plan's repeatability and teach posture.
  EXPECT_DOUBLE_EQ(config.joint_repeatability_rad, config.plan.simulation.noise.joint_repeatability_rad);
  EXPECT_EQ(config.emulator.initial_joints_rad, config.plan.simulation.teach_posture);
  EXPECT_EQ(config.camera_faults.drop_frames.count, 0);
  EXPECT_TRUE(config.controller_faults.empty());
}

TEST(LabsimConfig, ReplacedTruthMakesTheActualRobot) {
  const LabsimConfig config = Parse(kMinimal + "truth: {random: {length_mm: 0.2, angle_rad: 1e-4, seed: 9}}\n");
  const std::vector<Deviation> expected =
      RandomDeviations(config.plan.nominal, RandomDeviationSizes{0.2e-3, 1e-4}, 9);
  ASSERT_EQ(config.deviations.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(config.deviations[i].parameter, expected[i].parameter);
    EXPECT_DOUBLE_EQ(config.deviations[i].value, expected[i].value);
  }
  const std::vector<double> difference = GeometryDifference(config.actual, config.plan.nominal);
  double largest = 0.0;
  for (double value : difference) largest = std::max(largest, std::abs(value));
  EXPECT_GT(largest, 1e-4);
  EXPECT_NE(config.deviation_source.find("seed 9"), std::string::npos);
}

TEST(LabsimConfig, FaultsAreRead) {
  const LabsimConfig config = Parse(kMinimal +
                                    "faults:\n"
                                    "  drop_frames: {count: 2, probability: 0.25, after: 5}\n"
                                    "  stall_camera: {count: 1, after: 3, duration_s: 1.5}\n"
                                    "  controller:\n"
                                    "    - {kind: delay_replies, at_s: 2, count: 3, delay_s: 0.4, verb: moves}\n"
                                    "    - {kind: disconnect, at_s: 4, down_s: 0.5}\n"
                                    "    - {kind: fail_commands, verb: joint, code: Joint 2 limit exceeded}\n");
  EXPECT_EQ(config.camera_faults.drop_frames.count, 2);
  EXPECT_DOUBLE_EQ(config.camera_faults.drop_frames.probability, 0.25);
  EXPECT_EQ(config.camera_faults.drop_frames.after, 5);
  EXPECT_DOUBLE_EQ(config.camera_faults.stall_s, 1.5);
  ASSERT_EQ(config.controller_faults.size(), 3u);
  EXPECT_EQ(config.controller_faults[0].kind, ControllerFault::Kind::kDelayReplies);
  EXPECT_DOUBLE_EQ(config.controller_faults[0].delay_s, 0.4);
  EXPECT_EQ(config.controller_faults[0].verb, "moves");
  EXPECT_EQ(config.controller_faults[1].kind, ControllerFault::Kind::kDisconnect);
  EXPECT_DOUBLE_EQ(config.controller_faults[1].down_s, 0.5);
  EXPECT_EQ(config.controller_faults[2].code, "Joint 2 limit exceeded");
}

TEST(LabsimConfig, ProblemsAreNamedByFileLineAndKey) {
  const std::string unknown = ErrorOf(kMinimal + "colour: red\n");
  EXPECT_EQ(unknown.rfind("lab.yaml:6: colour: ", 0), 0u) << unknown;
  EXPECT_EQ(ErrorOf(kMinimal + "operator:\n  mode: sometimes\n"),
            "lab.yaml:7: operator.mode: must be auto or manual, got 'sometimes'");
  EXPECT_NE(ErrorOf(kMinimal + "seed: 1.5\n").find("lab.yaml:6: seed: must be a whole number"), std::string::npos);
  EXPECT_NE(ErrorOf(kMinimal + "image:\n  blur_subpixels: 9\n").find("image.blur_subpixels: must be a whole number from 1 to 8"),
            std::string::npos)
      << ErrorOf(kMinimal + "image:\n  blur_subpixels: 9\n");
  EXPECT_EQ(Parse(kMinimal + "image:\n  blur_subpixels: 4\n").render.blur_subpixels, 4);
  EXPECT_NE(ErrorOf(kMinimal + "faults:\n  drop_frames: {count: 1, probability: 2}\n")
                .find("lab.yaml:7: faults.drop_frames: probability: must be 0 to 1"),
            std::string::npos);
  EXPECT_NE(ErrorOf(kMinimal + "faults:\n  controller:\n    - {kind: sneeze}\n")
                .find("lab.yaml:8: faults.controller[0].kind: unknown fault kind"),
            std::string::npos);
  EXPECT_NE(ErrorOf(kMinimal + "controller: {time_scale: -1}\n").find("controller.time_scale: must be positive"),
            std::string::npos);
  EXPECT_NE(ErrorOf(kMinimal + "image: {encoding: jpeg}\n").find("image.encoding: must be png or mono8"),
            std::string::npos);
  // A file it names that cannot be read: the key, then that file's own message.
  const std::string missing = ErrorOf("schema: rmc-labsim/1\nplan: ../campaigns/a465_lab.yaml\ncamera: nothing.yaml\n"
                                      "ruler: ../rulers/lab_600mm_1mm.yaml\nsensor: ../sensors/lab_laser_triangulation.yaml\n");
  EXPECT_EQ(missing.rfind("lab.yaml:3: camera: ", 0), 0u) << missing;
  EXPECT_NE(missing.find("nothing.yaml"), std::string::npos) << missing;
  EXPECT_NE(ErrorOf("schema: rmc-labsim/2\n").find("rmc-labsim/1"), std::string::npos);
  EXPECT_NE(ErrorOf(kMinimal + "seed: 1\nseed: 2\n").find("seed"), std::string::npos);
}

TEST(LabsimTruth, IsCoreSimulationsPlacementErrorsAndRoundTrips) {
  LabsimConfig config = Parse(kMinimal + "seed: 77\n");
  const SimulatedLab lab(config);
  const CampaignTruth truth = lab.Truth();
  ASSERT_EQ(truth.ruler_poses.size(), 3u);
  // Independently: core's simulation of the plan with the same seed draws the same true ruler poses.
  SimulationOptions options = config.plan.simulation;
  options.seed = 77;
  const SimulatedCampaign core = SimulateRulerCampaign(config.plan.nominal, config.actual, config.plan.placements, options);
  for (int p = 0; p < 3; ++p) {
    EXPECT_DOUBLE_EQ(truth.ruler_poses[p].x, core.true_ruler_poses[p].x);
    EXPECT_DOUBLE_EQ(truth.ruler_poses[p].yaw, core.true_ruler_poses[p].yaw);
    // Moved from the nominal placement by a few mm (2 mm sigma), never exactly there.
    const double moved = std::hypot(truth.ruler_poses[p].x - config.plan.placements[p].nominal_pose.x,
                                    truth.ruler_poses[p].y - config.plan.placements[p].nominal_pose.y);
    EXPECT_GT(moved, 1e-6);
    EXPECT_LT(moved, 0.02);
  }
  const testing::TempDirectory directory({"truth.csv"});
  SaveTruthFile(truth, directory.File("truth.csv"));
  const CampaignTruth loaded = LoadTruthFile(directory.File("truth.csv"));
  EXPECT_EQ(loaded.robot_name, "crs_a465");
  ASSERT_EQ(loaded.deviations.size(), config.deviations.size());
  for (std::size_t i = 0; i < loaded.deviations.size(); ++i) {
    EXPECT_EQ(loaded.deviations[i].parameter, config.deviations[i].parameter);
    EXPECT_EQ(loaded.deviations[i].value, config.deviations[i].value);  // 17 digits: bit for bit
  }
  for (int p = 0; p < 3; ++p) {
    EXPECT_EQ(loaded.ruler_poses[p].x, truth.ruler_poses[p].x);
    EXPECT_EQ(loaded.ruler_poses[p].roll, truth.ruler_poses[p].roll);
  }
}

TEST(LabsimFaultRule, CountsAfterAndProbabilityAreReproducible) {
  FaultStream every({2, 1.0, 3}, 5);
  std::vector<bool> hits;
  for (int i = 0; i < 8; ++i) hits.push_back(every.Next());
  EXPECT_EQ(hits, (std::vector<bool>{false, false, false, true, true, false, false, false}));

  FaultStream a({1000, 0.3, 0}, 42), b({1000, 0.3, 0}, 42);
  int count = 0;
  for (int i = 0; i < 2000; ++i) {
    const bool hit = a.Next();
    EXPECT_EQ(hit, b.Next());
    count += hit;
  }
  // Binomial(2000, 0.3): 600 +- 20.5; six sigma.
  EXPECT_NEAR(count, 600, 123);
  EXPECT_EQ(a.hits(), count);

  // Re-armed at run time: `after` counts from then.
  FaultStream rearmed({0, 1.0, 0}, 1);
  EXPECT_FALSE(rearmed.Next());
  rearmed.Rearm({1, 1.0, 1});
  EXPECT_FALSE(rearmed.Next());
  EXPECT_TRUE(rearmed.Next());
  EXPECT_FALSE(rearmed.Next());
}

TEST(LabsimControl, TextCommandsParse) {
  std::string problem;
  const std::optional<ControlCommand> fail = ParseControlCommand("fault fail_commands 2 * Location out of reach", &problem);
  ASSERT_TRUE(fail) << problem;
  EXPECT_EQ(fail->kind, ControlCommand::Kind::kController);
  EXPECT_EQ(fail->controller.kind, ControllerFault::Kind::kFailCommands);
  EXPECT_EQ(fail->controller.count, 2);
  EXPECT_EQ(fail->controller.verb, "");
  EXPECT_EQ(fail->controller.code, "Location out of reach");
  const std::optional<ControlCommand> drop = ParseControlCommand("fault drop_frames 3 0.5 2", &problem);
  ASSERT_TRUE(drop) << problem;
  EXPECT_EQ(drop->kind, ControlCommand::Kind::kDropFrames);
  EXPECT_EQ(drop->rule.count, 3);
  EXPECT_DOUBLE_EQ(drop->rule.probability, 0.5);
  EXPECT_EQ(drop->rule.after, 2);
  const std::optional<ControlCommand> place = ParseControlCommand("  place   2 ", &problem);
  ASSERT_TRUE(place) << problem;
  EXPECT_EQ(place->placement, 2);
  EXPECT_FALSE(ParseControlCommand("fault disconnect -1", &problem));
  EXPECT_EQ(problem, "disconnect: give DOWN_S > 0");
  EXPECT_FALSE(ParseControlCommand("", &problem));
  EXPECT_NE(problem.find("unknown command"), std::string::npos);
}

TEST(LabsimArm, SettlesWithTheRepeatabilityItWasGiven) {
  const LabsimConfig config = Parse(kMinimal);
  RepeatabilityArm arm(config.plan.nominal, 2.5e-5, 3);
  const JointVector commanded{0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  double sum = 0.0, sum2 = 0.0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const JointVector q = arm.Settle(commanded);
    for (int j = 0; j < 6; ++j) {
      sum += q[j] - commanded[j];
      sum2 += (q[j] - commanded[j]) * (q[j] - commanded[j]);
    }
  }
  const double mean = sum / (6.0 * n);
  const double sigma = std::sqrt(sum2 / (6.0 * n) - mean * mean);
  EXPECT_NEAR(mean, 0.0, 6.0 * 2.5e-5 / std::sqrt(6.0 * n));
  EXPECT_NEAR(sigma, 2.5e-5, 0.05 * 2.5e-5);
  // The controller's kinematics are the nominal robot's.
  const NominalArm nominal(config.plan.nominal);
  EXPECT_DOUBLE_EQ(arm.ControllerForward(commanded).x, nominal.ControllerForward(commanded).x);
}

}  // namespace
}  // namespace rmc::lab

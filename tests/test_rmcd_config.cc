// rmcd's configuration (rmc-rmcd/1): the lab's file loads with what it says, and every kind of bad file is refused
// with "FILE:LINE: KEY: problem".
#include "rmc/rmcd/rmcd_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "rmc/core/campaign_simulation.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/rigid_transform.h"

namespace rmc::lab {
namespace {

using ::testing::HasSubstr;

const std::string kConfigFolder = std::string(RMC_SOURCE_DIR) + "/config/daemon";

// A valid configuration with `extra` appended and, when `drop` is not empty, the line starting with it removed.
std::string Text(const std::string& extra = "", const std::string& drop = "") {
  const std::string lines[] = {
      "schema: rmc-rmcd/1",
      "plan: ../campaigns/a465_lab.yaml",
      "camera: ../cameras/pulnix_1x.yaml",
      "ruler: ../rulers/lab_600mm_1mm.yaml",
      "sensor: ../sensors/lab_laser_triangulation.yaml",
      "output_dir: /tmp/rmcd-config-test",
      "safety:",
      "  workspace_min_m: [-0.7, -0.7, 0.1]",
      "  workspace_max_m: [0.7, 0.7, 0.8]",
      "  max_joint_step_rad: 1.0",
      "  heartbeat_stale_s: 2",
  };
  std::string text;
  for (const std::string& line : lines) {
    if (!drop.empty() && line.rfind(drop, 0) == 0) continue;
    text += line + "\n";
  }
  return text + extra;
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseRmcdConfig(text, "lab.yaml", kConfigFolder);
  } catch (const RmcdConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(RmcdConfig, LabFileLoads) {
  const RmcdConfig config = LoadRmcdConfig(kConfigFolder + "/rmcd.yaml");
  EXPECT_EQ(config.nominal.name, "crs_a465");
  EXPECT_EQ(config.nominal.tool.z, 0.150);  // the plan's camera as the tool
  EXPECT_EQ(config.placements.size(), 16u);  // config/campaigns/a465_lab_16.yaml
  EXPECT_EQ(config.placements[0].steps, 60);
  EXPECT_EQ(config.camera.width_px, 1280);
  EXPECT_EQ(config.ruler.pitch_m, 1e-3);
  EXPECT_EQ(config.sensor.noise_sigma_m, 10e-6);
  EXPECT_EQ(config.lcm_url, "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304");
  EXPECT_EQ(config.output_dir, "/var/lib/rmcd/campaigns");
  EXPECT_EQ(config.safety.workspace_min_m[2], 0.07);
  EXPECT_EQ(config.safety.max_joint_step_rad, (std::array<double, 6>{2.0, 2.0, 2.0, 2.0, 2.0, 6.0}));
  EXPECT_EQ(config.retries.capture, 3);
  EXPECT_EQ(config.timeouts.move_s, 30.0);
  EXPECT_EQ(config.noise.offset_xy_m, 10e-6);  // the plan's
}

TEST(RmcdConfig, DefaultsAndOverrides) {
  RmcdConfig config = ParseRmcdConfig(Text(), "lab.yaml", kConfigFolder);
  EXPECT_EQ(config.lcm_url, kDefaultLcmUrl);
  EXPECT_EQ(config.retries.move, 2);
  EXPECT_EQ(config.bridge_source, "a465-bridge");
  config = ParseRmcdConfig(Text("lcm_url: memq://\nretries: {capture: 7}\nnoise: {offset_xy_m: 2e-6, offset_z_m: "
                                "3e-6, joint_repeatability_rad: 0}\n"),
                           "lab.yaml", kConfigFolder);
  EXPECT_EQ(config.lcm_url, "memq://");
  EXPECT_EQ(config.retries.capture, 7);
  EXPECT_EQ(config.noise.offset_xy_m, 2e-6);
  EXPECT_EQ(config.noise.offset_z_m, 3e-6);
}

TEST(RmcdConfig, ErrorsNameFileLineAndKey) {
  EXPECT_EQ(ErrorOf(Text("colour: blue\n")).rfind("lab.yaml:12: colour: ", 0), 0u) << ErrorOf(Text("colour: blue\n"));
  EXPECT_THAT(ErrorOf(Text("", "schema")), HasSubstr("schema"));
  EXPECT_THAT(ErrorOf(Text("", "camera")), HasSubstr("camera: missing"));
  EXPECT_THAT(ErrorOf(Text("", "  max_joint")), HasSubstr("lab.yaml:7: safety.max_joint_step_rad: missing"));
  EXPECT_THAT(ErrorOf(Text("retries: {capture: 2.5}\n")), HasSubstr("lab.yaml:12: retries.capture: must be a whole"));
  EXPECT_THAT(ErrorOf(Text("timeouts: {move_s: -1}\n")), HasSubstr("lab.yaml:12: timeouts.move_s: must be positive"));
  EXPECT_THAT(ErrorOf(Text("timeouts: {move_s: .nan}\n")), HasSubstr("lab.yaml:12: timeouts.move_s"));
  EXPECT_THAT(ErrorOf(Text("output_dir: /elsewhere\n")), HasSubstr("output_dir"));  // twice
  const std::string box = ErrorOf(Text("", "  workspace_max_m") + "");
  EXPECT_THAT(box, HasSubstr("safety.workspace_max_m: missing"));
  std::string text = Text();
  text.replace(text.find("[0.7, 0.7, 0.8]"), 15, "[0.7, 0.7]");
  EXPECT_THAT(ErrorOf(text), HasSubstr("lab.yaml:9: safety.workspace_max_m: must be [x, y, z], got a list of 2"));
  text = Text();
  text.replace(text.find("[0.7, 0.7, 0.8]"), 15, "[0.7, 0.7, 0.05]");
  EXPECT_THAT(ErrorOf(text), HasSubstr("lab.yaml:9: safety.workspace_max_m: must be above workspace_min_m"));
  text = Text();
  text.replace(text.find("pulnix_1x"), 9, "missing_camera");
  EXPECT_THAT(ErrorOf(text), HasSubstr("lab.yaml:3: camera: cannot be used: "));
  EXPECT_THAT(ErrorOf(text), HasSubstr("missing_camera.yaml:1: (file)"));
  text = Text();
  text.replace(text.find("rmc-rmcd/1"), 10, "rmc-rmcd/2");
  EXPECT_THAT(ErrorOf(text), HasSubstr("lab.yaml:1: schema"));
  EXPECT_THAT(ErrorOf("[1, 2]\n"), HasSubstr("lab.yaml:1"));
  EXPECT_THAT(ErrorOf(""), HasSubstr("lab.yaml"));
}

TEST(RmcdConfig, RobotMustBeThePlans) {
  EXPECT_THAT(ErrorOf(Text("robot: ../robots/puma560.yaml\n")),
              HasSubstr("lab.yaml:12: robot: is robot 'puma560', but the plan"));
}

TEST(RmcdConfig, UnreadableFile) {
  try {
    LoadRmcdConfig("/nonexistent/rmcd.yaml");
    FAIL() << "no error";
  } catch (const RmcdConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/rmcd.yaml:1: (file)"));
  }
}

// The lab file's safety envelope lets the lab plan through: every target of every placement (taught by the nominal
// robot on the nominal ruler, as the controller commands them) within the box, and no joint step above the maximum.
TEST(RmcdConfig, LabPlanFitsTheLabSafetyEnvelope) {
  const RmcdConfig config = LoadRmcdConfig(kConfigFolder + "/rmcd.yaml");
  const Kinematics fk(config.nominal);
  std::array<double, 6> largest_step{};
  double lowest_z = 1e9;
  for (const RulerPlacement& placement : config.placements) {
    const JointVector taught = TaughtJoints(config.nominal, placement, FrameOf(placement.nominal_pose),
                                            {0.0, 0.3, 1.2, 0.0, 1.0, 0.0}, placement.name);
    const std::vector<JointVector> path = CommandedRulerPath(config.nominal, placement, taught, placement.name);
    for (size_t k = 0; k < path.size(); ++k) {
      const Vec3<double> p = fk.Tool(path[k].data()).p;
      for (int i = 0; i < 3; ++i) {
        EXPECT_GE(p[i], config.safety.workspace_min_m[static_cast<size_t>(i)]) << placement.name << " step " << k;
        EXPECT_LE(p[i], config.safety.workspace_max_m[static_cast<size_t>(i)]) << placement.name << " step " << k;
      }
      lowest_z = std::min(lowest_z, p.z());
      if (k == 0) continue;
      for (size_t j = 0; j < 6; ++j) largest_step[j] = std::max(largest_step[j], std::abs(path[k][j] - path[k - 1][j]));
    }
  }
  std::printf("lab plan: largest joint steps %.3f %.3f %.3f %.3f %.3f %.3f rad, lowest camera z %.4f m\n",
              largest_step[0], largest_step[1], largest_step[2], largest_step[3], largest_step[4], largest_step[5],
              lowest_z);
  for (size_t j = 0; j < 6; ++j) EXPECT_LE(largest_step[j], config.safety.max_joint_step_rad[j]) << "joint " << j + 1;
}

}  // namespace
}  // namespace rmc::lab

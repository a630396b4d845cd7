// rmc-export and rmc-plan end to end, run as a user runs them from the build folder: what they write
// reads back (the robot file bit for bit, the RAPL-3 joints to their printed precision, the compensated targets to
// 1e-9 m), and bad input gives exit code 2, a failure 1, each with a message on stderr and no output file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "exports_fixtures.h"
#include "rmc/core/campaign_plan.h"
#include "rmc/core/campaign_simulation.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/parameters.h"
#include "rmc/core/rigid_transform.h"
#include "rmc/core/robot_file.h"
#include "robot_fixtures.h"
#include "test_files.h"

namespace rmc {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

const std::string kToolsDir = std::string(RMC_BINARY_DIR) + "/tools";
const std::string kLabPlan = std::string(RMC_SOURCE_DIR) + "/config/campaigns/a465_lab.yaml";
const std::string kA465 = std::string(RMC_SOURCE_DIR) + "/config/robots/crs_a465.yaml";

struct Outcome {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Runs `program` with `args` (no shell, so nothing to quote), its output and errors into files.
int RunProgram(const std::string& program, const std::vector<std::string>& args, const std::string& out_path,
               const std::string& err_path) {
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&files, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> words = {program};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, program.c_str(), &files, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  if (spawned != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Degrees17(const JointVector& q) {
  std::ostringstream text;
  text.precision(17);
  for (int j = 0; j < 6; ++j) text << (j ? "," : "") << q[j] * 180 / M_PI;
  return text.str();
}

class ExportsToolsTest : public testing::FolderTest {
 protected:
  ExportsToolsTest() : FolderTest("rmc_test_exports_tools_") {}

  void SetUp() override {
    FolderTest::SetUp();
    for (const char* tool : {"rmc-export", "rmc-plan"}) {
      ASSERT_TRUE(fs::exists(kToolsDir + "/" + tool)) << kToolsDir << "/" << tool << " is missing: build it first";
    }
  }

  Outcome Run(const std::string& program, const std::vector<std::string>& args) const {
    Outcome outcome;
    outcome.exit_code = RunProgram(kToolsDir + "/" + program, args, Path("stdout.txt"), Path("stderr.txt"));
    outcome.out = Read(Path("stdout.txt"));
    outcome.err = Read(Path("stderr.txt"));
    return outcome;
  }

  bool Exists(const std::string& name) const { return fs::exists(Path(name)); }
};

TEST_F(ExportsToolsTest, YamlIsTheRobotFileAgainBitForBit) {
  const RobotModel calibrated = testing::CalibratedA465();
  SaveRobotFile(calibrated, Path("calibrated.yaml"));
  const Outcome o = Run("rmc-export", {Path("calibrated.yaml"), "--yaml", Path("again.yaml")});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const RobotModel again = LoadRobotFile(Path("again.yaml"));
  const std::vector<double> a = PackGeometry(calibrated), b = PackGeometry(again);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << DescribeGeometry(calibrated)[i].name;
  EXPECT_EQ(again.links[1].beta_is_parameter, true);
}

TEST_F(ExportsToolsTest, WritesUrdfAndTables) {
  Outcome o = Run("rmc-export", {kA465, "--urdf", Path("a465.urdf")});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_EQ(Read(Path("a465.urdf")).rfind("<?xml version=\"1.0\"?>\n", 0), 0u);
  o = Run("rmc-export", {kA465, "--dh-table", Path("dh.csv"), "--csv"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const std::string csv_start = "joint,parameterisation,theta_offset_deg,d_mm,a_mm,alpha_deg\n1,dh,0,330.2,0,-90\n";
  EXPECT_EQ(Read(Path("dh.csv")).rfind(csv_start, 0), 0u)
      << Read(Path("dh.csv"));
  o = Run("rmc-export", {kA465, "--mdh-table", Path("mdh.txt"), "--json"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_THAT(Read(Path("mdh.txt")), HasSubstr("alpha(i-1) [deg]"));
  const nlohmann::json j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["format"], "mdh-table");
  EXPECT_EQ(j["table"]["rows"][2]["a_mm"], 304.8);
  // "-" is standard output.
  o = Run("rmc-export", {kA465, "--dh-table", "-"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_THAT(o.out, HasSubstr("theta_offset [deg]"));
}

TEST_F(ExportsToolsTest, ExportRefusesBadInput) {
  Outcome o = Run("rmc-export", {Path("missing.yaml"), "--urdf", Path("x.urdf")});
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_THAT(o.err, HasSubstr("missing.yaml:1: (file)"));
  o = Run("rmc-export", {kA465});
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_THAT(o.err, HasSubstr("give one of --urdf"));
  o = Run("rmc-export", {kA465, "--urdf", Path("x.urdf"), "--yaml", Path("x.yaml")});
  EXPECT_EQ(o.exit_code, 2);
  // A Hayati last link has no modified-DH form.
  RobotModel model = testing::LoadConfigRobot("puma560");
  model.links[5].beta_is_parameter = true;
  model.links[5].d_is_parameter = false;
  model.links[5].beta = 1e-3;
  SaveRobotFile(model, Path("hayati6.yaml"));
  o = Run("rmc-export", {Path("hayati6.yaml"), "--mdh-table", Path("mdh.txt")});
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_THAT(o.err, HasSubstr("Hayati link"));
  EXPECT_FALSE(Exists("mdh.txt"));
  // A file that cannot be written is a failure, not bad input.
  o = Run("rmc-export", {kA465, "--urdf", Path("no/such/folder/x.urdf")});
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.err, HasSubstr("cannot save urdf"));
}

// The lab plan's nominal robot file (with the camera) and the taught joints of its first placement over the
// nominal ruler, as the operator would read them off the controller.
struct RulerInputs {
  std::string robot_path;
  CampaignPlan plan;
  JointVector q0{};
};

RulerInputs WriteRulerInputs(const ExportsToolsTest& test, const std::string& robot_path) {
  RulerInputs in;
  in.robot_path = robot_path;
  in.plan = LoadCampaignPlan(kLabPlan);
  SaveRobotFile(in.plan.nominal, robot_path);
  const RulerPlacement& placement = in.plan.placements[0];
  in.q0 = TaughtJoints(in.plan.nominal, placement, FrameOf(placement.nominal_pose), in.plan.simulation.teach_posture,
                       "test");
  (void)test;
  return in;
}

TEST_F(ExportsToolsTest, PlanRulerWritesTheProgramOfAPlacement) {
  const RulerInputs in = WriteRulerInputs(*this, Path("nominal.yaml"));
  const Outcome o = Run("rmc-plan", {"ruler", kLabPlan, "--robot", in.robot_path, "--taught-joints-deg",
                                     Degrees17(in.q0), "--placement", "1", "--out", Path("p1.r3"), "--json"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const std::vector<JointVector> path = CommandedRulerPath(in.plan.nominal, in.plan.placements[0], in.q0, "test");
  const auto moves = testing::ProgramJoints(Read(Path("p1.r3")));
  ASSERT_EQ(moves.size(), path.size());
  for (size_t k = 0; k < path.size(); ++k) {
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(moves[k][j], path[k][j] * 180 / M_PI, 0.5e-4 + 1e-12) << k << " " << j;
  }
  const nlohmann::json j = nlohmann::json::parse(o.out);
  EXPECT_EQ(j["images"], path.size());
  EXPECT_EQ(j["placement_name"], "hole-1");
  EXPECT_LT(j["taught_offset_from_plan_m"].get<double>(), 1e-9);
}

TEST_F(ExportsToolsTest, PlanRulerRefusesBadInput) {
  const RulerInputs in = WriteRulerInputs(*this, Path("nominal.yaml"));
  const std::string q0 = Degrees17(in.q0);
  auto run = [&](const std::string& robot, const std::string& joints, const std::string& placement) {
    return Run("rmc-plan", {"ruler", kLabPlan, "--robot", robot, "--taught-joints-deg", joints, "--placement",
                            placement, "--out", Path("p.r3")});
  };
  Outcome o = run(in.robot_path, q0, "4");
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_THAT(o.err, HasSubstr("the plan has placements 1 to 3"));
  o = run(kA465, q0, "1");  // no camera tool
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_THAT(o.err, HasSubstr("has no tool"));
  o = run(in.robot_path, "0,0,0,0,0", "1");
  EXPECT_EQ(o.exit_code, 2);
  o = run(in.robot_path, "0,0,0,0,170,0", "1");
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_THAT(o.err, HasSubstr("joint 5"));
  // Taught far from the ruler, with the elbow stretched: the line leaves the workspace (no result, exit code 1).
  o = run(in.robot_path, "0,-89,0,0,0,0", "1");
  EXPECT_EQ(o.exit_code, 1) << o.err;
  EXPECT_THAT(o.err, HasSubstr("placement 1 ('hole-1')"));
  EXPECT_FALSE(Exists("p.r3"));
}

TEST_F(ExportsToolsTest, PlanCompensateWritesTargetsThatReachThePoses) {
  const RobotModel calibrated = testing::CalibratedA465();
  SaveRobotFile(calibrated, Path("calibrated.yaml"));
  const Kinematics fk(calibrated);
  std::vector<RigidTransformParameters> poses;
  Write("poses.csv", testing::PoseFileOf(calibrated, 10, 23, nullptr, &poses));
  const Outcome o = Run("rmc-plan", {"compensate", "--robot", kA465, "--calibrated", Path("calibrated.yaml"),
                                     Path("poses.csv"), "--out", Path("targets.csv"), "--json"});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const std::vector<std::vector<double>> rows = testing::CsvNumberRows(Read(Path("targets.csv")));
  ASSERT_EQ(rows.size(), poses.size());
  for (size_t k = 0; k < poses.size(); ++k) {
    const std::vector<double>& cells = rows[k];
    ASSERT_EQ(cells.size(), 13u);
    EXPECT_EQ(cells[0], k + 3.0);  // after a comment and the header
    double q[6];
    for (int j = 0; j < 6; ++j) q[j] = cells[1 + j] * M_PI / 180;
    EXPECT_LT((fk.Tool(q).p - FrameOf(poses[k]).p).norm(), 1e-9) << "pose " << k;
  }
  EXPECT_EQ(nlohmann::json::parse(o.out)["targets"].size(), poses.size());
}

TEST_F(ExportsToolsTest, PlanCompensateRefusesBadInputAndUnreachablePoses) {
  SaveRobotFile(testing::CalibratedA465(), Path("calibrated.yaml"));
  auto run = [&]() {
    return Run("rmc-plan", {"compensate", "--robot", kA465, "--calibrated", Path("calibrated.yaml"),
                            Path("poses.csv"), "--out", Path("targets.csv")});
  };
  Write("poses.csv", "x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg\n400,0,300,0,180,0\n3000,0,300,0,180,0\n");
  Outcome o = run();
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_THAT(o.err, HasSubstr("poses.csv:3: the calibrated robot cannot reach this pose"));
  EXPECT_FALSE(Exists("targets.csv"));
  Write("poses.csv", "x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg\n400,0,abc,0,180,0\n");
  o = run();
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_THAT(o.err, HasSubstr("poses.csv:2: z_mm: must be a finite number, got 'abc'"));
  EXPECT_FALSE(Exists("targets.csv"));
  o = Run("rmc-plan", {"compensate", "--help"});
  EXPECT_EQ(o.exit_code, 0);
  EXPECT_THAT(o.out, HasSubstr("--calibrated"));
}

}  // namespace
}  // namespace rmc

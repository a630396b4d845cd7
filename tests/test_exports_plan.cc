// Off-line programming: the RAPL-3 program of a placement (its joint values read back against CommandedRulerPath's
// to the printed precision, its structure, the joint convention) and the compensated joint targets (the calibrated
// robot's forward kinematics at them reproduces the poses; pose files are read strictly).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#if __has_include("rmc/lab/a465_protocol.h")
#include "rmc/lab/a465_protocol.h"
#define RMC_TEST_HAVE_LAB 1
#endif

#include "exports_fixtures.h"
#include "rmc/core/campaign_plan.h"
#include "rmc/core/campaign_simulation.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/rigid_transform.h"
#include "rmc/exports/compensated_targets.h"
#include "rmc/exports/pose_csv.h"
#include "rmc/exports/rapl3_program.h"
#include "robot_fixtures.h"

namespace rmc {
namespace {

using testing::ProgramJoints;

const std::string kLabPlan = std::string(RMC_SOURCE_DIR) + "/config/campaigns/a465_lab.yaml";

struct PlacementPath {
  CampaignPlan plan;
  std::vector<JointVector> path;
};

// A placement of the lab plan as the nominal controller steps it, from a pose taught over the nominal ruler.
PlacementPath LabPlacementPath(int placement_index) {
  PlacementPath out;
  out.plan = LoadCampaignPlan(kLabPlan);
  const RulerPlacement& placement = out.plan.placements.at(placement_index);
  const JointVector q0 = TaughtJoints(out.plan.nominal, placement, FrameOf(placement.nominal_pose),
                                      out.plan.simulation.teach_posture, "test");
  out.path = CommandedRulerPath(out.plan.nominal, placement, q0, "test");
  return out;
}

exports::RulerProgram ProgramOf(const PlacementPath& p, int placement_index) {
  exports::RulerProgram program;
  program.robot = p.plan.nominal.name;
  program.plan = "a465_lab.yaml";
  program.placement_number = placement_index + 1;
  program.placement_name = p.plan.placements[placement_index].name;
  program.line_steps = p.plan.placements[placement_index].steps;
  program.path = p.path;
  return program;
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(ExportsRapl3, JointValuesReadBackToCommandedRulerPath) {
  const int index = 1;
  const PlacementPath p = LabPlacementPath(index);
  const RulerPlacement& placement = p.plan.placements[index];
  ASSERT_EQ(p.path.size(), 1u + placement.steps + placement.pivot_turns_rad.size());
  const std::string r3 = exports::RulerProgramRapl3(ProgramOf(p, index));
  const std::vector<exports::ControllerDegrees> moves = ProgramJoints(r3);
  ASSERT_EQ(moves.size(), p.path.size());
  const double half_printed_unit_deg = 0.5 * std::pow(10.0, -exports::kRapl3JointDecimals);
  for (size_t k = 0; k < moves.size(); ++k) {
    for (int j = 0; j < 6; ++j) {
      EXPECT_NEAR(moves[k][j], p.path[k][j] * 180.0 / M_PI, half_printed_unit_deg + 1e-12)
          << "image " << k << ", joint " << j + 1;
    }
  }
  // One move, one wait and one image line per image, and a comment naming placement and step.
  EXPECT_EQ(Count(r3, "    move(target)\n"), static_cast<int>(p.path.size()));
  EXPECT_EQ(Count(r3, "    finish()\n"), static_cast<int>(p.path.size()));
  EXPECT_EQ(Count(r3, "    delay(pause_ms)\n"), static_cast<int>(p.path.size()));
  EXPECT_NE(r3.find(";; placement 2 'hole-2', step 0: reference image"), std::string::npos) << r3.substr(0, 2000);
  EXPECT_NE(r3.find(";; placement 2 'hole-2', step 60 of 60 along the ruler"), std::string::npos);
  EXPECT_NE(r3.find(";; placement 2 'hole-2', step 61: pivot turn 1 of 8"), std::string::npos);
  EXPECT_NE(r3.find("printf(\"rmc image placement 2 step 68\\n\")"), std::string::npos);
  EXPECT_EQ(r3.find("main\n"), r3.find("\nmain\n") + 1);
  EXPECT_EQ(r3.substr(r3.size() - 9), "end main\n");
  EXPECT_EQ(r3.find("-0.0000\n"), std::string::npos);
}

TEST(ExportsRapl3, WritesTheControllersJointConvention) {
  const PlacementPath p = LabPlacementPath(0);
  exports::RulerProgram program = ProgramOf(p, 0);
  program.joints.sign = {1, -1, 1, -1, 1, -1};
  program.joints.offset_deg = {0, 90, -90, 0, 10, 180};
  const std::vector<exports::ControllerDegrees> moves = ProgramJoints(exports::RulerProgramRapl3(program));
  ASSERT_EQ(moves.size(), p.path.size());
  for (size_t k = 0; k < moves.size(); ++k) {
    const JointVector back = program.joints.ToModelRad(moves[k]);
    for (int j = 0; j < 6; ++j) EXPECT_NEAR(back[j], p.path[k][j], 0.51e-4 * M_PI / 180) << k << " " << j;
  }
  // Independently: joint 2 at model angle q is sign * (q - offset) = -(q - 90 deg) on the controller.
  EXPECT_NEAR(moves[0][1], -(p.path[0][1] * 180 / M_PI - 90), 0.51e-4);
}

#ifdef RMC_TEST_HAVE_LAB
TEST(ExportsRapl3, JointConventionIsTheLabBridgesOne) {
  exports::ControllerJoints mine;
  lab::a465::JointConvention bridge;
  mine.sign = {1, -1, 1, -1, 1, -1};
  mine.offset_deg = {0, 90, -90, 0, 10, 180};
  for (int j = 0; j < 6; ++j) {
    bridge.sign[j] = mine.sign[j];
    bridge.offset_rad[j] = mine.offset_deg[j] * M_PI / 180;
  }
  const lab::a465::WireJointsDeg wire = {12.5, -33.25, 47.125, 100.0, -5.5, 170.0};
  const exports::ControllerDegrees deg = {12.5, -33.25, 47.125, 100.0, -5.5, 170.0};
  const JointVector from_bridge = bridge.ToModel(wire);
  const JointVector from_mine = mine.ToModelRad(deg);
  for (int j = 0; j < 6; ++j) EXPECT_NEAR(from_mine[j], from_bridge[j], 1e-15) << j;
}
#endif

TEST(ExportsRapl3, RefusesWhatCannotBeAProgram) {
  exports::RulerProgram program;
  EXPECT_THROW(exports::RulerProgramRapl3(program), std::invalid_argument);  // no image
  program.path = {JointVector{}};
  EXPECT_NO_THROW(exports::RulerProgramRapl3(program));
  program.speed_percent = 0;
  EXPECT_THROW(exports::RulerProgramRapl3(program), std::invalid_argument);
  program.speed_percent = 10;
  program.path[0][3] = std::nan("");
  EXPECT_THROW(exports::RulerProgramRapl3(program), std::invalid_argument);
  program.path[0][3] = 0;
  program.joints.sign[2] = 0.5;
  EXPECT_THROW(exports::RulerProgramRapl3(program), std::invalid_argument);
}

TEST(ExportsCompensation, TargetsPutTheCalibratedToolAtThePoses) {
  const RobotModel nominal = testing::LoadConfigRobot("crs_a465");
  const RobotModel calibrated = testing::CalibratedA465();
  std::vector<JointVector> configurations;
  const std::string csv = testing::PoseFileOf(calibrated, 40, 17, &configurations);
  const std::vector<exports::PoseRow> poses = exports::ParsePoseCsv(csv, "poses.csv");
  ASSERT_EQ(poses.size(), 40u);
  EXPECT_EQ(poses[0].line, 3);
  // Seeded with the configuration itself, the nearest solution is that configuration's branch.
  std::vector<exports::CompensatedTarget> targets;
  for (size_t k = 0; k < poses.size(); ++k) {
    const auto one = exports::CompensateTargets(nominal, calibrated, {poses[k]}, configurations[k], "poses.csv");
    ASSERT_EQ(one.size(), 1u);
    targets.push_back(one[0]);
  }
  // Read the CSV back as a controller would get it, and put the calibrated robot there.
  const exports::ControllerJoints identity;
  const std::string written = exports::CompensatedTargetsCsv(targets, identity);
  EXPECT_EQ(written.substr(0, 20), "line,q1_deg,q2_deg,q");
  const std::vector<std::vector<double>> rows = testing::CsvNumberRows(written);
  ASSERT_EQ(rows.size(), poses.size());
  const Kinematics fk_calibrated(calibrated), fk_nominal(nominal);
  for (size_t k = 0; k < poses.size(); ++k) {
    const std::vector<double>& cells = rows[k];
    ASSERT_EQ(cells.size(), 13u);
    EXPECT_EQ(cells[0], poses[k].line);
    double q[6];
    for (int j = 0; j < 6; ++j) q[j] = cells[1 + j] * M_PI / 180;
    const Frame<double> reached = fk_calibrated.Tool(q);
    const Frame<double> wanted = FrameOf(poses[k].pose);
    EXPECT_LT((reached.p - wanted.p).norm(), 1e-9) << "pose " << k;
    EXPECT_LT((reached.R - wanted.R).norm(), 1e-9) << "pose " << k;
    // The nominal location is where the nominal controller believes those angles put the tool.
    const Frame<double> believed = fk_nominal.Tool(q);
    EXPECT_NEAR(cells[7], believed.p.x() * 1000, 1e-9);
    EXPECT_NEAR(cells[9], believed.p.z() * 1000, 1e-9);
    // Compensation is needed: the nominal model's idea of the pose is millimetres off.
    EXPECT_GT((believed.p - wanted.p).norm(), 1e-4) << "pose " << k;
  }
}

TEST(ExportsCompensation, AnUnreachablePoseNamesItsLine) {
  const RobotModel nominal = testing::LoadConfigRobot("crs_a465");
  const RobotModel calibrated = testing::CalibratedA465();
  const std::string csv = "x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg\n400,0,300,0,180,0\n\n3000,0,300,0,180,0\n";
  const std::vector<exports::PoseRow> poses = exports::ParsePoseCsv(csv, "far.csv");
  try {
    exports::CompensateTargets(nominal, calibrated, poses, JointVector{}, "far.csv");
    FAIL() << "an unreachable pose was compensated";
  } catch (const exports::UnreachablePoseError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("far.csv:4: ", 0), 0u) << e.what();
  }
}

TEST(ExportsCompensation, PoseFilesAreReadStrictly) {
  auto error_of = [](const std::string& text) {
    try {
      exports::ParsePoseCsv(text, "p.csv");
    } catch (const exports::PoseCsvError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string header = "x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg\n";
  EXPECT_EQ(error_of(""), "p.csv:1: no header; the file starts with 'x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg'");
  EXPECT_EQ(error_of(header), "p.csv:1: no pose after the header");
  EXPECT_EQ(error_of("x,y,z,yaw,pitch,roll\n1,2,3,4,5,6\n").rfind("p.csv:1: the header must be", 0), 0u);
  EXPECT_EQ(error_of(header + "1,2,3,4,5\n"),
            "p.csv:2: a pose has 6 values (x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg), this line has 5");
  EXPECT_EQ(error_of(header + "1,2,3,4,5,6\n1,2,nan,4,5,6\n"), "p.csv:3: z_mm: must be a finite number, got 'nan'");
  EXPECT_EQ(error_of(header + "1,2,3,4,5,0x10\n"), "p.csv:2: roll_deg: must be a finite number, got '0x10'");
  EXPECT_EQ(error_of(header + "1,2,3,4,5,\n"), "p.csv:2: roll_deg: must be a finite number, got ''");
  EXPECT_EQ(error_of(header + "1,2,3,4,5,1e999\n"), "p.csv:2: roll_deg: must be a finite number, got '1e999'");
  // CR LF, spaces around cells, comments and a leading '+' are fine; units are converted.
  const auto poses = exports::ParsePoseCsv("# c\r\n" + std::string("x_mm, y_mm ,z_mm,yaw_deg,pitch_deg,roll_deg\r\n") +
                                               "+1000, -500, 250, 90, -45, 180\r\n",
                                           "p.csv");
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_EQ(poses[0].line, 3);
  EXPECT_EQ(poses[0].pose.x, 1.0);
  EXPECT_EQ(poses[0].pose.y, -0.5);
  EXPECT_EQ(poses[0].pose.yaw, M_PI / 2);
  EXPECT_EQ(poses[0].pose.pitch, -M_PI / 4);
  EXPECT_EQ(poses[0].pose.roll, M_PI);
}

}  // namespace
}  // namespace rmc

// The command-line tools end to end: rmc-sim simulates the A465 lab plan, rmc-solve identifies the robot from the
// files it wrote, rmc-kin loads the calibrated robot file; and every kind of bad input gives exit code 2, a message
// naming the file and line, and no output file. The programs are run as a user would run them (std::system), from
// the build folder: the full build builds them before ctest runs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rmc/core/campaign_file.h"
#include "rmc/core/parameters.h"
#include "rmc/core/robot_file.h"

namespace rmc {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::string kSourceDir = RMC_SOURCE_DIR;
const std::string kToolsDir = std::string(RMC_BINARY_DIR) + "/tools";
const std::string kLabPlan = kSourceDir + "/config/campaigns/a465_lab.yaml";

struct Outcome {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Single quotes for the shell: every path goes through here.
std::string Quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

class ToolsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* tool : {"rmc-sim", "rmc-solve", "rmc-kin", "rmc-design"}) {
      ASSERT_TRUE(fs::exists(kToolsDir + "/" + tool))
          << kToolsDir << "/" << tool << " is missing: build the tools first (ninja, or ninja " << tool
          << "); the full build builds them before ctest runs";
    }
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("rmc-test-tools-" + std::to_string(::getpid()) + "-" + std::string(info->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    if (!HasFailure()) fs::remove_all(dir_, ignored);  // kept after a failure, to look at
  }

  // Runs tools/PROGRAM with the arguments (each quoted) in the temporary folder.
  Outcome Run(const std::string& program, const std::vector<std::string>& arguments) const {
    std::string command = "cd " + Quote(dir_.string()) + " && " + Quote(kToolsDir + "/" + program);
    for (const std::string& argument : arguments) command += " " + Quote(argument);
    const fs::path out = dir_ / ("." + program + ".stdout");
    const fs::path err = dir_ / ("." + program + ".stderr");
    command += " >" + Quote(out.string()) + " 2>" + Quote(err.string());
    const int status = std::system(command.c_str());
    Outcome outcome;
    outcome.exit_code = status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    outcome.out = ReadText(out);
    outcome.err = ReadText(err);
    return outcome;
  }

  // rmc-sim of the A465 lab plan into campaign.csv, truth.csv and nominal.yaml.
  void SimulateLabPlan() {
    const Outcome sim = Run("rmc-sim", {kLabPlan, "--out", "campaign.csv", "--truth", "truth.csv", "--nominal-robot",
                                        "nominal.yaml", "--json"});
    ASSERT_EQ(sim.exit_code, 0) << sim.err;
    const nlohmann::json summary = nlohmann::json::parse(sim.out);
    EXPECT_EQ(summary["robot"], "crs_a465");
    EXPECT_EQ(summary["placements"].size(), 3u);
    // 3 placements of 1 reference image, 60 steps and 8 pivot turns.
    EXPECT_EQ(summary["images"], 3 * 69);
    EXPECT_EQ(summary["noise"]["offset_xy_m"], 10e-6);
    EXPECT_EQ(summary["noise"]["joint_repeatability_rad"], 2.5e-5);
    ASSERT_TRUE(fs::exists(dir_ / "campaign.csv"));
    ASSERT_TRUE(fs::exists(dir_ / "truth.csv"));
    ASSERT_TRUE(fs::exists(dir_ / "nominal.yaml"));
  }

  // A copy of the lab plan in the temporary folder, its robot path made absolute, with `from` replaced by `to`
  // (which must occur); returns its path and the 1-based line of the replacement.
  std::pair<std::string, int> LabPlanWith(const std::string& from, const std::string& to) const {
    std::string text = ReadText(kLabPlan);
    const std::string robot = "robot: ../robots/crs_a465.yaml";
    text.replace(text.find(robot), robot.size(), "robot: " + kSourceDir + "/config/robots/crs_a465.yaml");
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at == std::string::npos) return {"", 0};
    text.replace(at, from.size(), to);
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
    const fs::path path = dir_ / "plan.yaml";
    WriteText(path, text);
    return {path.string(), line};
  }

  fs::path dir_;
};

TEST_F(ToolsTest, SimulatesAndSolvesTheLabPlanAgainstItsTruth) {
  SimulateLabPlan();
  const Outcome solve = Run("rmc-solve", {"campaign.csv", "--robot", "nominal.yaml", "--truth", "truth.csv", "--json",
                                          "--out-robot", "calibrated.yaml"});
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  const nlohmann::json j = nlohmann::json::parse(solve.out);
  ASSERT_TRUE(j["success"].get<bool>()) << j["message"];
  EXPECT_EQ(j["robot"], "crs_a465");
  EXPECT_EQ(j["method"], "ceres");
  EXPECT_EQ(j["ruler_observations"], 207);

  // Every identifiable parameter counts towards the rank, except those the solver judged too poorly determined.
  const int rank = j["observability"]["rank"];
  const int identifiable_count = j["identifiable_count"];
  EXPECT_EQ(identifiable_count, rank - static_cast<int>(j["poorly_determined"].size()));
  EXPECT_GE(identifiable_count, 15);
  EXPECT_EQ(j["observability"]["columns"], 30);  // 24 DH values and the camera's six

  // Against the truth: the noise alone explains each identified value's error (5 sigma), and what is not
  // identified stays exactly at nominal.
  const std::vector<double> truth_geometry = [&] {
    const CampaignTruth truth = LoadTruthFile((dir_ / "truth.csv").string());
    RobotModel actual = LoadRobotFile((dir_ / "nominal.yaml").string());
    std::vector<double> g = PackGeometry(actual);
    for (const Deviation& d : truth.deviations) {
      g[static_cast<size_t>(FindGeometryIndex(actual, d.parameter))] += d.value;
    }
    return g;
  }();
  const RobotModel nominal = LoadRobotFile((dir_ / "nominal.yaml").string());
  const std::vector<double> nominal_geometry = PackGeometry(nominal);
  int identifiable = 0;
  ASSERT_EQ(j["parameters"].size(), 30u);
  for (const nlohmann::json& p : j["parameters"]) {
    const std::string name = p["name"];
    const int index = FindGeometryIndex(nominal, name);
    EXPECT_DOUBLE_EQ(p["true_deviation"].get<double>(), truth_geometry[index] - nominal_geometry[index]) << name;
    if (p["identifiable"].get<bool>()) {
      ++identifiable;
      const double sigma = p["sigma"];
      ASSERT_GT(sigma, 0.0) << name;
      ASSERT_TRUE(p["error"].is_number()) << name;
      const double error = p["error"];
      EXPECT_LT(std::abs(error), 5.0 * sigma) << name << ": error " << error << ", sigma " << sigma;
      EXPECT_DOUBLE_EQ(p["deviation"].get<double>() - p["noise_free_deviation"].get<double>(), error) << name;
    } else {
      EXPECT_EQ(p["deviation"].get<double>(), 0.0) << name;
      EXPECT_EQ(p["sigma"].get<double>(), 0.0) << name;
    }
  }
  EXPECT_EQ(identifiable, identifiable_count);
  // Every structurally unidentifiable parameter is named in some null direction.
  EXPECT_EQ(j["observability"]["unidentifiable"].size(), static_cast<size_t>(30 - rank));

  // The validation figures, against the stated repeatability.
  ASSERT_TRUE(j["validation"].is_object());
  EXPECT_EQ(j["validation"]["configurations"], 1000);
  EXPECT_GT(j["validation"]["nominal"]["rms_m"].get<double>(), 0.0);
  EXPECT_GE(j["validation"]["nominal"]["max_m"].get<double>(), j["validation"]["nominal"]["rms_m"].get<double>());
  EXPECT_GT(j["validation"]["calibrated"]["rms_m"].get<double>(), 0.0);
  EXPECT_EQ(j["validation"]["repeatability_m"], 5e-5);

  // The calibrated robot file: what the JSON says, bit for bit, and usable by rmc-kin.
  EXPECT_EQ(j["out_robot"], "calibrated.yaml");
  const RobotModel calibrated = LoadRobotFile((dir_ / "calibrated.yaml").string());
  const std::vector<double> calibrated_geometry = PackGeometry(calibrated);
  for (const nlohmann::json& p : j["parameters"]) {
    const int index = FindGeometryIndex(calibrated, p["name"].get<std::string>());
    EXPECT_EQ(calibrated_geometry[index], p["estimate"].get<double>()) << p["name"];
  }
  const Outcome fk = Run("rmc-kin", {"fk", "--robot", "calibrated.yaml", "0", "0", "0", "0", "0", "0"});
  EXPECT_EQ(fk.exit_code, 0) << fk.err;
  EXPECT_THAT(fk.out, HasSubstr("crs_a465"));
}

TEST_F(ToolsTest, HumanReportIsLabelledAndProgressGoesToStderr) {
  SimulateLabPlan();
  const Outcome solve = Run("rmc-solve", {"campaign.csv", "--robot", "nominal.yaml", "--truth", "truth.csv",
                                          "--validate", "50", "--progress"});
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  for (const char* text : {"parameter", "nominal", "deviation", "sigma", "true dev", "error", " um ", " urad ",
                           "tool.x", "Observability", "rank", "condition number", "O1", "O5", "not identifiable",
                           "d[2] - d[3]", "Validation", "50 random configurations", "taught work frame", "Compensation", "repeatability"}) {
    EXPECT_THAT(solve.out, HasSubstr(text));
  }
  EXPECT_THAT(solve.err, HasSubstr("iteration"));
  EXPECT_THAT(solve.err, HasSubstr("cost"));
  EXPECT_THAT(solve.out, ::testing::Not(HasSubstr("iteration   0")));
}

TEST_F(ToolsTest, TruncatedCampaignIsBadInputAndWritesNothing) {
  SimulateLabPlan();
  const std::string text = ReadText(dir_ / "campaign.csv");
  // A recording that stopped: the end line and half of the last row are missing.
  const std::size_t end = text.rfind("\nend,");
  ASSERT_NE(end, std::string::npos);
  const std::size_t last_row = text.rfind('\n', end - 1);
  WriteText(dir_ / "cut.csv", text.substr(0, last_row + 1 + (end - last_row) / 2));
  const Outcome solve =
      Run("rmc-solve", {"cut.csv", "--robot", "nominal.yaml", "--out-robot", "calibrated.yaml"});
  EXPECT_EQ(solve.exit_code, 2) << solve.err;
  EXPECT_THAT(solve.err, HasSubstr("cut.csv:"));
  EXPECT_THAT(solve.err, HasSubstr("truncated"));
  EXPECT_TRUE(solve.out.empty()) << solve.out;
  EXPECT_FALSE(fs::exists(dir_ / "calibrated.yaml"));

  // Complete lines, but no end line.
  WriteText(dir_ / "cut.csv", text.substr(0, end + 1));
  const Outcome no_end = Run("rmc-solve", {"cut.csv", "--robot", "nominal.yaml", "--out-robot", "calibrated.yaml"});
  EXPECT_EQ(no_end.exit_code, 2) << no_end.err;
  EXPECT_THAT(no_end.err, HasSubstr("cut.csv:"));
  EXPECT_THAT(no_end.err, HasSubstr("truncated"));
  EXPECT_FALSE(fs::exists(dir_ / "calibrated.yaml"));
}

TEST_F(ToolsTest, PlanWithANanIsBadInputNamingItsLine) {
  const auto [plan, line] = LabPlanWith("standoff_m: 0.050", "standoff_m: .nan");
  ASSERT_FALSE(plan.empty());
  const Outcome sim = Run("rmc-sim", {plan, "--out", "campaign.csv", "--truth", "truth.csv"});
  EXPECT_EQ(sim.exit_code, 2) << sim.err;
  EXPECT_THAT(sim.err, HasSubstr(plan + ":" + std::to_string(line) + ": placements[1].standoff_m: must be a finite"));
  EXPECT_FALSE(fs::exists(dir_ / "campaign.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "truth.csv"));
}

TEST_F(ToolsTest, PlanErrorsNameTheirLine) {
  struct Case {
    std::string from, to, message;
  };
  const std::vector<Case> cases = {
      {"steps: 60", "steps: 60.5", "placements[1].steps: must be a whole number"},
      {"yaw_rad: -0.6", "yaw: -0.6", "placements[2].yaw: the key must name the unit: yaw_deg, yaw_rad"},
      {"pivot_step: 30", "pivot_step: 61", "placements[1].pivot_step: must lie in 0 .. 60"},
      {"offset_z_m: 10e-6", "offset_z_m: -1e-6", "noise.offset_z_m: must not be negative"},
      {"seed: 3}", "seed: 3, spread: 2}", "deviations.random.spread: unknown key"},
      {"name: hole-3", "name: hole-1", "placements[3].name: 'hole-1' names an earlier placement too"},
  };
  for (const Case& c : cases) {
    const auto [plan, line] = LabPlanWith(c.from, c.to);
    const Outcome sim = Run("rmc-sim", {plan, "--out", "campaign.csv", "--truth", "truth.csv"});
    EXPECT_EQ(sim.exit_code, 2) << c.to << ": " << sim.err;
    EXPECT_THAT(sim.err, HasSubstr(plan + ":" + std::to_string(line) + ": " + c.message)) << c.to;
    EXPECT_FALSE(fs::exists(dir_ / "campaign.csv"));
  }
}

TEST_F(ToolsTest, UnreachablePlacementFailsWithTheSimulatorsMessage) {
  const auto [plan, line] = LabPlanWith("x_mm: 6.49", "x_mm: 2000");
  (void)line;
  const Outcome sim = Run("rmc-sim", {plan, "--out", "campaign.csv", "--truth", "truth.csv"});
  EXPECT_EQ(sim.exit_code, 1) << sim.err;
  EXPECT_THAT(sim.err, HasSubstr("placement 2 ('hole-2')"));
  EXPECT_THAT(sim.err, HasSubstr("cannot be reached"));
  EXPECT_FALSE(fs::exists(dir_ / "campaign.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "truth.csv"));
}

TEST_F(ToolsTest, SolveRefusesMismatchedOrUnknownInput) {
  SimulateLabPlan();
  const std::string puma = kSourceDir + "/config/robots/puma560.yaml";
  const Outcome other_robot = Run("rmc-solve", {"campaign.csv", "--robot", puma, "--out-robot", "calibrated.yaml"});
  EXPECT_EQ(other_robot.exit_code, 2);
  EXPECT_THAT(other_robot.err, HasSubstr("'crs_a465'"));
  EXPECT_THAT(other_robot.err, HasSubstr("'puma560'"));
  const Outcome method = Run("rmc-solve", {"campaign.csv", "--robot", "nominal.yaml", "--method", "magic"});
  EXPECT_EQ(method.exit_code, 2);
  EXPECT_THAT(method.err, HasSubstr("--method"));
  const Outcome validate = Run("rmc-solve", {"campaign.csv", "--robot", "nominal.yaml", "--validate", "10"});
  EXPECT_EQ(validate.exit_code, 2);  // --validate needs --truth
  const Outcome missing = Run("rmc-solve", {"nothing.csv", "--robot", "nominal.yaml"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.err, HasSubstr("nothing.csv:"));
  // The truth file where the campaign belongs: the format line says so.
  const Outcome swapped = Run("rmc-solve", {"truth.csv", "--robot", "nominal.yaml"});
  EXPECT_EQ(swapped.exit_code, 2);
  EXPECT_THAT(swapped.err, HasSubstr("truth.csv:"));
  EXPECT_FALSE(fs::exists(dir_ / "calibrated.yaml"));
  const Outcome same = Run("rmc-sim", {kLabPlan, "--out", "x.csv", "--truth", "./x.csv"});
  EXPECT_EQ(same.exit_code, 2);
  EXPECT_THAT(same.err, HasSubstr("same file"));
}

// ---------------------------------------------------------------------------------------------------------------
// Impossible input is bad input (issue 12): exit 2, "FILE:LINE: FIELD: problem", nothing written.

// `text` with cell `cell` (0: the record type) of its line starting with `prefix` set to `value`; *line is that
// line's 1-based number.
std::string WithCell(const std::string& text, const std::string& prefix, std::size_t cell, const std::string& value,
                     int* line) {
  std::istringstream in(text);
  std::string out, row;
  int number = 0;
  *line = 0;
  while (std::getline(in, row)) {
    ++number;
    if (*line == 0 && row.rfind(prefix, 0) == 0) {
      *line = number;
      std::vector<std::string> cells;
      std::stringstream split(row);
      for (std::string item; std::getline(split, item, ',');) cells.push_back(item);
      cells.at(cell) = value;
      row.clear();
      for (const std::string& c : cells) row += (row.empty() ? "" : ",") + c;
    }
    out += row + "\n";
  }
  EXPECT_NE(*line, 0) << "no line starts with " << prefix;
  return out;
}

TEST_F(ToolsTest, SolveRefusesImpossibleCampaignValuesAndWritesNothing) {
  SimulateLabPlan();
  const std::string campaign = ReadText(dir_ / "campaign.csv");
  struct Case {
    std::size_t cell;
    std::string value, field, problem;
  };
  // Cells of a ruler row: 4..9 the joint angles, 10..12 the offsets. Placement 1, step 5 of the lab plan.
  const std::vector<Case> cases = {
      {10, "1e18", "ruler.offset_x_m", "is 1e18 m, beyond what the measurement head can measure"},
      {12, "1e18", "ruler.offset_z_m", "is 1e18 m, beyond what the measurement head can measure"},
      {4, "1.8e308", "ruler.q1_rad", "is out of the range of a double"},
      {4, "1.7e308", "ruler.q1_rad", "beyond joint 1's limits [-175, 175] deg"},
      // 126 deg on joint 5, whose limits are +-105 deg.
      {8, "2.2", "ruler.q5_rad", "is 2.2 rad (126.051 deg), beyond joint 5's limits [-105, 105] deg of robot "
                                 "'crs_a465' by more than the 1 deg margin"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.field + " = " + c.value);
    int line = 0;
    WriteText(dir_ / "bad.csv", WithCell(campaign, "ruler,1,5,", c.cell, c.value, &line));
    const Outcome solve = Run("rmc-solve", {"bad.csv", "--robot", "nominal.yaml", "--out-robot", "calibrated.yaml",
                                            "--json"});
    EXPECT_EQ(solve.exit_code, 2) << solve.err;
    EXPECT_EQ(solve.err.rfind("rmc-solve: bad.csv:" + std::to_string(line) + ": " + c.field + ": ", 0), 0u)
        << solve.err;
    EXPECT_THAT(solve.err, HasSubstr(c.problem));
    EXPECT_TRUE(solve.out.empty()) << solve.out;
    EXPECT_FALSE(fs::exists(dir_ / "calibrated.yaml"));
  }
}

TEST_F(ToolsTest, NoToolWritesOverItsInput) {
  SimulateLabPlan();
  const std::string campaign = ReadText(dir_ / "campaign.csv");
  const std::string robot = ReadText(dir_ / "nominal.yaml");
  // The case, and the same file under other names: ./campaign.csv, a hard link.
  fs::create_hard_link(dir_ / "campaign.csv", dir_ / "linked.csv");
  const std::vector<std::string> outputs = {"campaign.csv", "./campaign.csv", "linked.csv",
                                           "../" + dir_.filename().string() + "/nominal.yaml"};
  for (const std::string& out : outputs) {
    SCOPED_TRACE(out);
    const Outcome solve = Run("rmc-solve", {"campaign.csv", "--robot", "nominal.yaml", "--out-robot", out});
    EXPECT_EQ(solve.exit_code, 2) << solve.err;
    EXPECT_THAT(solve.err, HasSubstr("rmc-solve: --out-robot '" + out + "' and "));
    EXPECT_THAT(solve.err, HasSubstr("name the same file: an output must not overwrite an input"));
    EXPECT_TRUE(solve.out.empty()) << solve.out;
  }
  const Outcome truth = Run("rmc-solve", {"campaign.csv", "--robot", "nominal.yaml", "--truth", "truth.csv",
                                          "--out-robot", "truth.csv"});
  EXPECT_EQ(truth.exit_code, 2) << truth.err;
  EXPECT_THAT(truth.err, HasSubstr("and --truth 'truth.csv' name the same file"));

  // rmc-sim: the nominal robot over the robot file the plan reads.
  std::string plan = ReadText(kLabPlan);
  const std::string from = "robot: ../robots/crs_a465.yaml";
  plan.replace(plan.find(from), from.size(), "robot: nominal.yaml");
  WriteText(dir_ / "plan.yaml", plan);
  const Outcome sim = Run("rmc-sim", {"plan.yaml", "--out", "c2.csv", "--truth", "t2.csv", "--nominal-robot",
                                      "./nominal.yaml"});
  EXPECT_EQ(sim.exit_code, 2) << sim.err;
  EXPECT_THAT(sim.err, HasSubstr("rmc-sim: --nominal-robot './nominal.yaml' and the plan's robot file"));
  EXPECT_FALSE(fs::exists(dir_ / "c2.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "t2.csv"));
  const Outcome sim_plan = Run("rmc-sim", {"plan.yaml", "--out", "plan.yaml", "--truth", "t2.csv"});
  EXPECT_EQ(sim_plan.exit_code, 2) << sim_plan.err;
  EXPECT_THAT(sim_plan.err, HasSubstr("--out 'plan.yaml' and the plan 'plan.yaml' name the same file"));

  // rmc-export and rmc-design: the robot file, the plan.
  const Outcome yaml = Run("rmc-export", {"nominal.yaml", "--yaml", "./nominal.yaml"});
  EXPECT_EQ(yaml.exit_code, 2) << yaml.err;
  EXPECT_THAT(yaml.err, HasSubstr("name the same file"));
  const Outcome design = Run("rmc-design", {"plan.yaml", "--choose", "2", "--out", "plan.yaml"});
  EXPECT_EQ(design.exit_code, 2) << design.err;
  EXPECT_THAT(design.err, HasSubstr("--out 'plan.yaml' and the plan 'plan.yaml' name the same file"));

  // Every input as it was.
  EXPECT_EQ(ReadText(dir_ / "campaign.csv"), campaign);
  EXPECT_EQ(ReadText(dir_ / "nominal.yaml"), robot);
  EXPECT_EQ(ReadText(dir_ / "plan.yaml"), plan);
}

// A robot file with a length no robot has: the d_m = 1.8e308 and a double one, 1e300, which put the flange
// at inf and the Jacobian at nan before they were refused. fk and jacobian print nothing then.
TEST_F(ToolsTest, KinematicsRefusesImpossibleRobotsAndJointAngles) {
  std::string robot = ReadText(kSourceDir + "/config/robots/crs_a465.yaml");
  const std::string from = "d_m: 0.3302, a_m: 0, alpha_deg: -90";
  const std::size_t at = robot.find(from);
  ASSERT_NE(at, std::string::npos);
  const std::string line =
      std::to_string(1 + std::count(robot.begin(), robot.begin() + static_cast<long>(at), '\n'));
  for (const std::string d : {"1.8e308", "1e300"}) {
    std::string bad = robot;
    bad.replace(at, from.size(), "d_m: " + d + ", a_m: 0, alpha_deg: -90");
    WriteText(dir_ / "big.yaml", bad);
    for (const std::string command : {"fk", "jacobian"}) {
      SCOPED_TRACE(command + " with d_m = " + d);
      const Outcome kin = Run("rmc-kin", {command, "--robot", "big.yaml", "--json", "0", "0", "0", "0", "0", "0"});
      EXPECT_EQ(kin.exit_code, 2) << kin.err;
      EXPECT_EQ(kin.err.rfind("rmc-kin: big.yaml:" + line + ": joints[1].d_m: ", 0), 0u) << kin.err;
      EXPECT_TRUE(kin.out.empty()) << kin.out;
    }
  }
  // Joint angles beyond the limits and their 1 deg margin are no pose of the robot; within the margin fk says so.
  const std::string a465 = kSourceDir + "/config/robots/crs_a465.yaml";
  const Outcome beyond = Run("rmc-kin", {"fk", "--robot", a465, "--deg", "0", "0", "111.5", "0", "0", "0"});
  EXPECT_EQ(beyond.exit_code, 2) << beyond.err;
  EXPECT_EQ(beyond.err.rfind("rmc-kin: fk: q3: is 1.946", 0), 0u) << beyond.err;
  EXPECT_THAT(beyond.err, HasSubstr("(111.5 deg), beyond joint 3's limits [-110, 110] deg"));
  EXPECT_TRUE(beyond.out.empty());
  const Outcome huge = Run("rmc-kin", {"jacobian", "--robot", a465, "1.7e308", "0", "0", "0", "0", "0"});
  EXPECT_EQ(huge.exit_code, 2) << huge.err;
  EXPECT_THAT(huge.err, HasSubstr("rmc-kin: jacobian: q1: is 1.7e+308 rad, beyond joint 1's limits"));
  const Outcome margin = Run("rmc-kin", {"fk", "--robot", a465, "--deg", "--json", "0", "0", "110.5", "0", "0", "0"});
  ASSERT_EQ(margin.exit_code, 0) << margin.err;
  EXPECT_FALSE(nlohmann::json::parse(margin.out)["within_limits"].get<bool>());
}

TEST_F(ToolsTest, PlanTeachPostureBeyondTheLimitsIsBadInput) {
  const auto [plan, line] =
      LabPlanWith("teach_posture_rad: [0, 0.3, 1.2, 0, 1.0, 0]", "teach_posture_rad: [0, 0.3, 1.2, 0, 1.0, 1e18]");
  const Outcome sim = Run("rmc-sim", {plan, "--out", "campaign.csv", "--truth", "truth.csv"});
  EXPECT_EQ(sim.exit_code, 2) << sim.err;
  EXPECT_THAT(sim.err, HasSubstr(plan + ":" + std::to_string(line) +
                                 ": simulation.teach_posture_rad[6]: is 1e+18 rad (5.72958e+19 deg), beyond joint 6's"));
  EXPECT_FALSE(fs::exists(dir_ / "campaign.csv"));
}

// rmc-design: a plan of chosen placements that rmc-sim simulates, figures that agree with the table, and bad
// input refused before anything is simulated or written.
TEST_F(ToolsTest, DesignWritesAPlanOfTheChosenPlacementsThatSimulates) {
  const Outcome design = Run("rmc-design", {kLabPlan, "--choose", "4", "--camera-rolls-deg", "0,90", "--rise-steps",
                                            "10", "--out", "chosen.yaml", "--json"});
  ASSERT_EQ(design.exit_code, 0) << design.err;
  const nlohmann::json j = nlohmann::json::parse(design.out);
  // 3 placements x 2 rolls x (the line + a rise line).
  EXPECT_EQ(j["candidates"], 12);
  ASSERT_EQ(j["chosen"].size(), 4u);
  // Each pick adds information: the predicted error never grows.
  for (size_t k = 1; k < 4; ++k) {
    EXPECT_LE(j["chosen"][k]["predicted_rms_m"].get<double>(), j["chosen"][k - 1]["predicted_rms_m"].get<double>());
  }
  const Outcome sim = Run("rmc-sim", {"chosen.yaml", "--out", "c.csv", "--truth", "t.csv", "--json"});
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const nlohmann::json summary = nlohmann::json::parse(sim.out);
  ASSERT_EQ(summary["placements"].size(), 4u);
  for (size_t k = 0; k < 4; ++k) EXPECT_EQ(summary["placements"][k]["name"], j["chosen"][k]["name"]);
}

TEST_F(ToolsTest, DesignRefusesBadInputAndWritesNothing) {
  for (const std::vector<std::string>& arguments :
       std::vector<std::vector<std::string>>{{kLabPlan, "--choose", "0", "--out", "x.yaml"},
                                             {kLabPlan, "--choose", "2", "--objective", "best", "--out", "x.yaml"},
                                             {kLabPlan, "--choose", "2", "--pivot-steps", "-1", "--out", "x.yaml"},
                                             {kLabPlan, "--choose", "2", "--camera-rolls-deg", "nan", "--out", "x.yaml"},
                                             {kLabPlan, "--choose", "2", "--out", "no-such-folder/x.yaml"},
                                             {"missing.yaml", "--choose", "2", "--out", "x.yaml"}}) {
    const Outcome design = Run("rmc-design", arguments);
    EXPECT_EQ(design.exit_code, 2) << arguments[2] << " " << arguments[3] << ": " << design.err;
    EXPECT_THAT(design.err, HasSubstr("rmc-design: "));
    EXPECT_FALSE(fs::exists(dir_ / "x.yaml"));
  }
}

// Every program of rmc, wherever the build put it, answers --version with its name and the project's version and
// exit code 0, and --help with exit code 0 (docs/cli.md).
TEST_F(ToolsTest, EveryProgramAnswersVersionAndHelp) {
  int programs = 0;
  for (const fs::path& folder : {fs::path(RMC_BINARY_DIR) / "tools", fs::path(RMC_BINARY_DIR) / "daemon"}) {
    for (const fs::directory_entry& entry : fs::recursive_directory_iterator(folder)) {
      const std::string name = entry.path().filename().string();
      const bool program = entry.is_regular_file() && (name.rfind("rmc-", 0) == 0 || name == "rmcd" || name == "a465-bridge");
      if (!program || (fs::status(entry.path()).permissions() & fs::perms::owner_exec) == fs::perms::none) continue;
      ++programs;
      const std::string command = Quote(entry.path().string());
      for (const std::string& flag : {std::string("--version"), std::string("--help")}) {
        const fs::path out = dir_ / (name + flag + ".out");
        const int status = std::system((command + " " + flag + " >" + Quote(out.string()) + " 2>&1").c_str());
        ASSERT_TRUE(status != -1 && WIFEXITED(status)) << name << " " << flag;
        EXPECT_EQ(WEXITSTATUS(status), 0) << name << " " << flag << ": " << ReadText(out);
        if (flag == "--version") {
          EXPECT_EQ(ReadText(out).rfind(name + " (rmc) ", 0), 0u) << name << " --version: " << ReadText(out);
        }
      }
    }
  }
  EXPECT_GE(programs, 5) << "found too few programs under " << RMC_BINARY_DIR;
}

// ---------------------------------------------------------------------------------------------------------------
// rmc-solve checks its own answer (docs/calibration.md, "How rmc checks its answer"): the predicted accuracy in --json
// agrees with the truth of a simulation, misread graduations edited into a campaign file are named with their
// lines, and a calibration its checks do not trust is not written and exits 1.

TEST_F(ToolsTest, ChecksPredictedAccuracyAgreesWithTheTruth) {
  for (const char* seed : {"1", "2", "3"}) {
    ASSERT_EQ(Run("rmc-sim", {kSourceDir + "/config/campaigns/a465_lab_quick.yaml", "--out", "campaign.csv",
                              "--truth", "truth.csv", "--nominal-robot", "nominal.yaml", "--seed", seed})
                  .exit_code,
              0);
    const Outcome solve = Run("rmc-solve", {"campaign.csv", "--robot", "nominal.yaml", "--truth", "truth.csv",
                                            "--json", "--out-robot", "calibrated.yaml"});
    ASSERT_EQ(solve.exit_code, 0) << solve.err;
    const nlohmann::json j = nlohmann::json::parse(solve.out);
    const nlohmann::json& p = j["predicted_accuracy"];
    ASSERT_TRUE(p.is_object());
    EXPECT_EQ(p.size(), 4u);
    EXPECT_EQ(p["alignment"], "taught work frame");
    EXPECT_EQ(p["configurations"], 1000);
    const double predicted = p["calibrated"]["rms_m"];
    const double measured = j["validation"]["calibrated"]["rms_m"];
    const double nominal = j["validation"]["nominal"]["rms_m"];
    EXPECT_GT(p["calibrated"]["max_m"].get<double>(), predicted);
    EXPECT_LT(p["nominal"]["rms_m"].get<double>(), p["nominal"]["max_m"].get<double>());
    EXPECT_LE(predicted, 2.0 * measured) << "seed " << seed;
    EXPECT_GE(predicted, 0.5 * measured) << "seed " << seed;
    EXPECT_LE(measured, 1.05 * nominal) << "seed " << seed;
    EXPECT_TRUE(j["outliers"].empty());
    EXPECT_TRUE(fs::exists(dir_ / "calibrated.yaml"));
    fs::remove(dir_ / "calibrated.yaml");
  }
}

TEST_F(ToolsTest, ChecksMisreadGraduationsAreNamedWithTheirLines) {
  ASSERT_EQ(Run("rmc-sim", {kSourceDir + "/config/campaigns/a465_lab_quick.yaml", "--out", "campaign.csv", "--truth",
                            "truth.csv", "--nominal-robot", "nominal.yaml", "--seed", "4"})
                .exit_code,
            0);
  // Two ruler rows with the graduation index one too high: the third cell of a "ruler," row.
  std::vector<std::string> lines;
  {
    std::ifstream in(dir_ / "campaign.csv");
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  std::vector<int> edited;
  int rows = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].rfind("ruler,", 0) != 0 || lines[i].rfind("ruler,placement", 0) == 0) continue;
    ++rows;
    if (rows != 9 && rows != 40) continue;
    std::vector<std::string> cells;
    std::stringstream split(lines[i]);
    for (std::string cell; std::getline(split, cell, ',');) cells.push_back(cell);
    cells[3] = std::to_string(std::stoi(cells[3]) + 1);
    std::string joined;
    for (size_t c = 0; c < cells.size(); ++c) joined += (c ? "," : "") + cells[c];
    lines[i] = joined;
    edited.push_back(static_cast<int>(i) + 1);
  }
  {
    std::ofstream out(dir_ / "campaign.csv");
    for (const std::string& line : lines) out << line << "\n";
  }
  const Outcome solve = Run("rmc-solve", {"campaign.csv", "--robot", "nominal.yaml", "--truth", "truth.csv", "--json"});
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  const nlohmann::json j = nlohmann::json::parse(solve.out);
  ASSERT_EQ(j["outliers"].size(), 2u) << j["outliers"].dump();
  for (const nlohmann::json& o : j["outliers"]) {
    EXPECT_EQ(o["reason"], "graduation_misread");
    EXPECT_EQ(o["action"], "corrected");
    EXPECT_NE(std::find(edited.begin(), edited.end(), o["line"].get<int>()), edited.end()) << o.dump();
    EXPECT_GT(o["normalized_residual"].get<double>(), 10.0);
  }
  EXPECT_FALSE(j["warnings"].empty());
  EXPECT_NE(solve.err.find("WARNING"), std::string::npos);
  // The human output lists them too.
  const Outcome text = Run("rmc-solve", {"campaign.csv", "--robot", "nominal.yaml"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("graduation misread by +1, corrected"), std::string::npos) << text.out;
}

// The paper's method on the lab's own plan: 479 um nominal to 4 mm, a variance factor of 233, exit 0 before the
// checks. Its own prediction now says it is not better than nominal: exit 1 and no robot file.
TEST_F(ToolsTest, ChecksAWorseCalibrationIsNotWrittenAndExitsOne) {
  ASSERT_EQ(Run("rmc-sim", {kSourceDir + "/config/campaigns/a465_lab_16.yaml", "--out", "campaign.csv", "--truth",
                            "truth.csv", "--nominal-robot", "nominal.yaml", "--seed", "1003"})
                .exit_code,
            0);
  const Outcome solve = Run("rmc-solve", {"campaign.csv", "--robot", "nominal.yaml", "--truth", "truth.csv",
                                          "--method", "svd", "--json", "--out-robot", "calibrated.yaml"});
  EXPECT_EQ(solve.exit_code, 1) << solve.err;
  EXPECT_FALSE(fs::exists(dir_ / "calibrated.yaml"));
  const nlohmann::json j = nlohmann::json::parse(solve.out);
  EXPECT_TRUE(j["not_better_than_nominal"].get<bool>());
  EXPECT_FALSE(j["variance_test"]["passed"].get<bool>());
  EXPECT_GE(j["warnings"].size(), 2u);
  EXPECT_NE(solve.err.find("WARNING"), std::string::npos);
  // The truth agrees that it is worse.
  EXPECT_GT(j["validation"]["calibrated"]["rms_m"].get<double>(), j["validation"]["nominal"]["rms_m"].get<double>());
  const Outcome forced = Run("rmc-solve", {"campaign.csv", "--robot", "nominal.yaml", "--method", "svd",
                                           "--accept-worse", "--out-robot", "calibrated.yaml"});
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_TRUE(fs::exists(dir_ / "calibrated.yaml"));
}

}  // namespace
}  // namespace rmc

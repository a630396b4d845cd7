// Robot files: the three robots of config/robots load with the values of their tables, every model comes back
// bit-exact from RobotToYaml, every kind of bad file is refused with "FILE:LINE: KEY: problem", and saving is
// atomic.
#include "rmc/core/robot_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "rmc/core/convention_conversion.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/input_bounds.h"
#include "rmc/core/parameters.h"
#include "robot_fixtures.h"
#include "test_files.h"

namespace rmc {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr double kPi = 3.14159265358979323846;

// The loader's degree conversion (docs/formats.md): deg / 180 * pi, so multiples of 45 deg are exact.
double Deg(double deg) { return deg / 180.0 * kPi; }

std::uint64_t Bits(double value) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

// Every double bit for bit, every flag and every string.
void ExpectIdentical(const RobotModel& expected, const RobotModel& actual) {
  EXPECT_EQ(expected.name, actual.name);
  EXPECT_EQ(expected.description, actual.description);
  EXPECT_EQ(expected.convention, actual.convention);
  EXPECT_EQ(expected.sources, actual.sources);
  EXPECT_EQ(expected.base_is_parameter, actual.base_is_parameter);
  EXPECT_EQ(expected.tool_is_parameter, actual.tool_is_parameter);
  EXPECT_EQ(Bits(expected.repeatability_m), Bits(actual.repeatability_m));
  ASSERT_EQ(expected.num_joints(), actual.num_joints());
  for (int i = 0; i < expected.num_joints(); ++i) {
    EXPECT_EQ(expected.links[i].d_is_parameter, actual.links[i].d_is_parameter) << "joint " << i + 1;
    EXPECT_EQ(expected.links[i].beta_is_parameter, actual.links[i].beta_is_parameter) << "joint " << i + 1;
    EXPECT_EQ(Bits(expected.joint_limits[i].lower), Bits(actual.joint_limits[i].lower)) << "joint " << i + 1;
    EXPECT_EQ(Bits(expected.joint_limits[i].upper), Bits(actual.joint_limits[i].upper)) << "joint " << i + 1;
  }
  const std::vector<double> a = PackGeometry(expected);
  const std::vector<double> b = PackGeometry(actual);
  const std::vector<ParameterInfo> names = DescribeGeometry(expected);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(Bits(a[k]), Bits(b[k])) << names[k].name << ": " << a[k] << " became " << b[k];
  }
}

void ExpectRoundTrip(const RobotModel& model) {
  const std::string text = RobotToYaml(model);
  SCOPED_TRACE(text);
  ExpectIdentical(model, ParseRobotYaml(text, "round-trip.yaml"));
}

class RobotFileFolderTest : public testing::FolderTest {
 protected:
  RobotFileFolderTest() : FolderTest("rmc_test_robot_file_") {}
};

// ---------------------------------------------------------------------------------------------------------------
// The robots of config/robots.

TEST(RobotFileTest, LoadsCrsA465) {
  const RobotModel crs = testing::LoadConfigRobot("crs_a465");
  EXPECT_EQ(crs.name, "crs_a465");
  EXPECT_EQ(crs.convention, Convention::kStandardDH);
  ASSERT_EQ(crs.num_joints(), 6);
  EXPECT_EQ(crs.links[0].d, 0.3302);
  EXPECT_EQ(crs.links[0].alpha, -kPi / 2);
  EXPECT_EQ(crs.links[1].a, 0.3048);
  EXPECT_EQ(crs.links[1].theta_offset, -kPi / 2);
  EXPECT_EQ(crs.links[3].d, 0.3302);
  EXPECT_EQ(crs.links[3].alpha, kPi / 2);
  EXPECT_EQ(crs.links[5].d, 0.0762);
  EXPECT_EQ(crs.links[5].theta_offset, kPi);
  for (const Link& link : crs.links) {
    EXPECT_TRUE(link.d_is_parameter);
    EXPECT_FALSE(link.beta_is_parameter);
    EXPECT_EQ(link.beta, 0.0);
  }
  EXPECT_EQ(crs.joint_limits[1].lower, -kPi / 2);
  EXPECT_EQ(crs.joint_limits[1].upper, kPi / 2);
  EXPECT_EQ(crs.joint_limits[0].upper, Deg(175));
  EXPECT_EQ(crs.joint_limits[3].lower, -kPi);
  EXPECT_EQ(crs.repeatability_m, 5e-5);
  EXPECT_THAT(crs.description, ::testing::StartsWith("Thermo CRS A465 six-axis arm"));
  EXPECT_THAT(crs.sources.at("geometry"), HasSubstr("ReaK"));
  EXPECT_THAT(crs.sources.at("joint_limits"), HasSubstr("+-175"));
  EXPECT_EQ(crs.sources.count("repeatability"), 1u);
  EXPECT_EQ(crs.flange_a, 0.0);
  EXPECT_FALSE(crs.base_is_parameter);
  EXPECT_FALSE(crs.tool_is_parameter);
  EXPECT_EQ(crs.base.z, 0.0);
  EXPECT_EQ(crs.tool.yaw, 0.0);
}

TEST(RobotFileTest, LoadsPuma560) {
  const RobotModel puma = testing::LoadConfigRobot("puma560");
  ASSERT_EQ(puma.num_joints(), 6);
  EXPECT_EQ(puma.links[0].d, 0.67183);
  EXPECT_EQ(puma.links[0].alpha, kPi / 2);
  EXPECT_EQ(puma.links[1].a, 0.4318);
  EXPECT_EQ(puma.links[2].a, 0.0203);
  EXPECT_EQ(puma.links[2].d, 0.15005);
  EXPECT_EQ(puma.links[3].d, 0.4318);
  EXPECT_EQ(puma.joint_limits[1].lower, -kPi / 4);
  EXPECT_EQ(puma.joint_limits[1].upper, 1.25 * kPi);
  EXPECT_EQ(puma.joint_limits[5].upper, Deg(266));
  EXPECT_EQ(puma.repeatability_m, 1e-4);
  EXPECT_EQ(puma.description.rfind("Unimation Puma 560", 0), 0u);
}

TEST(RobotFileTest, LoadsKukaKr15_2) {
  const RobotModel kuka = testing::LoadConfigRobot("kuka_kr15_2");
  ASSERT_EQ(kuka.num_joints(), 6);
  EXPECT_EQ(kuka.links[0].d, 0.675);
  EXPECT_EQ(kuka.links[0].a, 0.3);
  EXPECT_EQ(kuka.links[2].theta_offset, -kPi / 2);
  EXPECT_EQ(kuka.links[5].d, -0.14);
  EXPECT_EQ(kuka.links[5].alpha, kPi);
  EXPECT_EQ(kuka.joint_limits[1].lower, Deg(-155));
  EXPECT_EQ(kuka.joint_limits[1].upper, Deg(35));
  EXPECT_NEAR(kuka.joint_limits[1].upper, 35 * kPi / 180, 1e-15);
  EXPECT_EQ(kuka.repeatability_m, 1e-4);
}

TEST(RobotFileTest, ConfigRobotsRoundTripExactly) {
  for (const std::string& name : testing::ConfigRobotNames()) {
    SCOPED_TRACE(name);
    ExpectRoundTrip(testing::LoadConfigRobot(name));
  }
}

TEST(RobotFileTest, WritesNominalValuesAsInTheTable) {
  const std::string text = RobotToYaml(testing::LoadConfigRobot("crs_a465"));
  EXPECT_THAT(text, HasSubstr("schema: rmc-robot/1\n"));
  EXPECT_THAT(text, HasSubstr("{theta_offset_deg: 0, d_m: 0.3302, a_m: 0, alpha_deg: -90, limits_deg: [-175, 175]}"));
  EXPECT_THAT(text, HasSubstr("theta_offset_deg: 180"));
  EXPECT_THAT(text, HasSubstr("repeatability_m: 5e-05"));
  EXPECT_THAT(text, HasSubstr("joint_limits:"));
  EXPECT_THAT(text, Not(HasSubstr("#")));
  EXPECT_THAT(text, Not(HasSubstr("_rad")));
}

// Values of a calibration, not of a table: no degree value converts back to them, so they are written in rad.
TEST(RobotFileTest, PerturbedModelsRoundTripExactly) {
  std::mt19937 rng(20240611);
  for (const std::string& name : testing::ConfigRobotNames()) {
    SCOPED_TRACE(name);
    for (int trial = 0; trial < 20; ++trial) {
      RobotModel model = testing::PerturbedModel(testing::LoadConfigRobot(name), 0.05, rng);
      model.base_is_parameter = trial % 2 == 0;
      model.tool_is_parameter = trial % 3 == 0;
      ExpectRoundTrip(model);
      ExpectRoundTrip(testing::PerturbedModel(ToModifiedDH(testing::LoadConfigRobot(name)), 0.05, rng));
    }
  }
  EXPECT_THAT(RobotToYaml(testing::PerturbedModel(testing::LoadConfigRobot("puma560"), 0.05, rng)),
              HasSubstr("alpha_rad: "));
}

TEST(RobotFileTest, HayatiModelRoundTrips) {
  std::mt19937 rng(7);
  const RobotModel hayati = ToHayati(testing::LoadConfigRobot("crs_a465"), 2);
  const std::string text = RobotToYaml(hayati);
  EXPECT_THAT(text, HasSubstr("parameterisation: hayati"));
  ExpectRoundTrip(hayati);
  ExpectRoundTrip(testing::PerturbedModel(hayati, 0.01, rng));
}

TEST(RobotFileTest, AwkwardNumbersRoundTrip) {
  RobotModel model = testing::LoadConfigRobot("puma560");
  model.links[0].theta_offset = -0.0;
  model.links[0].beta = std::numeric_limits<double>::denorm_min();
  model.links[1].d = std::nextafter(kMaxRobotLengthM, 0.0);  // the largest length a robot file holds
  model.links[1].alpha = std::nextafter(kPi / 2, 0.0);
  model.links[2].a = -std::numeric_limits<double>::min();
  model.links[3].alpha = 0.1;
  model.links[4].beta = -0.0;
  model.joint_limits[0] = {-kMaxRobotAngleRad, std::nextafter(kMaxRobotAngleRad, 0.0)};
  model.joint_limits[1] = {Deg(-45), 1.0};
  model.base.yaw = Deg(33.3);
  model.tool.x = 0.1 + 0.2;
  model.repeatability_m = 0.0;
  ExpectRoundTrip(model);
}

TEST(RobotFileTest, AwkwardStringsRoundTrip) {
  RobotModel model = testing::LoadConfigRobot("crs_a465");
  const std::vector<std::string> texts = {"a: b # c", "'single' and \"double\"", "line one\nline two", "  leading",
                                          "null", "~", "yes", "123", "-.inf", "Grad \xC2\xB0 \xE2\x80\x93 dash",
                                          "tab\there", "[not, a, list]", "{not: a map}", "trailing ", "&anchor",
                                          "*alias", "!tag", "%percent", "@at", "`tick", "- dash", "? question",
                                          "| bar", "> gt"};
  for (const std::string& text : texts) {
    SCOPED_TRACE(text);
    model.name = text;
    model.description = text;
    model.sources["geometry"] = text;
    model.sources[text] = text;
    ExpectRoundTrip(model);
    model.sources.erase(text);
  }
}

TEST(RobotFileTest, ReadsMillimetresAndRadians) {
  const RobotModel model = ParseRobotYaml(R"(schema: rmc-robot/1
name: units
convention: standard_dh
joints:
  - {theta_offset_rad: 0.25, d_mm: 330.2, a_mm: 12.5, alpha_rad: -1.5, beta_rad: 0.001, limits_rad: [-3, 3]}
  - {d_m: 0, a_m: 0.3, alpha_deg: 0, beta_deg: 0.5, limits_deg: [-90, 90]}
base: {x_mm: 100, y_m: -0.2, z_mm: 5, roll_rad: 0.1, pitch_deg: 10, yaw_deg: -90}
tool: {z_mm: 50, identify: yes}
repeatability_mm: 0.05
sources: {geometry: test, joint_limits: test}
)",
                                          "units.yaml");
  EXPECT_EQ(model.links[0].theta_offset, 0.25);
  EXPECT_DOUBLE_EQ(model.links[0].d, 0.3302);
  EXPECT_EQ(model.links[0].a, 0.0125);
  EXPECT_EQ(model.links[0].alpha, -1.5);
  EXPECT_EQ(model.links[0].beta, 0.001);
  EXPECT_EQ(model.joint_limits[0].lower, -3.0);
  EXPECT_EQ(model.links[1].beta, Deg(0.5));
  EXPECT_TRUE(model.links[1].d_is_parameter);  // beta is a constant of a DH row, not a parameter
  EXPECT_FALSE(model.links[1].beta_is_parameter);
  EXPECT_EQ(model.base.x, 0.1);
  EXPECT_EQ(model.base.y, -0.2);
  EXPECT_EQ(model.base.z, 0.005);
  EXPECT_EQ(model.base.roll, 0.1);
  EXPECT_EQ(model.base.pitch, Deg(10));
  EXPECT_EQ(model.base.yaw, -kPi / 2);
  EXPECT_FALSE(model.base_is_parameter);
  EXPECT_EQ(model.tool.z, 0.05);
  EXPECT_EQ(model.tool.x, 0.0);
  EXPECT_TRUE(model.tool_is_parameter);
  EXPECT_DOUBLE_EQ(model.repeatability_m, 5e-5);
  ExpectRoundTrip(model);
}

TEST(RobotFileTest, ReadsModifiedDhWithFlangeAndHayatiRow) {
  const RobotModel model = ParseRobotYaml(R"(schema: rmc-robot/1
name: mdh
description: a modified-DH test chain
convention: modified_dh
joints:
  - {d_m: 0.3, a_m: 0, alpha_deg: 0, limits_deg: [-170, 170]}
  - {d_m: 0, a_m: 0, alpha_deg: -90, limits_deg: [-90, 90]}
  - {a_mm: 300, alpha_deg: 0, beta_deg: 0.5, parameterisation: hayati, limits_rad: [-1.5, 1.5]}
  - {d_m: 0.2, a_m: 0.02, alpha_deg: 90, parameterisation: dh, limits_deg: [-180, 180]}
flange: {a_m: 0.1, alpha_deg: 90}
base: {x_mm: 10, yaw_deg: 90, identify: true}
repeatability_m: 2e-05
sources: {geometry: g, joint_limits: l, repeatability: r}
)",
                                          "mdh.yaml");
  EXPECT_EQ(model.convention, Convention::kModifiedDH);
  ASSERT_EQ(model.num_joints(), 4);
  EXPECT_EQ(model.links[2].d, 0.0);
  EXPECT_EQ(model.links[2].a, 0.3);
  EXPECT_EQ(model.links[2].beta, Deg(0.5));
  EXPECT_FALSE(model.links[2].d_is_parameter);
  EXPECT_TRUE(model.links[2].beta_is_parameter);
  EXPECT_TRUE(model.links[3].d_is_parameter);
  EXPECT_FALSE(model.links[3].beta_is_parameter);
  EXPECT_EQ(model.flange_a, 0.1);
  EXPECT_EQ(model.flange_alpha, kPi / 2);
  EXPECT_EQ(model.base.x, 0.01);
  EXPECT_EQ(model.base.yaw, kPi / 2);
  EXPECT_TRUE(model.base_is_parameter);
  EXPECT_FALSE(model.tool_is_parameter);
  EXPECT_EQ(model.sources.size(), 3u);
  EXPECT_EQ(model.description, "a modified-DH test chain");
  ExpectRoundTrip(model);
}

TEST(RobotFileTest, ParseErrorsNameTheSourceName) {
  try {
    ParseRobotYaml("schema: rmc-robot/1\nname: x\nconvention: sideways\n", "from-the-wire");
    FAIL() << "no error";
  } catch (const RobotFileError& error) {
    EXPECT_THAT(error.what(), HasSubstr("from-the-wire:3: convention: "));
  }
}

TEST(RobotFileTest, RobotToYamlRefusesModelsItCannotWrite) {
  RobotModel invalid = testing::LoadConfigRobot("puma560");
  invalid.links[2].a = std::nan("");
  EXPECT_THROW(RobotToYaml(invalid), std::invalid_argument);

  // A Hayati link turned into modified DH: the next link then identifies both d and beta, and a row says only
  // "dh" or "hayati".
  const RobotModel mdh = ToModifiedDH(ToHayati(testing::LoadConfigRobot("crs_a465"), 2));
  try {
    RobotToYaml(mdh);
    FAIL() << "no error";
  } catch (const std::invalid_argument& error) {
    EXPECT_THAT(error.what(), HasSubstr("joint 2 identifies neither d nor beta"));
  }

  RobotModel unsourced = testing::LoadConfigRobot("puma560");
  unsourced.sources.erase("joint_limits");
  try {
    RobotToYaml(unsourced);
    FAIL() << "no error";
  } catch (const std::invalid_argument& error) {
    EXPECT_THAT(error.what(), HasSubstr("sources.joint_limits: missing"));
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Saving.

using RobotFileSaveTest = RobotFileFolderTest;

TEST_F(RobotFileSaveTest, SavedFileLoadsAsTheSameModel) {
  std::mt19937 rng(3);
  const RobotModel model = testing::PerturbedModel(testing::LoadConfigRobot("kuka_kr15_2"), 0.01, rng);
  const std::string path = (folder_ / "robot.yaml").string();
  SaveRobotFile(model, path);
  ExpectIdentical(model, LoadRobotFile(path));
  EXPECT_EQ(FolderEntries(), std::vector<std::string>{"robot.yaml"});
}

TEST_F(RobotFileSaveTest, ReplacesAnExistingFile) {
  const std::string path = Write("robot.yaml", "old content\n");
  const RobotModel model = testing::LoadConfigRobot("puma560");
  SaveRobotFile(model, path);
  ExpectIdentical(model, LoadRobotFile(path));
  EXPECT_EQ(FolderEntries(), std::vector<std::string>{"robot.yaml"});
}

TEST_F(RobotFileSaveTest, MissingFolderThrowsAndLeavesNothing) {
  const fs::path missing = folder_ / "no-such-folder";
  const std::string path = (missing / "robot.yaml").string();
  try {
    SaveRobotFile(testing::LoadConfigRobot("puma560"), path);
    FAIL() << "no error";
  } catch (const std::runtime_error& error) {
    EXPECT_THAT(error.what(), HasSubstr(path));
  }
  EXPECT_FALSE(fs::exists(missing));
  EXPECT_TRUE(FolderEntries().empty());
}

// The rename fails (the target is a folder) after the temporary file is complete: it must not stay behind.
TEST_F(RobotFileSaveTest, FailedRenameLeavesNoTemporaryFile) {
  const fs::path target = folder_ / "robot.yaml";
  fs::create_directory(target);
  EXPECT_THROW(SaveRobotFile(testing::LoadConfigRobot("puma560"), target.string()), std::runtime_error);
  EXPECT_EQ(FolderEntries(), std::vector<std::string>{"robot.yaml"});
  EXPECT_TRUE(fs::is_directory(target));
}

TEST_F(RobotFileSaveTest, InvalidModelKeepsTheOldFile) {
  const std::string path = Write("robot.yaml", "old content\n");
  RobotModel model = testing::LoadConfigRobot("puma560");
  model.repeatability_m = -1.0;
  try {
    SaveRobotFile(model, path);
    FAIL() << "no error";
  } catch (const std::runtime_error& error) {
    EXPECT_THAT(error.what(), HasSubstr(path));
    EXPECT_THAT(error.what(), HasSubstr("repeatability"));
  }
  std::ifstream in(path);
  std::stringstream content;
  content << in.rdbuf();
  EXPECT_EQ(content.str(), "old content\n");
  EXPECT_EQ(FolderEntries(), std::vector<std::string>{"robot.yaml"});
}

// ---------------------------------------------------------------------------------------------------------------
// Bad files. Each starts from this valid file with one line changed, so the line numbers of the messages are
// those shown here.

const std::vector<std::string> kValidLines = {
    "schema: rmc-robot/1",                                                // 1
    "name: bad",                                                          // 2
    "convention: standard_dh",                                            // 3
    "joints:",                                                            // 4
    "  - {d_m: 0.3, a_m: 0, alpha_deg: -90, limits_deg: [-170, 170]}",    // 5
    "  - {d_m: 0, a_m: 0.3, alpha_deg: 0, limits_deg: [-90, 90]}",        // 6
    "repeatability_m: 0.0001",                                            // 7
    "sources:",                                                           // 8
    "  geometry: test",                                                   // 9
    "  joint_limits: test",                                               // 10
};

std::string Join(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  return text;
}

// The valid file with line `number` (1-based) replaced; an empty replacement removes the line.
std::string WithLine(int number, const std::string& replacement) {
  std::vector<std::string> lines = kValidLines;
  if (replacement.empty()) {
    lines.erase(lines.begin() + (number - 1));
  } else {
    lines[number - 1] = replacement;
  }
  return Join(lines);
}

// The valid file with a line inserted before line `number` (number = 11 appends).
std::string WithInserted(int number, const std::string& line) {
  std::vector<std::string> lines = kValidLines;
  lines.insert(lines.begin() + (number - 1), line);
  return Join(lines);
}

std::string Row2(const std::string& inside) { return "  - {" + inside + "}"; }

class RobotFileErrorTest : public RobotFileFolderTest {
 protected:
  // The message of loading `text` from the file bad.yaml.
  std::string LoadError(const std::string& text) {
    const std::string path = Write("bad.yaml", text);
    try {
      LoadRobotFile(path);
    } catch (const RobotFileError& error) {
      return error.what();
    }
    return "(no error)";
  }
};

TEST_F(RobotFileErrorTest, ValidStartingPointLoads) {
  EXPECT_EQ(LoadError(Join(kValidLines)), "(no error)");
  EXPECT_EQ(LoadError(WithLine(6, Row2("a_m: 0.3, alpha_deg: 0, parameterisation: hayati, limits_deg: [-9, 9]"))),
            "(no error)");
}

TEST_F(RobotFileErrorTest, MissingFile) {
  try {
    LoadRobotFile((folder_ / "absent.yaml").string());
    FAIL() << "no error";
  } catch (const RobotFileError& error) {
    EXPECT_THAT(error.what(), HasSubstr("absent.yaml:1: (file): cannot be opened: No such file or directory"));
  }
}

TEST_F(RobotFileErrorTest, FolderInsteadOfFile) {
  fs::create_directory(folder_ / "robots.yaml");
  try {
    LoadRobotFile((folder_ / "robots.yaml").string());
    FAIL() << "no error";
  } catch (const RobotFileError& error) {
    EXPECT_THAT(error.what(), HasSubstr("robots.yaml:1: (file): is a directory"));
  }
}

TEST_F(RobotFileErrorTest, YamlSyntaxError) {
  EXPECT_THAT(LoadError(WithLine(2, "name: a: b")), HasSubstr("bad.yaml:2: (syntax): not valid YAML"));
}

TEST_F(RobotFileErrorTest, UnclosedFlowMap) {
  EXPECT_THAT(LoadError(WithLine(6, "  - {d_m: 0, a_m: 0.3, alpha_deg: 0, limits_deg: [-90, 90]")),
              HasSubstr("bad.yaml:7: (syntax): not valid YAML: end of map flow not found"));
}

TEST_F(RobotFileErrorTest, EmptyFile) {
  EXPECT_THAT(LoadError(""), HasSubstr("bad.yaml:1: (file): is empty"));
  EXPECT_THAT(LoadError("# only a comment\n\n"), HasSubstr("bad.yaml:1: (file): is empty"));
}

TEST_F(RobotFileErrorTest, NotAMap) {
  EXPECT_THAT(LoadError("- schema\n- name\n"), HasSubstr("bad.yaml:1: (file): must be a map"));
  EXPECT_THAT(LoadError("just words\n"), HasSubstr("bad.yaml:1: (file): must be a map"));
}

TEST_F(RobotFileErrorTest, TwoDocuments) {
  EXPECT_THAT(LoadError(WithInserted(11, "---\nschema: rmc-robot/1")),
              HasSubstr("bad.yaml:11: (file): holds more than one YAML document"));
}

// yaml-cpp 0.7's LoadAll never returns on these (jbeder/yaml-cpp#1040); the loader must not use it.
TEST_F(RobotFileErrorTest, StrayCommaBeforeTheFile) {
  EXPECT_THAT(LoadError(",\n"), HasSubstr("bad.yaml:1: (syntax): not valid YAML: unexpected ','"));
  EXPECT_THAT(LoadError("\n\n," + Join(kValidLines)),
              HasSubstr("bad.yaml:3: (syntax): not valid YAML: unexpected ','"));
  EXPECT_THAT(LoadError("[1, 2]\n,\n"), HasSubstr("bad.yaml:2: (syntax): not valid YAML: unexpected ','"));
}

TEST_F(RobotFileErrorTest, MissingSchema) {
  EXPECT_THAT(LoadError(WithLine(1, "")), HasSubstr("bad.yaml:1: schema: missing"));
}

TEST_F(RobotFileErrorTest, WrongSchema) {
  EXPECT_THAT(LoadError(WithLine(1, "schema: rmc-robot/2")), HasSubstr("bad.yaml:1: schema: is 'rmc-robot/2'"));
  EXPECT_THAT(LoadError(WithLine(1, "schema: [rmc-robot/1]")), HasSubstr("bad.yaml:1: schema: must be a string"));
}

TEST_F(RobotFileErrorTest, MissingName) {
  EXPECT_THAT(LoadError(WithLine(2, "")), HasSubstr("bad.yaml:1: name: missing"));
  EXPECT_THAT(LoadError(WithLine(2, "name: ''")), HasSubstr("bad.yaml:2: name: must not be empty"));
  EXPECT_THAT(LoadError(WithLine(2, "name:")), HasSubstr("bad.yaml:2: name: must be a string, got nothing"));
}

TEST_F(RobotFileErrorTest, MissingConvention) {
  EXPECT_THAT(LoadError(WithLine(3, "")), HasSubstr("bad.yaml:1: convention: missing"));
}

TEST_F(RobotFileErrorTest, UnknownConvention) {
  EXPECT_THAT(LoadError(WithLine(3, "convention: craig")),
              HasSubstr("bad.yaml:3: convention: is 'craig'; expected standard_dh or modified_dh"));
}

TEST_F(RobotFileErrorTest, MissingRowKey) {
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: 0, alpha_deg: 0, limits_deg: [-90, 90]"))),
              HasSubstr("bad.yaml:6: joints[2].a_m: missing; give a_m or a_mm"));
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: 0, a_m: 0.3, limits_deg: [-90, 90]"))),
              HasSubstr("bad.yaml:6: joints[2].alpha_deg: missing; give alpha_deg or alpha_rad"));
}

TEST_F(RobotFileErrorTest, MissingDInDhRow) {
  EXPECT_THAT(LoadError(WithLine(6, Row2("a_m: 0.3, alpha_deg: 0, limits_deg: [-90, 90]"))),
              HasSubstr("bad.yaml:6: joints[2].d_m: missing; give d_m or d_mm (only a 'parameterisation: hayati'"));
}

TEST_F(RobotFileErrorTest, MissingLimits) {
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: 0, a_m: 0.3, alpha_deg: 0"))),
              HasSubstr("bad.yaml:6: joints[2].limits_deg: missing"));
}

TEST_F(RobotFileErrorTest, MissingRepeatability) {
  EXPECT_THAT(LoadError(WithLine(7, "")), HasSubstr("bad.yaml:1: repeatability_m: missing"));
}

TEST_F(RobotFileErrorTest, MissingSources) {
  EXPECT_THAT(LoadError(Join({kValidLines.begin(), kValidLines.begin() + 7})),
              HasSubstr("bad.yaml:1: sources: missing"));
  EXPECT_THAT(LoadError(WithLine(10, "")), HasSubstr("bad.yaml:8: sources.joint_limits: missing"));
  EXPECT_THAT(LoadError(WithLine(9, "")), HasSubstr("bad.yaml:8: sources.geometry: missing"));
}

TEST_F(RobotFileErrorTest, SourceNotAString) {
  EXPECT_THAT(LoadError(WithLine(9, "  geometry: [a, b]")),
              HasSubstr("bad.yaml:9: sources.geometry: must be a string, got a list"));
  EXPECT_THAT(LoadError(WithLine(9, "  geometry:")), HasSubstr("bad.yaml:9: sources.geometry: must be a string"));
  EXPECT_THAT(LoadError(Join({kValidLines.begin(), kValidLines.begin() + 7}) + "sources: everywhere\n"),
              HasSubstr("bad.yaml:8: sources: must be a map of keys, got 'everywhere'"));
}

TEST_F(RobotFileErrorTest, LimitsWithThreeNumbers) {
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: 0, a_m: 0.3, alpha_deg: 0, limits_deg: [-90, 0, 90]"))),
              HasSubstr("bad.yaml:6: joints[2].limits_deg: must be [lower, upper], got a list of 3"));
}

TEST_F(RobotFileErrorTest, LimitsNotAList) {
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: 0, a_m: 0.3, alpha_deg: 0, limits_deg: 90"))),
              HasSubstr("bad.yaml:6: joints[2].limits_deg: must be [lower, upper], got '90'"));
}

TEST_F(RobotFileErrorTest, LimitNotANumber) {
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: 0, a_m: 0.3, alpha_deg: 0, limits_deg: [-90, ninety]"))),
              HasSubstr("bad.yaml:6: joints[2].limits_deg: must be a number, got 'ninety'"));
}

TEST_F(RobotFileErrorTest, ZeroJoints) {
  EXPECT_THAT(LoadError(WithLine(5, "") /* one row left */), HasSubstr("(no error)"));
  std::vector<std::string> lines = kValidLines;
  lines.erase(lines.begin() + 3, lines.begin() + 6);
  lines.insert(lines.begin() + 3, "joints: []");
  EXPECT_THAT(LoadError(Join(lines)), HasSubstr("bad.yaml:4: joints: has 0 rows; rmc supports 1 to 8 joints"));
}

TEST_F(RobotFileErrorTest, NineJoints) {
  std::vector<std::string> lines = kValidLines;
  lines.insert(lines.begin() + 5, 7, kValidLines[4]);
  EXPECT_THAT(LoadError(Join(lines)), HasSubstr("bad.yaml:4: joints: has 9 rows; rmc supports 1 to 8 joints"));
}

TEST_F(RobotFileErrorTest, JointsNotAList) {
  EXPECT_THAT(LoadError(Join({kValidLines[0], kValidLines[1], kValidLines[2], "joints: {d_m: 0}", kValidLines[6],
                              kValidLines[7], kValidLines[8], kValidLines[9]})),
              HasSubstr("bad.yaml:4: joints: must be a list of joint rows, got a map"));
}

TEST_F(RobotFileErrorTest, RowNotAMap) {
  EXPECT_THAT(LoadError(WithLine(6, "  - 0.3")), HasSubstr("bad.yaml:6: joints[2]: must be a map of keys, got '0.3'"));
}

TEST_F(RobotFileErrorTest, WordWhereNumber) {
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: 0, a_m: 0.3, alpha_deg: abc, limits_deg: [-90, 90]"))),
              HasSubstr("bad.yaml:6: joints[2].alpha_deg: must be a number, got 'abc'"));
  EXPECT_THAT(LoadError(WithLine(7, "repeatability_m: 0.1mm")),
              HasSubstr("bad.yaml:7: repeatability_m: must be a number, got '0.1mm'"));
}

TEST_F(RobotFileErrorTest, MapWhereNumber) {
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: 0, a_m: {value: 0.3}, alpha_deg: 0, limits_deg: [-90, 90]"))),
              HasSubstr("bad.yaml:6: joints[2].a_m: must be a number, got a map"));
}

TEST_F(RobotFileErrorTest, ListWhereNumber) {
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: [0], a_m: 0.3, alpha_deg: 0, limits_deg: [-90, 90]"))),
              HasSubstr("bad.yaml:6: joints[2].d_m: must be a number, got a list"));
}

TEST_F(RobotFileErrorTest, NothingWhereNumber) {
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: , a_m: 0.3, alpha_deg: 0, limits_deg: [-90, 90]"))),
              HasSubstr("bad.yaml:6: joints[2].d_m: must be a number, got nothing"));
}

TEST_F(RobotFileErrorTest, NotANumberValues) {
  for (const char* nan : {".nan", ".NaN", "nan"}) {
    SCOPED_TRACE(nan);
    EXPECT_THAT(LoadError(WithLine(6, Row2(std::string("d_m: 0, a_m: 0.3, alpha_deg: ") + nan +
                                           ", limits_deg: [-90, 90]"))),
                HasSubstr("bad.yaml:6: joints[2].alpha_deg: must be a finite number"));
  }
}

TEST_F(RobotFileErrorTest, InfiniteValues) {
  for (const char* inf : {".inf", "-.inf", "+.Inf", "inf", "1e999"}) {
    SCOPED_TRACE(inf);
    EXPECT_THAT(LoadError(WithLine(6, Row2(std::string("d_m: 0, a_m: 0.3, alpha_deg: 0, limits_deg: [-90, ") + inf +
                                           "]"))),
                HasSubstr("bad.yaml:6: joints[2].limits_deg: "));
  }
  EXPECT_THAT(LoadError(WithLine(7, "repeatability_m: .inf")),
              HasSubstr("bad.yaml:7: repeatability_m: must be a finite number, got '.inf'"));
}

// Physical bounds (input_bounds.h): values no robot has are refused at their line, so that forward kinematics never
// sees them. The issue's d_m = 1.8e308 is beyond a double; 1e300 is a double, and a flange at inf.
TEST_F(RobotFileErrorTest, LengthsBeyondThePhysicalBound) {
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: 1.8e308, a_m: 0.3, alpha_deg: 0, limits_deg: [-90, 90]"))),
              HasSubstr("bad.yaml:6: joints[2].d_m: is out of the range of a double"));
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: 1e300, a_m: 0.3, alpha_deg: 0, limits_deg: [-90, 90]"))),
              HasSubstr("bad.yaml:6: joints[2].d_m: is '1e300', beyond the physical bound of +-10 m"));
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: 0, a_mm: -10000.001, alpha_deg: 0, limits_deg: [-90, 90]"))),
              HasSubstr("bad.yaml:6: joints[2].a_mm: is '-10000.001', beyond the physical bound of +-10 m"));
  // Exactly at the bound is a value, however unusual.
  EXPECT_EQ(LoadError(WithLine(6, Row2("d_m: 0, a_mm: -10000, alpha_deg: 0, limits_deg: [-90, 90]"))), "(no error)");
  EXPECT_THAT(LoadError(WithInserted(11, "tool: {z_m: 11}")),
              HasSubstr("bad.yaml:11: tool.z_m: is '11', beyond the physical bound of +-10 m"));
  // The base may stand metres from the world's origin, but not 100 m.
  EXPECT_EQ(LoadError(WithInserted(11, "base: {x_m: 25}")), "(no error)");
  EXPECT_THAT(LoadError(WithInserted(11, "base: {x_m: 101}")),
              HasSubstr("bad.yaml:11: base.x_m: is '101', beyond the physical bound of +-100 m"));
  EXPECT_THAT(LoadError(WithLine(7, "repeatability_m: 20")),
              HasSubstr("bad.yaml:7: repeatability_m: is '20', beyond the physical bound of +-10 m"));
}

TEST_F(RobotFileErrorTest, AnglesBeyondThePhysicalBound) {
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: 0, a_m: 0.3, alpha_rad: 1e300, limits_deg: [-90, 90]"))),
              HasSubstr("bad.yaml:6: joints[2].alpha_rad: is '1e300', beyond the physical bound of +-1440 deg (4 "
                        "turns)"));
  EXPECT_THAT(LoadError(WithLine(6, Row2("theta_offset_deg: 1441, d_m: 0, a_m: 0.3, alpha_deg: 0, "
                                         "limits_deg: [-90, 90]"))),
              HasSubstr("bad.yaml:6: joints[2].theta_offset_deg: is '1441', beyond the physical bound"));
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: 0, a_m: 0.3, alpha_deg: 0, limits_deg: [-90, 1e6]"))),
              HasSubstr("bad.yaml:6: joints[2].limits_deg: must lie within the physical bound of +-1440 deg"));
  EXPECT_EQ(LoadError(WithLine(6, Row2("d_m: 0, a_m: 0.3, alpha_deg: 0, limits_deg: [-720, 1440]"))), "(no error)");
  EXPECT_THAT(LoadError(WithInserted(11, "tool: {yaw_rad: -30}")),
              HasSubstr("bad.yaml:11: tool.yaw_rad: is '-30', beyond the physical bound"));
}

// What the bounds are for: the largest robot a file holds still has finite forward kinematics at its limits.
TEST_F(RobotFileErrorTest, TheLargestRobotAFileHoldsHasFiniteKinematics) {
  std::vector<std::string> lines = kValidLines;
  lines[4] = Row2("theta_offset_deg: 1440, d_m: 10, a_m: -10, alpha_deg: 1440, beta_deg: -1440, "
                  "limits_deg: [-1440, 1440]");
  lines[5] = lines[4];
  lines.push_back("base: {x_m: 100, y_m: -100, z_m: 100, roll_deg: 1440, pitch_deg: 1440, yaw_deg: 1440}");
  lines.push_back("tool: {x_m: 10, y_m: 10, z_m: -10, roll_deg: 1440, pitch_deg: 1440, yaw_deg: 1440}");
  const RobotModel model = LoadRobotFile(Write("large.yaml", Join(lines)));
  const Kinematics fk(model);
  for (double q : {-kMaxRobotAngleRad - kJointLimitMarginRad, 0.0, kMaxRobotAngleRad + kJointLimitMarginRad}) {
    const double angles[] = {q, -q};
    const Frame<double> tool = fk.Tool(angles);
    EXPECT_TRUE(tool.p.allFinite() && tool.R.allFinite()) << q;
    // Every length adds at most itself: 100 m * sqrt(3) of base and 2 * sqrt(2) * 10 m of links and 10 * sqrt(3) m of tool.
    EXPECT_LT(tool.p.norm(), 100.0 * std::sqrt(3.0) + 2 * std::sqrt(2.0) * 10.0 + 10.0 * std::sqrt(3.0) + 1e-9) << q;
  }
}

TEST_F(RobotFileErrorTest, UnknownParameterisation) {
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: 0, a_m: 0.3, alpha_deg: 0, parameterisation: gdh, "
                                         "limits_deg: [-9, 9]"))),
              HasSubstr("bad.yaml:6: joints[2].parameterisation: is 'gdh'; expected dh or hayati"));
}

TEST_F(RobotFileErrorTest, LowerLimitNotBelowUpper) {
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: 0, a_m: 0.3, alpha_deg: 0, limits_deg: [90, 90]"))),
              HasSubstr("bad.yaml:6: joints[2].limits_deg: lower limit must be below upper"));
  EXPECT_THAT(LoadError(WithLine(5, "  - {d_m: 0.3, a_m: 0, alpha_deg: -90, limits_rad: [1, -1]}")),
              HasSubstr("bad.yaml:5: joints[1].limits_rad: lower limit must be below upper"));
}

TEST_F(RobotFileErrorTest, FlangeInStandardDh) {
  EXPECT_THAT(LoadError(WithInserted(7, "flange: {a_m: 0.1, alpha_deg: 0}")),
              HasSubstr("bad.yaml:7: flange: only a modified_dh chain has a flange entry"));
}

TEST_F(RobotFileErrorTest, UnknownKeys) {
  EXPECT_THAT(LoadError(WithLine(7, "repeatibility_m: 0.0001")),
              HasSubstr("bad.yaml:7: repeatibility_m: unknown key; expected one of schema, name"));
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: 0, a_m: 0.3, alpha_dg: 0, limits_deg: [-90, 90]"))),
              HasSubstr("bad.yaml:6: joints[2].alpha_dg: unknown key; expected one of theta_offset_deg"));
  EXPECT_THAT(LoadError(WithInserted(11, "tool: {z_m: 0.1, identfy: true}")),
              HasSubstr("bad.yaml:11: tool.identfy: unknown key"));
  EXPECT_THAT(LoadError(WithInserted(11, "  repeatability: test\n  fixme:")),
              HasSubstr("bad.yaml:12: sources.fixme: must be a string, got nothing"));
}

TEST_F(RobotFileErrorTest, KeyWithoutUnit) {
  EXPECT_THAT(LoadError(WithLine(6, Row2("d: 0, a_m: 0.3, alpha_deg: 0, limits_deg: [-90, 90]"))),
              HasSubstr("bad.yaml:6: joints[2].d: the key must name the unit: d_m, d_mm"));
  EXPECT_THAT(LoadError(WithInserted(11, "base: {yaw: 90}")),
              HasSubstr("bad.yaml:11: base.yaw: the key must name the unit: yaw_deg, yaw_rad"));
}

TEST_F(RobotFileErrorTest, BothUnits) {
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: 0, d_mm: 0, a_m: 0.3, alpha_deg: 0, limits_deg: [-90, 90]"))),
              HasSubstr("bad.yaml:6: joints[2].d_mm: give either d_m or d_mm, not both"));
  EXPECT_THAT(LoadError(WithInserted(8, "repeatability_mm: 0.1")),
              HasSubstr("bad.yaml:8: repeatability_mm: give either repeatability_m or repeatability_mm, not both"));
}

TEST_F(RobotFileErrorTest, DuplicateKey) {
  EXPECT_THAT(LoadError(WithInserted(3, "name: twice")), HasSubstr("bad.yaml:3: name: appears twice"));
  EXPECT_THAT(LoadError(WithLine(6, Row2("d_m: 0, a_m: 0.3, a_m: 0.4, alpha_deg: 0, limits_deg: [-90, 90]"))),
              HasSubstr("bad.yaml:6: joints[2].a_m: appears twice"));
}

TEST_F(RobotFileErrorTest, NegativeRepeatability) {
  EXPECT_THAT(LoadError(WithLine(7, "repeatability_mm: -0.05")),
              HasSubstr("bad.yaml:7: repeatability_mm: must not be negative"));
}

TEST_F(RobotFileErrorTest, IdentifyNotABool) {
  EXPECT_THAT(LoadError(WithInserted(11, "base: {z_m: 0.5, identify: maybe}")),
              HasSubstr("bad.yaml:11: base.identify: must be true or false, got 'maybe'"));
}

// Whatever a damaged file holds, loading it gives a model or a RobotFileError in the promised form, never a
// crash, a hang or another exception.
TEST(RobotFileFuzzTest, DamagedFilesGiveModelOrMessage) {
  std::vector<std::string> seeds;
  for (const std::string& name : testing::ConfigRobotNames()) {
    std::ifstream in(std::string(RMC_SOURCE_DIR) + "/config/robots/" + name + ".yaml", std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    seeds.push_back(text.str());
  }
  const std::string alphabet = "{}[],:-#&*!|>'\"%@`? \n\t0123456789.eE+_adnif~";
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 2000; ++trial) {
    std::string text = seeds[trial % seeds.size()];
    for (int edit = 0; edit < 1 + trial % 4; ++edit) {
      const std::size_t at = rng() % text.size();
      const char c = alphabet[rng() % alphabet.size()];
      switch (rng() % 3) {
        case 0: text[at] = c; break;
        case 1: text.erase(at, 1 + rng() % 5); break;
        default: text.insert(at, 1, c); break;
      }
      if (text.empty()) text = "x";
    }
    try {
      ParseRobotYaml(text, "damaged.yaml");
    } catch (const RobotFileError& error) {
      EXPECT_THAT(error.what(), ::testing::MatchesRegex("damaged\\.yaml:[0-9]+: .+: .+")) << text;
    }
  }
}

TEST_F(RobotFileErrorTest, TransformNotAMap) {
  EXPECT_THAT(LoadError(WithInserted(11, "tool: 0.1")), HasSubstr("bad.yaml:11: tool: must be a map of keys"));
}

}  // namespace
}  // namespace rmc

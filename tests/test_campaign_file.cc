// Campaign and truth files: every double comes back bit-exact, every kind of bad file is refused with
// "FILE:LINE: FIELD: problem", a truncated file is always recognised as one, and saving is atomic.
#include "rmc/core/campaign_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "campaign_fixtures.h"
#include "rmc/core/campaign_plan.h"
#include "rmc/core/campaign_simulation.h"
#include "rmc/core/deviations.h"
#include "robot_fixtures.h"
#include "test_files.h"

namespace rmc {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr double kPi = 3.14159265358979323846;

std::uint64_t Bits(double value) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

// Bit for bit, so that -0.0 and 0.0 differ and a last-digit change shows.
#define EXPECT_SAME_DOUBLE(a, b) EXPECT_EQ(Bits(a), Bits(b)) << #a << " = " << (a) << " became " << (b)

template <std::size_t N>
void ExpectSame(const std::array<double, N>& expected, const std::array<double, N>& actual, const std::string& what) {
  for (std::size_t i = 0; i < N; ++i) {
    EXPECT_EQ(Bits(expected[i]), Bits(actual[i])) << what << "[" << i << "]: " << expected[i] << " became " << actual[i];
  }
}

void ExpectSame(const RigidTransformParameters& a, const RigidTransformParameters& b, const std::string& what) {
  ExpectSame(std::array<double, 6>{a.x, a.y, a.z, a.roll, a.pitch, a.yaw},
             std::array<double, 6>{b.x, b.y, b.z, b.roll, b.pitch, b.yaw}, what);
}

void ExpectIdentical(const Campaign& expected, const Campaign& actual) {
  EXPECT_EQ(expected.robot_name, actual.robot_name);
  EXPECT_SAME_DOUBLE(expected.noise.offset_xy_m, actual.noise.offset_xy_m);
  EXPECT_SAME_DOUBLE(expected.noise.offset_z_m, actual.noise.offset_z_m);
  EXPECT_SAME_DOUBLE(expected.noise.absolute_position_m, actual.noise.absolute_position_m);
  EXPECT_SAME_DOUBLE(expected.noise.absolute_orientation_rad, actual.noise.absolute_orientation_rad);
  EXPECT_SAME_DOUBLE(expected.noise.joint_repeatability_rad, actual.noise.joint_repeatability_rad);
  ASSERT_EQ(expected.placements.size(), actual.placements.size());
  for (std::size_t p = 0; p < expected.placements.size(); ++p) {
    const RulerPlacement& e = expected.placements[p];
    const RulerPlacement& a = actual.placements[p];
    const std::string what = "placement " + std::to_string(p + 1);
    EXPECT_EQ(e.name, a.name) << what;
    ExpectSame(e.nominal_pose, a.nominal_pose, what + " pose");
    EXPECT_SAME_DOUBLE(e.pitch_m, a.pitch_m);
    EXPECT_EQ(e.steps, a.steps) << what;
    ExpectSame(e.step_m, a.step_m, what + " step_m");
    EXPECT_SAME_DOUBLE(e.standoff_m, a.standoff_m);
    EXPECT_SAME_DOUBLE(e.camera_roll_rad, a.camera_roll_rad);
    EXPECT_SAME_DOUBLE(e.camera_tilt_y_rad, a.camera_tilt_y_rad);
    EXPECT_SAME_DOUBLE(e.camera_tilt_x_rad, a.camera_tilt_x_rad);
    EXPECT_EQ(e.pivot_step, a.pivot_step) << what;
    ASSERT_EQ(e.pivot_turns_rad.size(), a.pivot_turns_rad.size()) << what;
    for (std::size_t k = 0; k < e.pivot_turns_rad.size(); ++k) {
      ExpectSame(e.pivot_turns_rad[k], a.pivot_turns_rad[k], what + " turn " + std::to_string(k + 1));
    }
  }
  ASSERT_EQ(expected.ruler.size(), actual.ruler.size());
  for (std::size_t i = 0; i < expected.ruler.size(); ++i) {
    const RulerObservation& e = expected.ruler[i];
    const RulerObservation& a = actual.ruler[i];
    const std::string what = "ruler row " + std::to_string(i + 1);
    EXPECT_EQ(e.placement, a.placement) << what;
    EXPECT_EQ(e.step, a.step) << what;
    EXPECT_EQ(e.graduation, a.graduation) << what;
    ExpectSame(e.q, a.q, what + " q");
    ExpectSame(e.offset_m, a.offset_m, what + " offset");
  }
  ASSERT_EQ(expected.absolute.size(), actual.absolute.size());
  for (std::size_t i = 0; i < expected.absolute.size(); ++i) {
    const AbsoluteObservation& e = expected.absolute[i];
    const AbsoluteObservation& a = actual.absolute[i];
    const std::string what = "absolute row " + std::to_string(i + 1);
    ExpectSame(e.q, a.q, what + " q");
    ExpectSame(e.position_m, a.position_m, what + " position");
    EXPECT_EQ(e.has_orientation, a.has_orientation) << what;
    ExpectSame(e.rpy_rad, a.rpy_rad, what + " rpy");
  }
}

void ExpectIdentical(const CampaignTruth& expected, const CampaignTruth& actual) {
  EXPECT_EQ(expected.robot_name, actual.robot_name);
  ASSERT_EQ(expected.deviations.size(), actual.deviations.size());
  for (std::size_t k = 0; k < expected.deviations.size(); ++k) {
    EXPECT_EQ(expected.deviations[k].parameter, actual.deviations[k].parameter);
    EXPECT_SAME_DOUBLE(expected.deviations[k].value, actual.deviations[k].value);
  }
  ASSERT_EQ(expected.ruler_poses.size(), actual.ruler_poses.size());
  for (std::size_t p = 0; p < expected.ruler_poses.size(); ++p) {
    ExpectSame(expected.ruler_poses[p], actual.ruler_poses[p], "ruler pose " + std::to_string(p + 1));
  }
}

// Two placements (the first with pivot turns), ruler rows with negative, tiny, subnormal and huge numbers, absolute
// rows with and without orientation.
Campaign SampleCampaign() {
  Campaign campaign;
  campaign.robot_name = "crs_a465";
  campaign.noise = {1e-5, 2.5e-6, 3e-5, 1e-4, 7e-5};

  RulerPlacement first;
  first.name = "hole-1";
  first.nominal_pose = {-0.4, 0.38, 0.12, -1e-17, 0.0, -1.2};
  first.pitch_m = 0.01;
  first.steps = 2;
  first.step_m = {0.01, -0.0, 1e-17};
  first.standoff_m = 0.05;
  first.camera_roll_rad = -0.6;
  first.camera_tilt_y_rad = 0.1 + 0.2;
  first.camera_tilt_x_rad = -kPi / 7;
  first.pivot_turns_rad = {{0.8, 0.0, 0.0}, {-0.8, 0.2, -0.2}};
  first.pivot_step = 1;

  RulerPlacement second;
  second.name = "hole 2 (east side)";
  second.nominal_pose = {1.0 / 3.0, -2.0 / 3.0, 1e300, kPi, -kPi / 2, 5e-324};
  second.pitch_m = 0.005;
  second.steps = 1;
  second.step_m = {0.0, -0.005, 2.2250738585072014e-308};
  second.standoff_m = 0.0625;
  campaign.placements = {first, second};

  const auto row = [](int placement, int step, int graduation, JointVector q, std::array<double, 3> offset) {
    RulerObservation observation;
    observation.placement = placement;
    observation.step = step;
    observation.graduation = graduation;
    observation.q = q;
    observation.offset_m = offset;
    return observation;
  };
  campaign.ruler = {
      row(0, 0, 0, {0.1, -0.2, 1.2, -3.1, 1e-17, -1e-17}, {1e-17, -2e-6, 0.05}),
      row(0, 1, 1, {0.11, -0.21, 1.19, -3.09, 0.5, -kPi}, {-4.5e-6, 3.25e-7, 0.0500001}),
      row(0, 2, 2, {0.12, -0.22, 1.18, -3.08, 0.49, kPi}, {0.0, -0.0, 0.049999}),
      row(0, 3, -3, {-0.12, 0.22, -1.18, 3.08, -0.49, 123.456}, {-1e-17, 1e-17, 0.05}),
      // The sensor's distance exactly at its bound, 2 * (standoff + steps * |step_z|) (docs/formats.md).
      row(0, 4, -4, {1.0 / 3.0, 2.0 / 3.0, -1.0 / 7.0, 0.1 + 0.2, 4.9e-324, -4.9e-324}, {1e-300, -1e-300, 0.1}),
      // The smallest distance above 0; before step 0: order is free.
      row(1, 1, 2147483647, {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}, {0.0, 0.0, 4.9e-324}),
      row(1, 0, -2147483647 - 1, {-0.0, -0.0, -0.0, -0.0, -0.0, -0.0}, {-0.0, -0.0, 0.0625}),
  };

  AbsoluteObservation with_orientation;
  with_orientation.q = {0.3, -0.4, 0.5, -0.6, 0.7, -0.8};
  with_orientation.position_m = {0.123456789012345678, -0.4, 1e-17};
  with_orientation.has_orientation = true;
  with_orientation.rpy_rad = {-kPi, kPi / 2, -1e-17};
  AbsoluteObservation without_orientation;
  without_orientation.q = {-0.3, 0.4, -0.5, 0.6, -0.7, 0.8};
  without_orientation.position_m = {-0.25, 0.5, -0.75};
  AbsoluteObservation without_but_angles;  // angles kept even when has_orientation is 0
  without_but_angles.q = {1, 2, 3, -1, -2, -3};
  without_but_angles.position_m = {0.1, 0.2, 0.3};
  without_but_angles.rpy_rad = {0.4, -0.5, 0.6};
  campaign.absolute = {with_orientation, without_orientation, without_but_angles};
  return campaign;
}

CampaignTruth SampleTruth() {
  CampaignTruth truth;
  truth.robot_name = "crs_a465";
  truth.deviations = {{"theta[1]", 1.2e-05}, {"d[2]", -3.4e-5}, {"alpha[6]", 1e-17}, {"tool.x", -0.0},
                      {"base.yaw", 0.1 + 0.2}, {"beta[3]", 5e-324}};
  truth.ruler_poses = {{-0.4, 0.38, 0.12, -1e-17, 0.0, -1.2}, {1.0 / 3.0, -2.0 / 3.0, 1e300, kPi, -kPi / 2, -0.0}};
  return truth;
}

// ---------------------------------------------------------------------------------------------------------------
// Editing text by line (1-based), as a person or a broken recorder would.

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream stream(text);
  std::string line;
  while (std::getline(stream, line)) lines.push_back(line);
  return lines;
}

std::string Unlines(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  return text;
}

// 1-based number of the first line that starts with `prefix`; 0 (and a test failure) if none does.
int LineStarting(const std::string& text, const std::string& prefix) {
  const std::vector<std::string> lines = Lines(text);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].rfind(prefix, 0) == 0) return static_cast<int>(i) + 1;
  }
  ADD_FAILURE() << "no line starts with '" << prefix << "' in\n" << text;
  return 0;
}

std::string LineAt(const std::string& text, int line) { return Lines(text).at(line - 1); }

std::string ReplaceLine(const std::string& text, int line, const std::string& replacement) {
  std::vector<std::string> lines = Lines(text);
  lines.at(line - 1) = replacement;
  return Unlines(lines);
}

std::string DeleteLine(const std::string& text, int line) {
  std::vector<std::string> lines = Lines(text);
  lines.erase(lines.begin() + (line - 1));
  return Unlines(lines);
}

// Inserts `inserted` so that it becomes line `line`.
std::string InsertLine(const std::string& text, int line, const std::string& inserted) {
  std::vector<std::string> lines = Lines(text);
  lines.insert(lines.begin() + (line - 1), inserted);
  return Unlines(lines);
}

// The line that starts with `prefix`, with its cell `cell` (0 is the record type) set to `value`.
std::string SetCell(const std::string& text, const std::string& prefix, std::size_t cell, const std::string& value) {
  const int line = LineStarting(text, prefix);
  std::vector<std::string> cells;
  std::stringstream row(LineAt(text, line));
  std::string item;
  while (std::getline(row, item, ',')) cells.push_back(item);
  cells.at(cell) = value;
  std::string joined;
  for (const std::string& c : cells) joined += (joined.empty() ? "" : ",") + c;
  return ReplaceLine(text, line, joined);
}

std::string CampaignError(const std::string& text) {
  try {
    ParseCampaign(text, "name.csv");
  } catch (const CampaignFileError& error) {
    return error.what();
  }
  return "(accepted)";
}

std::string TruthError(const std::string& text) {
  try {
    ParseTruth(text, "name.csv");
  } catch (const CampaignFileError& error) {
    return error.what();
  }
  return "(accepted)";
}

// The message starts with "name.csv:LINE: FIELD: " and says `problem`.
void ExpectCampaignError(const std::string& text, int line, const std::string& field, const std::string& problem) {
  SCOPED_TRACE(text);
  const std::string message = CampaignError(text);
  EXPECT_THAT(message, StartsWith("name.csv:" + std::to_string(line) + ": " + field + ": "));
  EXPECT_THAT(message, HasSubstr(problem));
}

void ExpectTruthError(const std::string& text, int line, const std::string& field, const std::string& problem) {
  SCOPED_TRACE(text);
  const std::string message = TruthError(text);
  EXPECT_THAT(message, StartsWith("name.csv:" + std::to_string(line) + ": " + field + ": "));
  EXPECT_THAT(message, HasSubstr(problem));
}

// ---------------------------------------------------------------------------------------------------------------
// Round trips and the written form.

TEST(CampaignFileTest, RoundTripIsBitExact) {
  const Campaign campaign = SampleCampaign();
  const std::string text = CampaignToText(campaign);
  SCOPED_TRACE(text);
  const Campaign loaded = ParseCampaign(text, "round-trip.csv");
  ExpectIdentical(campaign, loaded);
  EXPECT_EQ(CampaignToText(loaded), text);
}

TEST(CampaignFileTest, WritesTheDocumentedLayout) {
  const std::string text = CampaignToText(SampleCampaign());
  const std::vector<std::string> lines = Lines(text);
  ASSERT_GE(lines.size(), 5u);
  EXPECT_EQ(lines[0], "# rmc campaign file: SI units (m, rad). Columns are documented in docs/formats.md.");
  EXPECT_EQ(lines[1], "format,rmc-campaign/1");
  EXPECT_EQ(lines[2], "robot,crs_a465");
  EXPECT_EQ(lines[3],
            "noise,offset_xy_m,1e-05,offset_z_m,2.5e-06,absolute_position_m,3e-05,absolute_orientation_rad,1e-04,"
            "joint_repeatability_rad,7e-05");
  EXPECT_EQ(lines[4],
            "placement,index,name,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad,pitch_m,steps,step_x_m,step_y_m,step_z_m,"
            "standoff_m,camera_roll_rad,camera_tilt_y_rad,camera_tilt_x_rad,pivot_step");
  EXPECT_THAT(lines[5], StartsWith("placement,1,hole-1,-0.4,0.38,0.12,-1e-17,0,-1.2,0.01,2,0.01,-0,1e-17,0.05,-0.6,"));
  EXPECT_THAT(lines[5], ::testing::EndsWith(",1"));  // pivot_step
  EXPECT_THAT(lines[6], StartsWith("placement,2,hole 2 (east side),"));
  EXPECT_THAT(lines[6], ::testing::EndsWith(",0,0,0,0"));
  EXPECT_EQ(lines[7], "pivot_turn,placement,turn,roll_rad,tilt_x_rad,tilt_y_rad");
  EXPECT_EQ(lines[8], "pivot_turn,1,1,0.8,0,0");
  EXPECT_EQ(lines[9], "pivot_turn,1,2,-0.8,0.2,-0.2");
  EXPECT_EQ(lines[10],
            "ruler,placement,step,graduation,q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,offset_x_m,offset_y_m,"
            "offset_z_m");
  EXPECT_EQ(lines[11], "ruler,1,0,0,0.1,-0.2,1.2,-3.1,1e-17,-1e-17,1e-17,-2e-06,0.05");
  EXPECT_EQ(lines[18],
            "absolute,q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,q6_rad,x_m,y_m,z_m,has_orientation,roll_rad,pitch_rad,"
            "yaw_rad");
  EXPECT_EQ(lines[20], "absolute,-0.3,0.4,-0.5,0.6,-0.7,0.8,-0.25,0.5,-0.75,0,0,0,0");
  EXPECT_EQ(lines.back(), "end,ruler_rows,7,absolute_rows,3,pivot_turn_rows,2");
  EXPECT_EQ(text.back(), '\n');
}

TEST(CampaignFileTest, EmptyCampaignRoundTrips) {
  Campaign campaign;
  campaign.robot_name = "puma560";
  const std::string text = CampaignToText(campaign);
  EXPECT_THAT(text, HasSubstr("\nend,ruler_rows,0,absolute_rows,0,pivot_turn_rows,0\n"));
  ExpectIdentical(campaign, ParseCampaign(text, "empty.csv"));
}

// A real simulated campaign: 3 placements of 81 images (the 243 rows of the format's example) and pivot turns.
TEST(CampaignFileTest, SimulatedCampaignRoundTrips) {
  const RobotModel nominal = testing::WithCamera(testing::LoadConfigRobot("crs_a465"));
  SimulationOptions options;
  options.noise = {1e-5, 1e-5, 0.0, 0.0, 7e-5};
  options.teach_posture = testing::A465TeachPosture();
  const SimulatedCampaign simulated =
      SimulateRulerCampaign(nominal, nominal, testing::A465Placements(3, true), options);
  const std::string text = CampaignToText(simulated.campaign);
  EXPECT_THAT(text, HasSubstr("\nend,ruler_rows," + std::to_string(simulated.campaign.ruler.size()) +
                              ",absolute_rows,0,pivot_turn_rows,24\n"));
  ExpectIdentical(simulated.campaign, ParseCampaign(text, "simulated.csv"));
}

// What a person may do to a file by hand: CRLF line ends, spaces around cells, comments and blank lines anywhere,
// no newline after the end line.
TEST(CampaignFileTest, ReadsHandEditedText) {
  const Campaign campaign = SampleCampaign();
  std::string edited;
  int n = 0;
  for (const std::string& line : Lines(CampaignToText(campaign))) {
    std::string spaced;
    for (const char c : line) spaced += c == ',' ? std::string(" ,\t") : std::string(1, c);
    edited += (++n % 3 == 0 ? "\n  # a comment\r\n\t\r\n" : "") + std::string("  ") + spaced + " \r\n";
  }
  edited.erase(edited.size() - 2);  // no line end after the end line
  SCOPED_TRACE(edited);
  ExpectIdentical(campaign, ParseCampaign(edited, "edited.csv"));
}

// Line numbers count comments and blank lines.
TEST(CampaignFileTest, LineNumbersCountCommentsAndBlankLines) {
  const std::string text = CampaignToText(SampleCampaign());
  const int line = LineStarting(text, "ruler,1,2,");
  const std::string commented = InsertLine(InsertLine(text, 3, "# a note"), 3, "");
  ExpectCampaignError(SetCell(commented, "ruler,1,2,", 6, "x"), line + 2, "ruler.q3_rad", "must be a number, got 'x'");
}

// ---------------------------------------------------------------------------------------------------------------
// The writer refuses what the reader would not take back.

TEST(CampaignFileTest, WriterRefusesNamesTheFormatCannotHold) {
  for (const std::string& name : {std::string("hole,1"), std::string(""), std::string("a\nb"), std::string(" a")}) {
    SCOPED_TRACE("'" + name + "'");
    Campaign campaign = SampleCampaign();
    campaign.placements[1].name = name;
    try {
      CampaignToText(campaign);
      ADD_FAILURE() << "written";
    } catch (const std::invalid_argument& error) {
      EXPECT_THAT(error.what(), HasSubstr("placement 2 name"));
    }
    campaign = SampleCampaign();
    campaign.robot_name = name;
    EXPECT_THROW(CampaignToText(campaign), std::invalid_argument);
  }
  Campaign campaign = SampleCampaign();
  campaign.placements[0].name = "hole,1";
  try {
    CampaignToText(campaign);
    ADD_FAILURE() << "written";
  } catch (const std::invalid_argument& error) {
    EXPECT_THAT(error.what(), HasSubstr("comma"));
  }
}

TEST(CampaignFileTest, WriterRefusesCampaignsThatWouldNotLoad) {
  const auto expect_refused = [](const Campaign& campaign, const std::string& problem) {
    try {
      CampaignToText(campaign);
      ADD_FAILURE() << "written; expected " << problem;
    } catch (const std::invalid_argument& error) {
      EXPECT_THAT(error.what(), HasSubstr(problem));
    }
  };
  Campaign campaign = SampleCampaign();
  campaign.ruler[2].q[1] = std::numeric_limits<double>::quiet_NaN();
  expect_refused(campaign, "ruler.q2_rad: must be a finite number");
  campaign = SampleCampaign();
  campaign.absolute[0].position_m[2] = std::numeric_limits<double>::infinity();
  expect_refused(campaign, "absolute.z_m");
  campaign = SampleCampaign();
  campaign.ruler[3].placement = 2;
  expect_refused(campaign, "ruler.placement: is 3");
  campaign = SampleCampaign();
  campaign.ruler[3].step = 1;
  expect_refused(campaign, "placement 1 step 1 appears twice");
  campaign = SampleCampaign();
  campaign.ruler[0].step = -1;
  expect_refused(campaign, "ruler.step");
  campaign = SampleCampaign();
  campaign.noise.offset_z_m = -1e-6;
  expect_refused(campaign, "noise.offset_z_m");
  campaign = SampleCampaign();
  campaign.placements[0].pitch_m = 0.0;
  expect_refused(campaign, "placement.pitch_m");
}

// ---------------------------------------------------------------------------------------------------------------
// Bad campaign files: "name.csv:LINE: FIELD: problem".

class CampaignErrorTest : public ::testing::Test {
 protected:
  const std::string text_ = CampaignToText(SampleCampaign());
  int Line(const std::string& prefix) const { return LineStarting(text_, prefix); }
  int end_line_ = static_cast<int>(Lines(text_).size());
};

TEST_F(CampaignErrorTest, TheUntouchedTextLoads) { EXPECT_EQ(CampaignError(text_), "(accepted)"); }

TEST_F(CampaignErrorTest, FormatLine) {
  ExpectCampaignError(ReplaceLine(text_, 2, "format,rmc-campaign/2"), 2, "format", "reads rmc-campaign/1");
  ExpectCampaignError(ReplaceLine(text_, 2, "format,rmc-truth/1"), 2, "format", "this is a truth file");
  ExpectCampaignError(ReplaceLine(text_, 2, "format"), 2, "format", "must read 'format,rmc-campaign/1'");
  ExpectCampaignError(DeleteLine(text_, 2), 2, "format", "missing");
  ExpectCampaignError(InsertLine(text_, 4, "format,rmc-campaign/1"), 4, "format", "appears twice");
  ExpectCampaignError("", 1, "format", "empty");
  ExpectCampaignError("# only a comment\n\n", 2, "format", "empty");
  ExpectCampaignError("schema: rmc-robot/1\nname: crs_a465\n", 1, "format", "got 'schema: rmc-robot/1'");
}

TEST_F(CampaignErrorTest, RobotLine) {
  ExpectCampaignError(InsertLine(text_, 4, "robot,puma560"), 4, "robot", "appears twice (first on line 3)");
  ExpectCampaignError(ReplaceLine(text_, 3, "robot,"), 3, "robot", "must be a name, but is empty");
  ExpectCampaignError(ReplaceLine(text_, 3, "robot,a,b"), 3, "robot", "must read 'robot,NAME'");
  ExpectCampaignError(DeleteLine(text_, 3), end_line_ - 1, "robot", "missing");
}

TEST_F(CampaignErrorTest, NoiseLine) {
  const int line = Line("noise,");
  ExpectCampaignError(SetCell(text_, "noise,", 3, "offset_zz_m"), line, "noise", "unknown key 'offset_zz_m'");
  ExpectCampaignError(SetCell(text_, "noise,", 3, "offset_xy_m"), line, "noise.offset_xy_m", "appears twice");
  ExpectCampaignError(SetCell(text_, "noise,", 4, "-1e-5"), line, "noise.offset_z_m", "must be 0 or more");
  ExpectCampaignError(SetCell(text_, "noise,", 4, "nan"), line, "noise.offset_z_m", "must be a finite number");
  ExpectCampaignError(ReplaceLine(text_, line, "noise,offset_xy_m,1e-05,offset_z_m"), line, "noise.offset_z_m",
                      "has no value");
  ExpectCampaignError(ReplaceLine(text_, line, "noise,offset_xy_m,1e-05,offset_z_m,1e-05"), line,
                      "noise.absolute_position_m", "missing");
  ExpectCampaignError(DeleteLine(text_, line), end_line_ - 1, "noise", "missing");
  ExpectCampaignError(InsertLine(text_, line + 1, LineAt(text_, line)), line + 1, "noise", "appears twice");
}

TEST_F(CampaignErrorTest, HeaderLines) {
  const int placement_header = Line("placement,index,");
  ExpectCampaignError(SetCell(text_, "placement,index,", 3, "x_mm"), placement_header, "placement",
                      "header column 4 is 'x_mm' where rmc-campaign/1 has 'x_m'");
  ExpectCampaignError(SetCell(text_, "placement,index,", 1, "number"), placement_header, "placement",
                      "header column 2 is 'number'");
  const int ruler_header = Line("ruler,placement,");
  ExpectCampaignError(ReplaceLine(text_, ruler_header, LineAt(text_, ruler_header) + ",extra"), ruler_header, "ruler",
                      "the header has 13 columns where rmc-campaign/1 has 12");
  ExpectCampaignError(SetCell(text_, "ruler,placement,", 9, "q6_rad,q7_rad"), ruler_header, "ruler",
                      "7 joint columns; rmc campaigns are for 6-joint arms");
  ExpectCampaignError(SetCell(text_, "absolute,q1_rad,", 6, "q6_deg"), Line("absolute,q1_rad,"), "absolute",
                      "header column 7 is 'q6_deg'");
  // The header of another version whose first column changed is still a header, not a bad row.
  ExpectCampaignError(SetCell(text_, "absolute,q1_rad,", 1, "q1_deg"), Line("absolute,q1_rad,"), "absolute",
                      "header column 2 is 'q1_deg'");
  ExpectCampaignError(InsertLine(text_, ruler_header + 2, LineAt(text_, ruler_header)), ruler_header + 2, "ruler",
                      "header line appears twice (first on line " + std::to_string(ruler_header) + ")");
  // The first ruler row moved above the header.
  const std::string first_row = LineAt(text_, ruler_header + 1);
  ExpectCampaignError(InsertLine(DeleteLine(text_, ruler_header + 1), ruler_header, first_row), ruler_header, "ruler",
                      "a row before the table's header line");
  // A table without rows still has its header: it says which version wrote the file.
  Campaign no_absolute = SampleCampaign();
  no_absolute.absolute.clear();
  const std::string text = CampaignToText(no_absolute);
  const std::string cut = DeleteLine(text, LineStarting(text, "absolute,q1_rad,"));
  ExpectCampaignError(cut, static_cast<int>(Lines(cut).size()), "absolute", "header line is missing");
}

TEST_F(CampaignErrorTest, PlacementRows) {
  const int line = Line("placement,2,");
  ExpectCampaignError(SetCell(text_, "placement,2,", 1, "3"), line, "placement.index", "is 3 where 2 belongs");
  ExpectCampaignError(SetCell(text_, "placement,1,", 1, "0"), line - 1, "placement.index", "is 0 where 1 belongs");
  ExpectCampaignError(SetCell(text_, "placement,2,", 1, "two"), line, "placement.index", "must be an integer");
  ExpectCampaignError(SetCell(text_, "placement,2,", 2, ""), line, "placement.name", "is empty");
  ExpectCampaignError(SetCell(text_, "placement,2,", 9, "0"), line, "placement.pitch_m", "must be positive");
  ExpectCampaignError(SetCell(text_, "placement,2,", 10, "-1"), line, "placement.steps", "must be 0 or more");
  ExpectCampaignError(SetCell(text_, "placement,2,", 10, "1.5"), line, "placement.steps", "must be an integer");
  ExpectCampaignError(SetCell(text_, "placement,2,", 14, "-0.05"), line, "placement.standoff_m", "must be positive");
  ExpectCampaignError(SetCell(text_, "placement,2,", 17, "inf"), line, "placement.camera_tilt_x_rad",
                      "must be a finite number");
  ExpectCampaignError(SetCell(text_, "placement,2,", 18, "-1"), line, "placement.pivot_step",
                      "must be a step of the line, 0 to 1 (steps)");
  ExpectCampaignError(SetCell(text_, "placement,1,", 18, "3"), line - 1, "placement.pivot_step", "0 to 2");
  ExpectCampaignError(SetCell(text_, "placement,1,", 18, "1e0"), line - 1, "placement.pivot_step",
                      "must be an integer");
}

TEST_F(CampaignErrorTest, PivotTurnRows) {
  const int line = Line("pivot_turn,1,2,");
  ExpectCampaignError(SetCell(text_, "pivot_turn,1,2,", 2, "3"), line, "pivot_turn.turn", "is 3 where 2 belongs");
  ExpectCampaignError(SetCell(text_, "pivot_turn,1,2,", 1, "3"), line, "pivot_turn.placement",
                      "only placements 1 to 2 are defined above");
  ExpectCampaignError(SetCell(text_, "pivot_turn,1,2,", 5, ""), line, "pivot_turn.tilt_y_rad", "is empty");
}

TEST_F(CampaignErrorTest, RulerRowReferences) {
  const int line = Line("ruler,1,2,");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 1, "3"), line, "ruler.placement",
                      "is 3, but only placements 1 to 2 are defined above");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 1, "0"), line, "ruler.placement", "is 0");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 1, "-1"), line, "ruler.placement", "is -1");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 1, "1.0"), line, "ruler.placement", "must be an integer");
  // Placement 2 defined after the ruler rows that name it.
  const std::string moved =
      InsertLine(DeleteLine(text_, Line("placement,2,")), Line("absolute,q1_rad,") - 1, LineAt(text_, Line("placement,2,")));
  ExpectCampaignError(moved, Line("ruler,2,1,") - 1, "ruler.placement", "is 2, but only placement 1 is defined above");
  Campaign no_placements;
  no_placements.robot_name = "crs_a465";
  const std::string empty = CampaignToText(no_placements);
  const std::string with_row = InsertLine(empty, LineStarting(empty, "absolute,q1_rad,"), LineAt(text_, line));
  ExpectCampaignError(with_row, LineStarting(empty, "absolute,q1_rad,"), "ruler.placement",
                      "no placement is defined above");
}

TEST_F(CampaignErrorTest, RulerRowSteps) {
  const int line = Line("ruler,1,2,");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 2, "-1"), line, "ruler.step", "must be 0 or more");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 2, "1"), line, "ruler.step",
                      "placement 1 step 1 appears twice (first on line " + std::to_string(line - 1) + ")");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 3, "1.5"), line, "ruler.graduation", "must be an integer, got '1.5'");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 3, "99999999999"), line, "ruler.graduation", "out of range");
  // Placement 2's reference image lost: its first row is where to look.
  const std::string no_reference = SetCell(text_, "ruler,2,0,", 2, "2");
  ExpectCampaignError(no_reference, Line("ruler,2,1,"), "ruler.step", "placement 2 has rows but none with step 0");
}

TEST_F(CampaignErrorTest, RulerRowNumbers) {
  const int line = Line("ruler,1,2,");
  const std::string q3 = "ruler.q3_rad";
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 6, "abc"), line, q3, "must be a number, got 'abc'");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 6, "0.5x"), line, q3, "must be a number, got '0.5x'");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 6, "1 2"), line, q3, "must be a number");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 6, ""), line, q3, "is empty");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 6, "nan"), line, q3, "must be a finite number, got 'nan'");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 6, "-inf"), line, q3, "must be a finite number");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 6, "Infinity"), line, q3, "must be a finite number");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 6, "1e999"), line, q3, "out of the range of a double");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 6, "1e-999"), line, q3, "too small for a double");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 12, "0,05"), line, "ruler", "the row has 13 values");
}

// Offsets the measurement head cannot measure (docs/formats.md, "Physical bounds"). Row "ruler,1,2," is placement 1
// (pitch 10 mm, standoff 50 mm, 2 steps of 1e-17 m up) with a distance of 0.049999 m.
TEST_F(CampaignErrorTest, OffsetsBeyondTheMeasurementHead) {
  const int line = Line("ruler,1,2,");
  const std::string x = "ruler.offset_x_m", y = "ruler.offset_y_m", z = "ruler.offset_z_m";
  const std::string beyond = "beyond what the measurement head can measure";
  // The 1e18 m, along, across and as the distance.
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 10, "1e18"), line, x, "is 1e18 m, " + beyond);
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 11, "-1e18"), line, y, "is -1e18 m, " + beyond);
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 12, "1e18"), line, z, "is 1e18 m, " + beyond);
  // The sensor reads a distance above 0, and at most 2 * (0.05 + 2 * 1e-17) m.
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 12, "0"), line, z, "reads above 0");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 12, "-0.05"), line, z, "reads above 0");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 12, "0.1001"), line, z, "2 * (0.05 + 2 * 1e-17)");
  EXPECT_EQ(CampaignError(SetCell(text_, "ruler,1,2,", 12, "0.0999")), "(accepted)");
  // Across: the edge within the distance (0.049999 m) of the axis.
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 11, "0.05"), line, y, "the edge is in the image");
  EXPECT_EQ(CampaignError(SetCell(text_, "ruler,1,2,", 11, "-0.0499")), "(accepted)");
  // Along: half a pitch (0.005 m) plus the same field of view, 0.054999 m.
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 10, "-0.055"), line, x, "at most half a pitch (0.005 m)");
  EXPECT_EQ(CampaignError(SetCell(text_, "ruler,1,2,", 10, "0.0549")), "(accepted)");
  // A rise line reaches farther: placement 1 with 2 steps of 20 mm up allows 2 * (0.05 + 0.04) = 0.18 m.
  const std::string rising = SetCell(text_, "placement,1,", 13, "0.02");
  EXPECT_EQ(CampaignError(SetCell(rising, "ruler,1,2,", 12, "0.17")), "(accepted)");
  ExpectCampaignError(SetCell(rising, "ruler,1,2,", 12, "0.19"), line, z, "2 * (0.05 + 2 * 0.02)");
}

// The campaign read against its robot, as rmc-solve reads it: joint angles beyond the limits (and the 1 deg margin)
// are refused at their line.
class CampaignAgainstRobotTest : public ::testing::Test {
 protected:
  CampaignAgainstRobotTest() {
    Campaign campaign = SampleCampaign();
    // The sample's joint angles are awkward numbers, not poses: within the A465's limits here.
    const JointVector pose = {0.1, -0.2, 1.2, -3.1, 1e-17, -1e-17};
    for (RulerObservation& observation : campaign.ruler) observation.q = pose;
    for (AbsoluteObservation& observation : campaign.absolute) observation.q = pose;
    text_ = CampaignToText(campaign);
  }
  std::string Error(const std::string& text) const {
    try {
      ParseCampaign(text, "name.csv", robot_);
    } catch (const CampaignFileError& error) {
      return error.what();
    }
    return "(accepted)";
  }
  void ExpectError(const std::string& text, int line, const std::string& field, const std::string& problem) const {
    SCOPED_TRACE(text);
    const std::string message = Error(text);
    EXPECT_THAT(message, StartsWith("name.csv:" + std::to_string(line) + ": " + field + ": "));
    EXPECT_THAT(message, HasSubstr(problem));
  }
  const RobotModel robot_ = testing::LoadConfigRobot("crs_a465");
  std::string text_;
};

TEST_F(CampaignAgainstRobotTest, JointAnglesWithinTheLimitsLoad) {
  EXPECT_EQ(Error(text_), "(accepted)");
  // 110.9 deg on joint 3 (limits +-110 deg) is within the 1 deg margin.
  EXPECT_EQ(Error(SetCell(text_, "ruler,1,2,", 6, "1.9356")), "(accepted)");
}

TEST_F(CampaignAgainstRobotTest, JointAnglesBeyondTheLimitsAreRefused) {
  const int line = LineStarting(text_, "ruler,1,2,");
  // 111.1 deg: beyond +-110 deg and its 1 deg margin.
  ExpectError(SetCell(text_, "ruler,1,2,", 6, "1.9391"), line, "ruler.q3_rad",
              "is 1.9391 rad (111.102 deg), beyond joint 3's limits [-110, 110] deg of robot 'crs_a465' by more "
              "than the 1 deg margin");
  ExpectError(SetCell(text_, "ruler,1,2,", 9, "-7"), line, "ruler.q6_rad", "beyond joint 6's limits [-180, 180] deg");
  // The 1.8e308 rad is beyond a double already; the largest double is beyond every limit.
  ExpectError(SetCell(text_, "ruler,1,2,", 4, "1.8e308"), line, "ruler.q1_rad", "out of the range of a double");
  ExpectError(SetCell(text_, "ruler,1,2,", 4, "1.7e308"), line, "ruler.q1_rad", "beyond joint 1's limits");
  ExpectError(SetCell(text_, "absolute,0.1,", 2, "1.6"), LineStarting(text_, "absolute,0.1,"), "absolute.q2_rad",
              "beyond joint 2's limits [-90, 90] deg");
  // The file alone does not know the limits.
  EXPECT_EQ(CampaignError(SetCell(text_, "ruler,1,2,", 9, "-7")), "(accepted)");
}

// The bounds must not refuse the project's own campaigns: every shipped plan, simulated as rmc-sim simulates it (two
// seeds, noise and placement errors included), loads against its nominal robot.
TEST(CampaignPhysicalBoundsTest, EveryShippedPlanSimulatesToACampaignItsRobotAccepts) {
  int plans = 0;
  for (const std::filesystem::directory_entry& entry :
       std::filesystem::directory_iterator(std::string(RMC_SOURCE_DIR) + "/config/campaigns")) {
    if (entry.path().extension() != ".yaml") continue;
    ++plans;
    CampaignPlan plan = LoadCampaignPlan(entry.path().string());
    for (std::uint64_t seed : {plan.simulation.seed, plan.simulation.seed + 1}) {
      SCOPED_TRACE(entry.path().filename().string() + ", seed " + std::to_string(seed));
      plan.simulation.seed = seed;
      const SimulatedCampaign simulated =
          SimulateRulerCampaign(plan.nominal, plan.actual, plan.placements, plan.simulation);
      ASSERT_FALSE(simulated.campaign.ruler.empty());
      try {
        ParseCampaign(CampaignToText(simulated.campaign), "shipped.csv", plan.nominal);
      } catch (const CampaignFileError& error) {
        ADD_FAILURE() << error.what();
      }
    }
  }
  EXPECT_GE(plans, 6);
}

TEST_F(CampaignAgainstRobotTest, AnotherRobotIsNamedAtTheRobotLine) {
  ExpectError(ReplaceLine(text_, 3, "robot,puma560"), 3, "robot",
              "is 'puma560', but the robot file is of robot 'crs_a465'");
}

TEST_F(CampaignErrorTest, CellCounts) {
  const int line = Line("ruler,1,2,");
  const std::string row = LineAt(text_, line);
  ExpectCampaignError(ReplaceLine(text_, line, row.substr(0, row.rfind(','))), line, "ruler.offset_z_m",
                      "missing: the row has 11 values, the table 12 columns");
  ExpectCampaignError(ReplaceLine(text_, line, "ruler,1,2,2,0.1"), line, "ruler.q2_rad", "missing");
  ExpectCampaignError(ReplaceLine(text_, line, row + ",0"), line, "ruler", "the row has 13 values, the table only 12");
  ExpectCampaignError(ReplaceLine(text_, line, row + ","), line, "ruler", "the row has 13 values");
  const int absolute = Line("absolute,0.3,");
  ExpectCampaignError(SetCell(text_, "absolute,0.3,", 10, "2"), absolute, "absolute.has_orientation",
                      "must be 0 or 1, got '2'");
  ExpectCampaignError(SetCell(text_, "absolute,0.3,", 10, "true"), absolute, "absolute.has_orientation",
                      "must be 0 or 1");
  ExpectCampaignError(SetCell(text_, "absolute,0.3,", 7, ""), absolute, "absolute.x_m", "is empty");
}

TEST_F(CampaignErrorTest, RecordTypes) {
  const int line = Line("ruler,1,2,");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 0, "rular"), line, "(record)", "unknown record type 'rular'");
  ExpectCampaignError(SetCell(text_, "ruler,1,2,", 0, "Ruler"), line, "(record)", "unknown record type");
}

TEST_F(CampaignErrorTest, EndLine) {
  // A row lost in the middle: the counts disagree.
  ExpectCampaignError(DeleteLine(text_, Line("ruler,1,2,")), end_line_ - 1, "end.ruler_rows",
                      "is 7, but the file has 6 such rows: rows were lost");
  ExpectCampaignError(DeleteLine(text_, Line("absolute,0.3,")), end_line_ - 1, "end.absolute_rows",
                      "is 3, but the file has 2");
  ExpectCampaignError(DeleteLine(text_, Line("pivot_turn,1,2,")), end_line_ - 1, "end.pivot_turn_rows",
                      "is 2, but the file has 1");
  ExpectCampaignError(InsertLine(text_, end_line_, LineAt(text_, end_line_ - 1)), end_line_ + 1, "end.absolute_rows",
                      "is 3, but the file has 4");
  ExpectCampaignError(ReplaceLine(text_, end_line_, "end,ruler_rows,7"), end_line_, "end",
                      "must read 'end,ruler_rows,N,absolute_rows,N,pivot_turn_rows,N'");
  ExpectCampaignError(ReplaceLine(text_, end_line_, "end,ruler_rows,7,absolute,3,pivot_turn_rows,2"), end_line_, "end",
                      "key 2 is 'absolute'");
  ExpectCampaignError(ReplaceLine(text_, end_line_, "end,ruler_rows,seven,absolute_rows,3,pivot_turn_rows,2"),
                      end_line_, "end.ruler_rows", "must be an integer");
  // The end line is the last; comments may follow it.
  EXPECT_EQ(CampaignError(text_ + "# signed off\n\n"), "(accepted)");
  ExpectCampaignError(text_ + "\n" + LineAt(text_, end_line_ - 1) + "\n", end_line_ + 2, "absolute",
                      "comes after the end line (line " + std::to_string(end_line_) + ")");
  ExpectCampaignError(text_ + text_, end_line_ + 2, "format", "comes after the end line");
}

// ---------------------------------------------------------------------------------------------------------------
// Truncated recordings.

TEST_F(CampaignErrorTest, TruncatedInTheMiddleOfARow) {
  const int line = Line("ruler,1,2,");
  const std::string row = LineAt(text_, line);
  const std::vector<std::string> lines = Lines(text_);
  const std::string prefix = Unlines(std::vector<std::string>(lines.begin(), lines.begin() + (line - 1)));
  // Cut in a number (the row still has every cell), after a comma, and in the record type.
  for (const std::string& cut : {row.substr(0, row.size() - 1), row.substr(0, row.find(',', 10) + 1), row.substr(0, 3)}) {
    ExpectCampaignError(prefix + cut, line, cut.size() == 3 ? "rul" : "ruler",
                        "truncated: the file ends in the middle of this line");
  }
}

TEST_F(CampaignErrorTest, TruncatedBeforeTheEndLine) {
  ExpectCampaignError(DeleteLine(text_, end_line_), end_line_ - 1, "end", "truncated: no end line");
  ExpectCampaignError(DeleteLine(text_, end_line_) + "# the recorder stopped\n", end_line_, "end",
                      "truncated: no end line");
  ExpectCampaignError("# rmc campaign file\nformat,rmc-campaign/1\n", 2, "end", "truncated: no end line");
}

// Wherever the text is cut, the reader says it is truncated, except for the one cut that loses only the last
// newline.
TEST_F(CampaignErrorTest, EveryCutIsRecognised) {
  ASSERT_EQ(CampaignError(text_.substr(0, text_.size() - 1)), "(accepted)");
  for (std::size_t size = 0; size + 1 < text_.size(); ++size) {
    const std::string message = CampaignError(text_.substr(0, size));
    if (message.find("truncated") == std::string::npos) {
      ADD_FAILURE() << "cut after " << size << " characters: " << message;
      break;
    }
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Files.

class CampaignFileFolderTest : public testing::FolderTest {
 protected:
  CampaignFileFolderTest() : FolderTest("rmc_test_campaign_file_") {}
};

TEST_F(CampaignFileFolderTest, SavesAndLoads) {
  const Campaign campaign = SampleCampaign();
  const std::string path = Path("campaign.csv");
  SaveCampaignFile(campaign, path);
  EXPECT_EQ(Read(path), CampaignToText(campaign));
  ExpectIdentical(campaign, LoadCampaignFile(path));
  EXPECT_THAT(FolderEntries(), ::testing::ElementsAre("campaign.csv"));
  // Saving again replaces the file.
  Campaign changed = campaign;
  changed.robot_name = "puma560";
  SaveCampaignFile(changed, path);
  EXPECT_EQ(LoadCampaignFile(path).robot_name, "puma560");
  EXPECT_THAT(FolderEntries(), ::testing::ElementsAre("campaign.csv"));
}

TEST_F(CampaignFileFolderTest, SaveIntoAMissingFolderThrowsAndLeavesNothing) {
  const std::string path = Path("missing/campaign.csv");
  try {
    SaveCampaignFile(SampleCampaign(), path);
    ADD_FAILURE() << "saved";
  } catch (const std::runtime_error& error) {
    EXPECT_THAT(error.what(), HasSubstr("cannot save campaign file '" + path + "'"));
  }
  EXPECT_FALSE(fs::exists(folder_ / "missing"));
  EXPECT_TRUE(FolderEntries().empty());
}

TEST_F(CampaignFileFolderTest, FailedSaveKeepsTheOldFile) {
  const std::string path = Path("campaign.csv");
  SaveCampaignFile(SampleCampaign(), path);
  const std::string before = Read(path);
  Campaign bad = SampleCampaign();
  bad.placements[0].name = "a,b";
  try {
    SaveCampaignFile(bad, path);
    ADD_FAILURE() << "saved";
  } catch (const std::runtime_error& error) {
    EXPECT_THAT(error.what(), HasSubstr(path));
    EXPECT_THAT(error.what(), HasSubstr("comma"));
  }
  EXPECT_EQ(Read(path), before);
  // A directory where the file should go: the rename fails and the temporary file goes away.
  fs::create_directories(folder_ / "taken.csv");
  EXPECT_THROW(SaveCampaignFile(SampleCampaign(), Path("taken.csv")), std::runtime_error);
  EXPECT_THAT(FolderEntries(), ::testing::UnorderedElementsAre("campaign.csv", "taken.csv"));
}

TEST_F(CampaignFileFolderTest, LoadErrorsNameThePath) {
  const std::string missing = Path("nothing.csv");
  try {
    LoadCampaignFile(missing);
    ADD_FAILURE() << "loaded";
  } catch (const CampaignFileError& error) {
    EXPECT_THAT(error.what(), StartsWith(missing + ":1: (file): cannot be opened"));
  }
  try {
    LoadCampaignFile(folder_.string());
    ADD_FAILURE() << "loaded";
  } catch (const CampaignFileError& error) {
    EXPECT_THAT(error.what(), HasSubstr("is a directory"));
  }
  const std::string path = Path("bad.csv");
  std::ofstream(path, std::ios::binary) << SetCell(CampaignToText(SampleCampaign()), "ruler,1,2,", 1, "7");
  try {
    LoadCampaignFile(path);
    ADD_FAILURE() << "loaded";
  } catch (const CampaignFileError& error) {
    EXPECT_THAT(error.what(), StartsWith(path + ":" + std::to_string(LineStarting(Read(path), "ruler,7,")) +
                                         ": ruler.placement: "));
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Truth files.

TEST(TruthFileTest, RoundTripIsBitExact) {
  const CampaignTruth truth = SampleTruth();
  const std::string text = TruthToText(truth);
  SCOPED_TRACE(text);
  const CampaignTruth loaded = ParseTruth(text, "truth.csv");
  ExpectIdentical(truth, loaded);
  EXPECT_EQ(TruthToText(loaded), text);
  CampaignTruth empty;
  empty.robot_name = "kuka_kr15_2";
  ExpectIdentical(empty, ParseTruth(TruthToText(empty), "empty.csv"));
}

TEST(TruthFileTest, WritesTheDocumentedLayout) {
  const std::vector<std::string> lines = Lines(TruthToText(SampleTruth()));
  ASSERT_EQ(lines.size(), 14u);
  EXPECT_EQ(lines[0], "# rmc truth file: the deviations and ruler poses a simulation used. SI units.");
  EXPECT_EQ(lines[1], "format,rmc-truth/1");
  EXPECT_EQ(lines[2], "robot,crs_a465");
  EXPECT_EQ(lines[3], "deviation,parameter,value");
  EXPECT_EQ(lines[4], "deviation,theta[1],1.2e-05");
  EXPECT_EQ(lines[7], "deviation,tool.x,-0");
  EXPECT_EQ(lines[10], "ruler_pose,placement,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad");
  EXPECT_EQ(lines[11], "ruler_pose,1,-0.4,0.38,0.12,-1e-17,0,-1.2");
  EXPECT_EQ(lines[13], "end,deviations,6,ruler_poses,2");
}

// The deviations of a random actual robot, as rmc-sim would store them.
TEST(TruthFileTest, RandomDeviationsRoundTrip) {
  CampaignTruth truth;
  const RobotModel nominal = testing::LoadConfigRobot("crs_a465");
  truth.robot_name = nominal.name;
  truth.deviations = RandomDeviations(nominal, RandomDeviationSizes{}, 7);
  truth.ruler_poses = {{0.1, 0.2, 0.3, 0.4, 0.5, 0.6}};
  ExpectIdentical(truth, ParseTruth(TruthToText(truth), "random.csv"));
}

TEST(TruthFileTest, Errors) {
  const std::string text = TruthToText(SampleTruth());
  const int end_line = static_cast<int>(Lines(text).size());
  const int line = LineStarting(text, "deviation,d[2],");
  EXPECT_EQ(TruthError(text), "(accepted)");
  ExpectTruthError(ReplaceLine(text, 2, "format,rmc-campaign/1"), 2, "format", "this is a campaign file");
  ExpectTruthError(ReplaceLine(text, 2, "format,rmc-truth/2"), 2, "format", "reads rmc-truth/1");
  ExpectTruthError(DeleteLine(text, 3), end_line - 1, "robot", "missing");
  ExpectTruthError(SetCell(text, "deviation,d[2],", 1, "theta[1]"), line, "deviation.parameter",
                   "'theta[1]' appears twice (first on line " + std::to_string(line - 1) + ")");
  ExpectTruthError(SetCell(text, "deviation,d[2],", 1, ""), line, "deviation.parameter", "is empty");
  ExpectTruthError(SetCell(text, "deviation,d[2],", 2, "nan"), line, "deviation.value", "must be a finite number");
  ExpectTruthError(SetCell(text, "deviation,d[2],", 2, "3.4um"), line, "deviation.value", "must be a number");
  ExpectTruthError(ReplaceLine(text, line, "deviation,d[2]"), line, "deviation.value", "missing");
  ExpectTruthError(ReplaceLine(text, line, "deviation,d[2],1,2"), line, "deviation", "the row has 3 values");
  ExpectTruthError(SetCell(text, "deviation,parameter,", 2, "value_um"), LineStarting(text, "deviation,parameter,"),
                   "deviation", "header column 3 is 'value_um'");
  const int pose = LineStarting(text, "ruler_pose,2,");
  ExpectTruthError(SetCell(text, "ruler_pose,2,", 1, "3"), pose, "ruler_pose.placement", "is 3 where 2 belongs");
  ExpectTruthError(SetCell(text, "ruler_pose,2,", 7, "inf"), pose, "ruler_pose.yaw_rad", "must be a finite number");
  ExpectTruthError(SetCell(text, "ruler_pose,2,", 4, "x"), pose, "ruler_pose.z_m", "must be a number, got 'x'");
  ExpectTruthError(SetCell(text, "ruler_pose,placement,", 2, "x_mm"), LineStarting(text, "ruler_pose,placement,"),
                   "ruler_pose", "header column 3 is 'x_mm'");
  ExpectTruthError(DeleteLine(text, line), end_line - 1, "end.deviations", "is 6, but the file has 5");
  ExpectTruthError(DeleteLine(text, pose), end_line - 1, "end.ruler_poses", "is 2, but the file has 1");
  ExpectTruthError(ReplaceLine(text, end_line, "end,deviations,6"), end_line, "end",
                   "must read 'end,deviations,N,ruler_poses,N'");
  ExpectTruthError(SetCell(text, "deviation,d[2],", 0, "deviations"), line, "(record)", "unknown record type");
  ExpectTruthError(DeleteLine(text, end_line), end_line - 1, "end", "truncated: no end line");
  ExpectTruthError(text.substr(0, text.size() - 5), end_line, "end", "truncated?");
  ExpectTruthError(text.substr(0, text.find("ruler_pose,2,") + 20), pose, "ruler_pose", "truncated");
}

TEST(TruthFileTest, EveryCutIsRecognised) {
  const std::string text = TruthToText(SampleTruth());
  ASSERT_EQ(TruthError(text.substr(0, text.size() - 1)), "(accepted)");
  for (std::size_t size = 0; size + 1 < text.size(); ++size) {
    const std::string message = TruthError(text.substr(0, size));
    if (message.find("truncated") == std::string::npos) {
      ADD_FAILURE() << "cut after " << size << " characters: " << message;
      break;
    }
  }
}

TEST(TruthFileTest, WriterRefusesWhatWouldNotLoad) {
  CampaignTruth truth = SampleTruth();
  truth.deviations[2].parameter = "alpha[6],x";
  try {
    TruthToText(truth);
    ADD_FAILURE() << "written";
  } catch (const std::invalid_argument& error) {
    EXPECT_THAT(error.what(), HasSubstr("deviation 3 parameter"));
    EXPECT_THAT(error.what(), HasSubstr("comma"));
  }
  truth = SampleTruth();
  truth.deviations[2].parameter = "theta[1]";
  EXPECT_THROW(TruthToText(truth), std::invalid_argument);
  truth = SampleTruth();
  truth.deviations[0].value = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(TruthToText(truth), std::invalid_argument);
  truth = SampleTruth();
  truth.robot_name = "";
  EXPECT_THROW(TruthToText(truth), std::invalid_argument);
}

TEST_F(CampaignFileFolderTest, TruthSavesLoadsAndFailsCleanly) {
  const CampaignTruth truth = SampleTruth();
  const std::string path = Path("truth.csv");
  SaveTruthFile(truth, path);
  ExpectIdentical(truth, LoadTruthFile(path));
  EXPECT_THAT(FolderEntries(), ::testing::ElementsAre("truth.csv"));
  const std::string missing = Path("missing/truth.csv");
  try {
    SaveTruthFile(truth, missing);
    ADD_FAILURE() << "saved";
  } catch (const std::runtime_error& error) {
    EXPECT_THAT(error.what(), HasSubstr("cannot save truth file '" + missing + "'"));
  }
  EXPECT_THAT(FolderEntries(), ::testing::ElementsAre("truth.csv"));
  // Each loader refuses the other's file.
  SaveCampaignFile(SampleCampaign(), Path("campaign.csv"));
  EXPECT_THROW(LoadTruthFile(Path("campaign.csv")), CampaignFileError);
  EXPECT_THROW(LoadCampaignFile(path), CampaignFileError);
}

}  // namespace
}  // namespace rmc

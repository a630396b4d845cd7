// DH and modified-DH tables for manual entry: the values against the robot files' own numbers and against the
// RoboDK modified-DH table of the A465 (shared/reference/robots-and-controller.md, with the ReaK link lengths the
// robot file uses), the text read back to its printed precision, the CSV read back exactly.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "exports_fixtures.h"
#include "rmc/core/convention_conversion.h"
#include "rmc/exports/dh_table.h"
#include "robot_fixtures.h"

namespace rmc {
namespace {

using exports::DhTable;
using exports::MakeDhTable;

// Rows of numbers in a robot's table: theta_offset_deg, d_mm, a_mm, alpha_deg per joint.
using Rows = std::vector<std::vector<double>>;

void ExpectStandardRows(const DhTable& table, const Rows& expected) {
  ASSERT_EQ(table.rows.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) {
    SCOPED_TRACE("joint " + std::to_string(i + 1));
    EXPECT_EQ(table.rows[i].joint, static_cast<int>(i + 1));
    EXPECT_NEAR(table.rows[i].theta_offset_deg, expected[i][0], 1e-12);
    EXPECT_NEAR(table.rows[i].d_mm, expected[i][1], 1e-9);
    EXPECT_NEAR(table.rows[i].a_mm, expected[i][2], 1e-9);
    EXPECT_NEAR(table.rows[i].alpha_deg, expected[i][3], 1e-12);
  }
}

TEST(ExportsDhTable, StandardDhValuesAreTheRobotFilesNumbers) {
  ExpectStandardRows(MakeDhTable(testing::LoadConfigRobot("crs_a465"), Convention::kStandardDH),
                     {{0, 330.2, 0, -90}, {-90, 0, 304.8, 0}, {-90, 0, 0, -90},
                      {0, 330.2, 0, 90}, {0, 0, 0, -90}, {180, 76.2, 0, 0}});
  ExpectStandardRows(MakeDhTable(testing::LoadConfigRobot("kuka_kr15_2"), Convention::kStandardDH),
                     {{0, 675, 300, -90}, {0, 0, 650, 0}, {-90, 0, 150, -90},
                      {0, 600, 0, 90}, {0, 0, 0, 90}, {0, -140, 0, 180}});
  ExpectStandardRows(MakeDhTable(testing::LoadConfigRobot("puma560"), Convention::kStandardDH),
                     {{0, 671.83, 0, 90}, {0, 0, 431.8, 0}, {0, 150.05, 20.3, -90},
                      {0, 431.8, 0, 90}, {0, 0, 0, -90}, {0, 0, 0, 0}});
}

TEST(ExportsDhTable, ModifiedDhOfTheA465IsRoboDksTableWithReaKLengths) {
  // RoboDK rows (alpha deg, a mm, d mm, theta0 deg): (0,0,330,0) (-90,0,0,-90) (0,305,0,-90) (-90,0,330,0)
  // (90,0,0,0) (-90,0,76,180); RoboDK rounds 330.2, 304.8 and 76.2 to whole millimetres.
  const DhTable table = MakeDhTable(testing::LoadConfigRobot("crs_a465"), Convention::kModifiedDH);
  const Rows robodk = {{0, 0, 330.2, 0}, {-90, 0, 0, -90}, {0, 304.8, 0, -90},
                       {-90, 0, 330.2, 0}, {90, 0, 0, 0}, {-90, 0, 76.2, 180}};
  ASSERT_EQ(table.rows.size(), 6u);
  for (size_t i = 0; i < 6; ++i) {
    SCOPED_TRACE("joint " + std::to_string(i + 1));
    EXPECT_NEAR(table.rows[i].alpha_deg, robodk[i][0], 1e-12);
    EXPECT_NEAR(table.rows[i].a_mm, robodk[i][1], 1e-9);
    EXPECT_NEAR(table.rows[i].d_mm, robodk[i][2], 1e-9);
    EXPECT_NEAR(table.rows[i].theta_offset_deg, robodk[i][3], 1e-12);
  }
  EXPECT_EQ(table.flange_a_mm, 0.0);
  EXPECT_EQ(table.flange_alpha_deg, 0.0);
  EXPECT_FALSE(table.has_beta);
}

TEST(ExportsDhTable, ConvertsFromEitherConvention) {
  // A modified-DH model tabulated as standard DH gives the standard-DH file's numbers back.
  const RobotModel puma = testing::LoadConfigRobot("puma560");
  const DhTable direct = MakeDhTable(puma, Convention::kStandardDH);
  const DhTable converted = MakeDhTable(ToModifiedDH(puma), Convention::kStandardDH);
  ASSERT_EQ(converted.rows.size(), direct.rows.size());
  for (size_t i = 0; i < direct.rows.size(); ++i) {
    EXPECT_EQ(converted.rows[i].d_mm, direct.rows[i].d_mm);
    EXPECT_EQ(converted.rows[i].a_mm, direct.rows[i].a_mm);
    EXPECT_EQ(converted.rows[i].alpha_deg, direct.rows[i].alpha_deg);
    EXPECT_EQ(converted.rows[i].theta_offset_deg, direct.rows[i].theta_offset_deg);
  }
}

// The numbers of the joint rows of a text table, by joint.
Rows TextRows(const std::string& text, int joints) {
  Rows rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream cells(line);
    int joint = 0;
    std::string parameterisation;
    if (!(cells >> joint >> parameterisation) || joint != static_cast<int>(rows.size()) + 1) continue;
    std::vector<double> values;
    double v;
    while (cells >> v) values.push_back(v);
    rows.push_back(values);
    if (joint == joints) break;
  }
  return rows;
}

TEST(ExportsDhTable, TextReadsBackToItsPrintedPrecision) {
  const RobotModel calibrated = testing::CalibratedA465();
  const DhTable table = MakeDhTable(calibrated, Convention::kStandardDH);
  ASSERT_TRUE(table.has_beta);
  const std::string text = exports::DhTableText(table);
  EXPECT_NE(text.find("theta_offset [deg]"), std::string::npos) << text;
  EXPECT_NE(text.find("d [mm]"), std::string::npos) << text;
  EXPECT_NE(text.find("beta [deg]"), std::string::npos) << text;
  EXPECT_NE(text.find("hayati"), std::string::npos) << text;
  const Rows rows = TextRows(text, 6);
  ASSERT_EQ(rows.size(), 6u) << text;
  for (int i = 0; i < 6; ++i) {
    const Link& link = calibrated.links[i];
    ASSERT_EQ(rows[i].size(), 5u) << text;
    EXPECT_NEAR(rows[i][0], link.theta_offset * 180 / M_PI, 0.5e-7);
    EXPECT_NEAR(rows[i][1], link.d * 1000, 0.5e-6);
    EXPECT_NEAR(rows[i][2], link.a * 1000, 0.5e-6);
    EXPECT_NEAR(rows[i][3], link.alpha * 180 / M_PI, 0.5e-7);
    EXPECT_NEAR(rows[i][4], link.beta * 180 / M_PI, 0.5e-7);
  }
  // Base and tool are there too, mm and deg.
  std::istringstream in(text.substr(text.find("\n    base")));
  std::string name;
  double x_mm, y_mm, z_mm, roll_deg, pitch_deg, yaw_deg;
  ASSERT_TRUE(in >> name >> x_mm >> y_mm >> z_mm >> roll_deg >> pitch_deg >> yaw_deg) << text;
  EXPECT_NEAR(x_mm, calibrated.base.x * 1000, 0.5e-6);
  EXPECT_NEAR(yaw_deg, calibrated.base.yaw * 180 / M_PI, 0.5e-7);
}

std::vector<std::vector<std::string>> CsvRows(const std::string& csv) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream row(line);
    std::string cell;
    while (std::getline(row, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    rows.push_back(cells);
  }
  return rows;
}

TEST(ExportsDhTable, CsvReadsBackExactly) {
  const RobotModel mdh = ToModifiedDH(testing::CalibratedA465());
  const DhTable table = MakeDhTable(mdh, Convention::kModifiedDH);
  const auto rows = CsvRows(exports::DhTableCsv(table));
  ASSERT_GE(rows.size(), 11u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"joint", "parameterisation", "alpha(i-1)_deg", "a(i-1)_mm",
                                               "beta(i-1)_deg", "theta_offset(i)_deg", "d(i)_mm"}));
  for (int i = 0; i < 6; ++i) {
    const std::vector<std::string>& r = rows[1 + i];
    ASSERT_EQ(r.size(), 7u);
    EXPECT_EQ(std::stod(r[2]), table.rows[i].alpha_deg);
    EXPECT_EQ(std::stod(r[3]), table.rows[i].a_mm);
    EXPECT_EQ(std::stod(r[4]), table.rows[i].beta_deg);
    EXPECT_EQ(std::stod(r[5]), table.rows[i].theta_offset_deg);
    EXPECT_EQ(std::stod(r[6]), table.rows[i].d_mm);
    // And the values are the model's, to the rounding of one unit conversion.
    EXPECT_NEAR(std::stod(r[6]) / 1000, mdh.links[i].d, 1e-15);
  }
  EXPECT_EQ(rows[7][0], "flange");
  EXPECT_EQ(std::stod(rows[7][3]), table.flange_a_mm);
  EXPECT_TRUE(rows[8].empty() || rows[8][0].empty());
  EXPECT_EQ(rows[9][0], "frame");
  EXPECT_EQ(rows[11][0], "tool");
  EXPECT_NEAR(std::stod(rows[11][3]) / 1000, mdh.tool.z, 1e-15);
}

TEST(ExportsDhTable, RefusesAConversionThatDoesNotExist) {
  RobotModel model = testing::LoadConfigRobot("puma560");
  model.links[5].beta_is_parameter = true;  // a Hayati last link: modified DH has no beta at the flange
  model.links[5].d_is_parameter = false;
  model.links[5].beta = 1e-3;
  EXPECT_NO_THROW(MakeDhTable(model, Convention::kStandardDH));
  EXPECT_THROW(MakeDhTable(model, Convention::kModifiedDH), std::invalid_argument);
}

}  // namespace
}  // namespace rmc

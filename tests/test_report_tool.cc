// rmc-solve --report end to end, as a user runs it: the report folder is created with both files, the --json output
// carries the report's data, and a report path that is a file is bad input (exit 2, before the solve, the file
// untouched), one that cannot be created a failure (exit 1).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rmc/core/campaign_file.h"
#include "rmc/core/robot_file.h"
#include "test_files.h"
#include "test_report_fixtures.h"

namespace rmc::report {
namespace {

using ::testing::HasSubstr;
using testing::ShellQuote;

const std::string kSolve = std::string(RMC_BINARY_DIR) + "/tools/rmc-solve";

class ReportTool : public testing::FolderTest {
 protected:
  ReportTool() : FolderTest("rmc_test_report_tool_") {}

  void SetUp() override {
    FolderTest::SetUp();
    ASSERT_TRUE(std::filesystem::exists(kSolve)) << kSolve << " is missing: build rmc-solve first";
    CampaignTruth truth;
    const ReportInputs in = testing::SmallReportInputs(true, &truth);
    SaveCampaignFile(in.campaign, Path("campaign.csv"));
    SaveTruthFile(truth, Path("truth.csv"));
    SaveRobotFile(in.nominal, Path("nominal.yaml"));
  }

  // rmc-solve on the saved campaign with `extra` arguments; the exit code, stdout in *out and stderr in *err.
  int Solve(const std::vector<std::string>& extra, std::string* out, std::string* err) {
    std::string command = ShellQuote(kSolve) + " " + ShellQuote(Path("campaign.csv")) + " --robot " +
                          ShellQuote(Path("nominal.yaml"));
    for (const std::string& argument : extra) command += " " + ShellQuote(argument);
    command += " >" + ShellQuote(Path("stdout")) + " 2>" + ShellQuote(Path("stderr"));
    const int status = std::system(command.c_str());
    *out = Read(Path("stdout"));
    *err = Read(Path("stderr"));
    return status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
};

TEST_F(ReportTool, WritesTheReportAndPutsItsDataIntoTheJson) {
  std::string out, err;
  const std::string dir = Path("new/report");
  ASSERT_EQ(Solve({"--truth", Path("truth.csv"), "--validate", "100", "--report", dir, "--json", "--progress"}, &out,
                  &err),
            0)
      << err;
  EXPECT_TRUE(std::filesystem::is_regular_file(dir + "/index.html"));
  EXPECT_TRUE(std::filesystem::is_regular_file(dir + "/report.json"));
  EXPECT_THAT(err, HasSubstr("writing the report to"));
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_EQ(j["report"], dir);
  ASSERT_FALSE(j["parameters"].empty());
  const nlohmann::json& p = j["parameters"][0];
  EXPECT_DOUBLE_EQ(p["interval_95"][1].get<double>(), p["deviation"].get<double>() + 1.96 * p["sigma"].get<double>());
  EXPECT_EQ(j["residuals"]["per_placement"].size(), 3u);
  EXPECT_EQ(j["placement_geometry"].size(), 3u);
  EXPECT_EQ(j["validation"]["per_pose_calibrated_error_m"].size(), 100u);
  // The report's own JSON has the same parameters as rmc-solve's.
  const nlohmann::json report = nlohmann::json::parse(Read(dir + "/report.json"));
  EXPECT_EQ(report["parameters"].size(), j["parameters"].size());
  EXPECT_EQ(report["parameters"][0]["deviation"], p["deviation"]);
}

TEST_F(ReportTool, AFileWhereTheFolderShouldBeIsBadInput) {
  const std::string file = Write("taken", "keep me");
  std::string out, err;
  EXPECT_EQ(Solve({"--report", file}, &out, &err), 2);
  EXPECT_THAT(err, HasSubstr("--report"));
  EXPECT_THAT(err, HasSubstr("is not a folder"));
  EXPECT_TRUE(out.empty()) << "refused before the solve, nothing printed: " << out;
  EXPECT_EQ(Read(file), "keep me");
}

TEST_F(ReportTool, AFolderThatCannotBeCreatedIsAFailure) {
  Write("taken", "keep me");
  std::string out, err;
  EXPECT_EQ(Solve({"--report", Path("taken/report")}, &out, &err), 1);
  EXPECT_THAT(err, HasSubstr("cannot be created"));
  EXPECT_EQ(Read(Path("taken")), "keep me");
}

}  // namespace
}  // namespace rmc::report

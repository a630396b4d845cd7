// rmc-solve checks its own answer (docs/calibration.md, "How rmc checks its answer"), run as a user runs it: the
// predicted accuracy in --json agrees with the truth of a simulation, misread graduations edited into a campaign
// file are named with their lines, and a calibration its checks do not trust is not written and exits 1.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rmc {
namespace {

namespace fs = std::filesystem;

const std::string kSourceDir = RMC_SOURCE_DIR;
const std::string kToolsDir = std::string(RMC_BINARY_DIR) + "/tools";

struct Outcome {
  int exit_code = -1;
  std::string out;
  std::string err;
};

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

class SolveChecksTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("rmc-test-checks-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    if (!HasFailure()) fs::remove_all(dir_, ignored);
  }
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
  void Simulate(const std::string& plan, const std::string& seed) {
    const Outcome sim = Run("rmc-sim", {kSourceDir + "/config/campaigns/" + plan, "--out", "campaign.csv", "--truth",
                                        "truth.csv", "--nominal-robot", "nominal.yaml", "--seed", seed});
    ASSERT_EQ(sim.exit_code, 0) << sim.err;
  }
  fs::path dir_;
};

TEST_F(SolveChecksTest, PredictedAccuracyAgreesWithTheTruth) {
  for (const char* seed : {"1", "2", "3"}) {
    Simulate("a465_lab_quick.yaml", seed);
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

TEST_F(SolveChecksTest, MisreadGraduationsAreNamedWithTheirLines) {
  Simulate("a465_lab_quick.yaml", "4");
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
TEST_F(SolveChecksTest, AWorseCalibrationIsNotWrittenAndExitsOne) {
  Simulate("a465_lab_16.yaml", "1003");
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

// The lab system end to end (issue 5): rmc-labsim (the A465's controller on a pseudo-terminal, the camera, the
// displacement sensor, the operator), a465-bridge over that serial line and rmcd, on one LCM URL, run by
// scripts/simulated-lab through a three-placement campaign (config/campaigns/a465_lab_quick.yaml: 57 images):
//  - the identified parameters against the simulator's ground truth: each within 4.5 sigma of what the data can
//    identify of it (rmc-solve --truth's noise-free deviation), and their normalised errors consistent with the
//    reported sigmas;
//  - rmc-solve --lcm-log on rmcd's recorded log reproduces the daemon's result exactly;
//  - the same with faults injected (dropped, corrupt frames, a stalled camera, a lost move acknowledgement, noise
//    and a disconnect on the serial line), and with rmcd SIGKILLed mid-campaign and started again: every image
//    measured exactly once.
// The processes talk over UDP multicast (docs/messages.md, "Providers"): without a multicast route the test skips.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "rmc/core/statistical_tests.h"
#include "rmc/lab/lcm_subscription.h"

namespace rmc {
namespace {

namespace fs = std::filesystem;

const std::string kSource = RMC_SOURCE_DIR;
const std::string kBinary = RMC_BINARY_DIR;
constexpr int kImages = 57;  // a465_lab_quick.yaml: 3 placements x (1 + 10 steps + 8 turns)

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

nlohmann::json ReadJson(const fs::path& path) {
  const std::string text = ReadText(path);
  EXPECT_FALSE(text.empty()) << path;
  return text.empty() ? nlohmann::json::object() : nlohmann::json::parse(text);
}

// A port of our own for each run, from the process id, so that runs at the same time do not hear each other.
int PortFor(int run) { return 20000 + (static_cast<int>(getpid()) % 5000) * 4 + run; }

// Skips unless an LCM message published on this port comes back (a multicast route exists).
bool MulticastWorks(int port, std::string* why) {
  const std::string url = "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    *why = "LCM cannot start " + url + ": no multicast route (docs/messages.md)";
    return false;
  }
  bool echoed = false;
  const lab::LcmSubscription echo(lcm, "RMC_TEST_E2E_ECHO", [&echoed](const void*, int, const std::string&) {
    echoed = true;
  });
  const unsigned char byte = 1;
  for (int i = 0; i < 20 && !echoed; ++i) {
    lcm.publish("RMC_TEST_E2E_ECHO", &byte, 1);
    lcm.handleTimeout(50);
  }
  if (!echoed) *why = "LCM messages on " + url + " do not come back on this host";
  return echoed;
}

struct LabRun {
  int exit_code = -1;
  fs::path out;
  std::string campaign;
  fs::path campaign_dir() const { return out / "rmcd" / campaign; }
};

// scripts/simulated-lab with these extra arguments, into a fresh folder.
LabRun SimulatedLab(const std::string& name, int port, const std::string& extra) {
  LabRun run;
  run.campaign = name;
  run.out = fs::temp_directory_path() / ("rmc-e2e-" + std::to_string(getpid()) + "-" + name);
  fs::remove_all(run.out);
  const std::string command = kSource + "/scripts/simulated-lab --quiet --plan " + kSource +
                              "/config/campaigns/a465_lab_quick.yaml --build " + kBinary + " --out " +
                              run.out.string() + " --campaign " + name + " --port " + std::to_string(port) + " " +
                              extra + " > " + (fs::temp_directory_path() / ("rmc-e2e-" + name + ".log")).string() +
                              " 2>&1";
  const int status = std::system(command.c_str());
  run.exit_code = status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

std::string Diagnostics(const LabRun& run) {
  std::string text = "scripts/simulated-lab exited " + std::to_string(run.exit_code) + "; its output:\n" +
                     ReadText(fs::temp_directory_path() / ("rmc-e2e-" + run.campaign + ".log"));
  for (const char* process : {"labsim", "bridge", "rmcd"}) {
    const std::string log = ReadText(run.out / (std::string(process) + ".stderr"));
    text += "\n--- " + std::string(process) + ".stderr (end):\n" + log.substr(log.size() > 2000 ? log.size() - 2000 : 0);
  }
  return text;
}

// The images of rmcd's campaign file (docs/formats.md, ruler table), by (placement, step): each must be there once.
std::map<std::pair<int, int>, int> ImagesOf(const fs::path& campaign_csv) {
  std::map<std::pair<int, int>, int> count;
  std::ifstream in(campaign_csv);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("ruler,", 0) != 0 || line.rfind("ruler,placement", 0) == 0) continue;
    int placement = 0, step = 0;
    if (std::sscanf(line.c_str(), "ruler,%d,%d,", &placement, &step) == 2) ++count[{placement, step}];
  }
  return count;
}

void ExpectEveryImageOnce(const LabRun& run) {
  const std::map<std::pair<int, int>, int> images = ImagesOf(run.campaign_dir() / "campaign.csv");
  EXPECT_EQ(static_cast<int>(images.size()), kImages) << run.campaign;
  for (const auto& [image, count] : images) {
    EXPECT_EQ(count, 1) << run.campaign << ": placement " << image.first << " step " << image.second;
  }
}

// The daemon's solve (solve.json) and rmc-solve --lcm-log's of its log (solve_offline.json): the same numbers; and
// the identified deviations against what the data can identify of the truth.
void ExpectTheTruthAndTheSameOfflineSolve(const LabRun& run) {
  const nlohmann::json daemon = ReadJson(run.campaign_dir() / "solve.json");
  const nlohmann::json offline = ReadJson(run.out / "solve_offline.json");
  ASSERT_TRUE(daemon.value("success", false)) << daemon.dump(2);
  ASSERT_TRUE(offline.value("success", false));
  std::map<std::string, nlohmann::json> by_name;
  for (const nlohmann::json& p : daemon["parameters"]) by_name[p["name"].get<std::string>()] = p;
  ASSERT_EQ(by_name.size(), offline["parameters"].size());
  int identified = 0, determined = 0;
  double sum_squares = 0.0;
  // Parameters the data hardly inform stay near nominal by the prior: their posterior sigma is the prior's, and
  // the noise moves them far less than that, so they do not enter the mean square below.
  std::set<std::string> prior_dominated;
  for (const nlohmann::json& text : offline["prior_dominated"]) {
    const std::string line = text;
    prior_dominated.insert(line.substr(0, line.find(':')));
  }
  for (const nlohmann::json& p : offline["parameters"]) {
    const std::string name = p["name"];
    ASSERT_EQ(by_name.count(name), 1u) << name;
    // Exactly: the log's campaign is the one the daemon solved, and the solve is deterministic. The sigmas to the
    // last few bits: Ceres' covariance (sparse QR over threads) sums in an order that can differ from run to run.
    EXPECT_EQ(p["deviation"].get<double>(), by_name[name]["deviation"].get<double>()) << name;
    EXPECT_NEAR(p["sigma"].get<double>(), by_name[name]["sigma"].get<double>(),
                1e-12 * by_name[name]["sigma"].get<double>()) << name;
    EXPECT_EQ(p["identifiable"].get<bool>(), by_name[name]["identifiable"].get<bool>()) << name;
    if (!p["identifiable"].get<bool>()) continue;
    ++identified;
    const double error = p["error"].get<double>();  // deviation - noise-free deviation
    const double sigma = p["sigma"].get<double>();
    ASSERT_GT(sigma, 0.0) << name;
    EXPECT_LT(std::abs(error), 4.5 * sigma) << run.campaign << ": " << name << " error " << error << ", sigma " << sigma;
    if (prior_dominated.count(name) != 0) continue;
    ++determined;
    sum_squares += (error / sigma) * (error / sigma);
  }
  // The calibration improves the robot, or says it cannot: its own prediction, and the truth.
  ASSERT_TRUE(daemon["predicted_accuracy"].is_object()) << daemon.dump(2);
  EXPECT_FALSE(daemon["not_better_than_nominal"].get<bool>());
  EXPECT_LT(daemon["predicted_accuracy"]["calibrated"]["rms_m"].get<double>(),
            daemon["predicted_accuracy"]["nominal"]["rms_m"].get<double>());
  EXPECT_LE(offline["validation"]["calibrated"]["rms_m"].get<double>(),
            1.05 * offline["validation"]["nominal"]["rms_m"].get<double>());
  EXPECT_GE(identified, 12) << "the quick lab plan identifies 22 of 30 parameters (rank 22), most near the prior";
  // The normalised errors' mean square: 1 when the reported sigmas are right (a little less with the prior, whose
  // posterior sigma also covers the truth's spread); a chi-square of `determined` degrees of freedom over that
  // number, correlations ignored: its two-sided 99.9 % band.
  ASSERT_GE(determined, 4) << "parameters the data determine better than the prior";
  const double mean_square = sum_squares / determined;
  std::printf("%s: %d identified, %d determined by the data, mean squared normalised error %.2f\n",
              run.campaign.c_str(), identified, determined, mean_square);
  EXPECT_LT(mean_square, ChiSquareQuantile(0.9995, determined) / determined) << run.campaign;
  EXPECT_GT(mean_square, ChiSquareQuantile(0.0005, determined) / determined) << run.campaign;
}

TEST(EndToEnd, SimulatedLabCampaignIdentifiesTheTruthAndTheLogReproducesTheDaemon) {
  std::string why;
  if (!MulticastWorks(PortFor(0), &why)) GTEST_SKIP() << why;
  const LabRun run = SimulatedLab("e2e-plain", PortFor(0), "");
  ASSERT_EQ(run.exit_code, 0) << Diagnostics(run);
  ExpectEveryImageOnce(run);
  ExpectTheTruthAndTheSameOfflineSolve(run);
  for (const char* file : {"calibrated_robot.yaml", "report/index.html", "report/report.json", "campaign.lcmlog"}) {
    EXPECT_TRUE(fs::exists(run.campaign_dir() / file)) << file;
  }
  fs::remove_all(run.out);
}

TEST(EndToEnd, FaultsOnEveryChannelAreRiddenOutWithNothingLostOrTwice) {
  std::string why;
  if (!MulticastWorks(PortFor(1), &why)) GTEST_SKIP() << why;
  const LabRun run = SimulatedLab("e2e-faults", PortFor(1), "--faults");
  ASSERT_EQ(run.exit_code, 0) << Diagnostics(run);
  ExpectEveryImageOnce(run);
  ExpectTheTruthAndTheSameOfflineSolve(run);
  // The faults happened: rmc-labsim says so for each kind it injected.
  const std::string labsim = ReadText(run.out / "labsim.stderr");
  for (const char* seen : {"drop", "corrupt", "stall"}) EXPECT_NE(labsim.find(seen), std::string::npos) << seen;
  fs::remove_all(run.out);
}

TEST(EndToEnd, RmcdKilledMidCampaignResumesFromItsLog) {
  std::string why;
  if (!MulticastWorks(PortFor(2), &why)) GTEST_SKIP() << why;
  const LabRun run = SimulatedLab("e2e-kill", PortFor(2), "--kill-rmcd-after 23");
  ASSERT_EQ(run.exit_code, 0) << Diagnostics(run);
  EXPECT_NE(ReadText(run.out / "rmcd.stderr").find("resumed"), std::string::npos) << Diagnostics(run);
  ExpectEveryImageOnce(run);
  ExpectTheTruthAndTheSameOfflineSolve(run);
  fs::remove_all(run.out);
}

}  // namespace
}  // namespace rmc

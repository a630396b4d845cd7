// The rmcd and rmc-status programs: bad input exits 2 naming file, line and key; rmcd tells systemd READY=1 and
// STATUS= over NOTIFY_SOCKET, refuses a bad configuration on SIGHUP and keeps the old one, stops cleanly on
// SIGTERM; rmc-status --once exits 1 when no status arrives.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <lcm/lcm-cpp.hpp>

namespace {

using ::testing::HasSubstr;

const std::string kRmcd = std::string(RMC_BINARY_DIR) + "/daemon/rmcd/rmcd";
const std::string kStatus = std::string(RMC_BINARY_DIR) + "/daemon/rmcd/rmc-status";
const std::string kConfig = std::string(RMC_SOURCE_DIR) + "/config/";

class Folder {
 public:
  Folder() : path_(std::filesystem::temp_directory_path() / ("rmcd_process_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~Folder() { std::filesystem::remove_all(path_); }
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

std::string GoodConfig(const Folder& folder) {
  return "schema: rmc-rmcd/1\n"
         "plan: " + kConfig + "campaigns/a465_lab.yaml\n"
         "camera: " + kConfig + "cameras/pulnix_1x.yaml\n"
         "ruler: " + kConfig + "rulers/lab_600mm_1mm.yaml\n"
         "sensor: " + kConfig + "sensors/lab_laser_triangulation.yaml\n"
         "lcm_url: memq://\n"
         "output_dir: " + folder.File("campaigns") + "\n"
         "safety: {workspace_min_m: [-0.7, -0.7, 0.1], workspace_max_m: [0.7, 0.7, 0.8], max_joint_step_rad: 1,\n"
         "         heartbeat_stale_s: 2}\n";
}

// Starts `argv` with stdout and stderr to files; returns the pid.
pid_t Spawn(const std::vector<std::string>& argv, const std::string& out, const std::string& err,
            const std::string& notify_socket = "") {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(o, 1);
    ::dup2(e, 2);
    if (notify_socket.empty()) {
      ::unsetenv("NOTIFY_SOCKET");
    } else {
      ::setenv("NOTIFY_SOCKET", notify_socket.c_str(), 1);
    }
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  return pid;
}

int Wait(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Waits up to 20 s for `text` in the file.
bool WaitFor(const std::string& path, const std::string& text) {
  for (int i = 0; i < 400; ++i) {
    if (Read(path).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

TEST(RmcdProcess, BadConfigurationExits2NamingFileLineKey) {
  Folder folder;
  const std::string config = folder.File("rmcd.yaml");
  Write(config, GoodConfig(folder) + "colour: blue\n");
  const pid_t pid = Spawn({kRmcd, "--config", config}, folder.File("out"), folder.File("err"));
  EXPECT_EQ(Wait(pid), 2);
  EXPECT_THAT(Read(folder.File("err")), HasSubstr(config + ":10: colour: "));
  EXPECT_EQ(Wait(Spawn({kRmcd}, folder.File("out"), folder.File("err"))), 2);  // --config is required
  EXPECT_EQ(Wait(Spawn({kRmcd, "--config", folder.File("none.yaml")}, folder.File("out"), folder.File("err"))), 2);
  EXPECT_THAT(Read(folder.File("err")), HasSubstr("none.yaml:1: (file)"));
}

TEST(RmcdProcess, NotifiesReloadsAndStopsCleanly) {
  Folder folder;
  const std::string config = folder.File("rmcd.yaml");
  Write(config, GoodConfig(folder));
  // systemd's side of sd_notify: a datagram socket.
  const std::string socket_path = folder.File("notify");
  const int sock = ::socket(AF_UNIX, SOCK_DGRAM, 0);
  ASSERT_GE(sock, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::snprintf(address.sun_path, sizeof(address.sun_path), "%s", socket_path.c_str());
  ASSERT_EQ(::bind(sock, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
  const pid_t pid = Spawn({kRmcd, "--config", config, "--foreground"}, folder.File("out"), folder.File("err"),
                          socket_path);
  std::string notified;
  for (int i = 0; i < 200 && notified.find("READY=1") == std::string::npos; ++i) {
    char buffer[4096];
    const ssize_t n = ::recv(sock, buffer, sizeof(buffer), MSG_DONTWAIT);
    if (n > 0) notified += std::string(buffer, static_cast<size_t>(n)) + "\n";
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::close(sock);
  EXPECT_THAT(notified, HasSubstr("READY=1"));
  EXPECT_THAT(notified, HasSubstr("STATUS=idle"));
  // Resident memory, idle with the lab's 1280 x 1024 camera (for docs/rmcd.md).
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) std::printf("rmcd idle, %s\n", line.c_str());
  }
  // A bad configuration on SIGHUP is refused and the old one kept.
  Write(config, GoodConfig(folder) + "retries: {capture: -1}\n");
  ::kill(pid, SIGHUP);
  EXPECT_TRUE(WaitFor(folder.File("err"), "kept the old configuration")) << Read(folder.File("err"));
  EXPECT_THAT(Read(folder.File("err")), HasSubstr("retries.capture"));
  Write(config, GoodConfig(folder));
  ::kill(pid, SIGHUP);
  EXPECT_TRUE(WaitFor(folder.File("err"), "SIGHUP: reloaded")) << Read(folder.File("err"));
  ::kill(pid, SIGTERM);
  EXPECT_EQ(Wait(pid), 0);
  EXPECT_THAT(Read(folder.File("err")), HasSubstr("stopped, log closed"));
}

TEST(RmcStatusProcess, OnceWithoutRmcdExits1) {
  Folder folder;
  const pid_t pid = Spawn({kStatus, "--lcm-url", "memq://", "--once", "--timeout", "0.2"}, folder.File("out"),
                          folder.File("err"));
  EXPECT_EQ(Wait(pid), 1);
  EXPECT_THAT(Read(folder.File("err")), HasSubstr("no campaign status on RMC_CAMPAIGN_STATUS within 0.2 s"));
  EXPECT_EQ(Wait(Spawn({kStatus, "--bogus"}, folder.File("out"), folder.File("err"))), 2);
}

// Over real LCM (UDP multicast on this host, a port of this test's own): rmc-status --once sees rmcd's status.
TEST(RmcStatusProcess, OnceShowsRmcdsStatusOverUdpm) {
  const std::string url = "udpm://239.255.76.67:" + std::to_string(20000 + ::getpid() % 20000) + "?ttl=0";
  {
    lcm::LCM probe(url);
    if (!probe.good()) GTEST_SKIP() << "LCM does not start with " << url << " (no multicast route)";
  }
  Folder folder;
  std::string config = GoodConfig(folder);
  config.replace(config.find("lcm_url: memq://"), 16, "lcm_url: \"" + url + "\"");
  Write(folder.File("rmcd.yaml"), config);
  const pid_t rmcd = Spawn({kRmcd, "--config", folder.File("rmcd.yaml")}, folder.File("out"), folder.File("err"));
  ASSERT_TRUE(WaitFor(folder.File("err"), "rmcd: ready")) << Read(folder.File("err"));
  const pid_t status = Spawn({kStatus, "--lcm-url", url, "--once", "--json", "--timeout", "5"},
                             folder.File("status_out"), folder.File("status_err"));
  EXPECT_EQ(Wait(status), 0) << Read(folder.File("status_err"));
  EXPECT_THAT(Read(folder.File("status_out")), HasSubstr("\"state\": \"IDLE\""));
  // Commands: a start is answered "ok" (exit 0), a second start is refused (exit 1, rmcd's reason on stderr).
  EXPECT_EQ(Wait(Spawn({kStatus, "--lcm-url", url, "--start", "p1", "--timeout", "5"}, folder.File("status_out"),
                       folder.File("status_err"))),
            0)
      << Read(folder.File("status_err"));
  EXPECT_THAT(Read(folder.File("status_out")), HasSubstr("WAITING_FOR_PLACEMENT  calibration campaign 'p1'"));
  EXPECT_EQ(Wait(Spawn({kStatus, "--lcm-url", url, "--start", "p2", "--timeout", "5"}, folder.File("status_out"),
                       folder.File("status_err"))),
            1);
  EXPECT_THAT(Read(folder.File("status_err")), HasSubstr("refused: campaign 'p1' is under way"));
  EXPECT_TRUE(std::filesystem::exists(folder.File("campaigns/p1/campaign.lcmlog")));
  EXPECT_EQ(Read(folder.File("campaigns/active-campaign")), "p1\n");
  EXPECT_EQ(Wait(Spawn({kStatus, "--pause", "--abort"}, folder.File("status_out"), folder.File("status_err"))), 2);
  ::kill(rmcd, SIGTERM);
  EXPECT_EQ(Wait(rmcd), 0);
}

}  // namespace

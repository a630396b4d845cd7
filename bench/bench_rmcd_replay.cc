// rmcd's resume after a restart (issue 5: <= 1 s): replaying a campaign log of the full lab campaign's size
// (a465_lab.yaml: 211 images) through the campaign machine. The log is made here: for each image the messages rmcd
// records (move command, status, heartbeat, joint state, capture request, a 1280 x 1024 frame, reading,
// measurement, campaign status), written with CampaignLogWriter to the temporary folder. The frames' bytes are what
// costs: reading (from the page cache, the file just written) and decoding them. Figures: docs/rmcd.md.
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "rmc/lab/lcm_channels.h"
#include "rmc/rmcd/campaign_log.h"
#include "rmc/rmcd/rmcd_config.h"
#include "rmc_lcm/camera_frame_t.hpp"
#include "rmc_lcm/heartbeat_t.hpp"
#include "rmc_lcm/joint_state_t.hpp"

namespace rmc::lab {
namespace {

template <typename Message>
std::vector<uint8_t> Encode(const Message& m) {
  std::vector<uint8_t> bytes(static_cast<size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

struct LabSizedLog {
  RmcdConfig config = LoadRmcdConfig(std::string(RMC_SOURCE_DIR) + "/config/daemon/rmcd.yaml");
  std::string path = (std::filesystem::temp_directory_path() /
                      ("bench_rmcd_replay_" + std::to_string(::getpid()) + ".lcmlog"))
                         .string();
  int64_t bytes = 0;

  LabSizedLog() {
    CampaignLogWriter writer(path, 0, 0);
    int64_t now = 1'800'000'000'000'000;
    rmc_lcm::camera_frame_t frame;
    frame.schema_version = rmc_lcm::camera_frame_t::SCHEMA_VERSION;
    frame.width = 1280;
    frame.height = 1024;
    frame.stride = 1280;
    frame.encoding = rmc_lcm::camera_frame_t::ENCODING_MONO8;
    frame.data.assign(1280 * 1024, 128);
    frame.data_size = static_cast<int32_t>(frame.data.size());
    rmc_lcm::joint_state_t joints;
    joints.schema_version = rmc_lcm::joint_state_t::SCHEMA_VERSION;
    joints.num_joints = 6;
    joints.actual_rad.assign(6, 0.1);
    joints.commanded_rad.assign(6, 0.1);
    rmc_lcm::heartbeat_t heartbeat;
    heartbeat.schema_version = rmc_lcm::heartbeat_t::SCHEMA_VERSION;
    heartbeat.source = "a465-bridge";
    const std::vector<uint8_t> small(200, 0);  // stands for rmcd's own small messages (replayed as time)
    for (int image = 0; image < 211; ++image) {
      for (int i = 0; i < 5; ++i) writer.Write(channels::kJointState, Encode(joints).data(),
                                                static_cast<int>(Encode(joints).size()), now += 100000);
      writer.Write(channels::kHeartbeat, Encode(heartbeat).data(), static_cast<int>(Encode(heartbeat).size()),
                   now += 1000);
      writer.Write(channels::kMoveCommand, small.data(), static_cast<int>(small.size()), now += 1000);
      writer.Write(channels::kCaptureRequest, small.data(), static_cast<int>(small.size()), now += 1000);
      frame.sequence = frame.request_id = image + 1;
      const std::vector<uint8_t> encoded = Encode(frame);
      writer.Write(channels::kCameraFrame, encoded.data(), static_cast<int>(encoded.size()), now += 1000);
      writer.Write(channels::kCampaignStatus, small.data(), static_cast<int>(small.size()), now += 1000);
    }
    bytes = static_cast<int64_t>(std::filesystem::file_size(path));
  }
  ~LabSizedLog() { std::filesystem::remove(path); }
};

void BM_ReplayLabSizedLog(benchmark::State& state) {
  static const LabSizedLog log;
  for (auto _ : state) {
    const ReplayResult replay = ReplayCampaignLog(log.path, log.config);
    benchmark::DoNotOptimize(replay.read.events);
  }
  state.counters["log_MB"] = static_cast<double>(log.bytes) / 1e6;
}
BENCHMARK(BM_ReplayLabSizedLog)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rmc::lab

// What one capture request costs the lab simulator with the lab's camera (config/labsim/a465_lab.yaml: 1280 x 1024,
// its distortion, blur 0.7 px, shot and read noise): rendering the frame at the camera pose over the ruler, encoding
// it (PNG at level 1, or raw MONO8), and the displacement reading. docs/labsim.md has the figures.
#include <benchmark/benchmark.h>

#include <chrono>
#include <string>

#include "rmc/core/rigid_transform.h"
#include "rmc/labsim/labsim_config.h"
#include "rmc/labsim/simulated_camera.h"
#include "rmc/labsim/simulated_lab.h"

namespace rmc::lab {
namespace {

struct Rig {
  explicit Rig(bool png) : config(Load(png)), lab(config), camera(config) {
    lab.PlaceRuler(0);
    pose = lab.CameraInRuler(lab.TaughtJoints(0));
  }
  static LabsimConfig Load(bool png) {
    LabsimConfig loaded = LoadLabsimConfig(std::string(RMC_SOURCE_DIR) + "/config/labsim/a465_lab.yaml");
    loaded.png = png;
    return loaded;
  }
  LabsimConfig config;
  SimulatedLab lab;
  SimulatedCamera camera;
  std::optional<Eigen::Isometry3d> pose;
};

void Capture(benchmark::State& state, bool png) {
  Rig rig(png);
  rmc_lcm::capture_request_t request{};
  request.want_frame = true;
  request.want_displacement = true;
  int64_t bytes = 0;
  for (auto _ : state) {
    ++request.request_id;
    const CaptureAnswer answer = rig.camera.Capture(request, rig.pose, std::chrono::steady_clock::now());
    bytes = answer.frame->data_size;
    benchmark::DoNotOptimize(bytes);
  }
  state.counters["frame_bytes"] = static_cast<double>(bytes);
}

void BM_CapturePng(benchmark::State& state) { Capture(state, true); }
void BM_CaptureMono8(benchmark::State& state) { Capture(state, false); }
BENCHMARK(BM_CapturePng)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CaptureMono8)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rmc::lab

// Issue 5's transport target: no camera frame lost or reordered over 10,000 frames at 30 Hz on loopback. One
// thread publishes camera_frame_t messages the size of the lab camera's (1280 x 1024 MONO8, 1.3 MB, the largest a
// camera sends; PNG frames are half that) at a steady 30 Hz on the lab's LCM provider (UDP multicast with ttl=0,
// LCM's 4 MB receive buffer as rmcd's configuration asks); a second LCM instance receives them through
// rmc::lab::LcmSubscription and DecodeMessage, as rmcd does, and checks the sequence numbers. Counters: frames
// received, lost (a gap in the sequence), reordered (a number below one seen before), undecodable.
//
//   build/bench/bench_lab_frame_stream --benchmark_filter='/10000/'     # 10,000 frames: 5.6 minutes
//   build/bench/bench_lab_frame_stream --benchmark_filter='/300/'       # 10 s
// Without a multicast route (docs/messages.md, "Providers") the benchmark reports the error and skips.
#include <unistd.h>

#include <atomic>
#include <optional>
#include <chrono>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>
#include <lcm/lcm-cpp.hpp>

#include "rmc/lab/lcm_decode.h"
#include "rmc/lab/lcm_subscription.h"
#include "rmc_lcm/camera_frame_t.hpp"

namespace {

constexpr int kWidth = 1280, kHeight = 1024;
constexpr double kRateHz = 30.0;

void BM_CameraFramesAt30HzOnLoopback(benchmark::State& state) {
  const int frames = static_cast<int>(state.range(0));
  const std::string url = "udpm://239.255.76.67:" + std::to_string(21000 + getpid() % 4000) +
                          "?ttl=0&recv_buf_size=4194304";
  lcm::LCM sender(url), receiver(url);
  if (!sender.good() || !receiver.good()) {
    state.SkipWithError(("LCM cannot start " + url + ": no multicast route?").c_str());
    return;
  }
  int64_t received = 0, lost = 0, reordered = 0, undecodable = 0, last = -1;
  const rmc::lab::LcmSubscription subscription(
      receiver, "RMC_BENCH_CAMERA_FRAME", [&](const void* data, int size, const std::string& channel) {
        std::string error;
        const std::optional<rmc_lcm::camera_frame_t> frame =
            rmc::lab::DecodeMessage<rmc_lcm::camera_frame_t>(channel, data, size, &error);
        if (!frame) {
          ++undecodable;
          return;
        }
        ++received;
        if (frame->sequence < last) {
          ++reordered;
        } else {
          lost += frame->sequence - last - 1;
          last = frame->sequence;
        }
      });
  rmc_lcm::camera_frame_t frame;
  frame.schema_version = rmc_lcm::camera_frame_t::SCHEMA_VERSION;
  frame.camera = "bench";
  frame.width = kWidth;
  frame.height = kHeight;
  frame.stride = kWidth;
  frame.encoding = rmc_lcm::camera_frame_t::ENCODING_MONO8;
  frame.data.assign(static_cast<size_t>(kWidth) * kHeight, 128);
  frame.data_size = static_cast<int32_t>(frame.data.size());
  for (auto _ : state) {
    std::atomic<bool> sending{true};
    std::thread publisher([&] {
      const auto start = std::chrono::steady_clock::now();
      for (int k = 0; k < frames; ++k) {
        std::this_thread::sleep_until(start + std::chrono::microseconds(static_cast<int64_t>(k * 1e6 / kRateHz)));
        frame.sequence = k;
        frame.request_id = k + 1;
        sender.publish("RMC_BENCH_CAMERA_FRAME", &frame);
      }
      sending = false;
    });
    while (sending || receiver.handleTimeout(200) > 0) {
      if (sending) receiver.handleTimeout(50);
    }
    publisher.join();
  }
  // Frames after the last one received never showed a gap: count them as lost too.
  lost += frames - 1 - last;
  state.counters["frames"] = frames;
  state.counters["received"] = static_cast<double>(received);
  state.counters["lost"] = static_cast<double>(lost);
  state.counters["reordered"] = static_cast<double>(reordered);
  state.counters["undecodable"] = static_cast<double>(undecodable);
}
BENCHMARK(BM_CameraFramesAt30HzOnLoopback)->Arg(300)->Arg(10000)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

}  // namespace

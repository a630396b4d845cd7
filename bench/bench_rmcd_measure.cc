// rmcd's work from a camera frame received to its measurement ready to publish (issue 5: <= 5 ms for a 1280 x 1024
// frame): decoding the camera_frame_t bytes, the image, the vision measurement with the displacement reading and
// the prior rmcd gives, and encoding the ruler_measurement_t. On one core (OpenCV's threads off), the lab's camera
// and ruler files. Figures: docs/rmcd.md, "Performance".
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "rmc/lab/lcm_channels.h"
#include "rmc/lab/lcm_decode.h"
#include "rmc/rmcd/frame_measurement.h"
#include "rmc/rmcd/rmcd_config.h"
#include "rmc/vision/ruler_camera.h"

namespace rmc::lab {
namespace {

constexpr double kStandoffM = 0.05;

// Encoded frames of the lab camera over the ruler, stepping by `step_m` along it.
struct Frames {
  RmcdConfig config = LoadRmcdConfig(std::string(RMC_SOURCE_DIR) + "/config/daemon/rmcd.yaml");
  std::vector<std::vector<uint8_t>> encoded;
  std::vector<double> priors;

  explicit Frames(double step_m) {
    cv::setNumThreads(1);
    const vision::RulerCamera camera(config.ruler, config.camera);
    vision::RenderOptions options;
    options.blur_sigma_px = 1.0;
    options.shot_noise = false;
    options.read_noise_grey = 2.0;
    for (int i = 0; i < 8; ++i) {
      const double x = 0.0120 + i * step_m + 3e-6 * (i % 3);
      const cv::Mat image =
          camera.Render(vision::PerpendicularPose(x, 0.0015, kStandoffM, 0.01), options, 7 + static_cast<uint64_t>(i))
              .image;
      rmc_lcm::camera_frame_t f;
      f.schema_version = rmc_lcm::camera_frame_t::SCHEMA_VERSION;
      f.utime = 0;
      f.sequence = i + 1;
      f.request_id = i + 1;
      f.camera = "bench";
      f.exposure_start_utime = 0;
      f.exposure_s = 0.005;
      f.gain_db = 0.0;
      f.width = image.cols;
      f.height = image.rows;
      f.stride = image.cols;
      f.encoding = rmc_lcm::camera_frame_t::ENCODING_MONO8;
      f.data.assign(image.data, image.data + image.total());
      f.data_size = static_cast<int32_t>(f.data.size());
      std::vector<uint8_t> bytes(static_cast<size_t>(f.getEncodedSize()));
      f.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
      encoded.push_back(std::move(bytes));
      priors.push_back(0.0120 + i * step_m);
    }
  }
};

void FrameToMeasurement(benchmark::State& state, const Frames& frames) {
  FrameMeasurement measurement(frames.config);
  size_t i = 0;
  for (auto _ : state) {
    const std::vector<uint8_t>& bytes = frames.encoded[i % frames.encoded.size()];
    std::string error;
    std::optional<rmc_lcm::camera_frame_t> frame = DecodeMessage<rmc_lcm::camera_frame_t>(
        channels::kCameraFrame, bytes.data(), static_cast<int>(bytes.size()), &error);
    MeasureRequest request;
    request.request_id = frame->request_id;
    request.frame = std::move(*frame);
    request.distance_m = kStandoffM;
    request.prior_axis_x_m = frames.priors[i % frames.priors.size()];
    const rmc_lcm::ruler_measurement_t m = measurement.Measure(request, 0);
    if (m.status != rmc_lcm::ruler_measurement_t::STATUS_OK) state.SkipWithError(m.reason.c_str());
    std::vector<uint8_t> out(static_cast<size_t>(m.getEncodedSize()));
    m.encode(out.data(), 0, static_cast<int>(out.size()));
    benchmark::DoNotOptimize(out.data());
    ++i;
  }
}

// Steps of one graduation (1 mm): the measurer tracks the previous frame's lines.
void BM_FrameToMeasurementTracked(benchmark::State& state) {
  static const Frames frames(1e-3);
  FrameToMeasurement(state, frames);
}
BENCHMARK(BM_FrameToMeasurementTracked)->Unit(benchmark::kMillisecond);

// The campaigns' steps of 10 mm: every frame is a new view (tracking fails, detection afresh).
void BM_FrameToMeasurementCampaignStep(benchmark::State& state) {
  static const Frames frames(10e-3);
  FrameToMeasurement(state, frames);
}
BENCHMARK(BM_FrameToMeasurementCampaignStep)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rmc::lab

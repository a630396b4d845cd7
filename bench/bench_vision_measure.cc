// Speed of the ruler measurement (vision/include/rmc/vision/ruler_measurement.h) on 1280 x 1024 frames of the
// synthetic ruler camera (the lab's camera and ruler files), on one core (OpenCV's own threads off). Targets
// (issue 4): tracking from the previous frame <= 2 ms, first-frame detection <= 20 ms. Figures: docs/vision.md,
// "Measurement".
#include <benchmark/benchmark.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "rmc/vision/camera_file.h"
#include "rmc/vision/ruler_camera.h"
#include "rmc/vision/ruler_measurement.h"
#include "rmc/vision/vision_files.h"

namespace rmc::vision {
namespace {

constexpr double kStandoffM = 0.05;

// The camera tilted by `tilt_x_rad` about the ruler's x axis through the ruler point (x, y), turned by `yaw_rad`.
Eigen::Isometry3d TiltedPose(double x_m, double y_m, double yaw_rad, double tilt_x_rad) {
  Eigen::Isometry3d pose = PerpendicularPose(x_m, y_m, kStandoffM, yaw_rad);
  pose.linear() = Eigen::AngleAxisd(tilt_x_rad, Eigen::Vector3d::UnitX()).toRotationMatrix() * pose.linear();
  pose.translation() = Eigen::Vector3d(x_m, y_m, 0.0) - kStandoffM * pose.linear().col(2);
  return pose;
}

// Frames of a camera stepping by one pitch along the ruler with small errors, as in an RMC run: perpendicular, or
// tilted by 10 degrees about the ruler's x (the camera's orientation the same along the line, which the priors
// promise with `same_orientation` after the first frame when `announce_orientation`).
struct Sequence {
  RulerSpec ruler = LoadRulerFile(std::string(RMC_SOURCE_DIR) + "/config/rulers/lab_600mm_1mm.yaml");
  CameraModel camera = LoadCameraFile(std::string(RMC_SOURCE_DIR) + "/config/cameras/pulnix_1x.yaml");
  std::vector<cv::Mat> images;
  std::vector<MeasurementPrior> priors;

  Sequence(double tilt_x_rad, bool announce_orientation) {
    cv::setNumThreads(1);
    const RulerCamera synthetic(ruler, camera);
    RenderOptions options;
    options.blur_sigma_px = 1.0;
    options.shot_noise = false;
    options.read_noise_grey = 2.0;
    for (int i = 0; i < 8; ++i) {
      const double x = 0.0120 + i * ruler.pitch_m + 3e-6 * (i % 3);
      const double y = 0.0015 + 2e-6 * (i % 2);
      images.push_back(synthetic.Render(TiltedPose(x, y, 0.01, tilt_x_rad), options, 7 + i).image);
      MeasurementPrior prior;
      prior.axis_x_m = 0.0120 + i * ruler.pitch_m;
      prior.distance_m = kStandoffM;
      prior.same_orientation = announce_orientation && i > 0;
      priors.push_back(prior);
    }
  }
};

const Sequence& Frames() {
  static const Sequence sequence(0.0, false);
  return sequence;
}
const Sequence& TiltedFrames(bool announce_orientation) {
  constexpr double kTenDegreesRad = 10.0 * 3.14159265358979323846 / 180.0;
  static const Sequence announced(kTenDegreesRad, true), unannounced(kTenDegreesRad, false);
  return announce_orientation ? announced : unannounced;
}

// The measurement's options by the benchmark's argument: 0 the perpendicular conversion (no tilt estimated), 1 the
// tilt from the tracked pair and the edge alone, 2 (the default) with the side graduations' 4 more fits.
MeasurementOptions TiltOptions(int64_t tilt) {
  MeasurementOptions options;
  options.estimate_tilt = tilt > 0;
  options.fit_side_graduations = tilt > 1;
  return options;
}

void TrackSequence(benchmark::State& state, const Sequence& frames, const MeasurementOptions& options) {
  RulerMeasurer measurer(frames.ruler, frames.camera, options);
  if (!measurer.Detect(frames.images[0], frames.priors[0]).ok()) throw std::runtime_error("detection failed");
  std::size_t i = 1;
  for (auto _ : state) {
    const RulerMeasurement m = measurer.Track(frames.images[i], frames.priors[i]);
    if (!m.ok()) throw std::runtime_error("tracking failed: " + m.reason);
    // What is timed with the promise must be the carried plane's path.
    if (frames.priors[i].same_orientation && m.plane_carried_frames == 0) {
      throw std::runtime_error("the plane was not carried: " + m.reason);
    }
    benchmark::DoNotOptimize(m.along_px);
    i = (i + 1) % frames.images.size();
    if (i == 0) {
      // Back to the first frame: a jump of 7 pitches the prior announces.
      i = 1;
      state.PauseTiming();
      measurer.Detect(frames.images[0], frames.priors[0]);
      state.ResumeTiming();
    }
  }
}
void BM_TrackFromPreviousFrame(benchmark::State& state) {
  TrackSequence(state, Frames(), TiltOptions(state.range(0)));
}
BENCHMARK(BM_TrackFromPreviousFrame)->Arg(2)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

// A line of a camera tilted 10 degrees about the ruler's x, default options: argument 1 the priors promise the same
// orientation (the plane carried, checked by one side edge either side), 0 they do not (every frame's side fits).
void BM_TrackTiltedLine(benchmark::State& state) {
  TrackSequence(state, TiltedFrames(state.range(0) != 0), MeasurementOptions{});
}
BENCHMARK(BM_TrackTiltedLine)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

void BM_FirstFrameDetection(benchmark::State& state) {
  const Sequence& frames = Frames();
  RulerMeasurer measurer(frames.ruler, frames.camera, TiltOptions(state.range(0)));
  for (auto _ : state) {
    const RulerMeasurement m = measurer.Detect(frames.images[0], frames.priors[0]);
    if (!m.ok()) throw std::runtime_error("detection failed: " + m.reason);
    benchmark::DoNotOptimize(m.along_px);
  }
}
BENCHMARK(BM_FirstFrameDetection)->Arg(2)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rmc::vision

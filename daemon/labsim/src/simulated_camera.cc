// The simulated camera and displacement sensor (simulated_camera.h).
#include "rmc/labsim/simulated_camera.h"

#include <chrono>
#include <cmath>

#include <opencv2/imgcodecs.hpp>

#include "rmc/vision/displacement_sensor.h"

namespace rmc::lab {

namespace {

// The random streams of the camera, each its own seed from the configuration's (mixed by CaptureSeed / StreamSeed),
// so that a fault rule changed in a configuration does not change the images or the other faults.
enum Stream : uint64_t { kDropFrames = 1, kCorruptFrames, kDropReadings, kStall, kImageNoise, kSensorNoise };

int64_t NowUtime() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// A seed per capture and stream: the same configuration seed gives the same images and readings in the same order.
uint64_t CaptureSeed(uint64_t seed, Stream stream, int64_t capture) {
  uint64_t x = seed ^ (stream * 0x9e3779b97f4a7c15ULL) ^ (static_cast<uint64_t>(capture) * 0xbf58476d1ce4e5b9ULL);
  x ^= x >> 31;
  return x * 0x94d049bb133111ebULL;
}
uint64_t StreamSeed(uint64_t seed, Stream stream) { return CaptureSeed(seed, stream, -1); }

// Garbles a frame so that no receiver can take it for an image: half the data is cut off and the rest inverted
// (a PNG then fails its signature and checksums, a raw image its size).
void Corrupt(rmc_lcm::camera_frame_t* frame) {
  frame->data.resize(frame->data.size() / 2);
  for (uint8_t& byte : frame->data) byte = static_cast<uint8_t>(~byte);
  frame->data_size = static_cast<int32_t>(frame->data.size());
}

}  // namespace

SimulatedCamera::SimulatedCamera(const LabsimConfig& config)
    : config_(config),
      ruler_camera_(config.ruler, config.camera),
      drop_frames_(config.camera_faults.drop_frames, StreamSeed(config.seed, kDropFrames)),
      corrupt_frames_(config.camera_faults.corrupt_frames, StreamSeed(config.seed, kCorruptFrames)),
      drop_readings_(config.camera_faults.drop_readings, StreamSeed(config.seed, kDropReadings)),
      stall_(config.camera_faults.stall, StreamSeed(config.seed, kStall)) {}

CaptureAnswer SimulatedCamera::Capture(const rmc_lcm::capture_request_t& request,
                                       const std::optional<Eigen::Isometry3d>& X_ruler_camera,
                                       Clock::time_point now) {
  CaptureAnswer answer;
  const std::string id = "request " + std::to_string(request.request_id);
  if (!stalled(now) && stall_.Next()) {
    Stall(std::chrono::milliseconds(std::llround(config_.camera_faults.stall_s * 1000.0)), now);
    answer.events.push_back(id + ": the camera stalls for " + std::to_string(config_.camera_faults.stall_s) +
                            " s (fault)");
  }
  if (stalled(now)) {
    answer.events.push_back(id + ": not answered, the camera is stalled (fault)");
    return answer;
  }
  ++captures_;
  const int64_t start_utime = NowUtime();
  if (request.want_frame) {
    if (drop_frames_.Next()) {
      // Lost between camera and receiver: it had its number, so the receiver sees a gap in the sequence.
      answer.events.push_back(id + ": frame " + std::to_string(++frame_sequence_) + " dropped (fault)");
    } else {
      rmc_lcm::camera_frame_t frame = MakeFrame(request, X_ruler_camera, start_utime);
      if (corrupt_frames_.Next()) {
        Corrupt(&frame);
        answer.events.push_back(id + ": frame " + std::to_string(frame.sequence) + " corrupted (fault)");
      }
      answer.events.push_back(id + ": frame " + std::to_string(frame.sequence) +
                              (X_ruler_camera ? "" : " (no ruler on the table)"));
      answer.frame = std::move(frame);
    }
  }
  if (request.want_displacement) {
    if (drop_readings_.Next()) {
      answer.events.push_back(id + ": displacement reading dropped (fault)");
    } else {
      answer.reading = MakeReading(request, X_ruler_camera, start_utime);
      answer.events.push_back(id + ": displacement reading " + std::to_string(answer.reading->sequence) + ", " +
                              (answer.reading->status == rmc_lcm::displacement_reading_t::STATUS_OK
                                   ? std::to_string(answer.reading->distance_m * 1000.0) + " mm"
                                   : answer.reading->reason));
    }
  }
  return answer;
}

rmc_lcm::camera_frame_t SimulatedCamera::MakeFrame(const rmc_lcm::capture_request_t& request,
                                                   const std::optional<Eigen::Isometry3d>& X_ruler_camera,
                                                   int64_t start_utime) {
  const vision::CameraModel& camera = config_.camera;
  vision::RenderOptions options = config_.render;
  if (request.exposure_s > 0.0) options.exposure_s = request.exposure_s;
  cv::Mat image;
  if (X_ruler_camera) {
    try {
      image = ruler_camera_.Render(*X_ruler_camera, options, CaptureSeed(config_.seed, kImageNoise, captures_))
                  .image;
    } catch (const vision::RenderError&) {
      // The camera does not look at the ruler plane (turned away, behind it): it sees the dark table.
    }
  }
  if (image.empty()) {
    image = cv::Mat(camera.height_px, camera.width_px, CV_8UC1,
                    cv::Scalar(std::min(255.0, std::max(0.0, camera.black_level_grey))));
  }
  rmc_lcm::camera_frame_t frame;
  frame.schema_version = rmc_lcm::camera_frame_t::SCHEMA_VERSION;
  frame.sequence = ++frame_sequence_;
  frame.request_id = request.request_id;
  frame.camera = config_.camera_name;
  frame.exposure_start_utime = start_utime;
  frame.exposure_s = options.exposure_s.value_or(camera.exposure_s);
  frame.gain_db = 20.0 * std::log10(options.gain);
  frame.width = image.cols;
  frame.height = image.rows;
  if (config_.png) {
    frame.encoding = rmc_lcm::camera_frame_t::ENCODING_PNG;
    frame.stride = 0;
    std::vector<uint8_t> png;
    // Level 1: a fifth of the time of the default level for a few per cent more bytes (docs/labsim.md).
    cv::imencode(".png", image, png, {cv::IMWRITE_PNG_COMPRESSION, 1});
    frame.data = std::move(png);
  } else {
    frame.encoding = rmc_lcm::camera_frame_t::ENCODING_MONO8;
    frame.stride = image.cols;
    frame.data.assign(image.data, image.data + image.total());
  }
  frame.data_size = static_cast<int32_t>(frame.data.size());
  frame.utime = NowUtime();
  return frame;
}

rmc_lcm::displacement_reading_t SimulatedCamera::MakeReading(const rmc_lcm::capture_request_t& request,
                                                             const std::optional<Eigen::Isometry3d>& X_ruler_camera,
                                                             int64_t sample_utime) {
  using Reading = rmc_lcm::displacement_reading_t;
  Reading reading;
  reading.schema_version = Reading::SCHEMA_VERSION;
  reading.sequence = ++reading_sequence_;
  reading.request_id = request.request_id;
  reading.sensor = config_.sensor.name;
  reading.sample_utime = sample_utime;
  reading.sigma_m = config_.sensor.noise_sigma_m;
  reading.distance_m = 0.0;
  if (!X_ruler_camera) {
    reading.status = Reading::STATUS_OUT_OF_RANGE;
    reading.reason = "nothing within the measuring range (no ruler on the table)";
  } else {
    const vision::SensorReading sensed =
        vision::ReadSensorAt(config_.sensor, *X_ruler_camera, CaptureSeed(config_.seed, kSensorNoise, captures_));
    if (sensed.status == vision::SensorStatus::kOk) {
      reading.status = Reading::STATUS_OK;
      reading.distance_m = sensed.distance_m;
    } else {
      reading.status = Reading::STATUS_OUT_OF_RANGE;
      reading.reason = std::string("nothing within the measuring range (") + vision::SensorStatusName(sensed.status) + ")";
    }
  }
  reading.utime = NowUtime();
  return reading;
}

std::optional<cv::Mat> DecodeFrameImage(const rmc_lcm::camera_frame_t& frame, std::string* error) {
  const std::string which = "camera frame " + std::to_string(frame.sequence);
  if (frame.data_size != static_cast<int32_t>(frame.data.size())) {
    *error = which + ": data_size " + std::to_string(frame.data_size) + " but " + std::to_string(frame.data.size()) +
             " bytes";
    return std::nullopt;
  }
  if (frame.width <= 0 || frame.height <= 0) {
    *error = which + ": no image size (" + std::to_string(frame.width) + " x " + std::to_string(frame.height) + ")";
    return std::nullopt;
  }
  if (frame.encoding == rmc_lcm::camera_frame_t::ENCODING_MONO8) {
    const int64_t needed = static_cast<int64_t>(frame.stride) * frame.height;
    if (frame.stride < frame.width || static_cast<int64_t>(frame.data.size()) != needed) {
      *error = which + ": MONO8 " + std::to_string(frame.width) + " x " + std::to_string(frame.height) + " with stride " +
               std::to_string(frame.stride) + " needs " + std::to_string(needed) + " bytes, got " +
               std::to_string(frame.data.size());
      return std::nullopt;
    }
    cv::Mat view(frame.height, frame.width, CV_8UC1, const_cast<uint8_t*>(frame.data.data()),
                 static_cast<std::size_t>(frame.stride));
    return view.clone();
  }
  if (frame.encoding == rmc_lcm::camera_frame_t::ENCODING_PNG) {
    cv::Mat image;
    try {
      image = cv::imdecode(frame.data, cv::IMREAD_GRAYSCALE);
    } catch (const cv::Exception&) {
      image.release();
    }
    if (image.empty()) {
      *error = which + ": " + std::to_string(frame.data.size()) + " bytes do not decode as a PNG image";
      return std::nullopt;
    }
    if (image.cols != frame.width || image.rows != frame.height) {
      *error = which + ": the PNG is " + std::to_string(image.cols) + " x " + std::to_string(image.rows) +
               ", the header says " + std::to_string(frame.width) + " x " + std::to_string(frame.height);
      return std::nullopt;
    }
    return image;
  }
  *error = which + ": encoding " + std::to_string(frame.encoding) + " is not one this program reads (MONO8, PNG)";
  return std::nullopt;
}

}  // namespace rmc::lab

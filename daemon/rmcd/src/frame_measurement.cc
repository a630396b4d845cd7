#include "rmc/rmcd/frame_measurement.h"

#include "rmc/vision/image_files.h"

#include <chrono>
#include <cmath>
#include <exception>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "rmc/vision/image_files.h"

namespace rmc::lab {
namespace {

using Measured = rmc_lcm::ruler_measurement_t;

int8_t StatusOf(vision::MeasurementStatus status) {
  switch (status) {
    case vision::MeasurementStatus::kOk: return Measured::STATUS_OK;
    case vision::MeasurementStatus::kEdgeNotFound: return Measured::STATUS_NO_EDGE;
    case vision::MeasurementStatus::kTooFewGraduations: return Measured::STATUS_TOO_FEW_GRADUATIONS;
    case vision::MeasurementStatus::kBlurred: return Measured::STATUS_BLURRED;
    case vision::MeasurementStatus::kSaturated: return Measured::STATUS_SATURATED;
    case vision::MeasurementStatus::kOccluded: return Measured::STATUS_OCCLUDED;
    default: return Measured::STATUS_FAILED;
  }
}

Measured Unmeasured(const MeasureRequest& request, int64_t now, int8_t status, const std::string& reason) {
  Measured m;
  m.schema_version = Measured::SCHEMA_VERSION;
  m.utime = now;
  m.frame_sequence = request.frame.sequence;
  m.request_id = request.request_id;
  m.placement_index = request.placement;
  m.step_index = request.step;
  m.status = status;
  m.reason = reason;
  m.graduation_index = 0;
  const double nan = std::nan("");
  m.along_offset_m = m.across_offset_m = m.rotation_rad = m.along_offset_px = m.across_offset_px = nan;
  m.distance_m = request.distance_m;
  m.quality = 0.0;
  m.processing_time_s = 0.0;
  return m;
}

}  // namespace

std::optional<cv::Mat> FrameImage(const rmc_lcm::camera_frame_t& frame, std::string* why) {
  const auto bytes = static_cast<int64_t>(frame.data.size());
  if (frame.encoding == rmc_lcm::camera_frame_t::ENCODING_PNG) {
    // Checked whole first (every chunk's CRC, IEND, nothing after): a cut or corrupt frame is never measured.
    const std::vector<unsigned char> encoded(frame.data.begin(), frame.data.end());
    cv::Mat image;
    try {
      image = vision::DecodeImage(encoded, "frame " + std::to_string(frame.sequence));
    } catch (const vision::ImageFileError& error) {
      *why = std::string("the PNG frame does not decode: ") + error.what();
      return std::nullopt;
    }
    if (image.channels() != 1) {
      *why = "the PNG frame is not grey (" + std::to_string(image.channels()) + " channels)";
      return std::nullopt;
    }
    if (image.depth() == CV_16U) image.convertTo(image, CV_8U, 1.0 / 256.0);
    return image;
  }
  const int bytes_per_pixel = frame.encoding == rmc_lcm::camera_frame_t::ENCODING_MONO8    ? 1
                              : frame.encoding == rmc_lcm::camera_frame_t::ENCODING_MONO16 ? 2
                                                                                            : 0;
  if (bytes_per_pixel == 0) {
    *why = "unknown encoding " + std::to_string(static_cast<int>(frame.encoding));
    return std::nullopt;
  }
  if (frame.width <= 0 || frame.height <= 0 ||
      static_cast<int64_t>(frame.stride) < static_cast<int64_t>(frame.width) * bytes_per_pixel ||
      static_cast<int64_t>(frame.stride) * frame.height > bytes) {
    *why = "a " + std::to_string(frame.width) + " x " + std::to_string(frame.height) + " frame of stride " +
           std::to_string(frame.stride) + " does not fit its " + std::to_string(bytes) + " bytes";
    return std::nullopt;
  }
  cv::Mat image(frame.height, frame.width, CV_8UC1);
  for (int v = 0; v < frame.height; ++v) {
    const uint8_t* row = frame.data.data() + static_cast<size_t>(v) * static_cast<size_t>(frame.stride);
    uint8_t* out = image.ptr<uint8_t>(v);
    for (int u = 0; u < frame.width; ++u) {
      // Little-endian 16-bit: the high byte is the second.
      out[u] = bytes_per_pixel == 1 ? row[u] : row[2 * u + 1];
    }
  }
  return image;
}

bool OnlyTranslatedSinceEarlierImages(const RulerPlacement& placement, int step) {
  return step >= 1 && step <= placement.steps;
}

FrameMeasurement::FrameMeasurement(const RmcdConfig& config)
    : measurer_(config.ruler, config.camera), placements_(config.placements) {}

rmc_lcm::ruler_measurement_t FrameMeasurement::Measure(const MeasureRequest& request, int64_t now) {
  const auto start = std::chrono::steady_clock::now();
  std::string why;
  const std::optional<cv::Mat> image = FrameImage(request.frame, &why);
  if (!image) {
    return Unmeasured(request, now, Measured::STATUS_FAILED,
                      "frame " + std::to_string(request.frame.sequence) + ": " + why);
  }
  if (request.first_of_placement) measurer_.Reset();
  vision::MeasurementPrior prior;
  prior.axis_x_m = request.prior_axis_x_m;
  prior.distance_m = request.distance_m;
  // Since the placement's first image (the measurer starts afresh there) a line step has only translated the camera;
  // a repeatability run starts afresh at every image. A placement index out of range promises nothing.
  const bool known_placement = request.placement >= 0 && static_cast<size_t>(request.placement) < placements_.size();
  prior.same_orientation = !request.first_of_placement && known_placement &&
                           OnlyTranslatedSinceEarlierImages(placements_[static_cast<size_t>(request.placement)],
                                                            request.step);
  vision::RulerMeasurement result;
  try {
    result = measurer_.Measure(*image, prior);
  } catch (const std::exception& e) {
    return Unmeasured(request, now, Measured::STATUS_FAILED, e.what());
  }
  if (!result.ok()) {
    return Unmeasured(request, now, StatusOf(result.status),
                      std::string(vision::StatusName(result.status)) + ": " + result.reason);
  }
  if (result.graduation_period != 0) {
    return Unmeasured(request, now, Measured::STATUS_FAILED,
                      "the graduation is known only modulo " + std::to_string(result.graduation_period));
  }
  Measured m = Unmeasured(request, now, Measured::STATUS_OK, "");
  m.graduation_index = result.graduation;
  m.along_offset_m = result.along_m;
  m.across_offset_m = result.edge_m;
  m.rotation_rad = result.rotation_rad;
  m.along_offset_px = result.along_px;
  m.across_offset_px = result.edge_px;
  m.distance_m = result.distance_m;
  m.quality = result.quality.score;
  m.processing_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return m;
}

}  // namespace rmc::lab

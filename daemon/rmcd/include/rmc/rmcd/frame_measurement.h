// Measuring a camera frame for rmcd: the frame's image (raw 8- or 16-bit grey, or PNG) into the vision pipeline's
// RulerMeasurer with the displacement reading as the distance, and the result as a ruler_measurement_t.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "rmc/rmcd/campaign_machine.h"
#include "rmc/rmcd/rmcd_config.h"
#include "rmc/vision/ruler_measurement.h"
#include "rmc_lcm/camera_frame_t.hpp"
#include "rmc_lcm/ruler_measurement_t.hpp"

namespace rmc::lab {

// The 8-bit grey image of a frame (16-bit frames keep their high byte), or nullopt and *why: a size or stride
// that does not match the data, an unknown encoding, a PNG that does not decode.
std::optional<cv::Mat> FrameImage(const rmc_lcm::camera_frame_t& frame, std::string* why);

// Whether image `step` of a placement was reached from the placement's images before it by translations alone, so
// that the camera's orientation relative to the ruler is theirs (the vision measurement's
// MeasurementPrior::same_orientation, which then carries their ruler plane instead of fitting it again): the steps
// 1..steps of CommandedRulerPath's line (constant orientation, whatever step_m, a rise included); not image 0 (the
// first of the placement), not the pivot turns after the line (steps + 1, ...), each of which turns the camera.
// From the placement's structure alone, not from joint angles.
bool OnlyTranslatedSinceEarlierImages(const RulerPlacement& placement, int step);

class FrameMeasurement {
 public:
  // Throws std::invalid_argument for a ruler or camera the vision pipeline refuses.
  explicit FrameMeasurement(const RmcdConfig& config);

  // Never throws: a frame that cannot be measured gets a status that is not OK and a reason.
  rmc_lcm::ruler_measurement_t Measure(const MeasureRequest& request, int64_t now);

 private:
  vision::RulerMeasurer measurer_;
  std::vector<RulerPlacement> placements_;
};

}  // namespace rmc::lab

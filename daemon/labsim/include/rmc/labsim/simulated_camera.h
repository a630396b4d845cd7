// The simulated measurement head: on each capture_request_t, the camera's frame (RulerCamera's image at the camera
// pose over the ruler on the table) and the displacement sensor's reading, as the LCM messages they publish
// (docs/messages.md), with the injected camera faults (dropped or corrupt frames, dropped readings, a stall).
// No LCM here: labsim.h publishes what this returns.
#pragma once

#include <Eigen/Geometry>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "rmc/labsim/fault_rule.h"
#include "rmc/labsim/labsim_config.h"
#include "rmc/vision/ruler_camera.h"
#include "rmc_lcm/camera_frame_t.hpp"
#include "rmc_lcm/capture_request_t.hpp"
#include "rmc_lcm/displacement_reading_t.hpp"

namespace rmc::lab {

struct CaptureAnswer {
  std::optional<rmc_lcm::camera_frame_t> frame;
  std::optional<rmc_lcm::displacement_reading_t> reading;
  std::vector<std::string> events;  // what happened, one line each ("frame 3 dropped (fault)")
};

class SimulatedCamera {
 public:
  using Clock = std::chrono::steady_clock;

  // Builds the camera's ray table (about 0.1 s for 1280 x 1024). Throws vision::RenderError for an invalid camera
  // or ruler.
  explicit SimulatedCamera(const LabsimConfig& config);

  // The answer to `request` with the camera at X_ruler_camera over the ruler on the table (nullopt: no ruler there,
  // the image shows the dark table and the sensor reads out of range). `now` decides whether the camera is stalled.
  CaptureAnswer Capture(const rmc_lcm::capture_request_t& request,
                        const std::optional<Eigen::Isometry3d>& X_ruler_camera, Clock::time_point now);

  // Faults at run time (labsim.h's control commands): the rules replace the configuration's from now on.
  void SetDropFrames(const FaultRule& rule) { drop_frames_.Rearm(rule); }
  void SetCorruptFrames(const FaultRule& rule) { corrupt_frames_.Rearm(rule); }
  void SetDropReadings(const FaultRule& rule) { drop_readings_.Rearm(rule); }
  // The camera and the sensor answer nothing until now + duration.
  void Stall(std::chrono::milliseconds duration, Clock::time_point now) { stalled_until_ = now + duration; }
  bool stalled(Clock::time_point now) const { return now < stalled_until_; }

  int64_t frames_published() const { return frame_sequence_; }
  const vision::RulerCamera& ruler_camera() const { return ruler_camera_; }

 private:
  rmc_lcm::camera_frame_t MakeFrame(const rmc_lcm::capture_request_t& request,
                                    const std::optional<Eigen::Isometry3d>& X_ruler_camera, int64_t start_utime);
  rmc_lcm::displacement_reading_t MakeReading(const rmc_lcm::capture_request_t& request,
                                              const std::optional<Eigen::Isometry3d>& X_ruler_camera,
                                              int64_t sample_utime);

  const LabsimConfig& config_;
  vision::RulerCamera ruler_camera_;
  FaultStream drop_frames_;
  FaultStream corrupt_frames_;
  FaultStream drop_readings_;
  FaultStream stall_;
  Clock::time_point stalled_until_{};
  int64_t frame_sequence_ = 0;    // of the last frame published; the first is 1
  int64_t reading_sequence_ = 0;  // likewise
  int64_t captures_ = 0;          // every capture, for the seeds of image and sensor noise
};

// The image of a frame, checked against its header: nullopt, with *error naming what is wrong (not decodable as
// PNG, a size that disagrees with width x height, an unknown encoding), for a frame a receiver must refuse.
std::optional<cv::Mat> DecodeFrameImage(const rmc_lcm::camera_frame_t& frame, std::string* error);

}  // namespace rmc::lab

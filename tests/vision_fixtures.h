// Cameras and poses shared by the vision tests. (Not test_*.cc: tests/CMakeLists.txt builds each of those as a
// program.)
#pragma once

#include <string>

#include "rmc/vision/camera_model.h"
#include "rmc/vision/ruler_camera.h"
#include "rmc/vision/ruler_spec.h"

namespace rmc::testing {

// The lab's ruler and camera files (config/), as the vision tests load them.
inline const std::string kLabRuler = std::string(RMC_SOURCE_DIR) + "/config/rulers/lab_600mm_1mm.yaml";
inline const std::string kLabCamera = std::string(RMC_SOURCE_DIR) + "/config/cameras/pulnix_1x.yaml";

// The lab camera of docs/vision.md (1X lens, 10 um pixels, 50 mm standoff), cut to `width` x `height` pixels so
// that tests stay fast, principal point in the middle, no distortion unless asked for.
inline vision::CameraModel LabLikeCamera(int width = 320, int height = 256) {
  vision::CameraModel camera;
  camera.name = "test-camera";
  camera.width_px = width;
  camera.height_px = height;
  camera.pixel_pitch_m = 10e-6;
  camera.fx_px = 5000.0;
  camera.fy_px = 5000.0;
  camera.cx_px = 0.5 * (width - 1);
  camera.cy_px = 0.5 * (height - 1);
  camera.exposure_s = 0.01;
  camera.full_well_electrons = 20000.0;
  camera.read_noise_grey = 0.0;
  camera.black_level_grey = 4.0;
  return camera;
}

// A lens with all five of OpenCV's coefficients, of the size real 1X lenses have (well under a pixel of
// distortion at the image centre, a few pixels in the corners).
inline vision::CameraModel DistortedCamera(int width = 320, int height = 256) {
  vision::CameraModel camera = LabLikeCamera(width, height);
  camera.fy_px = 5003.0;
  camera.cx_px += 3.2;
  camera.cy_px -= 1.7;
  camera.distortion = {-0.8, 12.0, 4e-4, -3e-4, -150.0};
  return camera;
}

// What makes images exactly predictable: no noise, no vignetting, no blur.
inline vision::RenderOptions NoiseFree() {
  vision::RenderOptions options;
  options.shot_noise = false;
  options.read_noise_grey = 0.0;
  options.vignetting_power = 0.0;
  return options;
}

// Issue 4's realistic conditions: blur sigma 1 px (or `blur_px`), read noise sigma 2 grey levels and no shot noise (so
// that the noise's sigma is the target's exactly), the renderer's cos^4 vignetting, contrast 150 (its defaults).
inline vision::RenderOptions Realistic(double blur_px = 1.0) {
  vision::RenderOptions options;
  options.blur_sigma_px = blur_px;
  options.shot_noise = false;
  options.read_noise_grey = 2.0;
  return options;
}

}  // namespace rmc::testing

// Step 4 of the synthetic camera (ruler_camera.h): from the reflectance each pixel sees to the 8-bit image the
// sensor reads out. Private to the vision library.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "rmc/vision/camera_model.h"
#include "rmc/vision/ruler_camera.h"

namespace rmc::vision::detail {

// The defocus: `reflectance` (CV_32FC1) holds the mean reflectance of subpixels x subpixels sub-pixels per pixel;
// the lens blurs that (nearly continuous) image with a Gaussian of blur_sigma_px pixels, then each pixel integrates
// over its area. Returns the pixels' reflectance. With subpixels = 1 this is a Gaussian of the pixel grid, which
// misplaces a blurred edge by up to 0.011 px depending on its sub-pixel phase (at sigma 1 px; docs/vision.md);
// with 4 sub-pixels the error is below 0.001 px.
cv::Mat DefocusToPixels(const cv::Mat& reflectance, int subpixels, double blur_sigma_px);

// reflectance: CV_32FC1, the image with `margin` extra pixels on every side (what the defocus blur draws from);
// centre_radius2: x^2 + y^2 of the normalised ray of each of its pixels, row-major. Fills expected_grey (CV_32FC1)
// and image (CV_8UC1), both camera.height_px x camera.width_px. The defocus blur is done before
// (DefocusToPixels): the vignetting falls off far too slowly for the order of the two to matter. Draws its random numbers from `seed` alone.
void ExposeAndReadOut(const CameraModel& camera, const RenderOptions& options, const cv::Mat& reflectance,
                      const std::vector<float>& centre_radius2, int margin, uint64_t seed, cv::Mat* expected_grey,
                      cv::Mat* image);

}  // namespace rmc::vision::detail

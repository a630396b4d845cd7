// Step 1-2 of the synthetic camera (ruler_camera.h): how much of the ruler's reflectance each pixel sees, from the
// geometry alone. Private to the vision library.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include <opencv2/core.hpp>

#include "rmc/vision/ruler_camera.h"
#include "rmc/vision/ruler_spec.h"

namespace rmc::vision::detail {

// The corner ray table of a RulerCamera (RulerCamera::corner_rays()).
struct CornerGrid {
  const std::vector<Eigen::Vector2d>* rays;
  int columns;  // corners per row = pixels per row + 1
  int rows;
};

// Adds weight x (mean reflectance of each pixel, or of each of its subpixels x subpixels equal sub-pixels) to `sum`
// (CV_32FC1, (rows - 1) subpixels x (columns - 1) subpixels), the camera at X_ruler_camera. Sub-pixels are what the
// defocus blur acts on (sensor_response.h). A pixel with a corner whose ray misses the ruler plane (it looks above the horizon, or the lens
// model cannot be inverted there) sees nothing and adds 0.
void AccumulateReflectance(const RulerSpec& ruler, const CornerGrid& grid, const Eigen::Isometry3d& X_ruler_camera,
                           AntiAliasing anti_aliasing, int supersample, int subpixels, float weight, cv::Mat* sum);

}  // namespace rmc::vision::detail

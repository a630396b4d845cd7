// The straight edge of the ruler, refined from the coarse first-frame detection (graduation_detection.h) to a
// fraction of a pixel and a fraction of a milliradian. Private to the vision library.
//
// Why: the dominant gradient orientation of the halved image is off by up to 0.1 degree (the derivative kernels are
// not isotropic on steps that sharp), and the edge's position from a projection is good to a bin (2 px). Over a
// 1280 px frame 0.1 degree is 2 px across, and 0.85 degree (the 3 x 3 Sobel's error near 22.5 degrees) 20 px: enough
// for the projection of the body to take in the table along part of the edge and lose the graduations' period.
// The edge is one long clean step, so its own scanlines give the direction and the position.
#pragma once

#include <opencv2/core.hpp>

#include "graduation_detection.h"

namespace rmc::vision::detail {

// Scanlines across the edge every few pixels along it, each within +-half_window_px of the coarse edge; the step's
// position on each (centroid of its rise, full-resolution raw pixels), then a straight-line fit that drops the
// scanlines 3 x the median residual off it (dust, a finger). `frame` gets the fitted direction and edge_b; false
// (frame unchanged) when too few scanlines show a step of at least min_step_grey.
bool RefineStraightEdge(const cv::Mat& image, bool body_brighter, double min_step_grey, RulerInImage* frame);

}  // namespace rmc::vision::detail

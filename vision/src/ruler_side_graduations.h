// The edges of one graduation on either side of the tracked pair, far out, fitted only to sharpen the ruler plane's
// orientation (the ruler measurement's tilt, ruler_plane_pose.h). Private to the vision library.
//
// The tilt about the ruler's x axis shows only as the convergence of the graduations. From the tracked pair, a pitch
// (100 px) apart, it is known to ~2.5 mrad, which at a 15 degree tilt misreads an edge offset of 2.3 mm by 1.7 um;
// graduations some 1000 px apart cut that tenfold, and their known positions along the edge give the tilt about the
// ruler's y by the vanishing point. Where they are is predicted from the pair's plane (then found by a 1-D search
// of the profile across the predicted line), so no tracking is needed.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "edge_ideal_pixels.h"
#include "edge_step_fit.h"
#include "rmc/vision/ruler_measurement.h"
#include "ruler_plane_pose.h"

namespace rmc::vision::detail {

// Where the ruler is, as the tracked pair says.
struct PairGeometry {
  RulerOrientation orientation;
  double distance_m = 0.0;
  double along_m = 0.0;  // c_x minus the centre line of the first graduation of the pair (pair[1] is one pitch on)
  double edge_m = 0.0;   // c_y
  int first_index = 0;   // the number of the pair's first graduation (absolute, or modulo the mark period)
  // Graduations that exist, relative to the pair's first: [lowest, highest] (the ruler's ends when the index is
  // absolute; otherwise as wide as the image could show).
  int lowest = -1000;
  int highest = 1000;
};

struct SideFitSettings {
  double blur_px = 1.0;           // the fitted blur, sizes the windows
  double min_contrast_grey = 0.0;  // an edge with less is not a graduation's (partly off the bar, a shadow)
  // The check of a carried plane (MeasurementPrior::same_orientation) needs less: the lower edge alone of each side
  // graduation and every fourth scanline, an eighth of the full fits' work.
  bool lower_edge_only = false;
  int scanline_step = 1;  // every scanline: the tilt about the ruler's x is limited by the side fits' angles
};

// Both edges of one graduation on either side of the pair, the one whose fit window lies in the image and tells
// most about the convergence (long and far out; the next best when its fits are refused); the fits that succeed,
// as lines in ideal pixels, x_m from the centre line of the pair's first graduation. Fits that fail are left out:
// they only refine what the pair already gives.
std::vector<GraduationEdgeLine> FitSideGraduations(const cv::Mat& image, const IdealPixelMap& ideal,
                                               const CameraModel& camera, const RulerSpec& ruler,
                                               const MeasurementOptions& options, const PairGeometry& pair,
                                               const SideFitSettings& settings);

}  // namespace rmc::vision::detail

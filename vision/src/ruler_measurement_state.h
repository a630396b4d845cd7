// What the ruler measurement (ruler_measurement.h) keeps from frame to frame, and the steps shared by detection
// and tracking. Private to the vision library.
#pragma once

#include <array>
#include <optional>
#include <string>

#include <opencv2/core.hpp>
#include <visp3/me/vpMe.h>

#include "edge_ideal_pixels.h"
#include "edge_me_tracker.h"
#include "graduation_detection.h"
#include "rmc/vision/ruler_measurement.h"

namespace rmc::vision::detail {

// One of the two graduations tracked next to the principal point (the nearest and its neighbour towards it), by
// ViSP on both of its edges.
struct TrackedGraduation {
  int index = 0;          // its number: absolute, or modulo MeasurerState::period
  double length_m = 0.0;  // its length as the image showed it (the minor length when unclear)
  MovingEdgeLine lower;   // the edge x = k pitch - width / 2
  MovingEdgeLine upper;   // x = k pitch + width / 2
};

// The ruler plane's orientation to carry over (MeasurementPrior::same_orientation): the optical axis in ruler
// coordinates of the frames since the orientation last changed (side-fitted, or checked by side edges), averaged with
// each component weighted by the inverse of its variance. Its x moves with the tilt about the ruler's y, its y and z
// with the tilt about the ruler's x.
struct CarriedPlane {
  Eigen::Array3d weighted_sum = Eigen::Array3d::Zero();
  Eigen::Array3d weight = Eigen::Array3d::Zero();  // rad^-2
  int frames = 0;

  void Add(const Eigen::Vector3d& axis, double about_x_sigma_rad, double about_y_sigma_rad) {
    const double about_x = 1.0 / (about_x_sigma_rad * about_x_sigma_rad);
    const Eigen::Array3d w(1.0 / (about_y_sigma_rad * about_y_sigma_rad), about_x, about_x);
    weighted_sum += w * axis.array();
    weight += w;
    ++frames;
  }
  Eigen::Vector3d axis() const { return Eigen::Vector3d(weighted_sum / weight).normalized(); }
  Eigen::Array3d variance() const { return weight.inverse(); }  // rad^2, of each component of axis()
  void Clear() { *this = CarriedPlane{}; }
};

struct MeasurerState {
  MeasurerState(RulerSpec ruler_in, CameraModel camera_in, MeasurementOptions options_in);

  RulerSpec ruler;
  CameraModel camera;
  MeasurementOptions options;
  IdealPixelMap ideal;
  vpMe graduation_me;  // moving-edge settings of the graduation edges
  vpMe edge_me;        // of the straight edge (sparser sites)

  bool tracking = false;  // the lines below hold the last frame's edges
  RulerInImage frame;     // the ruler's frame in the last frame's image (raw pixels)
  MovingEdgeLine edge;
  std::array<TrackedGraduation, 2> pair;  // pair[1] is the next graduation after pair[0]
  double blur_px = 1.0;                   // last fitted blur, sizes the fit windows

  // c_x of the last measured frame (metres; known modulo period x pitch when period > 0), and the commanded steps
  // told for the frames since then that could not be measured.
  std::optional<double> axis_x_m;
  int period = 0;
  double unmeasured_step_m = 0.0;

  CarriedPlane carried;  // the ruler plane to carry over (MeasurementPrior::same_orientation)

  Eigen::Vector2d principal_point() const { return {camera.cx_px, camera.cy_px}; }
};

// Where c_x is expected in this frame, and whether that is known only modulo a mark period.
struct ExpectedPosition {
  std::optional<double> axis_x_m;
  int period = 0;
  bool from_motion = false;  // the prior says how the ruler moved since the last frame
};
ExpectedPosition ExpectedAxis(const MeasurerState& state, const MeasurementPrior& prior);

// Starts ViSP on the straight edge and on both edges of the graduations whose centre lines are at a0 and
// a0 + pitch (raw pixels, the ruler frame `frame`). False with the reason when a line cannot be started.
bool SeedLines(MeasurerState* state, const cv::Mat& image, const vpImage<unsigned char>& view,
               const RulerInImage& frame, double a0, std::string* why);

// Starts the lines on the graduation `nearest_index` at `nearest_a` and on its neighbour towards the principal
// point, or on the other neighbour when that one is not there (the ends of the ruler). Sets state->pair.
bool SeedAround(MeasurerState* state, const cv::Mat& image, const vpImage<unsigned char>& view,
                const RulerInImage& frame, double nearest_a, int nearest_index, std::string* why);

// Refines the tracked lines in `image`, measures, decides the graduation index, and on success updates the state
// for the next frame. The graduation numbers of state->pair are only provisional on entry.
RulerMeasurement MeasureTrackedLines(MeasurerState* state, const cv::Mat& image, const vpImage<unsigned char>& view,
                                     const MeasurementPrior& prior, bool tracked);

// A result with a failure status.
RulerMeasurement Failure(MeasurementStatus status, const std::string& reason, bool tracked);

}  // namespace rmc::vision::detail

// First-frame detection of the ruler measurement (ruler_measurement.h): where the straight edge and the
// graduations are, to a pixel or so, with no previous frame to start from; and the kinds of the graduations (how
// long they are), which tell the graduation index modulo the mark period. Private to the vision library.
//
// Detection (OpenCV, on the image halved by area averaging):
//   1. the ruler's axes: the dominant gradient orientation modulo 90 degrees (the graduations' edges and the straight
//      edge are perpendicular), from the magnitude-weighted mean of 4 x the gradient angle;
//   2. the straight edge: the largest step of the intensity projections along either axis; its bright side is the
//      ruler body (unless the ruler file says the body is the darker);
//   3. the pitch in pixels: the period of the autocorrelation of the projection along the ruler of the whole body
//      side; then the graduations: dips of the projection over the band where every graduation is dark, each on the
//      pitch grid.
// The projections are anti-aliased (ruler_projection.h), so all of this works at any in-plane rotation.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "rmc/vision/ruler_measurement.h"
#include "rmc/vision/ruler_spec.h"

namespace rmc::vision::detail {

// The ruler's frame in the image, raw pixels: a point p has the coordinates a = along . p (along the ruler) and
// b = across . p (across it, increasing from the edge into the body).
struct RulerInImage {
  Eigen::Vector2d along = Eigen::Vector2d(1.0, 0.0);   // image direction of the ruler's +x
  Eigen::Vector2d across = Eigen::Vector2d(0.0, -1.0);  // of +y
  double edge_b = 0.0;                                  // b of the straight edge
  double pitch_px = 0.0;
  double px_per_m = 0.0;

  Eigen::Vector2d Point(double a, double b) const { return a * along + b * across; }
  double A(const Eigen::Vector2d& p) const { return along.dot(p); }
  double B(const Eigen::Vector2d& p) const { return across.dot(p); }
};

struct DetectedGraduation {
  double a = 0.0;         // its centre line
  double width_px = 0.0;
  int relative = 0;       // index relative to the graduation nearest the principal point
};

struct RulerDetection {
  MeasurementStatus status = MeasurementStatus::kLostTrack;
  std::string reason;
  RulerInImage frame;
  std::vector<DetectedGraduation> graduations;  // by increasing a
};

struct DetectionSettings {
  double min_contrast_grey = 25.0;
  int min_graduations = 3;
  double max_clipped_image_fraction = 0.05;  // of the whole image at 255: saturated
  // The pitch the camera and the distance t predict (f / t x pitch), when t is known: the pitch is then looked for
  // within +-25 % of it only, and a ruler that repeats at no such period is not found.
  std::optional<double> expected_pitch_px;
};

RulerDetection DetectRuler(const cv::Mat& image, const RulerSpec& ruler, const Eigen::Vector2d& principal_point_px,
                           const DetectionSettings& settings);

// The length of the graduation whose centre line is at `a`, read from the image by probing its centre line half-way
// between the possible lengths: one of the ruler's distinct graduation lengths (metres), or nullopt when a probe
// that would decide falls off the image or the probes contradict one another (something covers the graduation).
std::optional<double> ProbeGraduationLength(const cv::Mat& image, const RulerSpec& ruler, const RulerInImage& frame,
                                            double a, double min_contrast_grey);

}  // namespace rmc::vision::detail

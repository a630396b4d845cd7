// The synthetic ruler camera: the 8-bit image the measurement head's camera sees at a given pose over the ruler,
// and the exact truth of where everything in it projects.
//
// How an image is made (docs/vision.md, "Synthetic ruler camera"):
//   1. geometry: the footprint of every pixel on the ruler plane, through the lens distortion (a table of the
//      undistorted rays of the pixel corners, computed once per camera) and the pose;
//   2. anti-aliasing: the exact area-weighted reflectance over each footprint (RulerSpec's area coverage), or, to
//      cross-check it, point samples on an N x N grid per pixel;
//   3. motion blur: the average of such images along the displacement during the exposure;
//   4. defocus blur (Gaussian) of the reflectance on a grid of sub-pixels, integrated over each pixel; light:
//      reflectance x cos^n vignetting x the illumination -> photo-electrons;
//      occluders; shot noise (Poisson), full-well clipping, gain, read noise (Gaussian), black level, rounding and
//      clipping to 0..255.
// Every random number comes from one generator seeded by the caller: the same seed gives the same image.
//
// Poses: X_ruler_camera is the camera frame in the ruler frame (columns of the rotation are the camera's axes in
// ruler coordinates). The camera looks straight down at the ruler, image rows along the ruler, when its rotation is
// Rx(180 deg): camera x = ruler x, camera y = -ruler y, camera z = -ruler z.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "rmc/vision/camera_model.h"
#include "rmc/vision/ruler_spec.h"

namespace rmc::vision {

// Bad input to the renderer: an invalid ruler or camera, a pose that is not a rigid motion or has NaN, a camera
// that is not in front of the ruler plane looking at it, an option out of range.
class RenderError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

enum class AntiAliasing {
  kAreaCoverage,   // exact mean reflectance over each pixel's footprint
  kSupersampling,  // mean of supersample x supersample point samples at the centres of equal sub-pixels
};

// Something between the lens and the ruler (a cable, dust, a finger) that hides part of the image.
struct Occluder {
  enum class Shape { kRectangle, kDisc };
  Shape shape = Shape::kRectangle;
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d half_size_px = Eigen::Vector2d::Zero();  // rectangle: half width and half height
  double radius_px = 0.0;                                   // disc
  double grey = 0.0;  // what a pixel whose centre it covers shows before noise, grey levels (black level included)
};

struct RenderOptions {
  AntiAliasing anti_aliasing = AntiAliasing::kAreaCoverage;
  int supersample = 4;  // per axis, for kSupersampling, 1..32

  double blur_sigma_px = 0.0;      // defocus, Gaussian; 0 = sharp
  // The defocus acts on the image before the pixels integrate it: the renderer computes the reflectance of
  // blur_subpixels x blur_subpixels sub-pixels per pixel, blurs those and averages them (1..8). 1 blurs the pixel
  // grid instead: 16 times faster at 4, but a blurred edge then moves by up to 0.011 px with its sub-pixel phase.
  int blur_subpixels = 4;
  double vignetting_power = 4.0;   // irradiance falls as cos^n of the angle off the axis; 0 = none
  // The illumination: grey levels above black of a reflectance-1 surface on the optical axis at the camera's own
  // exposure and gain 1. 250 with the default ruler (0.8 / 0.2) gives a graduation contrast of 150 grey levels.
  double white_grey = 250.0;
  std::optional<double> exposure_s;  // default: the camera's
  double gain = 1.0;                 // analogue gain: grey levels per grey level at gain 1

  bool shot_noise = true;
  std::optional<double> read_noise_grey;  // default: the camera's; 0 = none

  // Motion blur: the camera moves by this displacement (ruler frame) during the exposure, centred on the pose, so
  // that the pose (and the truth) is where it is half-way through; rendered as the mean of motion_steps images.
  Eigen::Vector3d motion_m = Eigen::Vector3d::Zero();
  int motion_steps = 16;

  std::vector<Occluder> occluders;
};

// A straight line of the ruler plane as the image shows it.
struct ImageLine {
  // a u + b v + c = 0 with a^2 + b^2 = 1, in ideal pixel coordinates (ProjectToIdealPixel): where the pinhole alone
  // puts the line, so that it is straight. Without distortion these are the image's own pixel coordinates.
  Eigen::Vector3d ideal_line = Eigen::Vector3d::Zero();
  // The segment's ends in the ruler plane (z = 0), metres.
  Eigen::Vector2d begin_ruler_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d end_ruler_m = Eigen::Vector2d::Zero();
  // Points of the segment (evenly spaced, ends included) in real pixel coordinates, distortion applied
  // (ProjectToPixel); only those on the image.
  std::vector<Eigen::Vector2d> points_px;
};

struct GraduationTruth {
  int index = 0;
  GraduationKind kind = GraduationKind::kMinor;
  bool major = false;
  ImageLine centre;
  ImageLine lower_edge;  // x = k pitch - width / 2
  ImageLine upper_edge;  // x = k pitch + width / 2
};

// What the measurement of this frame should find (core/include/rmc/core/ruler_model.h): the optical axis, the ray
// through the principal point, pierces the ruler plane at c, a distance t from the camera.
struct MeasurementTruth {
  Eigen::Vector3d axis_point_ruler_m = Eigen::Vector3d::Zero();  // c (z = 0)
  double distance_m = 0.0;                                       // t
  int nearest_graduation = 0;                                    // round(c_x / pitch), not limited to the ruler
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();            // [c_x - k pitch, c_y, t]
  // The in-plane rotation of the ruler in the image: the angle from the image's u axis to the image of the
  // ruler's +x direction at c, positive towards +v (clockwise as the image is displayed), in (-pi, pi].
  double rotation_rad = 0.0;
  // Where c appears (the principal point, up to the undistortion's 1e-12).
  Eigen::Vector2d axis_point_px = Eigen::Vector2d::Zero();
};

struct RenderTruth {
  Eigen::Isometry3d X_ruler_camera = Eigen::Isometry3d::Identity();
  // Every graduation with a point of its centre line, lower or upper edge on the image, by increasing index.
  std::vector<GraduationTruth> graduations;
  bool edge_visible = false;  // the straight edge y = 0 crosses the image
  ImageLine edge;
  MeasurementTruth measurement;
};

struct RenderedFrame {
  cv::Mat image;          // CV_8UC1, height x width
  cv::Mat expected_grey;  // CV_32FC1: the mean grey level of every pixel, before noise, rounding and clipping
  RenderTruth truth;
};

// A camera over a ruler: the ray table of the camera is computed once (about 0.1 s for 1280 x 1024 with
// distortion), then every Render() reuses it. Render() is const and keeps no state between calls.
class RulerCamera {
 public:
  // Throws RenderError when the ruler or the camera is invalid.
  RulerCamera(RulerSpec ruler, CameraModel camera);

  // Throws RenderError on a bad pose or option.
  RenderedFrame Render(const Eigen::Isometry3d& X_ruler_camera, const RenderOptions& options, uint64_t seed) const;

  // The truth alone, without rendering (cheap).
  RenderTruth Truth(const Eigen::Isometry3d& X_ruler_camera) const;

  const RulerSpec& ruler() const { return ruler_; }
  const CameraModel& camera() const { return camera_; }

  // The image is rendered with this margin of pixels on every side, so that the defocus blur near the border
  // takes light from where the ruler really is; blur wider than margin / 4 sees a mirrored border beyond it.
  static constexpr int kMarginPx = 16;

  // The undistorted normalised coordinates (x, y) of the pixel corners (u - 0.5, v - 0.5) for
  // u = -kMarginPx .. width + kMarginPx and v likewise, row-major with width + 2 kMarginPx + 1 per row (NaN where
  // the distortion cannot be inverted). A pixel's footprint on the ruler is the quadrilateral of its four corners;
  // between corners the supersampler interpolates bilinearly, which departs from PixelRay by about 1e-6 px for a
  // lens of ordinary distortion (tested).
  const std::vector<Eigen::Vector2d>& corner_rays() const { return corner_rays_; }
  int corner_columns() const { return camera_.width_px + 2 * kMarginPx + 1; }
  int corner_rows() const { return camera_.height_px + 2 * kMarginPx + 1; }

 private:
  RulerSpec ruler_;
  CameraModel camera_;
  std::vector<Eigen::Vector2d> corner_rays_;
  std::vector<float> centre_radius2_;  // x^2 + y^2 at each (margin-extended) pixel centre, for the vignetting
};

// Convenience: builds a RulerCamera for one image. Throws RenderError.
RenderedFrame RenderRulerImage(const RulerSpec& ruler, const CameraModel& camera,
                               const Eigen::Isometry3d& X_ruler_camera, const RenderOptions& options, uint64_t seed);

// The pose of a camera `standoff_m` above the ruler point (x_m, y_m), looking straight down, turned by `yaw_rad`
// about the ruler's normal: rotation Rz(yaw) * Rx(180 deg), the lab's perpendicular camera. The ruler then appears
// rotated by +yaw_rad in the image (MeasurementTruth::rotation_rad).
Eigen::Isometry3d PerpendicularPose(double x_m, double y_m, double standoff_m, double yaw_rad = 0.0);

}  // namespace rmc::vision

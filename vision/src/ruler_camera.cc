#include "rmc/vision/ruler_camera.h"

#include <Eigen/LU>
#include <cmath>
#include <sstream>
#include <utility>

#include "render_truth.h"
#include "ruler_footprint.h"
#include "sensor_response.h"

namespace rmc::vision {

namespace {

std::string Number(double value) {
  std::ostringstream text;
  text.precision(17);
  text << value;
  return text.str();
}

bool Finite(const Eigen::Isometry3d& X) { return X.matrix().allFinite(); }

// A pose the renderer can use: a rigid motion, the camera above the ruler plane, its axis pointing at it.
void ValidatePose(const Eigen::Isometry3d& X, const char* what) {
  if (!Finite(X)) throw RenderError(std::string(what) + ": has a NaN or infinite entry");
  const Eigen::Matrix3d R = X.linear();
  const double orthogonality = (R.transpose() * R - Eigen::Matrix3d::Identity()).lpNorm<Eigen::Infinity>();
  if (!(orthogonality <= 1e-9) || !(R.determinant() > 0.0)) {
    throw RenderError(std::string(what) + ": the rotation is not a proper rotation (|R^T R - I| = " +
                      Number(orthogonality) + ", det = " + Number(R.determinant()) + ")");
  }
  if (!(X.translation().z() > 0.0)) {
    throw RenderError(std::string(what) + ": the camera must be in front of the ruler plane (z > 0), got z = " +
                      Number(X.translation().z()) + " m");
  }
  if (!(R(2, 2) < 0.0)) {
    throw RenderError(std::string(what) +
                      ": the optical axis must point at the ruler plane (camera z towards ruler -z), got its "
                      "ruler z component " + Number(R(2, 2)));
  }
}

void Require(bool ok, const std::string& key, double got, const std::string& expected) {
  if (!ok) throw RenderError("render option " + key + ": must be " + expected + ", got " + Number(got));
}

bool FiniteAtLeast(double value, double minimum) { return std::isfinite(value) && value >= minimum; }

void ValidateOptions(const RenderOptions& o) {
  Require(o.supersample >= 1 && o.supersample <= 32, "supersample", o.supersample, "within 1..32");
  Require(FiniteAtLeast(o.blur_sigma_px, 0.0), "blur_sigma_px", o.blur_sigma_px, "finite and not negative");
  Require(o.blur_subpixels >= 1 && o.blur_subpixels <= 8, "blur_subpixels", o.blur_subpixels, "within 1..8");
  Require(FiniteAtLeast(o.vignetting_power, 0.0), "vignetting_power", o.vignetting_power,
          "finite and not negative");
  Require(FiniteAtLeast(o.white_grey, 0.0), "white_grey", o.white_grey, "finite and not negative");
  if (o.exposure_s) {
    Require(std::isfinite(*o.exposure_s) && *o.exposure_s > 0.0, "exposure_s", *o.exposure_s,
            "positive and finite");
  }
  Require(std::isfinite(o.gain) && o.gain > 0.0, "gain", o.gain, "positive and finite");
  if (o.read_noise_grey) {
    Require(FiniteAtLeast(*o.read_noise_grey, 0.0), "read_noise_grey", *o.read_noise_grey,
            "finite and not negative");
  }
  for (int i = 0; i < 3; ++i) Require(std::isfinite(o.motion_m[i]), "motion_m", o.motion_m[i], "finite");
  Require(o.motion_steps >= 1 && o.motion_steps <= 1024, "motion_steps", o.motion_steps, "within 1..1024");
  for (const Occluder& occluder : o.occluders) {
    Require(occluder.centre_px.allFinite(), "occluder centre_px", occluder.centre_px.norm(), "finite");
    Require(occluder.half_size_px.allFinite() && occluder.half_size_px.minCoeff() >= 0.0, "occluder half_size_px",
            occluder.half_size_px.minCoeff(), "finite and not negative");
    Require(FiniteAtLeast(occluder.radius_px, 0.0), "occluder radius_px", occluder.radius_px,
            "finite and not negative");
    Require(std::isfinite(occluder.grey), "occluder grey", occluder.grey, "finite");
  }
}

}  // namespace

RulerCamera::RulerCamera(RulerSpec ruler, CameraModel camera) : ruler_(std::move(ruler)), camera_(std::move(camera)) {
  if (const auto problem = RulerProblem(ruler_)) throw RenderError("ruler '" + ruler_.name + "': " + *problem);
  if (const auto problem = CameraProblem(camera_)) throw RenderError("camera '" + camera_.name + "': " + *problem);
  const int columns = corner_columns(), rows = corner_rows();
  corner_rays_.resize(static_cast<std::size_t>(columns) * static_cast<std::size_t>(rows));
  for (int row = 0; row < rows; ++row) {
    for (int column = 0; column < columns; ++column) {
      const Eigen::Vector2d corner(column - kMarginPx - 0.5, row - kMarginPx - 0.5);
      corner_rays_[static_cast<std::size_t>(row) * columns + column] = UndistortToNormalised(camera_, corner);
    }
  }
  // The centre of a pixel, for its vignetting, as the mean of its corners (bilinear, like the supersampler).
  centre_radius2_.resize(static_cast<std::size_t>(columns - 1) * static_cast<std::size_t>(rows - 1));
  for (int row = 0; row + 1 < rows; ++row) {
    for (int column = 0; column + 1 < columns; ++column) {
      const std::size_t i = static_cast<std::size_t>(row) * columns + column;
      const Eigen::Vector2d centre =
          0.25 * (corner_rays_[i] + corner_rays_[i + 1] + corner_rays_[i + columns] + corner_rays_[i + columns + 1]);
      centre_radius2_[static_cast<std::size_t>(row) * (columns - 1) + column] =
          static_cast<float>(centre.squaredNorm());
    }
  }
}

RenderedFrame RulerCamera::Render(const Eigen::Isometry3d& X_ruler_camera, const RenderOptions& options,
                                  uint64_t seed) const {
  ValidatePose(X_ruler_camera, "pose X_ruler_camera");
  ValidateOptions(options);
  const detail::CornerGrid grid{&corner_rays_, corner_columns(), corner_rows()};
  // Sub-pixels only where the defocus needs them (RenderOptions::blur_subpixels).
  const int subpixels = options.blur_sigma_px > 0.0 ? options.blur_subpixels : 1;
  cv::Mat reflectance = cv::Mat::zeros((corner_rows() - 1) * subpixels, (corner_columns() - 1) * subpixels, CV_32FC1);
  const bool moving = !options.motion_m.isZero(0.0);
  const int steps = moving ? options.motion_steps : 1;
  for (int step = 0; step < steps; ++step) {
    // Sub-exposures at the middles of equal time slices, centred on the pose (ruler_camera.h).
    Eigen::Isometry3d X = X_ruler_camera;
    if (moving) {
      X.translation() += ((step + 0.5) / steps - 0.5) * options.motion_m;
      ValidatePose(X, "pose during the motion blur");
    }
    detail::AccumulateReflectance(ruler_, grid, X, options.anti_aliasing, options.supersample, subpixels,
                                  1.0f / static_cast<float>(steps), &reflectance);
  }
  RenderedFrame frame;
  detail::ExposeAndReadOut(camera_, options, detail::DefocusToPixels(reflectance, subpixels, options.blur_sigma_px),
                           centre_radius2_, kMarginPx, seed, &frame.expected_grey,
                           &frame.image);
  frame.truth = detail::ComputeTruth(*this, X_ruler_camera);
  return frame;
}

RenderTruth RulerCamera::Truth(const Eigen::Isometry3d& X_ruler_camera) const {
  ValidatePose(X_ruler_camera, "pose X_ruler_camera");
  return detail::ComputeTruth(*this, X_ruler_camera);
}

RenderedFrame RenderRulerImage(const RulerSpec& ruler, const CameraModel& camera,
                               const Eigen::Isometry3d& X_ruler_camera, const RenderOptions& options, uint64_t seed) {
  return RulerCamera(ruler, camera).Render(X_ruler_camera, options, seed);
}

Eigen::Isometry3d PerpendicularPose(double x_m, double y_m, double standoff_m, double yaw_rad) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  // Rx(180 deg) written out, so that a straight-down camera has an exact rotation, without the 1e-16 of cos(pi).
  const Eigen::Matrix3d looking_down = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  X.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * looking_down;
  X.translation() = Eigen::Vector3d(x_m, y_m, standoff_m);
  return X;
}

}  // namespace rmc::vision

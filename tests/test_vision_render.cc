// The synthetic ruler camera (vision/include/rmc/vision/ruler_camera.h) against independent truth: OpenCV's own
// projection, closed-form area coverage of axis-aligned pixels, the core's measurement model, and the statistics
// of the noise it was asked for.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "rmc/core/frame.h"
#include "rmc/core/ruler_model.h"
#include "rmc/vision/camera_model.h"
#include "rmc/vision/ruler_camera.h"
#include "rmc/vision/ruler_spec.h"
#include "vision_fixtures.h"

namespace rmc::vision {
namespace {

using testing::DistortedCamera;
using testing::LabLikeCamera;
using testing::NoiseFree;

constexpr double kPi = 3.14159265358979323846;
constexpr double kStandoff = 0.05;

// ---------------------------------------------------------------------------------------------------------------
// Helpers: OpenCV's projection of ruler points, and closed-form coverage.

Eigen::Isometry3d Tilted(double x, double y, double h, double roll, double pitch, double yaw) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(kPi + roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  X.translation() = Eigen::Vector3d(x, y, h);
  return X;
}

// cv::projectPoints of ruler-plane points seen from X_ruler_camera; `distorted` false gives ideal pixels.
std::vector<Eigen::Vector2d> OpenCvProject(const CameraModel& camera, const Eigen::Isometry3d& X_ruler_camera,
                                           const std::vector<Eigen::Vector2d>& ruler_points, bool distorted = true) {
  const Eigen::Isometry3d X_camera_ruler = X_ruler_camera.inverse();
  cv::Mat R(3, 3, CV_64F), t(3, 1, CV_64F), rvec;
  for (int i = 0; i < 3; ++i) {
    t.at<double>(i) = X_camera_ruler.translation()[i];
    for (int j = 0; j < 3; ++j) R.at<double>(i, j) = X_camera_ruler.linear()(i, j);
  }
  cv::Rodrigues(R, rvec);
  std::vector<cv::Point3d> object;
  for (const Eigen::Vector2d& p : ruler_points) object.emplace_back(p.x(), p.y(), 0.0);
  std::vector<cv::Point2d> image;
  cv::projectPoints(object, rvec, t, CameraMatrix(camera),
                    distorted ? DistortionCoefficients(camera) : cv::Mat::zeros(1, 5, CV_64F), image);
  std::vector<Eigen::Vector2d> out;
  for (const cv::Point2d& p : image) out.emplace_back(p.x, p.y);
  return out;
}

double Overlap(double a0, double a1, double b0, double b1) { return std::max(0.0, std::min(a1, b1) - std::max(a0, b0)); }

// The mean reflectance over the axis-aligned ruler rectangle [x0, x1] x [y0, y1], from the layout of ruler_spec.h
// written out again with one-dimensional overlaps (no clipping, no polygons).
double ClosedFormReflectance(const RulerSpec& r, double x0, double x1, double y0, double y1) {
  const double area = (x1 - x0) * (y1 - y0);
  const double body_x0 = r.first_graduation * r.pitch_m - r.end_margin_m;
  const double body_x1 = r.last_graduation * r.pitch_m + r.end_margin_m;
  const double body = Overlap(x0, x1, body_x0, body_x1) * Overlap(y0, y1, 0.0, r.body_width_m) / area;
  double mark = 0.0;
  for (int k = r.first_graduation; k <= r.last_graduation; ++k) {
    const double length = k % 10 == 0 ? r.major_length_m : k % 5 == 0 ? r.mid_length_m : r.minor_length_m;
    mark += Overlap(x0, x1, k * r.pitch_m - r.line_width_m / 2, k * r.pitch_m + r.line_width_m / 2) *
            Overlap(y0, y1, r.mark_start_m, r.mark_start_m + length) / area;
  }
  return r.reflectance_beyond_edge + (r.reflectance_body - r.reflectance_beyond_edge) * body +
         (r.reflectance_mark - r.reflectance_body) * mark;
}

// The ruler rectangle a pixel of a perpendicular, undistorted camera (PerpendicularPose, yaw 0) sees: camera x is
// ruler x, camera y is ruler -y.
void PixelFootprint(const CameraModel& c, double x0, double y0, int u, int v, double* xa, double* xb, double* ya,
                    double* yb) {
  *xa = x0 + kStandoff * (u - 0.5 - c.cx_px) / c.fx_px;
  *xb = x0 + kStandoff * (u + 0.5 - c.cx_px) / c.fx_px;
  *ya = y0 - kStandoff * (v + 0.5 - c.cy_px) / c.fy_px;
  *yb = y0 - kStandoff * (v - 0.5 - c.cy_px) / c.fy_px;
}

double GreyOf(const CameraModel& camera, const RenderOptions& options, double reflectance) {
  return camera.black_level_grey + options.white_grey * reflectance;
}

double MeanAndStd(const cv::Mat& image, double* stddev) {
  cv::Scalar mean, sigma;
  cv::meanStdDev(image, mean, sigma);
  *stddev = sigma[0];
  return mean[0];
}

// ---------------------------------------------------------------------------------------------------------------
// Camera model.

TEST(CameraModel, ProjectToPixelAgreesWithOpenCvAndPixelRayInvertsIt) {
  const CameraModel camera = DistortedCamera(1280, 1024);
  std::mt19937_64 random(7);
  // Points anywhere on the image (normalised x within +-0.128, y within +-0.102), at various depths.
  std::uniform_real_distribution<double> x(-0.128, 0.128), y(-0.102, 0.102), depth(0.03, 0.08);
  std::vector<cv::Point3d> points;
  for (int i = 0; i < 500; ++i) {
    const double z = depth(random);
    points.emplace_back(x(random) * z, y(random) * z, z);
  }
  std::vector<cv::Point2d> expected;
  cv::projectPoints(points, cv::Mat::zeros(3, 1, CV_64F), cv::Mat::zeros(3, 1, CV_64F), CameraMatrix(camera),
                    DistortionCoefficients(camera), expected);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d P(points[i].x, points[i].y, points[i].z);
    const Eigen::Vector2d pixel = ProjectToPixel(camera, P);
    EXPECT_NEAR(pixel.x(), expected[i].x, 1e-9);
    EXPECT_NEAR(pixel.y(), expected[i].y, 1e-9);
    const Eigen::Vector3d ray = PixelRay(camera, pixel);
    EXPECT_EQ(ray.z(), 1.0);
    EXPECT_NEAR(ray.x(), P.x() / P.z(), 1e-12);
    EXPECT_NEAR(ray.y(), P.y() / P.z(), 1e-12);
    EXPECT_LT((ProjectToPixel(camera, ray) - pixel).norm(), 1e-8);
  }
}

TEST(CameraModel, PixelRayAgreesWithOpenCvUndistortPoints) {
  const CameraModel camera = DistortedCamera(1280, 1024);
  std::vector<cv::Point2d> pixels = {{0, 0}, {1279, 0}, {0, 1023}, {1279, 1023}, {640.3, 511.7}, {100.5, 900.25}};
  std::vector<cv::Point2d> normalised;
  // OpenCV iterates a fixed number of times; ask for many so that it reaches its own limit of accuracy.
  cv::undistortPoints(pixels, normalised, CameraMatrix(camera), DistortionCoefficients(camera), cv::noArray(),
                      cv::noArray(), cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-15));
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const Eigen::Vector3d ray = PixelRay(camera, {pixels[i].x, pixels[i].y});
    EXPECT_NEAR(ray.x(), normalised[i].x, 1e-10) << i;
    EXPECT_NEAR(ray.y(), normalised[i].y, 1e-10) << i;
  }
}

TEST(CameraModel, ProblemsAreNamed) {
  CameraModel camera = LabLikeCamera();
  EXPECT_FALSE(CameraProblem(camera).has_value());
  camera.fx_px = -1.0;
  EXPECT_EQ(CameraProblem(camera).value_or(""), "fx_px: must be positive and finite, got -1");
  camera = LabLikeCamera();
  camera.cx_px = 400.0;
  EXPECT_EQ(CameraProblem(camera).value_or("").rfind("cx_px: must be on the image", 0), 0u);
  camera = LabLikeCamera();
  camera.distortion[2] = std::nan("");
  EXPECT_EQ(CameraProblem(camera).value_or("").rfind("distortion.p1: must be finite", 0), 0u);
}

TEST(RulerCamera, CornerTableInterpolatesPixelRayToMicroPixels) {
  const RulerCamera camera(RulerSpec{}, DistortedCamera(1280, 1024));
  const CameraModel& model = camera.camera();
  const int columns = camera.corner_columns();
  double worst_px = 0.0;
  for (int v = 0; v < model.height_px; v += 97) {
    for (int u = 0; u < model.width_px; u += 101) {
      const std::size_t i = static_cast<std::size_t>(v + RulerCamera::kMarginPx) * columns + u + RulerCamera::kMarginPx;
      const auto& rays = camera.corner_rays();
      // Corner (u - 0.5, v - 0.5) is exact; the pixel centre is what the supersampler interpolates.
      const Eigen::Vector2d corner = rays[i];
      EXPECT_LT((corner - UndistortToNormalised(model, {u - 0.5, v - 0.5})).norm(), 1e-15);
      const Eigen::Vector2d centre = 0.25 * (rays[i] + rays[i + 1] + rays[i + columns] + rays[i + columns + 1]);
      const Eigen::Vector2d exact = UndistortToNormalised(model, {u, v});
      worst_px = std::max(worst_px, (centre - exact).norm() * model.fx_px);
    }
  }
  EXPECT_LT(worst_px, 1e-4);
}

// ---------------------------------------------------------------------------------------------------------------
// Grey levels: reflectance model and exact area coverage.

TEST(RulerCamera, NoiseFreeGreyLevelsAreTheReflectanceModel) {
  const RulerSpec ruler;
  const CameraModel camera = LabLikeCamera();
  const RenderOptions options = NoiseFree();
  const double x0 = 0.1003 + 2.3e-6, y0 = 1.0e-3 + 3.7e-6;
  const RenderedFrame frame = RenderRulerImage(ruler, camera, PerpendicularPose(x0, y0, kStandoff), options, 1);
  ASSERT_EQ(frame.image.type(), CV_8UC1);
  ASSERT_EQ(frame.image.rows, 256);
  ASSERT_EQ(frame.image.cols, 320);
  int body = 0, mark = 0, table = 0, mixed = 0;
  for (int v = 0; v < camera.height_px; ++v) {
    for (int u = 0; u < camera.width_px; ++u) {
      double xa, xb, ya, yb;
      PixelFootprint(camera, x0, y0, u, v, &xa, &xb, &ya, &yb);
      const double reflectance = ClosedFormReflectance(ruler, xa, xb, ya, yb);
      const double grey = GreyOf(camera, options, reflectance);
      ASSERT_NEAR(frame.expected_grey.at<float>(v, u), grey, 2e-4) << "pixel " << u << ", " << v;
      // Rounded to the nearest grey level (a mean of exactly n + 0.5 may go either way in float).
      ASSERT_LE(std::abs(frame.image.at<unsigned char>(v, u) - grey), 0.5 + 1e-4) << "pixel " << u << ", " << v;
      auto is = [&](double level) { return std::abs(reflectance - level) < 1e-9; };
      if (is(ruler.reflectance_body)) ++body;
      else if (is(ruler.reflectance_mark)) ++mark;
      else if (is(ruler.reflectance_beyond_edge)) ++table;
      else ++mixed;
    }
  }
  // The image holds every kind of pixel, among them the ones straddling bar sides, bar ends and the edge.
  EXPECT_GT(body, 1000);
  EXPECT_GT(mark, 1000);
  EXPECT_GT(table, 1000);
  EXPECT_GT(mixed, 500);
}

TEST(RulerCamera, PixelStraddlingABarCornerHasItsAreaCoverage) {
  const RulerSpec ruler;
  const CameraModel camera = LabLikeCamera();
  const RenderOptions options = NoiseFree();
  // Graduation 100's lower side x = 99.925 mm crosses pixel column 122 at 30 % of its width, and the bar's start
  // y = 0.3 mm crosses row 98 at 60 % of its height (rows go towards -y): the pixel sees 0.7 x 0.6 of bar.
  const double x0 = (0.1 - 75e-6) - 0.3 * 10e-6 - (122 - 0.5 - camera.cx_px) * 10e-6;
  const double y0 = 0.3e-3 + 0.6 * 10e-6 + (98 - 0.5 - camera.cy_px) * 10e-6;
  const RenderedFrame frame = RenderRulerImage(ruler, camera, PerpendicularPose(x0, y0, kStandoff), options, 1);
  double xa, xb, ya, yb;
  PixelFootprint(camera, x0, y0, 122, 98, &xa, &xb, &ya, &yb);
  ASSERT_NEAR((0.1 - 75e-6 - xa) / (xb - xa), 0.3, 1e-6);
  ASSERT_NEAR((yb - 0.3e-3) / (yb - ya), 0.6, 1e-6);
  const double covered = 0.7 * 0.6;  // of the pixel, by the bar (it lies at x > 99.925 mm, y > 0.3 mm)
  const double expected = GreyOf(camera, options, covered * ruler.reflectance_mark + (1 - covered) * ruler.reflectance_body);
  EXPECT_NEAR(frame.expected_grey.at<float>(98, 122), expected, 1e-3);
}

TEST(RulerCamera, SupersamplingAgreesWithAreaCoverageWhenSamplesCanCountIt) {
  // Bar sides at a quarter and three quarters of a pixel, bar ends and the edge on pixel boundaries: 4 x 4 point
  // samples measure every coverage exactly, so two independent paths must give the same image.
  const RulerSpec ruler;
  const CameraModel camera = LabLikeCamera();
  RenderOptions options = NoiseFree();
  const Eigen::Isometry3d pose = PerpendicularPose(0.1000025, 1.0e-3, kStandoff);
  const RulerCamera renderer(ruler, camera);
  const RenderedFrame area = renderer.Render(pose, options, 1);
  options.anti_aliasing = AntiAliasing::kSupersampling;
  options.supersample = 4;
  const RenderedFrame sampled = renderer.Render(pose, options, 1);
  double worst = 0.0;
  cv::minMaxLoc(cv::abs(area.expected_grey - sampled.expected_grey), nullptr, &worst);
  EXPECT_LT(worst, 1e-3);
  // With 16 x 16 samples on a generic pose, within a 32nd of the contrast everywhere.
  const Eigen::Isometry3d generic = PerpendicularPose(0.1003 + 3.3e-6, 1.0e-3 + 1.7e-6, kStandoff, 0.3);
  options.supersample = 16;
  const RenderedFrame fine = renderer.Render(generic, options, 1);
  options.anti_aliasing = AntiAliasing::kAreaCoverage;
  const RenderedFrame exact = renderer.Render(generic, options, 1);
  cv::minMaxLoc(cv::abs(fine.expected_grey - exact.expected_grey), nullptr, &worst);
  EXPECT_LT(worst, options.white_grey * (ruler.reflectance_body - ruler.reflectance_beyond_edge) / 16);
  EXPECT_LT(cv::mean(cv::abs(fine.expected_grey - exact.expected_grey))[0], 0.05);
}

// ---------------------------------------------------------------------------------------------------------------
// Truth.

TEST(RulerCamera, TruthLinesAreOpenCvProjectionsOfTheRulerLines) {
  const RulerSpec ruler;
  const CameraModel camera = DistortedCamera(640, 512);
  const Eigen::Isometry3d pose = Tilted(0.2503, 0.4e-3, kStandoff, 0.03, -0.05, 0.35);
  const RulerCamera renderer(ruler, camera);
  const RenderTruth truth = renderer.Truth(pose);
  // Which graduations are in view, decided from 400 OpenCV projections along each of their three lines.
  std::vector<int> expected_in_view;
  for (int k = 230; k <= 270; ++k) {
    const RulerRectangle bar = MarkRectangle(ruler, k);
    std::vector<Eigen::Vector2d> points;
    for (double x : {bar.x_min, 0.5 * (bar.x_min + bar.x_max), bar.x_max}) {
      for (int i = 0; i <= 400; ++i) points.emplace_back(x, bar.y_min + (bar.y_max - bar.y_min) * i / 400.0);
    }
    // A point is seen when its distorted projection is on the image; points far outside the field, where this
    // strong test lens's polynomial folds back onto the image, are not (their ideal projection is far off).
    const std::vector<Eigen::Vector2d> distorted = OpenCvProject(camera, pose, points);
    const std::vector<Eigen::Vector2d> ideal = OpenCvProject(camera, pose, points, false);
    bool seen = false;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d& p = distorted[i];
      const bool near_field = (ideal[i] - Eigen::Vector2d(camera.cx_px, camera.cy_px)).norm() < camera.width_px;
      seen = seen || (near_field && p.x() >= -0.5 && p.x() <= camera.width_px - 0.5 && p.y() >= -0.5 &&
                      p.y() <= camera.height_px - 0.5);
    }
    if (seen) expected_in_view.push_back(k);
  }
  std::vector<int> in_view;
  for (const GraduationTruth& g : truth.graduations) in_view.push_back(g.index);
  EXPECT_EQ(in_view, expected_in_view);
  ASSERT_GE(in_view.size(), 4u);

  auto check_line = [&](const ImageLine& line, double x_begin, double y_begin, double x_end, double y_end) {
    EXPECT_NEAR(line.begin_ruler_m.x(), x_begin, 1e-15);
    EXPECT_NEAR(line.begin_ruler_m.y(), y_begin, 1e-15);
    EXPECT_NEAR(line.end_ruler_m.x(), x_end, 1e-15);
    EXPECT_NEAR(line.end_ruler_m.y(), y_end, 1e-15);
    EXPECT_NEAR(std::hypot(line.ideal_line.x(), line.ideal_line.y()), 1.0, 1e-12);
    // The ideal line passes through the undistorted OpenCV projections of its ends and of its middle.
    const std::vector<Eigen::Vector2d> ideal = OpenCvProject(
        camera, pose, {{x_begin, y_begin}, {x_end, y_end}, {0.5 * (x_begin + x_end), 0.5 * (y_begin + y_end)}}, false);
    for (const Eigen::Vector2d& p : ideal) EXPECT_NEAR(line.ideal_line.dot(p.homogeneous()), 0.0, 1e-9);
    // Every sampled point is the distorted OpenCV projection of a point of the segment.
    for (const Eigen::Vector2d& p : line.points_px) {
      std::vector<cv::Point2d> in = {{p.x(), p.y()}}, undistorted;
      cv::undistortPoints(in, undistorted, CameraMatrix(camera), DistortionCoefficients(camera), cv::noArray(),
                          CameraMatrix(camera),
                          cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-15));
      EXPECT_NEAR(line.ideal_line.dot(Eigen::Vector3d(undistorted[0].x, undistorted[0].y, 1.0)), 0.0, 1e-6);
      EXPECT_TRUE(p.x() >= -0.5 && p.x() <= camera.width_px - 0.5 && p.y() >= -0.5 && p.y() <= camera.height_px - 0.5);
    }
  };
  for (const GraduationTruth& g : truth.graduations) {
    const RulerRectangle bar = MarkRectangle(ruler, g.index);
    EXPECT_EQ(g.major, g.index % 10 == 0);
    EXPECT_EQ(g.kind, g.index % 10 == 0 ? GraduationKind::kMajor : g.index % 5 == 0 ? GraduationKind::kMid
                                                                                    : GraduationKind::kMinor);
    check_line(g.centre, g.index * 1e-3, 0.3e-3, g.index * 1e-3, bar.y_max);
    check_line(g.lower_edge, g.index * 1e-3 - 75e-6, 0.3e-3, g.index * 1e-3 - 75e-6, bar.y_max);
    check_line(g.upper_edge, g.index * 1e-3 + 75e-6, 0.3e-3, g.index * 1e-3 + 75e-6, bar.y_max);
    // Oriented towards +x of the ruler: the upper side is on the positive side of the lower side's line.
    const Eigen::Vector2d upper = OpenCvProject(camera, pose, {{g.index * 1e-3 + 75e-6, 1e-3}}, false)[0];
    EXPECT_GT(g.lower_edge.ideal_line.dot(upper.homogeneous()), 10.0);
  }
  ASSERT_TRUE(truth.edge_visible);
  EXPECT_EQ(truth.edge.begin_ruler_m.y(), 0.0);
  EXPECT_EQ(truth.edge.end_ruler_m.y(), 0.0);
  check_line(truth.edge, truth.edge.begin_ruler_m.x(), 0.0, truth.edge.end_ruler_m.x(), 0.0);
  EXPECT_GT(truth.edge.points_px.size(), 20u);
}

TEST(RulerCamera, MeasurementTruthIsTheCoreRulerOffset) {
  const RulerSpec ruler;
  const CameraModel camera = DistortedCamera();
  const RulerCamera renderer(ruler, camera);
  for (const Eigen::Isometry3d& pose : {Tilted(0.2503, 0.4e-3, kStandoff, 0.03, -0.05, 0.35),
                                        Tilted(0.0126, -0.2e-3, 0.048, -0.1, 0.12, -1.2),
                                        PerpendicularPose(0.3004, 0.1e-3, kStandoff, 0.02)}) {
    const MeasurementTruth truth = renderer.Truth(pose).measurement;
    Frame<double> X_world_camera;
    X_world_camera.R = pose.linear();
    X_world_camera.p = pose.translation();
    Vec3<double> offset;
    ASSERT_TRUE(RulerOffset(X_world_camera, Frame<double>::Identity(), truth.nearest_graduation * ruler.pitch_m, &offset));
    EXPECT_NEAR((truth.offset_m - offset).norm(), 0.0, 1e-15);
    EXPECT_LE(std::abs(truth.offset_m.x()), 0.5 * ruler.pitch_m);
    EXPECT_NEAR(truth.distance_m, offset.z(), 1e-15);
    EXPECT_NEAR(truth.axis_point_px.x(), camera.cx_px, 1e-8);
    EXPECT_NEAR(truth.axis_point_px.y(), camera.cy_px, 1e-8);
    // The rotation: the image direction of the ruler's x at c, from two OpenCV projections a micrometre apart.
    const Eigen::Vector2d c = truth.axis_point_ruler_m.head<2>();
    const std::vector<Eigen::Vector2d> ends = OpenCvProject(camera, pose, {c - Eigen::Vector2d(1e-6, 0), c + Eigen::Vector2d(1e-6, 0)});
    const Eigen::Vector2d direction = ends[1] - ends[0];
    EXPECT_NEAR(truth.rotation_rad, std::atan2(direction.y(), direction.x()), 1e-7);
  }
  const MeasurementTruth straight = renderer.Truth(PerpendicularPose(0.3004, 0.1e-3, kStandoff)).measurement;
  EXPECT_EQ(straight.nearest_graduation, 300);
  EXPECT_NEAR(straight.offset_m.x(), 0.4e-3, 1e-15);
  EXPECT_NEAR(straight.offset_m.y(), 0.1e-3, 1e-15);
  EXPECT_NEAR(straight.offset_m.z(), kStandoff, 1e-15);
}

TEST(RulerCamera, RotatedPoseGivesTheTruthRotationAndTheImageFollowsIt) {
  const RulerSpec ruler;
  const CameraModel camera = LabLikeCamera();
  const double yaw = 2.0 / 180.0 * kPi;
  const RenderedFrame frame = RenderRulerImage(ruler, camera, PerpendicularPose(0.1003, 1.0e-3, kStandoff, yaw), NoiseFree(), 1);
  EXPECT_NEAR(frame.truth.measurement.rotation_rad, yaw, 1e-12);
  const double mark = GreyOf(camera, NoiseFree(), ruler.reflectance_mark);
  const double body = GreyOf(camera, NoiseFree(), ruler.reflectance_body);
  int checked = 0;
  for (const GraduationTruth& g : frame.truth.graduations) {
    const Eigen::Vector2d normal = g.centre.ideal_line.head<2>();
    for (const Eigen::Vector2d& p : g.centre.points_px) {
      const int u = static_cast<int>(std::lround(p.x())), v = static_cast<int>(std::lround(p.y()));
      // Inside the bar, away from its ends, and 20 px to the side of it (the bar is 15 px wide).
      const Eigen::Vector2d side = p + 20.0 * normal;
      const int su = static_cast<int>(std::lround(side.x())), sv = static_cast<int>(std::lround(side.y()));
      if (u < 0 || v < 0 || u >= camera.width_px || v >= camera.height_px || su < 0 || sv < 0 ||
          su >= camera.width_px || sv >= camera.height_px || (p - g.centre.points_px.front()).norm() < 3 ||
          (p - g.centre.points_px.back()).norm() < 3) {
        continue;
      }
      EXPECT_NEAR(frame.expected_grey.at<float>(v, u), mark, 1e-3);
      EXPECT_NEAR(frame.expected_grey.at<float>(sv, su), body, 1e-3);
      ++checked;
    }
  }
  EXPECT_GT(checked, 50);
}

// ---------------------------------------------------------------------------------------------------------------
// Noise.

TEST(RulerCamera, ReadNoiseHasTheRequestedSigma) {
  const CameraModel camera = LabLikeCamera();
  RenderOptions options = NoiseFree();
  options.read_noise_grey = 2.0;
  // 10 mm into the ruler body: nothing but body in view.
  const RenderedFrame frame = RenderRulerImage(RulerSpec{}, camera, PerpendicularPose(0.1003, 10e-3, kStandoff), options, 5);
  double sigma = 0.0;
  const double mean = MeanAndStd(frame.image, &sigma);
  EXPECT_NEAR(mean, 204.0, 0.05);
  // Rounding to whole grey levels adds a variance of 1/12.
  EXPECT_NEAR(sigma, std::sqrt(4.0 + 1.0 / 12.0), 0.03 * 2.0);
}

TEST(RulerCamera, ShotNoiseGrowsWithTheSignal) {
  const CameraModel camera = LabLikeCamera();
  RenderOptions options = NoiseFree();
  options.shot_noise = true;
  const Eigen::Isometry3d pose = PerpendicularPose(0.1003, 10e-3, kStandoff);
  const RulerCamera renderer(RulerSpec{}, camera);
  for (double white : {250.0, 62.5}) {
    options.white_grey = white;
    const RenderedFrame frame = renderer.Render(pose, options, 11);
    double sigma = 0.0;
    const double mean = MeanAndStd(frame.image, &sigma);
    const double signal = 0.8 * white;  // grey levels above black
    EXPECT_NEAR(mean, camera.black_level_grey + signal, 0.05);
    // Poisson electrons: variance (grey per electron) x signal, plus the rounding's 1/12.
    const double expected = std::sqrt(255.0 / camera.full_well_electrons * signal + 1.0 / 12.0);
    EXPECT_NEAR(sigma, expected, 0.03 * expected) << "white " << white;
  }
}

TEST(RulerCamera, SameSeedSameImageOtherSeedOtherImage) {
  RenderOptions options;
  options.read_noise_grey = 2.0;
  options.blur_sigma_px = 1.0;
  const RulerCamera renderer(RulerSpec{}, LabLikeCamera());
  const Eigen::Isometry3d pose = PerpendicularPose(0.1003, 1e-3, kStandoff, 0.01);
  const cv::Mat a = renderer.Render(pose, options, 42).image;
  const cv::Mat b = renderer.Render(pose, options, 42).image;
  const cv::Mat c = renderer.Render(pose, options, 43).image;
  EXPECT_EQ(cv::countNonZero(a != b), 0);
  EXPECT_GT(cv::countNonZero(a != c), static_cast<int>(a.total() / 2));
}

TEST(RulerCamera, SaturationClipsAt255AndTheFullWell) {
  RenderOptions options = NoiseFree();
  options.white_grey = 400.0;  // the body would be 324 grey levels: over the full well
  const RenderedFrame frame =
      RenderRulerImage(RulerSpec{}, LabLikeCamera(), PerpendicularPose(0.1003, 10e-3, kStandoff), options, 1);
  double low = 0, high = 0;
  cv::minMaxLoc(frame.image, &low, &high);
  EXPECT_EQ(low, 255.0);
  EXPECT_NEAR(frame.expected_grey.at<float>(10, 10), 4.0 + 320.0, 1e-3);
}

// ---------------------------------------------------------------------------------------------------------------
// Optics: vignetting, defocus, motion.

TEST(RulerCamera, VignettingIsCosineToTheFourth) {
  const CameraModel camera = LabLikeCamera();
  RenderOptions options = NoiseFree();
  options.vignetting_power = 4.0;
  const RenderedFrame frame = RenderRulerImage(RulerSpec{}, camera, PerpendicularPose(0.1003, 10e-3, kStandoff), options, 1);
  for (const cv::Point& p : {cv::Point(0, 0), cv::Point(319, 255), cv::Point(160, 128), cv::Point(40, 200)}) {
    const double x = (p.x - camera.cx_px) / camera.fx_px, y = (p.y - camera.cy_px) / camera.fy_px;
    const double cos_angle = 1.0 / std::sqrt(1.0 + x * x + y * y);
    EXPECT_NEAR(frame.expected_grey.at<float>(p), 4.0 + 200.0 * std::pow(cos_angle, 4), 2e-4) << p;
  }
}

// The mean and variance (px, px^2) of the derivative of a row of grey levels over [begin, end).
void ProfileMoments(const cv::Mat& grey, int row, int begin, int end, double* mean, double* variance) {
  double sum = 0, first = 0, second = 0;
  for (int u = begin; u < end; ++u) {
    const double d = grey.at<float>(row, u + 1) - grey.at<float>(row, u);
    const double position = u + 0.5;
    sum += d;
    first += d * position;
    second += d * position * position;
  }
  *mean = first / sum;
  *variance = second / sum - *mean * *mean;
}

// The grey level of pixel u (integrating over u - 0.5 .. u + 0.5) of an image 204 - 150 [xa < x < xb] blurred by a
// continuous Gaussian of sigma px: integrals of the normal CDF, whose antiderivative is t Phi(t) + phi(t).
double BlurredBarGrey(double u, double xa, double xb, double sigma) {
  auto Phi = [](double t) { return 0.5 * std::erfc(-t / std::sqrt(2.0)); };
  auto I = [&](double t) { return t * Phi(t) + std::exp(-0.5 * t * t) / std::sqrt(2.0 * M_PI); };
  auto covered = [&](double c) { return sigma * (I((u + 0.5 - c) / sigma) - I((u - 0.5 - c) / sigma)); };
  return 204.0 - 150.0 * (covered(xa) - covered(xb));
}

TEST(RulerCamera, DefocusBlurTakesLightFromBeyondTheImageBorder) {
  // Graduation 100 (15 px wide) lies just left of the image: columns -20.5 .. -5.5 in pixel coordinates.
  const CameraModel camera = LabLikeCamera();
  const double x0 = 0.1 + 75e-6 + (5.5 + camera.cx_px) * 10e-6;
  RenderOptions options = NoiseFree();
  const RulerCamera renderer(RulerSpec{}, camera);
  const Eigen::Isometry3d pose = PerpendicularPose(x0, 1.0e-3, kStandoff);
  const int row = 128;  // sees y = 1 mm: on the bars, away from their ends
  EXPECT_NEAR(renderer.Render(pose, options, 1).expected_grey.at<float>(row, 0), 204.0, 1e-3);
  options.blur_sigma_px = 3.0;
  const RenderedFrame blurred = renderer.Render(pose, options, 1);
  // The bar's darkness spread by the lens (a continuous Gaussian) and then integrated by each pixel.
  for (int u : {0, 1, 3, 6}) {
    EXPECT_NEAR(blurred.expected_grey.at<float>(row, u), BlurredBarGrey(u, -20.5, -5.5, 3.0), 0.02) << u;
  }
  EXPECT_LT(blurred.expected_grey.at<float>(row, 0), 204.0 - 3.0);
}

// The condition (sigma 1 px): the blurred image is the continuous model at every sub-pixel phase of the
// graduation's edges, so that the renderer puts no phase-dependent bias into the measurement. Blurring the pixel grid
// instead (blur_subpixels 1) misses it by about a grey level, which moves an edge by ~0.01 px.
TEST(RulerCamera, DefocusBlurIsTheContinuousBlurAtEverySubPixelPhase) {
  const CameraModel camera = LabLikeCamera();
  const RulerCamera renderer(RulerSpec{}, camera);
  const int row = 128;
  for (int subpixels : {4, 1}) {
    RenderOptions options = NoiseFree();
    options.blur_sigma_px = 1.0;
    options.blur_subpixels = subpixels;
    double worst = 0.0, worst_shift_px = 0.0;
    for (int tenth = 0; tenth < 10; ++tenth) {
      // Graduation 100's left side at column 150 + tenth / 10 (its 15 px width ends at 165 + tenth / 10).
      const double xa = 150.0 + 0.1 * tenth;
      const double x0 = 0.1 - 75e-6 - (xa - camera.cx_px) * 10e-6;
      const RenderedFrame frame = renderer.Render(PerpendicularPose(x0, 1.0e-3, kStandoff), options, 1);
      for (int u = 140; u < 176; ++u) {
        worst = std::max(worst, std::abs(frame.expected_grey.at<float>(row, u) - BlurredBarGrey(u, xa, xa + 15.0, 1.0)));
      }
      // Where an edge-fitting measurement puts the bar: the continuous model fitted (bar position and blur, by
      // Gauss-Newton) to the rendered row. A centroid would not do: no symmetric blur moves a centroid.
      double position = xa + 0.05, sigma = 1.1;
      for (int iteration = 0; iteration < 20; ++iteration) {
        Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
        Eigen::Vector2d gradient = Eigen::Vector2d::Zero();
        for (int u = 140; u < 176; ++u) {
          auto model = [u](double at, double blur) { return BlurredBarGrey(u, at, at + 15.0, blur); };
          const double r = frame.expected_grey.at<float>(row, u) - model(position, sigma);
          const double h = 1e-6;
          const Eigen::Vector2d j((model(position + h, sigma) - model(position - h, sigma)) / (2 * h),
                                  (model(position, sigma + h) - model(position, sigma - h)) / (2 * h));
          normal += j * j.transpose();
          gradient += j * r;
        }
        const Eigen::Vector2d step = normal.ldlt().solve(gradient);
        position += step[0];
        sigma += step[1];
      }
      worst_shift_px = std::max(worst_shift_px, std::abs(position - xa));
    }
    if (subpixels == 4) {
      EXPECT_LT(worst, 0.25) << "grey levels off the continuous model";
      EXPECT_LT(worst_shift_px, 0.001);
    } else {
      EXPECT_GT(worst, 1.0) << "the pixel-grid blur should be visibly off the continuous model";
      EXPECT_GT(worst_shift_px, 0.005);
    }
    std::printf("blur_subpixels %d: worst difference from the continuous blur %.4f grey levels, edge moved by up to "
                "%.5f px\n", subpixels, worst, worst_shift_px);
  }
}


TEST(RulerCamera, MotionBlurSmearsByTheCommandedAmount) {
  const CameraModel camera = LabLikeCamera();
  const double x0 = 0.1003 + 2.7e-6;
  const Eigen::Isometry3d pose = PerpendicularPose(x0, 1.0e-3, kStandoff);
  const RulerCamera renderer(RulerSpec{}, camera);
  RenderOptions options = NoiseFree();
  // Graduation 100's lower side, in pixel coordinates: where x0 + (u - cx) * 10 um = 99.925 mm.
  const double edge_px = camera.cx_px + (0.1 - 75e-6 - x0) / 10e-6;
  const int begin = static_cast<int>(edge_px) - 9, end = static_cast<int>(edge_px) + 9;
  double mean = 0, variance = 0;
  ProfileMoments(renderer.Render(pose, options, 1).expected_grey, 128, begin, end, &mean, &variance);
  EXPECT_NEAR(mean, edge_px, 1e-3);
  // 50 um = 5 px of motion in 16 sub-exposures: the edge's spread is a 16-point uniform motion of variance
  // 5^2 (16^2 - 1) / (12 16^2) plus twice the pixel's 1/12 (area sampling, then the difference of neighbours).
  // Sampled at whole pixels these moments are exact: the spread's spectrum vanishes to third order at 2 pi n.
  options.motion_m = Eigen::Vector3d(50e-6, 0.0, 0.0);
  options.motion_steps = 16;
  ProfileMoments(renderer.Render(pose, options, 1).expected_grey, 128, begin, end, &mean, &variance);
  EXPECT_NEAR(mean, edge_px, 1e-3);
  EXPECT_NEAR(variance, 25.0 * 255.0 / (12.0 * 256.0) + 2.0 / 12.0, 2e-3);
}

// ---------------------------------------------------------------------------------------------------------------
// Occlusion and bad input.

TEST(RulerCamera, OccludersShowTheirGrey) {
  const CameraModel camera = LabLikeCamera();
  RenderOptions options = NoiseFree();
  Occluder rectangle;
  rectangle.centre_px = {100.0, 80.0};
  rectangle.half_size_px = {10.0, 6.0};
  rectangle.grey = 90.0;
  Occluder disc;
  disc.shape = Occluder::Shape::kDisc;
  disc.centre_px = {200.0, 150.0};
  disc.radius_px = 12.0;
  disc.grey = 240.0;
  const RulerCamera renderer(RulerSpec{}, camera);
  const Eigen::Isometry3d pose = PerpendicularPose(0.1003, 1.0e-3, kStandoff);
  const cv::Mat clear = renderer.Render(pose, options, 1).image;
  options.occluders = {rectangle, disc};
  const cv::Mat occluded = renderer.Render(pose, options, 1).image;
  for (int v = 0; v < camera.height_px; ++v) {
    for (int u = 0; u < camera.width_px; ++u) {
      const bool in_rectangle = std::abs(u - 100.0) <= 10.0 && std::abs(v - 80.0) <= 6.0;
      const bool in_disc = std::hypot(u - 200.0, v - 150.0) <= 12.0;
      const int expected = in_rectangle ? 90 : in_disc ? 240 : clear.at<unsigned char>(v, u);
      ASSERT_EQ(occluded.at<unsigned char>(v, u), expected) << u << ", " << v;
    }
  }
}

TEST(RulerCamera, BadInputIsAnExplicitError) {
  const RulerCamera renderer(RulerSpec{}, LabLikeCamera());
  const RenderOptions options;
  Eigen::Isometry3d behind = PerpendicularPose(0.1, 0.0, kStandoff);
  behind.translation().z() = -0.05;
  EXPECT_THROW(renderer.Render(behind, options, 1), RenderError);
  Eigen::Isometry3d nan = PerpendicularPose(0.1, 0.0, kStandoff);
  nan.translation().x() = std::nan("");
  EXPECT_THROW(renderer.Render(nan, options, 1), RenderError);
  EXPECT_THROW(renderer.Truth(nan), RenderError);
  Eigen::Isometry3d away = Eigen::Isometry3d::Identity();  // camera z = ruler z: looking up, away from the plane
  away.translation() = Eigen::Vector3d(0.1, 0.0, kStandoff);
  EXPECT_THROW(renderer.Render(away, options, 1), RenderError);
  Eigen::Isometry3d sheared = PerpendicularPose(0.1, 0.0, kStandoff);
  sheared.linear()(0, 1) = 0.1;
  EXPECT_THROW(renderer.Render(sheared, options, 1), RenderError);
  try {
    renderer.Render(behind, options, 1);
  } catch (const RenderError& error) {
    EXPECT_NE(std::string(error.what()).find("in front of the ruler plane"), std::string::npos) << error.what();
  }

  RenderOptions bad = options;
  bad.supersample = 0;
  bad.anti_aliasing = AntiAliasing::kSupersampling;
  EXPECT_THROW(renderer.Render(PerpendicularPose(0.1, 0.0, kStandoff), bad, 1), RenderError);
  bad = options;
  bad.blur_sigma_px = std::nan("");
  EXPECT_THROW(renderer.Render(PerpendicularPose(0.1, 0.0, kStandoff), bad, 1), RenderError);
  bad = options;
  bad.motion_m = Eigen::Vector3d(0, 0, -0.2);  // would move the camera through the ruler
  EXPECT_THROW(renderer.Render(PerpendicularPose(0.1, 0.0, kStandoff), bad, 1), RenderError);

  CameraModel broken = LabLikeCamera();
  broken.fx_px = 0.0;
  EXPECT_THROW(RulerCamera(RulerSpec{}, broken), RenderError);
  RulerSpec wide;
  wide.line_width_m = 2e-3;
  EXPECT_THROW(RulerCamera(wide, LabLikeCamera()), RenderError);
}

}  // namespace
}  // namespace rmc::vision

// Ruler measurement (vision/include/rmc/vision/ruler_measurement.h) against the exact truth of the synthetic ruler
// camera (vision/include/rmc/vision/ruler_camera.h): accuracy over sub-pixel phase, rotation and edge offset (issue 4
// targets: 0.02 px RMS along and across, 0.1 mrad in rotation, no bias over the phase), the Cramer-Rao bound, the
// graduation index over sequences of steps, the failures a frame that cannot be measured must report; and the tool
// rmc-measure (tools/rmc_measure.cc) on the lab's camera and ruler files.
#include "rmc/vision/ruler_measurement.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "rmc/vision/camera_file.h"
#include "rmc/vision/ruler_camera.h"
#include "rmc/vision/vision_files.h"
#include "vision_fixtures.h"
#include "test_files.h"

namespace rmc::vision {
namespace {

using testing::kLabCamera;
using testing::kLabRuler;
using testing::Realistic;

const std::string kSourceDir = RMC_SOURCE_DIR;

// The lab's camera (1280 x 1024, a pixel sees 10 um of ruler at 50 mm, a slight barrel distortion) over the lab's
// ruler, from their files.
CameraModel TestCamera() { return LoadCameraFile(kLabCamera); }

constexpr double kStandoffM = 0.05;  // 10 um of ruler per pixel at fx = 5000 px
constexpr double kPi = 3.14159265358979323846;

// Issue 4's realistic conditions: noise sigma 2 grey levels, contrast 150 (white 250, ruler 0.8 / 0.2), blur 1 px.
constexpr double kNoiseGrey = 2.0;
constexpr double kContrastGrey = 150.0;
// Targets of issue 4.
constexpr double kOffsetTargetPx = 0.02;
constexpr double kRotationTargetRad = 1e-4;

// The lab's ruler and camera without the synthetic camera (for the tests that render nothing).
struct Files {
  RulerSpec ruler = LoadRulerFile(kLabRuler);
  CameraModel camera = TestCamera();
};

struct Rig {
  RulerSpec ruler = LoadRulerFile(kLabRuler);
  CameraModel camera = TestCamera();
  RulerCamera synthetic{ruler, camera};

  RenderedFrame Render(double x_m, double y_m, double yaw_rad, const RenderOptions& options, uint64_t seed) const {
    return synthetic.Render(PerpendicularPose(x_m, y_m, kStandoffM, yaw_rad), options, seed);
  }
};

const Rig& SharedRig() {
  static const Rig rig;
  return rig;
}

// The truth in the measurement's pixel units: metres on the ruler times f / t (the pose is perpendicular).
struct TruthPx {
  double along = 0.0;
  double edge = 0.0;
};
TruthPx TruthInPixels(const RenderedFrame& frame, const CameraModel& camera) {
  const MeasurementTruth& truth = frame.truth.measurement;
  const double px_per_m = camera.fx_px / truth.distance_m;
  return {truth.offset_m.x() * px_per_m, truth.offset_m.y() * px_per_m};
}

MeasurementPrior PriorAt(double axis_x_m, double distance_m) {
  MeasurementPrior prior;
  prior.axis_x_m = axis_x_m;
  prior.distance_m = distance_m;
  return prior;
}

// One frame rendered at (x, y, yaw), measured afresh with the prior position x and the distance t.
RulerMeasurement MeasureOne(double x_m, double y_m, double yaw_rad, const RenderOptions& options, uint64_t seed,
                            double distance_m = kStandoffM) {
  const Rig& rig = SharedRig();
  RulerMeasurer measurer(rig.ruler, rig.camera);
  return measurer.Measure(rig.Render(x_m, y_m, yaw_rad, options, seed).image, PriorAt(x_m, distance_m));
}

void ExpectNoNumbers(const RulerMeasurement& m) {
  EXPECT_FALSE(m.ok());
  EXPECT_FALSE(m.reason.empty());
  EXPECT_TRUE(std::isnan(m.along_px) && std::isnan(m.edge_px) && std::isnan(m.rotation_rad));
  EXPECT_TRUE(std::isnan(m.along_m) && std::isnan(m.edge_m) && std::isnan(m.distance_m));
}

// ---- accuracy ---------------------------------------------------------------------------------------------------

// Offsets anywhere within a pitch, rotations up to 2 degrees either way, the edge at various distances: RMS errors
// against the truth, and the ratio to the Cramer-Rao bound.
TEST(RulerMeasurement, MeetsTheAccuracyTargetsOverPhaseRotationAndEdgeOffset) {
  const Rig& rig = SharedRig();
  RulerMeasurer measurer(rig.ruler, rig.camera);
  const double degree = kPi / 180.0;
  const std::vector<double> yaws = {-2.0 * degree, -0.9 * degree, 0.35 * degree, 1.4 * degree, 2.0 * degree};
  constexpr int kPhases = 8;
  // Cramer-Rao bound of one step edge per scanline (docs/vision.md, "Measurement"): sigma_n^2 / sum (dI/dx)^2 with
  // dI/dx = C g(x; s) and sum g^2 = 1 / (2 sqrt(pi) s), s^2 = blur^2 + 1/12 (the pixel's width), sigma_n^2 = noise^2 +
  // 1/12 (rounding to grey levels). A graduation's centre averages two edges fitted over N scanlines spanning L px;
  // at the principal point, Delta px along the graduation from the middle of the fitted part, a line's offset has
  // the variance sigma^2 / N (1 + 12 Delta^2 / L^2).
  const double metres_per_px = kStandoffM / rig.camera.fx_px;
  const MeasurementOptions defaults;
  const double s = std::sqrt(1.0 + 1.0 / 12.0);
  const double noise2 = kNoiseGrey * kNoiseGrey + 1.0 / 12.0;
  const double per_scanline = std::sqrt(noise2 * 2.0 * std::sqrt(kPi) * s) / kContrastGrey;
  const double fitted_px = rig.ruler.minor_length_m / metres_per_px - 2.0 * defaults.end_margin_px;
  const double scanlines = fitted_px / defaults.graduation_scanline_step;
  const double middle_b_px = (rig.ruler.mark_start_m + 0.5 * rig.ruler.minor_length_m) / metres_per_px;
  double along2 = 0.0, edge2 = 0.0, rotation2 = 0.0, along_m2 = 0.0, edge_m2 = 0.0, predicted_along2 = 0.0;
  double bound2 = 0.0;
  int frames = 0;
  for (std::size_t r = 0; r < yaws.size(); ++r) {
    for (int p = 0; p < kPhases; ++p) {
      // c_x - k pitch from -0.5 to +0.5 pitch (an irrational step, so the edges' pixel phases all differ), c_y from
      // 1.0 to 2.6 mm (the principal point over the graduations, the edge 100 to 260 px below it).
      const double fraction = -0.5 + (p + 0.5 + 0.137 * static_cast<double>(r)) / kPhases;
      const double x = (37 + static_cast<int>(r)) * rig.ruler.pitch_m + fraction * rig.ruler.pitch_m;
      const double y = 1.0e-3 + 1.6e-3 * (p * 5 + r) / (kPhases * 5.0);
      const RenderedFrame frame = rig.Render(x, y, yaws[r], Realistic(), 1000 + 10 * r + p);
      const MeasurementTruth& truth = frame.truth.measurement;
      measurer.Reset();
      const RulerMeasurement m = measurer.Measure(frame.image, PriorAt(x + 0.3e-3, truth.distance_m));
      ASSERT_TRUE(m.ok()) << StatusName(m.status) << ": " << m.reason << " at x " << x << " y " << y;
      EXPECT_EQ(m.graduation, truth.nearest_graduation);
      EXPECT_EQ(m.graduation_period, 0);
      const TruthPx px = TruthInPixels(frame, rig.camera);
      along2 += std::pow(m.along_px - px.along, 2);
      edge2 += std::pow(m.edge_px - px.edge, 2);
      rotation2 += std::pow(m.rotation_rad - truth.rotation_rad, 2);
      along_m2 += std::pow(m.along_m - truth.offset_m.x(), 2);
      edge_m2 += std::pow(m.edge_m - truth.offset_m.y(), 2);
      predicted_along2 += m.quality.along_sigma_px * m.quality.along_sigma_px;
      const double lever_px = px.edge - middle_b_px;
      bound2 += per_scanline * per_scanline / (2.0 * scanlines) * (1.0 + 12.0 * std::pow(lever_px / fitted_px, 2));
      EXPECT_DOUBLE_EQ(m.distance_m, truth.distance_m);
      ++frames;
    }
  }
  const double along_rms = std::sqrt(along2 / frames), edge_rms = std::sqrt(edge2 / frames);
  const double rotation_rms = std::sqrt(rotation2 / frames);
  const double crb_along = std::sqrt(bound2 / frames);
  std::printf("%d frames: RMS along %.4f px (%.3f um), edge %.4f px (%.3f um), rotation %.2e rad\n", frames, along_rms,
              1e6 * std::sqrt(along_m2 / frames), edge_rms, 1e6 * std::sqrt(edge_m2 / frames), rotation_rms);
  std::printf("Cramer-Rao: %.4f px per scanline, along %.4f px RMS over 2 x %.0f scanlines; RMS / CRB = %.2f; fit's "
              "own sigma %.4f px\n",
              per_scanline, crb_along, scanlines, along_rms / crb_along, std::sqrt(predicted_along2 / frames));
  EXPECT_LE(along_rms, kOffsetTargetPx);
  EXPECT_LE(edge_rms, kOffsetTargetPx);
  EXPECT_LE(rotation_rms, kRotationTargetRad);
  EXPECT_LE(std::sqrt(along_m2 / frames), kOffsetTargetPx * metres_per_px);
  EXPECT_LE(std::sqrt(edge_m2 / frames), kOffsetTargetPx * metres_per_px);
  // The estimator is efficient: within a factor 2 of the bound for the pixels it uses (the rest is the renderer's
  // pixel-grid blur, docs/vision.md).
  EXPECT_LE(along_rms / crb_along, 2.0);
}

// The mean error over frames at each sub-pixel phase of the edges: flat. With the ruler square to the pixel grid
// every scanline of an edge has the same phase, the worst case.
TEST(RulerMeasurement, HasNoBiasAcrossSubPixelPhase) {
  const Rig& rig = SharedRig();
  RulerMeasurer measurer(rig.ruler, rig.camera);
  constexpr int kPhases = 10, kSeeds = 3;
  for (double yaw : {0.0, 0.012}) {
    double worst_along = 0.0, worst_edge = 0.0;
    for (int p = 0; p < kPhases; ++p) {
      double along = 0.0, edge = 0.0;
      for (int seed = 0; seed < kSeeds; ++seed) {
        const double step = p / static_cast<double>(kPhases) * 10e-6;  // a tenth of a pixel
        const double x = 0.0201 + step, y = 0.0017 + step;
        const RenderedFrame frame = rig.Render(x, y, yaw, Realistic(), 500 + 7 * p + seed);
        measurer.Reset();
        const RulerMeasurement m = measurer.Measure(frame.image, PriorAt(x, frame.truth.measurement.distance_m));
        ASSERT_TRUE(m.ok()) << m.reason;
        const TruthPx px = TruthInPixels(frame, rig.camera);
        along += (m.along_px - px.along) / kSeeds;
        edge += (m.edge_px - px.edge) / kSeeds;
      }
      std::printf("yaw %.3f rad, phase %.1f px: mean error along %+.4f px, edge %+.4f px\n", yaw, 0.1 * p, along, edge);
      worst_along = std::max(worst_along, std::abs(along));
      worst_edge = std::max(worst_edge, std::abs(edge));
    }
    // A mean of kSeeds frames has a noise of 0.0038 / sqrt(3) = 0.0022 px (the RMS of the accuracy test); 3.5 of
    // those bound the worst of the phases. A bias that follows the phase shows above it: the renderer's former
    // blur of the pixel grid put a +-0.011 px sinusoid here at yaw 0 (docs/vision.md); the fit's own model bias is
    // below 1e-4 px.
    const double bound = 0.008;
    EXPECT_LE(worst_along, bound) << "yaw " << yaw;
    EXPECT_LE(worst_edge, bound) << "yaw " << yaw;
  }
}

TEST(RulerMeasurement, ConvertsToMetresWithOrWithoutTheDistance) {
  const Rig& rig = SharedRig();
  RulerMeasurer measurer(rig.ruler, rig.camera);
  const double x = 0.05536, y = 0.0021;
  const RenderedFrame frame = rig.Render(x, y, 0.01, Realistic(), 77);
  const MeasurementTruth& truth = frame.truth.measurement;
  MeasurementPrior prior;
  prior.axis_x_m = x;
  const RulerMeasurement m = measurer.Detect(frame.image, prior);
  ASSERT_TRUE(m.ok()) << m.reason;
  // Without t the scale comes from the measured pitch, good to the pitch's own accuracy.
  EXPECT_TRUE(m.distance_from_pitch);
  EXPECT_NEAR(m.distance_m, truth.distance_m, 1e-4 * truth.distance_m);
  EXPECT_NEAR(m.pitch_px, rig.camera.fx_px * rig.ruler.pitch_m / truth.distance_m, 0.02);
  EXPECT_NEAR(m.along_m, truth.offset_m.x(), 0.5e-6);
  EXPECT_NEAR(m.edge_m, truth.offset_m.y(), 0.5e-6);
  EXPECT_EQ(m.graduation, truth.nearest_graduation);
  EXPECT_EQ(m.kind, KindOf(rig.ruler, truth.nearest_graduation));
  const Eigen::Vector3d offset = m.offset_m();
  EXPECT_EQ(offset.x(), m.along_m);
  EXPECT_EQ(offset.z(), m.distance_m);
}

// A lens with ordinary distortion: the fits work in undistorted coordinates, where the ruler's lines are straight.
TEST(RulerMeasurement, MeasuresThroughLensDistortion) {
  const RulerSpec ruler = LoadRulerFile(kLabRuler);
  CameraModel camera = TestCamera();
  camera.distortion = {-0.8, 3.0, 2e-4, -1e-4, 0.0};  // 16 px at the image corners (the lab lens: 0.8 px)
  const RulerCamera synthetic(ruler, camera);
  RulerMeasurer measurer(ruler, camera);
  double along2 = 0.0, edge2 = 0.0;
  constexpr int kFrames = 4;
  for (int i = 0; i < kFrames; ++i) {
    const double x = 0.0303 + 0.23e-3 * i, y = 0.0012 + 0.4e-3 * i;
    const RenderedFrame frame = synthetic.Render(PerpendicularPose(x, y, kStandoffM, 0.01 * i), Realistic(), 90 + i);
    measurer.Reset();
    const RulerMeasurement m = measurer.Measure(frame.image, PriorAt(x, frame.truth.measurement.distance_m));
    ASSERT_TRUE(m.ok()) << m.reason;
    EXPECT_EQ(m.graduation, frame.truth.measurement.nearest_graduation);
    const TruthPx px = TruthInPixels(frame, camera);
    along2 += std::pow(m.along_px - px.along, 2);
    edge2 += std::pow(m.edge_px - px.edge, 2);
    EXPECT_NEAR(m.rotation_rad, frame.truth.measurement.rotation_rad, kRotationTargetRad);
  }
  EXPECT_LE(std::sqrt(along2 / kFrames), kOffsetTargetPx);
  EXPECT_LE(std::sqrt(edge2 / kFrames), kOffsetTargetPx);
}

// A camera tilted by a degree or so off the perpendicular, about its own x and y axes (its axis then meets the ruler
// 1.3 mm away from where it did). The ruler plane's tilt is estimated from the lines (tests/test_vision_tilt.cc
// takes it to 25 degrees): the offsets meet the targets; the perpendicular conversion of before, kept as an
// option, is off by the perspective's first order at the edge, d / t x the tilt (docs/vision.md, "Tilted camera").
TEST(RulerMeasurement, MeasuresASmallTiltToTheTargets) {
  const Rig& rig = SharedRig();
  RulerMeasurer measurer(rig.ruler, rig.camera);
  MeasurementOptions perpendicular;
  perpendicular.estimate_tilt = false;
  RulerMeasurer assuming(rig.ruler, rig.camera, perpendicular);
  const double degree = kPi / 180.0;
  const double tilts[3][2] = {{1.5, 0.0}, {0.0, -1.2}, {1.0, 1.0}};  // about the camera's x and y axes, degrees
  for (const auto& tilt : tilts) {
    Eigen::Isometry3d pose = PerpendicularPose(0.0712, 0.0019, kStandoffM, 0.01);
    pose.linear() = pose.linear() * (Eigen::AngleAxisd(tilt[0] * degree, Eigen::Vector3d::UnitX()) *
                                     Eigen::AngleAxisd(tilt[1] * degree, Eigen::Vector3d::UnitY()))
                                        .toRotationMatrix();
    const RenderedFrame frame = rig.synthetic.Render(pose, Realistic(), 81);
    const MeasurementTruth& truth = frame.truth.measurement;
    measurer.Reset();
    const MeasurementPrior prior = PriorAt(truth.axis_point_ruler_m.x(), truth.distance_m);
    const RulerMeasurement m = measurer.Measure(frame.image, prior);
    ASSERT_TRUE(m.ok()) << m.reason;
    EXPECT_EQ(m.graduation, truth.nearest_graduation);
    const RulerMeasurement old = assuming.Measure(frame.image, prior);
    ASSERT_TRUE(old.ok()) << old.reason;
    const double metres_per_px = truth.distance_m / rig.camera.fx_px;
    const double perspective = std::abs(truth.offset_m.y()) / truth.distance_m * std::hypot(tilt[0], tilt[1]) * degree;
    std::printf("tilt %.1f %.1f deg (%.2f deg measured): errors along %+.3f um, edge %+.3f um, rotation %+.2e rad; "
                "taken as perpendicular: edge %+.3f um (bound %.3f)\n",
                tilt[0], tilt[1], m.tilt_rad / degree, 1e6 * (m.along_m - truth.offset_m.x()),
                1e6 * (m.edge_m - truth.offset_m.y()), m.rotation_rad - truth.rotation_rad,
                1e6 * (old.edge_m - truth.offset_m.y()), 1e6 * 1.5 * perspective * std::abs(truth.offset_m.y()));
    EXPECT_NEAR(m.tilt_rad, std::hypot(tilt[0], tilt[1]) * degree, 2e-3);
    EXPECT_NEAR(m.along_m, truth.offset_m.x(), 1.5 * kOffsetTargetPx * metres_per_px);
    EXPECT_NEAR(m.edge_m, truth.offset_m.y(), 1.5 * kOffsetTargetPx * metres_per_px);
    EXPECT_NEAR(m.rotation_rad, truth.rotation_rad, kRotationTargetRad);
    // Without the tilt: first order in it, as docs/vision.md says, when the depth changes across the ruler (a tilt
    // about the camera's x; about its y the edge's offset is measured where the depth is c's).
    EXPECT_NEAR(old.edge_m, truth.offset_m.y(), 1.5 * perspective * std::abs(truth.offset_m.y()) + 0.2e-6);
    if (tilt[0] != 0.0) {
      EXPECT_GT(std::abs(old.edge_m - truth.offset_m.y()), 10.0 * kOffsetTargetPx * metres_per_px);
    }
  }
}

// A speck of dust on a tracked graduation's edge costs the scanlines it covers, not accuracy; motion blur along the
// ruler during the exposure is symmetric, so a graduation's centre (half-way through the motion) stays unbiased.
TEST(RulerMeasurement, DropsTheScanlinesOfDustAndStaysUnbiasedUnderMotionBlur) {
  const Rig& rig = SharedRig();
  RulerMeasurer measurer(rig.ruler, rig.camera);
  const double x = 0.1234, y = 0.0016;
  const RenderedFrame clean = rig.Render(x, y, 0.008, Realistic(), 701);
  const GraduationTruth* near = nullptr;
  for (const GraduationTruth& g : clean.truth.graduations) {
    if (g.index == clean.truth.measurement.nearest_graduation) near = &g;
  }
  ASSERT_NE(near, nullptr);
  // A dark speck of 6 px radius on its lower edge, 60 px into the bar.
  const Eigen::Vector2d on_edge = near->lower_edge.points_px[near->lower_edge.points_px.size() / 3];
  RenderOptions dusty = Realistic();
  Occluder speck;
  speck.shape = Occluder::Shape::kDisc;
  speck.centre_px = on_edge;
  speck.radius_px = 6.0;
  speck.grey = 20.0;
  dusty.occluders.push_back(speck);
  RenderOptions moving = Realistic();
  moving.motion_m = Eigen::Vector3d(30e-6, 0.0, 0.0);  // 3 px along the ruler during the exposure
  moving.motion_steps = 12;
  for (const RenderOptions* options : {&dusty, &moving}) {
    const RenderedFrame frame = rig.Render(x, y, 0.008, *options, 702);
    measurer.Reset();
    const RulerMeasurement m = measurer.Measure(frame.image, PriorAt(x, frame.truth.measurement.distance_m));
    ASSERT_TRUE(m.ok()) << m.reason;
    const TruthPx px = TruthInPixels(frame, rig.camera);
    EXPECT_NEAR(m.along_px, px.along, kOffsetTargetPx);
    EXPECT_NEAR(m.edge_px, px.edge, kOffsetTargetPx);
    if (options == &dusty) {
      int rejected = 0;
      for (const MeasuredLine& line : m.lines) rejected += line.scanlines_rejected;
      EXPECT_GE(rejected, 3) << "the speck's scanlines";
      EXPECT_LT(m.quality.score, 1.0);
    }
  }
}

// ---- sequences and the graduation index -------------------------------------------------------------------------

// An RMC run: steps of one pitch with the robot's small errors, told by the commanded step; then steps of 1.7 and
// 3.4 pitches (more than half a pitch of image motion) and a step back. Tracking keeps the index right.
TEST(RulerMeasurement, TracksStepsAlongTheRulerAndKeepsTheIndex) {
  const Rig& rig = SharedRig();
  RulerMeasurer measurer(rig.ruler, rig.camera);
  const double pitch = rig.ruler.pitch_m;
  const std::vector<double> steps = {0.0, pitch, pitch, pitch, 1.7 * pitch, 3.4 * pitch, -2.0 * pitch, pitch};
  const std::vector<double> robot_error = {0.0, 12e-6, -8e-6, 20e-6, -15e-6, 5e-6, 9e-6, -11e-6};
  double commanded = 0.0, along2 = 0.0;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    commanded += steps[i];
    const double x = commanded + robot_error[i];
    const double y = 0.0016 + 0.5 * robot_error[i];
    const RenderedFrame frame = rig.Render(x, y, 0.005, Realistic(), 300 + i);
    MeasurementPrior prior;
    prior.distance_m = frame.truth.measurement.distance_m;
    if (i == 0) {
      prior.axis_x_m = 0.0;  // taught centred on graduation 0
    } else {
      prior.step_x_m = steps[i];
    }
    const RulerMeasurement m = measurer.Measure(frame.image, prior);
    ASSERT_TRUE(m.ok()) << "frame " << i << ": " << m.reason;
    EXPECT_EQ(m.graduation, frame.truth.measurement.nearest_graduation) << "frame " << i;
    EXPECT_EQ(m.tracked, i > 0) << "frame " << i << ": " << m.reason;
    EXPECT_GT(m.quality.score, 0.9) << "frame " << i;
    along2 += std::pow(m.along_px - TruthInPixels(frame, rig.camera).along, 2);
  }
  EXPECT_LE(std::sqrt(along2 / steps.size()), kOffsetTargetPx);
}

// A frame that cannot be measured between steps: its commanded step still counts for the next frame's prior (which
// then needs no correction from the marks).
TEST(RulerMeasurement, CountsTheStepsOfFramesThatCouldNotBeMeasured) {
  const Rig& rig = SharedRig();
  RulerMeasurer measurer(rig.ruler, rig.camera);
  const double pitch = rig.ruler.pitch_m, start = 0.0803;
  MeasurementPrior prior;
  prior.axis_x_m = start;
  ASSERT_TRUE(measurer.Measure(rig.Render(start, 0.0015, 0.0, Realistic(), 601).image, prior).ok());
  MeasurementPrior step;
  step.step_x_m = pitch;
  const cv::Mat blank(rig.camera.height_px, rig.camera.width_px, CV_8UC1, cv::Scalar(0));
  EXPECT_EQ(measurer.Measure(blank, step).status, MeasurementStatus::kBlank);
  const RenderedFrame frame = rig.Render(start + 2.0 * pitch, 0.0015, 0.0, Realistic(), 602);
  const RulerMeasurement m = measurer.Measure(frame.image, step);
  ASSERT_TRUE(m.ok()) << m.reason;
  EXPECT_EQ(m.graduation, frame.truth.measurement.nearest_graduation);
  EXPECT_EQ(m.index_note.find("moved"), std::string::npos) << m.index_note;
}

// Without a prior for the motion, tracking assumes the ruler stayed put; a jump of 2.3 pitches is beyond ViSP's
// search, the detection that follows is numbered from the marks in view (a major every 10, a mid every 5).
TEST(RulerMeasurement, RecoversTheIndexFromTheMarksAfterAnUnannouncedJump) {
  const Rig& rig = SharedRig();
  RulerMeasurer measurer(rig.ruler, rig.camera);
  const double pitch = rig.ruler.pitch_m;
  const std::vector<double> positions = {0.0153, 0.01533, 0.0153 + 2.3 * pitch, 0.0153 + 2.3 * pitch - 0.4 * pitch};
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const RenderedFrame frame = rig.Render(positions[i], 0.0018, -0.004, Realistic(), 400 + i);
    MeasurementPrior prior;
    if (i == 0) prior.axis_x_m = 0.0153;
    const RulerMeasurement m = measurer.Measure(frame.image, prior);
    ASSERT_TRUE(m.ok()) << "frame " << i << ": " << m.reason;
    EXPECT_EQ(m.graduation, frame.truth.measurement.nearest_graduation) << "frame " << i;
    EXPECT_NEAR(m.along_px, TruthInPixels(frame, rig.camera).along, 0.05) << "frame " << i;
  }
}

// No prior at all: the offsets are measured, the index only modulo the mark period.
TEST(RulerMeasurement, GivesTheIndexModuloTheMarkPeriodWithoutAPrior) {
  const Rig& rig = SharedRig();
  RulerMeasurer measurer(rig.ruler, rig.camera);
  const RenderedFrame frame = rig.Render(0.2374, 0.0014, 0.0, Realistic(), 11);
  const RulerMeasurement m = measurer.Measure(frame.image);
  ASSERT_TRUE(m.ok()) << m.reason;
  EXPECT_EQ(m.graduation_period, 10);
  EXPECT_EQ(m.graduation, frame.truth.measurement.nearest_graduation % 10);
  EXPECT_NEAR(m.along_px, TruthInPixels(frame, rig.camera).along, 0.05);

  // With the start given in the options instead, absolute from the first frame.
  MeasurementOptions options;
  options.first_axis_x_m = 0.2374 + 0.0031;  // three pitches off: the marks in view correct it
  RulerMeasurer started(rig.ruler, rig.camera, options);
  const RulerMeasurement absolute = started.Measure(frame.image);
  ASSERT_TRUE(absolute.ok()) << absolute.reason;
  EXPECT_EQ(absolute.graduation_period, 0);
  EXPECT_EQ(absolute.graduation, frame.truth.measurement.nearest_graduation);
}

// ---- frames that cannot be measured ------------------------------------------------------------------------------

TEST(RulerMeasurement, ReportsHeavyBlur) {
  const RulerMeasurement m = MeasureOne(0.0421, 0.0016, 0.01, Realistic(6.0), 21);
  EXPECT_EQ(m.status, MeasurementStatus::kBlurred) << m.reason;
  ExpectNoNumbers(m);
}

TEST(RulerMeasurement, ReportsAnOcclusionOverTheCentre) {
  const Rig& rig = SharedRig();
  RulerMeasurer measurer(rig.ruler, rig.camera);
  // A finger: a dark disc over the principal point, on the graduations next to it.
  RenderOptions options = Realistic();
  Occluder finger;
  finger.shape = Occluder::Shape::kDisc;
  finger.centre_px = Eigen::Vector2d(rig.camera.cx_px, rig.camera.cy_px + 60.0);
  finger.radius_px = 110.0;
  finger.grey = 30.0;
  options.occluders.push_back(finger);
  const double x = 0.0466;
  const RenderedFrame clear = rig.Render(x, 0.0016, 0.0, Realistic(), 31);
  ASSERT_TRUE(measurer.Measure(clear.image, PriorAt(x, kStandoffM)).ok());
  const RenderedFrame frame = rig.Render(x, 0.0016, 0.0, options, 32);
  // Tracked from the clear frame, and detected afresh: both see the occlusion.
  const RulerMeasurement tracked = measurer.Measure(frame.image, PriorAt(x, kStandoffM));
  EXPECT_EQ(tracked.status, MeasurementStatus::kOccluded) << tracked.reason;
  ExpectNoNumbers(tracked);
  const RulerMeasurement detected = measurer.Detect(frame.image, PriorAt(x, kStandoffM));
  EXPECT_EQ(detected.status, MeasurementStatus::kOccluded) << detected.reason;
  ExpectNoNumbers(detected);
}

TEST(RulerMeasurement, ReportsASaturatedImage) {
  RenderOptions options = Realistic();
  options.white_grey = 600.0;  // the body burns out at 255
  const RulerMeasurement m = MeasureOne(0.0333, 0.0016, 0.01, options, 41);
  EXPECT_EQ(m.status, MeasurementStatus::kSaturated) << m.reason;
  ExpectNoNumbers(m);
}

TEST(RulerMeasurement, ReportsBlankImages) {
  const Files rig;  // no rendering here
  RulerMeasurer measurer(rig.ruler, rig.camera);
  for (int grey : {0, 128, 255}) {
    const cv::Mat blank(rig.camera.height_px, rig.camera.width_px, CV_8UC1, cv::Scalar(grey));
    const RulerMeasurement m = measurer.Measure(blank);
    EXPECT_EQ(m.status, MeasurementStatus::kBlank) << "grey " << grey << ": " << m.reason;
    ExpectNoNumbers(m);
  }
  // Pure noise has contrast but no ruler.
  cv::Mat noise(rig.camera.height_px, rig.camera.width_px, CV_8UC1);
  cv::randu(noise, 0, 256);
  const RulerMeasurement m = measurer.Measure(noise);
  EXPECT_FALSE(m.ok()) << m.reason;
  ExpectNoNumbers(m);
}

TEST(RulerMeasurement, ReportsAMissingEdge) {
  const Rig& rig = SharedRig();
  RulerMeasurer measurer(rig.ruler, rig.camera);
  // c_y = 6.5 mm: the edge is 650 px below the principal point, off the image; the graduations are in view.
  const RenderedFrame frame = rig.Render(0.0361, 0.0065, 0.0, Realistic(), 51);
  ASSERT_FALSE(frame.truth.edge_visible);
  const RulerMeasurement m = measurer.Measure(frame.image, PriorAt(0.0361, kStandoffM));
  EXPECT_EQ(m.status, MeasurementStatus::kEdgeNotFound) << m.reason;
  ExpectNoNumbers(m);
}

TEST(RulerMeasurement, ReportsADistanceThatDisagreesWithThePitch) {
  const RulerMeasurement m = MeasureOne(0.0291, 0.0016, 0.0, Realistic(), 61, 1.1 * kStandoffM);
  EXPECT_EQ(m.status, MeasurementStatus::kScaleMismatch) << m.reason;
  ExpectNoNumbers(m);
}

// A prior 5 pitches off with a major mark every 10: two graduations fit equally well, so no index is given.
TEST(RulerMeasurement, ReportsAnUndecidableIndex) {
  const Rig& rig = SharedRig();
  RulerMeasurer measurer(rig.ruler, rig.camera);
  const double x = 0.0250;
  const RenderedFrame frame = rig.Render(x, 0.0016, 0.0, Realistic(), 71);
  const RulerMeasurement m = measurer.Measure(frame.image, PriorAt(x + 5.0 * rig.ruler.pitch_m, kStandoffM));
  EXPECT_EQ(m.status, MeasurementStatus::kIndexUncertain) << m.reason;
  ExpectNoNumbers(m);
  // 4 pitches off is still decided by the marks.
  const RulerMeasurement decided = measurer.Measure(frame.image, PriorAt(x + 4.0 * rig.ruler.pitch_m, kStandoffM));
  ASSERT_TRUE(decided.ok()) << decided.reason;
  EXPECT_EQ(decided.graduation, frame.truth.measurement.nearest_graduation);
}

TEST(RulerMeasurement, RejectsImagesTheCameraCannotHaveTaken) {
  const Files rig;  // no rendering here
  RulerMeasurer measurer(rig.ruler, rig.camera);
  EXPECT_THROW(measurer.Measure(cv::Mat()), MeasurementInputError);
  EXPECT_THROW(measurer.Measure(cv::Mat(rig.camera.height_px, rig.camera.width_px, CV_8UC3, cv::Scalar(0, 0, 0))),
               MeasurementInputError);
  EXPECT_THROW(measurer.Measure(cv::Mat(rig.camera.height_px, rig.camera.width_px, CV_16UC1, cv::Scalar(0))),
               MeasurementInputError);
  EXPECT_THROW(measurer.Measure(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0))), MeasurementInputError);
  try {
    measurer.Measure(cv::Mat(rig.camera.width_px, rig.camera.height_px, CV_8UC1, cv::Scalar(0)));
    FAIL() << "a transposed image was accepted";
  } catch (const MeasurementInputError& e) {
    EXPECT_NE(std::string(e.what()).find("1024 x 1280 px but camera 'pulnix_1x' is 1280 x 1024"),
              std::string::npos)
        << e.what();
  }
  MeasurementPrior bad;
  bad.distance_m = -1.0;
  const cv::Mat blank(rig.camera.height_px, rig.camera.width_px, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(measurer.Measure(blank, bad), std::invalid_argument);
}

TEST(RulerMeasurement, RejectsBadConfiguration) {
  const Files rig;  // no rendering here
  MeasurementOptions options;
  options.mask_size_px = 4;
  EXPECT_EQ(options.Problem(), "mask_size_px: must be odd, 3..15, got 4");
  EXPECT_THROW(RulerMeasurer(rig.ruler, rig.camera, options), std::invalid_argument);
  CameraModel camera = rig.camera;
  camera.fx_px = -1.0;
  EXPECT_THROW(RulerMeasurer(rig.ruler, camera), std::invalid_argument);
  RulerSpec ruler = rig.ruler;
  ruler.line_width_m = 2.0 * ruler.pitch_m;
  EXPECT_THROW(RulerMeasurer(ruler, rig.camera), std::invalid_argument);
}

// ---- rmc-measure ------------------------------------------------------------------------------------------------

const std::string kMeasureTool = std::string(RMC_BINARY_DIR) + "/tools/rmc-measure";

std::string Quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

class MeasureTool : public rmc::testing::FolderTest {
 protected:
  MeasureTool() : FolderTest("rmc_test_vision_measure_") {}

  void SetUp() override {
    FolderTest::SetUp();
    ASSERT_TRUE(std::filesystem::exists(kMeasureTool)) << kMeasureTool << " is missing: build rmc-measure first";
  }

  // Runs rmc-measure with the arguments; its exit code, and its stdout and stderr in out_ and err_.
  int Run(const std::vector<std::string>& arguments) {
    std::string command = Quote(kMeasureTool);
    for (const std::string& argument : arguments) command += " " + Quote(argument);
    command += " >" + Quote(Path(".out")) + " 2>" + Quote(Path(".err"));
    const int status = std::system(command.c_str());
    out_ = Read(Path(".out"));
    err_ = Read(Path(".err"));
    return status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  std::vector<std::string> Files() const { return {"--camera", kLabCamera, "--ruler", kLabRuler}; }

  // Renders the lab camera over the lab ruler at (x, y) mm, perpendicular, into `name`; its truth.
  MeasurementTruth RenderLab(double x_mm, double y_mm, const std::string& name, uint64_t seed) {
    const RulerCamera camera(LoadRulerFile(kLabRuler), LoadCameraFile(kLabCamera));
    RenderOptions options;
    options.blur_sigma_px = 1.0;
    const RenderedFrame frame = camera.Render(PerpendicularPose(x_mm / 1e3, y_mm / 1e3, kStandoffM, 0.004), options,
                                              seed);
    EXPECT_TRUE(cv::imwrite(Path(name), frame.image));
    return frame.truth.measurement;
  }

  std::string out_;
  std::string err_;
};

TEST_F(MeasureTool, MeasuresASequenceAsJson) {
  const MeasurementTruth first = RenderLab(120.37, 1.5, "a.png", 1);
  const MeasurementTruth second = RenderLab(121.35, 1.52, "b.png", 2);
  std::vector<std::string> arguments = Files();
  for (const char* extra : {"--distance-mm", "50", "--expect-x-mm", "120.3", "--step-mm", "1", "--json"}) {
    arguments.push_back(extra);
  }
  arguments.push_back(Path("a.png"));
  arguments.push_back(Path("b.png"));
  ASSERT_EQ(Run(arguments), 0) << err_ << out_;
  const nlohmann::json j = nlohmann::json::parse(out_);
  EXPECT_EQ(j["schema"], "rmc-measure/1");
  ASSERT_EQ(j["frames"].size(), 2u);
  const MeasurementTruth* truths[2] = {&first, &second};
  for (std::size_t i = 0; i < 2; ++i) {
    const nlohmann::json& frame = j["frames"][i];
    EXPECT_EQ(frame["status"], "ok") << frame.dump();
    EXPECT_EQ(frame["tracked"], i == 1);
    EXPECT_EQ(frame["graduation"], truths[i]->nearest_graduation);
    EXPECT_EQ(frame["graduation_period"], 0);
    EXPECT_NEAR(frame["along_m"].get<double>(), truths[i]->offset_m.x(), 0.5e-6);
    EXPECT_NEAR(frame["edge_m"].get<double>(), truths[i]->offset_m.y(), 0.5e-6);
    EXPECT_NEAR(frame["rotation_rad"].get<double>(), truths[i]->rotation_rad, kRotationTargetRad);
    EXPECT_EQ(frame["distance_m"].get<double>(), 0.05);
    EXPECT_GT(frame["quality"]["sites"].get<int>(), 20);
    EXPECT_GT(frame["quality"]["score"].get<double>(), 0.9) << frame.dump();
  }
}

TEST_F(MeasureTool, PrintsATableAndDrawsWhatItTracked) {
  const MeasurementTruth truth = RenderLab(47.62, 2.1, "frame.png", 3);
  std::vector<std::string> arguments = Files();
  for (const std::string& extra : {std::string("--annotate"), Path("frame.annotated.png"), Path("frame.png")}) {
    arguments.push_back(extra);
  }
  ASSERT_EQ(Run(arguments), 0) << err_;
  EXPECT_NE(out_.find("along_um"), std::string::npos) << out_;
  // Without --expect-x-mm the index is known modulo the mark period.
  EXPECT_NE(out_.find(std::to_string(truth.nearest_graduation % 10) + " mod 10"), std::string::npos) << out_;
  const cv::Mat drawn = cv::imread(Path("frame.annotated.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(drawn.type(), CV_8UC3);
  EXPECT_EQ(drawn.cols, 1280);
  EXPECT_EQ(drawn.rows, 1024);
}

TEST_F(MeasureTool, ExitsWithOneWhenAnImageCannotBeMeasured) {
  ASSERT_TRUE(cv::imwrite(Path("blank.png"), cv::Mat(1024, 1280, CV_8UC1, cv::Scalar(90))));
  std::vector<std::string> arguments = Files();
  arguments.push_back("--json");
  arguments.push_back(Path("blank.png"));
  ASSERT_EQ(Run(arguments), 1) << err_;
  const nlohmann::json j = nlohmann::json::parse(out_);
  EXPECT_EQ(j["frames"][0]["status"], "blank");
  EXPECT_TRUE(j["frames"][0]["along_m"].is_null());
  EXPECT_TRUE(j["frames"][0]["graduation"].is_null());
}

// The frame (issue 12): 2 mm beyond the edge only the minor marks can be told from the longer ones, which
// repeat every 5 graduations; a prior 3 pitches off used to give graduation 113 with exit 0. Refused now (exit 1),
// and decided by the exact prior.
TEST_F(MeasureTool, RefusesAnIndexTheMarksCannotDecide) {
  const MeasurementTruth truth = RenderLab(118.2, -2.0, "beyond_edge.png", 7);
  std::vector<std::string> arguments = Files();
  for (const char* extra : {"--distance-mm", "50", "--json", "--expect-x-mm"}) arguments.push_back(extra);
  std::vector<std::string> off = arguments, exact = arguments;
  off.push_back("115.2");
  off.push_back(Path("beyond_edge.png"));
  ASSERT_EQ(Run(off), 1) << err_ << out_;
  EXPECT_EQ(nlohmann::json::parse(out_)["frames"][0]["status"], "index_uncertain") << out_;
  exact.push_back("118.2");
  exact.push_back(Path("beyond_edge.png"));
  ASSERT_EQ(Run(exact), 0) << err_ << out_;
  EXPECT_EQ(nlohmann::json::parse(out_)["frames"][0]["graduation"], truth.nearest_graduation) << out_;
}

// A rendered frame as PNG and as JPEG, cut in half: bad input, the file named, nothing measured (OpenCV alone
// decodes the JPEG's half and fills the rest with grey).
TEST_F(MeasureTool, RefusesTruncatedImagesWithExitCodeTwo) {
  RenderLab(120.37, 1.5, "whole.png", 4);
  const cv::Mat image = cv::imread(Path("whole.png"), cv::IMREAD_UNCHANGED);
  ASSERT_TRUE(cv::imwrite(Path("whole.jpg"), image));
  for (const std::string name : {"whole.png", "whole.jpg"}) {
    const std::string bytes = Read(Path(name));
    const std::string cut = "half_" + name;
    Write(cut, bytes.substr(0, bytes.size() / 2));
    std::vector<std::string> arguments = Files();
    arguments.push_back(Path(name));
    EXPECT_EQ(Run(arguments), 0) << name << ": " << err_;
    arguments.push_back(Path(cut));
    EXPECT_EQ(Run(arguments), 2) << cut << ": " << out_;
    EXPECT_NE(err_.find(Path(cut) + ": truncated"), std::string::npos) << err_;
    EXPECT_EQ(out_, "") << cut << ": nothing is measured before every image is checked";
  }
}

TEST_F(MeasureTool, RejectsBadInputWithExitCodeTwo) {
  ASSERT_TRUE(cv::imwrite(Path("good.png"), cv::Mat(1024, 1280, CV_8UC1, cv::Scalar(90))));
  ASSERT_TRUE(cv::imwrite(Path("small.png"), cv::Mat(512, 640, CV_8UC1, cv::Scalar(90))));
  ASSERT_TRUE(cv::imwrite(Path("colour.png"), cv::Mat(1024, 1280, CV_8UC3, cv::Scalar(90, 90, 90))));
  ASSERT_TRUE(cv::imwrite(Path("deep.png"), cv::Mat(1024, 1280, CV_16UC1, cv::Scalar(900))));
  Write("text.png", "not an image\n");
  Write("empty.png", "");
  Write("bad_camera.yaml", "schema: rmc-camera/1\nname: x\n");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"small.png", "640 x 512 px, but camera 'pulnix_1x' is 1280 x 1024"},
      {"colour.png", "3 channels"},
      {"deep.png", "16-bit pixels"},
      {"text.png", "cannot be read as an image"},
      {"empty.png", "cannot be read as an image"},
  };
  for (const auto& [file, message] : cases) {
    std::vector<std::string> arguments = Files();
    arguments.push_back(Path("good.png"));
    arguments.push_back(Path(file));
    EXPECT_EQ(Run(arguments), 2) << file;
    EXPECT_NE(err_.find(message), std::string::npos) << file << ": " << err_;
    EXPECT_EQ(out_, "") << file << ": nothing is measured before every image is checked";
  }
  EXPECT_EQ(Run({"--camera", Path("bad_camera.yaml"), "--ruler", kLabRuler, Path("good.png")}), 2);
  EXPECT_NE(err_.find("bad_camera.yaml:"), std::string::npos) << err_;
  EXPECT_EQ(Run({"--ruler", kLabRuler, Path("good.png")}), 2);
  EXPECT_EQ(Run({"--camera", kLabCamera, "--ruler", kLabRuler, Path("missing.png")}), 2);
  std::vector<std::string> two = Files();
  for (const std::string& extra : {std::string("--annotate"), Path("out.png"), Path("good.png"), Path("good.png")}) {
    two.push_back(extra);
  }
  EXPECT_EQ(Run(two), 2);
  EXPECT_NE(err_.find("must be an existing directory"), std::string::npos) << err_;
  std::vector<std::string> negative = Files();
  for (const std::string& extra : {std::string("--distance-mm"), std::string("-3"), Path("good.png")}) {
    negative.push_back(extra);
  }
  EXPECT_EQ(Run(negative), 2);
}

}  // namespace
}  // namespace rmc::vision

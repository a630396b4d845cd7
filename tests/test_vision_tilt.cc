// The ruler measurement of a tilted camera (vision/src/ruler_plane_pose.h): the ruler plane's orientation from the
// fitted lines, and the offsets read in that plane, against the synthetic ruler camera's exact truth (core's
// measurement model: c where the optical axis pierces the ruler, offset [c_x - k pitch, c_y, t]). Tilts about the
// ruler's x and y axes up to 15 degrees (what the planned campaign uses), with rotation and sub-pixel phase; the
// scale check on tilted views; the perpendicular case no worse than before the tilt was estimated.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "rmc/vision/camera_file.h"
#include "rmc/vision/ruler_camera.h"
#include "rmc/vision/ruler_measurement.h"
#include "rmc/vision/vision_files.h"
#include "vision_fixtures.h"

namespace rmc::vision {
namespace {

using testing::Realistic;

const std::string kSourceDir = RMC_SOURCE_DIR;
constexpr double kStandoffM = 0.05;
constexpr double kDegree = 3.14159265358979323846 / 180.0;
// Issue 4's target, 0.02 px RMS, on the ruler: 0.2 um at 10 um per pixel.
constexpr double kTargetM = 0.2e-6;

struct Rig {
  RulerSpec ruler = LoadRulerFile(kSourceDir + "/config/rulers/lab_600mm_1mm.yaml");
  CameraModel camera = LoadCameraFile(kSourceDir + "/config/cameras/pulnix_1x.yaml");
  RulerCamera synthetic{ruler, camera};
};
const Rig& SharedRig() {
  static const Rig rig;
  return rig;
}

// The camera looking at the ruler point (x, y) from t along its axis, turned by `yaw` in the image and tilted about
// the ruler's x and y axes through that point (a pivot turn of the campaign plans): the truth's c stays (x, y).
Eigen::Isometry3d TiltedPose(double x_m, double y_m, double yaw_rad, double tilt_x_rad, double tilt_y_rad) {
  const Eigen::Isometry3d perpendicular = PerpendicularPose(x_m, y_m, kStandoffM, yaw_rad);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(tilt_x_rad, Eigen::Vector3d::UnitX()) *
                   Eigen::AngleAxisd(tilt_y_rad, Eigen::Vector3d::UnitY()))
                      .toRotationMatrix() *
                  perpendicular.linear();
  pose.translation() = Eigen::Vector3d(x_m, y_m, 0.0) - kStandoffM * pose.linear().col(2);
  return pose;
}

struct Errors {
  double along2 = 0.0, edge2 = 0.0, rotation2 = 0.0, axis2 = 0.0;
  int frames = 0;
  double along() const { return std::sqrt(along2 / frames); }
  double edge() const { return std::sqrt(edge2 / frames); }
  double rotation() const { return std::sqrt(rotation2 / frames); }
  double axis() const { return std::sqrt(axis2 / frames); }
};

MeasurementPrior TruthPrior(const MeasurementTruth& truth) {
  MeasurementPrior prior;
  prior.axis_x_m = truth.axis_point_ruler_m.x();
  prior.distance_m = truth.distance_m;
  return prior;
}

// Measures the frame afresh with t and the prior position; adds its errors against the truth. The measurement.
RulerMeasurement MeasureAndCompare(RulerMeasurer* measurer, const Eigen::Isometry3d& pose, uint64_t seed,
                                   Errors* errors) {
  const RenderedFrame frame = SharedRig().synthetic.Render(pose, Realistic(), seed);
  const MeasurementTruth& truth = frame.truth.measurement;
  measurer->Reset();
  const RulerMeasurement m = measurer->Measure(frame.image, TruthPrior(truth));
  EXPECT_TRUE(m.ok()) << StatusName(m.status) << ": " << m.reason;
  if (!m.ok()) return m;
  EXPECT_EQ(m.graduation, truth.nearest_graduation);
  // The optical axis in ruler coordinates: the camera's z column of the pose.
  const Eigen::Vector3d axis = pose.linear().col(2);
  errors->along2 += std::pow(m.along_m - truth.offset_m.x(), 2);
  errors->edge2 += std::pow(m.edge_m - truth.offset_m.y(), 2);
  errors->rotation2 += std::pow(m.rotation_rad - truth.rotation_rad, 2);
  errors->axis2 += (m.axis_in_ruler - axis).squaredNorm();
  ++errors->frames;
  EXPECT_NEAR(m.tilt_rad, std::acos(-axis.z()), 1e-3);
  std::printf("  tilt %5.2f deg (%d lines): along %+.3f um, edge %+.3f um, rotation %+.2e rad, axis %.2e rad\n",
              m.tilt_rad / kDegree, m.tilt_lines, 1e6 * (m.along_m - truth.offset_m.x()),
              1e6 * (m.edge_m - truth.offset_m.y()), m.rotation_rad - truth.rotation_rad,
              (m.axis_in_ruler - axis).norm());
  return m;
}

// Two frames per tilt and axis: opposite signs, different sub-pixel phases along and across, c_y 1.2 and 2.3 mm
// (the principal point over the graduations' lower half, where the RMC centres it), small yaws.
Eigen::Isometry3d TestPose(const RulerSpec& ruler, int i, int axis, double tilt_deg) {
  const double x = (41 + 7 * i) * ruler.pitch_m + (0.37 * i - 0.21) * ruler.pitch_m;
  const double y = 1.2e-3 + 1.1e-3 * i;
  const double tilt = (i == 0 ? 1.0 : -1.0) * tilt_deg * kDegree;
  return TiltedPose(x, y, (0.6 - 1.1 * i) * kDegree, axis == 0 ? tilt : 0.0, axis == 1 ? tilt : 0.0);
}

// Issue 4's targets for every tilt the planned campaign uses before its pivot turns (15 degrees), about either axis;
// the perpendicular conversion (estimate_tilt false) misses them by far, so the tilt is what the test measures.
TEST(TiltedRulerMeasurement, MeetsTheTargetsUpToFifteenDegreesAboutEitherAxis) {
  const Rig& rig = SharedRig();
  RulerMeasurer measurer(rig.ruler, rig.camera);
  Errors all;
  for (double tilt_deg : {0.0, 2.0, 5.0, 10.0, 15.0}) {
    for (int axis = 0; axis < 2; ++axis) {
      Errors errors;
      for (int i = 0; i < 2; ++i) {
        const RulerMeasurement m = MeasureAndCompare(&measurer, TestPose(rig.ruler, i, axis, tilt_deg),
                                                     100 + 10 * i + axis, &errors);
        ASSERT_TRUE(m.ok());
        EXPECT_EQ(m.tilt_lines, 8) << "both side graduations fitted";
      }
      std::printf("tilt %4.1f deg about the ruler's %s: RMS along %.3f um, edge %.3f um, rotation %.2e rad, axis "
                  "%.2e rad\n",
                  tilt_deg, axis == 0 ? "x" : "y", 1e6 * errors.along(), 1e6 * errors.edge(), errors.rotation(),
                  errors.axis());
      EXPECT_LE(errors.along(), kTargetM) << tilt_deg << " deg about " << axis;
      EXPECT_LE(errors.edge(), kTargetM) << tilt_deg << " deg about " << axis;
      EXPECT_LE(errors.rotation(), 1e-4) << tilt_deg << " deg about " << axis;
      EXPECT_LE(errors.axis(), 1e-3) << tilt_deg << " deg about " << axis;
      all.along2 += errors.along2;
      all.edge2 += errors.edge2;
      all.frames += errors.frames;
    }
  }
  std::printf("all %d frames: RMS along %.3f um, edge %.3f um\n", all.frames, 1e6 * all.along(), 1e6 * all.edge());

  // The conversion of a perpendicular view, at 5 degrees about the ruler's x: the edge offset off by c_y x
  // (1 / cos - 1 + c_y / t x tilt), micrometres.
  MeasurementOptions perpendicular;
  perpendicular.estimate_tilt = false;
  RulerMeasurer assuming(rig.ruler, rig.camera, perpendicular);
  const RenderedFrame frame = rig.synthetic.Render(TestPose(rig.ruler, 1, 0, 5.0), Realistic(), 110);
  const RulerMeasurement m = assuming.Measure(frame.image, TruthPrior(frame.truth.measurement));
  ASSERT_TRUE(m.ok()) << m.reason;
  EXPECT_GT(std::abs(m.edge_m - frame.truth.measurement.offset_m.y()), 10.0 * kTargetM);
  EXPECT_EQ(m.tilt_lines, 0);
  EXPECT_EQ(m.tilt_rad, 0.0);
}

// Beyond the campaign's base tilt: 25 degrees about the ruler's y (the pitch foreshortened by 9 %, the ruler's
// depth 3 mm across the image), and a pivot turn's mix of tilt and roll.
TEST(TiltedRulerMeasurement, MeasuresLargerTiltsAboutTheRulersYAndMixedTurns) {
  const Rig& rig = SharedRig();
  RulerMeasurer measurer(rig.ruler, rig.camera);
  Errors errors;
  for (int i = 0; i < 2; ++i) MeasureAndCompare(&measurer, TestPose(rig.ruler, i, 1, 25.0), 300 + i, &errors);
  MeasureAndCompare(&measurer, TiltedPose(0.1234, 1.5e-3, 20.0 * kDegree, 3.0 * kDegree, -10.0 * kDegree), 303,
                    &errors);
  std::printf("larger tilts: RMS along %.3f um, edge %.3f um, rotation %.2e rad, axis %.2e rad\n",
              1e6 * errors.along(), 1e6 * errors.edge(), errors.rotation(), errors.axis());
  ASSERT_EQ(errors.frames, 3);
  EXPECT_LE(errors.along(), kTargetM);
  EXPECT_LE(errors.edge(), kTargetM);
  EXPECT_LE(errors.rotation(), 1e-4);
}

// The scale check compares the pair's spacing in the ruler plane, at the sensor's t, with the pitch: a 15 degree
// tilt shortens the pitch in the image by 3.4 %, beyond the 3 % the check allows, yet the view is right; a wrong t
// is still caught. Without t, t comes from the pitch in the plane.
TEST(TiltedRulerMeasurement, ChecksTheScaleOfATiltedView) {
  const Rig& rig = SharedRig();
  RulerMeasurer measurer(rig.ruler, rig.camera);
  const RenderedFrame frame = rig.synthetic.Render(TestPose(rig.ruler, 0, 1, 15.0), Realistic(), 401);
  const MeasurementTruth& truth = frame.truth.measurement;
  MeasurementPrior prior = TruthPrior(truth);
  const RulerMeasurement right = measurer.Measure(frame.image, prior);
  ASSERT_TRUE(right.ok()) << right.reason;
  EXPECT_NEAR(right.pitch_px, rig.camera.fx_px * rig.ruler.pitch_m / truth.distance_m * std::cos(15.0 * kDegree), 1.0);
  for (double wrong : {1.05, 0.95}) {
    prior.distance_m = wrong * truth.distance_m;
    measurer.Reset();
    const RulerMeasurement m = measurer.Measure(frame.image, prior);
    EXPECT_EQ(m.status, MeasurementStatus::kScaleMismatch) << wrong << ": " << m.reason;
    EXPECT_TRUE(std::isnan(m.edge_m) && std::isnan(m.tilt_rad));
  }
  // What the perpendicular view's check said of the right distance.
  MeasurementOptions perpendicular;
  perpendicular.estimate_tilt = false;
  RulerMeasurer assuming(rig.ruler, rig.camera, perpendicular);
  EXPECT_EQ(assuming.Measure(frame.image, TruthPrior(truth)).status, MeasurementStatus::kScaleMismatch);

  MeasurementPrior no_distance;
  no_distance.axis_x_m = truth.axis_point_ruler_m.x();
  measurer.Reset();
  const RulerMeasurement scaled = measurer.Measure(frame.image, no_distance);
  ASSERT_TRUE(scaled.ok()) << scaled.reason;
  EXPECT_TRUE(scaled.distance_from_pitch);
  EXPECT_NEAR(scaled.distance_m, truth.distance_m, 2e-4 * truth.distance_m);
  EXPECT_NEAR(scaled.along_m, truth.offset_m.x(), kTargetM);
  EXPECT_NEAR(scaled.edge_m, truth.offset_m.y(), 2.0 * kTargetM);
}

// The prior of frame i of a line of one-pitch steps that starts at c_x = start_x_m: where it starts for the first
// frame, the commanded step for the others, and the sensor's t.
MeasurementPrior StepPrior(int i, double start_x_m, double distance_m) {
  MeasurementPrior prior;
  prior.distance_m = distance_m;
  if (i == 0) {
    prior.axis_x_m = start_x_m;
  } else {
    prior.step_x_m = SharedRig().ruler.pitch_m;
  }
  return prior;
}

// An RMC line with the camera tilted by 10 degrees about the ruler's y and 4 about its x: steps of a pitch,
// tracked from frame to frame, the index kept.
TEST(TiltedRulerMeasurement, TracksStepsOfATiltedCamera) {
  const Rig& rig = SharedRig();
  RulerMeasurer measurer(rig.ruler, rig.camera);
  Errors errors;
  for (int i = 0; i < 4; ++i) {
    const double x = 0.2003 + i * rig.ruler.pitch_m + 4e-6 * (i % 2);
    const Eigen::Isometry3d pose = TiltedPose(x, 1.6e-3, 0.3 * kDegree, 4.0 * kDegree, 10.0 * kDegree);
    const RenderedFrame frame = rig.synthetic.Render(pose, Realistic(), 500 + i);
    const MeasurementTruth& truth = frame.truth.measurement;
    const RulerMeasurement m = measurer.Measure(frame.image, StepPrior(i, 0.2003, truth.distance_m));
    ASSERT_TRUE(m.ok()) << "frame " << i << ": " << m.reason;
    EXPECT_EQ(m.tracked, i > 0) << m.reason;
    EXPECT_EQ(m.graduation, truth.nearest_graduation);
    errors.along2 += std::pow(m.along_m - truth.offset_m.x(), 2);
    errors.edge2 += std::pow(m.edge_m - truth.offset_m.y(), 2);
    ++errors.frames;
  }
  EXPECT_LE(errors.along(), kTargetM);
  EXPECT_LE(errors.edge(), kTargetM);
}

// An RMC line measured twice, the same frames: with MeasurementPrior::same_orientation (the plane of the first frame
// carried along, no side fits) and without (every frame's own plane). c_y 2.3 mm, where the plane's tilt about the
// ruler's x matters most (edge error c_y^2 / t x the tilt's error).
struct LineErrors {
  Errors carried, fitted;
  double worst_axis_carried = 0.0, worst_axis_fitted = 0.0;
};
LineErrors MeasureLineBothWays(double tilt_x_rad, double tilt_y_rad, int frames, uint64_t seed) {
  const Rig& rig = SharedRig();
  RulerMeasurer carrying(rig.ruler, rig.camera), fitting(rig.ruler, rig.camera);
  LineErrors out;
  for (int i = 0; i < frames; ++i) {
    const double x = 0.1502 + i * rig.ruler.pitch_m + 3e-6 * (i % 3);
    const Eigen::Isometry3d pose = TiltedPose(x, 2.3e-3, 0.4 * kDegree, tilt_x_rad, tilt_y_rad);
    const RenderedFrame frame = rig.synthetic.Render(pose, Realistic(), seed + i);
    const MeasurementTruth& truth = frame.truth.measurement;
    MeasurementPrior prior = StepPrior(i, 0.1502, truth.distance_m);
    const RulerMeasurement fitted = fitting.Measure(frame.image, prior);
    prior.same_orientation = i > 0;
    const RulerMeasurement carried = carrying.Measure(frame.image, prior);
    EXPECT_TRUE(fitted.ok() && carried.ok()) << "frame " << i << ": " << fitted.reason << " / " << carried.reason;
    if (!fitted.ok() || !carried.ok()) continue;
    EXPECT_EQ(carried.graduation, truth.nearest_graduation);
    // The fast path: the first frame's plane, checked by the pair's 4 edges and one edge a side; the full fit: 8
    // edges, its own.
    EXPECT_EQ(carried.plane_carried_frames, i) << "frame " << i << ": the mean of the frames before";
    EXPECT_EQ(carried.tilt_lines, i > 0 ? 6 : 8) << "frame " << i;
    EXPECT_EQ(fitted.plane_carried_frames, 0);
    const Eigen::Vector3d axis = pose.linear().col(2);
    for (auto [m, errors, worst] : {std::make_tuple(&carried, &out.carried, &out.worst_axis_carried),
                                    std::make_tuple(&fitted, &out.fitted, &out.worst_axis_fitted)}) {
      errors->along2 += std::pow(m->along_m - truth.offset_m.x(), 2);
      errors->edge2 += std::pow(m->edge_m - truth.offset_m.y(), 2);
      errors->rotation2 += std::pow(m->rotation_rad - truth.rotation_rad, 2);
      errors->axis2 += (m->axis_in_ruler - axis).squaredNorm();
      ++errors->frames;
      *worst = std::max(*worst, (m->axis_in_ruler - axis).norm());
    }
  }
  for (const auto& [name, e] : {std::make_pair("carried", out.carried), std::make_pair("fitted", out.fitted)}) {
    std::printf("line at %.1f / %.1f deg, %s plane: RMS along %.3f um, edge %.3f um, rotation %.2e rad, axis %.2e rad\n",
                tilt_x_rad / kDegree, tilt_y_rad / kDegree, name, 1e6 * e.along(), 1e6 * e.edge(), e.rotation(),
                e.axis());
  }
  return out;
}

// Issue 4's targets on a tilted line with the plane carried, and no worse than fitting every frame's plane: the
// carried plane is one frame's side-fitted plane, whose error is that of any one fitted frame.
TEST(TiltedRulerMeasurement, CarriesThePlaneAlongALineOfSteps) {
  for (const auto& [tilt_x, tilt_y, seed] :
       {std::make_tuple(10.0 * kDegree, 0.0, 700), std::make_tuple(4.0 * kDegree, -10.0 * kDegree, 720)}) {
    const LineErrors e = MeasureLineBothWays(tilt_x, tilt_y, 10, seed);
    ASSERT_EQ(e.carried.frames, 10);
    EXPECT_LE(e.carried.along(), kTargetM);
    EXPECT_LE(e.carried.edge(), kTargetM);
    EXPECT_LE(e.carried.rotation(), 1e-4);
    EXPECT_LE(e.worst_axis_carried, e.worst_axis_fitted) << "the carried plane is one of the fitted planes";
    // Noise of 10 frames' RMS: the carried plane's may differ from the fitted ones' by chance, not by much.
    EXPECT_LE(e.carried.edge(), 1.5 * e.fitted.edge() + 0.01e-6);
    EXPECT_LE(e.carried.along(), 1.5 * e.fitted.along() + 0.01e-6);
  }
}

// A promise broken: a turn the prior does not announce (same_orientation set wrongly) is caught by the pair, and
// the frame gets its own plane with the side graduations, measured to the targets; never the stale plane.
TEST(TiltedRulerMeasurement, RefitsThePlaneWhenTheOrientationChangedUnannounced) {
  const Rig& rig = SharedRig();
  struct Turn {
    double tilt_x_deg, tilt_y_deg, yaw_deg;
  };
  // From 10 degrees about the ruler's x: 5 and 1 degrees more or less about x, 8, 2 and -2 about y (the pair alone
  // sees the first two; the side edges that check the carried plane see 0.15 degrees).
  for (const Turn& turn : {Turn{15.0, 0.0, 0.4}, Turn{5.0, 0.0, 0.4}, Turn{11.0, 0.0, 0.4}, Turn{10.0, 8.0, 0.4},
                           Turn{10.0, 2.0, 0.4}, Turn{10.0, -2.0, 0.4}}) {
    RulerMeasurer measurer(rig.ruler, rig.camera);
    for (int i = 0; i < 4; ++i) {
      const double x = 0.2502 + i * rig.ruler.pitch_m;
      const bool turned = i == 3;
      const Eigen::Isometry3d pose =
          turned ? TiltedPose(x, 2.3e-3, turn.yaw_deg * kDegree, turn.tilt_x_deg * kDegree, turn.tilt_y_deg * kDegree)
                 : TiltedPose(x, 2.3e-3, 0.4 * kDegree, 10.0 * kDegree, 0.0);
      const RenderedFrame frame = rig.synthetic.Render(pose, Realistic(), 800 + i);
      const MeasurementTruth& truth = frame.truth.measurement;
      MeasurementPrior prior;
      prior.distance_m = truth.distance_m;
      prior.axis_x_m = x;
      prior.same_orientation = i > 0;
      const RulerMeasurement m = measurer.Measure(frame.image, prior);
      ASSERT_TRUE(m.ok()) << "frame " << i << ": " << m.reason;
      EXPECT_EQ(m.plane_carried_frames, turned ? 0 : i) << "frame " << i;
      if (!turned) continue;
      std::printf("unannounced turn to %.1f / %.1f deg, yaw %.1f deg: %d lines, along %+.3f um, edge %+.3f um, axis "
                  "%.2e rad\n",
                  turn.tilt_x_deg, turn.tilt_y_deg, turn.yaw_deg, m.tilt_lines, 1e6 * (m.along_m - truth.offset_m.x()),
                  1e6 * (m.edge_m - truth.offset_m.y()), (m.axis_in_ruler - pose.linear().col(2)).norm());
      EXPECT_EQ(m.tilt_lines, 8);
      EXPECT_NEAR(m.along_m, truth.offset_m.x(), 2.0 * kTargetM);
      EXPECT_NEAR(m.edge_m, truth.offset_m.y(), 2.0 * kTargetM);
      EXPECT_LE((m.axis_in_ruler - pose.linear().col(2)).norm(), 1e-3);
    }
  }
}

// A turn about the optical axis leaves the axis in ruler coordinates, which is what is carried, as it was: the plane
// is still carried, and the image's rotation, each frame's own from its straight edge, follows the turn.
TEST(TiltedRulerMeasurement, CarriesThePlaneThroughATurnAboutTheOpticalAxis) {
  const Rig& rig = SharedRig();
  RulerMeasurer measurer(rig.ruler, rig.camera);
  for (int i = 0; i < 3; ++i) {
    const double x = 0.3502 + i * rig.ruler.pitch_m;
    const Eigen::Isometry3d pose = TiltedPose(x, 2.3e-3, (i < 2 ? 0.4 : 6.0) * kDegree, 10.0 * kDegree, 0.0);
    const RenderedFrame frame = rig.synthetic.Render(pose, Realistic(), 850 + i);
    const MeasurementTruth& truth = frame.truth.measurement;
    MeasurementPrior prior = TruthPrior(truth);
    prior.same_orientation = i > 0;
    const RulerMeasurement m = measurer.Measure(frame.image, prior);
    ASSERT_TRUE(m.ok()) << "frame " << i << ": " << m.reason;
    EXPECT_EQ(m.plane_carried_frames, i) << "frame " << i;
    EXPECT_NEAR(m.along_m, truth.offset_m.x(), kTargetM);
    EXPECT_NEAR(m.edge_m, truth.offset_m.y(), kTargetM);
    EXPECT_NEAR(m.rotation_rad, truth.rotation_rad, 1e-4);
  }
}

// Without a plane to carry (the first frame, after Reset) the flag changes nothing: the frame's own plane.
TEST(TiltedRulerMeasurement, HasNothingToCarryAfterAReset) {
  const Rig& rig = SharedRig();
  RulerMeasurer measurer(rig.ruler, rig.camera);
  const Eigen::Isometry3d pose = TiltedPose(0.3002, 1.8e-3, 0.2 * kDegree, 8.0 * kDegree, 0.0);
  const RenderedFrame frame = rig.synthetic.Render(pose, Realistic(), 900);
  MeasurementPrior prior = TruthPrior(frame.truth.measurement);
  prior.same_orientation = true;
  for (int pass = 0; pass < 2; ++pass) {
    const RulerMeasurement m = measurer.Measure(frame.image, prior);
    ASSERT_TRUE(m.ok()) << m.reason;
    EXPECT_EQ(m.plane_carried_frames, pass) << "pass " << pass;  // the second pass tracks and carries the first's
    EXPECT_EQ(m.tilt_lines, pass == 0 ? 8 : 6);
  }
  measurer.Reset();
  const RulerMeasurement fresh = measurer.Measure(frame.image, prior);
  ASSERT_TRUE(fresh.ok()) << fresh.reason;
  EXPECT_EQ(fresh.plane_carried_frames, 0);
  EXPECT_EQ(fresh.tilt_lines, 8);
}

// Side graduations the image does not show cleanly (here: the image's outer 150 px covered, as a lens's depth of
// field blurs them at large tilts) are refused, the next best inward is tried, and the frame is still measured.
TEST(TiltedRulerMeasurement, DoesWithoutSideGraduationsItCannotFit) {
  const Rig& rig = SharedRig();
  RenderOptions covered = Realistic();
  for (double u : {75.0, rig.camera.width_px - 76.0}) {
    Occluder band;
    band.shape = Occluder::Shape::kRectangle;
    band.centre_px = Eigen::Vector2d(u, 0.5 * rig.camera.height_px);
    band.half_size_px = Eigen::Vector2d(75.0, 0.5 * rig.camera.height_px + 1.0);
    band.grey = 40.0;
    covered.occluders.push_back(band);
  }
  const Eigen::Isometry3d pose = TestPose(rig.ruler, 0, 0, 5.0);
  const RenderedFrame frame = rig.synthetic.Render(pose, covered, 601);
  const MeasurementTruth& truth = frame.truth.measurement;
  // Tracked from a clear frame of the same pose (the covered sides concern the plane, not the detection).
  RulerMeasurer measurer(rig.ruler, rig.camera);
  ASSERT_TRUE(measurer.Measure(rig.synthetic.Render(pose, Realistic(), 600).image, TruthPrior(truth)).ok());
  const RulerMeasurement m = measurer.Track(frame.image, TruthPrior(truth));
  ASSERT_TRUE(m.ok()) << m.reason;
  std::printf("covered sides: %d lines, along %+.3f um, edge %+.3f um, axis %.2e rad\n", m.tilt_lines,
              1e6 * (m.along_m - truth.offset_m.x()), 1e6 * (m.edge_m - truth.offset_m.y()),
              (m.axis_in_ruler - pose.linear().col(2)).norm());
  EXPECT_GE(m.tilt_lines, 4);
  // A partly covered graduation fitted anyway tilted the plane by 5.5 mrad here, before side fits were refused for
  // dropping more than 5 % of their scanlines.
  EXPECT_LE((m.axis_in_ruler - pose.linear().col(2)).norm(), 1e-3);
  EXPECT_NEAR(m.along_m, truth.offset_m.x(), kTargetM);
  EXPECT_NEAR(m.edge_m, truth.offset_m.y(), 2.0 * kTargetM);
  EXPECT_NEAR(m.tilt_rad, 5.0 * kDegree, 3e-3);
}

// At the ruler's first graduation (the taught pose of every placement) there are side graduations on one side only:
// the plane must not come from those alone. The frame of rmc-labsim's test read a 42 deg tilt from the pair and
// graduation 2, and refused itself for a scale mismatch; with side graduations on both sides or none it is the pair's
// plane, and the frame measures within the targets.
TEST(TiltedRulerMeasurement, AtTheRulersEndTheSideGraduationsOfOneSideAreNotUsedAlone) {
  const Rig& rig = SharedRig();
  for (double x : {0.15e-3, -0.2e-3}) {
    const RenderedFrame frame = rig.synthetic.Render(TiltedPose(x, 1.7e-3, 0.0, 0.0, 0.0), Realistic(), 611);
    const MeasurementTruth& truth = frame.truth.measurement;
    RulerMeasurer measurer(rig.ruler, rig.camera);
    const RulerMeasurement m = measurer.Measure(frame.image, TruthPrior(truth));
    ASSERT_TRUE(m.ok()) << StatusName(m.status) << ": " << m.reason;
    EXPECT_EQ(m.graduation, 0);
    // The pair's own plane: its tilt about the ruler's x is good to a few mrad (ruler_side_graduations.h).
    EXPECT_LT(m.tilt_rad, 5e-3);
    EXPECT_EQ(m.tilt_lines, 4) << "the pair's four edges only";
    EXPECT_NEAR(m.along_m, truth.offset_m.x(), kTargetM);
    EXPECT_NEAR(m.edge_m, truth.offset_m.y(), kTargetM);
  }
}

// A pivot turn of the lab's plan at the ruler's last graduation (config/campaigns/a465_lab_16.yaml, placement 1):
// tilted 25 deg, so that in the image the straight edge leans against the graduations' normal by several degrees.
// The first-frame detection took one direction for both, smeared the edge over its projection and refused the frame
// ("no straight edge in view: the largest step ... 80 grey levels") in the lab simulator; with each family's own
// direction the frame is measured.
TEST(TiltedRulerMeasurement, DetectsTheEdgeWhereThePerspectiveLeansItAgainstTheGraduations) {
  const Rig& rig = SharedRig();
  for (const auto& [tilt_x_deg, tilt_y_deg, yaw_rad] : {std::tuple{25.0, 0.0, -0.21}, std::tuple{-25.0, 0.0, 0.6},
                                                         std::tuple{18.0, 18.0, 1.2}}) {
    const Eigen::Isometry3d pose = TiltedPose(0.5996, 0.4e-3, yaw_rad, tilt_x_deg * kDegree, tilt_y_deg * kDegree);
    const RenderedFrame frame = rig.synthetic.Render(pose, Realistic(), 621);
    const MeasurementTruth& truth = frame.truth.measurement;
    RulerMeasurer measurer(rig.ruler, rig.camera);
    const RulerMeasurement m = measurer.Measure(frame.image, TruthPrior(truth));
    ASSERT_TRUE(m.ok()) << tilt_x_deg << " " << tilt_y_deg << ": " << StatusName(m.status) << ": " << m.reason;
    EXPECT_EQ(m.graduation, truth.nearest_graduation);
    EXPECT_NEAR(m.along_m, truth.offset_m.x(), 5 * kTargetM) << tilt_x_deg << " " << tilt_y_deg;
    EXPECT_NEAR(m.edge_m, truth.offset_m.y(), 5 * kTargetM) << tilt_x_deg << " " << tilt_y_deg;
  }
}

}  // namespace
}  // namespace rmc::vision

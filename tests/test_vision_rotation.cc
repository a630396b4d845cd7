// Ruler measurement (vision/include/rmc/vision/ruler_measurement.h) at any in-plane rotation of the camera: the
// campaigns turn the camera about its optical axis by up to 175 degrees between placements and in pivot turns
// (config/campaigns/a465_planned.yaml), so the first-frame detection and the tracking must work over the full
// circle. Against the exact truth of the synthetic ruler camera: status OK at every rotation, the right graduation,
// along and edge offsets <= 0.02 px RMS, rotation <= 0.1 mrad RMS (issue 4's targets), the edge anywhere from 0.3 to
// 2.6 mm from the image centre; and frames that cannot be measured still fail with a reason.
#include "rmc/vision/ruler_measurement.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rmc/vision/camera_file.h"
#include "rmc/vision/ruler_camera.h"
#include "rmc/vision/vision_files.h"
#include "vision_fixtures.h"
// The detection's projection and period (private to the vision library) are tested on their own below.
#include "../vision/src/ruler_projection.h"

namespace rmc::vision {
namespace {

using testing::kLabCamera;
using testing::kLabRuler;
using testing::Realistic;

const std::string kSourceDir = RMC_SOURCE_DIR;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;
constexpr double kStandoffM = 0.05;  // 10 um of ruler per pixel at fx = 5000 px

// Issue 4's targets and realistic conditions (noise sigma 2 grey levels, contrast 150, blur sigma 1 px).
constexpr double kOffsetTargetPx = 0.02;
constexpr double kRotationTargetRad = 1e-4;
// The wrapped difference of two angles, in (-pi, pi].
double AngleError(double a, double b) { return std::remainder(a - b, 2.0 * kPi); }

// A camera and ruler, rendered and measured. The crop is square (360 x 360 of the lab camera's 10 um pixels) so that
// at any rotation at least three graduations are in view along the ruler; 320 x 256 would hold only two at 90 deg.
struct Rig {
  RulerSpec ruler;
  CameraModel camera;
  RulerCamera synthetic;
  Rig(RulerSpec ruler_in, CameraModel camera_in)
      : ruler(std::move(ruler_in)), camera(std::move(camera_in)), synthetic(ruler, camera) {}
};

// The crop sees too little of the ruler for its mid and major marks (3 and 4 mm long) to tell the graduations
// apart. The crop's ruler has graduations all alike, so that the prior position alone decides, as it must within
// 0.4 pitch (test_vision_index.cc checks the same with the lab ruler's marks); the full frame below has the marks.
RulerSpec UniformLabRuler() {
  RulerSpec ruler = LoadRulerFile(kLabRuler);
  ruler.mid_every = 0;
  ruler.major_every = 0;
  return ruler;
}
const Rig& CropRig() {
  static const Rig rig(UniformLabRuler(), testing::LabLikeCamera(360, 360));
  return rig;
}
const Rig& LabRig() {
  static const Rig rig(LoadRulerFile(kLabRuler), LoadCameraFile(kLabCamera));
  return rig;
}

// Squared errors of the measured frames against their truth, and the failures.
struct Errors {
  double along2 = 0.0, edge2 = 0.0, rotation2 = 0.0;
  int frames = 0;
  int wrong_index = 0;
  std::vector<std::string> failures;

  // False (and the failure noted) when the frame was not measured.
  int redetected = 0;  // frames after the first that tracking gave up on and detection measured

  bool Add(const RulerMeasurement& m, const RenderedFrame& frame, const CameraModel& camera, double pitch_m,
           const std::string& what) {
    const MeasurementTruth& truth = frame.truth.measurement;
    if (!m.ok()) {
      failures.push_back(what + ": " + StatusName(m.status) + ": " + m.reason);
      return false;
    }
    const double px_per_m = camera.fx_px / truth.distance_m;
    const double pitch_px = pitch_m * px_per_m;
    // The measurement keeps the graduation it tracks while c is within 0.55 pitch of it (no flipping between two
    // graduations at the half-way point): next to half a pitch, the neighbour of the truth's nearest one is right
    // too, and the offset is then from it. What must hold is c_x = k pitch + along.
    const int k = truth.nearest_graduation;
    const double truth_along_px = truth.offset_m.x() * px_per_m + (k - m.graduation) * pitch_px;
    const bool neighbour_allowed = std::abs(truth_along_px) <= 0.55 * pitch_px;
    const double along = m.along_px - truth_along_px;
    const double edge = m.edge_px - truth.offset_m.y() * px_per_m;
    const double rotation = AngleError(m.rotation_rad, truth.rotation_rad);
    if (m.graduation != k && !(std::abs(m.graduation - k) == 1 && neighbour_allowed)) {
      ++wrong_index;
      failures.push_back(what + ": graduation " + std::to_string(m.graduation) + " instead of " + std::to_string(k));
    }
    // A single gross error is a failure of its own, not something for the RMS to hide.
    if (std::abs(along) > 0.1 || std::abs(edge) > 0.1 || std::abs(rotation) > 1e-3) {
      failures.push_back(what + ": errors along " + std::to_string(along) + " px, edge " + std::to_string(edge) +
                         " px, rotation " + std::to_string(rotation) + " rad");
    }
    along2 += along * along;
    edge2 += edge * edge;
    rotation2 += rotation * rotation;
    ++frames;
    return true;
  }
  double AlongRms() const { return std::sqrt(along2 / frames); }
  double EdgeRms() const { return std::sqrt(edge2 / frames); }
  double RotationRms() const { return std::sqrt(rotation2 / frames); }

  void Expect(const char* what) const {
    for (const std::string& f : failures) ADD_FAILURE() << f;
    ASSERT_GT(frames, 0);
    std::printf("%s: %d frames measured (%d detected afresh after a step), %zu failures; RMS along %.4f px, edge "
                "%.4f px, rotation %.2e rad\n",
                what, frames, redetected, failures.size(), AlongRms(), EdgeRms(), RotationRms());
    EXPECT_EQ(wrong_index, 0);
    EXPECT_LE(AlongRms(), kOffsetTargetPx);
    EXPECT_LE(EdgeRms(), kOffsetTargetPx);
    EXPECT_LE(RotationRms(), kRotationTargetRad);
  }
};

// One placement: the first frame detected afresh at (x, y, yaw), then `steps` steps of `step_m` along the rotated
// ruler, each tracked from the one before with the commanded step as the prior.
void MeasurePlacement(const Rig& rig, double x_m, double y_m, double yaw_rad, double step_m, int steps, uint64_t seed,
                      Errors* errors) {
  RulerMeasurer measurer(rig.ruler, rig.camera);
  measurer.Reset();
  char what[96];
  for (int i = 0; i <= steps; ++i) {
    const double x = x_m + i * step_m;
    const RenderedFrame frame = rig.synthetic.Render(PerpendicularPose(x, y_m, kStandoffM, yaw_rad), Realistic(),
                                                     seed + static_cast<uint64_t>(i));
    MeasurementPrior prior;
    prior.distance_m = frame.truth.measurement.distance_m;
    if (i == 0) {
      prior.axis_x_m = x + 0.3e-3;  // the commanded position, off by a fraction of a pitch
    } else {
      prior.step_x_m = step_m;
    }
    const RulerMeasurement m = i == 0 ? measurer.Detect(frame.image, prior) : measurer.Measure(frame.image, prior);
    std::snprintf(what, sizeof what, "yaw %.1f deg, x %.4f mm, y %.3f mm, frame %d", yaw_rad / kDegree, 1e3 * x,
                  1e3 * y_m, i);
    if (!errors->Add(m, frame, rig.camera, rig.ruler.pitch_m, what)) return;
    if (i > 0 && !m.tracked) ++errors->redetected;
  }
}

// ---- the projection and its period ------------------------------------------------------------------------------

// Bars of width 7.5 px every `period_px` along the direction at `angle_rad`, blurred by 0.5 px, grey 200 on 50: the
// intensity at pixel (u, v), in closed form (the bar's profile is the difference of two error functions).
double StripeGrey(double u, double v, double angle_rad, double period_px) {
  const double a = std::cos(angle_rad) * u + std::sin(angle_rad) * v;
  const double phase = a - period_px * std::floor(a / period_px + 0.5);  // -period/2 .. period/2
  const double half_width = 3.75, blur = 0.5 * std::sqrt(2.0);
  const double bar = 0.5 * (std::erf((phase + half_width) / blur) - std::erf((phase - half_width) / blur));
  return 200.0 - 150.0 * bar;
}

// The period of an oblique projection comes out right to 0.1 % at any angle, with or without the prediction, and a
// wrong prediction finds nothing rather than a wrong period.
TEST(RulerProjection, FindsThePeriodOfAnObliqueProjection) {
  const double period_px = 50.0;  // the halved image of the lab camera's 100 px pitch
  for (double angle_deg : {0.0, 11.0, 22.5, 33.7, 45.0, 61.0}) {
    const double angle = angle_deg * kDegree;
    const Eigen::Vector2d along(std::cos(angle), std::sin(angle));
    detail::Projection projection(-400.0, 800.0);
    for (int v = 0; v < 256; ++v) {
      for (int u = 0; u < 320; ++u) projection.Add(along.x() * u + along.y() * v, StripeGrey(u, v, angle, period_px));
    }
    const std::vector<double> means = projection.Means(4.0);
    const std::optional<double> period = detail::ProfilePeriod(means, 0.2, std::nullopt);
    ASSERT_TRUE(period.has_value()) << angle_deg;
    EXPECT_NEAR(*period, period_px, 0.05) << angle_deg;
    const std::optional<double> predicted = detail::ProfilePeriod(means, 0.2, 1.1 * period_px);
    ASSERT_TRUE(predicted.has_value()) << angle_deg;
    EXPECT_NEAR(*predicted, period_px, 0.05) << angle_deg;
    EXPECT_FALSE(detail::ProfilePeriod(means, 0.2, 1.5 * period_px).has_value()) << angle_deg;
    // The tent accumulation leaves no moire: between bars the profile is flat to a tenth of a grey level.
    double lowest = 1e9, highest = -1e9;
    for (std::size_t i = 0; i < means.size(); ++i) {
      if (!std::isfinite(means[i])) continue;
      const double a = projection.Coordinate(static_cast<double>(i));
      const double phase = a - period_px * std::floor(a / period_px + 0.5);
      if (std::abs(phase) < 15.0) continue;  // on or next to a bar
      lowest = std::min(lowest, means[i]);
      highest = std::max(highest, means[i]);
    }
    EXPECT_LT(highest - lowest, 0.1) << angle_deg;
  }
}

// A broad dark hump over the middle (a finger over the image) does not hide the period, nor turn it into twice the
// period (which the autocorrelation of the profile itself gave); its two steps cost a little precision (0.15 %
// here), which the fit of the graduations' positions afterwards does not depend on.
TEST(RulerProjection, FindsThePeriodUnderABroadOcclusion) {
  std::vector<double> profile(600);
  for (std::size_t i = 0; i < profile.size(); ++i) {
    const double x = static_cast<double>(i);
    const double finger = std::abs(x - 300.0) < 55.0 ? -150.0 : 0.0;
    profile[i] = std::max(20.0, StripeGrey(x, 0.0, 0.0, 50.0) + finger);
  }
  const std::optional<double> period = detail::ProfilePeriod(profile, 0.2, std::nullopt);
  ASSERT_TRUE(period.has_value());
  EXPECT_NEAR(*period, 50.0, 0.25);
}

// ---- every rotation ---------------------------------------------------------------------------------------------

// Every 5 degrees of the full circle, the sub-pixel phase and the edge's distance from the centre varying from one
// rotation to the next, detected and then tracked over three steps along the ruler (0.013 mm: within ViSP's reach;
// 0.37 mm: the lines start afresh where the step says).
TEST(RulerRotation, DetectsAndTracksAtEveryRotationOfTheCircle) {
  const Rig& rig = CropRig();
  Errors errors;
  for (int r = 0; r < 72; ++r) {
    const double yaw = (-180.0 + 5.0 * r) * kDegree;
    const double fraction = -0.5 + std::fmod(0.5 + 0.618034 * r, 1.0);  // phase within a pitch
    const double x = (40 + r) * rig.ruler.pitch_m + fraction * rig.ruler.pitch_m;
    const double y = 0.3e-3 + 1.3e-3 * std::fmod(0.25 + 0.414214 * r, 1.0);  // 0.3 to 1.6 mm
    const double step = r % 2 == 0 ? 0.013e-3 : 0.37e-3;
    MeasurePlacement(rig, x, y, yaw, step, 3, 1000 + 10 * static_cast<uint64_t>(r), &errors);
  }
  errors.Expect("crop, every 5 deg");
}

// The lab camera's full frame (1280 x 1024, its slight distortion) at the campaigns' camera rolls and the failing
// frame's 34 degrees, with the edge near the centre as the taught pose puts it and far from it (2.6 mm).
TEST(RulerRotation, MeasuresTheLabFrameAtTheCampaignsCameraRolls) {
  const Rig& rig = LabRig();
  Errors errors;
  const std::vector<double> rolls_deg = {0.0, 34.4, -35.0, 70.0, -105.0, 140.0, 175.0};
  for (std::size_t r = 0; r < rolls_deg.size(); ++r) {
    const double y = r % 2 == 0 ? 0.35e-3 : 2.6e-3;
    const double x = 0.1 + 0.2371e-3 * static_cast<double>(r);
    MeasurePlacement(rig, x, y, rolls_deg[r] * kDegree, 0.41e-3, 1, 2000 + 10 * r, &errors);
  }
  errors.Expect("lab frame, campaign rolls");
}

// First-frame detection of the full lab frame at oblique angles (20 to 70 degrees off the pixel grid, in all four
// quadrants), the edge from 0.05 mm (through the centre, as in the lab simulator's frame that failed) to 2.6 mm
// from it. Before the projections were anti-aliased, about one such frame in eight came out with a pitch of 5 to 7
// px instead of 100 (a dip split in two by the lattice's moire set the pitch) and was refused as blurred.
TEST(RulerRotation, DetectsTheLabFrameAtObliqueAnglesWithTheRightPitch) {
  const Rig& rig = LabRig();
  Errors errors;
  constexpr int kFrames = 16;
  for (int i = 0; i < kFrames; ++i) {
    const double yaw_deg = 90.0 * (i % 4) - 135.0 + 50.0 * std::fmod(0.1 + 0.618034 * i, 1.0) - 25.0;  // 20..70 off
    const double y = 0.05e-3 + 2.55e-3 * std::fmod(0.3 + 0.414214 * i, 1.0);
    const double x = 0.2 + 0.4371e-3 * i;
    const RenderedFrame frame = rig.synthetic.Render(PerpendicularPose(x, y, kStandoffM, yaw_deg * kDegree),
                                                     Realistic(), 3000 + static_cast<uint64_t>(i));
    MeasurementPrior prior;
    prior.axis_x_m = x - 0.2e-3;
    prior.distance_m = frame.truth.measurement.distance_m;
    RulerMeasurer measurer(rig.ruler, rig.camera);
    const RulerMeasurement m = measurer.Detect(frame.image, prior);
    char what[80];
    std::snprintf(what, sizeof what, "yaw %.1f deg, y %.3f mm", yaw_deg, 1e3 * y);
    if (!errors.Add(m, frame, rig.camera, rig.ruler.pitch_m, what)) continue;
    const double truth_pitch_px = rig.camera.fx_px * rig.ruler.pitch_m / frame.truth.measurement.distance_m;
    EXPECT_NEAR(m.pitch_px, truth_pitch_px, 0.05) << what;
  }
  errors.Expect("lab frame, oblique angles");
}

// ---- frames that cannot be measured ------------------------------------------------------------------------------

// Turned frames that cannot be measured still fail, each with its reason and no numbers: out of focus, a finger over
// the centre, the edge out of view.
TEST(RulerRotation, StillRefusesFramesThatCannotBeMeasured) {
  const Rig& rig = CropRig();
  for (double yaw_deg : {34.0, -112.0, 157.0}) {
    const double yaw = yaw_deg * kDegree;
    RulerMeasurer measurer(rig.ruler, rig.camera);
    MeasurementPrior prior;
    prior.axis_x_m = 0.05;
    prior.distance_m = kStandoffM;
    auto expect_failure = [&](const RenderedFrame& frame, MeasurementStatus status, const char* what) {
      const RulerMeasurement m = measurer.Detect(frame.image, prior);
      EXPECT_EQ(m.status, status) << what << " at " << yaw_deg << " deg: " << StatusName(m.status) << ": " << m.reason;
      EXPECT_FALSE(m.reason.empty());
      EXPECT_TRUE(std::isnan(m.along_px) && std::isnan(m.edge_px) && std::isnan(m.rotation_rad)) << what;
    };
    RenderOptions soft = Realistic();
    soft.blur_sigma_px = 5.0;
    expect_failure(rig.synthetic.Render(PerpendicularPose(0.05, 1.0e-3, kStandoffM, yaw), soft, 41),
                   MeasurementStatus::kBlurred, "blur 5 px");
    RenderOptions finger = Realistic();
    Occluder disc;
    disc.shape = Occluder::Shape::kDisc;
    disc.centre_px = Eigen::Vector2d(rig.camera.cx_px, rig.camera.cy_px);
    disc.radius_px = 70.0;
    disc.grey = 30.0;
    finger.occluders.push_back(disc);
    expect_failure(rig.synthetic.Render(PerpendicularPose(0.05, 1.0e-3, kStandoffM, yaw), finger, 42),
                   MeasurementStatus::kOccluded, "finger over the centre");
    expect_failure(rig.synthetic.Render(PerpendicularPose(0.05, 4.0e-3, kStandoffM, yaw), Realistic(), 43),
                   MeasurementStatus::kEdgeNotFound, "edge out of view");
  }
}

}  // namespace
}  // namespace rmc::vision

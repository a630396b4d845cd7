// The graduation index of the ruler measurement (vision/include/rmc/vision/ruler_measurement.h) is right or refused,
// never confidently wrong, against the synthetic camera's truth (issue 12, part 8), on the lab's camera and ruler
// files (a minor mark every graduation, 2 mm; a mid every 5, 3 mm; a major every 10, 4 mm):
// - with the axis 1.3-2.3 mm beyond the straight edge the image shows where the minor marks end but not where the
//   mid and major ones do, so the marks that can be read repeat every 5 graduations: a prior more than half a pitch
//   off cannot be decided there (one 3 pitches off looks like one 2 pitches off the other way) and must be refused;
// - an exact prior decides whatever the marks show (it used to be refused on a float tie at one pitch).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "rmc/vision/camera_file.h"
#include "rmc/vision/ruler_camera.h"
#include "rmc/vision/ruler_measurement.h"
#include "rmc/vision/vision_files.h"
#include "vision_fixtures.h"

namespace rmc::vision {
namespace {

constexpr double kStandoffM = 0.05;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;

struct LabRig {
  RulerSpec ruler = LoadRulerFile(testing::kLabRuler);
  CameraModel camera = LoadCameraFile(testing::kLabCamera);
  RulerCamera synthetic{ruler, camera};

  RenderedFrame Render(double x_m, double y_m, double yaw_rad, uint64_t seed) const {
    return synthetic.Render(PerpendicularPose(x_m, y_m, kStandoffM, yaw_rad), testing::Realistic(), seed);
  }
};

const LabRig& Lab() {
  static const LabRig rig;
  return rig;
}

// The frame measured afresh with the prior position `prior_x_m` and the true distance.
RulerMeasurement MeasureAfresh(const RenderedFrame& frame, double prior_x_m) {
  RulerMeasurer measurer(Lab().ruler, Lab().camera);
  MeasurementPrior prior;
  prior.axis_x_m = prior_x_m;
  prior.distance_m = frame.truth.measurement.distance_m;
  return measurer.Measure(frame.image, prior);
}

// Beyond the edge (c_y < 0) by 1.4-2.2 mm, where the probe between the minor and the mid length is in the image and
// the one between the mid and the major length is not (the image reaches 5.09 mm up from c, the probes sit at
// 2.8 and 3.8 mm from the edge): a prior within half a pitch decides, one from 0.55 to 4.4 pitches off is refused.
// The frame (118.2 mm, -2.0 mm, seed 7, prior 3 pitches off) read 113.
TEST(GraduationIndex, IsRefusedWhenTheReadableMarksRepeatWithinThePriorsReach) {
  const LabRig& rig = Lab();
  const double pitch = rig.ruler.pitch_m;
  const std::vector<double> offsets = {-4.4, -3.5, -3.0, -2.5, -2.0, -1.0, -0.55, -0.3, 0.0,
                                       0.3,  0.45, 0.55, 1.0,  2.0,  2.5,  3.0,  3.5,  4.4};
  int frames = 0, decided = 0, refused = 0;
  struct Pose {
    double x_mm, y_mm, yaw_deg;
    uint64_t seed;
  };
  const std::vector<Pose> poses = {{118.2, -2.0, 0.0, 7},  {118.2, -1.4, 0.0, 8},  {118.2, -2.2, 0.0, 9},
                                   {231.67, -1.7, 0.3, 10}, {74.41, -1.9, -0.3, 11}, {309.93, -1.5, 0.0, 12}};
  for (const Pose& pose : poses) {
    const RenderedFrame frame = rig.Render(pose.x_mm * 1e-3, pose.y_mm * 1e-3, pose.yaw_deg * kDegree, pose.seed);
    const MeasurementTruth& truth = frame.truth.measurement;
    for (double offset : offsets) {
      const RulerMeasurement m = MeasureAfresh(frame, truth.axis_point_ruler_m.x() + offset * pitch);
      const std::string where = "pose " + std::to_string(pose.x_mm) + " " + std::to_string(pose.y_mm) + " mm, prior " +
                                std::to_string(offset) + " pitches off: " + m.reason + m.index_note;
      ++frames;
      if (m.ok()) {
        ++decided;
        EXPECT_EQ(m.graduation, truth.nearest_graduation) << where;
        EXPECT_NEAR(m.along_m, truth.offset_m.x(), 0.5e-6) << where;
      } else {
        ++refused;
        EXPECT_EQ(m.status, MeasurementStatus::kIndexUncertain) << where;
      }
      if (std::abs(offset) <= 0.45) {
        EXPECT_TRUE(m.ok()) << where;
      } else {
        EXPECT_FALSE(m.ok()) << where << ": the marks that can be read repeat every 5 graduations";
      }
    }
  }
  std::printf("%d measurements beyond the edge: %d decided, all right; %d refused\n", frames, decided, refused);
}

// Over the ruler body every mark can be read: a prior up to 4.4 pitches off is decided by the marks (the control
// for the test above: the same priors, the same rule).
TEST(GraduationIndex, IsDecidedByTheMarksWithinHalfTheMarkPeriod) {
  const LabRig& rig = Lab();
  const double pitch = rig.ruler.pitch_m;
  const RenderedFrame frame = rig.Render(0.1182, 0.0016, 0.2 * kDegree, 13);
  const MeasurementTruth& truth = frame.truth.measurement;
  for (double offset : {-4.4, -3.0, -0.55, 0.0, 0.7, 2.5, 4.4}) {
    const RulerMeasurement m = MeasureAfresh(frame, truth.axis_point_ruler_m.x() + offset * pitch);
    ASSERT_TRUE(m.ok()) << offset << ": " << m.reason;
    EXPECT_EQ(m.graduation, truth.nearest_graduation) << offset;
  }
}

// An exact prior (and one 0.3 pitch off) decides, whatever the marks in view show: the pose
// (122.42 mm, -2.48 mm, 4 degrees of yaw), where few marks can be read, and poses around it.
TEST(GraduationIndex, IsDecidedByAnExactPrior) {
  const LabRig& rig = Lab();
  const double pitch = rig.ruler.pitch_m;
  struct Pose {
    double x_mm, y_mm, yaw_deg;
  };
  const std::vector<Pose> poses = {{122.42, -2.48, 4.0}, {122.42, -2.48, 0.0}, {122.13, -2.3, 4.0},
                                   {57.86, -2.6, -4.0},  {122.71, -1.9, 2.0},  {400.05, -2.48, 4.0}};
  uint64_t seed = 20;
  for (const Pose& pose : poses) {
    const RenderedFrame frame = rig.Render(pose.x_mm * 1e-3, pose.y_mm * 1e-3, pose.yaw_deg * kDegree, ++seed);
    const MeasurementTruth& truth = frame.truth.measurement;
    for (double offset : {0.0, -0.3, 0.3}) {
      const RulerMeasurement m = MeasureAfresh(frame, truth.axis_point_ruler_m.x() + offset * pitch);
      ASSERT_TRUE(m.ok()) << pose.x_mm << " " << pose.y_mm << " " << pose.yaw_deg << ", prior " << offset
                          << " pitches off: " << m.reason;
      EXPECT_EQ(m.graduation, truth.nearest_graduation) << pose.x_mm << ", prior " << offset;
      EXPECT_NEAR(m.along_m, truth.offset_m.x(), 0.5e-6) << pose.x_mm << ", prior " << offset;
    }
  }
}

}  // namespace
}  // namespace rmc::vision

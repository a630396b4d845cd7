// The graduation index of the ruler measurement (vision/include/rmc/vision/ruler_measurement.h) is right or refused,
// never confidently wrong, against the synthetic camera's truth (issue 12, part 8), on the lab's camera and ruler
// files (a minor mark every graduation, 2 mm; a mid every 5, 3 mm; a major every 10, 4 mm):
// - with the axis 1.3-2.3 mm beyond the straight edge the image shows where the minor marks end but not where the
//   mid and major ones do, so the marks that can be read repeat every 5 graduations: a prior more than half a pitch
//   off cannot be decided there (one 3 pitches off looks like one 2 pitches off the other way) and must be refused;
// - an exact prior decides whatever the marks show (it used to be refused on a float tie at one pitch);
// - a tracked line reports the graduation nearest c, also when c has moved just beyond the tracked pair.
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

// Lines of small steps, each told by the commanded step, that carry c past the tracked pair: frames where c is 0.5
// to 0.55 pitch beyond it (31.53 mm after a pair seeded at 30 and 31; 45.47 mm after 46 and 47) used to report the
// pair's graduation, not the nearest. Every frame: the nearest graduation, and the offset from it.
TEST(GraduationIndex, TracksTheNearestGraduation) {
  const LabRig& rig = Lab();
  struct Line {
    std::vector<double> x_mm;
    double y_mm, yaw_deg;
  };
  const std::vector<Line> lines = {
      {{30.02, 30.31, 30.58, 30.84, 31.12, 31.37, 31.53, 31.78, 32.04, 32.29, 32.54}, 1.5, 0.0},
      {{46.03, 45.81, 45.62, 45.47, 45.2, 44.96, 44.71, 44.48}, 2.1, 0.5},
      {{88.97, 89.2, 89.41, 89.53, 89.77, 90.0, 90.26, 90.51}, -1.0, -0.4},
      {{151.04, 150.76, 150.51, 150.27, 149.99, 149.74, 149.46}, 1.1, 1.5},
  };
  uint64_t seed = 40;
  for (const Line& line : lines) {
    RulerMeasurer measurer(rig.ruler, rig.camera);
    for (std::size_t i = 0; i < line.x_mm.size(); ++i) {
      const double x = line.x_mm[i] * 1e-3;
      const RenderedFrame frame = rig.Render(x, line.y_mm * 1e-3, line.yaw_deg * kDegree, ++seed);
      const MeasurementTruth& truth = frame.truth.measurement;
      MeasurementPrior prior;
      prior.distance_m = truth.distance_m;
      if (i == 0) {
        prior.axis_x_m = x;
      } else {
        prior.step_x_m = x - line.x_mm[i - 1] * 1e-3;
      }
      const RulerMeasurement m = measurer.Measure(frame.image, prior);
      const std::string where = "frame at " + std::to_string(line.x_mm[i]) + " mm";
      ASSERT_TRUE(m.ok()) << where << ": " << m.reason;
      EXPECT_EQ(m.tracked, i > 0) << where << ": " << m.reason;
      EXPECT_EQ(m.graduation, truth.nearest_graduation) << where;
      EXPECT_NEAR(m.along_m, truth.offset_m.x(), 0.5e-6) << where;
      EXPECT_LE(std::abs(m.along_m), 0.5 * rig.ruler.pitch_m) << where;
    }
  }
}

}  // namespace
}  // namespace rmc::vision

// Forward kinematics against independent truth: the Robotics Toolbox's Puma 560, closed-form poses of simple
// configurations, and the agreement of the DH, modified-DH and Hayati forms of one robot.
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "rmc/core/convention_conversion.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/rigid_transform.h"
#include "robot_fixtures.h"

namespace rmc {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Two forms of the same geometry differ only by rounding of the products of the chain.
constexpr double kSameGeometryTolerance = 1e-12;

double RotationDistance(const Mat3<double>& A, const Mat3<double>& B) { return (A - B).cwiseAbs().maxCoeff(); }

TEST(ForwardKinematics, Puma560MatchesRoboticsToolbox) {
  const Kinematics puma(testing::LoadConfigRobot("puma560"));
  const std::vector<testing::ReferencePose> poses = testing::ReadPumaReference();
  ASSERT_GE(poses.size(), 20u);
  for (const testing::ReferencePose& ref : poses) {
    const Frame<double> flange = puma.Flange(ref.q.data());
    // The reference is printed with 15 significant digits.
    EXPECT_LT((flange.p - ref.X.p).norm(), 1e-12) << "q1 = " << ref.q[0];
    EXPECT_LT(RotationDistance(flange.R, ref.X.R), 1e-12) << "q1 = " << ref.q[0];
  }
}

TEST(ForwardKinematics, A465PointsStraightUpAtZero) {
  const Kinematics a465(testing::LoadConfigRobot("crs_a465"));
  const double q[6] = {0, 0, 0, 0, 0, 0};
  const Frame<double> flange = a465.Flange(q);
  // 13 + 12 + 13 + 3 inches straight up, flange facing up.
  EXPECT_NEAR(flange.p.x(), 0.0, 1e-15);
  EXPECT_NEAR(flange.p.y(), 0.0, 1e-15);
  EXPECT_NEAR(flange.p.z(), 0.3302 + 0.3048 + 0.3302 + 0.0762, 1e-15);
  EXPECT_NEAR(flange.R.col(2).z(), 1.0, 1e-15);
}

TEST(ForwardKinematics, A465ShoulderAtNinetyDegreesLaysTheArmFlat) {
  const Kinematics a465(testing::LoadConfigRobot("crs_a465"));
  // Joint 2 at +90 deg about the shoulder axis (+y at q1 = 0): everything above the shoulder swings onto the
  // horizontal through the shoulder, pointing along -x or +x; its length is fixed by the link lengths alone.
  const double q[6] = {0, kPi / 2, 0, 0, 0, 0};
  const Frame<double> flange = a465.Flange(q);
  EXPECT_NEAR(flange.p.z(), 0.3302, 1e-15);
  EXPECT_NEAR(std::abs(flange.p.x()), 0.3048 + 0.3302 + 0.0762, 1e-15);
  EXPECT_NEAR(flange.p.y(), 0.0, 1e-15);
}

TEST(ForwardKinematics, KukaWristCentreAtHomePose) {
  const RobotModel kuka = testing::LoadConfigRobot("kuka_kr15_2");
  const Kinematics fk(kuka);
  // KUKA's home, A2 = -90 deg (upper arm vertical), A3 = +90 deg (forearm horizontal, forward), wrist straight:
  // flange centre at x = a1 + a3... the forearm and wrist reach forward from the elbow.
  const double q[6] = {0, -kPi / 2, kPi / 2, 0, 0, 0};
  const Frame<double> flange = fk.Flange(q);
  EXPECT_NEAR(flange.p.x(), 0.300 + 0.600 + 0.140, 1e-12);
  EXPECT_NEAR(flange.p.y(), 0.0, 1e-12);
  EXPECT_NEAR(flange.p.z(), 0.675 + 0.650 + 0.150, 1e-12);
  // The flange faces forward along the forearm.
  EXPECT_NEAR(flange.R.col(2).x(), 1.0, 1e-12);
}

TEST(ForwardKinematics, BaseAndToolTransformsCompose) {
  RobotModel puma = testing::LoadConfigRobot("puma560");
  const double q[6] = {0.3, -0.2, 0.5, 1.1, -0.7, 2.0};
  const Frame<double> bare = Kinematics(puma).Flange(q);
  puma.base = {0.1, -0.2, 0.3, 0.05, -0.4, 1.2};
  puma.tool = {0.01, 0.02, 0.15, -0.3, 0.2, 0.1};
  const Kinematics fk(puma);
  const Frame<double> expected = FrameOf(puma.base) * bare * FrameOf(puma.tool);
  const Frame<double> tool = fk.Tool(q);
  EXPECT_LT((tool.p - expected.p).norm(), 1e-15);
  EXPECT_LT(RotationDistance(tool.R, expected.R), 1e-15);
}

TEST(ForwardKinematics, AllFramesStartAtTheBaseAndEndAtTheTool) {
  const RobotModel a465 = testing::LoadConfigRobot("crs_a465");
  const Kinematics fk(a465);
  const double q[6] = {0, 0, 0, 0, 0, 0};
  const std::vector<Frame<double>> frames = fk.AllFrames(q);
  ASSERT_EQ(frames.size(), 8u);
  EXPECT_LT(frames[0].p.norm(), 1e-15);
  // Standard DH: frame i sits on axis i + 1; heights of the A465's joint origins when upright.
  const double heights[] = {0.3302, 0.6350, 0.6350, 0.9652, 0.9652, 1.0414};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(frames[i + 1].p.z(), heights[i], 1e-12) << "frame " << i + 1;
  EXPECT_LT((frames[7].p - fk.Tool(q).p).norm(), 1e-15);
}

class ConventionAgreement : public ::testing::TestWithParam<std::string> {};

// The modified-DH form of a robot gives the same flange and tool poses as its standard-DH form, for the nominal
// geometry and for a geometry with every value perturbed (including betas, base and tool).
TEST_P(ConventionAgreement, StandardAndModifiedDHGiveTheSamePoses) {
  std::mt19937 rng(20261212);
  const RobotModel nominal = testing::LoadConfigRobot(GetParam());
  for (const RobotModel& dh : {nominal, testing::PerturbedModel(nominal, 0.01, rng),
                               testing::PerturbedModel(ToHayati(nominal, 2), 0.01, rng)}) {
    const RobotModel mdh = ToModifiedDH(dh);
    const RobotModel back = ToStandardDH(mdh);
    EXPECT_EQ(ValidateRobotModel(mdh), "");
    const Kinematics fk_dh(dh), fk_mdh(mdh), fk_back(back);
    double worst = 0.0;
    for (int trial = 0; trial < 1000; ++trial) {
      const std::vector<double> q = testing::RandomConfiguration(dh, rng);
      const Frame<double> a = fk_dh.Flange(q.data());
      const Frame<double> b = fk_mdh.Flange(q.data());
      const Frame<double> c = fk_back.Flange(q.data());
      const Frame<double> ta = fk_dh.Tool(q.data());
      const Frame<double> tb = fk_mdh.Tool(q.data());
      worst = std::max({worst, (a.p - b.p).norm(), (a.p - c.p).norm(), (ta.p - tb.p).norm(),
                        RotationDistance(a.R, b.R), RotationDistance(a.R, c.R), RotationDistance(ta.R, tb.R)});
    }
    EXPECT_LT(worst, kSameGeometryTolerance) << GetParam();
  }
}

INSTANTIATE_TEST_SUITE_P(ConfigRobots, ConventionAgreement, ::testing::ValuesIn(testing::ConfigRobotNames()));

TEST(ConventionConversion, A465FileIsTheRoboDKModifiedTableConverted) {
  // RoboDK's modified-DH rows (alpha, a, d, theta0), with the inch values of the link lengths.
  const double rows[6][4] = {{0, 0, 0.3302, 0},  {-90, 0, 0, -90},     {0, 0.3048, 0, -90},
                             {-90, 0, 0.3302, 0}, {90, 0, 0, 0}, {-90, 0, 0.0762, 180}};
  RobotModel mdh = testing::LoadConfigRobot("crs_a465");
  mdh.convention = Convention::kModifiedDH;
  for (int i = 0; i < 6; ++i) {
    mdh.links[i].alpha = rows[i][0] * kPi / 180.0;
    mdh.links[i].a = rows[i][1];
    mdh.links[i].d = rows[i][2];
    mdh.links[i].theta_offset = rows[i][3] * kPi / 180.0;
  }
  const RobotModel dh = ToStandardDH(mdh);
  const RobotModel file = testing::LoadConfigRobot("crs_a465");
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(dh.links[i].alpha, file.links[i].alpha, 1e-15) << "alpha[" << i + 1 << "]";
    EXPECT_NEAR(dh.links[i].a, file.links[i].a, 1e-15) << "a[" << i + 1 << "]";
    EXPECT_NEAR(dh.links[i].d, file.links[i].d, 1e-15) << "d[" << i + 1 << "]";
    EXPECT_NEAR(dh.links[i].theta_offset, file.links[i].theta_offset, 1e-15) << "theta[" << i + 1 << "]";
  }
}

TEST(ConventionConversion, ModifiedDHFirstLinkGoesIntoTheBase) {
  RobotModel mdh = ToModifiedDH(testing::LoadConfigRobot("puma560"));
  mdh.links[0].alpha = 0.3;
  mdh.links[0].a = 0.05;
  mdh.links[0].beta = -0.02;
  const RobotModel dh = ToStandardDH(mdh);
  EXPECT_NE(dh.base.x, 0.0);
  const double q[6] = {0.1, 0.2, -0.3, 0.4, 0.5, -0.6};
  const Frame<double> a = Kinematics(mdh).Tool(q);
  const Frame<double> b = Kinematics(dh).Tool(q);
  EXPECT_LT((a.p - b.p).norm(), kSameGeometryTolerance);
  EXPECT_LT(RotationDistance(a.R, b.R), kSameGeometryTolerance);
}

TEST(ConventionConversion, HayatiFormOfParallelAxesGivesTheSamePoses) {
  RobotModel kuka = testing::LoadConfigRobot("kuka_kr15_2");
  kuka.links[1].d = 0.012;  // a non-zero offset on the parallel pair, which the Hayati form moves to joint 3
  const RobotModel hayati = ToHayati(kuka, 2);
  EXPECT_FALSE(hayati.links[1].d_is_parameter);
  EXPECT_TRUE(hayati.links[1].beta_is_parameter);
  EXPECT_EQ(hayati.links[1].d, 0.0);
  EXPECT_DOUBLE_EQ(hayati.links[2].d, 0.012);
  std::mt19937 rng(7);
  const Kinematics a(kuka), b(hayati);
  for (int trial = 0; trial < 200; ++trial) {
    const std::vector<double> q = testing::RandomConfiguration(kuka, rng);
    EXPECT_LT((a.Tool(q.data()).p - b.Tool(q.data()).p).norm(), kSameGeometryTolerance);
  }
  const RobotModel again = FromHayati(hayati, 2);
  EXPECT_TRUE(again.links[1].d_is_parameter);
  EXPECT_EQ(ValidateRobotModel(again), "");
}

TEST(ConventionConversion, RefusesWhatHasNoExactForm) {
  const RobotModel kuka = testing::LoadConfigRobot("kuka_kr15_2");
  EXPECT_THROW(ToHayati(kuka, 1), std::invalid_argument);  // axes 1 and 2 are perpendicular
  EXPECT_THROW(ToHayati(kuka, 6), std::invalid_argument);  // no joint 7 to take d
  EXPECT_THROW(ToStandardDH(kuka), std::invalid_argument);  // already standard DH
  RobotModel bent = ToHayati(kuka, 2);
  bent.links[1].beta = 1e-4;
  EXPECT_THROW(FromHayati(bent, 2), std::invalid_argument);
}

TEST(RigidTransform, ParametersRoundTrip) {
  const RigidTransformParameters t{0.1, -0.2, 0.3, 0.4, -1.2, 2.9};
  const RigidTransformParameters back = ParametersOf(FrameOf(t));
  EXPECT_NEAR(back.x, t.x, 1e-15);
  EXPECT_NEAR(back.roll, t.roll, 1e-14);
  EXPECT_NEAR(back.pitch, t.pitch, 1e-14);
  EXPECT_NEAR(back.yaw, t.yaw, 1e-14);
  // Gimbal lock: the frame is kept even though roll and yaw are not.
  const RigidTransformParameters locked{0, 0, 0, 0.3, kPi / 2, 0.5};
  const Frame<double> a = FrameOf(locked);
  const Frame<double> b = FrameOf(ParametersOf(a));
  EXPECT_LT(RotationDistance(a.R, b.R), 1e-12);
}

}  // namespace
}  // namespace rmc

// Jacobians against independent truth: automatic differentiation, central differences of the forward
// kinematics, the paper's own closed-form columns (equations 12-17) and its velocity check (section 4.3).
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "rmc/core/convention_conversion.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/jacobian.h"
#include "rmc/core/parameters.h"
#include "robot_fixtures.h"

namespace rmc {
namespace {

// Closed form and automatic differentiation compute the same products in a different order.
constexpr double kAnalyticTolerance = 1e-12;
// Central differences with step h have truncation error ~h^2 |f'''| and rounding ~eps / h: about 1e-9 here.
constexpr double kCentralDifferenceStep = 1e-6;
constexpr double kCentralDifferenceTolerance = 1e-8;

// Small rotation taking R0 to R1, in the world frame: R1 = (I + [w]x) R0 to first order.
Vec3<double> RotationDifference(const Mat3<double>& R1, const Mat3<double>& R0) {
  const Mat3<double> W = R1 * R0.transpose();
  return 0.5 * Vec3<double>(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1));
}

Eigen::MatrixXd IdentificationJacobianByDifferences(const RobotModel& model, const double* q,
                                                    const std::vector<int>& indices) {
  const std::vector<double> g0 = PackGeometry(model);
  Eigen::MatrixXd jacobian(6, indices.size());
  for (size_t c = 0; c < indices.size(); ++c) {
    Frame<double> poses[2];
    for (int side = 0; side < 2; ++side) {
      std::vector<double> g = g0;
      g[indices[c]] += side == 0 ? kCentralDifferenceStep : -kCentralDifferenceStep;
      const PreparedChain<double> chain = PrepareChain<double>(LayoutOf(model), g.data(), true);
      poses[side] = ToolPose(chain, q);
    }
    jacobian.block<3, 1>(0, c) = (poses[0].p - poses[1].p) / (2 * kCentralDifferenceStep);
    jacobian.block<3, 1>(3, c) = RotationDifference(poses[0].R, poses[1].R) / (2 * kCentralDifferenceStep);
  }
  return jacobian;
}

// Every geometry value, also those outside the parameterisation: a Jacobian must be right for all of them.
std::vector<int> AllIndices(const RobotModel& model) {
  std::vector<int> indices;
  for (const ParameterInfo& info : DescribeGeometry(model)) indices.push_back(info.index);
  return indices;
}

struct Case {
  std::string robot;
  bool modified;
};

class IdentificationJacobianTest : public ::testing::TestWithParam<Case> {
 protected:
  RobotModel Model(std::mt19937& rng) const {
    // All three robots have parallel axes 2 and 3: their Hayati form has a beta to differentiate.
    RobotModel model = testing::PerturbedModel(ToHayati(testing::LoadConfigRobot(GetParam().robot), 2), 0.01, rng);
    model.base_is_parameter = model.tool_is_parameter = true;
    return GetParam().modified ? ToModifiedDH(model) : model;
  }
};

TEST_P(IdentificationJacobianTest, ClosedFormAgreesWithAutoDiffAndCentralDifferences) {
  std::mt19937 rng(42);
  const RobotModel model = Model(rng);
  const std::vector<int> indices = AllIndices(model);
  const IdentificationJacobian closed_form(model, indices);
  for (int trial = 0; trial < 50; ++trial) {
    const std::vector<double> q = testing::RandomConfiguration(model, rng);
    Eigen::MatrixXd closed;
    closed_form.Compute(q.data(), MeasuredQuantity::kPose, &closed);
    const Eigen::MatrixXd autodiff = IdentificationJacobianAutoDiff(model, q.data(), indices, MeasuredQuantity::kPose);
    const Eigen::MatrixXd differences = IdentificationJacobianByDifferences(model, q.data(), indices);
    ASSERT_EQ(closed.rows(), 6);
    ASSERT_EQ(closed.cols(), static_cast<int>(indices.size()));
    EXPECT_LT((closed - autodiff).cwiseAbs().maxCoeff(), kAnalyticTolerance) << "trial " << trial;
    EXPECT_LT((closed - differences).cwiseAbs().maxCoeff(), kCentralDifferenceTolerance) << "trial " << trial;
    // The position Jacobian is the first three rows of the pose Jacobian.
    Eigen::MatrixXd position;
    closed_form.Compute(q.data(), MeasuredQuantity::kPosition, &position);
    EXPECT_EQ(position, closed.topRows(3));
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, IdentificationJacobianTest,
                         ::testing::Values(Case{"crs_a465", false}, Case{"crs_a465", true},
                                           Case{"kuka_kr15_2", false}, Case{"kuka_kr15_2", true},
                                           Case{"puma560", false}, Case{"puma560", true}),
                         [](const ::testing::TestParamInfo<Case>& param_info) {
                           const Case& c = param_info.param;
                           return c.robot + (c.modified ? "_modified_dh" : "_standard_dh");
                         });

TEST(IdentificationJacobian, MatchesThePapersColumnsForD2AndD3) {
  // Simpson and Hayes, equations 12-17: the d2 and d3 columns of the position Jacobian of a standard-DH arm.
  const RobotModel kuka = testing::LoadConfigRobot("kuka_kr15_2");
  const std::vector<int> indices = {FindGeometryIndex(kuka, "d[2]"), FindGeometryIndex(kuka, "d[3]")};
  const IdentificationJacobian closed_form(kuka, indices);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 100; ++trial) {
    const std::vector<double> q = testing::RandomConfiguration(kuka, rng);
    Eigen::MatrixXd J;
    closed_form.Compute(q.data(), MeasuredQuantity::kPosition, &J);
    const double t1 = q[0] + kuka.links[0].theta_offset, t2 = q[1] + kuka.links[1].theta_offset;
    const double a1 = kuka.links[0].alpha, a2 = kuka.links[1].alpha;
    const double d2x = std::sin(t1) * std::sin(a1);
    const double d2y = -std::cos(t1) * std::sin(a1);
    const double d2z = std::cos(a1);
    const double d3x = std::cos(t1) * std::sin(t2) * std::sin(a2) + std::sin(t1) * std::sin(a1) * std::cos(a2) +
                       std::sin(t1) * std::cos(a1) * std::cos(t2) * std::sin(a2);
    const double d3y = std::sin(t1) * std::sin(t2) * std::sin(a2) - std::cos(t1) * std::sin(a1) * std::cos(a2) -
                       std::cos(t1) * std::cos(a1) * std::cos(t2) * std::sin(a2);
    const double d3z = -std::sin(a1) * std::cos(t2) * std::sin(a2) + std::cos(a1) * std::cos(a2);
    EXPECT_NEAR(J(0, 0), d2x, 1e-15);
    EXPECT_NEAR(J(1, 0), d2y, 1e-15);
    EXPECT_NEAR(J(2, 0), d2z, 1e-15);
    EXPECT_NEAR(J(0, 1), d3x, 1e-15);
    EXPECT_NEAR(J(1, 1), d3y, 1e-15);
    EXPECT_NEAR(J(2, 1), d3z, 1e-15);
    // alpha2 = 0 nominally: the two columns are equal, the paper's d2/d3 coupling.
    EXPECT_NEAR((J.col(0) - J.col(1)).norm(), 0.0, 1e-15);
  }
}

TEST(IdentificationJacobian, UnusedValuesHaveZeroColumnsAndBadIndicesAreRefused) {
  const RobotModel puma = testing::LoadConfigRobot("puma560");
  const int flange_a = FlangeAIndex(puma.num_joints());  // not part of a standard-DH chain
  const int alpha6 = FindGeometryIndex(puma, "alpha[6]");
  const IdentificationJacobian closed_form(puma, {flange_a, alpha6});
  const double q[6] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  Eigen::MatrixXd J;
  closed_form.Compute(q, MeasuredQuantity::kPose, &J);
  EXPECT_EQ(J.col(0).norm(), 0.0);
  // alpha6 turns the flange about its own x axis through its own origin: no position change, rotation only.
  EXPECT_LT(J.col(1).head<3>().norm(), 1e-15);
  EXPECT_NEAR(J.col(1).tail<3>().norm(), 1.0, 1e-15);
  EXPECT_THROW(IdentificationJacobian(puma, {-1}), std::invalid_argument);
  EXPECT_THROW(IdentificationJacobian(puma, {GeometrySize(6)}), std::invalid_argument);
}

TEST(GeometricJacobian, PredictsVelocitiesOfATimeStep) {
  // The paper's check (section 4.3): joint rates applied over a time step move the tool as the Jacobian says.
  std::mt19937 rng(11);
  for (const std::string& name : testing::ConfigRobotNames()) {
    RobotModel model = testing::LoadConfigRobot(name);
    model.tool = {0.02, -0.01, 0.12, 0.1, 0.2, -0.3};
    const Kinematics fk(model);
    for (int trial = 0; trial < 100; ++trial) {
      const std::vector<double> q = testing::RandomConfiguration(model, rng);
      std::vector<double> rates(6);
      std::uniform_real_distribution<double> rate(-1.0, 1.0);
      for (double& r : rates) r = rate(rng);
      const double dt = 1e-6;  // s
      std::vector<double> q_plus(q), q_minus(q);
      for (int i = 0; i < 6; ++i) {
        q_plus[i] += rates[i] * dt;
        q_minus[i] -= rates[i] * dt;
      }
      const Frame<double> plus = fk.Tool(q_plus.data());
      const Frame<double> minus = fk.Tool(q_minus.data());
      const Vec3<double> v_step = (plus.p - minus.p) / (2 * dt);
      const Vec3<double> w_step = RotationDifference(plus.R, minus.R) / (2 * dt);
      const Eigen::MatrixXd J = GeometricJacobian(fk, q.data());
      const Eigen::Matrix<double, 6, 1> twist = J * Eigen::Map<const Eigen::VectorXd>(rates.data(), 6);
      EXPECT_LT((twist.head<3>() - v_step).norm(), 1e-8) << name;
      EXPECT_LT((twist.tail<3>() - w_step).norm(), 1e-8) << name;
    }
  }
}

TEST(GeometricJacobian, EqualsTheThetaColumnsOfTheIdentificationJacobian) {
  const RobotModel kuka = testing::LoadConfigRobot("kuka_kr15_2");
  std::vector<int> thetas;
  for (int i = 0; i < 6; ++i) thetas.push_back(LinkValueIndex(i, LinkValue::kThetaOffset));
  const IdentificationJacobian id(kuka, thetas);
  const double q[6] = {0.3, -1.0, 0.8, 0.2, 0.9, -0.4};
  Eigen::MatrixXd J;
  id.Compute(q, MeasuredQuantity::kPose, &J);
  EXPECT_LT((J - GeometricJacobian(Kinematics(kuka), q)).cwiseAbs().maxCoeff(), 1e-15);
}

}  // namespace
}  // namespace rmc

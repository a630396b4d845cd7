// The URDF export: the XML is read back by a reader of the test's own, its joints composed with Eigen's own
// rotations (not rmc's Frame code), and the tool pose compared with rmc's forward kinematics at random joint angles,
// for every robot of config/robots, their modified-DH forms and a calibrated A465 (Hayati link, base, tool).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "exports_fixtures.h"
#include "rmc/core/convention_conversion.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/exports/urdf.h"
#include "robot_fixtures.h"

namespace rmc {
namespace {

using testing::ReadXmlElements;
using testing::XmlElement;

constexpr double kPositionTolerance_m = 1e-9;
constexpr double kAngleTolerance_rad = 1e-9;

struct ParsedJoint {
  std::string name, type, parent, child;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double lower = 0.0, upper = 0.0;
  bool has_limit = false;
};

Eigen::Vector3d Triple(const std::string& text) {
  std::istringstream in(text);
  Eigen::Vector3d v;
  in >> v.x() >> v.y() >> v.z();
  if (!in) throw std::runtime_error("not three numbers: '" + text + "'");
  return v;
}

std::vector<ParsedJoint> ParseJoints(const std::string& urdf) {
  std::vector<ParsedJoint> joints;
  ParsedJoint* current = nullptr;
  for (const XmlElement& e : ReadXmlElements(urdf)) {
    if (e.name == "joint" && !e.closing) {
      joints.push_back({});
      current = &joints.back();
      current->name = e.attributes.at("name");
      current->type = e.attributes.at("type");
    } else if (e.name == "joint") {
      current = nullptr;
    } else if (current != nullptr) {
      if (e.name == "parent") current->parent = e.attributes.at("link");
      if (e.name == "child") current->child = e.attributes.at("link");
      if (e.name == "origin") {
        current->xyz = Triple(e.attributes.at("xyz"));
        current->rpy = Triple(e.attributes.at("rpy"));
      }
      if (e.name == "axis") current->axis = Triple(e.attributes.at("xyz"));
      if (e.name == "limit") {
        current->has_limit = true;
        current->lower = std::stod(e.attributes.at("lower"));
        current->upper = std::stod(e.attributes.at("upper"));
      }
    }
  }
  return joints;
}

// URDF semantics: child = parent * Trans(xyz) * Rz(yaw) Ry(pitch) Rx(roll) * Rot(axis, q).
Eigen::Isometry3d ToolPoseOfUrdf(const std::vector<ParsedJoint>& joints, const std::vector<double>& q) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  std::string link = "world";
  size_t next_q = 0;
  while (link != "tool") {
    const ParsedJoint* joint = nullptr;
    for (const ParsedJoint& j : joints) {
      if (j.parent == link) joint = &j;
    }
    if (joint == nullptr) throw std::runtime_error("no joint leaves link " + link);
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
    origin.translate(joint->xyz);
    origin.rotate(Eigen::AngleAxisd(joint->rpy.z(), Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(joint->rpy.y(), Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(joint->rpy.x(), Eigen::Vector3d::UnitX()));
    X = X * origin;
    if (joint->type == "revolute") X.rotate(Eigen::AngleAxisd(q.at(next_q++), joint->axis.normalized()));
    link = joint->child;
  }
  if (next_q != q.size()) throw std::runtime_error("the URDF has " + std::to_string(next_q) + " revolute joints");
  return X;
}

void ExpectUrdfReproducesFk(const RobotModel& model) {
  SCOPED_TRACE(model.name + " (" + ConventionName(model.convention) + ")");
  const std::vector<ParsedJoint> joints = ParseJoints(exports::RobotToUrdf(model, "test"));
  ASSERT_EQ(joints.size(), static_cast<size_t>(model.num_joints() + 3));  // base, joints, flange, tool
  // Limits are the model's, unchanged (the URDF's joint angles are rmc's).
  int revolute = 0;
  for (const ParsedJoint& j : joints) {
    if (j.type != "revolute") continue;
    ASSERT_TRUE(j.has_limit) << j.name;
    EXPECT_EQ(j.lower, model.joint_limits[revolute].lower) << j.name;
    EXPECT_EQ(j.upper, model.joint_limits[revolute].upper) << j.name;
    ++revolute;
  }
  ASSERT_EQ(revolute, model.num_joints());
  const Kinematics fk(model);
  std::mt19937 rng(42);
  for (int trial = 0; trial < 200; ++trial) {
    const std::vector<double> q = testing::RandomConfiguration(model, rng);
    const Frame<double> expected = fk.Tool(q.data());
    const Eigen::Isometry3d got = ToolPoseOfUrdf(joints, q);
    EXPECT_LT((got.translation() - expected.p).norm(), kPositionTolerance_m) << "trial " << trial;
    const Eigen::AngleAxisd difference(Eigen::Matrix3d(got.rotation().transpose() * expected.R));
    EXPECT_LT(std::abs(difference.angle()), kAngleTolerance_rad) << "trial " << trial;
  }
}

TEST(ExportsUrdf, ReproducesForwardKinematicsOfEveryConfigRobot) {
  for (const std::string& name : testing::ConfigRobotNames()) {
    const RobotModel model = testing::LoadConfigRobot(name);
    ExpectUrdfReproducesFk(model);
    ExpectUrdfReproducesFk(ToModifiedDH(model));
  }
}

TEST(ExportsUrdf, ReproducesForwardKinematicsOfACalibratedRobot) {
  const RobotModel calibrated = testing::CalibratedA465();
  ASSERT_TRUE(calibrated.links[1].beta_is_parameter);
  ASSERT_NE(calibrated.links[1].beta, 0.0);
  ExpectUrdfReproducesFk(calibrated);
  // A calibrated modified-DH model, flange pair included.
  std::mt19937 rng(5);
  RobotModel mdh = testing::PerturbedModel(ToModifiedDH(testing::LoadConfigRobot("kuka_kr15_2")), 5e-4, rng);
  ASSERT_NE(mdh.flange_a, 0.0);
  ExpectUrdfReproducesFk(mdh);
}

TEST(ExportsUrdf, TreeIsWorldBaseLinksFlangeTool) {
  const std::vector<ParsedJoint> joints = ParseJoints(exports::RobotToUrdf(testing::LoadConfigRobot("puma560"), "x"));
  const std::vector<std::string> children = {"base_link", "link_1", "link_2", "link_3", "link_4",
                                             "link_5",    "link_6", "flange", "tool"};
  ASSERT_EQ(joints.size(), children.size());
  for (size_t k = 0; k < joints.size(); ++k) {
    EXPECT_EQ(joints[k].child, children[k]);
    EXPECT_EQ(joints[k].parent, k == 0 ? "world" : children[k - 1]);
    EXPECT_EQ(joints[k].type, k == 0 || k >= 7 ? "fixed" : "revolute");
  }
}

TEST(ExportsUrdf, JointZeroIsRmcsJointZeroWithThetaOffsetsFolded) {
  // The A465's joint 2 has theta offset -90 deg: at q = 0 the arm points straight up (its robot file). The URDF at
  // all zeros must give the same pose as rmc at all zeros, which is not the DH zero (q + theta = 0).
  const RobotModel model = testing::LoadConfigRobot("crs_a465");
  const std::vector<ParsedJoint> joints = ParseJoints(exports::RobotToUrdf(model, "x"));
  const Eigen::Isometry3d zero = ToolPoseOfUrdf(joints, std::vector<double>(6, 0.0));
  EXPECT_NEAR(zero.translation().x(), 0.0, 1e-12);
  EXPECT_NEAR(zero.translation().y(), 0.0, 1e-12);
  EXPECT_NEAR(zero.translation().z(), 0.3302 + 0.3048 + 0.3302 + 0.0762, 1e-12);
}

TEST(ExportsUrdf, RollPitchYawReproducesRotationsAtAndNearGimbalLock) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-3.1, 3.1);
  for (double pitch_from_lock : {0.0, 1e-15, 1e-12, 1e-9, 1e-6, 1e-3, 0.5}) {
    for (double sign : {1.0, -1.0}) {
      for (int trial = 0; trial < 20; ++trial) {
        const double pitch = sign * (M_PI / 2 - pitch_from_lock);
        const Eigen::Matrix3d R = (Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitX()))
                                      .toRotationMatrix();
        const Vec3<double> rpy = exports::UrdfRollPitchYaw(R);
        const Eigen::Matrix3d back = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                                      Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                                         .toRotationMatrix();
        EXPECT_LT((back - R).norm(), 1e-14) << "pitch " << pitch;
      }
    }
  }
}

TEST(ExportsUrdf, NamesAreIdentifiersAndCommentsStayComments) {
  RobotModel model = testing::LoadConfigRobot("puma560");
  model.name = "a<b> &\"c\"-1.x";
  const std::string urdf = exports::RobotToUrdf(model, "x--y.yaml");
  EXPECT_NE(urdf.find("<robot name=\"a_b____c_-1.x\">"), std::string::npos) << urdf;
  const size_t comment_end = urdf.find("-->");
  ASSERT_NE(comment_end, std::string::npos);
  EXPECT_EQ(urdf.substr(urdf.find("<!--") + 4, comment_end - urdf.find("<!--") - 4).find("--"), std::string::npos);
}

TEST(ExportsUrdf, RefusesAnInvalidModel) {
  RobotModel model = testing::LoadConfigRobot("puma560");
  model.links[2].a = std::nan("");
  EXPECT_THROW(exports::RobotToUrdf(model, "x"), std::invalid_argument);
}

}  // namespace
}  // namespace rmc

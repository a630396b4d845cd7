#include "rmc/exports/urdf.h"

#include <cctype>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "rmc/core/rigid_transform.h"
#include "text_files.h"

namespace rmc::exports {
namespace {

// One joint of the URDF tree: its constant origin (parent link frame to the child link frame at joint angle 0).
struct UrdfJoint {
  std::string name;
  std::string parent;
  std::string child;
  Frame<double> origin;
  bool revolute = false;
  JointLimit limit;  // revolute only
};

// Walks the chain's elementary motions in the order forward_kinematics.h applies them, collecting the constant ones
// between two joint rotations into one origin. Rz(q + theta) = Rz(theta) Rz(q), so theta ends its joint's origin and
// the joint itself is the pure rotation Rz(q) about the origin frame's z axis.
std::vector<UrdfJoint> ChainJoints(const RobotModel& model) {
  std::vector<UrdfJoint> joints;
  joints.push_back({"base_joint", "world", "base_link", FrameOf(model.base), false, {}});
  Frame<double> pending;  // constant motions since the last joint rotation
  std::string parent = "base_link";
  auto rotate = [&](Axis axis, double angle) { pending.RotateLocal(axis, MakeCosSin(angle)); };
  auto translate = [&](Axis axis, double distance) { pending.TranslateLocal(axis, distance); };
  auto common_normal = [&](const Link& link) {
    translate(Axis::kX, link.a);
    rotate(Axis::kX, link.alpha);
    rotate(Axis::kY, link.beta);
  };
  const bool standard = model.convention == Convention::kStandardDH;
  for (int i = 0; i < model.num_joints(); ++i) {
    const Link& link = model.links[i];
    // Modified DH: Rx(alpha_{i-1}) Tx(a_{i-1}) Ry(beta_{i-1}) come before the joint (Tx and Rx commute).
    if (!standard) common_normal(link);
    rotate(Axis::kZ, link.theta_offset);
    const std::string child = "link_" + std::to_string(i + 1);
    joints.push_back({"joint_" + std::to_string(i + 1), parent, child, pending, true, model.joint_limits[i]});
    pending = Frame<double>();
    parent = child;
    // Tz(d) follows the joint rotation in both conventions (and commutes with it).
    translate(Axis::kZ, link.d);
    if (standard) common_normal(link);
  }
  if (!standard) {
    translate(Axis::kX, model.flange_a);
    rotate(Axis::kX, model.flange_alpha);
  }
  joints.push_back({"flange_joint", parent, "flange", pending, false, {}});
  joints.push_back({"tool_joint", "flange", "tool", FrameOf(model.tool), false, {}});
  return joints;
}

// URDF names are identifiers for ROS (tf frame names, parameter names): a robot name keeps letters, digits, '_',
// '-' and '.', anything else becomes '_', which also leaves nothing to escape in the XML.
std::string UrdfName(const std::string& name) {
  std::string out;
  for (char c : name) {
    out += (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.') ? c : '_';
  }
  return out.empty() ? "robot" : out;
}

// An XML comment may not contain "--" (nor end in '-').
std::string CommentSafe(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '-' && !out.empty() && out.back() == '-') out += ' ';
    out += c;
  }
  if (!out.empty() && out.back() == '-') out += ' ';
  return out;
}

// -0 and 0 are the same length and angle; "-0" would only puzzle a reader.
std::string Number(double value) { return text_files::FormatNumber(value == 0.0 ? 0.0 : value); }

std::string Numbers(double a, double b, double c) { return Number(a) + " " + Number(b) + " " + Number(c); }

}  // namespace

Vec3<double> UrdfRollPitchYaw(const Mat3<double>& R) {
  // R = Rz(y) Ry(p) Rx(r): R(0,0) = cos y cos p, R(1,0) = sin y cos p. At cos p = 0 any yaw is right and the roll
  // below makes up for it; below rounding (the right angles of nominal tables) yaw 0 keeps the numbers readable.
  constexpr double kLocked = 1e-15;
  const double yaw = std::hypot(R(0, 0), R(1, 0)) < kLocked ? 0.0 : std::atan2(R(1, 0), R(0, 0));
  // M = Rz(-yaw) R = Ry(p) Rx(r): M(0,0) = cos p, M(2,0) = -sin p, M(1,1) = cos r, M(1,2) = -sin r.
  const Mat3<double> M = ElementaryRotation(Axis::kZ, -yaw) * R;
  const double pitch = std::atan2(-M(2, 0), M(0, 0));
  const double roll = std::atan2(-M(1, 2), M(1, 1));
  return Vec3<double>(roll, pitch, yaw);
}

std::string RobotToUrdf(const RobotModel& model, const std::string& source) {
  const std::string problem = ValidateRobotModel(model);
  if (!problem.empty()) throw std::invalid_argument("robot '" + model.name + "' cannot be exported: " + problem);
  std::ostringstream xml;
  xml << "<?xml version=\"1.0\"?>\n"
      << "<!-- " << CommentSafe(model.name) << " (" << ConventionName(model.convention) << ") from "
      << CommentSafe(source) << ", written by rmc-export.\n"
      << "     Joint angles are rmc's: the theta offsets are folded into the joint origins, so a joint at 0 here is\n"
      << "     that joint at 0 in rmc and in the robot file. Lengths in m, angles in rad. Effort and velocity limits\n"
      << "     are not in rmc's model and are written as 0 (unknown). -->\n"
      << "<robot name=\"" << UrdfName(model.name) << "\">\n"
      << "  <link name=\"world\"/>\n";
  for (const UrdfJoint& joint : ChainJoints(model)) {
    const Vec3<double> rpy = UrdfRollPitchYaw(joint.origin.R);
    xml << "  <joint name=\"" << joint.name << "\" type=\"" << (joint.revolute ? "revolute" : "fixed") << "\">\n"
        << "    <parent link=\"" << joint.parent << "\"/>\n"
        << "    <child link=\"" << joint.child << "\"/>\n"
        << "    <origin xyz=\"" << Numbers(joint.origin.p.x(), joint.origin.p.y(), joint.origin.p.z())
        << "\" rpy=\"" << Numbers(rpy.x(), rpy.y(), rpy.z()) << "\"/>\n";
    if (joint.revolute) {
      xml << "    <axis xyz=\"0 0 1\"/>\n"
          << "    <limit lower=\"" << Number(joint.limit.lower) << "\" upper=\"" << Number(joint.limit.upper)
          << "\" effort=\"0\" velocity=\"0\"/>\n";
    }
    xml << "  </joint>\n"
        << "  <link name=\"" << joint.child << "\"/>\n";
  }
  xml << "</robot>\n";
  return xml.str();
}

}  // namespace rmc::exports

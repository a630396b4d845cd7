// The geometry of a serial chain of revolute joints, in one of the parameterisations rmc supports.
//
// Every link holds five values, whatever the convention, so that converting between conventions is a reshuffle of
// exact values and one forward-kinematics routine serves all of them:
//
//   standard DH (Denavit-Hartenberg), link i:   Rz(q_i + theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i) Ry(beta_i)
//   modified DH (Craig), link i:                 Rx(alpha_{i-1}) Tx(a_{i-1}) Ry(beta_{i-1}) Rz(q_i + theta_i) Tz(d_i)
//
// beta is Hayati's rotation about y (S. A. Hayati, CDC 1983). It is zero in a pure DH chain. For two nearly
// parallel consecutive axes the DH offset d is ill-defined (the common normal runs off to infinity as the axes
// approach parallel), so a "Hayati" link identifies beta instead of d: d stays a constant of the geometry and
// beta becomes a parameter. That is the paper's "GDH" for joints 2 and 3.
//
// A modified-DH chain ends on the last joint's axis; the values (a_n, alpha_n) that carry it on to the flange live
// in flange_a / flange_alpha, so both conventions describe the same flange frame exactly.
//
// The whole robot is   X_world_tool = X_world_base * chain(q) * X_flange_tool,
// with the base and tool transforms given as six numbers each (see RigidTransformParameters).
//
// Units: metres and radians everywhere in this struct.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace rmc {

// Joints beyond this count are not supported: fixed-size storage keeps forward kinematics free of allocation.
inline constexpr int kMaxJoints = 8;

enum class Convention { kStandardDH, kModifiedDH };

// "standard_dh" / "modified_dh": the spelling used in robot files and in messages.
const char* ConventionName(Convention convention);

struct Link {
  double theta_offset = 0.0;  // rad, added to the joint angle
  double d = 0.0;             // m
  double a = 0.0;             // m
  double alpha = 0.0;         // rad
  double beta = 0.0;          // rad, Hayati's rotation about y
  // Which of d and beta belong to the parameterisation (the values that calibration may identify). A DH link has
  // d and not beta; a Hayati link has beta and not d.
  bool d_is_parameter = true;
  bool beta_is_parameter = false;
};

// X = Trans(x, y, z) * Rz(yaw) * Ry(pitch) * Rx(roll): translation first, then fixed-axis roll-pitch-yaw.
// Near pitch = +-90 deg roll and yaw become one: such a transform is better given with another base frame.
struct RigidTransformParameters {
  double x = 0.0, y = 0.0, z = 0.0;           // m
  double roll = 0.0, pitch = 0.0, yaw = 0.0;  // rad
};

struct JointLimit {
  double lower = 0.0;  // rad
  double upper = 0.0;  // rad
};

// How far the real robot's geometry may lie from this nominal one: one standard deviation of the machining and
// assembly errors, per kind of value. Calibration uses it as prior knowledge (a Gaussian prior on the deviations,
// docs/calibration.md "How rmc checks its answer"): where the data are weak the estimate stays near nominal, and the
// accuracy of the nominal robot is predicted from it. The defaults are a small industrial arm's: a tenth of a
// millimetre and a tenth of a milliradian (the deviations rmc's simulated plans draw, 0.1 mm and 0.1 mrad, are of
// that size); a robot file states its own with `tolerances`.
struct ManufacturingTolerances {
  double length_m = 1e-4;   // d, a, base and tool positions
  double angle_rad = 1e-4;  // theta offsets, alpha, beta, base and tool angles
  bool stated = false;      // given by the robot file (written back only then)
};

struct RobotModel {
  std::string name;
  Convention convention = Convention::kStandardDH;
  std::vector<Link> links;
  double flange_a = 0.0;      // m, modified DH only: a_n from the last joint axis to the flange
  double flange_alpha = 0.0;  // rad, modified DH only: alpha_n
  RigidTransformParameters base;
  RigidTransformParameters tool;
  // Whether the six base / tool numbers are parameters that calibration may identify (the paper's "MDH BT").
  bool base_is_parameter = false;
  bool tool_is_parameter = false;
  std::vector<JointLimit> joint_limits;  // one per link
  double repeatability_m = 0.0;          // stated pose repeatability (+-), 0 if unknown
  ManufacturingTolerances tolerances;
  std::string description;
  // Where each group of numbers comes from ("geometry", "joint_limits", "repeatability", ...), as the robot
  // file states it: a calibration is only as trustworthy as its nominal model.
  std::map<std::string, std::string> sources;

  int num_joints() const { return static_cast<int>(links.size()); }
};

// Returns an empty string when the model is usable, otherwise what is wrong with it (count of joints, limits,
// non-finite values, a DH-only value set in a modified-DH model).
std::string ValidateRobotModel(const RobotModel& model);

// True when every joint angle is finite and within its limits (limits are inclusive).
bool WithinJointLimits(const RobotModel& model, const double* q);

}  // namespace rmc

// Compensated joint targets (docs/exports.md, "Compensated targets"): for each tool pose, the joint angles at which
// the CALIBRATED model puts the tool there, which is what the real robot must be commanded, since the nominal
// controller would have computed other angles for the same pose. Solved as core's compensation does
// (validation.h, EvaluateCompensation): the calibrated model's inverse kinematics, the solution nearest a seed.
// Also given: the location the NOMINAL controller believes those angles reach, to command as a Cartesian location
// to a controller that only takes locations.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "rmc/core/frame.h"
#include "rmc/core/inverse_kinematics.h"
#include "rmc/core/robot_model.h"
#include "rmc/exports/controller_joints.h"
#include "rmc/exports/pose_csv.h"

namespace rmc::exports {

// A pose the calibrated model cannot reach within its joint limits; what() names the file and line.
class UnreachablePoseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CompensatedTarget {
  int line = 0;                 // of the pose in its file
  JointVector q{};              // model joint angles (rad) that put the calibrated tool at the pose
  RigidTransformParameters nominal_location;  // FK of the nominal model at q (m, rad)
  double position_error_m = 0.0;              // |FK_calibrated(q) - pose|, from the inverse kinematics
  double orientation_error_rad = 0.0;
};

// One target per pose, in order; each pose solved on its own from `seed` (rad, model joints). Throws
// UnreachablePoseError "SOURCE:LINE: the calibrated robot cannot reach this pose within its joint limits: ..."
// at the first pose without a converged solution within limits, and std::invalid_argument when either model has
// no inverse kinematics (not a 6R arm with a spherical wrist) or they differ in joint count.
std::vector<CompensatedTarget> CompensateTargets(const RobotModel& nominal, const RobotModel& calibrated,
                                                 const std::vector<PoseRow>& poses, const JointVector& seed,
                                                 const std::string& source);

// CSV: line,q1_deg..q6_deg (the controller's joint angles),nominal_x_mm,..,nominal_roll_deg (the location to
// command the nominal controller, yaw, pitch, roll order as the pose file), every number in the shortest text
// that reads back as the same double.
std::string CompensatedTargetsCsv(const std::vector<CompensatedTarget>& targets, const ControllerJoints& joints);

}  // namespace rmc::exports

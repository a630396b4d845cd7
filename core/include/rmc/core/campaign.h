// A calibration campaign: where the ruler was placed, what the robot was commanded to do, and what was measured.
// The same structures hold a simulated campaign (rmc-sim), a recorded one (the lab daemon) and what the solvers
// read (rmc-solve). SI units throughout.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "rmc/core/frame.h"
#include "rmc/core/inverse_kinematics.h"
#include "rmc/core/robot_model.h"

namespace rmc {

// One placement of the ruler on the table, and the sequence of images taken along it.
struct RulerPlacement {
  std::string name;  // "hole-1", ...: a label for reports and files
  // Pose of the ruler frame (ruler_model.h) in the world as the table's holes give it: nominal, to a few mm and
  // mrad. The controller's straight-line steps follow this pose; the true pose is unknown to the solver.
  RigidTransformParameters nominal_pose;
  double pitch_m = 0.010;  // graduation pitch
  int steps = 80;          // images after the reference image, one step each
  // The commanded step, in ruler coordinates: one pitch along the ruler by default; y and z components are allowed
  // (the paper's increments in all three directions).
  std::array<double, 3> step_m = {0.010, 0.0, 0.0};
  double standoff_m = 0.050;  // camera to ruler along the optical axis at the taught pose
  // Rotation of the camera about its optical axis at the taught pose, relative to the ruler's x axis; a different
  // value per placement changes the tool orientation between placements, which makes more parameters observable.
  double camera_roll_rad = 0.0;
  // Tilt of the optical axis from the ruler normal at the taught pose, about the ruler's y then x axes. Zero is the
  // paper's perpendicular camera; non-zero tilts (with the image still centred on graduation 0) make the tool's
  // position along the optical axis observable.
  double camera_tilt_y_rad = 0.0;
  double camera_tilt_x_rad = 0.0;
  // After the steps along the ruler, the camera goes back to step `pivot_step` of the line and is turned about the
  // point it looks at there (a pivot on its optical axis at the standoff), one image per turn: with the orientation changing, the tool's offset from the
  // flange is no longer a constant that the ruler's unknown position absorbs, so the tool parameters become
  // observable. Each turn is (roll about the optical axis, tilt about the camera's x, tilt about its y), rad,
  // applied to the taught orientation as the controller commands it.
  std::vector<std::array<double, 3>> pivot_turns_rad;
  int pivot_step = 0;  // which step of the line the turns pivot about (0: the reference graduation)
};

// One image and displacement reading of a ruler campaign.
struct RulerObservation {
  int placement = 0;       // index into Campaign::placements
  int step = 0;            // 0: the reference image, then one per commanded step, then one per pivot turn
  int graduation = 0;      // the graduation the offset is measured from (the one nearest the image centre)
  JointVector q{};         // the controller's joint angles (commanded and reached), rad
  // What the measurement head saw (ruler_model.h): the image centre's position along the ruler from graduation
  // `graduation`, across from the edge, and the displacement sensor's distance; m.
  std::array<double, 3> offset_m{};
};

// One absolute measurement (a laser tracker or CMM): the tool position, and optionally orientation, in the world.
struct AbsoluteObservation {
  JointVector q{};
  std::array<double, 3> position_m{};
  bool has_orientation = false;
  std::array<double, 3> rpy_rad{};  // Rz(yaw) Ry(pitch) Rx(roll), as base and tool transforms
};

// Standard deviations of the measurements, used as weights by the solvers and as noise by the simulator.
struct NoiseModel {
  double offset_xy_m = 0.0;        // image offsets along and across the ruler
  double offset_z_m = 0.0;         // displacement sensor
  double absolute_position_m = 0.0;
  double absolute_orientation_rad = 0.0;
  double joint_repeatability_rad = 0.0;  // per joint, at the joint (the simulator only: the solvers see its effect)
};

struct Campaign {
  std::string robot_name;  // the nominal robot's name; rmc-solve checks it against the robot file
  std::vector<RulerPlacement> placements;
  std::vector<RulerObservation> ruler;
  std::vector<AbsoluteObservation> absolute;
  NoiseModel noise;
};

// Frame of the ruler from its six numbers; camera pose of the taught reference image of a placement, for a ruler at
// X_world_ruler: centred on graduation 0 at the standoff, optical axis down onto the ruler (tilted and rolled as the
// placement says).
Frame<double> TaughtCameraPose(const RulerPlacement& placement, const Frame<double>& X_world_ruler);

}  // namespace rmc

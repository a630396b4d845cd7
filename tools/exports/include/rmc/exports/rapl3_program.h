// A placement's ruler steps as a RAPL-3 program for the CRS C500C controller of the A465: the paper's off-line
// programming route (docs/exports.md, "RAPL-3"). One joint-interpolated move per image, to the joint angles rmc's
// CommandedRulerPath gives (the nominal controller's straight-line steps, then the pivot turns), each followed by
// the end of the motion, a line on the controller's console naming the image, and a pause for the image.
#pragma once

#include <string>
#include <vector>

#include "rmc/core/inverse_kinematics.h"
#include "rmc/exports/controller_joints.h"

namespace rmc::exports {

struct RulerProgram {
  std::string robot;           // the robot model's name, for the comments
  std::string plan;            // where the plan came from, for the comments
  int placement_number = 1;    // 1-based, as rmc's messages count placements
  std::string placement_name;  // "hole-1"
  int line_steps = 0;          // path[1 .. line_steps] are the steps along the ruler, the rest are pivot turns
  std::vector<JointVector> path;  // the model's joint angles (rad) of every image, path[0] the taught pose
  ControllerJoints joints;     // how the controller's joint angles relate to the model's
  int speed_percent = 10;      // speed_set, 1 .. 100
  int pause_ms = 1000;         // delay after each image's move
};

// Joint angles are written in degrees with this many decimals (1e-4 deg: below the A465's encoder resolution of
// about 9e-4 deg at the joint, and about what RAPL-3's float holds at 180 deg if it is single precision).
inline constexpr int kRapl3JointDecimals = 4;

// The program text. Throws std::invalid_argument for an empty path, a non-finite angle, a speed outside 1 .. 100,
// a negative pause or a bad joint convention.
std::string RulerProgramRapl3(const RulerProgram& program);

}  // namespace rmc::exports

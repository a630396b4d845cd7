// The geometry of a robot as one flat vector of named values, the form that Jacobians, solvers and files share.
//
// Layout for a robot of n joints (5 n + 14 values):
//   [5 i + 0 .. 5 i + 4]  link i (0-based): theta_offset, d, a, alpha, beta
//   [5 n + 0, 5 n + 1]    flange_a, flange_alpha (modified DH only; zero in a standard-DH model)
//   [5 n + 2 .. 5 n + 7]  base x, y, z, roll, pitch, yaw
//   [5 n + 8 .. 5 n + 13] tool x, y, z, roll, pitch, yaw
//
// Names are 1-based joint numbers, as in the paper and in Craig: standard DH "theta[2]", "d[3]", "a[1]",
// "alpha[6]", "beta[2]"; modified DH follows Craig's indices, so link i holds "alpha[i-1]", "a[i-1]",
// "beta[i-1]", "theta[i]", "d[i]" and the flange holds "a[n]", "alpha[n]"; base and tool are "base.x" ...
// "base.yaw", "tool.x" ... "tool.yaw".
#pragma once

#include <string>
#include <vector>

#include "rmc/core/robot_model.h"

namespace rmc {

enum class ParameterUnit { kMetre, kRadian };

// "m" or "rad".
const char* UnitSymbol(ParameterUnit unit);

enum class LinkValue { kThetaOffset = 0, kD = 1, kA = 2, kAlpha = 3, kBeta = 4 };

inline constexpr int kValuesPerLink = 5;

inline int GeometrySize(int num_joints) { return kValuesPerLink * num_joints + 14; }
// The largest geometry vector (kMaxJoints links): fixed-size scratch arrays use it.
inline constexpr int kMaxGeometrySize = kValuesPerLink * kMaxJoints + 14;
inline int LinkValueIndex(int link, LinkValue value) { return kValuesPerLink * link + static_cast<int>(value); }
inline int FlangeAIndex(int num_joints) { return kValuesPerLink * num_joints; }
inline int FlangeAlphaIndex(int num_joints) { return kValuesPerLink * num_joints + 1; }
// component: 0..5 for x, y, z, roll, pitch, yaw.
inline int BaseIndex(int num_joints, int component) { return kValuesPerLink * num_joints + 2 + component; }
inline int ToolIndex(int num_joints, int component) { return kValuesPerLink * num_joints + 8 + component; }

struct ParameterInfo {
  std::string name;  // "theta[2]", "tool.x", ...
  ParameterUnit unit;
  int index;                    // position in the geometry vector
  bool is_model_parameter;      // part of the model's parameterisation (identifiable in principle by calibration)
};

// Every value of the geometry vector, in layout order, with its name in the model's convention.
std::vector<ParameterInfo> DescribeGeometry(const RobotModel& model);

// Indices of the values that belong to the model's parameterisation, in layout order: 4 per link, plus the
// flange pair for modified DH, plus 6 each for a parameterised base and tool.
std::vector<int> ModelParameterIndices(const RobotModel& model);

// Index of the value with this name; throws std::invalid_argument naming the parameter if there is none.
int FindGeometryIndex(const RobotModel& model, const std::string& name);

std::vector<double> PackGeometry(const RobotModel& model);
// Writes a geometry vector back into a model of the same layout; throws std::invalid_argument on a size mismatch.
void UnpackGeometry(const std::vector<double>& geometry, RobotModel* model);

}  // namespace rmc

// Shared helpers of the test programs: the robot files of config/robots and seeded random configurations.
#pragma once

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "rmc/core/parameters.h"
#include "rmc/core/robot_file.h"
#include "rmc/core/robot_model.h"

namespace rmc::testing {

inline RobotModel LoadConfigRobot(const std::string& name) {
  return LoadRobotFile(std::string(RMC_SOURCE_DIR) + "/config/robots/" + name + ".yaml");
}

inline const std::vector<std::string>& ConfigRobotNames() {
  static const std::vector<std::string> names = {"crs_a465", "kuka_kr15_2", "puma560"};
  return names;
}

// Joint angles drawn uniformly within the model's limits.
inline std::vector<double> RandomConfiguration(const RobotModel& model, std::mt19937& rng) {
  std::vector<double> q(model.num_joints());
  for (int i = 0; i < model.num_joints(); ++i) {
    std::uniform_real_distribution<double> angle(model.joint_limits[i].lower, model.joint_limits[i].upper);
    q[i] = angle(rng);
  }
  return q;
}

// The model with every geometry value (base and tool too) moved by up to `size` (m or rad), so tests do not pass
// only for the special values of nominal tables (zeros, right angles). beta moves only where it is a parameter
// (Hayati links): elsewhere a real geometry has none.
inline RobotModel PerturbedModel(const RobotModel& model, double size, std::mt19937& rng) {
  std::uniform_real_distribution<double> delta(-size, size);
  std::vector<double> g = PackGeometry(model);
  const int n = model.num_joints();
  for (const ParameterInfo& info : DescribeGeometry(model)) {
    // A standard-DH chain has no flange pair; it stays zero so the model stays valid.
    const bool flange = info.index == FlangeAIndex(n) || info.index == FlangeAlphaIndex(n);
    if (model.convention == Convention::kStandardDH && flange) continue;
    if (info.name.rfind("beta", 0) == 0 && !info.is_model_parameter) continue;
    g[info.index] += delta(rng);
  }
  RobotModel out = model;
  UnpackGeometry(g, &out);
  return out;
}

}  // namespace rmc::testing

// Shared helpers of the test programs: the robot files of config/robots and seeded random configurations.
#pragma once

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "rmc/core/parameters.h"
#include "rmc/core/frame.h"
#include "rmc/core/inverse_kinematics.h"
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

// The Puma 560's flange poses computed by the Robotics Toolbox for Python (tests/data/puma560-fk-reference.csv).
struct ReferencePose {
  JointVector q;
  Frame<double> X;
};

inline std::vector<ReferencePose> ReadPumaReference() {
  const std::string path = std::string(RMC_SOURCE_DIR) + "/tests/data/puma560-fk-reference.csv";
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + " cannot be read");
  std::vector<ReferencePose> poses;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 'q') continue;
    std::stringstream row(line);
    std::vector<double> v;
    std::string cell;
    while (std::getline(row, cell, ',')) v.push_back(std::stod(cell));
    if (v.size() != 18u) throw std::runtime_error(path + ": a row of " + std::to_string(v.size()) + " values, not 18");
    ReferencePose pose;
    std::copy(v.begin(), v.begin() + 6, pose.q.begin());
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) pose.X.R(r, c) = v[6 + 4 * r + c];
      pose.X.p[r] = v[6 + 4 * r + 3];
    }
    poses.push_back(pose);
  }
  return poses;
}

}  // namespace rmc::testing

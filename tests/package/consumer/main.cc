// Loads a robot file with the installed rmc::core and prints the tool position at the zero configuration (mm), so
// that scripts/check-package can compare it with rmc-kin's answer.
#include <cstdio>

#include "rmc/core/forward_kinematics.h"
#include "rmc/core/inverse_kinematics.h"
#include "rmc/core/robot_file.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: rmc_consumer ROBOT.yaml\n");
    return 2;
  }
  const rmc::RobotModel robot = rmc::LoadRobotFile(argv[1]);
  const rmc::Kinematics kinematics(robot);
  const rmc::JointVector q{};
  const rmc::Frame<double> tool = kinematics.Tool(q.data());
  std::printf("%.6f %.6f %.6f\n", 1e3 * tool.p.x(), 1e3 * tool.p.y(), 1e3 * tool.p.z());
  return 0;
}

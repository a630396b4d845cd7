// The closed-form stage's setup (ik_candidates.h) and joint ranges (ik_angles.h), prepared once per robot; compiled
// once, outside the SIMD builds.
#include <cmath>

#include "ik_candidates.h"

namespace rmc::internal {

JointRange MakeJointRange(const JointLimit& limit, double theta_offset) {
  JointRange joint;
  joint.limit = limit;
  joint.theta_offset = theta_offset;
  joint.wide = limit.upper - limit.lower > kIkTwoPi;
  joint.k_lowest = static_cast<int>(std::ceil((limit.lower - kIkPi) / kIkTwoPi));
  joint.k_highest = static_cast<int>(std::floor((limit.upper + kIkPi) / kIkTwoPi));
  joint.simple = !joint.wide && limit.lower >= -3.0 * kIkPi && limit.upper <= 3.0 * kIkPi;
  joint.covers_a_turn = limit.lower <= -kIkPi && limit.upper >= kIkPi;
  return joint;
}

CandidateSetup MakeCandidateSetup(const RobotModel& robot, const RobotModel& mdh, const RobotModel& ideal_mdh,
                                  const PreparedChain<double>& real_chain, const Vec3<double>& tool_point_6, bool ideal,
                                  double near_miss, double wrist_singularity_threshold, double position_tolerance_m,
                                  double orientation_tolerance_rad) {
  CandidateSetup setup;
  setup.pieper = MakePieperGeometry(ideal_mdh);
  setup.chain = MakeLaneChain(real_chain, tool_point_6);
  for (int i = 0; i < 6; ++i) setup.joints[i] = MakeJointRange(robot.joint_limits[i], mdh.links[i].theta_offset);
  setup.check = ideal;
  setup.near_miss = near_miss;
  setup.wrist_singularity_threshold = wrist_singularity_threshold;
  setup.position_tolerance_m = position_tolerance_m;
  setup.orientation_tolerance_rad = orientation_tolerance_rad;
  setup.wrist_to_tool_m = (tool_point_6 + Vec3<double>(0.0, 0.0, mdh.links[5].d)).norm();
  setup.mirror_alpha_error_rad =
      2.0 * (std::abs(std::cos(mdh.links[4].alpha)) + std::abs(std::cos(mdh.links[5].alpha)));
  return setup;
}

}  // namespace rmc::internal

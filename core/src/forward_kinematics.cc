#include "rmc/core/forward_kinematics.h"

namespace rmc {

ChainLayout LayoutOf(const RobotModel& model) { return {model.convention, model.num_joints()}; }

Kinematics::Kinematics(const RobotModel& model) {
  const std::vector<double> geometry = PackGeometry(model);
  chain_ = PrepareChain<double>(LayoutOf(model), geometry.data(), /*keep_all=*/false);
}

std::vector<Frame<double>> Kinematics::AllFrames(const double* q) const {
  const int n = num_joints();
  std::vector<Frame<double>> frames(n + 2);
  // The base frame alone: the chain with no links.
  PreparedChain<double> base_only = chain_;
  base_only.layout.num_joints = 0;
  base_only.has_flange = false;
  frames[0] = FlangePose(base_only, q);
  NoRecorder none;
  ToolPose(chain_, q, none, frames.data() + 1);
  frames[n + 1] = Tool(q);
  return frames;
}

}  // namespace rmc

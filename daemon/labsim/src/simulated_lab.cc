// The simulated lab's truth (simulated_lab.h).
#include "rmc/labsim/simulated_lab.h"

#include <stdexcept>
#include <string>

#include "rmc/core/campaign_simulation.h"
#include "rmc/core/rigid_transform.h"

namespace rmc::lab {

namespace {

// Distinct seeds for the simulator's independent random streams, from the one seed of the configuration.
constexpr uint64_t kRepeatabilityStream = 0x5e771e;
constexpr uint64_t kTeachingStream = 0x7eac4;

Eigen::Isometry3d IsometryOf(const Frame<double>& frame) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = frame.R;
  X.translation() = frame.p;
  return X;
}

}  // namespace

RepeatabilityArm::RepeatabilityArm(const RobotModel& nominal, double repeatability_rad, uint64_t seed)
    : controller_(nominal), repeatability_rad_(repeatability_rad), random_(seed) {}

RigidTransformParameters RepeatabilityArm::ControllerForward(const JointVector& q) const {
  return controller_.ControllerForward(q);
}

std::optional<JointVector> RepeatabilityArm::ControllerInverse(const RigidTransformParameters& location,
                                                               const JointVector& seed) const {
  return controller_.ControllerInverse(location, seed);
}

std::array<JointLimit, 6> RepeatabilityArm::Limits() const { return controller_.Limits(); }

JointVector RepeatabilityArm::Settle(const JointVector& commanded) {
  if (repeatability_rad_ <= 0.0) return commanded;
  std::lock_guard<std::mutex> lock(mutex_);
  std::normal_distribution<double> noise(0.0, repeatability_rad_);
  JointVector at_rest = commanded;
  for (double& angle : at_rest) angle += noise(random_);
  return at_rest;
}

SimulatedLab::SimulatedLab(const LabsimConfig& config)
    : config_(config),
      actual_kinematics_(config.actual),
      arm_(std::make_shared<RepeatabilityArm>(config.plan.nominal, config.joint_repeatability_rad,
                                              config.seed ^ kRepeatabilityStream)),
      teaching_random_(config.seed ^ kTeachingStream) {
  // Core's simulation draws the placement errors exactly as rmc-sim does, and fails early, naming the placement,
  // when a taught pose or a step of the plan cannot be reached: better at the start than in the middle of a run.
  SimulationOptions options = config.plan.simulation;
  options.seed = config.seed;
  const SimulatedCampaign simulated =
      SimulateRulerCampaign(config.plan.nominal, config.actual, config.plan.placements, options);
  true_ruler_poses_ = simulated.true_ruler_poses;
}

CampaignTruth SimulatedLab::Truth() const {
  CampaignTruth truth;
  truth.robot_name = config_.plan.nominal.name;
  truth.deviations = config_.deviations;
  truth.ruler_poses = true_ruler_poses_;
  return truth;
}

JointVector SimulatedLab::TaughtJoints(int placement) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto known = taught_.find(placement);
  if (known != taught_.end()) return known->second;
  if (placement < 0 || placement >= num_placements()) {
    throw std::out_of_range("placement " + std::to_string(placement) + " does not exist (the plan has " +
                            std::to_string(num_placements()) + ")");
  }
  JointVector q = rmc::TaughtJoints(config_.actual, config_.plan.placements[placement],
                                    FrameOf(true_ruler_poses_[placement]), config_.plan.simulation.teach_posture,
                                    "placement " + std::to_string(placement));
  if (config_.op.teaching_error_rad > 0.0) {
    std::normal_distribution<double> error(0.0, config_.op.teaching_error_rad);
    for (double& angle : q) angle += error(teaching_random_);
  }
  taught_[placement] = q;
  return q;
}

void SimulatedLab::PlaceRuler(int placement) {
  if (placement < 0 || placement >= num_placements()) {
    throw std::out_of_range("placement " + std::to_string(placement) + " does not exist (the plan has " +
                            std::to_string(num_placements()) + ")");
  }
  std::lock_guard<std::mutex> lock(mutex_);
  placed_ = placement;
}

std::optional<int> SimulatedLab::placed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return placed_;
}

Frame<double> SimulatedLab::ActualCamera(const JointVector& q) const { return actual_kinematics_.Tool(q.data()); }

std::optional<Eigen::Isometry3d> SimulatedLab::CameraInRuler(const JointVector& q) const {
  const std::optional<int> placement = placed();
  if (!placement) return std::nullopt;
  const Frame<double> X_world_ruler = FrameOf(true_ruler_poses_[*placement]);
  return IsometryOf(X_world_ruler.Inverse() * ActualCamera(q));
}

}  // namespace rmc::lab

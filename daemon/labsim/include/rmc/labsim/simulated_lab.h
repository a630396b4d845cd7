// The simulated lab's ground truth: the real robot (nominal + deviations) behind the controller, where each ruler
// really lies, which one is on the table now, and the pose the operator teaches on it. Every camera pose comes from
// here: the camera is the real robot's tool frame, as in core (campaign_simulation.h, ruler_model.h).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <vector>

#include "rmc/core/campaign_file.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/lab/emulated_arm.h"
#include "rmc/labsim/labsim_config.h"

namespace rmc::lab {

// The arm behind the emulator: the controller computes with the nominal robot; the joints come to rest at the
// commanded angles plus seeded repeatability noise (per joint, Gaussian), which the encoders see.
class RepeatabilityArm : public EmulatedArm {
 public:
  RepeatabilityArm(const RobotModel& nominal, double repeatability_rad, uint64_t seed);

  RigidTransformParameters ControllerForward(const JointVector& q) const override;
  std::optional<JointVector> ControllerInverse(const RigidTransformParameters& location,
                                               const JointVector& seed) const override;
  std::array<JointLimit, 6> Limits() const override;
  JointVector Settle(const JointVector& commanded) override;

  double repeatability_rad() const { return repeatability_rad_; }

 private:
  NominalArm controller_;
  const double repeatability_rad_;
  std::mutex mutex_;
  std::mt19937_64 random_;
};

class SimulatedLab {
 public:
  // Draws the true ruler poses (core's SimulateRulerCampaign with the configuration's seed, so the placement errors
  // are core's), and checks that every placement can be taught and stepped. Throws std::runtime_error naming the
  // placement when one cannot.
  explicit SimulatedLab(const LabsimConfig& config);

  const std::shared_ptr<RepeatabilityArm>& arm() const { return arm_; }
  int num_placements() const { return static_cast<int>(true_ruler_poses_.size()); }
  const RigidTransformParameters& TrueRulerPose(int placement) const { return true_ruler_poses_.at(placement); }
  // Core's truth: the deviations and the true ruler poses, in placement order.
  CampaignTruth Truth() const;

  // The joints the operator teaches on placement `placement`: centred on graduation 0 at the standoff with the
  // REAL robot (core's TaughtJoints from the plan's teach posture), plus the seeded teaching error. The same each
  // time it is asked (one draw per placement). Throws std::out_of_range for a placement that does not exist.
  JointVector TaughtJoints(int placement);

  // Which ruler lies on the table (thread-safe): nullopt before the first placement.
  void PlaceRuler(int placement);
  std::optional<int> placed() const;

  // The real camera (tool) pose in the world at joint angles q.
  Frame<double> ActualCamera(const JointVector& q) const;
  // The camera in the frame of the ruler on the table, at joint angles q; nullopt when no ruler is placed.
  std::optional<Eigen::Isometry3d> CameraInRuler(const JointVector& q) const;

 private:
  const LabsimConfig& config_;
  Kinematics actual_kinematics_;
  std::shared_ptr<RepeatabilityArm> arm_;
  std::vector<RigidTransformParameters> true_ruler_poses_;
  std::map<int, JointVector> taught_;
  std::mt19937_64 teaching_random_;
  mutable std::mutex mutex_;
  std::optional<int> placed_;
};

}  // namespace rmc::lab

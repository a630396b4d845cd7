// Simulated campaigns: what a real robot (nominal geometry plus deviations) would measure, with seeded noise.
//
// A ruler campaign follows the lab procedure (the paper's sections 2 and 4.3):
//  1. the ruler lies at its true pose, the nominal placement moved by a placement error;
//  2. the operator jogs the REAL robot until the camera is centred on graduation 0 at the standoff (the taught
//     pose), and the controller stores those joint angles q_0;
//  3. the controller believes the camera is at FK_nominal(q_0) and commands straight-line steps from there along
//     the ruler's nominal direction, each turned into joint angles by the nominal inverse kinematics (branch
//     continuity from q_0);
//  4. the real robot reaches FK_actual(q_k + repeatability noise), and the measurement head reports the offset of
//     ruler_model.h plus measurement noise.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rmc/core/campaign.h"
#include "rmc/core/robot_model.h"

namespace rmc {

struct SimulationOptions {
  NoiseModel noise;
  uint64_t seed = 1;
  // Standard deviations of the true ruler pose about its nominal placement (per axis).
  double placement_position_error_m = 0.002;
  double placement_angle_error_rad = 0.002;
  // The posture the operator starts teaching from: the taught pose is the IK solution nearest it.
  JointVector teach_posture{};
};

struct SimulatedCampaign {
  Campaign campaign;
  std::vector<RigidTransformParameters> true_ruler_poses;  // one per placement
};

// Teaching (step 2 above): the joint angles at which the robot `actual` has the camera at the placement's taught pose
// over a ruler at X_world_ruler, the inverse-kinematics solution nearest teach_posture. Throws std::runtime_error
// starting with `label` when the pose cannot be reached.
JointVector TaughtJoints(const RobotModel& actual, const RulerPlacement& placement, const Frame<double>& X_world_ruler,
                         const JointVector& teach_posture, const std::string& label);

// The controller's joint angles of every image of a placement (step 3 above), from the taught angles q0: q0 itself,
// one per step along the line, one per pivot turn; by the nominal inverse kinematics, as the lab daemon commands
// them. Throws std::runtime_error starting with `label` when a step cannot be reached or would leave the branch.
std::vector<JointVector> CommandedRulerPath(const RobotModel& nominal, const RulerPlacement& placement,
                                            const JointVector& q0, const std::string& label);

// Throws std::runtime_error naming the placement (and step) when a taught pose or a commanded step cannot be
// reached within the joint limits.
SimulatedCampaign SimulateRulerCampaign(const RobotModel& nominal, const RobotModel& actual,
                                        const std::vector<RulerPlacement>& placements,
                                        const SimulationOptions& options);

// The campaign as a noise-free robot would have measured it: the true robot `actual` at exactly the commanded
// joint angles, the rulers at their true poses, the measurement model of ruler_model.h; same graduations, same
// everything else. What the data can identify of the truth is what a solve of this campaign finds. nullopt when a
// camera does not look at its ruler or a placement has no true pose (a truth that is not this campaign's).
std::optional<Campaign> NoiseFreeRemeasurement(const Campaign& campaign, const RobotModel& actual,
                                               const std::vector<RigidTransformParameters>& true_ruler_poses);

// Configurations drawn uniformly within the joint limits.
std::vector<JointVector> RandomConfigurations(const RobotModel& model, int count, uint64_t seed);

// Absolute measurements of the tool at the given configurations (position, and orientation if asked), with the
// noise model's absolute and repeatability noise.
std::vector<AbsoluteObservation> SimulateAbsoluteCampaign(const RobotModel& actual,
                                                          const std::vector<JointVector>& configurations,
                                                          bool with_orientation, const NoiseModel& noise,
                                                          uint64_t seed);

}  // namespace rmc

#include "rmc/core/campaign_simulation.h"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "rmc/core/forward_kinematics.h"
#include "rmc/core/inverse_kinematics.h"
#include "rmc/core/rigid_transform.h"
#include "rmc/core/ruler_model.h"

namespace rmc {

namespace {

// Largest joint change between two images along a line that is still a continuous straight-line move (a 10 mm
// step moves the A465's joints by some 0.03 rad; a change of branch by about pi).
constexpr double kMaxJointChangePerStep = 0.3;

RigidTransformParameters PerturbedPlacement(const RigidTransformParameters& nominal, const SimulationOptions& options,
                                            std::mt19937_64& rng) {
  std::normal_distribution<double> position(0.0, options.placement_position_error_m);
  std::normal_distribution<double> angle(0.0, options.placement_angle_error_rad);
  RigidTransformParameters t = nominal;
  t.x += position(rng);
  t.y += position(rng);
  t.z += position(rng);
  t.roll += angle(rng);
  t.pitch += angle(rng);
  t.yaw += angle(rng);
  return t;
}

JointVector WithRepeatabilityNoise(const JointVector& q, double sigma, std::mt19937_64& rng) {
  if (sigma <= 0.0) return q;
  std::normal_distribution<double> noise(0.0, sigma);
  JointVector out = q;
  for (double& angle : out) angle += noise(rng);
  return out;
}

std::string PlacementLabel(const RulerPlacement& placement, size_t index) {
  return "placement " + std::to_string(index + 1) + (placement.name.empty() ? "" : " ('" + placement.name + "')");
}

}  // namespace

JointVector TaughtJoints(const RobotModel& actual, const RulerPlacement& placement, const Frame<double>& X_world_ruler,
                         const JointVector& teach_posture, const std::string& label) {
  const InverseKinematics ik_actual(actual);
  const IkResult taught = ik_actual.SolveNearest(TaughtCameraPose(placement, X_world_ruler), teach_posture);
  if (taught.status != IkStatus::kOk) {
    throw std::runtime_error(label + ": the taught pose cannot be reached: " + taught.message);
  }
  return taught.solutions[0].q;
}

std::vector<JointVector> CommandedRulerPath(const RobotModel& nominal, const RulerPlacement& placement,
                                            const JointVector& q0, const std::string& label) {
  const Kinematics fk_nominal(nominal);
  const InverseKinematics ik_nominal(nominal);
  // The controller's straight line, along the nominal ruler direction, at constant orientation.
  const Frame<double> X_controller_0 = fk_nominal.Tool(q0.data());
  const Mat3<double> R_nominal_ruler = FrameOf(placement.nominal_pose).R;
  const Vec3<double> step_world =
      R_nominal_ruler * Vec3<double>(placement.step_m[0], placement.step_m[1], placement.step_m[2]);
  if (placement.pivot_step < 0 || placement.pivot_step > placement.steps) {
    throw std::runtime_error(label + ": pivot_step " + std::to_string(placement.pivot_step) + " is not a step of the line");
  }
  std::vector<Frame<double>> targets;
  for (int k = 1; k <= placement.steps; ++k) {
    Frame<double> target = X_controller_0;
    target.p += static_cast<double>(k) * step_world;
    targets.push_back(target);
  }
  // Turns about the pivot on the optical axis at the standoff, as the controller commands them.
  for (const std::array<double, 3>& turn : placement.pivot_turns_rad) {
    Frame<double> pivot;
    pivot.p = Vec3<double>(0.0, 0.0, placement.standoff_m);
    Frame<double> rotation;
    rotation.RotateLocal(Axis::kZ, MakeCosSin(turn[0]));
    rotation.RotateLocal(Axis::kX, MakeCosSin(turn[1]));
    rotation.RotateLocal(Axis::kY, MakeCosSin(turn[2]));
    Frame<double> X_controller_pivot = X_controller_0;
    X_controller_pivot.p += static_cast<double>(placement.pivot_step) * step_world;
    targets.push_back(X_controller_pivot * pivot * rotation * pivot.Inverse());
  }
  const std::vector<IkResult> path = ik_nominal.SolvePath(targets, q0);
  std::vector<JointVector> commanded = {q0};
  for (size_t k = 0; k < targets.size(); ++k) {
    if (k >= path.size() || path[k].status != IkStatus::kOk) {
      throw std::runtime_error(label + ", step " + std::to_string(k + 1) + ": the commanded pose cannot be reached" +
                               (k < path.size() ? ": " + path[k].message : ""));
    }
    // A straight-line step moves every joint a little; a jump means the inverse kinematics changed branch (a joint
    // limit or a singularity on the line), which a real controller would refuse rather than perform.
    const bool on_line = static_cast<int>(k) < placement.steps;
    if (on_line) {
      for (int j = 0; j < 6; ++j) {
        const double jump = std::abs(path[k].solutions[0].q[j] - commanded.back()[j]);
        if (jump > kMaxJointChangePerStep) {
          throw std::runtime_error(label + ", step " + std::to_string(k + 1) + ": joint " + std::to_string(j + 1) +
                                   " would jump by " + std::to_string(jump) +
                                   " rad: the line leaves the taught branch (a joint limit or singularity)");
        }
      }
    }
    commanded.push_back(path[k].solutions[0].q);
  }
  return commanded;
}

SimulatedCampaign SimulateRulerCampaign(const RobotModel& nominal, const RobotModel& actual,
                                        const std::vector<RulerPlacement>& placements,
                                        const SimulationOptions& options) {
  std::mt19937_64 rng(options.seed);
  const Kinematics fk_actual(actual);
  std::normal_distribution<double> unit(0.0, 1.0);

  SimulatedCampaign out;
  out.campaign.robot_name = nominal.name;
  out.campaign.placements = placements;
  out.campaign.noise = options.noise;
  for (size_t p = 0; p < placements.size(); ++p) {
    const RulerPlacement& placement = placements[p];
    const std::string label = PlacementLabel(placement, p);
    const RigidTransformParameters true_pose = PerturbedPlacement(placement.nominal_pose, options, rng);
    out.true_ruler_poses.push_back(true_pose);
    const Frame<double> X_world_ruler = FrameOf(true_pose);

    // 2. Teaching: the real camera centred on graduation 0.
    const JointVector q0 = TaughtJoints(actual, placement, X_world_ruler, options.teach_posture, label);
    // 3. The controller's steps from there.
    const std::vector<JointVector> commanded = CommandedRulerPath(nominal, placement, q0, label);

    // 4. Where the real robot goes and what the measurement head sees there.
    for (size_t k = 0; k < commanded.size(); ++k) {
      const JointVector q_real = WithRepeatabilityNoise(commanded[k], options.noise.joint_repeatability_rad, rng);
      const Frame<double> X_world_camera = fk_actual.Tool(q_real.data());
      Vec3<double> offset;
      if (!RulerOffset(X_world_camera, X_world_ruler, 0.0, &offset)) {
        throw std::runtime_error(label + ", step " + std::to_string(k) + ": the camera does not look at the ruler");
      }
      RulerObservation observation;
      observation.placement = static_cast<int>(p);
      observation.step = static_cast<int>(k);
      // The graduation nearest the image centre, as the vision pipeline identifies it.
      observation.graduation = static_cast<int>(std::lround(offset.x() / placement.pitch_m));
      observation.q = commanded[k];
      observation.offset_m = {offset.x() - observation.graduation * placement.pitch_m + options.noise.offset_xy_m * unit(rng),
                              offset.y() + options.noise.offset_xy_m * unit(rng),
                              offset.z() + options.noise.offset_z_m * unit(rng)};
      out.campaign.ruler.push_back(observation);
    }
  }
  return out;
}

std::vector<JointVector> RandomConfigurations(const RobotModel& model, int count, uint64_t seed) {
  if (model.num_joints() != 6) throw std::invalid_argument("RandomConfigurations: rmc campaigns are for 6-joint arms");
  std::mt19937_64 rng(seed);
  std::vector<JointVector> out(count);
  for (JointVector& q : out) {
    for (int i = 0; i < 6; ++i) {
      std::uniform_real_distribution<double> angle(model.joint_limits[i].lower, model.joint_limits[i].upper);
      q[i] = angle(rng);
    }
  }
  return out;
}

std::vector<AbsoluteObservation> SimulateAbsoluteCampaign(const RobotModel& actual,
                                                          const std::vector<JointVector>& configurations,
                                                          bool with_orientation, const NoiseModel& noise,
                                                          uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  const Kinematics fk(actual);
  std::vector<AbsoluteObservation> out;
  for (const JointVector& q : configurations) {
    const JointVector q_real = WithRepeatabilityNoise(q, noise.joint_repeatability_rad, rng);
    Frame<double> X = fk.Tool(q_real.data());
    AbsoluteObservation observation;
    observation.q = q;
    for (int r = 0; r < 3; ++r) observation.position_m[r] = X.p[r] + noise.absolute_position_m * unit(rng);
    if (with_orientation) {
      // A small rotation of the measured frame, about each world axis.
      for (int a = 0; a < 3; ++a) {
        const double angle = noise.absolute_orientation_rad * unit(rng);
        Frame<double> turn;
        turn.R = ElementaryRotation(static_cast<Axis>(a), angle);
        X.R = turn.R * X.R;
      }
      const Vec3<double> rpy = RollPitchYaw(X.R);
      observation.has_orientation = true;
      observation.rpy_rad = {rpy.x(), rpy.y(), rpy.z()};
    }
    out.push_back(observation);
  }
  return out;
}

std::optional<Campaign> NoiseFreeRemeasurement(const Campaign& campaign, const RobotModel& actual,
                                               const std::vector<RigidTransformParameters>& true_ruler_poses) {
  Campaign out = campaign;
  const Kinematics fk(actual);
  std::vector<Frame<double>> rulers;
  for (const RigidTransformParameters& pose : true_ruler_poses) rulers.push_back(FrameOf(pose));
  for (RulerObservation& o : out.ruler) {
    if (o.placement < 0 || o.placement >= static_cast<int>(rulers.size())) return std::nullopt;
    const double pitch = out.placements[static_cast<size_t>(o.placement)].pitch_m;
    Vec3<double> offset;
    if (!RulerOffset(fk.Tool(o.q.data()), rulers[static_cast<size_t>(o.placement)], o.graduation * pitch, &offset)) {
      return std::nullopt;
    }
    o.offset_m = {offset.x(), offset.y(), offset.z()};
  }
  for (AbsoluteObservation& o : out.absolute) {
    const Frame<double> X = fk.Tool(o.q.data());
    o.position_m = {X.p.x(), X.p.y(), X.p.z()};
    if (o.has_orientation) {
      const Vec3<double> rpy = RollPitchYaw(X.R);
      o.rpy_rad = {rpy.x(), rpy.y(), rpy.z()};
    }
  }
  return out;
}

}  // namespace rmc

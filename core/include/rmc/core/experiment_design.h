// Experiment design for ruler campaigns: how much a placement of the ruler (with its camera orientation, tilts and
// pivot turns) tells about the robot, how accurate a set of placements is predicted to make the calibrated robot,
// and a planner that picks, from candidate placements, the ones that maximise an observability index.
//
// Everything here is linear error propagation at the nominal geometry, before any measurement exists:
//   - each candidate is simulated on the nominal robot (teaching, the controller's straight line, the pivot turns)
//     to get the joint angles it would command; a candidate the robot cannot perform (a pose out of reach or out of
//     the joint limits, a line that changes branch) is reported infeasible with the reason;
//   - its information matrix I_p = R^T R is that of ProjectedInformationFactor: whitened by the campaign's noise
//     model (measurement and joint repeatability), its own ruler pose projected out. Placements have separate
//     ruler poses, so the information of a set is the sum of theirs;
//   - in coordinates scaled by the plausible deviations D (CalibrationOptions: 1 mm, 1 mrad), a unit prior
//     (the deviations are of that size) makes every design's covariance finite:
//         Sigma = D (D I D + 1)^-1 D;
//     the observability index maximised by default is D-optimality, log det(D I D + 1) / N, the logarithm of the
//     geometric mean of the singular values that Borm and Menq's O1 uses, regularised so that directions no design
//     can see (the gauge) count the same for every design;
//   - predicted accuracy: the RMS tool position error over validation configurations drawn within the joint limits,
//     sqrt(trace(M Sigma)) with M = (1/n) sum J_v^T P J_v, J_v the stacked tool-position identification Jacobian and
//     P the projection that removes a rigid motion of the whole set (what a user's taught work frame removes: the
//     gauge of relative measurements).
#pragma once

#include <array>

#include <string>
#include <vector>

#include <Eigen/Core>

#include "rmc/core/calibration.h"
#include "rmc/core/campaign.h"
#include "rmc/core/campaign_simulation.h"
#include "rmc/core/parameters.h"
#include "rmc/core/robot_model.h"

namespace rmc {

struct DesignOptions {
  // Candidate parameters (free_parameters) and the plausible deviations that scale them and form the prior.
  CalibrationOptions calibration;
  // The noise model that whitens the measurements and the teach posture. Placement errors and the seed are not
  // used: candidates are simulated at their nominal placement, without noise.
  SimulationOptions simulation;
  // Candidates are simulated with every joint's range narrowed by this much at both ends, so that a chosen
  // placement is still feasible when the ruler lies a few millimetres off and the real robot differs from the
  // nominal one (a placement that needs the last degree of a joint's range fails in the lab).
  double joint_limit_margin_rad = 0.05;
  // The largest change of each joint between consecutive images that a candidate may need (rad, joints 1..6): the lab
  // daemon refuses larger moves (config/daemon/rmcd.yaml, safety.max_joint_step_rad), and a wrist that must unwind
  // by most of a turn at its joint limit sweeps the camera round the forearm, close to the table. The default is the
  // lab file's: the returns to a pivot step and the turns need up to 1.5 rad; joint 6 only rolls the camera.
  std::array<double, 6> max_joint_step_rad{2.0, 2.0, 2.0, 2.0, 2.0, 6.0};
  int validation_configurations = 300;
  uint64_t validation_seed = 20261212;
};

// One candidate placement and what it would measure.
struct CandidateInformation {
  RulerPlacement placement;
  bool feasible = false;
  std::string problem;          // why the robot cannot perform it, when not feasible
  int images = 0;
  Eigen::MatrixXd information;  // parameters x parameters, SI units; empty when not feasible
};

struct DesignFigures {
  int rank = 0;                    // of the information matrix (directions the data see at all)
  double d_optimality = 0.0;       // log det(D I D + 1) / N: larger is better
  double predicted_rms_m = 0.0;    // predicted validation RMS tool position error, rigid motion removed
  Eigen::VectorXd predicted_sigma;  // per parameter, SI (the plausible deviation where the data see nothing)
};

enum class DesignObjective {
  kDOptimality,        // maximise d_optimality (the observability index)
  kPredictedAccuracy,  // minimise predicted_rms_m
};

class DesignEvaluator {
 public:
  // Throws std::invalid_argument for an unknown free parameter name or invalid options.
  DesignEvaluator(const RobotModel& nominal, const DesignOptions& options);

  // Simulates the placement on the nominal robot and returns its information (or why it is not feasible).
  CandidateInformation Evaluate(const RulerPlacement& placement) const;
  // Figures of a design whose information matrix is `information` (a sum of candidates' matrices).
  DesignFigures Figures(const Eigen::MatrixXd& information) const;

  const std::vector<int>& parameter_indices() const { return indices_; }
  const std::vector<std::string>& parameter_names() const { return names_; }
  const std::vector<ParameterUnit>& parameter_units() const { return units_; }
  const Eigen::VectorXd& plausible() const { return plausible_; }  // D, SI

 private:
  RobotModel nominal_;
  DesignOptions options_;
  std::vector<int> indices_;
  std::vector<std::string> names_;
  std::vector<ParameterUnit> units_;
  Eigen::VectorXd plausible_;  // D
  Eigen::MatrixXd accuracy_;   // M
};

struct PlacementChoice {
  std::vector<int> chosen;              // indices into the candidates, in the order picked
  std::vector<DesignFigures> figures;   // of the design after each pick
};

// Greedy forward selection: starting from the `required` candidates (indices, always included first), adds the
// feasible candidate that improves the objective most, until `count` placements are chosen or no feasible
// candidate is left. A candidate may be chosen once. Throws std::invalid_argument for count < 1 or a required
// index that is out of range or infeasible.
PlacementChoice ChoosePlacements(const DesignEvaluator& evaluator, const std::vector<CandidateInformation>& candidates,
                                 int count, DesignObjective objective, const std::vector<int>& required = {});

}  // namespace rmc

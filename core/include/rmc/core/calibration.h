// Identification of a robot's geometry from a campaign: the results both solvers (Ceres, truncated SVD) report,
// and the options they share.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "rmc/core/campaign.h"
#include "rmc/core/observability.h"
#include "rmc/core/parameters.h"
#include "rmc/core/robot_model.h"

namespace rmc {

struct CalibrationOptions {
  // Parameters the solver may change, by name; empty: the model's parameterisation (ModelParameterIndices).
  std::vector<std::string> free_parameters;
  // Analyse observability at the start and keep at nominal every free parameter the data cannot identify (the
  // gauge freedoms of relative measurements among them). Off: solve for all free parameters regardless; the result
  // is then only as good as the data allow.
  bool fix_unidentifiable = true;
  // Practical identifiability: a parameter that the data would determine no better than these (its predicted
  // standard deviation, the ruler poses being estimated too) tells nothing about the robot, and estimating it only
  // spreads noise into the others: it is kept at nominal like a structurally unidentifiable one. The defaults are
  // the millimetre and milliradian of machining and assembly errors of a small industrial arm: set them to what is
  // known of the robot at hand.
  double plausible_length_deviation_m = 1e-3;
  double plausible_angle_deviation_rad = 1e-3;
  // Prior knowledge of the deviations (maximum a posteriori): a Gaussian prior N(0, tolerance^2) on every free
  // geometry value, the tolerances of the nominal robot (RobotModel::tolerances), in place of the practical-
  // identifiability cut above. Where the data are weak the estimate stays near nominal instead of spreading noise;
  // where they are strong the prior does not matter. Off: least squares with the cut (the Ceres path; the SVD path
  // has no prior).
  bool geometry_prior = true;
  // When not empty (square, over the free values in geometry order): the prior covariance to use instead of the one
  // built from the tolerances, to repeat a solve's prior exactly (CalibrationResult::prior_covariance; rmc-solve's
  // noise-free comparison, whose own analysis could hold another member of a dependent pair).
  Eigen::MatrixXd geometry_prior_covariance;
  // How well a ruler's placement on the table is known: a ruler coordinate the data would determine worse than
  // this gets a normal prior of this sigma about its first estimate (the nominal orientation, the position from the
  // reference image), so that it stays where the table puts it without biasing what the data see.
  double plausible_ruler_angle_error_rad = 0.02;
  double plausible_ruler_position_error_m = 0.02;
  // Off: those poorly determined ruler coordinates are estimated without a prior. For noise-free data, where a
  // prior can only pull the estimate off the exact solution; with noise they then wander along what the data
  // hardly see.
  bool ruler_priors = true;
  // Ruler placements: estimate the ruler's position as well as its orientation. The orientation is always unknown.
  bool estimate_ruler_position = true;
  // Robust loss on each measurement's whitened residual: "none", "huber" or "cauchy", with its scale in sigmas.
  std::string robust_loss = "none";
  double robust_loss_scale = 3.0;
  // Ceres' trust-region strategy: "dogleg" or "levenberg_marquardt"; and its linear solver: "dense_schur" (the
  // ruler poses eliminated first), "sparse_schur" (SuiteSparse) or "dense_qr" (everything in one block).
  std::string trust_region = "dogleg";
  std::string linear_solver = "dense_schur";
  int max_iterations = 200;
  double function_tolerance = 1e-9;
  double parameter_tolerance = 1e-12;
  double gradient_tolerance = 1e-14;
  int num_threads = 1;
  ObservabilityOptions observability;
  // Called after every iteration with (iteration, cost); the tools print progress from it. May be empty.
  std::function<void(int, double)> progress;

  // Returns false and says why when a value is out of range.
  bool IsValid(std::string* error) const;
};

struct ParameterEstimate {
  std::string name;  // "d[3]"
  ParameterUnit unit;
  int index = -1;           // in the geometry vector
  double nominal = 0.0;
  double estimate = 0.0;    // the calibrated value (nominal where not identifiable)
  double deviation = 0.0;   // estimate - nominal
  double sigma = 0.0;       // standard deviation of the estimate; 0 where not identifiable
  bool identifiable = false;
};

struct CalibrationResult {
  bool success = false;
  std::string message = "the solve was not run";
  RobotModel calibrated;
  // One per candidate (free) parameter, in geometry order.
  std::vector<ParameterEstimate> parameters;
  // Correlations among the identifiable parameters, in the order they appear in `parameters`.
  Eigen::MatrixXd correlation;
  // Observability of the candidate parameters once the nuisance parameters (ruler poses) are accounted for.
  ObservabilityReport observability;
  std::vector<RigidTransformParameters> ruler_poses;  // estimated, one per placement
  // Parameters the data identify in principle but too poorly to use (predicted sigma above the plausible
  // deviation), with that sigma: "alpha[5]: sigma 7.3e-03 rad".
  std::vector<std::string> poorly_determined;
  // Parameters estimated with the prior (geometry_prior) that the data hardly inform: posterior sigma above 70 % of
  // the tolerance, so they stay near nominal ("alpha[5]: sigma 9.1e-05 rad of a 1.0e-04 rad tolerance").
  std::vector<std::string> prior_dominated;
  // The prior covariance the solve used on the identified parameters (in the order of `parameters`), empty without.
  Eigen::MatrixXd prior_covariance;
  // Ruler coordinates no measurement sees, held at their first estimate ("placement 1 ('hole-1'): ruler roll about
  // its length (not seen)"), and those the data determine worse than the placement is known, held near it by a
  // prior ("... (poorly determined: held near its placement by a prior)").
  std::vector<std::string> fixed_nuisance;
  int iterations = 0;
  double initial_cost = 0.0;  // 1/2 sum of squared whitened residuals
  double final_cost = 0.0;
  int num_residuals = 0;
  int num_estimated = 0;       // identifiable geometry parameters plus nuisance parameters (tangent-space sizes)
  double variance_factor = 0.0;  // 2 final_cost / degrees_of_freedom: about 1 when the noise model is right
  // Residuals (measurements and prior pseudo-measurements) minus unknowns: the chi-square test's degrees of freedom.
  int degrees_of_freedom = 0;
  // Covariance of (estimate - truth) over every candidate, in the order of `parameters`: the posterior where the data
  // determine a parameter, the prior's spread (the robot's tolerances) where they do not, the noise part scaled up by
  // the variance factor when that exceeds 1 (predicted_accuracy.h). Empty when it could not be formed.
  Eigen::MatrixXd error_covariance;
  // Redundancy number of every measurement residual component, in the order of residuals_after (Ceres path; empty
  // for the SVD path, whose rows mix the images of a placement): how much of an error in it shows in its own residual.
  std::vector<double> redundancy;
  // Whitened residuals (in sigmas) per measurement component, before and after, in campaign order (ruler
  // observations x 3, then absolute observations x 3 or 6).
  std::vector<double> residuals_before;
  std::vector<double> residuals_after;
};

// Index into `parameters` of the named parameter, or -1.
int FindEstimate(const CalibrationResult& result, const std::string& name);

// What both solvers require of their input; empty when it is usable, otherwise what is wrong (a 6-joint robot,
// measurements, known placements with a pitch and exactly one reference image each, finite numbers).
std::string CheckCalibrationInput(const RobotModel& nominal, const Campaign& campaign);

// Geometry indices of the named parameters, sorted and without repeats; the model's parameterisation when `names`
// is empty. An unknown name leaves the result empty and says so in *error.
std::vector<int> CandidateParameterIndices(const RobotModel& nominal, const std::vector<std::string>& names,
                                           std::string* error);

// "placement 2 ('hole-2')", for messages.
std::string PlacementLabel(const Campaign& campaign, int placement);

}  // namespace rmc

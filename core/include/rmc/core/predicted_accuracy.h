// How accurate a calibrated robot is, predicted from the calibration itself, without ground truth
// (docs/calibration.md, "How rmc checks its answer").
//
// The error of the identified geometry, e = estimate - truth, over every candidate parameter: where the data
// determine a parameter, the posterior covariance; where they do not (held at nominal, or estimated but pulled to
// nominal by the prior), the prior's spread, the manufacturing tolerances of the robot file. Propagated through the
// tool-position Jacobian to random configurations within the joint limits, with the gauge removed the way a taught
// work frame removes it (a rigid motion fitted to the errors at the taught configurations), this predicts the RMS
// position error of the calibrated robot. The nominal robot's error is the same propagation of the prior alone: the
// nominal geometry is off by the manufacturing errors, of which the tolerances are the spread.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "rmc/core/campaign.h"
#include "rmc/core/robot_model.h"
#include "rmc/core/validation.h"

namespace rmc {

// One standard deviation of each candidate's manufacturing error (lengths and angles from model.tolerances).
Eigen::VectorXd PriorSigmas(const RobotModel& model, const std::vector<int>& candidates);

// Covariance of e = estimate - truth over the candidates of a linear identification z = R delta + n:
//   R: the whitened information factor over every candidate (R^T R the information once the nuisance parameters
//      are estimated; noise n ~ N(0, noise_variance_scale I));
//   estimated: the columns (into the candidates) the solve estimates; the others are held at nominal;
//   prior_sigma: the candidates' manufacturing tolerances, delta ~ N(0, diag(prior_sigma^2));
//   estimate_prior_information: the inverse covariance of the prior the estimate used on the estimated columns
//      (MAP: the prior added to the normal equations; RegroupedPriorCovariance), or empty for plain least squares
//      (the truncated-SVD path).
// Held parameters keep their whole prior spread, and their effect on the estimated ones (what an estimated
// parameter absorbs of a held one) is included.
Eigen::MatrixXd EstimationErrorCovariance(const Eigen::MatrixXd& R, const std::vector<int>& estimated,
                                          const Eigen::VectorXd& prior_sigma,
                                          const Eigen::MatrixXd& estimate_prior_information,
                                          double noise_variance_scale);

// The prior covariance of what the estimated columns stand for when the others are held at nominal: a kept
// parameter absorbs the held ones it regroups with (b_i = p_i + sum_j c_ij p_j, ObservabilityReport::regroupings:
// d[2] carries d[2] + d[3] at parallel axes), so its spread is that of the sum, and two kept parameters that absorb
// the same held one are correlated. T P0 T^T over `estimated`, P0 = diag(prior_sigma^2).
Eigen::MatrixXd RegroupedPriorCovariance(const std::vector<int>& estimated, const Eigen::VectorXd& prior_sigma,
                                         const std::vector<std::pair<int, std::vector<std::pair<int, double>>>>&
                                             regroupings);

struct PredictedAccuracy {
  bool valid = false;
  AccuracyFigures nominal;     // expected RMS over the configurations, and the largest per-configuration RMS
  AccuracyFigures calibrated;
  int configurations = 0;
  GaugeAlignment alignment = GaugeAlignment::kTaughtWorkFrame;
  // True when the calibrated robot is predicted to be better than the nominal one.
  bool Improves() const { return valid && calibrated.rms_m < nominal.rms_m; }
};

// The taught configurations a user's work frame is fitted to: every placement's reference image (step 0). Fewer
// than three placements: empty (the prediction and the validation then take their first ten configurations).
std::vector<JointVector> WorkFrameConfigurations(const Campaign& campaign);

// The prediction at `configurations` random configurations within the joint limits (seed as ValidateAccuracy's), the
// work frame taught at `frame` (empty: the first ten of those configurations). `error_covariance` over `candidates`
// (geometry indices), from EstimationErrorCovariance.
PredictedAccuracy PredictAccuracy(const RobotModel& nominal, const std::vector<int>& candidates,
                                  const Eigen::MatrixXd& error_covariance, const std::vector<JointVector>& frame,
                                  int configurations = 1000, uint64_t seed = 20261212);

}  // namespace rmc

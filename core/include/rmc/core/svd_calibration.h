// The classical identification path of the paper (Simpson and Hayes, sections 3.1, 3.3, 4.1, 4.3): the stacked
// identification Jacobian solved by a truncated singular value decomposition, iterated, with the paper's estimate
// of the first point (p_C) for relative data. Kept to reproduce and explain the paper's Tables 1-3; the design's main
// path is ceres_calibration.h.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "rmc/core/calibration.h"

namespace rmc {

struct SvdCalibrationOptions {
  // Singular values s_i <= max(relative_cutoff * s_1, rows * eps * s_1) of the column-scaled Jacobian are set to zero
  // (the paper: "set to zero" when close to machine precision). Documented in docs/calibration-svd.md.
  double relative_cutoff = 1e-10;
  int iterations = 5;  // the paper's tables: 2 (Table 1) and 5 (Tables 2 and 3)
  // Parameters to identify, by name; empty: the model's parameterisation.
  std::vector<std::string> free_parameters;
};

// Absolute campaigns (campaign.absolute, positions or poses) and relative ruler campaigns (campaign.ruler: offsets
// relative to each placement's first image, the ruler's orientation taken from its nominal placement, as the paper
// assumes the measured edge parallel to the commanded line; its position from the first image at the current
// geometry, the paper's p_C estimate). Gauss-Newton: every iteration stacks the closed-form rows of every
// measurement at the current geometry, whitens them by the noise model (campaign.noise; 1e-6 where a sigma is 0),
// scales the columns to unit norm and steps by V S^+ U^T e with the singular values at or below the cut-off set to
// zero.
//
// What is identifiable is decided once, by the first iteration's stacked Jacobian at the nominal geometry, where the
// structural dependencies are exact (AnalyseObservability: the result's `observability`, over every candidate).
// At the geometry of later iterations the deviations themselves break those dependencies by about their own size
// (1e-5 to 1e-3 of s_1 for the paper's tables), far above any rounding cut-off: solving for them there identifies
// them from second-order effects of the deviations, as the paper did, and any noise turns them into its Table 3.
// The later iterations therefore solve for the identifiable subset alone (Khalil's base parameters, into which the
// rest regroups: d[2] + d[3] is carried by the member kept); the final iteration's truncated SVD of that subset
// confirms it (a column that lost its independence is reported too). Parameters outside it are reported as not
// identifiable, keep their nominal values, and have sigma 0. Sigmas come from PseudoInverseCovariance of the
// whitened Jacobian at the final geometry when campaign.noise gives any sigma for the measurements used; all zero
// (a noise-free simulation) gives sigma 0 (correlations are still reported). Details: docs/calibration-svd.md.
CalibrationResult CalibrateWithTruncatedSvd(const RobotModel& nominal, const Campaign& campaign,
                                            const SvdCalibrationOptions& options = {});

// One linearisation of the measurement model the SVD path uses, at `model`, unweighted (exposed so that tests and
// tools can check the derivatives against the model itself). Rows: per ruler observation other than its placement's
// reference image, the 3 components of (offset_k - offset_0) measured minus predicted, in campaign order; then per
// absolute observation the position (and the rotation vector log(R_measured R_model^T)) measured minus predicted.
// Columns: d(predicted)/d(geometry value) for the geometry indices given. The ruler derivatives chain the
// closed-form tool Jacobian through ruler_model.h, including the anchored ruler origin's dependence on the
// geometry.
struct SvdLinearisation {
  bool ok = false;
  std::string message;  // why not, when !ok
  Eigen::MatrixXd jacobian;
  Eigen::VectorXd error;
};
SvdLinearisation LineariseForSvd(const RobotModel& model, const Campaign& campaign, const std::vector<int>& indices);

}  // namespace rmc

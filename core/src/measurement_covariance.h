// Covariance of one measurement and the matrix that whitens its residual: the measurement noise plus the effect of
// joint repeatability at that configuration (which moves the camera before anything is measured).
#pragma once

#include <Eigen/Core>

#include "rmc/core/campaign.h"
#include "rmc/core/forward_kinematics.h"

namespace rmc::internal {

// Used in place of a zero standard deviation, so that noise-free simulations still weigh the components evenly.
inline constexpr double kDefaultSigmaWhenZero = 1e-6;

// W with W^T W = Sigma^-1 (W = L^-1 for Sigma = L L^T), for a ruler observation seen from a camera at the tool of
// `kinematics`, at ruler pose X_world_ruler.
Mat3<double> RulerWhitening(const Kinematics& kinematics, const RulerObservation& observation,
                            const Frame<double>& X_world_ruler, double graduation_position_m, const NoiseModel& noise);

// The same for an absolute observation (3 x 3 or 6 x 6).
Eigen::MatrixXd AbsoluteWhitening(const Kinematics& kinematics, const AbsoluteObservation& observation,
                                  const NoiseModel& noise);

}  // namespace rmc::internal

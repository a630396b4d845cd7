// The design's main identification path: every measurement's residual solved directly by nonlinear least squares
// (Ceres), with derivatives by automatic differentiation through the templated forward kinematics.
//
// Unknowns: the free geometry values (one parameter block) and, per ruler placement, the ruler's orientation (a
// quaternion on ceres::QuaternionManifold) and position, nuisance blocks that the Schur complement eliminates.
// Every measurement is whitened by its full covariance: the measurement noise plus the effect of the joints'
// repeatability at that configuration. Observability is analysed before solving, with the nuisance directions
// projected out, and what the data cannot identify stays at nominal. Details: docs/calibration.md.
#pragma once

#include "rmc/core/calibration.h"

namespace rmc {

CalibrationResult CalibrateWithCeres(const RobotModel& nominal, const Campaign& campaign,
                                     const CalibrationOptions& options = {});

}  // namespace rmc

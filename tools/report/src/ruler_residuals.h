// Measurement residuals of a ruler campaign in metres (along, across, distance): what each image saw minus what a
// model predicts, and the ruler poses that fit a model best. The solvers report whitened residuals (in sigmas, by
// each measurement's full covariance); a person reading a report wants micrometres along the ruler's own axes.
#pragma once

#include <array>
#include <vector>

#include "rmc/core/campaign.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/robot_model.h"

namespace rmc::report {

// measured - predicted offset of one image, for the ruler at X_world_ruler; NaN when the model's camera does not
// look at the ruler plane.
std::array<double, 3> RulerResidual(const Kinematics& model, const RulerPlacement& placement,
                                    const RulerObservation& observation, const Frame<double>& X_world_ruler);

// Where the table puts the ruler for `model`: the placement's nominal orientation, and the origin where the model
// sees graduation 0 from the reference image (its camera pose and offset). The solver starts from the same.
RigidTransformParameters RulerPoseFromReferenceImage(const Kinematics& model, const RulerPlacement& placement,
                                                    const RulerObservation& reference);

// The ruler pose of `placement` that minimises the sum of squared residuals (m) of its images for `model`, by
// Levenberg-Marquardt from `start` (numerical derivatives; directions the images do not see stay near `start`). What the
// model would make of the ruler: with the nominal model, the residuals left are the geometry errors' doing, not
// the ruler's placement.
RigidTransformParameters FitRulerPose(const Kinematics& model, const Campaign& campaign, int placement,
                                      const RigidTransformParameters& start);

}  // namespace rmc::report

#include "ruler_residuals.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "rmc/core/rigid_transform.h"
#include "rmc/core/ruler_model.h"

namespace rmc::report {
namespace {

constexpr int kMaxIterations = 200;
// Derivative steps: a micrometre and a microradian are far above rounding (1e-16 of metre-sized numbers) and far
// below where the offsets stop being linear in the pose.
constexpr double kStep = 1e-6;
// Stop when the pose moves less than this (m, rad): far below the report's last digit (10 nm).
constexpr double kConverged = 1e-12;
// Levenberg-Marquardt damping, relative to the diagonal of J^T J: small at first (Gauss-Newton, which the nearly
// linear problem wants), ten times more after a step that made things worse. A floor relative to the largest
// diagonal entry keeps a direction the images do not see (a zero column) from making the system singular.
constexpr double kFirstDamping = 1e-6;
constexpr double kMaxDamping = 1e10;
constexpr double kDampingFloor = 1e-12;

// The ruler frame moved by six small coordinates: rotations about its own x, y, z (applied after its orientation),
// then a translation in the world.
Frame<double> Moved(const Frame<double>& X, const Eigen::Matrix<double, 6, 1>& delta) {
  Frame<double> out = X;
  out.RotateLocal(Axis::kZ, MakeCosSin(delta[2]));
  out.RotateLocal(Axis::kY, MakeCosSin(delta[1]));
  out.RotateLocal(Axis::kX, MakeCosSin(delta[0]));
  for (int r = 0; r < 3; ++r) out.p[r] += delta[3 + r];
  return out;
}

// Stacked residuals of the placement's images (3 per image); false if one is not seen.
bool Residuals(const Kinematics& model, const Campaign& campaign, const std::vector<const RulerObservation*>& images,
               const Frame<double>& X_world_ruler, Eigen::VectorXd* out) {
  out->resize(3 * static_cast<Eigen::Index>(images.size()));
  for (size_t k = 0; k < images.size(); ++k) {
    const RulerPlacement& placement = campaign.placements[static_cast<size_t>(images[k]->placement)];
    const std::array<double, 3> r = RulerResidual(model, placement, *images[k], X_world_ruler);
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(r[c])) return false;
      (*out)[3 * static_cast<Eigen::Index>(k) + c] = r[c];
    }
  }
  return true;
}

}  // namespace

RigidTransformParameters RulerPoseFromReferenceImage(const Kinematics& model, const RulerPlacement& placement,
                                                    const RulerObservation& reference) {
  const Frame<double> X_world_camera = model.Tool(reference.q.data());
  Frame<double> X_world_ruler = FrameOf(placement.nominal_pose);
  // The point the optical axis pierces is at (along, across, 0) in ruler coordinates; the origin is back from it.
  const Vec3<double> seen = X_world_camera.p + reference.offset_m[2] * X_world_camera.R.col(2);
  const Vec3<double> in_ruler(reference.graduation * placement.pitch_m + reference.offset_m[0],
                              reference.offset_m[1], 0.0);
  X_world_ruler.p = seen - X_world_ruler.R * in_ruler;
  return ParametersOf(X_world_ruler);
}

std::array<double, 3> RulerResidual(const Kinematics& model, const RulerPlacement& placement,
                                    const RulerObservation& observation, const Frame<double>& X_world_ruler) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Vec3<double> predicted;
  if (!RulerOffset(model.Tool(observation.q.data()), X_world_ruler, observation.graduation * placement.pitch_m,
                   &predicted)) {
    return {nan, nan, nan};
  }
  return {observation.offset_m[0] - predicted[0], observation.offset_m[1] - predicted[1],
          observation.offset_m[2] - predicted[2]};
}

RigidTransformParameters FitRulerPose(const Kinematics& model, const Campaign& campaign, int placement,
                                      const RigidTransformParameters& start) {
  std::vector<const RulerObservation*> images;
  for (const RulerObservation& o : campaign.ruler) {
    if (o.placement == placement) images.push_back(&o);
  }
  Frame<double> X = FrameOf(start);
  Eigen::VectorXd r, r_plus, r_minus;
  if (images.empty() || !Residuals(model, campaign, images, X, &r)) return start;
  double damping = kFirstDamping;
  for (int iteration = 0; iteration < kMaxIterations && damping < kMaxDamping; ++iteration) {
    Eigen::MatrixXd J(r.size(), 6);
    for (int c = 0; c < 6; ++c) {
      Eigen::Matrix<double, 6, 1> delta = Eigen::Matrix<double, 6, 1>::Zero();
      delta[c] = kStep;
      const bool plus = Residuals(model, campaign, images, Moved(X, delta), &r_plus);
      delta[c] = -kStep;
      const bool minus = Residuals(model, campaign, images, Moved(X, delta), &r_minus);
      if (!plus || !minus) return ParametersOf(X);
      J.col(c) = (r_plus - r_minus) / (2.0 * kStep);
    }
    const Eigen::Matrix<double, 6, 6> JtJ = J.transpose() * J;
    const Eigen::Matrix<double, 6, 1> Jtr = J.transpose() * r;
    const double floor = kDampingFloor * JtJ.diagonal().maxCoeff();
    // Retry with more damping until a step lowers the sum of squares (or the damping says there is none).
    bool improved = false;
    Eigen::Matrix<double, 6, 1> step = Eigen::Matrix<double, 6, 1>::Zero();
    while (!improved && damping < kMaxDamping) {
      Eigen::Matrix<double, 6, 6> A = JtJ;
      for (int c = 0; c < 6; ++c) A(c, c) += damping * JtJ(c, c) + floor;
      step = -A.ldlt().solve(Jtr);
      const Frame<double> next = Moved(X, step);
      Eigen::VectorXd r_next;
      if (Residuals(model, campaign, images, next, &r_next) && r_next.squaredNorm() < r.squaredNorm()) {
        X = next;
        r = r_next;
        improved = true;
        damping = std::max(damping / 10.0, kFirstDamping);
      } else {
        damping *= 10.0;
      }
    }
    if (!improved || step.norm() < kConverged) break;
  }
  return ParametersOf(X);
}

}  // namespace rmc::report

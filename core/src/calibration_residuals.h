// Residuals of the measurements, as Ceres cost functors over the free geometry values and the nuisance blocks.
// Each one composes the templated forward kinematics with a measurement model; Ceres differentiates them with Jets.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include <ceres/rotation.h>

#include "rmc/core/forward_kinematics.h"
#include "rmc/core/inverse_kinematics.h"
#include "rmc/core/parameters.h"
#include "rmc/core/ruler_model.h"

namespace rmc::internal {

// The full geometry vector from its constant values and the free block the solver moves.
struct GeometryAssembler {
  ChainLayout layout;
  std::vector<double> constants;  // the whole geometry vector; free entries are overwritten
  std::vector<int> free_indices;  // positions of the free block's values in the geometry vector

  template <typename T>
  void Assemble(const T* free_values, T* geometry) const {
    for (size_t i = 0; i < constants.size(); ++i) geometry[i] = T(constants[i]);
    for (size_t k = 0; k < free_indices.size(); ++k) geometry[free_indices[k]] = free_values[k];
  }

  template <typename T>
  Frame<T> Tool(const T* free_values, const JointVector& q) const {
    std::array<T, kMaxGeometrySize> geometry;
    Assemble(free_values, geometry.data());
    const PreparedChain<T> chain = PrepareChain<T>(layout, geometry.data(), /*keep_all=*/true);
    std::array<T, 6> q_t;
    for (int i = 0; i < 6; ++i) q_t[i] = T(q[i]);
    return ToolPose(chain, q_t.data());
  }
};

// One image of a ruler placement:
//   r = W (offset(FK(g, q), X_world_ruler, graduation) - measured)
// with W the inverse Cholesky factor of the measurement's covariance (measurement noise and joint repeatability).
// Parameter blocks: free geometry values; the ruler pose as a small rotation (roll, pitch, yaw about the ruler's own
// axes, rad) applied to a fixed first estimate R0 of its orientation, then its position (m):
//   R_world_ruler = R0 Rz(yaw) Ry(pitch) Rx(roll)
// Corrections stay small, so the three angles are far from their singularity, and each one can be held fixed on its
// own (ceres::SubsetManifold) when the data cannot see it.
class RulerResidual {
 public:
  RulerResidual(std::shared_ptr<const GeometryAssembler> assembler, const JointVector& q,
                double graduation_position_m, const Vec3<double>& measured, const Mat3<double>& whitening,
                const Mat3<double>& ruler_orientation_estimate)
      : assembler_(std::move(assembler)),
        q_(q),
        R0_(ruler_orientation_estimate),
        graduation_position_m_(graduation_position_m),
        measured_(measured),
        whitening_(whitening) {}

  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const {
    const Frame<T> X_world_camera = assembler_->Tool(parameters[0], q_);
    Frame<T> X_world_ruler;
    X_world_ruler.R = R0_.cast<T>();
    X_world_ruler.RotateLocal(Axis::kZ, MakeCosSin(parameters[1][2]));
    X_world_ruler.RotateLocal(Axis::kY, MakeCosSin(parameters[1][1]));
    X_world_ruler.RotateLocal(Axis::kX, MakeCosSin(parameters[1][0]));
    for (int r = 0; r < 3; ++r) X_world_ruler.p[r] = parameters[1][3 + r];
    Vec3<T> offset;
    // A step that turns the camera away from the ruler is rejected, and the minimiser takes a shorter one.
    if (!RulerOffset(X_world_camera, X_world_ruler, graduation_position_m_, &offset)) return false;
    const Vec3<T> error = offset - measured_.cast<T>();
    const Vec3<T> whitened = whitening_.cast<T>() * error;
    for (int r = 0; r < 3; ++r) residuals[r] = whitened[r];
    return true;
  }

 private:
  const std::shared_ptr<const GeometryAssembler> assembler_;
  const JointVector q_;
  const Mat3<double> R0_;
  const double graduation_position_m_;
  const Vec3<double> measured_;
  const Mat3<double> whitening_;
};

// One absolute measurement of the tool: position (3 residuals), and orientation (3 more) when measured:
//   r = W [p_fk - p_measured;  log(R_fk R_measured^T)]
class AbsoluteResidual {
 public:
  AbsoluteResidual(std::shared_ptr<const GeometryAssembler> assembler, const JointVector& q,
                   const Vec3<double>& position, bool has_orientation, const Mat3<double>& rotation,
                   const Eigen::MatrixXd& whitening)
      : assembler_(std::move(assembler)),
        q_(q),
        position_(position),
        has_orientation_(has_orientation),
        rotation_(rotation),
        whitening_(whitening) {}

  int num_residuals() const { return has_orientation_ ? 6 : 3; }

  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const {
    const Frame<T> X = assembler_->Tool(parameters[0], q_);
    T error[6];
    for (int r = 0; r < 3; ++r) error[r] = X.p[r] - T(position_[r]);
    if (has_orientation_) {
      const Mat3<T> D = X.R * rotation_.transpose().cast<T>();
      T angle_axis[3];
      ceres::RotationMatrixToAngleAxis(D.data(), angle_axis);  // Eigen's storage is column-major, as Ceres wants
      for (int r = 0; r < 3; ++r) error[3 + r] = angle_axis[r];
    }
    const int n = num_residuals();
    for (int r = 0; r < n; ++r) {
      residuals[r] = T(0.0);
      for (int c = 0; c < n; ++c) residuals[r] += T(whitening_(r, c)) * error[c];
    }
    return true;
  }

 private:
  const std::shared_ptr<const GeometryAssembler> assembler_;
  const JointVector q_;
  const Vec3<double> position_;
  const bool has_orientation_;
  const Mat3<double> rotation_;
  const Eigen::MatrixXd whitening_;
};

}  // namespace rmc::internal

// Jacobians of the tool pose: with respect to the joint angles (geometric Jacobian) and with respect to the
// geometry values (the identification Jacobian of the paper's equations 4-9).
//
// Rows are [dp; dphi] in the world frame: dp the change of the tool origin, dphi the small rotation with
// R(g + dg) = (I + [dphi]x) R(g). Position-only Jacobians are the first three rows.
//
// The closed form walks the elementary motions of the chain (forward_kinematics.h): a rotation of angle t about
// the world axis u through the point o moves the tool origin p by u x (p - o) dt and turns it by u dt; a
// translation along u moves it by u dt. The joint axes give the geometric Jacobian, every geometry value gives
// one column of the identification Jacobian. The automatic-differentiation form differentiates the templated
// forward kinematics with ceres::Jet and serves as the independent check (and for residuals in the solvers).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "rmc/core/forward_kinematics.h"
#include "rmc/core/robot_model.h"

namespace rmc {

enum class MeasuredQuantity {
  kPosition,  // 3 rows: the tool origin
  kPose,      // 6 rows: tool origin and orientation
};

inline int RowsOf(MeasuredQuantity quantity) { return quantity == MeasuredQuantity::kPosition ? 3 : 6; }

// Geometric Jacobian of the tool frame, 6 x n, the twist [v; w] of the tool origin per unit joint rate.
Eigen::MatrixXd GeometricJacobian(const Kinematics& kinematics, const double* q);

// Closed-form identification Jacobian of one robot, prepared once. Columns follow `indices` (positions in the
// geometry vector of parameters.h, for example ModelParameterIndices(model)).
class IdentificationJacobian {
 public:
  IdentificationJacobian(const RobotModel& model, std::vector<int> indices);

  int num_columns() const { return static_cast<int>(indices_.size()); }
  const std::vector<int>& indices() const { return indices_; }

  // jacobian is resized to RowsOf(quantity) x num_columns(); q has num_joints angles (rad).
  void Compute(const double* q, MeasuredQuantity quantity, Eigen::MatrixXd* jacobian) const;

 private:
  PreparedChain<double> chain_;
  std::vector<int> indices_;
};

// The same by automatic differentiation of the templated forward kinematics (independent of the closed form).
Eigen::MatrixXd IdentificationJacobianAutoDiff(const RobotModel& model, const double* q,
                                               const std::vector<int>& indices, MeasuredQuantity quantity);

}  // namespace rmc

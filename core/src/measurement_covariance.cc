#include "measurement_covariance.h"

#include <Eigen/Cholesky>

#include "rmc/core/jacobian.h"
#include "rmc/core/ruler_model.h"

namespace rmc::internal {

namespace {

double SigmaOrDefault(double sigma) { return sigma > 0.0 ? sigma : kDefaultSigmaWhenZero; }

Eigen::MatrixXd InverseCholesky(const Eigen::MatrixXd& covariance) {
  const Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  const Eigen::MatrixXd L = llt.matrixL();
  return L.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(covariance.rows(), covariance.cols()));
}

}  // namespace

Mat3<double> RulerWhitening(const Kinematics& kinematics, const RulerObservation& observation,
                            const Frame<double>& X_world_ruler, double graduation_position_m, const NoiseModel& noise) {
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  covariance(0, 0) = covariance(1, 1) = std::pow(SigmaOrDefault(noise.offset_xy_m), 2);
  covariance(2, 2) = std::pow(SigmaOrDefault(noise.offset_z_m), 2);
  if (noise.joint_repeatability_rad > 0.0) {
    // d(offset)/dq by central differences: the offset is smooth and this runs once per measurement.
    constexpr double kStep = 1e-7;  // rad
    Eigen::Matrix<double, 3, 6> J;
    for (int j = 0; j < 6; ++j) {
      JointVector plus = observation.q, minus = observation.q;
      plus[j] += kStep;
      minus[j] -= kStep;
      Vec3<double> a, b;
      const bool ok = RulerOffset(kinematics.Tool(plus.data()), X_world_ruler, graduation_position_m, &a) &&
                      RulerOffset(kinematics.Tool(minus.data()), X_world_ruler, graduation_position_m, &b);
      J.col(j) = ok ? Vec3<double>((a - b) / (2 * kStep)) : Vec3<double>::Zero();
    }
    covariance += std::pow(noise.joint_repeatability_rad, 2) * J * J.transpose();
  }
  return InverseCholesky(covariance);
}

Eigen::MatrixXd AbsoluteWhitening(const Kinematics& kinematics, const AbsoluteObservation& observation,
                                  const NoiseModel& noise) {
  const int n = observation.has_orientation ? 6 : 3;
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(n, n);
  for (int r = 0; r < 3; ++r) covariance(r, r) = std::pow(SigmaOrDefault(noise.absolute_position_m), 2);
  for (int r = 3; r < n; ++r) covariance(r, r) = std::pow(SigmaOrDefault(noise.absolute_orientation_rad), 2);
  if (noise.joint_repeatability_rad > 0.0) {
    const Eigen::MatrixXd J = GeometricJacobian(kinematics, observation.q.data()).topRows(n);
    covariance += std::pow(noise.joint_repeatability_rad, 2) * J * J.transpose();
  }
  return InverseCholesky(covariance);
}

}  // namespace rmc::internal

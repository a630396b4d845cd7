#include "rmc/core/predicted_accuracy.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include "rmc/core/campaign_simulation.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/jacobian.h"
#include "rmc/core/parameters.h"

namespace rmc {

namespace {

// The pseudo-inverse of A from the SVD of its column-scaled form (units of metres and radians side by side, condition
// numbers of 1e10): what least squares, or MAP with the prior rows appended, does with the data.
Eigen::MatrixXd ScaledPseudoInverse(const Eigen::MatrixXd& A) {
  Eigen::VectorXd scale(A.cols());
  Eigen::MatrixXd scaled = A;
  for (Eigen::Index c = 0; c < A.cols(); ++c) {
    const double norm = A.col(c).norm();
    scale[c] = norm > 0.0 ? 1.0 / norm : 0.0;
    scaled.col(c) *= scale[c];
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  Eigen::VectorXd inverse = Eigen::VectorXd::Zero(s.size());
  for (Eigen::Index k = 0; k < s.size(); ++k) {
    if (s[k] > 1e-10 * s[0]) inverse[k] = 1.0 / s[k];
  }
  return scale.asDiagonal() * svd.matrixV() * inverse.asDiagonal() * svd.matrixU().transpose();
}

}  // namespace

Eigen::VectorXd PriorSigmas(const RobotModel& model, const std::vector<int>& candidates) {
  const std::vector<ParameterInfo> info = DescribeGeometry(model);
  Eigen::VectorXd sigma(static_cast<Eigen::Index>(candidates.size()));
  for (size_t k = 0; k < candidates.size(); ++k) {
    sigma[static_cast<Eigen::Index>(k)] = info[static_cast<size_t>(candidates[k])].unit == ParameterUnit::kMetre
                                              ? model.tolerances.length_m
                                              : model.tolerances.angle_rad;
  }
  return sigma;
}

Eigen::MatrixXd RegroupedPriorCovariance(const std::vector<int>& estimated, const Eigen::VectorXd& prior_sigma,
                                         const std::vector<std::pair<int, std::vector<std::pair<int, double>>>>&
                                             regroupings) {
  const Eigen::Index e = static_cast<Eigen::Index>(estimated.size());
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(e, prior_sigma.size());
  for (Eigen::Index k = 0; k < e; ++k) T(k, estimated[static_cast<size_t>(k)]) = 1.0;
  for (const auto& [held, absorbed_into] : regroupings) {
    for (const auto& [kept, coefficient] : absorbed_into) {
      const auto at = std::find(estimated.begin(), estimated.end(), kept);
      if (at != estimated.end()) T(at - estimated.begin(), held) += coefficient;
    }
  }
  return T * prior_sigma.array().square().matrix().asDiagonal() * T.transpose();
}

Eigen::MatrixXd EstimationErrorCovariance(const Eigen::MatrixXd& R, const std::vector<int>& estimated,
                                          const Eigen::VectorXd& prior_sigma,
                                          const Eigen::MatrixXd& estimate_prior_information,
                                          double noise_variance_scale) {
  const Eigen::Index c = R.cols();
  if (prior_sigma.size() != c) throw std::invalid_argument("EstimationErrorCovariance: one prior sigma per column");
  const Eigen::Index e = static_cast<Eigen::Index>(estimated.size());
  const Eigen::Index m = R.rows();
  const bool map = estimate_prior_information.size() > 0;
  if (map && (estimate_prior_information.rows() != e || estimate_prior_information.cols() != e)) {
    throw std::invalid_argument("EstimationErrorCovariance: the prior information must be over the estimated columns");
  }
  // The estimator's gain on the data: delta_E = K z, K the first m columns of the pseudo-inverse of [R_E; U], U^T U
  // the prior's information.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m + (map ? e : 0), e);
  for (Eigen::Index k = 0; k < e; ++k) A.block(0, k, m, 1) = R.col(estimated[static_cast<size_t>(k)]);
  if (map) {
    const Eigen::LLT<Eigen::MatrixXd> llt(estimate_prior_information);
    A.bottomRows(e) = llt.matrixU();
  }
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(c, m);  // rows of the held parameters stay 0: they do not move
  if (e > 0) {
    const Eigen::MatrixXd gain = ScaledPseudoInverse(A).leftCols(m);
    for (Eigen::Index k = 0; k < e; ++k) K.row(estimated[static_cast<size_t>(k)]) = gain.row(k);
  }
  // e = M delta + K n with M = K R - I: an estimated parameter takes what the data say (truth, the effect of the
  // held parameters it absorbs, noise, and, with the prior, its shrinkage towards nominal); a held one is off by
  // its whole true deviation.
  const Eigen::MatrixXd M = K * R - Eigen::MatrixXd::Identity(c, c);
  const Eigen::MatrixXd prior = prior_sigma.array().square().matrix().asDiagonal();
  return M * prior * M.transpose() + noise_variance_scale * K * K.transpose();
}

std::vector<JointVector> WorkFrameConfigurations(const Campaign& campaign) {
  std::vector<JointVector> out;
  for (const RulerObservation& o : campaign.ruler) {
    if (o.step == 0) out.push_back(o.q);
  }
  if (out.size() < 3) out.clear();
  return out;
}

PredictedAccuracy PredictAccuracy(const RobotModel& nominal, const std::vector<int>& candidates,
                                  const Eigen::MatrixXd& error_covariance, const std::vector<JointVector>& frame_in,
                                  int configurations, uint64_t seed) {
  const Eigen::Index c = static_cast<Eigen::Index>(candidates.size());
  if (error_covariance.rows() != c || error_covariance.cols() != c) {
    throw std::invalid_argument("PredictAccuracy: the covariance must be over the candidates");
  }
  if (configurations < 1) throw std::invalid_argument("PredictAccuracy: at least one configuration");
  const std::vector<JointVector> random = RandomConfigurations(nominal, configurations, seed);
  std::vector<JointVector> frame = frame_in;
  if (frame.empty()) frame.assign(random.begin(), random.begin() + std::min<size_t>(10, random.size()));
  const IdentificationJacobian jacobian(nominal, candidates);
  const Kinematics kinematics(nominal);

  // Linearised, the taught work frame moves the model by the small rigid motion (t, w) that best fits the position
  // errors at the taught configurations, e_f = J_f e ~ t + w x p_f: (t, w) = G_F^+ J_F e with G(p) = [I, -[p]x].
  auto rigid_rows = [&](const JointVector& q) {
    const Vec3<double> p = kinematics.Tool(q.data()).p;
    Eigen::Matrix<double, 3, 6> G;
    G.leftCols<3>().setIdentity();
    G.rightCols<3>() << 0.0, p.z(), -p.y(), -p.z(), 0.0, p.x(), p.y(), -p.x(), 0.0;
    return G;
  };
  const Eigen::Index f = static_cast<Eigen::Index>(frame.size());
  Eigen::MatrixXd G_F(3 * f, 6), J_F(3 * f, c);
  Eigen::MatrixXd J;
  for (Eigen::Index k = 0; k < f; ++k) {
    G_F.middleRows<3>(3 * k) = rigid_rows(frame[static_cast<size_t>(k)]);
    jacobian.Compute(frame[static_cast<size_t>(k)].data(), MeasuredQuantity::kPosition, &J);
    J_F.middleRows(3 * k, 3) = J;
  }
  const Eigen::MatrixXd frame_fit = G_F.completeOrthogonalDecomposition().pseudoInverse() * J_F;  // 6 x c

  const Eigen::MatrixXd prior = Eigen::MatrixXd(PriorSigmas(nominal, candidates).array().square().matrix().asDiagonal());
  double sum_nominal = 0.0, sum_calibrated = 0.0, max_nominal = 0.0, max_calibrated = 0.0;
  for (const JointVector& q : random) {
    jacobian.Compute(q.data(), MeasuredQuantity::kPosition, &J);
    const Eigen::MatrixXd A = J - rigid_rows(q) * frame_fit;
    const double nominal_variance = (A * prior * A.transpose()).trace();
    const double calibrated_variance = std::max(0.0, (A * error_covariance * A.transpose()).trace());
    sum_nominal += nominal_variance;
    sum_calibrated += calibrated_variance;
    max_nominal = std::max(max_nominal, nominal_variance);
    max_calibrated = std::max(max_calibrated, calibrated_variance);
  }
  PredictedAccuracy out;
  out.configurations = configurations;
  out.nominal = {std::sqrt(sum_nominal / configurations), std::sqrt(max_nominal)};
  out.calibrated = {std::sqrt(sum_calibrated / configurations), std::sqrt(max_calibrated)};
  out.valid = std::isfinite(out.calibrated.rms_m) && std::isfinite(out.nominal.rms_m);
  return out;
}

}  // namespace rmc

#include "rmc/core/experiment_design.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "rmc/core/ceres_calibration.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/jacobian.h"
#include "rmc/core/parameters.h"

namespace rmc {

namespace {

// M = (1/n) sum_q J_q^T P J_q: the validation error's sensitivity to the parameters, with the rigid motion of the
// whole set of tool positions (3 translations, 3 small rotations about the base origin) projected out.
Eigen::MatrixXd AccuracyMatrix(const RobotModel& nominal, const std::vector<int>& indices, int configurations,
                               uint64_t seed) {
  const std::vector<JointVector> qs = RandomConfigurations(nominal, configurations, seed);
  const int n = static_cast<int>(qs.size());
  const IdentificationJacobian identification(nominal, indices);
  const Kinematics kinematics(nominal);
  Eigen::MatrixXd J(3 * n, static_cast<int>(indices.size()));
  Eigen::MatrixXd rigid = Eigen::MatrixXd::Zero(3 * n, 6);
  Eigen::MatrixXd block;
  for (int k = 0; k < n; ++k) {
    identification.Compute(qs[k].data(), MeasuredQuantity::kPosition, &block);
    J.middleRows(3 * k, 3) = block;
    const Vec3<double> p = kinematics.Tool(qs[k].data()).p;
    rigid.block(3 * k, 0, 3, 3).setIdentity();
    // d(w x p)/dw = -[p]x
    rigid.block(3 * k, 3, 3, 3) << 0.0, p.z(), -p.y(), -p.z(), 0.0, p.x(), p.y(), -p.x(), 0.0;
  }
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(rigid);
  const Eigen::MatrixXd basis = qr.householderQ() * Eigen::MatrixXd::Identity(3 * n, 6);
  const Eigen::MatrixXd projected = J - basis * (basis.transpose() * J);
  return projected.transpose() * projected / n;
}

double Objective(const DesignFigures& figures, DesignObjective objective) {
  return objective == DesignObjective::kDOptimality ? figures.d_optimality : -figures.predicted_rms_m;
}

}  // namespace

DesignEvaluator::DesignEvaluator(const RobotModel& nominal, const DesignOptions& options)
    : nominal_(nominal), options_(options) {
  std::string error;
  if (!options.calibration.IsValid(&error)) throw std::invalid_argument("DesignEvaluator: " + error);
  if (!(options.joint_limit_margin_rad >= 0.0)) throw std::invalid_argument("DesignEvaluator: negative joint margin");
  if (options.validation_configurations < 1) {
    throw std::invalid_argument("DesignEvaluator: at least one validation configuration");
  }
  indices_ = CandidateParameterIndices(nominal, options.calibration.free_parameters, &error);
  if (indices_.empty()) throw std::invalid_argument("DesignEvaluator: " + (error.empty() ? "no parameters" : error));
  const std::vector<ParameterInfo> info = DescribeGeometry(nominal);
  plausible_.resize(static_cast<int>(indices_.size()));
  for (size_t k = 0; k < indices_.size(); ++k) {
    const ParameterInfo& p = info[indices_[k]];
    names_.push_back(p.name);
    units_.push_back(p.unit);
    plausible_[static_cast<int>(k)] = p.unit == ParameterUnit::kMetre ? options.calibration.plausible_length_deviation_m
                                                                     : options.calibration.plausible_angle_deviation_rad;
  }
  accuracy_ = AccuracyMatrix(nominal, indices_, options.validation_configurations, options.validation_seed);
}

CandidateInformation DesignEvaluator::Evaluate(const RulerPlacement& placement) const {
  CandidateInformation out;
  out.placement = placement;
  SimulationOptions simulation = options_.simulation;
  simulation.placement_position_error_m = 0.0;
  simulation.placement_angle_error_rad = 0.0;
  // The joint angles the controller would command are what matter; measured values only seed the ruler's first
  // estimate, so they are simulated without noise (the noise model still whitens the residuals).
  NoiseModel noiseless = simulation.noise;
  noiseless.offset_xy_m = 0.0;
  noiseless.offset_z_m = 0.0;
  noiseless.joint_repeatability_rad = 0.0;
  simulation.noise = noiseless;
  RobotModel narrowed = nominal_;
  for (JointLimit& limits : narrowed.joint_limits) {
    limits.lower += options_.joint_limit_margin_rad;
    limits.upper -= options_.joint_limit_margin_rad;
  }
  SimulatedCampaign simulated;
  try {
    simulated = SimulateRulerCampaign(narrowed, narrowed, {placement}, simulation);
  } catch (const std::runtime_error& e) {
    out.problem = e.what();
    return out;
  }
  // Every move within the per-joint step the daemon allows (the images are in the order the robot takes them).
  const std::vector<RulerObservation>& images = simulated.campaign.ruler;
  for (size_t k = 1; k < images.size(); ++k) {
    for (size_t j = 0; j < 6; ++j) {
      const double change = std::abs(images[k].q[j] - images[k - 1].q[j]);
      if (change > options_.max_joint_step_rad[j]) {
        out.problem = "image " + std::to_string(k) + ": joint " + std::to_string(j + 1) + " would move by " +
                      std::to_string(change) + " rad, more than max_joint_step_rad " +
                      std::to_string(options_.max_joint_step_rad[j]) + " (a wrist unwinding at its limit)";
        return out;
      }
    }
  }
  simulated.campaign.noise = options_.simulation.noise;
  const Eigen::MatrixXd factor =
      ProjectedInformationFactor(nominal_, simulated.campaign, indices_, options_.calibration);
  out.information = factor.transpose() * factor;
  out.images = static_cast<int>(simulated.campaign.ruler.size());
  out.feasible = true;
  return out;
}

DesignFigures DesignEvaluator::Figures(const Eigen::MatrixXd& information) const {
  const int n = static_cast<int>(indices_.size());
  if (information.rows() != n || information.cols() != n) {
    throw std::invalid_argument("DesignEvaluator::Figures: information matrix of the wrong size");
  }
  const Eigen::MatrixXd scaled = plausible_.asDiagonal() * information * plausible_.asDiagonal();
  const Eigen::MatrixXd regularised = scaled + Eigen::MatrixXd::Identity(n, n);
  const Eigen::LLT<Eigen::MatrixXd> llt(regularised);
  DesignFigures figures;
  // Rank from the scaled information's eigenvalues. They carry rounding of about 1e-16 of the largest, so the
  // observability analysis' cut-off on singular values (1e-10, i.e. 1e-20 on eigenvalues) cannot be resolved
  // here: directions with singular values below 1e-6 of the largest (eigenvalues below 1e-12) count as unseen.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(scaled, Eigen::EigenvaluesOnly);
  const double largest = eigen.eigenvalues().maxCoeff();
  for (int k = 0; k < n; ++k) figures.rank += largest > 0.0 && eigen.eigenvalues()[k] > 1e-12 * largest ? 1 : 0;
  const Eigen::MatrixXd L = llt.matrixL();
  figures.d_optimality = 2.0 * L.diagonal().array().log().sum() / n;
  const Eigen::MatrixXd covariance =
      plausible_.asDiagonal() * llt.solve(Eigen::MatrixXd::Identity(n, n)) * plausible_.asDiagonal();
  figures.predicted_sigma = covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  figures.predicted_rms_m = std::sqrt(std::max(0.0, (accuracy_ * covariance).trace()));
  return figures;
}

PlacementChoice ChoosePlacements(const DesignEvaluator& evaluator, const std::vector<CandidateInformation>& candidates,
                                 int count, DesignObjective objective, const std::vector<int>& required) {
  if (count < 1) throw std::invalid_argument("ChoosePlacements: count must be at least 1");
  const int n = static_cast<int>(evaluator.parameter_indices().size());
  Eigen::MatrixXd information = Eigen::MatrixXd::Zero(n, n);
  std::vector<bool> used(candidates.size(), false);
  PlacementChoice choice;
  auto take = [&](int k) {
    used[k] = true;
    information += candidates[k].information;
    choice.chosen.push_back(k);
    choice.figures.push_back(evaluator.Figures(information));
  };
  for (int k : required) {
    if (k < 0 || k >= static_cast<int>(candidates.size()) || !candidates[k].feasible || used[k]) {
      throw std::invalid_argument("ChoosePlacements: required candidate " + std::to_string(k) +
                                  " is out of range, infeasible or given twice");
    }
    take(k);
  }
  while (static_cast<int>(choice.chosen.size()) < count) {
    int best = -1;
    double best_value = -std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < candidates.size(); ++k) {
      if (used[k] || !candidates[k].feasible) continue;
      const double value = Objective(evaluator.Figures(information + candidates[k].information), objective);
      if (value > best_value) {
        best_value = value;
        best = static_cast<int>(k);
      }
    }
    if (best < 0) break;
    take(best);
  }
  return choice;
}

}  // namespace rmc

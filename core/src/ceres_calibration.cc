#include "rmc/core/ceres_calibration.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include <ceres/ceres.h>
#include <ceres/normal_prior.h>
#include <ceres/rotation.h>
#include <Eigen/Cholesky>
#include <Eigen/QR>

#include "calibration_residuals.h"
#include "measurement_covariance.h"
#include "nuisance_analysis.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/predicted_accuracy.h"
#include "rmc/core/rigid_transform.h"

namespace rmc {

namespace {

using internal::GeometryAssembler;

// A ruler coordinate whose scaled column has less than this fraction of the others' weight (after pivoting) is
// not seen by the data. Looser than the geometry's cut-off: a ruler coordinate only matters to the robot's
// parameters through what it absorbs, and a nearly unobservable one makes the normal equations singular.
constexpr double kNuisanceRelativeCutoff = 1e-8;

// Jets of this many derivatives at a time (ceres::DynamicAutoDiffCostFunction's stride): measured fastest here
// (docs/performance.md); wider Jets were slower per derivative with GCC 12.
constexpr int kJetStride = 4;

// The nuisance block of one ruler placement: a small rotation (roll, pitch, yaw, rad) from the first estimate R0 of
// the ruler's orientation, then its position (m). One block, so that the blocks of different placements never share
// a residual and the Schur complement can eliminate them.
struct RulerBlocks {
  Mat3<double> R0 = Mat3<double>::Identity();
  std::array<double, 6> pose{};
  // Tangent coordinates (0-2 rotation, 3-5 position) held at their first estimate because no image sees them.
  std::vector<int> fixed;
  // Coordinates the data determine worse than the ruler's placement on the table is known: a normal prior centred
  // on the first estimate (the nominal orientation, the position from the reference image) with the plausible
  // placement error as sigma keeps them where the table puts them. Holding them there instead would bias the
  // geometry by whatever little the data do see of them; leaving them free lets them wander along directions the
  // data hardly see.
  std::vector<int> prior;
};

const char* const kRulerCoordinateNames[6] = {"roll about its length", "pitch about its width", "yaw about its normal",
                                              "position x", "position y", "position z"};

// First guess of a ruler's pose: its nominal orientation on the table, and its origin placed where the nominal
// kinematics put graduation 0 given the reference image's offset.
RulerBlocks InitialRulerPose(const RulerPlacement& placement, const RulerObservation& reference,
                             const Kinematics& nominal) {
  const Frame<double> X_world_camera = nominal.Tool(reference.q.data());
  RulerBlocks blocks;
  blocks.R0 = FrameOf(placement.nominal_pose).R;
  const Vec3<double> pierce = X_world_camera.p + reference.offset_m[2] * X_world_camera.R.col(2);
  const double along = reference.offset_m[0] + reference.graduation * placement.pitch_m;
  const Vec3<double> origin = pierce - along * blocks.R0.col(0) - reference.offset_m[1] * blocks.R0.col(1);
  for (int r = 0; r < 3; ++r) blocks.pose[3 + r] = origin[r];
  return blocks;
}

Frame<double> RulerFrame(const RulerBlocks& blocks) {
  Frame<double> X;
  X.R = blocks.R0;
  X.RotateLocal(Axis::kZ, MakeCosSin(blocks.pose[2]));
  X.RotateLocal(Axis::kY, MakeCosSin(blocks.pose[1]));
  X.RotateLocal(Axis::kX, MakeCosSin(blocks.pose[0]));
  for (int r = 0; r < 3; ++r) X.p[r] = blocks.pose[3 + r];
  return X;
}

ceres::LossFunction* MakeLoss(const CalibrationOptions& options) {
  if (options.robust_loss == "huber") return new ceres::HuberLoss(options.robust_loss_scale);
  if (options.robust_loss == "cauchy") return new ceres::CauchyLoss(options.robust_loss_scale);
  return nullptr;
}

class ProgressCallback : public ceres::IterationCallback {
 public:
  explicit ProgressCallback(std::function<void(int, double)> progress) : progress_(std::move(progress)) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    if (progress_) progress_(summary.iteration, summary.cost);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  std::function<void(int, double)> progress_;
};

// One least-squares problem over a given set of free geometry values. Owns its parameter blocks.
class CalibrationProblem {
 public:
  // geometry_prior_root: A with A^T A the inverse prior covariance of the free values (MAP), or empty for none.
  CalibrationProblem(const RobotModel& nominal, const Campaign& campaign, const std::vector<int>& free_indices,
                     const std::vector<RulerBlocks>& rulers, const CalibrationOptions& options,
                     const Eigen::MatrixXd& geometry_prior_root = Eigen::MatrixXd())
      : free_indices_(free_indices), rulers_(rulers) {
    auto assembler = std::make_shared<GeometryAssembler>();
    assembler->layout = LayoutOf(nominal);
    assembler->constants = PackGeometry(nominal);
    assembler->free_indices = free_indices;
    for (int index : free_indices) free_values_.push_back(assembler->constants[index]);
    const Kinematics kinematics(nominal);

    problem_ = std::make_unique<ceres::Problem>();
    if (!free_values_.empty()) problem_->AddParameterBlock(free_values_.data(), static_cast<int>(free_values_.size()));
    for (RulerBlocks& blocks : rulers_) {
      std::vector<int> fixed = blocks.fixed;
      if (!options.estimate_ruler_position) fixed.insert(fixed.end(), {3, 4, 5});
      std::sort(fixed.begin(), fixed.end());
      fixed.erase(std::unique(fixed.begin(), fixed.end()), fixed.end());
      problem_->AddParameterBlock(blocks.pose.data(), 6,
                                  fixed.empty() ? nullptr : new ceres::SubsetManifold(6, fixed));
    }
    for (const RulerObservation& observation : campaign.ruler) {
      const RulerPlacement& placement = campaign.placements[observation.placement];
      RulerBlocks& blocks = rulers_[observation.placement];
      const double graduation_position = observation.graduation * placement.pitch_m;
      const Mat3<double> whitening =
          internal::RulerWhitening(kinematics, observation, RulerFrame(blocks), graduation_position, campaign.noise);
      auto* cost = new ceres::DynamicAutoDiffCostFunction<internal::RulerResidual, kJetStride>(
          new internal::RulerResidual(assembler, observation.q, graduation_position,
                                      Vec3<double>(observation.offset_m[0], observation.offset_m[1],
                                                   observation.offset_m[2]),
                                      whitening, blocks.R0));
      cost->AddParameterBlock(static_cast<int>(free_values_.size()));
      cost->AddParameterBlock(6);
      cost->SetNumResiduals(3);
      problem_->AddResidualBlock(cost, MakeLoss(options), {free_values_.data(), blocks.pose.data()});
      num_residuals_ += 3;
    }
    for (const AbsoluteObservation& observation : campaign.absolute) {
      const Vec3<double> rpy(observation.rpy_rad[0], observation.rpy_rad[1], observation.rpy_rad[2]);
      RigidTransformParameters t;
      t.roll = rpy.x();
      t.pitch = rpy.y();
      t.yaw = rpy.z();
      auto* functor = new internal::AbsoluteResidual(
          assembler, observation.q,
          Vec3<double>(observation.position_m[0], observation.position_m[1], observation.position_m[2]),
          observation.has_orientation, FrameOf(t).R, internal::AbsoluteWhitening(kinematics, observation, campaign.noise));
      const int rows = functor->num_residuals();
      auto* cost = new ceres::DynamicAutoDiffCostFunction<internal::AbsoluteResidual, kJetStride>(functor);
      cost->AddParameterBlock(static_cast<int>(free_values_.size()));
      cost->SetNumResiduals(rows);
      problem_->AddResidualBlock(cost, MakeLoss(options), {free_values_.data()});
      num_residuals_ += rows;
    }
    // Priors last, so that the first num_residuals() residuals are the measurements'.
    for (RulerBlocks& blocks : rulers_) {
      if (blocks.prior.empty()) continue;
      ceres::Matrix A = ceres::Matrix::Zero(static_cast<int>(blocks.prior.size()), 6);
      ceres::Vector b(6);
      for (int c = 0; c < 6; ++c) b[c] = blocks.pose[c];
      for (size_t k = 0; k < blocks.prior.size(); ++k) {
        const int c = blocks.prior[k];
        A(static_cast<int>(k), c) =
            1.0 / (c < 3 ? options.plausible_ruler_angle_error_rad : options.plausible_ruler_position_error_m);
      }
      problem_->AddResidualBlock(new ceres::NormalPrior(A, b), nullptr, blocks.pose.data());
      num_prior_residuals_ += static_cast<int>(blocks.prior.size());
    }
    // The manufacturing tolerances as a prior on the free geometry (MAP), centred on the nominal values.
    if (geometry_prior_root.size() > 0 && !free_values_.empty()) {
      const int n = static_cast<int>(free_values_.size());
      ceres::Vector b(n);
      for (int k = 0; k < n; ++k) b[k] = free_values_[static_cast<size_t>(k)];
      problem_->AddResidualBlock(new ceres::NormalPrior(geometry_prior_root, b), nullptr, free_values_.data());
      num_prior_residuals_ += n;
    }
  }

  ceres::Problem& problem() { return *problem_; }
  std::vector<double>& free_values() { return free_values_; }
  std::vector<RulerBlocks>& rulers() { return rulers_; }
  int num_residuals() const { return num_residuals_; }            // of the measurements
  int num_prior_residuals() const { return num_prior_residuals_; }  // of the ruler priors, after those

  // Parameter blocks in the order of the Jacobian's columns: free geometry, then the ruler poses.
  std::vector<double*> BlockOrder() {
    std::vector<double*> blocks;
    if (!free_values_.empty()) blocks.push_back(free_values_.data());
    for (RulerBlocks& r : rulers_) blocks.push_back(r.pose.data());
    return blocks;
  }

  // Whitened residuals (measurements first, then the priors) and/or their Jacobian (in the tangent space of the
  // ruler blocks) at the current values, without the robust loss. False when the model cannot be evaluated.
  bool Evaluate(std::vector<double>* residuals, ceres::CRSMatrix* jacobian = nullptr) {
    ceres::Problem::EvaluateOptions evaluate;
    evaluate.parameter_blocks = BlockOrder();
    evaluate.apply_loss_function = false;
    double cost = 0.0;
    return problem_->Evaluate(evaluate, &cost, residuals, nullptr, jacobian);
  }

  // Redundancy numbers of the measurement residuals at the current values: r_i = 1 - j_i^T N^-1 j_i, N the
  // information of every residual (measurements and priors) over every estimated coordinate (Baarda). Each row
  // touches the geometry and one ruler block, so N is small and each r_i a short sum.
  bool Redundancy(std::vector<double>* redundancy) {
    ceres::CRSMatrix crs;
    if (!Evaluate(nullptr, &crs)) return false;
    Eigen::MatrixXd N = Eigen::MatrixXd::Zero(crs.num_cols, crs.num_cols);
    for (int r = 0; r < crs.num_rows; ++r) {
      for (int a = crs.rows[r]; a < crs.rows[r + 1]; ++a) {
        for (int b = crs.rows[r]; b < crs.rows[r + 1]; ++b) {
          N(crs.cols[a], crs.cols[b]) += crs.values[a] * crs.values[b];
        }
      }
    }
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(N);
    if (ldlt.info() != Eigen::Success) return false;
    const Eigen::MatrixXd N_inverse = ldlt.solve(Eigen::MatrixXd::Identity(crs.num_cols, crs.num_cols));
    redundancy->assign(static_cast<size_t>(num_residuals_), 0.0);
    for (int r = 0; r < num_residuals_; ++r) {
      double leverage = 0.0;
      for (int a = crs.rows[r]; a < crs.rows[r + 1]; ++a) {
        for (int b = crs.rows[r]; b < crs.rows[r + 1]; ++b) {
          leverage += crs.values[a] * N_inverse(crs.cols[a], crs.cols[b]) * crs.values[b];
        }
      }
      (*redundancy)[static_cast<size_t>(r)] = std::clamp(1.0 - leverage, 0.0, 1.0);
    }
    return true;
  }

  // The measurements' whitened Jacobian at the current values (in the tangent space of the ruler blocks), split by
  // placement. Call before any prior is added (an analysis problem has none). False when the model cannot be
  // evaluated.
  bool SplitJacobianOfMeasurements(const Campaign& campaign, internal::SplitJacobian* split) {
    ceres::CRSMatrix crs;
    if (!Evaluate(nullptr, &crs)) return false;
    std::vector<int> row_placement(static_cast<size_t>(crs.num_rows), -1);
    for (size_t i = 0; i < campaign.ruler.size(); ++i) {
      for (int r = 0; r < 3; ++r) row_placement[3 * i + r] = campaign.ruler[i].placement;
    }
    std::vector<int> first_column, columns;
    int column = static_cast<int>(free_values_.size());
    for (RulerBlocks& r : rulers_) {
      first_column.push_back(column);
      columns.push_back(problem_->ParameterBlockTangentSize(r.pose.data()));
      column += columns.back();
    }
    *split = internal::SplitByPlacement(crs, static_cast<int>(free_values_.size()), row_placement, first_column,
                                        columns);
    return true;
  }

 private:
  std::vector<int> free_indices_;
  std::vector<double> free_values_;
  std::vector<RulerBlocks> rulers_;
  std::unique_ptr<ceres::Problem> problem_;
  int num_residuals_ = 0;
  int num_prior_residuals_ = 0;
};

// Drops, worst first, the columns whose predicted standard deviation exceeds their plausible deviation. `R` is the
// whitened geometry Jacobian with the nuisance projected out (or its triangular factor), so (R_S^T R_S)^-1 is the
// covariance of the selected geometry values with the ruler poses estimated too.
std::vector<int> DropPoorlyDetermined(const Eigen::MatrixXd& R, std::vector<int> columns,
                                      const std::vector<double>& plausible, std::vector<std::string>* dropped,
                                      const std::vector<std::string>& names, const std::vector<const char*>& units) {
  while (!columns.empty()) {
    // Standard deviations from the QR factor of the column-scaled selection, (T^-1 T^-T)_kk, not from inverting
    // R_S^T R_S: nearly dependent columns (metres against radians, condition numbers of 1e10) make the normal
    // equations' inverse meaningless, and a rounded negative variance must not pass for a small one.
    const int k_count = static_cast<int>(columns.size());
    Eigen::MatrixXd selected(R.rows(), k_count);
    Eigen::VectorXd scale(k_count);
    for (int k = 0; k < k_count; ++k) {
      selected.col(k) = R.col(columns[k]);
      scale[k] = selected.col(k).norm();
      if (scale[k] > 0.0) selected.col(k) /= scale[k];
    }
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(k_count, k_count);
    {
      const Eigen::HouseholderQR<Eigen::MatrixXd> qr(selected);
      const int rows = std::min<int>(k_count, static_cast<int>(selected.rows()));
      T.topRows(rows) = qr.matrixQR().topRows(rows).triangularView<Eigen::Upper>();
    }
    const Eigen::MatrixXd T_inverse =
        T.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(k_count, k_count));
    Eigen::VectorXd variance(k_count);
    for (int k = 0; k < k_count; ++k) {
      variance[k] = scale[k] > 0.0 ? T_inverse.row(k).squaredNorm() / (scale[k] * scale[k])
                                   : std::numeric_limits<double>::infinity();
    }
    int worst = -1;
    double worst_ratio = 1.0;
    for (size_t k = 0; k < columns.size(); ++k) {
      const double sigma = std::sqrt(variance[static_cast<int>(k)]);
      const double ratio = sigma / plausible[columns[k]];
      if (!(ratio <= worst_ratio)) {  // also catches NaN from a singular selection
        worst_ratio = ratio;
        worst = static_cast<int>(k);
      }
    }
    if (worst < 0) break;
    char text[160];
    std::snprintf(text, sizeof(text), "%s: sigma %.2e %s", names[columns[worst]].c_str(),
                  std::sqrt(variance[worst]), units[columns[worst]]);
    dropped->push_back(text);
    columns.erase(columns.begin() + worst);
  }
  return columns;
}

// Nuisance starting values, one ruler pose per placement, from its reference image.
std::vector<RulerBlocks> InitialRulerPoses(const Campaign& campaign, const Kinematics& nominal_kinematics) {
  std::vector<RulerBlocks> rulers(campaign.placements.size());
  for (size_t p = 0; p < campaign.placements.size(); ++p) {
    for (const RulerObservation& o : campaign.ruler) {
      if (o.placement == static_cast<int>(p) && o.step == 0) {
        rulers[p] = InitialRulerPose(campaign.placements[p], o, nominal_kinematics);
        break;
      }
    }
  }
  return rulers;
}

int NumPoses(const Campaign& campaign) {
  return static_cast<int>(campaign.ruler.size() + campaign.absolute.size());
}

}  // namespace

Eigen::MatrixXd ProjectedInformationFactor(const RobotModel& nominal, const Campaign& campaign,
                                           const std::vector<int>& candidates, const CalibrationOptions& options) {
  const std::string error = CheckCalibrationInput(nominal, campaign);
  if (!error.empty()) throw std::invalid_argument("ProjectedInformationFactor: " + error);
  if (candidates.empty()) throw std::invalid_argument("ProjectedInformationFactor: no candidate parameters");
  const std::vector<RulerBlocks> rulers = InitialRulerPoses(campaign, Kinematics(nominal));
  CalibrationProblem analysis(nominal, campaign, candidates, rulers, options);
  internal::SplitJacobian split;
  if (!analysis.SplitJacobianOfMeasurements(campaign, &split)) {
    throw std::invalid_argument("ProjectedInformationFactor: the measurement model cannot be evaluated at the nominal "
                                "geometry (a camera that does not look at its ruler?)");
  }
  std::vector<int> all(candidates.size());
  for (size_t k = 0; k < all.size(); ++k) all[k] = static_cast<int>(k);
  std::vector<std::vector<int>> free(split.placements.size());
  for (size_t p = 0; p < free.size(); ++p) {
    for (int c = 0; c < split.placements[p].ruler.cols(); ++c) free[p].push_back(c);
  }
  const Eigen::MatrixXd factor = internal::ProjectedGeometryFactor(split, all, free);
  return factor;
}

CalibrationResult CalibrateWithCeres(const RobotModel& nominal, const Campaign& campaign,
                                     const CalibrationOptions& options) {
  CalibrationResult result;
  result.calibrated = nominal;
  std::string error;
  if (!options.IsValid(&error)) {
    result.message = "invalid options: " + error;
    return result;
  }
  error = CheckCalibrationInput(nominal, campaign);
  if (!error.empty()) {
    result.message = error;
    return result;
  }
  const std::vector<int> candidates = CandidateParameterIndices(nominal, options.free_parameters, &error);
  if (candidates.empty()) {
    result.message = error.empty() ? "no free parameters" : error;
    return result;
  }
  const std::vector<ParameterInfo> info = DescribeGeometry(nominal);
  {
    // Bad input, before any analysis: fewer measurement components than free parameters and ruler poses.
    int components = 3 * static_cast<int>(campaign.ruler.size());
    for (const AbsoluteObservation& o : campaign.absolute) components += o.has_orientation ? 6 : 3;
    const int unknowns = static_cast<int>(candidates.size()) + 6 * static_cast<int>(campaign.placements.size());
    if (components <= unknowns) {
      result.message = "fewer measurements (" + std::to_string(components) + " residuals) than free parameters and "
                       "ruler poses (" + std::to_string(unknowns) + ")";
      return result;
    }
  }
  const Kinematics nominal_kinematics(nominal);

  std::vector<RulerBlocks> rulers = InitialRulerPoses(campaign, nominal_kinematics);

  // Observability of the candidates and of the ruler poses.
  std::vector<int> free_indices = candidates;
  Eigen::MatrixXd information_all;  // R over every candidate, the nuisance projected out (nominal geometry)
  {
    CalibrationProblem analysis(nominal, campaign, candidates, rulers, options);
    internal::SplitJacobian split;
    if (!analysis.SplitJacobianOfMeasurements(campaign, &split)) {
      result.message = "the measurement model cannot be evaluated at the nominal geometry (a camera that does not "
                       "look at its ruler?)";
      return result;
    }
    const int num_candidates = static_cast<int>(candidates.size());
    std::vector<int> all_candidates(num_candidates);
    for (int c = 0; c < num_candidates; ++c) all_candidates[c] = c;
    auto describe = [&](size_t p, int coordinate, const std::string& why) {
      result.fixed_nuisance.push_back("placement " + std::to_string(p + 1) + " ('" + campaign.placements[p].name +
                                      "'): ruler " + kRulerCoordinateNames[coordinate] + why);
    };

    // 1. Ruler coordinates that no image sees (a perpendicular camera stepping along the ruler cannot tell the
    //    ruler's roll about its length from its height): held at their first estimate. The tangent coordinates of
    //    the analysis problem are the ruler coordinates themselves (positions held by the options come last).
    std::vector<std::vector<int>> free(split.placements.size());
    for (size_t p = 0; p < split.placements.size(); ++p) {
      std::vector<int> unseen = internal::UnseenRulerCoordinates(split, static_cast<int>(p), kNuisanceRelativeCutoff);
      std::sort(unseen.begin(), unseen.end());
      for (int c = 0; c < split.placements[p].ruler.cols(); ++c) {
        if (std::binary_search(unseen.begin(), unseen.end(), c)) {
          rulers[p].fixed.push_back(c);
          describe(p, c, " (not seen)");
        } else {
          free[p].push_back(c);
        }
      }
    }

    // 2. What the data can identify of the geometry in principle, the free ruler coordinates projected out.
    std::vector<std::string> names;
    for (int index : candidates) names.push_back(info[index].name);
    information_all = internal::ProjectedGeometryFactor(split, all_candidates, free);
    result.observability = AnalyseObservability(information_all, names, NumPoses(campaign), options.observability);

    // 3. Ruler coordinates determined worse than a ruler's placement on the table is known (the geometry that can
    //    be identified being estimated too), worst first per placement: a prior keeps them near their first
    //    estimate (RulerBlocks::prior). Done whether or not unidentifiable geometry is fixed, so that a solve of a
    //    given subset (the noise-free reference of rmc-solve and of the consistency tests) treats the rulers alike.
    std::vector<int> columns = result.observability.identifiable_columns;
    std::sort(columns.begin(), columns.end());
    if (options.ruler_priors && !columns.empty()) {
      const Eigen::MatrixXd R = internal::ProjectedGeometryFactor(split, columns, free);
      const Eigen::MatrixXd eliminated = R.transpose() * R;
      for (size_t p = 0; p < split.placements.size(); ++p) {
        std::vector<int> kept = free[p];
        while (!kept.empty()) {
          const std::vector<double> sigmas =
              internal::RulerSigmas(split, eliminated, static_cast<int>(p), columns, free[p], kept);
          size_t worst = kept.size();
          double worst_ratio = 1.0;
          for (size_t k = 0; k < kept.size(); ++k) {
            const double plausible =
                kept[k] < 3 ? options.plausible_ruler_angle_error_rad : options.plausible_ruler_position_error_m;
            const double ratio = sigmas[k] / plausible;
            if (!(ratio <= worst_ratio)) {
              worst_ratio = ratio;
              worst = k;
            }
          }
          if (worst == kept.size()) break;
          rulers[p].prior.push_back(kept[worst]);
          describe(p, kept[worst], " (poorly determined: held near its placement by a prior)");
          kept.erase(kept.begin() + static_cast<long>(worst));
        }
      }
    }

    // 4. Geometry parameters determined worse than a plausible manufacturing error, worst first. Ruler coordinates
    //    with a prior count as free: the prior is far weaker than the data on what they see.
    // With the prior (MAP) no cut is needed: a weak parameter stays near nominal by itself.
    if (options.fix_unidentifiable && options.geometry_prior) {
      free_indices.clear();
      for (int column : columns) free_indices.push_back(candidates[column]);
    } else if (options.fix_unidentifiable) {
      std::vector<double> plausible;
      std::vector<const char*> units;
      for (int index : candidates) {
        const bool length = info[index].unit == ParameterUnit::kMetre;
        plausible.push_back(length ? options.plausible_length_deviation_m : options.plausible_angle_deviation_rad);
        units.push_back(UnitSymbol(info[index].unit));
      }
      columns = DropPoorlyDetermined(internal::ProjectedGeometryFactor(split, all_candidates, free), columns,
                                     plausible, &result.poorly_determined, names, units);
      free_indices.clear();
      for (int column : columns) free_indices.push_back(candidates[column]);
    }
  }
  if (free_indices.empty()) {
    result.message = "the measurements identify none of the free parameters";
    return result;
  }

  // The prior of the free values: the tolerances, each kept parameter carrying those of the held ones it absorbs.
  const Eigen::VectorXd tolerance_of_candidates = PriorSigmas(nominal, candidates);
  std::vector<int> estimated_columns;  // positions of free_indices in candidates
  for (int index : free_indices) {
    estimated_columns.push_back(
        static_cast<int>(std::find(candidates.begin(), candidates.end(), index) - candidates.begin()));
  }
  Eigen::MatrixXd prior_covariance, prior_information, prior_root;
  if (options.geometry_prior) {
    std::vector<std::pair<int, std::vector<std::pair<int, double>>>> regroupings;
    if (options.fix_unidentifiable) {
      for (const Regrouping& r : result.observability.regroupings) regroupings.push_back({r.column, r.absorbed_into});
    }
    prior_covariance = RegroupedPriorCovariance(estimated_columns, tolerance_of_candidates, regroupings);
    const int n = static_cast<int>(free_indices.size());
    if (options.geometry_prior_covariance.size() > 0) {
      if (options.geometry_prior_covariance.rows() != n || options.geometry_prior_covariance.cols() != n) {
        result.message = "invalid options: geometry_prior_covariance is not over the free parameters";
        return result;
      }
      prior_covariance = options.geometry_prior_covariance;
    }
    result.prior_covariance = prior_covariance;
    prior_information = prior_covariance.llt().solve(Eigen::MatrixXd::Identity(n, n));
    prior_root = Eigen::LLT<Eigen::MatrixXd>(prior_information).matrixU();
  }
  CalibrationProblem calibration(nominal, campaign, free_indices, rulers, options, prior_root);
  int estimated = static_cast<int>(free_indices.size());
  for (RulerBlocks& r : calibration.rulers()) estimated += calibration.problem().ParameterBlockTangentSize(r.pose.data());
  result.num_residuals = calibration.num_residuals();
  result.num_estimated = estimated;
  if (result.num_residuals <= estimated) {
    result.message = "fewer measurements (" + std::to_string(result.num_residuals) + " residuals) than unknowns (" +
                     std::to_string(estimated) + ")";
    return result;
  }
  calibration.Evaluate(&result.residuals_before);
  result.residuals_before.resize(static_cast<size_t>(result.num_residuals));

  ceres::Solver::Options solver;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = options.function_tolerance;
  solver.parameter_tolerance = options.parameter_tolerance;
  solver.gradient_tolerance = options.gradient_tolerance;
  solver.num_threads = options.num_threads;
  solver.logging_type = ceres::SILENT;
  // Dogleg takes the Gauss-Newton step whenever it fits the trust region: the problem is nearly linear but badly
  // conditioned (weakly identified directions), where Levenberg-Marquardt's damping crawls.
  solver.trust_region_strategy_type =
      options.trust_region == "dogleg" ? ceres::DOGLEG : ceres::LEVENBERG_MARQUARDT;
  if (!rulers.empty() && options.linear_solver != "dense_qr") {
    // Eliminate the ruler poses first (they couple only with the geometry): the Schur complement leaves a dense
    // system the size of the geometry, whatever the number of placements.
    solver.linear_solver_type = options.linear_solver == "sparse_schur" ? ceres::SPARSE_SCHUR : ceres::DENSE_SCHUR;
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (RulerBlocks& r : calibration.rulers()) ordering->AddElementToGroup(r.pose.data(), 0);
    ordering->AddElementToGroup(calibration.free_values().data(), 1);
    solver.linear_solver_ordering = ordering;
  } else {
    solver.linear_solver_type = ceres::DENSE_QR;
  }
  // First the ruler poses alone, at the nominal geometry: most of the first residual is the rulers' placement error,
  // and removing it first leaves the geometry a nearly linear problem instead of a large step through weakly
  // identified directions.
  if (!rulers.empty()) {
    ceres::Solver::Options rulers_only = solver;
    // Block diagonal (one ruler per block): sparse Cholesky (SuiteSparse) stays linear in the placements.
    rulers_only.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    rulers_only.linear_solver_ordering.reset();
    calibration.problem().SetParameterBlockConstant(calibration.free_values().data());
    ceres::Solver::Summary first;
    ceres::Solve(rulers_only, &calibration.problem(), &first);
    calibration.problem().SetParameterBlockVariable(calibration.free_values().data());
  }
  ProgressCallback callback(options.progress);
  solver.callbacks.push_back(&callback);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &calibration.problem(), &summary);
  result.iterations = static_cast<int>(summary.iterations.size());
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  if (!summary.IsSolutionUsable()) {
    result.message = "Ceres: " + summary.message;
    return result;
  }
  calibration.Evaluate(&result.residuals_after);
  result.residuals_after.resize(static_cast<size_t>(result.num_residuals));
  // Each prior residual is a pseudo-measurement of the coordinate it constrains.
  const int dof = result.num_residuals + calibration.num_prior_residuals() - estimated;
  result.degrees_of_freedom = dof;
  result.variance_factor = 2.0 * summary.final_cost / dof;
  if (!calibration.Redundancy(&result.redundancy)) result.redundancy.clear();
  {
    // What the estimate is worth against the truth, for the predicted accuracy: linearised at nominal, the noise
    // part scaled by the variance factor when the data scatter more than the noise model says.
    result.error_covariance = EstimationErrorCovariance(information_all, estimated_columns, tolerance_of_candidates,
                                                       prior_information, std::max(1.0, result.variance_factor));
  }

  // Covariance of the identified geometry, the ruler poses being estimated too. The problem is full rank once the
  // unidentifiable parameters are fixed, so sparse QR (SuiteSparse) serves; dense SVD is the fallback.
  const int n = static_cast<int>(free_indices.size());
  std::vector<double> covariance(static_cast<size_t>(n) * n, 0.0);
  bool have_covariance = false;
  for (ceres::CovarianceAlgorithmType algorithm : {ceres::SPARSE_QR, ceres::DENSE_SVD}) {
    ceres::Covariance::Options covariance_options;
    covariance_options.algorithm_type = algorithm;
    covariance_options.null_space_rank = algorithm == ceres::DENSE_SVD ? -1 : 0;
    covariance_options.num_threads = options.num_threads;
    ceres::Covariance estimator(covariance_options);
    double* block = calibration.free_values().data();
    const std::vector<std::pair<const double*, const double*>> blocks = {{block, block}};
    if (estimator.Compute(blocks, &calibration.problem()) &&
        estimator.GetCovarianceBlock(block, block, covariance.data())) {
      have_covariance = true;
      break;
    }
  }

  // The result: every candidate, identified or left at nominal.
  std::vector<double> geometry = PackGeometry(nominal);
  for (int k = 0; k < n; ++k) geometry[free_indices[k]] = calibration.free_values()[k];
  UnpackGeometry(geometry, &result.calibrated);
  const std::vector<double> nominal_geometry = PackGeometry(nominal);
  std::vector<int> identified_positions;
  for (int index : candidates) {
    ParameterEstimate estimate;
    estimate.name = info[index].name;
    estimate.unit = info[index].unit;
    estimate.index = index;
    estimate.nominal = nominal_geometry[index];
    estimate.estimate = geometry[index];
    estimate.deviation = estimate.estimate - estimate.nominal;
    const auto where = std::find(free_indices.begin(), free_indices.end(), index);
    estimate.identifiable = where != free_indices.end();
    if (estimate.identifiable && have_covariance) {
      const int k = static_cast<int>(where - free_indices.begin());
      estimate.sigma = std::sqrt(std::max(0.0, covariance[static_cast<size_t>(k) * n + k]));
      identified_positions.push_back(k);
      const double prior_sigma = options.geometry_prior ? std::sqrt(prior_covariance(k, k)) : 0.0;
      if (options.geometry_prior && estimate.sigma > 0.7 * prior_sigma) {
        char text[160];
        std::snprintf(text, sizeof(text), "%s: sigma %.2e %s of a %.2e %s tolerance", estimate.name.c_str(),
                      estimate.sigma, UnitSymbol(estimate.unit), prior_sigma, UnitSymbol(estimate.unit));
        result.prior_dominated.push_back(text);
      }
    }
    result.parameters.push_back(estimate);
  }
  if (have_covariance) {
    result.correlation.resize(n, n);
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) {
        const double denominator = std::sqrt(covariance[static_cast<size_t>(a) * n + a] * covariance[static_cast<size_t>(b) * n + b]);
        result.correlation(a, b) = denominator > 0.0 ? covariance[static_cast<size_t>(a) * n + b] / denominator : 0.0;
      }
    }
  }
  for (RulerBlocks& r : calibration.rulers()) result.ruler_poses.push_back(ParametersOf(RulerFrame(r)));
  const bool converged = summary.termination_type == ceres::CONVERGENCE;
  result.success = have_covariance && converged;
  result.message = converged ? "converged" : "did not converge: Ceres: " + summary.message;
  if (!have_covariance) result.message += "; the covariance could not be computed";
  return result;
}

}  // namespace rmc

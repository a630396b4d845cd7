#include "rmc/core/ceres_calibration.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Cholesky>
#include <Eigen/QR>

#include "calibration_residuals.h"
#include "measurement_covariance.h"
#include "rmc/core/forward_kinematics.h"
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
  // Tangent coordinates held at their first estimate because the data cannot see them (0-2 rotation, 3-5 position).
  std::vector<int> fixed;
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
  CalibrationProblem(const RobotModel& nominal, const Campaign& campaign, const std::vector<int>& free_indices,
                     const std::vector<RulerBlocks>& rulers, const CalibrationOptions& options)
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
  }

  ceres::Problem& problem() { return *problem_; }
  std::vector<double>& free_values() { return free_values_; }
  std::vector<RulerBlocks>& rulers() { return rulers_; }
  int num_residuals() const { return num_residuals_; }

  // Parameter blocks in the order of the Jacobian's columns: free geometry, then the ruler poses.
  std::vector<double*> BlockOrder() {
    std::vector<double*> blocks;
    if (!free_values_.empty()) blocks.push_back(free_values_.data());
    for (RulerBlocks& r : rulers_) blocks.push_back(r.pose.data());
    return blocks;
  }

  // Whitened residuals and their Jacobian (in the tangent space of the ruler blocks) at the current values.
  bool Evaluate(std::vector<double>* residuals, Eigen::MatrixXd* jacobian) {
    ceres::Problem::EvaluateOptions evaluate;
    evaluate.parameter_blocks = BlockOrder();
    evaluate.apply_loss_function = false;
    double cost = 0.0;
    ceres::CRSMatrix crs;
    if (!problem_->Evaluate(evaluate, &cost, residuals, nullptr, jacobian != nullptr ? &crs : nullptr)) return false;
    if (jacobian != nullptr) {
      jacobian->setZero(crs.num_rows, crs.num_cols);
      for (int r = 0; r < crs.num_rows; ++r) {
        for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) (*jacobian)(r, crs.cols[k]) = crs.values[k];
      }
    }
    return true;
  }

 private:
  std::vector<int> free_indices_;
  std::vector<double> free_values_;
  std::vector<RulerBlocks> rulers_;
  std::unique_ptr<ceres::Problem> problem_;
  int num_residuals_ = 0;
};

// The geometry columns with everything the nuisance columns can explain removed: what the data tell about the
// geometry once every ruler pose is free to absorb what it can.
Eigen::MatrixXd ProjectOutNuisance(const Eigen::MatrixXd& jacobian, int num_geometry_columns) {
  Eigen::MatrixXd geometry = jacobian.leftCols(num_geometry_columns);
  const int nuisance_columns = static_cast<int>(jacobian.cols()) - num_geometry_columns;
  if (nuisance_columns > 0) {
    // Each ruler's columns are non-zero only in the rows of its own images, so the projection splits into one small
    // QR per group of rows that share nuisance columns: linear in the number of placements instead of cubic.
    const Eigen::MatrixXd nuisance = jacobian.rightCols(nuisance_columns);
    std::vector<int> group_of_column(nuisance_columns, -1);
    std::vector<std::vector<int>> rows_of_group;
    std::vector<std::vector<int>> columns_of_group;
    for (int r = 0; r < nuisance.rows(); ++r) {
      int group = -1;
      for (int c = 0; c < nuisance_columns && group < 0; ++c)
        if (nuisance(r, c) != 0.0 && group_of_column[c] >= 0) group = group_of_column[c];
      bool any = false;
      for (int c = 0; c < nuisance_columns; ++c) any = any || nuisance(r, c) != 0.0;
      if (!any) continue;  // a row no ruler coordinate touches (an absolute measurement)
      if (group < 0) {
        group = static_cast<int>(rows_of_group.size());
        rows_of_group.emplace_back();
        columns_of_group.emplace_back();
      }
      rows_of_group[group].push_back(r);
      for (int c = 0; c < nuisance_columns; ++c) {
        if (nuisance(r, c) != 0.0 && group_of_column[c] < 0) {
          group_of_column[c] = group;
          columns_of_group[group].push_back(c);
        }
      }
    }
    for (size_t g = 0; g < rows_of_group.size(); ++g) {
      const std::vector<int>& rows = rows_of_group[g];
      const std::vector<int>& cols = columns_of_group[g];
      Eigen::MatrixXd n(rows.size(), cols.size());
      Eigen::MatrixXd block(rows.size(), geometry.cols());
      for (size_t i = 0; i < rows.size(); ++i) {
        for (size_t j = 0; j < cols.size(); ++j) n(i, j) = nuisance(rows[i], cols[j]);
        block.row(i) = geometry.row(rows[i]);
      }
      Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(n);
      qr.setThreshold(1e-12);
      const int rank = static_cast<int>(qr.rank());
      // B - Q1 Q1^T B, applied as Householder reflections (no rows x rows matrix is formed).
      Eigen::MatrixXd rotated = qr.householderQ().transpose() * block;
      rotated.topRows(rank).setZero();
      block = qr.householderQ() * rotated;
      for (size_t i = 0; i < rows.size(); ++i) geometry.row(rows[i]) = block.row(i);
    }
  }
  // Same singular values, right singular vectors and column pivots from the small triangular factor: the
  // observability analysis then works on a square matrix the size of the geometry, whatever the campaign's size.
  if (geometry.rows() > geometry.cols()) {
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(geometry);
    const int n = static_cast<int>(geometry.cols());
    return qr.matrixQR().topRows(n).triangularView<Eigen::Upper>();
  }
  return geometry;
}

// Drops, worst first, the columns whose predicted standard deviation exceeds their plausible deviation. `R` is the
// whitened geometry Jacobian with the nuisance projected out (or its triangular factor), so (R_S^T R_S)^-1 is the
// covariance of the selected geometry values with the ruler poses estimated too.
std::vector<int> DropPoorlyDetermined(const Eigen::MatrixXd& R, std::vector<int> columns,
                                      const std::vector<double>& plausible, std::vector<std::string>* dropped,
                                      const std::vector<std::string>& names, const std::vector<const char*>& units) {
  while (!columns.empty()) {
    Eigen::MatrixXd selected(R.rows(), columns.size());
    for (size_t k = 0; k < columns.size(); ++k) selected.col(k) = R.col(columns[k]);
    const Eigen::MatrixXd information = selected.transpose() * selected;
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(information);
    const Eigen::MatrixXd covariance = ldlt.solve(Eigen::MatrixXd::Identity(columns.size(), columns.size()));
    int worst = -1;
    double worst_ratio = 1.0;
    for (size_t k = 0; k < columns.size(); ++k) {
      const double sigma = std::sqrt(std::max(0.0, covariance(k, k)));
      const double ratio = sigma / plausible[columns[k]];
      if (!(ratio <= worst_ratio)) {  // also catches NaN from a singular selection
        worst_ratio = ratio;
        worst = static_cast<int>(k);
      }
    }
    if (worst < 0) break;
    char text[160];
    std::snprintf(text, sizeof(text), "%s: sigma %.2e %s", names[columns[worst]].c_str(),
                  std::sqrt(std::max(0.0, covariance(worst, worst))), units[columns[worst]]);
    dropped->push_back(text);
    columns.erase(columns.begin() + worst);
  }
  return columns;
}

int NumPoses(const Campaign& campaign) {
  return static_cast<int>(campaign.ruler.size() + campaign.absolute.size());
}

}  // namespace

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

  // Nuisance starting values, one ruler pose per placement, from its reference image.
  std::vector<RulerBlocks> rulers(campaign.placements.size());
  for (size_t p = 0; p < campaign.placements.size(); ++p) {
    for (const RulerObservation& o : campaign.ruler) {
      if (o.placement == static_cast<int>(p) && o.step == 0) {
        rulers[p] = InitialRulerPose(campaign.placements[p], o, nominal_kinematics);
        break;
      }
    }
  }

  // Observability of the candidates and of the ruler poses.
  std::vector<int> free_indices = candidates;
  {
    CalibrationProblem analysis(nominal, campaign, candidates, rulers, options);
    Eigen::MatrixXd jacobian;
    std::vector<double> residuals;
    if (!analysis.Evaluate(&residuals, &jacobian)) {
      result.message = "the measurement model cannot be evaluated at the nominal geometry (a camera that does not "
                       "look at its ruler?)";
      return result;
    }
    // Columns of the analysis Jacobian: the candidates first, then every ruler's six coordinates.
    const int num_candidates = static_cast<int>(candidates.size());
    struct NuisanceColumn {
      int column;
      int placement;
      int coordinate;
    };
    std::vector<NuisanceColumn> nuisance;
    int first_column = num_candidates;
    for (size_t p = 0; p < rulers.size(); ++p) {
      const int tangent = analysis.problem().ParameterBlockTangentSize(analysis.rulers()[p].pose.data());
      // Positions held by the options come last in a subset manifold's tangent space; orientation is always free.
      for (int c = 0; c < tangent; ++c) nuisance.push_back({first_column + c, static_cast<int>(p), c});
      first_column += tangent;
    }
    auto fix_nuisance = [&](size_t k, const std::string& why) {
      const NuisanceColumn n = nuisance[k];
      rulers[n.placement].fixed.push_back(n.coordinate);
      result.fixed_nuisance.push_back("placement " + std::to_string(n.placement + 1) + " ('" +
                                      campaign.placements[n.placement].name + "'): ruler " +
                                      kRulerCoordinateNames[n.coordinate] + why);
      nuisance.erase(nuisance.begin() + static_cast<long>(k));
    };
    auto with_nuisance = [&](const std::vector<int>& geometry_columns) {
      Eigen::MatrixXd m(jacobian.rows(), geometry_columns.size() + nuisance.size());
      for (size_t k = 0; k < geometry_columns.size(); ++k) m.col(k) = jacobian.col(geometry_columns[k]);
      for (size_t k = 0; k < nuisance.size(); ++k) m.col(geometry_columns.size() + k) = jacobian.col(nuisance[k].column);
      return m;
    };
    std::vector<int> all_candidates(num_candidates);
    for (int c = 0; c < num_candidates; ++c) all_candidates[c] = c;

    // 1. Ruler coordinates that no image sees at all (a perpendicular camera stepping along the ruler cannot tell
    //    the ruler's roll about its length from its height): held at their first estimate.
    for (size_t p = 0; p < rulers.size(); ++p) {
      std::vector<size_t> mine;
      for (size_t k = 0; k < nuisance.size(); ++k)
        if (nuisance[k].placement == static_cast<int>(p)) mine.push_back(k);
      Eigen::MatrixXd block(jacobian.rows(), mine.size());
      for (size_t k = 0; k < mine.size(); ++k) {
        block.col(k) = jacobian.col(nuisance[mine[k]].column);
        const double norm = block.col(k).norm();
        if (norm > 0.0) block.col(k) /= norm;
      }
      Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(block);
      qr.setThreshold(kNuisanceRelativeCutoff);
      std::vector<size_t> unseen;
      for (int k = static_cast<int>(qr.rank()); k < static_cast<int>(mine.size()); ++k)
        unseen.push_back(mine[qr.colsPermutation().indices()[k]]);
      std::sort(unseen.rbegin(), unseen.rend());
      for (size_t k : unseen) fix_nuisance(k, " (not seen)");
    }

    // 2. What the data can identify of the geometry in principle, the free ruler coordinates projected out.
    std::vector<std::string> names;
    for (int index : candidates) names.push_back(info[index].name);
    result.observability = AnalyseObservability(
        ProjectOutNuisance(with_nuisance(all_candidates), num_candidates), names, NumPoses(campaign),
        options.observability);
    if (options.fix_unidentifiable) {
      std::vector<int> columns = result.observability.identifiable_columns;
      std::sort(columns.begin(), columns.end());

      // 3. Ruler coordinates determined worse than a ruler's placement on the table is known (the geometry that can
      //    be identified being estimated too): held at their first estimate, worst first. Left free they wander
      //    along a direction the data hardly see and drag the geometry with them.
      {
        const Eigen::MatrixXd a = with_nuisance(columns);
        const Eigen::MatrixXd full_information = a.transpose() * a;
        const int g = static_cast<int>(columns.size());
        std::vector<int> kept(nuisance.size());  // positions of the remaining nuisance coordinates in `a`
        for (size_t k = 0; k < kept.size(); ++k) kept[k] = g + static_cast<int>(k);
        while (!nuisance.empty()) {
          std::vector<int> order(g);
          for (int i = 0; i < g; ++i) order[i] = i;
          order.insert(order.end(), kept.begin(), kept.end());
          Eigen::MatrixXd information(order.size(), order.size());
          for (size_t i = 0; i < order.size(); ++i)
            for (size_t j = 0; j < order.size(); ++j) information(i, j) = full_information(order[i], order[j]);
          const Eigen::MatrixXd covariance =
              information.ldlt().solve(Eigen::MatrixXd::Identity(information.rows(), information.cols()));
          size_t worst = nuisance.size();
          double worst_ratio = 1.0;
          for (size_t k = 0; k < nuisance.size(); ++k) {
            const int i = g + static_cast<int>(k);
            const double plausible = nuisance[k].coordinate < 3 ? options.plausible_ruler_angle_error_rad
                                                                : options.plausible_ruler_position_error_m;
            const double ratio = std::sqrt(std::max(0.0, covariance(i, i))) / plausible;
            if (!(ratio <= worst_ratio)) {
              worst_ratio = ratio;
              worst = k;
            }
          }
          if (worst == nuisance.size()) break;
          fix_nuisance(worst, " (poorly determined)");
          kept.erase(kept.begin() + static_cast<long>(worst));
        }
      }

      // 4. Geometry parameters determined worse than a plausible manufacturing error, worst first.
      std::vector<double> plausible;
      std::vector<const char*> units;
      for (int index : candidates) {
        const bool length = info[index].unit == ParameterUnit::kMetre;
        plausible.push_back(length ? options.plausible_length_deviation_m : options.plausible_angle_deviation_rad);
        units.push_back(UnitSymbol(info[index].unit));
      }
      columns = DropPoorlyDetermined(ProjectOutNuisance(with_nuisance(all_candidates), num_candidates), columns,
                                     plausible, &result.poorly_determined, names, units);
      free_indices.clear();
      for (int column : columns) free_indices.push_back(candidates[column]);
    }
  }
  if (free_indices.empty()) {
    result.message = "the measurements identify none of the free parameters";
    return result;
  }

  CalibrationProblem calibration(nominal, campaign, free_indices, rulers, options);
  int estimated = static_cast<int>(free_indices.size());
  for (RulerBlocks& r : calibration.rulers()) estimated += calibration.problem().ParameterBlockTangentSize(r.pose.data());
  result.num_residuals = calibration.num_residuals();
  result.num_estimated = estimated;
  if (result.num_residuals <= estimated) {
    result.message = "fewer measurements (" + std::to_string(result.num_residuals) + " residuals) than unknowns (" +
                     std::to_string(estimated) + ")";
    return result;
  }
  calibration.Evaluate(&result.residuals_before, nullptr);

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
  calibration.Evaluate(&result.residuals_after, nullptr);
  const int dof = result.num_residuals - estimated;
  result.variance_factor = 2.0 * summary.final_cost / dof;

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

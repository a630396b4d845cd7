#include "rmc/core/svd_calibration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "measurement_covariance.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/jacobian.h"
#include "rmc/core/predicted_accuracy.h"
#include "rmc/core/rigid_transform.h"
#include "rmc/core/ruler_model.h"

namespace rmc {

namespace {

Mat3<double> Skew(const Vec3<double>& w) {
  Mat3<double> m;
  m << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return m;
}

// J_r^-1 of SO(3) at phi: log(exp(phi) exp(delta)) = phi + J_r^-1(phi) delta + O(delta^2).
Mat3<double> InverseRightJacobian(const Vec3<double>& phi) {
  const double angle = phi.norm();
  const Mat3<double> K = Skew(phi);
  Mat3<double> J = Mat3<double>::Identity() + 0.5 * K;
  // Below this angle the last coefficient (1/12 at 0) times |phi|^2 is under rounding.
  if (angle > 1e-6) {
    J += (1.0 / (angle * angle) - (1.0 + std::cos(angle)) / (2.0 * angle * std::sin(angle))) * K * K;
  } else {
    J += (1.0 / 12.0) * K * K;
  }
  return J;
}

std::string CheckOptions(const SvdCalibrationOptions& options) {
  if (!(options.relative_cutoff > 0.0 && options.relative_cutoff < 1.0)) return "relative_cutoff must lie in (0, 1)";
  if (options.iterations < 1) return "iterations must be at least 1";
  return "";
}

RobotModel WithGeometry(const RobotModel& nominal, const std::vector<double>& geometry) {
  RobotModel model = nominal;
  UnpackGeometry(geometry, &model);
  return model;
}

// The paper's estimate of a ruler's pose (section 4.3): its orientation as the nominal placement gives it (the
// measured edge taken parallel to the commanded line), its origin where the current geometry puts graduation 0 given
// the reference image's measured offset. The reference image is then predicted exactly, whatever the geometry: the
// relative offsets are what is left to explain.
Frame<double> AnchoredRuler(const RulerPlacement& placement, const RulerObservation& reference,
                            const Frame<double>& X_world_camera) {
  Frame<double> X;
  X.R = FrameOf(placement.nominal_pose).R;
  const Vec3<double> pierce = X_world_camera.p + reference.offset_m[2] * X_world_camera.R.col(2);
  const double along = reference.offset_m[0] + reference.graduation * placement.pitch_m;
  X.p = pierce - along * X.R.col(0) - reference.offset_m[1] * X.R.col(1);
  return X;
}

// d offset / d(camera position in ruler coordinates) of ruler_model.h for a camera looking along v (ruler
// coordinates): x and y move the pierce point with the camera, z slides it along the axis and changes the distance.
// A change dv of the axis direction moves the offset by t times this matrix times dv.
Mat3<double> OffsetPositionDerivative(const Vec3<double>& v) {
  Mat3<double> m = Mat3<double>::Identity();
  m(0, 2) = -v.x() / v.z();
  m(1, 2) = -v.y() / v.z();
  m(2, 2) = -1.0 / v.z();
  m(2, 0) = m(2, 1) = 0.0;
  return m;
}

// Where the rows of the stacked system come from, for whitening.
struct RowBlock {
  int first_row = 0;
  int rows = 0;
  int ruler_observation = -1;     // index into campaign.ruler, or -1
  int absolute_observation = -1;  // index into campaign.absolute, or -1
};

struct Linearisation {
  bool ok = false;
  std::string message;
  Eigen::MatrixXd jacobian;  // d(predicted) / d(geometry at the indices), unweighted
  Eigen::VectorXd error;     // measured - predicted, unweighted
  std::vector<RowBlock> blocks;
  std::vector<Frame<double>> rulers;  // anchored, one per placement (the nominal pose for an unused placement)
  std::vector<int> reference_of;     // per placement, index into campaign.ruler of its step-0 image, or -1
};

int CountRows(const Campaign& campaign) {
  int rows = 0;
  for (const RulerObservation& o : campaign.ruler)
    if (o.step != 0) rows += 3;
  for (const AbsoluteObservation& o : campaign.absolute) rows += o.has_orientation ? 6 : 3;
  return rows;
}

Linearisation Linearise(const RobotModel& model, const Campaign& campaign, const std::vector<int>& indices) {
  Linearisation out;
  const Kinematics kinematics(model);
  const IdentificationJacobian identification(model, indices);
  const int n = static_cast<int>(indices.size());
  const int rows = CountRows(campaign);
  out.jacobian.setZero(rows, n);
  out.error.setZero(rows);

  // Reference images: the anchored ruler of each placement, and the tool Jacobian there.
  const size_t placements = campaign.placements.size();
  out.rulers.clear();
  for (const RulerPlacement& placement : campaign.placements) out.rulers.push_back(FrameOf(placement.nominal_pose));
  out.reference_of.assign(placements, -1);
  std::vector<Eigen::MatrixXd> reference_pierce_jacobian(placements);  // d(pierce point of image 0) / d(geometry)
  std::vector<Vec3<double>> reference_prediction(placements);
  for (size_t i = 0; i < campaign.ruler.size(); ++i) {
    const RulerObservation& o = campaign.ruler[i];
    if (o.step != 0) continue;
    const RulerPlacement& placement = campaign.placements[o.placement];
    const Frame<double> X_camera = kinematics.Tool(o.q.data());
    out.reference_of[o.placement] = static_cast<int>(i);
    out.rulers[o.placement] = AnchoredRuler(placement, o, X_camera);
    Eigen::MatrixXd J;
    identification.Compute(o.q.data(), MeasuredQuantity::kPose, &J);
    // pierce = p_C + t0 z_C with the measured distance t0: d pierce = dp + t0 (dphi x z_C).
    reference_pierce_jacobian[o.placement] =
        J.topRows(3) - o.offset_m[2] * Skew(X_camera.R.col(2)) * J.bottomRows(3);
    Vec3<double> predicted;
    if (!RulerOffset(X_camera, out.rulers[o.placement], o.graduation * placement.pitch_m, &predicted)) {
      out.message = PlacementLabel(campaign, o.placement) + ": the reference image's camera does not look at the ruler";
      return out;
    }
    reference_prediction[o.placement] = predicted;  // the measured offset, by construction
  }

  int row = 0;
  for (size_t i = 0; i < campaign.ruler.size(); ++i) {
    const RulerObservation& o = campaign.ruler[i];
    if (o.step == 0) continue;
    const RulerPlacement& placement = campaign.placements[o.placement];
    const int reference = out.reference_of[o.placement];
    const RulerObservation& o0 = campaign.ruler[reference];
    const Frame<double>& X_ruler = out.rulers[o.placement];
    const Frame<double> X_camera = kinematics.Tool(o.q.data());
    Vec3<double> predicted;
    if (!RulerOffset(X_camera, X_ruler, o.graduation * placement.pitch_m, &predicted)) {
      out.message = PlacementLabel(campaign, o.placement) + ", step " + std::to_string(o.step) +
                    ": the camera does not look at the ruler at the current geometry";
      return out;
    }
    // Relative offsets: this image against the reference image, measured and predicted. Each offset is from the
    // graduation under the camera, and the prediction is taken from the same graduation, so the commanded pitch
    // steps cancel between the two.
    for (int r = 0; r < 3; ++r) {
      const double measured = o.offset_m[r] - o0.offset_m[r];
      const double model_value = predicted[r] - reference_prediction[o.placement][r];
      out.error[row + r] = measured - model_value;
    }
    // Chain rule through ruler_model.h: the camera pose at this image moves the offset directly; the geometry also
    // moves the anchored ruler origin with the reference image's pierce point (the reference prediction itself does
    // not change: it is the measured offset whatever the geometry).
    Eigen::MatrixXd J;
    identification.Compute(o.q.data(), MeasuredQuantity::kPose, &J);
    const Mat3<double> R_rw = X_ruler.R.transpose();
    const Vec3<double> v = R_rw * X_camera.R.col(2);
    const double t = predicted[2];
    const Mat3<double> A_position = OffsetPositionDerivative(v) * R_rw;
    // A small rotation dphi turns the optical axis by dphi x z_C = -[z_C]x dphi.
    const Mat3<double> A_rotation = -t * A_position * Skew(X_camera.R.col(2));
    out.jacobian.middleRows(row, 3) =
        A_position * (J.topRows(3) - reference_pierce_jacobian[o.placement]) + A_rotation * J.bottomRows(3);
    RowBlock block;
    block.first_row = row;
    block.rows = 3;
    block.ruler_observation = static_cast<int>(i);
    out.blocks.push_back(block);
    row += 3;
  }

  for (size_t i = 0; i < campaign.absolute.size(); ++i) {
    const AbsoluteObservation& o = campaign.absolute[i];
    const Frame<double> X = kinematics.Tool(o.q.data());
    const int block_rows = o.has_orientation ? 6 : 3;
    for (int r = 0; r < 3; ++r) out.error[row + r] = o.position_m[r] - X.p[r];
    Vec3<double> phi = Vec3<double>::Zero();
    if (o.has_orientation) {
      RigidTransformParameters t;
      t.roll = o.rpy_rad[0];
      t.pitch = o.rpy_rad[1];
      t.yaw = o.rpy_rad[2];
      // R_measured = (I + [phi]x) R_fk to first order: phi = log(R_measured R_fk^T), in the world frame like the
      // rotation rows of the identification Jacobian.
      const Eigen::AngleAxisd difference(Mat3<double>(FrameOf(t).R * X.R.transpose()));
      phi = difference.angle() * difference.axis();
      for (int r = 0; r < 3; ++r) out.error[row + 3 + r] = phi[r];
    }
    Eigen::MatrixXd J;
    identification.Compute(o.q.data(), o.has_orientation ? MeasuredQuantity::kPose : MeasuredQuantity::kPosition, &J);
    // The model turning by delta turns the difference by exp(phi) exp(-delta): its log moves by -J_r^-1(phi) delta
    // (the identity at the solution; exact derivatives of the error wherever the iterations start).
    if (o.has_orientation) J.bottomRows(3) = InverseRightJacobian(phi) * J.bottomRows(3);
    out.jacobian.middleRows(row, block_rows) = J;
    RowBlock block;
    block.first_row = row;
    block.rows = block_rows;
    block.absolute_observation = static_cast<int>(i);
    out.blocks.push_back(block);
    row += block_rows;
  }
  out.ok = true;
  return out;
}

// Covariance of one image's offset (measurement noise and joint repeatability), from the Ceres path's whitening.
Mat3<double> OffsetCovariance(const Kinematics& kinematics, const RulerObservation& o, const Frame<double>& X_ruler,
                              const RulerPlacement& placement, const NoiseModel& noise) {
  const Mat3<double> W = internal::RulerWhitening(kinematics, o, X_ruler, o.graduation * placement.pitch_m, noise);
  const Mat3<double> W_inverse = W.inverse();
  return W_inverse * W_inverse.transpose();
}

// Whitens the stacked system in place: absolute observations by their own inverse Cholesky factor, each placement's
// relative offsets jointly, since they share the reference image: Cov(y_k, y_l) = Sigma_k delta_kl + Sigma_0.
void Whiten(const RobotModel& model, const Campaign& campaign, Linearisation* system) {
  const Kinematics kinematics(model);
  std::vector<std::vector<const RowBlock*>> by_placement(campaign.placements.size());
  for (const RowBlock& block : system->blocks) {
    if (block.absolute_observation >= 0) {
      const Eigen::MatrixXd W =
          internal::AbsoluteWhitening(kinematics, campaign.absolute[block.absolute_observation], campaign.noise);
      system->jacobian.middleRows(block.first_row, block.rows) =
          W * system->jacobian.middleRows(block.first_row, block.rows);
      system->error.segment(block.first_row, block.rows) = W * system->error.segment(block.first_row, block.rows);
    } else {
      by_placement[campaign.ruler[block.ruler_observation].placement].push_back(&block);
    }
  }
  for (size_t p = 0; p < by_placement.size(); ++p) {
    const std::vector<const RowBlock*>& blocks = by_placement[p];
    if (blocks.empty()) continue;
    const RulerPlacement& placement = campaign.placements[p];
    const Frame<double>& X_ruler = system->rulers[p];
    const Mat3<double> reference =
        OffsetCovariance(kinematics, campaign.ruler[system->reference_of[p]], X_ruler, placement, campaign.noise);
    const int m = 3 * static_cast<int>(blocks.size());
    Eigen::MatrixXd covariance(m, m);
    for (size_t a = 0; a < blocks.size(); ++a) {
      for (size_t b = 0; b < blocks.size(); ++b) covariance.block<3, 3>(3 * a, 3 * b) = reference;
      const RulerObservation& image = campaign.ruler[blocks[a]->ruler_observation];
      covariance.block<3, 3>(3 * a, 3 * a) += OffsetCovariance(kinematics, image, X_ruler, placement, campaign.noise);
    }
    Eigen::MatrixXd J(m, system->jacobian.cols());
    Eigen::VectorXd e(m);
    for (size_t a = 0; a < blocks.size(); ++a) {
      J.middleRows(3 * a, 3) = system->jacobian.middleRows(blocks[a]->first_row, 3);
      e.segment(3 * a, 3) = system->error.segment(blocks[a]->first_row, 3);
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(covariance);
    llt.matrixL().solveInPlace(J);
    llt.matrixL().solveInPlace(e);
    for (size_t a = 0; a < blocks.size(); ++a) {
      system->jacobian.middleRows(blocks[a]->first_row, 3) = J.middleRows(3 * a, 3);
      system->error.segment(blocks[a]->first_row, 3) = e.segment(3 * a, 3);
    }
  }
}

Eigen::MatrixXd Columns(const Eigen::MatrixXd& matrix, const std::vector<int>& columns) {
  Eigen::MatrixXd out(matrix.rows(), static_cast<Eigen::Index>(columns.size()));
  for (size_t k = 0; k < columns.size(); ++k) out.col(static_cast<Eigen::Index>(k)) = matrix.col(columns[k]);
  return out;
}

// The paper's equation 7 on the column-scaled system: dx = diag(c) V S^+ U^T e, singular values at or below the
// cut-off set to zero. Returns the number of singular values kept.
int TruncatedSvdStep(const Eigen::MatrixXd& jacobian, const Eigen::VectorXd& error, double relative_cutoff,
                     Eigen::VectorXd* step) {
  const Eigen::Index columns = jacobian.cols();
  Eigen::VectorXd scales = Eigen::VectorXd::Zero(columns);
  const Eigen::VectorXd norms = jacobian.colwise().norm().transpose();
  for (Eigen::Index c = 0; c < columns; ++c)
    if (norms[c] > 0.0) scales[c] = 1.0 / norms[c];
  const Eigen::MatrixXd scaled = jacobian * scales.asDiagonal();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  step->setZero(columns);
  if (s.size() == 0 || s[0] == 0.0) return 0;
  const double cutoff =
      std::max(relative_cutoff, static_cast<double>(jacobian.rows()) * std::numeric_limits<double>::epsilon()) * s[0];
  int kept = 0;
  while (kept < s.size() && s[kept] > cutoff) ++kept;
  const Eigen::VectorXd projected = svd.matrixU().leftCols(kept).transpose() * error;
  const Eigen::VectorXd scaled_step = svd.matrixV().leftCols(kept) * projected.cwiseQuotient(s.head(kept));
  *step = scales.cwiseProduct(scaled_step);
  return kept;
}

bool HasNoiseModel(const Campaign& campaign) {
  const NoiseModel& n = campaign.noise;
  const bool ruler = !campaign.ruler.empty() && (n.offset_xy_m > 0.0 || n.offset_z_m > 0.0);
  const bool absolute = !campaign.absolute.empty() && (n.absolute_position_m > 0.0 || n.absolute_orientation_rad > 0.0);
  return ruler || absolute || n.joint_repeatability_rad > 0.0;
}

std::vector<double> ToStd(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

}  // namespace

SvdLinearisation LineariseForSvd(const RobotModel& model, const Campaign& campaign, const std::vector<int>& indices) {
  SvdLinearisation out;
  out.message = CheckCalibrationInput(model, campaign);
  if (!out.message.empty()) return out;
  Linearisation system = Linearise(model, campaign, indices);
  out.ok = system.ok;
  out.message = system.message;
  out.jacobian = std::move(system.jacobian);
  out.error = std::move(system.error);
  return out;
}

CalibrationResult CalibrateWithTruncatedSvd(const RobotModel& nominal, const Campaign& campaign,
                                            const SvdCalibrationOptions& options) {
  CalibrationResult result;
  result.calibrated = nominal;
  std::string error = CheckOptions(options);
  if (!error.empty()) {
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
  const int num_poses = static_cast<int>(campaign.ruler.size() + campaign.absolute.size());
  const int rows = CountRows(campaign);
  ObservabilityOptions observability_options;
  observability_options.relative_cutoff =
      std::max(options.relative_cutoff, static_cast<double>(rows) * std::numeric_limits<double>::epsilon());

  const std::vector<double> nominal_geometry = PackGeometry(nominal);
  std::vector<double> geometry = nominal_geometry;
  // The columns (positions in `candidates`) the iterations solve for: the identifiable subset of the first
  // iteration, at the nominal geometry, where the structural dependencies are exact.
  std::vector<int> subset;
  Linearisation system;
  Eigen::MatrixXd nominal_jacobian;  // whitened, every candidate: the predicted accuracy's linear model
  for (int iteration = 0; iteration <= options.iterations; ++iteration) {
    const RobotModel model = WithGeometry(nominal, geometry);
    system = Linearise(model, campaign, candidates);
    if (!system.ok) {
      result.message = system.message;
      if (iteration > 0) {
        result.message = "after iteration " + std::to_string(iteration) + ": " + system.message +
                         " (the step left the range where the model is linear: a weakly identified direction, see "
                         "the observability report)";
      }
      result.calibrated = model;
      return result;
    }
    Whiten(model, campaign, &system);
    if (iteration == 0) {
      std::vector<std::string> names;
      for (int index : candidates) names.push_back(info[index].name);
      result.observability = AnalyseObservability(system.jacobian, names, num_poses, observability_options);
      nominal_jacobian = system.jacobian;
      subset = result.observability.identifiable_columns;
      result.initial_cost = 0.5 * system.error.squaredNorm();
      result.residuals_before = ToStd(system.error);
      result.num_residuals = rows;
      result.num_estimated = static_cast<int>(subset.size());
      if (subset.empty()) {
        result.message = "the measurements identify none of the free parameters";
        return result;
      }
      if (rows <= static_cast<int>(subset.size())) {
        result.message = "fewer measurements (" + std::to_string(rows) + " residuals) than unknowns (" +
                         std::to_string(subset.size()) + ")";
        return result;
      }
    }
    if (iteration == options.iterations) break;  // the last pass only evaluates the result
    Eigen::VectorXd step;
    TruncatedSvdStep(Columns(system.jacobian, subset), system.error, options.relative_cutoff, &step);
    for (size_t k = 0; k < subset.size(); ++k) geometry[candidates[subset[k]]] += step[static_cast<Eigen::Index>(k)];
    result.iterations = iteration + 1;
  }

  // The final geometry: the truncated SVD of the subset there (a column that lost its independence along the way is
  // reported as not identifiable and returned to nominal), its residuals and the covariance.
  std::vector<std::string> subset_names;
  for (int column : subset) subset_names.push_back(info[candidates[column]].name);
  const ObservabilityReport final_report =
      AnalyseObservability(Columns(system.jacobian, subset), subset_names, num_poses, observability_options);
  std::vector<int> identified;  // positions in `candidates`
  for (int k : final_report.identifiable_columns) identified.push_back(subset[k]);
  std::string dropped;
  for (int k : final_report.unidentifiable_columns) {
    const int index = candidates[subset[k]];
    geometry[index] = nominal_geometry[index];
    dropped += (dropped.empty() ? "" : ", ") + info[index].name;
  }
  if (!dropped.empty()) {
    const RobotModel model = WithGeometry(nominal, geometry);
    system = Linearise(model, campaign, candidates);
    if (!system.ok) {
      result.message = system.message;
      return result;
    }
    Whiten(model, campaign, &system);
  }
  if (identified.empty()) {
    result.message = "no parameter stays identifiable at the final geometry";
    return result;
  }
  result.final_cost = 0.5 * system.error.squaredNorm();
  result.residuals_after = ToStd(system.error);
  const Eigen::MatrixXd covariance =
      PseudoInverseCovariance(Columns(system.jacobian, identified), observability_options);
  const bool noise_given = HasNoiseModel(campaign);

  UnpackGeometry(geometry, &result.calibrated);
  std::vector<int> order;  // positions in `identified`, in the order of `parameters`
  for (size_t c = 0; c < candidates.size(); ++c) {
    const int index = candidates[c];
    ParameterEstimate estimate;
    estimate.name = info[index].name;
    estimate.unit = info[index].unit;
    estimate.index = index;
    estimate.nominal = nominal_geometry[index];
    estimate.estimate = geometry[index];
    estimate.deviation = estimate.estimate - estimate.nominal;
    const auto where = std::find(identified.begin(), identified.end(), static_cast<int>(c));
    estimate.identifiable = where != identified.end();
    if (estimate.identifiable) {
      const int k = static_cast<int>(where - identified.begin());
      order.push_back(k);
      if (noise_given) estimate.sigma = std::sqrt(std::max(0.0, covariance(k, k)));
    }
    result.parameters.push_back(estimate);
  }
  const int n = static_cast<int>(order.size());
  result.correlation.setZero(n, n);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      const double denominator = std::sqrt(covariance(order[a], order[a]) * covariance(order[b], order[b]));
      result.correlation(a, b) = denominator > 0.0 ? covariance(order[a], order[b]) / denominator : 0.0;
    }
  }
  for (size_t p = 0; p < campaign.placements.size(); ++p) {
    result.ruler_poses.push_back(ParametersOf(system.rulers[p]));
    if (system.reference_of[p] >= 0) {
      result.fixed_nuisance.push_back(PlacementLabel(campaign, static_cast<int>(p)) +
                                      ": ruler orientation (held at its nominal placement)");
    }
  }
  result.num_estimated = n;
  const int dof = result.num_residuals - n;
  result.variance_factor = dof > 0 ? 2.0 * result.final_cost / dof : 0.0;
  result.degrees_of_freedom = dof;
  // Least squares without a prior: what the data do not identify keeps the robot's whole manufacturing error, and
  // the noise part grows with the variance factor (the rulers held at their nominal orientation are part of what
  // this path's residuals do not model).
  result.error_covariance = EstimationErrorCovariance(nominal_jacobian, identified, PriorSigmas(nominal, candidates),
                                                      Eigen::MatrixXd(), std::max(1.0, result.variance_factor));
  result.message = std::to_string(result.iterations) + " iterations; " + std::to_string(n) + " of " +
                   std::to_string(candidates.size()) + " parameters identifiable";
  if (!dropped.empty()) result.message += "; not independent at the final geometry, returned to nominal: " + dropped;
  // Gauss-Newton has no step control: a step that made things worse is reported, not returned as a calibration.
  result.success = result.final_cost <= result.initial_cost;
  if (!result.success) result.message = "the iterations diverged (cost rose); " + result.message;
  return result;
}

}  // namespace rmc

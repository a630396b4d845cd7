#include "rmc/core/observability.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/QR>
#include <Eigen/SVD>

namespace rmc {

namespace {

// A column whose norm is this small against the largest is rounding of an exact zero (for example alpha[6] seen
// by position measurements: a closed-form column of exact cross products of parallel vectors, ~1e-17): it has no
// direction worth scaling up to unit norm, so it gets scale 0 and is reported alone.
constexpr double kZeroColumnRelativeNorm = 1e-14;
// Coefficients that agree to this (relative) are one value split by rounding: d[2] and d[3] of identical columns.
// Ties go to the lower column so that a name does not depend on the last bit ("d[2] - d[3]", never "d[3] - d[2]").
constexpr double kTieRelativeTolerance = 1e-9;

void CheckFinite(const Eigen::MatrixXd& jacobian, const char* what) {
  if (jacobian.size() == 0) throw std::invalid_argument(std::string(what) + ": empty Jacobian");
  if (!jacobian.allFinite()) throw std::invalid_argument(std::string(what) + ": Jacobian has a non-finite entry");
}

// The column-scaled Jacobian, split into the columns that carry a direction and those that are zero.
struct ScaledJacobian {
  Eigen::VectorXd scales;      // 1 / |column|, 0 for a zero column
  std::vector<int> nonzero;    // columns with a nonzero scale, ascending
  std::vector<int> zero;       // the others, ascending
  Eigen::MatrixXd full;        // J * diag(scales), every column
  Eigen::MatrixXd nonzero_part;  // the columns of `full` listed in `nonzero`
};

ScaledJacobian Scale(const Eigen::MatrixXd& jacobian) {
  ScaledJacobian out;
  const Eigen::VectorXd norms = jacobian.colwise().norm().transpose();
  const double largest = norms.maxCoeff();
  out.scales = Eigen::VectorXd::Zero(jacobian.cols());
  for (int c = 0; c < jacobian.cols(); ++c) {
    // "<=" makes an all-zero matrix (largest 0) all zero columns.
    if (norms[c] <= kZeroColumnRelativeNorm * largest) {
      out.zero.push_back(c);
    } else {
      out.scales[c] = 1.0 / norms[c];
      out.nonzero.push_back(c);
    }
  }
  out.full = jacobian * out.scales.asDiagonal();
  out.nonzero_part.resize(jacobian.rows(), static_cast<Eigen::Index>(out.nonzero.size()));
  for (size_t i = 0; i < out.nonzero.size(); ++i) out.nonzero_part.col(i) = out.full.col(out.nonzero[i]);
  return out;
}

// Singular values of the whole scaled Jacobian (the zero columns add zeros) and the right singular vectors of its
// nonzero part (full V when the null space is needed: with fewer rows than columns it is not in the thin V).
struct ScaledSvd {
  Eigen::VectorXd singular_values;  // descending, min(rows, columns) values
  Eigen::MatrixXd v;                // over the nonzero columns
};

ScaledSvd Decompose(const ScaledJacobian& scaled, bool full_v) {
  ScaledSvd out;
  const Eigen::Index rows = scaled.full.rows();
  out.singular_values = Eigen::VectorXd::Zero(std::min(rows, scaled.full.cols()));
  if (scaled.nonzero.empty()) return out;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled.nonzero_part, full_v ? Eigen::ComputeFullV : Eigen::ComputeThinV);
  out.singular_values.head(svd.singularValues().size()) = svd.singularValues();
  out.v = svd.matrixV();
  return out;
}

int RankAbove(const Eigen::VectorXd& values, double cutoff) {
  int rank = 0;
  while (rank < values.size() && values[rank] > cutoff) ++rank;
  return rank;
}

void FillIndices(const Eigen::VectorXd& s, int rank, int num_poses, ObservabilityReport* report) {
  if (rank == 0) {
    report->condition_number = std::numeric_limits<double>::infinity();
    return;
  }
  const Eigen::VectorXd kept = s.head(rank);
  const double s1 = kept[0];
  const double sm = kept[rank - 1];
  report->condition_number = s1 / sm;
  // The geometric mean through logarithms: the product of 30 singular values can leave the range of double.
  report->o1 = std::exp(kept.array().log().mean()) / std::sqrt(static_cast<double>(num_poses));
  report->o2 = sm / s1;
  report->o3 = sm;
  report->o4 = sm * sm / s1;
  report->o5 = 1.0 / kept.cwiseInverse().sum();
}

// Gauss-Jordan elimination over the columns in order (one null-space basis vector per row): the rows span the
// same subspace afterwards, and each has 1 on its own pivot column and 0 on every other row's pivot. A null space
// spanned by {alpha[6]} and {d[2] - d[3]} then reads as exactly those two, whatever mixture the SVD returned, and
// the pivots are the earliest columns that take part, so the names do not depend on rounding (three equal columns
// give "p[1] - p[3]" and "p[2] - p[3]" every time). A column is a pivot only where some remaining row, scaled to a
// largest entry of 1, has at least `threshold` there: below that an entry is not part of a combination (the same
// rule as for names), and dividing by it would only amplify rounding.
Eigen::MatrixXd ReducedRowEchelon(Eigen::MatrixXd m, double threshold) {
  const Eigen::Index k = m.rows();
  Eigen::Index r = 0;
  for (Eigen::Index c = 0; c < m.cols() && r < k; ++c) {
    for (Eigen::Index i = r; i < k; ++i) m.row(i) /= m.row(i).cwiseAbs().maxCoeff();
    Eigen::Index pivot_row = r;
    for (Eigen::Index i = r + 1; i < k; ++i) {
      if (std::abs(m(i, c)) > std::abs(m(pivot_row, c))) pivot_row = i;
    }
    if (std::abs(m(pivot_row, c)) < threshold) continue;
    m.row(r).swap(m.row(pivot_row));
    m.row(r) /= m(r, c);
    for (Eigen::Index i = 0; i < k; ++i) {
      if (i != r) m.row(i) -= m(i, c) * m.row(r);
    }
    // Exact zeros and one on the pivot column: what elimination means, not what rounding leaves.
    m.col(c).setZero();
    m(r, c) = 1.0;
    ++r;
  }
  // Rows left without a pivot (possible only in contrived near-threshold cases) still belong to the subspace.
  return m;
}

// Orders by |coefficient| descending, near-ties by column ascending. The key quantises |c| <= 1 so that the order
// is a strict weak ordering even for values that differ by rounding.
std::int64_t MagnitudeKey(double coefficient) {
  return std::llround(std::abs(coefficient) / kTieRelativeTolerance);
}

std::string FormatMagnitude(double magnitude) {
  std::ostringstream text;
  text.precision(3);
  text << magnitude;
  return text.str();
}

// "d[2] - d[3]", "alpha[5] - 0.14 d[5]": coefficients printed with 3 significant digits, a printed 1 left out.
std::string NameOf(const std::vector<std::pair<int, double>>& components, const std::vector<std::string>& names) {
  std::string name;
  for (size_t i = 0; i < components.size(); ++i) {
    const double c = components[i].second;
    if (i > 0) name += c < 0 ? " - " : " + ";
    const std::string magnitude = FormatMagnitude(std::abs(c));
    if (magnitude != "1") name += magnitude + " ";
    name += names[components[i].first];
  }
  return name;
}

// One null direction from its coefficients in parameter units: normalised so the largest is +1, rounding dropped.
NullDirection MakeDirection(const Eigen::VectorXd& dp, const ScaledJacobian& scaled,
                            const std::vector<std::string>& names, double threshold) {
  const double largest = dp.cwiseAbs().maxCoeff();
  std::vector<std::pair<int, double>> components;
  for (int c = 0; c < dp.size(); ++c) {
    if (dp[c] != 0.0) components.emplace_back(c, dp[c] / largest);
  }
  std::sort(components.begin(), components.end(), [](const auto& x, const auto& y) {
    const std::int64_t kx = MagnitudeKey(x.second);
    const std::int64_t ky = MagnitudeKey(y.second);
    return kx != ky ? kx > ky : x.first < y.first;
  });
  const double leading = components.front().second;
  NullDirection out;
  for (const auto& [column, coefficient] : components) {
    const double normalised = coefficient / leading;
    if (std::abs(normalised) >= threshold) out.components.emplace_back(column, normalised);
  }
  out.components.front().second = 1.0;  // the tie rule may have picked a value 1 - 1e-16
  out.name = NameOf(out.components, names);
  // How invisible it is, in the scaled coordinates the cut-off is defined in.
  Eigen::VectorXd u = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(scaled.nonzero.size()));
  for (size_t i = 0; i < scaled.nonzero.size(); ++i) u[i] = dp[scaled.nonzero[i]] / scaled.scales[scaled.nonzero[i]];
  out.scaled_singular_value = u.norm() > 0.0 ? (scaled.nonzero_part * u).norm() / u.norm() : 0.0;
  return out;
}

std::vector<NullDirection> NullDirections(const ScaledJacobian& scaled, const ScaledSvd& svd, int rank,
                                          const std::vector<std::string>& names, double threshold) {
  const Eigen::Index columns = scaled.full.cols();
  std::vector<NullDirection> out;
  // Zero columns each alone: they take no part in the SVD, so nothing can mix them into other directions.
  for (int c : scaled.zero) {
    Eigen::VectorXd dp = Eigen::VectorXd::Zero(columns);
    dp[c] = 1.0;
    out.push_back(MakeDirection(dp, scaled, names, threshold));
  }
  const Eigen::Index nullity = static_cast<Eigen::Index>(scaled.nonzero.size()) - rank;
  if (nullity > 0) {
    // dp = diag(scales) v: J dp = J_scaled v = 0 is a change of the parameters the data cannot see.
    Eigen::MatrixXd basis = Eigen::MatrixXd::Zero(nullity, columns);
    for (size_t i = 0; i < scaled.nonzero.size(); ++i) {
      const int c = scaled.nonzero[i];
      basis.col(c) = scaled.scales[c] * svd.v.row(static_cast<Eigen::Index>(i)).tail(nullity).transpose();
    }
    const Eigen::MatrixXd echelon = ReducedRowEchelon(basis, threshold);
    for (Eigen::Index r = 0; r < nullity; ++r) {
      out.push_back(MakeDirection(echelon.row(r).transpose(), scaled, names, threshold));
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const NullDirection& x, const NullDirection& y) {
    return x.components.front().first < y.components.front().first;
  });
  return out;
}

// Khalil's base parameters: the first `rank` pivots of QR with column pivoting are identifiable; every other
// column j is absorbed as J_s[:, j] = sum_i C_ij J_s[:, i] with C = R11^-1 R12, in parameter units
// c_ij = C_ij * scale_i / scale_j (from J[:, k] = J_s[:, k] / scale_k).
void ChooseSubset(const ScaledJacobian& scaled, int rank, const ObservabilityOptions& options,
                  ObservabilityReport* report) {
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(scaled.full);
  const Eigen::Index columns = scaled.full.cols();
  const Eigen::VectorXd diagonal = qr.matrixQR().diagonal().cwiseAbs();
  // Strictly above: an all-zero matrix (R_00 = 0) has pivot rank 0.
  report->pivot_rank = diagonal.size() > 0 ? RankAbove(diagonal, options.relative_cutoff * diagonal[0]) : 0;

  const auto& pivots = qr.colsPermutation().indices();
  std::vector<bool> identifiable(columns, false);
  for (int k = 0; k < rank; ++k) identifiable[pivots[k]] = true;
  for (int c = 0; c < columns; ++c) {
    (identifiable[c] ? report->identifiable_columns : report->unidentifiable_columns).push_back(c);
  }

  const Eigen::Index rest = columns - rank;
  Eigen::MatrixXd coefficients = Eigen::MatrixXd::Zero(rank, rest);
  if (rank > 0 && rest > 0) {
    coefficients = qr.matrixQR().topLeftCorner(rank, rank).triangularView<Eigen::Upper>().solve(
        qr.matrixQR().topRightCorner(rank, rest));
  }
  std::vector<Regrouping> regroupings;
  for (Eigen::Index j = 0; j < rest; ++j) {
    Regrouping regrouping;
    regrouping.column = pivots[rank + j];
    const double scale_j = scaled.scales[regrouping.column];
    // A zero column has no effect to absorb.
    if (scale_j > 0.0) {
      for (int i = 0; i < rank; ++i) {
        // Scaled coefficients relate unit columns: below the threshold they are rounding, whatever the units.
        if (std::abs(coefficients(i, j)) < options.name_coefficient_threshold) continue;
        const int column_i = pivots[i];
        regrouping.absorbed_into.emplace_back(column_i, coefficients(i, j) * scaled.scales[column_i] / scale_j);
      }
      std::sort(regrouping.absorbed_into.begin(), regrouping.absorbed_into.end());
    }
    regroupings.push_back(regrouping);
  }
  std::sort(regroupings.begin(), regroupings.end(),
            [](const Regrouping& x, const Regrouping& y) { return x.column < y.column; });
  report->regroupings = regroupings;
}

}  // namespace

ObservabilityReport AnalyseObservability(const Eigen::MatrixXd& jacobian, const std::vector<std::string>& names,
                                         int num_poses, const ObservabilityOptions& options) {
  CheckFinite(jacobian, "observability");
  if (names.size() != static_cast<size_t>(jacobian.cols())) {
    throw std::invalid_argument("observability: " + std::to_string(names.size()) + " names for " +
                                std::to_string(jacobian.cols()) + " columns");
  }
  if (num_poses < 1) throw std::invalid_argument("observability: num_poses must be at least 1");

  ObservabilityReport report;
  report.rows = static_cast<int>(jacobian.rows());
  report.columns = static_cast<int>(jacobian.cols());
  const ScaledJacobian scaled = Scale(jacobian);
  const ScaledSvd svd = Decompose(scaled, true);
  report.column_scales = scaled.scales;
  report.singular_values = svd.singular_values;
  report.cutoff = options.relative_cutoff * svd.singular_values[0];
  // Strictly above the cut-off: an all-zero matrix (s_1 = 0) has rank 0.
  report.rank = RankAbove(svd.singular_values, report.cutoff);
  FillIndices(svd.singular_values, report.rank, num_poses, &report);
  report.unidentifiable = NullDirections(scaled, svd, report.rank, names, options.name_coefficient_threshold);
  ChooseSubset(scaled, report.rank, options, &report);
  return report;
}

Eigen::MatrixXd PseudoInverseCovariance(const Eigen::MatrixXd& weighted_jacobian,
                                        const ObservabilityOptions& options) {
  CheckFinite(weighted_jacobian, "covariance");
  const ScaledJacobian scaled = Scale(weighted_jacobian);
  const ScaledSvd svd = Decompose(scaled, false);
  const Eigen::Index columns = weighted_jacobian.cols();
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(columns, columns);
  const double s1 = svd.singular_values[0];
  if (s1 == 0.0) return covariance;
  const int rank = RankAbove(svd.singular_values, options.relative_cutoff * s1);
  const Eigen::MatrixXd v = svd.v.leftCols(rank);
  const Eigen::VectorXd inverse_squares = svd.singular_values.head(rank).array().square().inverse();
  const Eigen::MatrixXd scaled_covariance = v * inverse_squares.asDiagonal() * v.transpose();
  // Back to the parameters: p = diag(scales) p_scaled.
  for (size_t i = 0; i < scaled.nonzero.size(); ++i) {
    for (size_t j = 0; j < scaled.nonzero.size(); ++j) {
      const int ci = scaled.nonzero[i];
      const int cj = scaled.nonzero[j];
      covariance(ci, cj) = scaled.scales[ci] * scaled_covariance(static_cast<Eigen::Index>(i),
                                                                static_cast<Eigen::Index>(j)) * scaled.scales[cj];
    }
  }
  return covariance;
}

}  // namespace rmc

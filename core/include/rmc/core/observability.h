// What a set of measurements can and cannot tell about the parameters: the singular values of the column-scaled
// identification Jacobian, the observability indices, the unidentifiable directions named as parameter
// combinations, and the identifiable subset (Khalil's base parameters).
//
// References: Sun and Hollerbach (ICRA 2008) for the indices O1-O5, computed from the singular values of J (never
// of J^T J, whose singular values are the squares); Khalil, Gautier and Enguehard (Robotica 1991) for QR with column
// pivoting. Details and the choice of cut-off: docs/observability.md.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace rmc {

struct ObservabilityOptions {
  // A scaled singular value s_i counts as zero when s_i <= relative_cutoff * s_1. The default sits far above the
  // rounding of a Jacobian computed in double (about 1e-15 s_1) and far below any direction real data identifies.
  double relative_cutoff = 1e-10;
  // Coefficients of a null direction smaller than this (after normalising the largest to 1) are left out of its
  // name: they are rounding, not part of the combination.
  double name_coefficient_threshold = 1e-6;
};

// One direction of parameter space that the measurements do not see, in the units of the parameters: a change dp
// with J dp = 0 to within the cut-off. The directions together span the numerical null space (the right singular
// vectors of the scaled Jacobian at or below the cut-off, mapped back by diag(column_scales)), with the basis
// rotated to reduced row echelon form so that independent dependencies come out as separate, readable names.
struct NullDirection {
  // |J_scaled u| for the unit vector u of this direction in scaled coordinates: the singular value itself when the
  // null space is one-dimensional, a value between the null singular values otherwise; 0 for a zero column.
  double scaled_singular_value = 0.0;
  // (column, coefficient), largest |coefficient| first, normalised so the largest is +1.
  std::vector<std::pair<int, double>> components;
  // "d[2] - d[3]", "alpha[6]", "theta[1] + 0.5 base.yaw": the combination whose change the data cannot see.
  std::string name;
};

// How a parameter left out of the identifiable subset is absorbed: its effect equals that of the identifiable
// parameters with these coefficients, so identifying b_i = p_i + sum_j c_ij p_j is what the data allow.
struct Regrouping {
  int column = -1;                                   // the unidentifiable parameter
  std::vector<std::pair<int, double>> absorbed_into;  // (identifiable column, coefficient)
};

struct ObservabilityReport {
  int rows = 0;
  int columns = 0;
  Eigen::VectorXd column_scales;     // 1 / |J column| (0 for a zero column); J_scaled = J * diag(column_scales)
  Eigen::VectorXd singular_values;   // of J_scaled, descending
  double cutoff = 0.0;               // absolute: relative_cutoff * s_1
  int rank = 0;                      // singular values above the cut-off
  // |R_ii| > relative_cutoff * |R_00| in QR with column pivoting of J_scaled. It may differ from `rank` when a
  // singular value sits near the cut-off; `rank` then decides how many pivots are identifiable.
  int pivot_rank = 0;
  double condition_number = 0.0;     // s_1 / s_rank (of the identifiable part); infinity if rank is 0
  // Observability indices over the first `rank` singular values (m = rank, n = number of poses):
  double o1 = 0.0;  // Borm and Menq: (s_1 ... s_m)^(1/m) / sqrt(n)
  double o2 = 0.0;  // Driels and Pathre: s_m / s_1
  double o3 = 0.0;  // Nahvi, Hollerbach and Hayward: s_m
  double o4 = 0.0;  // Nahvi and Hollerbach, noise amplification: s_m^2 / s_1
  double o5 = 0.0;  // 1 / sum(1 / s_i)
  // columns - rank directions (zero columns alone, each as its own name), ordered by their leading column.
  std::vector<NullDirection> unidentifiable;
  std::vector<int> identifiable_columns;      // the base-parameter subset (QR with column pivoting), in column order
  std::vector<int> unidentifiable_columns;    // the rest, in column order
  std::vector<Regrouping> regroupings;        // one per unidentifiable column
};

// jacobian: the stacked identification Jacobian (rows: measurements, columns: parameters); names: one per column;
// num_poses: how many configurations the rows come from (for O1). Throws std::invalid_argument on an empty matrix,
// names.size() != columns, num_poses < 1 or a non-finite entry. With rank 0 the indices are 0.
ObservabilityReport AnalyseObservability(const Eigen::MatrixXd& jacobian, const std::vector<std::string>& names,
                                         int num_poses, const ObservabilityOptions& options = {});

// Covariance of the least-squares estimate on the identifiable subspace, sigma^2 (J^T J)^+ computed from the SVD of
// the scaled Jacobian with the same cut-off (the pseudo-inverse: unidentifiable directions get zero variance and
// must be reported as such, not as "certain"). jacobian must already be weighted so that its residuals have unit
// variance; the result is in the parameters' units. It equals (J^T J)^-1 at full rank; when rank-deficient it is
// diag(s) (J_s^T J_s)^+ diag(s), the pseudo-inverse in the column-scaled metric (independent of the units chosen
// for the parameters, unlike the plain Moore-Penrose inverse of J^T J). Throws std::invalid_argument on an empty
// matrix or a non-finite entry.
Eigen::MatrixXd PseudoInverseCovariance(const Eigen::MatrixXd& weighted_jacobian,
                                        const ObservabilityOptions& options = {});

}  // namespace rmc

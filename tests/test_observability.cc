// Observability against independent truth: matrices built with known singular values and known dependencies, and
// the robots of config/robots, whose null directions follow from their geometry (derived in each test) and agree
// with the independent numpy study of /work/shared/reference/identifiability-notes.md.
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "rmc/core/convention_conversion.h"
#include "rmc/core/jacobian.h"
#include "rmc/core/observability.h"
#include "rmc/core/parameters.h"
#include "robot_fixtures.h"

namespace rmc {
namespace {

using ::testing::ElementsAre;
using ::testing::ElementsAreArray;

// Products of a few orthogonal matrices and an SVD of a matrix with condition number 500: rounding ~1e-14.
constexpr double kExactTolerance = 1e-12;
// A direction the analysis calls null must be invisible to rounding: |J dp| / (|J| |dp|) of a double Jacobian.
constexpr double kNullTolerance = 1e-13;
constexpr double kCovarianceTolerance = 1e-10;
// The robots are sampled at this many configurations: the notes' study used 60 as well.
constexpr int kNumPoses = 60;

Eigen::MatrixXd RandomMatrix(int rows, int cols, std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd m(rows, cols);
  for (int c = 0; c < cols; ++c) {
    for (int r = 0; r < rows; ++r) m(r, c) = normal(rng);
  }
  return m;
}

// rows x cols with orthonormal columns: the Q of a Householder QR of a random matrix.
Eigen::MatrixXd RandomOrthonormalColumns(int rows, int cols, std::mt19937& rng) {
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(RandomMatrix(rows, cols, rng));
  return qr.householderQ() * Eigen::MatrixXd::Identity(rows, cols);
}

// Sylvester's Hadamard matrix of order 2^k, divided by its norm so that it is orthogonal. Every entry has the same
// magnitude, so U diag(s) H has columns of one and the same norm: column scaling divides all of them by one number
// and the scaled singular values are known exactly.
Eigen::MatrixXd OrthogonalHadamard(int order) {
  Eigen::MatrixXd h = Eigen::MatrixXd::Ones(1, 1);
  while (h.rows() < order) {
    const Eigen::Index n = h.rows();
    Eigen::MatrixXd next(2 * n, 2 * n);
    next << h, h, h, -h;
    h = next;
  }
  return h / std::sqrt(static_cast<double>(order));
}

std::vector<std::string> NumberedNames(const std::string& stem, int count) {
  std::vector<std::string> names;
  for (int i = 1; i <= count; ++i) names.push_back(stem + "[" + std::to_string(i) + "]");
  return names;
}

std::vector<std::string> DirectionNames(const ObservabilityReport& report) {
  std::vector<std::string> names;
  for (const NullDirection& direction : report.unidentifiable) names.push_back(direction.name);
  return names;
}

// Whatever the matrix: every reported null direction is one (J dp = 0), there are columns - rank of them, and
// every regrouping reproduces its column from the identifiable ones.
void ExpectConsistent(const Eigen::MatrixXd& J, const ObservabilityReport& report) {
  ASSERT_EQ(static_cast<int>(report.unidentifiable.size()), report.columns - report.rank);
  ASSERT_EQ(static_cast<int>(report.identifiable_columns.size()), report.rank);
  ASSERT_EQ(report.regroupings.size(), report.unidentifiable_columns.size());
  for (const NullDirection& direction : report.unidentifiable) {
    Eigen::VectorXd dp = Eigen::VectorXd::Zero(J.cols());
    for (const auto& [column, coefficient] : direction.components) dp[column] = coefficient;
    EXPECT_DOUBLE_EQ(direction.components.front().second, 1.0) << direction.name;
    EXPECT_LE((J * dp).norm(), kNullTolerance * J.norm() * dp.norm()) << direction.name;
  }
  for (const Regrouping& regrouping : report.regroupings) {
    Eigen::VectorXd absorbed = Eigen::VectorXd::Zero(J.rows());
    for (const auto& [column, coefficient] : regrouping.absorbed_into) absorbed += coefficient * J.col(column);
    EXPECT_LE((J.col(regrouping.column) - absorbed).norm(), kNullTolerance * J.norm()) << regrouping.column;
  }
}

// --- Matrices with known answers ---------------------------------------------------------------------------------

TEST(Observability, IndicesComeFromTheSingularValuesOfTheColumnScaledJacobian) {
  std::mt19937 rng(1);
  constexpr int kRows = 20;
  constexpr int kNumPosesHere = 5;  // "poses" of 4 rows each
  const std::vector<double> s = {5, 3, 2, 1, 0.5, 0.25, 0.1, 0.01};
  const int n = static_cast<int>(s.size());
  const Eigen::VectorXd sv = Eigen::Map<const Eigen::VectorXd>(s.data(), n);
  const Eigen::MatrixXd A = RandomOrthonormalColumns(kRows, n, rng) * sv.asDiagonal() * OrthogonalHadamard(n);
  // Every column of A has norm sqrt(sum s^2 / n); J gives them units as different as mm and rad.
  const double column_norm = std::sqrt(sv.squaredNorm() / n);
  const Eigen::VectorXd units = (Eigen::VectorXd(n) << 1e-3, 1, 10, 0.5, 2, 1e2, 3, 0.1).finished();
  const Eigen::MatrixXd J = A * units.asDiagonal();

  const ObservabilityReport report = AnalyseObservability(J, NumberedNames("p", n), kNumPosesHere);
  const Eigen::VectorXd expected = sv / column_norm;
  ASSERT_EQ(report.singular_values.size(), n);
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(report.singular_values[i], expected[i], kExactTolerance * expected[i]) << i;
    EXPECT_NEAR(report.column_scales[i], 1.0 / (column_norm * units[i]), kExactTolerance * report.column_scales[i]);
  }
  EXPECT_EQ(report.rank, n);
  EXPECT_EQ(report.pivot_rank, n);
  EXPECT_NEAR(report.cutoff, 1e-10 * expected[0], kExactTolerance * report.cutoff);
  EXPECT_NEAR(report.condition_number, 500.0, 500.0 * kExactTolerance);
  // By hand: O1 = (prod s_i)^(1/m) / sqrt(n_poses) etc., for the scaled values s_i / column_norm.
  const double product = 5 * 3 * 2 * 1 * 0.5 * 0.25 * 0.1 * 0.01;  // 0.00375
  const double o1 = std::pow(product, 1.0 / n) / column_norm / std::sqrt(5.0);
  const double sum_inverse = (1 / 5.0 + 1 / 3.0 + 1 / 2.0 + 1 + 2 + 4 + 10 + 100) * column_norm;
  EXPECT_NEAR(report.o1, o1, kExactTolerance * o1);
  EXPECT_NEAR(report.o2, 0.01 / 5, kExactTolerance * 0.002);
  EXPECT_NEAR(report.o3, 0.01 / column_norm, kExactTolerance * report.o3);
  EXPECT_NEAR(report.o4, 0.01 * 0.01 / 5 / column_norm, kExactTolerance * report.o4);
  EXPECT_NEAR(report.o5, 1 / sum_inverse, kExactTolerance * report.o5);
  EXPECT_TRUE(report.unidentifiable.empty());
  EXPECT_THAT(report.identifiable_columns, ElementsAre(0, 1, 2, 3, 4, 5, 6, 7));
  EXPECT_TRUE(report.regroupings.empty());
}

TEST(Observability, ValuesAtOrBelowTheCutoffAreLeftOutOfRankAndIndices) {
  std::mt19937 rng(2);
  const std::vector<double> s = {4, 2, 1, 0.5, 0.25, 0.125, 1e-12, 0};  // 1e-12 / 4 is below the 1e-10 cut-off
  const int n = static_cast<int>(s.size());
  const Eigen::VectorXd sv = Eigen::Map<const Eigen::VectorXd>(s.data(), n);
  const Eigen::MatrixXd J = RandomOrthonormalColumns(12, n, rng) * sv.asDiagonal() * OrthogonalHadamard(n);
  const double column_norm = std::sqrt(sv.squaredNorm() / n);

  const ObservabilityReport report = AnalyseObservability(J, NumberedNames("p", n), 3);
  EXPECT_EQ(report.rank, 6);
  EXPECT_EQ(report.pivot_rank, 6);
  EXPECT_NEAR(report.condition_number, 4 / 0.125, 32 * kExactTolerance);
  EXPECT_NEAR(report.o2, 0.125 / 4, kExactTolerance);
  EXPECT_NEAR(report.o3, 0.125 / column_norm, kExactTolerance);
  const double o1 = std::pow(4 * 2 * 1 * 0.5 * 0.25 * 0.125, 1.0 / 6) / column_norm / std::sqrt(3.0);
  EXPECT_NEAR(report.o1, o1, kExactTolerance * o1);
  ASSERT_EQ(report.unidentifiable.size(), 2u);
  for (const NullDirection& direction : report.unidentifiable) {
    EXPECT_LE(direction.scaled_singular_value, report.cutoff) << direction.name;
  }
  EXPECT_EQ(report.identifiable_columns.size(), 6u);
  EXPECT_EQ(report.unidentifiable_columns.size(), 2u);
}

TEST(Observability, TwoEqualColumnsAreOneNullDirectionAndOneRegrouping) {
  // The paper's d2/d3 coupling in its simplest form: two parameters that move the measurements identically.
  std::mt19937 rng(3);
  Eigen::MatrixXd J = RandomMatrix(30, 4, rng);
  J.col(2) = J.col(1);
  const std::vector<std::string> names = {"theta[1]", "d[2]", "d[3]", "a[1]"};

  const ObservabilityReport report = AnalyseObservability(J, names, 10);
  ExpectConsistent(J, report);
  EXPECT_EQ(report.rank, 3);
  ASSERT_EQ(report.unidentifiable.size(), 1u);
  const NullDirection& direction = report.unidentifiable[0];
  // Convention: the largest coefficient is +1, equal magnitudes go to the lower column.
  EXPECT_EQ(direction.name, "d[2] - d[3]");
  ASSERT_EQ(direction.components.size(), 2u);
  EXPECT_EQ(direction.components[0].first, 1);
  EXPECT_EQ(direction.components[1].first, 2);
  EXPECT_NEAR(direction.components[1].second, -1.0, kExactTolerance);
  EXPECT_LE(direction.scaled_singular_value, 1e-14);
  // Exactly one of d[2], d[3] is identifiable, and it absorbs the other with coefficient 1 (b = d2 + d3: the
  // paper's observation that the identified sum was right while the split was not).
  const bool kept_d2 = report.identifiable_columns == std::vector<int>{0, 1, 3};
  const bool kept_d3 = report.identifiable_columns == std::vector<int>{0, 2, 3};
  ASSERT_TRUE(kept_d2 || kept_d3);
  ASSERT_EQ(report.regroupings.size(), 1u);
  EXPECT_EQ(report.regroupings[0].column, kept_d2 ? 2 : 1);
  ASSERT_EQ(report.regroupings[0].absorbed_into.size(), 1u);
  EXPECT_EQ(report.regroupings[0].absorbed_into[0].first, kept_d2 ? 1 : 2);
  EXPECT_NEAR(report.regroupings[0].absorbed_into[0].second, 1.0, kExactTolerance);
}

TEST(Observability, ProportionalColumnsAreNamedAndRegroupedInParameterUnits) {
  // d[3]'s column is twice d[2]'s: scaled, the two are equal, but a change dd2 = 1, dd3 = -0.5 is what cancels.
  std::mt19937 rng(4);
  Eigen::MatrixXd J = RandomMatrix(30, 3, rng);
  J.col(2) = 2.0 * J.col(1);
  const ObservabilityReport report = AnalyseObservability(J, {"a[1]", "d[2]", "d[3]"}, 10);
  ExpectConsistent(J, report);
  EXPECT_THAT(DirectionNames(report), ElementsAre("d[2] - 0.5 d[3]"));
  ASSERT_EQ(report.regroupings.size(), 1u);
  const Regrouping& regrouping = report.regroupings[0];
  ASSERT_EQ(regrouping.absorbed_into.size(), 1u);
  // J_d3 = 2 J_d2, so d2 absorbs d3 with 2, or d3 absorbs d2 with 0.5.
  EXPECT_NEAR(regrouping.absorbed_into[0].second, regrouping.column == 2 ? 2.0 : 0.5, kExactTolerance);
}

TEST(Observability, ZeroColumnsAreNamedAloneAndGetScaleZero) {
  std::mt19937 rng(5);
  Eigen::MatrixXd J = RandomMatrix(12, 4, rng);
  J.col(1).setZero();                                   // exactly zero
  J.col(3) = 1e-17 * RandomMatrix(12, 1, rng).col(0);  // rounding of a zero, as a closed form leaves it
  const ObservabilityReport report = AnalyseObservability(J, {"a[1]", "alpha[6]", "d[1]", "theta[6]"}, 4);
  ExpectConsistent(J, report);
  EXPECT_EQ(report.rank, 2);
  EXPECT_EQ(report.column_scales[1], 0.0);
  EXPECT_EQ(report.column_scales[3], 0.0);
  EXPECT_EQ(report.singular_values[2], 0.0);
  EXPECT_EQ(report.singular_values[3], 0.0);
  EXPECT_THAT(DirectionNames(report), ElementsAre("alpha[6]", "theta[6]"));
  for (const NullDirection& direction : report.unidentifiable) EXPECT_EQ(direction.scaled_singular_value, 0.0);
  EXPECT_THAT(report.identifiable_columns, ElementsAre(0, 2));
  EXPECT_THAT(report.unidentifiable_columns, ElementsAre(1, 3));
  for (const Regrouping& regrouping : report.regroupings) EXPECT_TRUE(regrouping.absorbed_into.empty());
}

TEST(Observability, AZeroColumnAndTwoEqualColumnsAreTwoCleanNames) {
  // A two-dimensional null space spanned by {p[3]} and {p[1] - p[2]}: reported as those two, not as mixtures.
  std::mt19937 rng(6);
  Eigen::MatrixXd J = RandomMatrix(15, 5, rng);
  J.col(1) = J.col(0);
  J.col(2).setZero();
  const ObservabilityReport report = AnalyseObservability(J, NumberedNames("p", 5), 5);
  ExpectConsistent(J, report);
  EXPECT_EQ(report.rank, 3);
  EXPECT_THAT(DirectionNames(report), ElementsAre("p[1] - p[2]", "p[3]"));
}

TEST(Observability, ANullSubspaceIsReportedInReducedRowEchelonForm) {
  // Three dependencies that share a parameter (p7), none a zero column: J = R (I - N N^+) has exactly the null
  // space span(N), and no two columns are proportional, so the SVD returns an arbitrary orthonormal basis of that
  // span (its three singular values are all ~1e-16). The report must give the span's reduced row echelon form,
  // which is what the columns of N were written in.
  std::mt19937 rng(7);
  Eigen::MatrixXd N = Eigen::MatrixXd::Zero(8, 3);
  N(0, 0) = 1.0, N(1, 0) = -1.0, N(6, 0) = 0.5;   // p1 - p2 + 0.5 p7
  N(2, 1) = 1.0, N(3, 1) = 1.0, N(6, 1) = 0.25;   // p3 + p4 + 0.25 p7
  N(4, 2) = 1.0, N(5, 2) = -0.5, N(6, 2) = -1.0;  // p5 - 0.5 p6 - p7
  const Eigen::MatrixXd projector = N * (N.transpose() * N).inverse() * N.transpose();
  const Eigen::MatrixXd J = RandomMatrix(40, 8, rng) * (Eigen::MatrixXd::Identity(8, 8) - projector);
  const ObservabilityReport report = AnalyseObservability(J, NumberedNames("p", 8), 10);
  ExpectConsistent(J, report);
  EXPECT_EQ(report.rank, 5);
  // Largest coefficient first, p5 before p7 at equal size.
  EXPECT_THAT(DirectionNames(report),
              ElementsAre("p[1] - p[2] + 0.5 p[7]", "p[3] + p[4] + 0.25 p[7]", "p[5] - p[7] - 0.5 p[6]"));
}

TEST(Observability, OverlappingDependenciesGetTheCanonicalEarliestPivots) {
  // Three equal columns: the null space {x : x1 + x2 + x3 = 0} has many sparse bases. The reduced row echelon
  // form is unique for a subspace, so the names are too: pivots on the earliest columns, p[3] expressing the rest.
  for (unsigned seed = 20; seed < 25; ++seed) {
    // Each matrix makes the SVD return a different basis of the same null space; the names must not change.
    std::mt19937 rng(seed);
    Eigen::MatrixXd J = RandomMatrix(20, 5, rng);
    J.col(1) = J.col(0);
    J.col(2) = J.col(0);
    const ObservabilityReport report = AnalyseObservability(J, NumberedNames("p", 5), 4);
    ExpectConsistent(J, report);
    EXPECT_THAT(DirectionNames(report), ElementsAre("p[1] - p[3]", "p[2] - p[3]")) << seed;
  }
}

TEST(Observability, AnAllZeroMatrixHasRankZero) {
  const ObservabilityReport report = AnalyseObservability(Eigen::MatrixXd::Zero(6, 3), NumberedNames("p", 3), 2);
  EXPECT_EQ(report.rank, 0);
  EXPECT_EQ(report.pivot_rank, 0);
  EXPECT_EQ(report.condition_number, std::numeric_limits<double>::infinity());
  EXPECT_EQ(report.o1, 0.0);
  EXPECT_EQ(report.o5, 0.0);
  EXPECT_THAT(DirectionNames(report), ElementsAre("p[1]", "p[2]", "p[3]"));
  EXPECT_TRUE(report.identifiable_columns.empty());
  EXPECT_THAT(report.unidentifiable_columns, ElementsAre(0, 1, 2));
}

TEST(Observability, RefusesInvalidInput) {
  const Eigen::MatrixXd J = Eigen::MatrixXd::Identity(4, 3);
  const std::vector<std::string> names = NumberedNames("p", 3);
  EXPECT_THROW(AnalyseObservability(J, NumberedNames("p", 2), 1), std::invalid_argument);
  EXPECT_THROW(AnalyseObservability(J, names, 0), std::invalid_argument);
  EXPECT_THROW(AnalyseObservability(Eigen::MatrixXd(0, 0), {}, 1), std::invalid_argument);
  EXPECT_THROW(AnalyseObservability(Eigen::MatrixXd(4, 0), {}, 1), std::invalid_argument);
  Eigen::MatrixXd bad = J;
  bad(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(AnalyseObservability(bad, names, 1), std::invalid_argument);
  EXPECT_THROW(PseudoInverseCovariance(bad), std::invalid_argument);
  bad(1, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(AnalyseObservability(bad, names, 1), std::invalid_argument);
  EXPECT_THROW(PseudoInverseCovariance(Eigen::MatrixXd(0, 3)), std::invalid_argument);
}

// --- Covariance --------------------------------------------------------------------------------------------------

TEST(PseudoInverseCovariance, EqualsTheInverseNormalMatrixAtFullRank) {
  std::mt19937 rng(9);
  Eigen::MatrixXd J = RandomMatrix(50, 6, rng);
  // Columns in units a thousand apart (m and mm, rad and mrad): the scaling must not change the answer.
  J.col(1) *= 1e3;
  J.col(4) *= 1e-3;
  const Eigen::MatrixXd direct = (J.transpose() * J).llt().solve(Eigen::MatrixXd::Identity(6, 6));
  const Eigen::MatrixXd covariance = PseudoInverseCovariance(J);
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      const double scale = std::sqrt(direct(i, i) * direct(j, j));  // entries relative to their own variances
      EXPECT_NEAR(covariance(i, j), direct(i, j), kCovarianceTolerance * scale) << i << "," << j;
    }
  }
}

TEST(PseudoInverseCovariance, GivesZeroVarianceAlongANullDirection) {
  std::mt19937 rng(10);
  Eigen::MatrixXd J = RandomMatrix(40, 5, rng);
  J.col(3) = J.col(2);   // d2 and d3 as in the paper
  J.col(4).setZero();    // alpha6 under position measurements
  const Eigen::MatrixXd covariance = PseudoInverseCovariance(J);
  const double size = covariance.diagonal().maxCoeff();
  // Var(p2 - p3) = 0: the minimum-norm estimate splits the pair's sum evenly (the paper's -33.5 and -33.5), and
  // the data say nothing about the difference. A zero column has no variance at all.
  Eigen::VectorXd difference = Eigen::VectorXd::Zero(5);
  difference[2] = 1.0;
  difference[3] = -1.0;
  EXPECT_LE(std::abs(difference.dot(covariance * difference)), kCovarianceTolerance * size);
  EXPECT_EQ(covariance.row(4).norm(), 0.0);
  EXPECT_EQ(covariance.col(4).norm(), 0.0);
  // The identifiable sum p2 + p3 keeps the variance of the single merged parameter: fit with columns {0, 1, 2}.
  Eigen::MatrixXd merged(J.rows(), 3);
  merged << J.col(0), J.col(1), J.col(2);
  const Eigen::MatrixXd merged_covariance = (merged.transpose() * merged).inverse();
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(5);
  sum[2] = sum[3] = 1.0;
  EXPECT_NEAR(sum.dot(covariance * sum), merged_covariance(2, 2), kCovarianceTolerance * merged_covariance(2, 2));
  EXPECT_NEAR(covariance(0, 0), merged_covariance(0, 0), kCovarianceTolerance * merged_covariance(0, 0));
  // Whatever generalised inverse, J C J^T is the projector onto the range of J: here that of `merged`.
  const Eigen::MatrixXd projector = merged * merged_covariance * merged.transpose();
  EXPECT_LT((J * covariance * J.transpose() - projector).cwiseAbs().maxCoeff(), kCovarianceTolerance);
}

// --- The robots --------------------------------------------------------------------------------------------------

std::vector<std::string> ParameterNames(const RobotModel& model) {
  std::vector<std::string> names;
  for (const ParameterInfo& info : DescribeGeometry(model)) {
    if (info.is_model_parameter) names.push_back(info.name);
  }
  return names;
}

// The closed-form identification Jacobian of the model's parameters, stacked over random configurations.
Eigen::MatrixXd StackedJacobian(const RobotModel& model, MeasuredQuantity quantity, unsigned seed) {
  const IdentificationJacobian jacobian(model, ModelParameterIndices(model));
  const int rows = RowsOf(quantity);
  Eigen::MatrixXd stacked(kNumPoses * rows, jacobian.num_columns());
  Eigen::MatrixXd block;
  std::mt19937 rng(seed);
  for (int k = 0; k < kNumPoses; ++k) {
    const std::vector<double> q = testing::RandomConfiguration(model, rng);
    jacobian.Compute(q.data(), quantity, &block);
    stacked.middleRows(k * rows, rows) = block;
  }
  return stacked;
}

ObservabilityReport Analyse(const RobotModel& model, MeasuredQuantity quantity, unsigned seed = 42) {
  const Eigen::MatrixXd J = StackedJacobian(model, quantity, seed);
  ObservabilityReport report = AnalyseObservability(J, ParameterNames(model), kNumPoses);
  ExpectConsistent(J, report);
  return report;
}

int Column(const RobotModel& model, const std::string& name) {
  const std::vector<std::string> names = ParameterNames(model);
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

TEST(ObservabilityOfRobots, KukaPositionsSee19Of24Parameters) {
  // The notes' numpy study: rank 19 of 24 at 60 random configurations, tool point at the flange centre.
  // Why each of the five is invisible to the flange centre p:
  //  - alpha[6] turns the flange about its own x axis, through p: p does not move (the paper's zero column).
  //  - theta[6] turns about z5, and p = o5 + d6 z5 + a6 x6 lies on z5 because a6 = 0: p does not move.
  //  - d[2] - d[3]: alpha2 = 0, so axes 2 and 3 are parallel and d2 (along z1) and d3 (along z2 = z1) translate
  //    everything beyond in the same direction (the paper's equations 12-17 become equal).
  //  - theta[5] + 0.14 a[5] and alpha[5] - 0.14 d[5]: the wrist. a5 = d5 = 0 put o5 at the wrist centre c and
  //    p = c + d6 z5. theta5 turns p about z4 through c: dp = d6 z4 x z5 = d6 x5 (alpha5 = 90 deg), which is a5's
  //    dp = x5 times d6 = -0.14; alpha5 turns p about x5 through c: dp = d6 x5 x z5 = -d6 y5 = -d6 z4, which is
  //    d5's dp = z4 times -d6 = 0.14. These come from the wrist offsets being zero, not from the parallel axes;
  //    the notes list them as "combinations inside {d2 - d3, theta5, alpha5}" (an SVD basis mixes them).
  const RobotModel kuka = testing::LoadConfigRobot("kuka_kr15_2");
  ASSERT_DOUBLE_EQ(kuka.links[5].d, -0.14);
  const ObservabilityReport report = Analyse(kuka, MeasuredQuantity::kPosition);
  EXPECT_EQ(report.rows, 3 * kNumPoses);
  EXPECT_EQ(report.columns, 24);
  EXPECT_EQ(report.rank, 19);
  EXPECT_EQ(report.pivot_rank, 19);
  EXPECT_THAT(DirectionNames(report), ElementsAre("d[2] - d[3]", "theta[5] + 0.14 a[5]", "alpha[5] - 0.14 d[5]",
                                                  "theta[6]", "alpha[6]"));
  // The coefficients themselves, not only their printing: -d6 and +d6 as derived above.
  EXPECT_NEAR(report.unidentifiable[1].components[1].second, -kuka.links[5].d, 1e-12);
  EXPECT_NEAR(report.unidentifiable[2].components[1].second, kuka.links[5].d, 1e-12);
  EXPECT_EQ(report.column_scales[Column(kuka, "theta[6]")], 0.0);
  EXPECT_EQ(report.column_scales[Column(kuka, "alpha[6]")], 0.0);
  // The smallest kept singular value is far above the cut-off: the rank does not hang on the choice of 1e-10.
  EXPECT_GT(report.singular_values[18], 1e-3 * report.singular_values[0]);
  EXPECT_LT(report.singular_values[19], 1e-14 * report.singular_values[0]);
}

TEST(ObservabilityOfRobots, KukaPosesSeeAllButD2MinusD3) {
  // 24 DH values, full pose, no base or tool transform. A complete minimal model of a 6R arm has 4 R + 6 = 30
  // parameters (Everett, Driels and Mooring): the DH chain is 24 of them once the world z axis is taken as axis 1
  // (4 of the 6 base values) and the flange as frame 6 (4 of the 6 tool values), so a DH chain with no parallel
  // consecutive axes identifies all 24. Pose measurements see alpha[6], theta[6] and the wrist rotations (they
  // turn the flange), so the only loss left is the DH degeneracy of parallel axes 2 and 3: d2 - d3 changes no
  // frame beyond joint 3 at all. Hence 23.
  const RobotModel kuka = testing::LoadConfigRobot("kuka_kr15_2");
  const ObservabilityReport report = Analyse(kuka, MeasuredQuantity::kPose);
  EXPECT_EQ(report.rows, 6 * kNumPoses);
  EXPECT_EQ(report.rank, 23);
  EXPECT_EQ(report.pivot_rank, 23);
  EXPECT_THAT(DirectionNames(report), ElementsAre("d[2] - d[3]"));
  ASSERT_EQ(report.unidentifiable_columns.size(), 1u);
  const int d2 = Column(kuka, "d[2]");
  const int d3 = Column(kuka, "d[3]");
  EXPECT_TRUE(report.unidentifiable_columns[0] == d2 || report.unidentifiable_columns[0] == d3);
}

TEST(ObservabilityOfRobots, AHayatiJoint2RemovesTheParallelAxisDependency) {
  // The check on the derivation above: with beta2 in place of d2 (robot_model.h) nothing is left for pose
  // measurements, and positions lose only the four flange and wrist directions.
  const RobotModel kuka = ToHayati(testing::LoadConfigRobot("kuka_kr15_2"), 2);
  const ObservabilityReport pose = Analyse(kuka, MeasuredQuantity::kPose);
  EXPECT_EQ(pose.rank, 24);
  EXPECT_TRUE(pose.unidentifiable.empty());
  const ObservabilityReport position = Analyse(kuka, MeasuredQuantity::kPosition);
  EXPECT_EQ(position.rank, 20);
  EXPECT_THAT(DirectionNames(position),
              ElementsAre("theta[5] + 0.14 a[5]", "alpha[5] - 0.14 d[5]", "theta[6]", "alpha[6]"));
}

TEST(ObservabilityOfRobots, EveryConfigRobotLosesD2MinusD3UnderPoseMeasurements) {
  // All three have alpha2 = 0 (parallel axes 2 and 3) and no other degeneracy of the DH chain.
  for (const std::string& name : testing::ConfigRobotNames()) {
    const ObservabilityReport report = Analyse(testing::LoadConfigRobot(name), MeasuredQuantity::kPose, 7);
    EXPECT_EQ(report.rank, 23) << name;
    EXPECT_THAT(DirectionNames(report), ElementsAre("d[2] - d[3]")) << name;
  }
}

TEST(ObservabilityOfRobots, PumaPositionsOfTheWristCentreSee15) {
  // The PUMA 560 file has d6 = 0, a6 = 0: the flange centre is the wrist centre c, where axes 4, 5 and 6 meet.
  // Every wrist rotation (theta4..6, and alpha4..6 about x axes through c) leaves c in place: six zero columns.
  // Of the translations, d[2], d[3] (parallel axes) and alpha[3] all move c along one direction: alpha3 turns c
  // about x3 through o3, dp = d4 x3 x z3 = -d4 y3, which is along z2 = -y3 (alpha3 = -90 deg), so alpha3 acts as
  // d[2] and d[3] with the lever d4 = 0.4318. theta3 turns c = o2 + a3 x3 + d4 z3 about z2 = -y3:
  // dp = a3 z3 - d4 x3, that of d[4] (along z3) times a3 and of a[3] (along x3) times -d4.
  // 24 - 6 - 3 = 15; reduced row echelon form writes the span of d2, d3, alpha3 with pivots d[2], d[3].
  const RobotModel puma = testing::LoadConfigRobot("puma560");
  const ObservabilityReport report = Analyse(puma, MeasuredQuantity::kPosition);
  EXPECT_EQ(report.rank, 15);
  EXPECT_THAT(DirectionNames(report),
              ElementsAre("theta[3] + 0.432 a[3] - 0.0203 d[4]", "alpha[3] - 0.432 d[2]", "alpha[3] - 0.432 d[3]",
                          "theta[4]", "alpha[4]", "theta[5]", "alpha[5]", "theta[6]", "alpha[6]"));
}

TEST(ObservabilityOfRobots, ResultsDoNotDependOnTheConfigurationsDrawn) {
  // Generic configurations: other seeds give the same rank and names (the dependencies are identities of the
  // geometry, not accidents of the sample).
  const RobotModel kuka = testing::LoadConfigRobot("kuka_kr15_2");
  const std::vector<std::string> expected = DirectionNames(Analyse(kuka, MeasuredQuantity::kPosition));
  for (unsigned seed : {1u, 2u, 3u}) {
    const ObservabilityReport report = Analyse(kuka, MeasuredQuantity::kPosition, seed);
    EXPECT_EQ(report.rank, 19) << seed;
    EXPECT_THAT(DirectionNames(report), ElementsAreArray(expected)) << seed;
  }
}

TEST(ObservabilityOfRobots, OnePoseHasMoreParametersThanMeasurements) {
  // 3 rows, 24 columns: the null space is 21-dimensional at least, more than the thin SVD's vectors.
  const RobotModel kuka = testing::LoadConfigRobot("kuka_kr15_2");
  const IdentificationJacobian jacobian(kuka, ModelParameterIndices(kuka));
  const double q[6] = {0.3, -1.0, 0.8, 0.2, 0.9, -0.4};
  Eigen::MatrixXd J;
  jacobian.Compute(q, MeasuredQuantity::kPosition, &J);
  const ObservabilityReport report = AnalyseObservability(J, ParameterNames(kuka), 1);
  ExpectConsistent(J, report);
  EXPECT_EQ(report.rank, 3);
  EXPECT_EQ(report.singular_values.size(), 3);
  EXPECT_EQ(report.unidentifiable.size(), 21u);
}

}  // namespace
}  // namespace rmc

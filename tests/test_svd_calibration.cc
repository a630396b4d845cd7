// The classical path (svd_calibration.h) against the ground truth of simulated campaigns set up as the paper's
// Tables 1-3 (Simpson and Hayes, shared/reference/simpson-hayes-rmc-paper.md; their numbers in
// tests/data/seed-tables.csv, a copy of shared/reference/seed-tables.csv).
//
// Two identifications are compared with the paper's tables:
//  - rmc's (CalibrateWithTruncatedSvd): what is identifiable is decided at the nominal geometry, where the
//    dependencies of the parameterisation are exact; the rest is reported as not identifiable and its effect is
//    carried by the parameter kept (Khalil's regrouping), so the true value to compare with is the regrouped one;
//  - the paper's own iteration, written out below from its equation 7 (PaperStyleDeviations): all 24 columns at
//    every iteration's geometry, truncated at the same relative cut-off. It reproduces the paper's Tables 1 and 2 to
//    0.01 um / urad with rmc's KR 15/2 geometry and random configurations (the paper's joint data are not
//    public), which is how we know why the paper printed what it printed.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <Eigen/SVD>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "campaign_fixtures.h"
#include "rmc/core/campaign_simulation.h"
#include "rmc/core/ceres_calibration.h"
#include "rmc/core/deviations.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/jacobian.h"
#include "rmc/core/observability.h"
#include "rmc/core/rigid_transform.h"
#include "rmc/core/ruler_model.h"
#include "rmc/core/svd_calibration.h"
#include "robot_fixtures.h"

namespace rmc {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr double kMicro = 1e-6;  // the paper's unit: um and urad
// Tolerances, m or rad (each one's reason is given where it is used).
constexpr double kTable1Tolerance = 2e-8;          // second order of deviations under 1e-4, held at nominal
constexpr double kTable2Tolerance = 1e-6;          // the same for deviations of 1e-3
constexpr double kTable2D6Tolerance = 4e-6;        // d6 absorbing the second order of theta5's 6.4 mrad
constexpr double kExactTolerance = 1e-12;          // an exact model and noise-free data: rounding
constexpr double kPaperTolerance = 0.01 * kMicro;  // the paper's iteration against its printed tables

// "theta1" (the seed table's spelling) -> "theta[1]" (rmc's).
std::string RmcName(const std::string& name) {
  const size_t digit = name.find_first_of("0123456789");
  return name.substr(0, digit) + "[" + name.substr(digit) + "]";
}

std::vector<Deviation> SeedColumn(const std::string& column) {
  std::vector<Deviation> table = LoadDeviationTable(RMC_SOURCE_DIR "/tests/data/seed-tables.csv", column, kMicro);
  for (Deviation& d : table) d.parameter = RmcName(d.parameter);
  return table;
}

double SeedValue(const std::string& column, const std::string& name) {
  for (const Deviation& d : SeedColumn(column))
    if (d.parameter == name) return d.value;
  ADD_FAILURE() << "no " << name << " in " << column;
  return 0.0;
}

double Value(const RobotModel& model, const std::string& name) {
  return PackGeometry(model)[FindGeometryIndex(model, name)];
}

const ParameterEstimate& Estimate(const CalibrationResult& result, const std::string& name) {
  const int i = FindEstimate(result, name);
  EXPECT_GE(i, 0) << name;
  return result.parameters.at(static_cast<size_t>(std::max(i, 0)));
}

bool Identifiable(const CalibrationResult& result, const std::string& name) {
  return Estimate(result, name).identifiable;
}

std::vector<std::string> DirectionNames(const ObservabilityReport& report) {
  std::vector<std::string> names;
  for (const NullDirection& d : report.unidentifiable) names.push_back(d.name);
  return names;
}

struct Scenario {
  RobotModel nominal;
  RobotModel actual;
  Campaign campaign;
};

// The set-up of the paper's Tables 1 and 2 (section 4.1): the KR 15/2 in standard DH, 24 parameters, the flange
// centre measured absolutely (position only) at 60 configurations drawn within the joint limits.
Scenario KukaAbsolute(const std::string& column, double noise_m, uint64_t seed) {
  Scenario s;
  s.nominal = testing::LoadConfigRobot("kuka_kr15_2");
  s.actual = ApplyDeviations(s.nominal, SeedColumn(column));
  s.campaign.robot_name = s.nominal.name;
  s.campaign.noise.absolute_position_m = noise_m;
  s.campaign.absolute = SimulateAbsoluteCampaign(s.actual, RandomConfigurations(s.nominal, 60, seed), false,
                                                 s.campaign.noise, seed + 100);
  return s;
}

// The set-up of Table 3 (sections 2 and 4.3): the camera of the lab's head on the KR 15/2's flange (150 mm out,
// 20 and 10 mm sideways), three rulers of 80 steps of 10 mm (the Leoben experiment's 80 cm in 1 cm steps), each a
// chord 1.2 m from the base axis at headings 0.6 rad apart, on a table 0.3 m above the base (the line ends 1.27 m
// out; the KR 15/2 reaches 1.57 m); the camera perpendicular to the ruler, rolled differently per placement.
std::vector<RulerPlacement> KukaPlacements(int steps) {
  std::vector<RulerPlacement> placements;
  for (int i = 0; i < 3; ++i) {
    const double towards = -0.6 + 0.6 * i;  // direction of the line's middle from the base axis
    const double heading = towards - M_PI / 2;
    RulerPlacement p;
    p.name = "set-" + std::to_string(i + 1);
    const double half = 0.5 * steps * p.pitch_m;
    p.nominal_pose = {1.2 * std::cos(towards) - half * std::cos(heading),
                      1.2 * std::sin(towards) - half * std::sin(heading), 0.3, 0.0, 0.0, heading};
    p.steps = steps;
    p.camera_roll_rad = 0.6 * i;
    placements.push_back(p);
  }
  return placements;
}

// The paper takes the ruler's orientation as known (the measured edge parallel to the commanded line): the rulers
// lie at their nominal orientation, only their position is off (by the simulator's 2 mm).
SimulationOptions KukaRulerSimulation(uint64_t seed) {
  SimulationOptions options;
  options.seed = seed;
  options.placement_angle_error_rad = 0.0;
  options.teach_posture = {0.0, -0.3, 0.8, 0.0, 1.07, 0.0};  // elbow up, camera down towards the table
  return options;
}

Scenario KukaRelative(const std::string& column, int steps, uint64_t seed) {
  Scenario s;
  s.nominal = testing::WithCamera(testing::LoadConfigRobot("kuka_kr15_2"));
  s.actual = ApplyDeviations(s.nominal, SeedColumn(column));
  s.campaign = SimulateRulerCampaign(s.nominal, s.actual, KukaPlacements(steps), KukaRulerSimulation(seed)).campaign;
  return s;
}

// What an identifiable parameter's estimate must equal for the KR 15/2 flange centre measured absolutely: its true
// deviation plus the effect of the dependent parameters kept at nominal, derived by hand (docs/observability.md):
//   d2 and d3 move the flange alike (alpha2 = 0): the member kept carries d2 + d3;
//   theta5 turns the flange centre about z4 by d6 x5, a5 times d6: theta5 kept carries theta5 + a5 / d6, a5 kept
//   carries a5 + d6 theta5;
//   alpha5 turns it about x5 by -d6 z4, d5 times -d6: d5 kept carries d5 - d6 alpha5, alpha5 kept alpha5 - d5 / d6;
//   theta6 and alpha6 do not move it (a6 = 0): nothing carries them.
// d6 is the true one: the relation holds for the real arm (to first order in the dependent parameters).
std::map<std::string, double> RegroupedTruth(const CalibrationResult& result, const Scenario& s) {
  auto dev = [&](const std::string& name) { return Value(s.actual, name) - Value(s.nominal, name); };
  const double d6 = Value(s.actual, "d[6]");
  std::map<std::string, double> truth;
  for (const ParameterEstimate& p : result.parameters)
    if (p.identifiable) truth[p.name] = dev(p.name);
  auto kept = [&](const std::string& name) { return truth.count(name) > 0; };
  if (kept("d[2]") && !kept("d[3]")) truth["d[2]"] += dev("d[3]");
  if (kept("d[3]") && !kept("d[2]")) truth["d[3]"] += dev("d[2]");
  if (kept("theta[5]") && !kept("a[5]")) truth["theta[5]"] += dev("a[5]") / d6;
  if (kept("a[5]") && !kept("theta[5]")) truth["a[5]"] += d6 * dev("theta[5]");
  if (kept("d[5]") && !kept("alpha[5]")) truth["d[5]"] += -d6 * dev("alpha[5]");
  if (kept("alpha[5]") && !kept("d[5]")) truth["alpha[5]"] += -dev("d[5]") / d6;
  return truth;
}

// The nominal model with the true values of the parameters the result left out: the remaining (identifiable)
// parameters then have an exact true value, and noise-free data must give it back to rounding.
RobotModel NominalWithTruthAtUnidentifiable(const Scenario& s, const CalibrationResult& result,
                                            SvdCalibrationOptions* options) {
  std::vector<double> g = PackGeometry(s.nominal);
  const std::vector<double> truth = PackGeometry(s.actual);
  options->free_parameters.clear();
  for (const ParameterEstimate& p : result.parameters) {
    if (p.identifiable) {
      options->free_parameters.push_back(p.name);
    } else {
      g[p.index] = truth[p.index];
    }
  }
  RobotModel out = s.nominal;
  UnpackGeometry(g, &out);
  return out;
}

// The standard DH structure of the KR 15/2 under position measurements: the five directions of
// docs/observability.md, reported as not identifiable with deviation 0 and sigma 0, one member of each dependent
// pair kept; and the observability module's regrouping coefficients equal the hand-derived ones above.
void ExpectKukaPositionStructure(const CalibrationResult& result, const Scenario& s) {
  EXPECT_EQ(result.observability.rank, 19);
  EXPECT_THAT(DirectionNames(result.observability),
              ElementsAre("d[2] - d[3]", "theta[5] + 0.14 a[5]", "alpha[5] - 0.14 d[5]", "theta[6]", "alpha[6]"));
  int identifiable = 0;
  for (const ParameterEstimate& p : result.parameters) {
    if (p.identifiable) {
      ++identifiable;
    } else {
      EXPECT_EQ(p.deviation, 0.0) << p.name;
      EXPECT_EQ(p.sigma, 0.0) << p.name;
      EXPECT_EQ(p.estimate, p.nominal) << p.name;
    }
  }
  EXPECT_EQ(identifiable, 19);
  EXPECT_FALSE(Identifiable(result, "alpha[6]"));
  EXPECT_FALSE(Identifiable(result, "theta[6]"));
  EXPECT_NE(Identifiable(result, "d[2]"), Identifiable(result, "d[3]"));
  EXPECT_NE(Identifiable(result, "theta[5]"), Identifiable(result, "a[5]"));
  EXPECT_NE(Identifiable(result, "alpha[5]"), Identifiable(result, "d[5]"));
  const double d6 = Value(s.nominal, "d[6]");
  for (const Regrouping& g : result.observability.regroupings) {
    const std::string dropped = result.parameters[g.column].name;
    if (dropped == "theta[6]" || dropped == "alpha[6]") {
      EXPECT_TRUE(g.absorbed_into.empty()) << dropped;
      continue;
    }
    ASSERT_EQ(g.absorbed_into.size(), 1u) << dropped;
    const std::string into = result.parameters[g.absorbed_into[0].first].name;
    const double c = g.absorbed_into[0].second;
    const std::map<std::pair<std::string, std::string>, double> expected = {
        {{"d[3]", "d[2]"}, 1.0},          {{"d[2]", "d[3]"}, 1.0},       {{"a[5]", "theta[5]"}, 1.0 / d6},
        {{"theta[5]", "a[5]"}, d6},       {{"alpha[5]", "d[5]"}, -d6},   {{"d[5]", "alpha[5]"}, -1.0 / d6}};
    const auto where = expected.find({dropped, into});
    ASSERT_NE(where, expected.end()) << dropped << " regrouped into " << into;
    EXPECT_NEAR(c, where->second, 1e-9 * std::abs(where->second)) << dropped << " into " << into;
  }
}

// The paper's iteration (equation 7, section 4.1): at every iteration the Jacobian of all candidate columns at the
// current geometry, columns scaled to unit norm (an exactly zero column left out), singular values at or below
// relative_cutoff * s_1 set to zero, every parameter updated by the minimum-norm step. Built on LineariseForSvd,
// whose derivatives are checked against central differences below. Returns the deviations from nominal.
std::map<std::string, double> PaperStyleDeviations(const RobotModel& nominal, const Campaign& campaign, int iterations,
                                                   double relative_cutoff = 1e-10) {
  const std::vector<int> indices = ModelParameterIndices(nominal);
  const std::vector<ParameterInfo> info = DescribeGeometry(nominal);
  std::vector<double> g = PackGeometry(nominal);
  for (int iteration = 0; iteration < iterations; ++iteration) {
    RobotModel model = nominal;
    UnpackGeometry(g, &model);
    const SvdLinearisation system = LineariseForSvd(model, campaign, indices);
    EXPECT_TRUE(system.ok) << system.message;
    if (!system.ok) break;
    const Eigen::VectorXd norms = system.jacobian.colwise().norm().transpose();
    Eigen::VectorXd scales = Eigen::VectorXd::Zero(norms.size());
    for (Eigen::Index c = 0; c < norms.size(); ++c)
      if (norms[c] > 1e-14 * norms.maxCoeff()) scales[c] = 1.0 / norms[c];
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(system.jacobian * scales.asDiagonal(),
                                                Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd& s = svd.singularValues();
    Eigen::Index kept = 0;
    while (kept < s.size() && s[kept] > relative_cutoff * s[0]) ++kept;
    const Eigen::VectorXd step = scales.cwiseProduct(
        svd.matrixV().leftCols(kept) *
        (svd.matrixU().leftCols(kept).transpose() * system.error).cwiseQuotient(s.head(kept)));
    for (size_t k = 0; k < indices.size(); ++k) g[indices[k]] += step[static_cast<Eigen::Index>(k)];
  }
  const std::vector<double> g0 = PackGeometry(nominal);
  std::map<std::string, double> out;
  for (int index : indices) out[info[index].name] = g[index] - g0[index];
  return out;
}

// Stacked position Jacobian of the flange centre at the campaign's configurations for `model` (independent of
// svd_calibration.cc).
Eigen::MatrixXd StackedPositionJacobian(const RobotModel& model, const Campaign& campaign) {
  const IdentificationJacobian jacobian(model, ModelParameterIndices(model));
  Eigen::MatrixXd stacked(3 * static_cast<Eigen::Index>(campaign.absolute.size()), jacobian.num_columns());
  Eigen::MatrixXd block;
  for (size_t i = 0; i < campaign.absolute.size(); ++i) {
    jacobian.Compute(campaign.absolute[i].q.data(), MeasuredQuantity::kPosition, &block);
    stacked.middleRows(3 * static_cast<Eigen::Index>(i), 3) = block;
  }
  return stacked;
}

std::vector<std::string> ModelNames(const RobotModel& model) {
  std::vector<std::string> names;
  const std::vector<ParameterInfo> info = DescribeGeometry(model);
  for (int index : ModelParameterIndices(model)) names.push_back(info[index].name);
  return names;
}

double RmsMetres(const CalibrationResult& result, bool after) {
  // Noise-free campaigns are weighted with the default sigma of 1e-6 m.
  const std::vector<double>& r = after ? result.residuals_after : result.residuals_before;
  double sum = 0.0;
  for (double v : r) sum += v * v;
  return 1e-6 * std::sqrt(sum / static_cast<double>(r.size()));
}

// -----------------------------------------------------------------------------------------------------------------
// Table 1: absolute positions, the paper's small deviations (16 to 89 um / urad), 2 iterations.
//
// | parameter | specified | paper  | rmc                          |
// | d2, d3    | -14, -53  | -33.5, -33.5 | one of them -67.0002 (the sum), the other not identifiable |
// | theta5/a5 | 22, 37    | 22.0008, 36.9999 | theta5 -242.33 = 22 + 37 / d6 (d6 = -0.14 m), a5 not identifiable |
// | alpha5/d5 | -15, -30  | -14.9980, -29.9997 | d5 -32.0996 = -30 - d6 (-15), alpha5 not identifiable |
// (QR pivoting may keep a5 or alpha5 instead: a5 + d6 theta5, alpha5 - d5 / d6.)
// | theta6    | 13        | 12.9999 | not identifiable |
// | alpha6    | 14        | 0 (not identified) | not identifiable |
// | the other 15 | -      | to 4e-4 | to 0.006 (the second-order effect of what is held at nominal) |
//
// Where rmc agrees with the paper: alpha6 (a zero column: a turn about x6 does not move the flange centre); the sum
// d2 + d3 (the paper noticed it was right); the other 15 parameters.
// Where it differs, and why:
//  - d2, d3: the paper printed the minimum-norm split of the sum (-33.5 each) as if it were two identified values;
//    rmc reports the sum on the member kept and the other as not identifiable. At the true geometry alpha2 = 8 urad
//    separates their columns, but only in second order (the smallest singular value is about 1.3e-11 s_1, under the
//    cut-off, see PaperSplitOfD2AndD3FollowsAlpha2Squared): the paper's iteration cut it too, hence the exact split.
//  - theta6: nominally a6 = 0 and theta6's column is exactly zero. The paper's iteration recomputed the Jacobian at
//    the updated geometry, where a6 = 22 um gives theta6 a column of norm a6 (a 22 um lever): scaled to unit norm
//    it looks as well conditioned as any, and noise-free data (their Pieper solutions were exact to 1e-12 m) give
//    13 back from a signal of a6 * theta6 = 0.3 nm. With 1 um of noise it is 725 urad (NoiseDoesNotCauseThe...).
//  - theta5/a5, alpha5/d5: the wrist centre's dependencies, broken at the true geometry only by a5 and d5 (about
//    4e-5 s_1): the same second-order identification. rmc keeps one of each pair and reports the regrouped value,
//    which predicts the flange as well as the pair does.
TEST(SvdCalibration, Table1AbsolutePositions) {
  const Scenario s = KukaAbsolute("table1_specified", 0.0, 7);
  SvdCalibrationOptions options;
  options.iterations = 2;
  const CalibrationResult result = CalibrateWithTruncatedSvd(s.nominal, s.campaign, options);
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_EQ(result.iterations, 2);
  ExpectKukaPositionStructure(result, s);

  // Noise-free data leave only the second-order effect of what is held at nominal (a5 and alpha5 against d6, the
  // 0.3 nm of a6 theta6): products of two deviations under 1e-4, some 1e-9 m at the flange (the RMS residual),
  // amplified by the conditioning (s_1 / s_19 = 17). 2e-8 (0.02 um or urad) bounds it; the paper printed 1e-4 and
  // was itself off by up to 2e-3 (alpha5).
  const std::map<std::string, double> truth = RegroupedTruth(result, s);
  for (const auto& [name, value] : truth)
    EXPECT_NEAR(Estimate(result, name).deviation, value, kTable1Tolerance) << name;
  EXPECT_LT(RmsMetres(result, true), 5e-9);
  EXPECT_GT(RmsMetres(result, false), 1e-4);
  // The paper's d2 = d3 = -33.5 is the split of -67: rmc reports the sum, to the noise-free precision.
  EXPECT_NEAR(Estimate(result, "d[2]").deviation + Estimate(result, "d[3]").deviation, -67e-6, 1e-9);
  EXPECT_NEAR(SeedValue("table1_identified", "d[2]") + SeedValue("table1_identified", "d[3]"), -67e-6, 1e-12);
  // Noise-free data and no noise model: no sigma.
  for (const ParameterEstimate& p : result.parameters) EXPECT_EQ(p.sigma, 0.0) << p.name;

  // With what cannot be identified fixed at its true value, the model is exact and every identifiable parameter
  // comes back to rounding after the same two iterations (the first leaves 1e-8, the second squares it).
  SvdCalibrationOptions fixed = options;
  const RobotModel gauge = NominalWithTruthAtUnidentifiable(s, result, &fixed);
  const CalibrationResult exact = CalibrateWithTruncatedSvd(gauge, s.campaign, fixed);
  ASSERT_TRUE(exact.success) << exact.message;
  for (const ParameterEstimate& p : exact.parameters) {
    ASSERT_TRUE(p.identifiable) << p.name;
    EXPECT_NEAR(p.estimate, Value(s.actual, p.name), kExactTolerance) << p.name;
  }

  // theta6 at the true geometry: its column is a6 times a unit vector (a6 x the turn of x6 about z6), next to a6's
  // own unit column x6, so the ratio of the column norms is exactly the true a6 = 22 um; after unit scaling it is
  // independent of the rest, and an analysis at that geometry calls it identifiable. That is the paper's theta6.
  const Eigen::MatrixXd J_true = StackedPositionJacobian(s.actual, s.campaign);
  const std::vector<std::string> names = ModelNames(s.nominal);
  const auto column = [&](const std::string& name) {
    return static_cast<Eigen::Index>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  EXPECT_NEAR(J_true.col(column("theta[6]")).norm() / J_true.col(column("a[6]")).norm(), 22e-6, 1e-15);
  const ObservabilityReport at_truth = AnalyseObservability(J_true, names, 60);
  const std::vector<int>& kept = at_truth.identifiable_columns;
  EXPECT_NE(std::find(kept.begin(), kept.end(), column("theta[6]")), kept.end());

  // The paper's own iteration on the same data reproduces its Table 1 to 0.01 (um or urad): d2 = d3 = -33.5000,
  // theta6 12.99, alpha6 0, the wrist pair near its specified values. The configurations are not the paper's, and
  // it does not matter.
  const std::map<std::string, double> paper_style = PaperStyleDeviations(s.nominal, s.campaign, 2);
  for (const auto& [name, value] : paper_style)
    EXPECT_NEAR(value, SeedValue("table1_identified", name), kPaperTolerance) << name;
  EXPECT_NEAR(paper_style.at("d[2]"), paper_style.at("d[3]"), 1e-4 * kMicro);
  EXPECT_EQ(paper_style.at("alpha[6]"), 0.0);
}

// -----------------------------------------------------------------------------------------------------------------
// Table 2: absolute positions, deviations of about a millimetre / milliradian, 5 iterations.
//
// | parameter | specified  | paper      | rmc |
// | theta2    | -834       | 840 (misprint) | -833.70 (recovered) |
// | d2, d3    | 693, -1084 | 692.9733, -1083.9733 | one of them -390.94 (the sum -391), the other not identifiable |
// | theta5/a5, alpha5/d5, theta6 | ... | to 1e-4 | regrouped / not identifiable as in Table 1 |
// | alpha6    | 352        | 0          | not identifiable |
// | the other 15 | -       | exact      | to 0.35 (second order of millimetre deviations held at nominal) |
//
// The paper's theta2 of +840 for a specified -834 is a misprint (the seed CSV's comment calls it a sign typo; the
// magnitude differs too): every other value of its Table 2 is exact, its own iteration gives -834.0000 here, and
// rmc's estimate is -833.70.
// d2 and d3: with alpha2 = 50 urad the paper's iteration separated them (692.97 for 693) because the d2 - d3
// direction's singular value at the true geometry grows as alpha2 squared, to 5e-10 s_1, just above the cut-off.
// rmc does not count on a second-order effect of an unknown deviation: the sum is what it reports.
TEST(SvdCalibration, Table2LargerErrors) {
  const Scenario s = KukaAbsolute("table2_specified", 0.0, 7);
  SvdCalibrationOptions options;
  options.iterations = 5;
  const CalibrationResult result = CalibrateWithTruncatedSvd(s.nominal, s.campaign, options);
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_EQ(result.iterations, 5);
  ExpectKukaPositionStructure(result, s);

  // Deviations 1e-3: their second-order effect is 1e-6 at the flange, and so is the bound (observed up to 0.35e-6).
  // d6 is the exception when theta5 is the member kept: it then carries a5 / d6 = 6.4 mrad, whose second-order
  // effect d6 (6.4e-3)^2 / 2 = 2.9 um lies along the flange axis, where d6 absorbs it (observed 2.05 um).
  const std::map<std::string, double> truth = RegroupedTruth(result, s);
  for (const auto& [name, value] : truth) {
    const double tolerance = name == "d[6]" ? kTable2D6Tolerance : kTable2Tolerance;
    EXPECT_NEAR(Estimate(result, name).deviation, value, tolerance) << name;
  }
  EXPECT_NEAR(Estimate(result, "theta[2]").deviation, -834e-6, kTable2Tolerance);
  EXPECT_NEAR(SeedValue("table2_identified", "theta[2]"), +840e-6, 1e-12);  // the misprint, as printed
  EXPECT_NEAR(Estimate(result, "d[2]").deviation + Estimate(result, "d[3]").deviation, (693.0 - 1084.0) * kMicro,
              1e-7);

  SvdCalibrationOptions fixed = options;
  const RobotModel gauge = NominalWithTruthAtUnidentifiable(s, result, &fixed);
  const CalibrationResult exact = CalibrateWithTruncatedSvd(gauge, s.campaign, fixed);
  ASSERT_TRUE(exact.success) << exact.message;
  for (const ParameterEstimate& p : exact.parameters) {
    EXPECT_NEAR(p.estimate, Value(s.actual, p.name), kExactTolerance) << p.name;
  }

  // The paper's iteration reproduces its Table 2 to 0.01 (d2 692.977 against the printed 692.9733), theta2 aside.
  const std::map<std::string, double> paper_style = PaperStyleDeviations(s.nominal, s.campaign, 5);
  for (const auto& [name, value] : paper_style) {
    const double printed = SeedValue(name == "theta[2]" ? "table2_specified" : "table2_identified", name);
    EXPECT_NEAR(value, printed, kPaperTolerance) << name;
  }
}

// Why the paper split d2 and d3 evenly in Table 1 and nearly separated them in Table 2 (section 4.1: "around
// 0.000050 rad had to exist"): at the true geometry alpha2 breaks their dependency in second order. The smallest
// nonzero singular value of the scaled position Jacobian (the d2 - d3 direction) scales as alpha2 squared, (50 / 8)^2
// = 39 between the tables, and lies below the 1e-10 cut-off for Table 1 and above it for Table 2.
TEST(SvdCalibration, PaperSplitOfD2AndD3FollowsAlpha2Squared) {
  double smallest[2];
  int which = 0;
  for (const char* column : {"table1_specified", "table2_specified"}) {
    const Scenario s = KukaAbsolute(column, 0.0, 7);
    const ObservabilityReport report =
        AnalyseObservability(StackedPositionJacobian(s.actual, s.campaign), ModelNames(s.nominal), 60);
    const Eigen::VectorXd& sv = report.singular_values;
    ASSERT_EQ(sv[sv.size() - 1], 0.0);  // alpha6's zero column
    smallest[which++] = sv[sv.size() - 2] / sv[0];
  }
  EXPECT_LT(smallest[0], 1e-10);
  EXPECT_GT(smallest[1], 1e-10);
  EXPECT_NEAR(smallest[1] / smallest[0], std::pow(50.0 / 8.0, 2), 0.1 * std::pow(50.0 / 8.0, 2));
}

// -----------------------------------------------------------------------------------------------------------------
// Table 3: relative ruler measurements, 3 measurement sets (placements), 5 iterations, noise-free.
//
// Deviations in um / urad (seed 3 of the placement errors); rmc's SVD path: rank 18 of 24; "n.i." not identifiable,
// "held" held at nominal by the Ceres path as poorly determined.
// | parameter | specified | paper               | rmc SVD              | rmc Ceres (same campaign) |
// | theta1    | 16        | 15.9603             | 16.0104              | held (the ruler yaw is estimated) |
// | d1        | 38        | 3273.5742           | n.i.                 | n.i. |
// | d2, d3    | -14, -53  | 118501.9, -118569.0 | -62.35 (the sum), n.i. | n.i., held |
// | theta6    | 13        | -20896.2858         | n.i.                 | n.i. |
// | d6        | 24        | 3273.4827           | n.i.                 | n.i. |
// | a6        | 22        | 24.8497             | n.i.                 | 312.05 |
// | alpha6    | 14        | 0                   | n.i.                 | n.i. |
// | theta2    | 34        | 32.5418             | 34.0024              | 33.63 |
// | a2        | 89        | 89.0000             | 88.9991              | 88.43 |
// | alpha2    | 8         | 7.9999              | 7.9958               | 11.34 |
// | theta4    | -27       | -26.2206            | -27.0134             | held |
// | alpha5    | -15       | -14.2963            | -15.0045             | held |
// | alpha1    | -11       | -11.0000            | -11.0062             | 3.68 |
// | theta3    | -56       | -54.0462            | -141.32              | held |
// | a3        | 64        | 63.7029             | 2.59                 | 52.27 |
// | theta5    | 22        | 20.0544             | 107.33               | held |
// | a5        | 37        | 37.2073             | 54.66                | held |
// | a1        | -17       | -16.9995            | -34.66               | 32.08 |
// | d4        | 61        | 61.0767             | 73.80                | 52.74 |
// | a4        | -45       | -45.0000            | -34.79               | held |
// | d5        | -30       | -29.9782            | -32.29               | -99.59 |
// | alpha3    | 19        | 18.8244             | 15.05                | 26.77 |
// | alpha4    | 21        | 20.3125             | 24.96                | held |
//
// Agreement: both rmc paths leave d1, theta6, d6, alpha6 and the split of d2 + d3 unidentified, where the paper
// printed numbers (3273, -20896, 3273, +-118500; its sum -67.1 was right, as rmc's is near); the paper's alpha6 is 0
// like rmc's. Both rmc paths and the paper agree on theta2, a2 (and the SVD path on alpha2). The SVD path takes the
// rulers' orientation as known, as the paper does, and so identifies theta1 (16.0104); the Ceres path estimates it,
// and a base yaw is a ruler yaw. The paper's "20 of 24" counted d6 and a6, which these lines cannot see at all: at
// constant orientation along each line the camera's offset from the wrist is a constant, removed with the ruler's
// position (the paper's p_C). The paper's iteration written out here, noise-free, gets every parameter but d1 close
// (d2 = d3 = -33.5 split, theta6 13.28, d6 24.06, a6 21.99, alpha6 14.00 from second-order orientation changes).
// Where rmc's SVD differs from the truth: these lines leave five directions with singular values 2e-8 to 4e-6 of s_1
// (the elbow and wrist seen only through tiny orientation changes along each line). They are above the cut-off, so
// structurally identifiable, but the second-order effect of what is held at nominal (about 1e-10 m) moves them by
// tens of um; with 1 nm of image noise they move by millimetres, at 1e-7 m d2 + d3 is 0.1 m (the paper's kind of
// number), and at 1e-6 m, or with a ruler turned 0.1 mrad from its nominal orientation, the iterations leave the
// linear range (docs/calibration-svd.md).
TEST(SvdCalibration, Table3RelativeRulerMeasurements) {
  const Scenario s = KukaRelative("table3_specified", 80, 3);
  ASSERT_EQ(s.campaign.ruler.size(), 3u * 81u);
  SvdCalibrationOptions options;
  options.iterations = 5;
  const CalibrationResult result = CalibrateWithTruncatedSvd(s.nominal, s.campaign, options);
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_EQ(result.iterations, 5);
  ASSERT_EQ(result.ruler_poses.size(), 3u);
  EXPECT_EQ(result.fixed_nuisance.size(), 3u);

  // The identifiable count is what the observability analysis of the stacked relative rows at the nominal geometry
  // says (unweighted here; the solver analyses them whitened, which does not change the rank).
  const std::vector<int> indices = ModelParameterIndices(s.nominal);
  const SvdLinearisation rows = LineariseForSvd(s.nominal, s.campaign, indices);
  ASSERT_TRUE(rows.ok) << rows.message;
  const ObservabilityReport analysis = AnalyseObservability(rows.jacobian, ModelNames(s.nominal), 3 * 81);
  int identifiable = 0;
  for (const ParameterEstimate& p : result.parameters) identifiable += p.identifiable ? 1 : 0;
  EXPECT_EQ(result.observability.rank, 18);
  EXPECT_EQ(analysis.rank, result.observability.rank);
  EXPECT_EQ(identifiable, result.observability.rank);
  // The zero columns are zero in the full measurement model too, not only in its derivative: central differences
  // of the relative offsets in d1 and the last link stay at rounding (1e-16 m / 1e-6), where every other column
  // moves them by more than 1e-3 m per unit.
  {
    const double h = 1e-6;
    const std::vector<double> g = PackGeometry(s.nominal);
    const std::vector<std::string> names = ModelNames(s.nominal);
    const std::set<std::string> invisible = {"d[1]", "theta[6]", "d[6]", "a[6]", "alpha[6]"};
    for (size_t c = 0; c < indices.size(); ++c) {
      Eigen::VectorXd e[2];
      for (int side = 0; side < 2; ++side) {
        std::vector<double> moved = g;
        moved[indices[c]] += side == 0 ? h : -h;
        RobotModel model = s.nominal;
        UnpackGeometry(moved, &model);
        const SvdLinearisation system = LineariseForSvd(model, s.campaign, indices);
        ASSERT_TRUE(system.ok) << system.message;
        e[side] = system.error;
      }
      const double effect = ((e[0] - e[1]) / (2 * h)).cwiseAbs().maxCoeff();
      if (invisible.count(names[c]) > 0) {
        EXPECT_LT(effect, 1e-8) << names[c];
      } else if (names[c] != "d[2]" && names[c] != "d[3]") {
        EXPECT_GT(effect, 1e-3) << names[c];
      }
    }
  }

  // What the lines cannot see: d1 (a translation of everything, removed with the ruler's position), the split of
  // d2 + d3, and the last link (theta6, d6, a6, alpha6: at constant orientation along each line the camera's offset
  // from the wrist is a constant, absorbed like the ruler's position). Never a number for them.
  for (const char* name : {"d[1]", "theta[6]", "d[6]", "a[6]", "alpha[6]"}) {
    EXPECT_FALSE(Identifiable(result, name)) << name;
    EXPECT_EQ(Estimate(result, name).deviation, 0.0) << name;
  }
  EXPECT_NE(Identifiable(result, "d[2]"), Identifiable(result, "d[3]"));
  EXPECT_TRUE(Identifiable(result, "theta[1]"));  // the ruler's orientation is taken as known
  // Never garbage like the paper's 118501 um: every reported deviation within 10 times the largest specified one.
  double largest = 0.0;
  for (const Deviation& d : SeedColumn("table3_specified")) largest = std::max(largest, std::abs(d.value));
  for (const ParameterEstimate& p : result.parameters) EXPECT_LE(std::abs(p.deviation), 10.0 * largest) << p.name;
  // The well-determined ones are right to 0.03 (the weak directions leave them alone; seeds 1 to 4 of the placement
  // errors give the same to 0.015); the sum d2 + d3 comes within 10 of -67 (-58 to -66 over those seeds): it is
  // correlated with the weak directions.
  for (const char* name : {"theta[1]", "alpha[1]", "theta[2]", "a[2]", "alpha[2]", "theta[4]", "alpha[5]"}) {
    const double true_deviation = Value(s.actual, name) - Value(s.nominal, name);
    EXPECT_NEAR(Estimate(result, name).deviation, true_deviation, 0.03 * kMicro) << name;
  }
  EXPECT_NEAR(Estimate(result, "d[2]").deviation + Estimate(result, "d[3]").deviation, -67e-6, 10e-6);
  EXPECT_LT(RmsMetres(result, true), 1e-11);

  // With the unidentifiable parameters at their true values the same iterations recover every identifiable one
  // (the weakest to 1e-9): the derivatives and the p_C anchoring are right, and the errors above come from the
  // model held at nominal, amplified by the weak directions.
  SvdCalibrationOptions fixed = options;
  const RobotModel gauge = NominalWithTruthAtUnidentifiable(s, result, &fixed);
  const CalibrationResult exact = CalibrateWithTruncatedSvd(gauge, s.campaign, fixed);
  ASSERT_TRUE(exact.success) << exact.message;
  for (const ParameterEstimate& p : exact.parameters) {
    ASSERT_TRUE(p.identifiable) << p.name;
    EXPECT_NEAR(p.estimate, Value(s.actual, p.name), 1e-8) << p.name;
  }

  // The Ceres path on the same campaign estimates the rulers' orientation as well: theta1 becomes a gauge freedom,
  // and the same structural blind spots remain.
  const CalibrationResult ceres = CalibrateWithCeres(s.nominal, s.campaign);
  ASSERT_TRUE(ceres.success) << ceres.message;
  for (const char* name : {"theta[1]", "d[1]", "theta[6]", "d[6]", "alpha[6]"}) {
    EXPECT_FALSE(Identifiable(ceres, name)) << name;
  }
  EXPECT_FALSE(Identifiable(ceres, "d[2]") && Identifiable(ceres, "d[3]"));
}

// -----------------------------------------------------------------------------------------------------------------
// Section 5 of the paper: "noise above 1e-9 m degraded the identification; at 1e-6 m only a handful of parameters
// could be identified". With 1 um of noise on the absolute positions, rmc's 19 identifiable parameters all come
// back within 5 of their reported sigmas (largest 1.9 urad), with a variance factor near 1. The paper's iteration on
// the same data gives theta6 = 725 urad and the wrist up to 3200: its breakdown came from the directions that only
// the deviations themselves make visible (theta6's 22 um lever, the wrist's 4e-5 s_1), whose sigmas at 1 um of
// noise are milliradians, not from noise as such.
TEST(SvdCalibration, NoiseDoesNotCauseThePapersBreakdown) {
  const double noise = 1e-6;
  const Scenario s = KukaAbsolute("table1_specified", noise, 7);
  SvdCalibrationOptions options;
  options.iterations = 5;
  const CalibrationResult result = CalibrateWithTruncatedSvd(s.nominal, s.campaign, options);
  ASSERT_TRUE(result.success) << result.message;
  EXPECT_EQ(result.observability.rank, 19);
  const std::map<std::string, double> truth = RegroupedTruth(result, s);
  ASSERT_EQ(truth.size(), 19u);
  for (const auto& [name, value] : truth) {
    const ParameterEstimate& p = Estimate(result, name);
    EXPECT_GT(p.sigma, 0.0) << name;
    EXPECT_LT(p.sigma, 3e-6) << name;
    EXPECT_LT(std::abs(p.deviation - value), 5.0 * p.sigma) << name << " sigma " << p.sigma;
  }
  for (const ParameterEstimate& p : result.parameters) {
    if (!p.identifiable) {
      EXPECT_EQ(p.sigma, 0.0) << p.name;
    }
  }
  // 180 residuals, 19 parameters: 2 cost / 161 is chi-square / dof, 1 +- 0.11.
  EXPECT_NEAR(result.variance_factor, 1.0, 0.4);
  EXPECT_EQ(result.num_residuals, 180);
  EXPECT_EQ(result.num_estimated, 19);

  // The paper's way on the same data.
  const std::map<std::string, double> paper_style = PaperStyleDeviations(s.nominal, s.campaign, 5);
  EXPECT_GT(std::abs(paper_style.at("theta[6]") - 13e-6), 1e-4);  // observed 711 urad off
  // ... and what the sigmas of those directions are at the true geometry, all 24 columns (the pseudo-inverse at the
  // 1e-10 cut-off, which still drops d2 - d3 and alpha6): theta6 about 1e-6 / (22e-6 sqrt(60)) rad.
  const Eigen::MatrixXd covariance =
      PseudoInverseCovariance(StackedPositionJacobian(s.actual, s.campaign) / noise);
  const std::vector<std::string> names = ModelNames(s.nominal);
  const auto sigma = [&](const std::string& name) {
    const auto c = static_cast<Eigen::Index>(std::find(names.begin(), names.end(), name) - names.begin());
    return std::sqrt(covariance(c, c));
  };
  EXPECT_NEAR(sigma("theta[6]"), noise / (22e-6 * std::sqrt(60.0)), 0.5 * noise / (22e-6 * std::sqrt(60.0)));
  for (const char* name : {"theta[5]", "a[5]", "alpha[5]", "d[5]", "theta[6]"}) {
    EXPECT_GT(sigma(name), 10.0 * std::abs(Value(s.actual, name) - Value(s.nominal, name))) << name;
  }
}

// -----------------------------------------------------------------------------------------------------------------
// The rows the SVD path stacks: the relative offsets' derivatives chain the closed-form tool Jacobian through the
// measurement model, including the anchored ruler's dependence on the geometry; absolute poses use the
// identification Jacobian and log(R_measured R^T). Checked against central differences of the model's own error,
// at a perturbed geometry (no special zeros) with base-and-tool parameters, ruler and pose measurements together.
TEST(SvdCalibration, RowsAreTheDerivativesOfTheMeasurementModel) {
  Scenario s = KukaRelative("table3_specified", 10, 5);
  std::vector<JointVector> q = RandomConfigurations(s.nominal, 5, 9);
  std::vector<AbsoluteObservation> poses = SimulateAbsoluteCampaign(s.actual, q, true, NoiseModel{}, 4);
  s.campaign.absolute = poses;
  RobotModel model = s.actual;
  model.tool_is_parameter = true;
  model.base_is_parameter = true;
  std::mt19937 rng(3);
  model = testing::PerturbedModel(model, 1e-3, rng);
  const std::vector<int> indices = ModelParameterIndices(model);
  ASSERT_EQ(indices.size(), 36u);
  const SvdLinearisation at = LineariseForSvd(model, s.campaign, indices);
  ASSERT_TRUE(at.ok) << at.message;
  ASSERT_EQ(at.error.size(), 3 * 3 * 10 + 6 * 5);
  const double h = 1e-6;
  const std::vector<double> g = PackGeometry(model);
  for (size_t c = 0; c < indices.size(); ++c) {
    Eigen::VectorXd e[2];
    for (int side = 0; side < 2; ++side) {
      std::vector<double> moved = g;
      moved[indices[c]] += side == 0 ? h : -h;
      RobotModel m = model;
      UnpackGeometry(moved, &m);
      const SvdLinearisation system = LineariseForSvd(m, s.campaign, indices);
      ASSERT_TRUE(system.ok) << system.message;
      e[side] = system.error;
    }
    const Eigen::VectorXd numeric = -(e[0] - e[1]) / (2 * h);
    EXPECT_LT((numeric - at.jacobian.col(static_cast<Eigen::Index>(c))).cwiseAbs().maxCoeff(), 1e-8)
        << DescribeGeometry(model)[indices[c]].name;
  }

  // The error itself, for one image, from ruler_model.h directly: the ruler at its nominal orientation through the
  // point the reference image's camera sees, and the offsets relative to the reference image's.
  const Kinematics kinematics(model);
  const RulerObservation& o0 = s.campaign.ruler[0];
  const RulerObservation& o5 = s.campaign.ruler[5];
  ASSERT_EQ(o0.step, 0);
  ASSERT_EQ(o5.step, 5);
  const RulerPlacement& placement = s.campaign.placements[0];
  const Frame<double> X0 = kinematics.Tool(o0.q.data());
  Frame<double> ruler = FrameOf(placement.nominal_pose);
  const Vec3<double> seen = X0.p + o0.offset_m[2] * X0.R.col(2);
  const double along = o0.offset_m[0] + o0.graduation * placement.pitch_m;
  ruler.p = seen - along * ruler.R.col(0) - o0.offset_m[1] * ruler.R.col(1);
  Vec3<double> predicted;
  ASSERT_TRUE(RulerOffset(kinematics.Tool(o5.q.data()), ruler, o5.graduation * placement.pitch_m, &predicted));
  for (int r = 0; r < 3; ++r) {
    // Row block 4 is step 5 of placement 1 (the reference image has no row).
    EXPECT_NEAR(at.error[3 * 4 + r], (o5.offset_m[r] - o0.offset_m[r]) - (predicted[r] - o0.offset_m[r]), 1e-15);
  }
}

// The relative rows are whitened jointly per placement (they share the reference image); the sigmas are right when
// the model is exact: 20 seeds of 1 nm image noise and 20 nrad of joint repeatability, the unidentifiable
// parameters at their true values. (The paper's line design at constant orientation is too weakly conditioned for
// micrometres of noise: 1e-7 m already sends the Gauss-Newton steps along its weak directions beyond the linear
// range. docs/calibration-svd.md.)
TEST(SvdCalibration, RelativeSigmasMatchTheScatter) {
  const Scenario s = KukaRelative("table3_specified", 80, 3);
  const CalibrationResult structure = CalibrateWithTruncatedSvd(s.nominal, s.campaign);
  ASSERT_TRUE(structure.success) << structure.message;
  SvdCalibrationOptions options;
  const RobotModel gauge = NominalWithTruthAtUnidentifiable(s, structure, &options);
  double sum_z2 = 0.0, sum_variance_factor = 0.0;
  int count = 0;
  const int seeds = 20;
  for (int seed = 1; seed <= seeds; ++seed) {
    SimulationOptions simulation = KukaRulerSimulation(static_cast<uint64_t>(seed));
    simulation.noise.offset_xy_m = simulation.noise.offset_z_m = 1e-9;
    simulation.noise.joint_repeatability_rad = 2e-8;
    const Campaign campaign = SimulateRulerCampaign(s.nominal, s.actual, KukaPlacements(80), simulation).campaign;
    const CalibrationResult result = CalibrateWithTruncatedSvd(gauge, campaign, options);
    ASSERT_TRUE(result.success) << result.message;
    sum_variance_factor += result.variance_factor;
    for (const ParameterEstimate& p : result.parameters) {
      ASSERT_GT(p.sigma, 0.0) << p.name;
      const double z = (p.estimate - Value(s.actual, p.name)) / p.sigma;
      EXPECT_LT(std::abs(z), 5.0) << p.name << " seed " << seed;
      sum_z2 += z * z;
      ++count;
    }
  }
  // About 700 degrees of freedom per seed: the mean variance factor is 1 +- 0.012.
  EXPECT_NEAR(sum_variance_factor / seeds, 1.0, 0.05);
  // 18 strongly correlated estimates per seed: a loose band around 1.
  EXPECT_GT(sum_z2 / count, 0.4);
  EXPECT_LT(sum_z2 / count, 1.8);
}

TEST(SvdCalibration, RefusesWhatItCannotSolve) {
  const Scenario s = KukaAbsolute("table1_specified", 0.0, 7);
  SvdCalibrationOptions bad;
  bad.iterations = 0;
  EXPECT_THAT(CalibrateWithTruncatedSvd(s.nominal, s.campaign, bad).message, HasSubstr("iterations"));
  bad = {};
  bad.relative_cutoff = 0.0;
  EXPECT_THAT(CalibrateWithTruncatedSvd(s.nominal, s.campaign, bad).message, HasSubstr("relative_cutoff"));
  EXPECT_THAT(CalibrateWithTruncatedSvd(s.nominal, Campaign{}).message, HasSubstr("no measurements"));
  Campaign few = s.campaign;
  few.absolute.resize(5);  // 15 residuals: at most 15 identifiable parameters, and nothing left to check them
  const CalibrationResult short_result = CalibrateWithTruncatedSvd(s.nominal, few);
  EXPECT_FALSE(short_result.success);
  EXPECT_THAT(short_result.message, HasSubstr("fewer measurements"));
  Campaign nan = s.campaign;
  nan.absolute[3].position_m[1] = std::nan("");
  EXPECT_THAT(CalibrateWithTruncatedSvd(s.nominal, nan).message, HasSubstr("non-finite position"));

  Scenario r = KukaRelative("table3_specified", 5, 2);
  Campaign no_reference = r.campaign;
  no_reference.ruler.erase(no_reference.ruler.begin());
  EXPECT_THAT(CalibrateWithTruncatedSvd(r.nominal, no_reference).message, HasSubstr("reference image"));
  Campaign wrong_placement = r.campaign;
  wrong_placement.ruler[2].placement = 7;
  EXPECT_THAT(CalibrateWithTruncatedSvd(r.nominal, wrong_placement).message, HasSubstr("placement 8"));
  // A camera turned away from its ruler is reported, not differentiated.
  Campaign away = r.campaign;
  away.ruler[3].q[4] += 2.0;
  EXPECT_THAT(CalibrateWithTruncatedSvd(r.nominal, away).message, HasSubstr("does not look at the ruler"));
}

}  // namespace
}  // namespace rmc

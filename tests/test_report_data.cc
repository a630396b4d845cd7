// The report's data against the solve's own numbers and against independent truth: the parameter table and its
// intervals are the solve's, the residuals vanish where the model is exact, the per-pose validation errors add up
// to ValidateAccuracy's figures, the drawings stand where the kinematics put them; and the files are written whole
// or not at all.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "rmc/core/forward_kinematics.h"
#include "rmc/core/rigid_transform.h"
#include "rmc/report/calibration_report.h"
#include "rmc/report/report_data.h"
#include "test_files.h"
#include "test_report_fixtures.h"

namespace rmc::report {
namespace {

using ::testing::HasSubstr;

// Shared by the tests of one program run (each ctest case is its own run): the solve takes about a second.
const ReportInputs& Inputs() {
  static const ReportInputs inputs = testing::SmallReportInputs();
  return inputs;
}

double Rms(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v * v;
  return std::sqrt(sum / static_cast<double>(values.size()));
}

TEST(ReportData, TheParameterTableIsTheSolvesWithNinetyFivePercentIntervals) {
  const ReportInputs& in = Inputs();
  ASSERT_TRUE(in.result.success) << in.result.message;
  const ReportData d = BuildReportData(in);
  ASSERT_EQ(d.parameters.size(), in.result.parameters.size());
  int identified = 0, not_identified = 0;
  for (size_t k = 0; k < d.parameters.size(); ++k) {
    const ParameterRow& row = d.parameters[k];
    const ParameterEstimate& p = in.result.parameters[k];
    EXPECT_EQ(row.name, p.name);
    EXPECT_EQ(row.deviation, p.deviation);
    EXPECT_EQ(row.sigma, p.sigma);
    EXPECT_DOUBLE_EQ(row.half_interval_95, 1.96 * p.sigma);
    EXPECT_EQ(row.status == Identification::kIdentified, p.identifiable) << p.name;
    if (p.identifiable) {
      EXPECT_TRUE(row.reason.empty()) << p.name;
      ++identified;
    } else {
      EXPECT_THAT(row.reason, HasSubstr("held at nominal")) << p.name;
      ++not_identified;
    }
  }
  // Relative measurements never see the base yaw (theta[1]): the test would prove nothing if all were identified.
  EXPECT_GT(not_identified, 0);
  EXPECT_EQ(d.correlation.names.size(), static_cast<size_t>(identified));
  EXPECT_EQ(d.spectrum.singular_values.size(), static_cast<size_t>(in.result.observability.singular_values.size()));
  EXPECT_EQ(d.spectrum.singular_values.front(), in.result.observability.singular_values[0]);
  EXPECT_EQ(d.spectrum.rank, in.result.observability.rank);
  EXPECT_EQ(d.spectrum.cutoff, in.result.observability.cutoff);
  EXPECT_EQ(d.spectrum.rank, identified + static_cast<int>(in.result.poorly_determined.size()));
}

TEST(ReportData, ValidationPerPoseAddsUpToTheValidationFigures) {
  const ReportInputs& in = Inputs();
  const ReportData d = BuildReportData(in);
  ASSERT_EQ(d.validation_poses.calibrated_error_m.size(), 200u);
  const AlignedAccuracy* taught = nullptr;
  for (const AlignedAccuracy& a : in.validation->by_alignment) {
    if (a.alignment == GaugeAlignment::kTaughtWorkFrame) taught = &a;
  }
  ASSERT_NE(taught, nullptr);
  EXPECT_NEAR(Rms(d.validation_poses.calibrated_error_m), taught->calibrated.rms_m, 1e-12);
  EXPECT_NEAR(Rms(d.validation_poses.nominal_error_m), taught->nominal.rms_m, 1e-12);
  double max = 0.0;
  for (double e : d.validation_poses.calibrated_error_m) max = std::max(max, e);
  EXPECT_NEAR(max, taught->calibrated.max_m, 1e-12);
  EXPECT_EQ(d.repeatability_m, in.validation->repeatability_m);
}

TEST(ReportData, DrawingsStandWhereTheKinematicsPutThem) {
  const ReportInputs& in = Inputs();
  const ReportData d = BuildReportData(in);
  ASSERT_EQ(d.geometry.size(), 3u);
  const Kinematics calibrated(in.result.calibrated);
  for (const PlacementGeometry& g : d.geometry) {
    // Base, six link frames, tool; the last is the camera at the reference image.
    ASSERT_EQ(g.joint_origins.size(), 8u);
    EXPECT_LT((g.joint_origins.back() - calibrated.Tool(g.reference_q.data()).p).norm(), 1e-12);
    EXPECT_LT((g.joint_origins.front() - FrameOf(in.result.calibrated.base).p).norm(), 1e-12);
    // The ruler is drawn along its own x axis over the 600 mm the 60 steps of 10 mm cover.
    const Frame<double> X = FrameOf(g.ruler_pose);
    const Vec3<double> along = g.ruler_ends[1] - g.ruler_ends[0];
    EXPECT_NEAR(along.norm(), 0.6, 0.005);
    EXPECT_LT(along.normalized().cross(X.R.col(0)).norm(), 1e-9);
    EXPECT_LT((X.R.transpose() * (g.ruler_ends[0] - X.p)).tail<2>().norm(), 1e-12);
  }
}

// Noise-free measurements: the calibrated model predicts every image exactly (the unidentifiable parameters do not
// change a single offset), to the solve's convergence (about 10 nm), while the nominal model, even with its rulers
// fitted, leaves micrometres.
TEST(ReportData, ResidualsVanishWhereTheModelIsExact) {
  const ReportInputs in = testing::SmallReportInputs(false);
  ASSERT_TRUE(in.result.success) << in.result.message;
  const ReportData d = BuildReportData(in);
  ASSERT_EQ(d.residuals.after_m.size(), in.campaign.ruler.size());
  for (int c = 0; c < 3; ++c) {
    EXPECT_LT(d.residuals.all.after_rms_m[static_cast<size_t>(c)], 1e-7) << c;
    EXPECT_GT(d.residuals.all.before_rms_m[static_cast<size_t>(c)], 1e-6) << c;
  }
  EXPECT_EQ(d.residuals.all.images, static_cast<int>(in.campaign.ruler.size()));
}

// The ruler fit of "before" finds the rulers from where the table puts them (the nominal orientation, 2 mrad and
// 2 mm from the true pose in the simulation): with the exact model as "nominal" its residuals vanish, and they do
// not depend on the solve's ruler poses, here moved by millimetres and milliradians, whose own residuals do not.
TEST(ReportData, TheRulerFitFindsTheRulersOfAnExactModelWhateverTheSolvesPoses) {
  ReportInputs in = testing::SmallReportInputs(false);
  in.nominal = in.result.calibrated;
  const ReportData unmoved = BuildReportData(in);
  for (RigidTransformParameters& pose : in.result.ruler_poses) {
    pose.x += 0.002;
    pose.y -= 0.001;
    pose.z += 0.0015;
    pose.yaw += 0.003;
    pose.pitch -= 0.002;
  }
  const ReportData d = BuildReportData(in);
  for (int c = 0; c < 3; ++c) {
    EXPECT_LT(d.residuals.all.before_rms_m[static_cast<size_t>(c)], 1e-7) << c;
    EXPECT_GT(d.residuals.all.after_rms_m[static_cast<size_t>(c)], 1e-4) << c;
    EXPECT_EQ(d.residuals.all.before_rms_m[static_cast<size_t>(c)],
              unmoved.residuals.all.before_rms_m[static_cast<size_t>(c)]) << c;
  }
}

TEST(ReportData, JsonHasEveryFigureInSiUnits) {
  const ReportInputs& in = Inputs();
  const nlohmann::json j = ReportJson(BuildReportData(in));
  EXPECT_EQ(j["schema"], "rmc-report/1");
  ASSERT_EQ(j["parameters"].size(), in.result.parameters.size());
  for (size_t k = 0; k < in.result.parameters.size(); ++k) {
    const ParameterEstimate& p = in.result.parameters[k];
    EXPECT_DOUBLE_EQ(j["parameters"][k]["interval_95"][0].get<double>(), p.deviation - 1.96 * p.sigma);
    EXPECT_DOUBLE_EQ(j["parameters"][k]["interval_95"][1].get<double>(), p.deviation + 1.96 * p.sigma);
  }
  EXPECT_EQ(j["placements"].size(), 3u);
  EXPECT_EQ(j["residuals"]["per_placement"].size(), 3u);
  EXPECT_EQ(j["residuals"]["after_m"].size(), in.campaign.ruler.size());
  EXPECT_EQ(j["validation"]["per_pose_calibrated_error_m"].size(), 200u);
  EXPECT_EQ(j["singular_values"]["values"].size(), in.result.parameters.size());
}

TEST(ReportData, InputsThatDoNotFitTogetherAreRefused) {
  ReportInputs failed = Inputs();
  failed.result.success = false;
  failed.result.message = "Ceres: no convergence";
  EXPECT_THROW(BuildReportData(failed), std::invalid_argument);
  ReportInputs other = Inputs();
  other.result.ruler_poses.pop_back();
  try {
    BuildReportData(other);
    ADD_FAILURE() << "a result with too few ruler poses was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("2 ruler poses for 3 placements"));
  }
}

class ReportFiles : public testing::FolderTest {
 protected:
  ReportFiles() : FolderTest("rmc_test_report_data_") {}
};

TEST_F(ReportFiles, WritesBothFilesIntoANewFolderAndNothingElse) {
  const std::string dir = Path("nested/report");
  WriteCalibrationReport(Inputs(), dir);
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  EXPECT_THAT(names, ::testing::ElementsAre("index.html", "report.json"));
  const std::string html = Read(dir + "/index.html");
  for (const char* id : {"placements", "residuals", "deviations", "spectrum", "correlation", "validation"}) {
    EXPECT_THAT(html, HasSubstr(std::string("<section id=\"") + id + "\"")) << id;
  }
  // Self-contained: nothing fetched, nothing run.
  EXPECT_THAT(html, ::testing::Not(HasSubstr("<script")));
  EXPECT_THAT(html, ::testing::Not(HasSubstr("src=\"http")));
  EXPECT_NO_THROW(nlohmann::json::parse(Read(dir + "/report.json")));
}

TEST_F(ReportFiles, AFileInTheFoldersPlaceIsBadInputAndStaysUntouched) {
  const std::string path = Write("not-a-folder", "keep me");
  EXPECT_THROW(CheckReportDirectory(path), ReportDirectoryError);
  EXPECT_THROW(WriteCalibrationReport(Inputs(), path), ReportDirectoryError);
  EXPECT_EQ(Read(path), "keep me");
  EXPECT_THROW(CheckReportDirectory(""), ReportDirectoryError);
}

}  // namespace
}  // namespace rmc::report

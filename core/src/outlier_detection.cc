#include "rmc/core/outlier_detection.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "measurement_covariance.h"
#include "rmc/core/ceres_calibration.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/rigid_transform.h"
#include "rmc/core/ruler_model.h"

namespace rmc {

namespace {

// The minimal detectable bias factor for alpha 0.001 (two-sided) and power 0.80 (Baarda's delta_0).
constexpr double kMinimalDetectableBiasFactor = 4.13;

// An along residual within this share of a pitch from a whole number of pitches looks like a misread graduation.
constexpr double kMisreadWindowPitches = 0.25;

// One image of the current solve: its whitened residuals, their redundancy numbers and normalised residuals.
struct ImageTest {
  int index = 0;  // in the working campaign
  double worst = 0.0;  // largest |w| of its controlled components
  bool controlled = false;
  Vec3<double> v = Vec3<double>::Zero();
  Vec3<double> r = Vec3<double>::Zero();
};

// The campaign being cleaned, and where each of its images came from.
struct Working {
  Campaign campaign;
  std::vector<int> origin;         // index into the input campaign's ruler observations
  std::vector<int> original_step;  // the step it had there (a removed reference image's successor becomes step 0)
};

std::vector<ImageTest> TestImages(const CalibrationResult& result, size_t images, double uncontrolled) {
  std::vector<ImageTest> tests(images);
  for (size_t i = 0; i < images; ++i) {
    ImageTest& t = tests[i];
    t.index = static_cast<int>(i);
    for (int c = 0; c < 3; ++c) {
      t.v[c] = result.residuals_after[3 * i + static_cast<size_t>(c)];
      t.r[c] = result.redundancy[3 * i + static_cast<size_t>(c)];
      if (t.r[c] < uncontrolled) continue;
      t.controlled = true;
      t.worst = std::max(t.worst, std::fabs(t.v[c]) / std::sqrt(t.r[c]));
    }
  }
  return tests;
}

// The whitening matrix of an image at the solution, and the raw offset error measured - model (m); false when the
// camera does not see the ruler there.
bool RawError(const Campaign& campaign, const CalibrationResult& result, const RulerObservation& o,
              Mat3<double>* whitening, Vec3<double>* error) {
  const Kinematics kinematics(result.calibrated);
  const Frame<double> X_world_ruler = FrameOf(result.ruler_poses[static_cast<size_t>(o.placement)]);
  const double graduation_position = o.graduation * campaign.placements[static_cast<size_t>(o.placement)].pitch_m;
  Vec3<double> model;
  if (!RulerOffset(kinematics.Tool(o.q.data()), X_world_ruler, graduation_position, &model)) return false;
  *whitening = internal::RulerWhitening(kinematics, o, X_world_ruler, graduation_position, campaign.noise);
  *error = Vec3<double>(o.offset_m[0], o.offset_m[1], o.offset_m[2]) - model;
  return true;
}

// k != 0 when the image's along residual is about k pitches; *fits when moving its graduation index by k leaves
// every controlled component below the critical value.
int MisreadShift(const Campaign& campaign, const CalibrationResult& result, const RulerObservation& o,
                 const ImageTest& test, double critical, double uncontrolled, bool* fits) {
  *fits = false;
  Mat3<double> W;
  Vec3<double> error;
  if (!RawError(campaign, result, o, &W, &error)) return 0;
  const double pitch = campaign.placements[static_cast<size_t>(o.placement)].pitch_m;
  const double pitches = error.x() / pitch;
  const int k = static_cast<int>(std::lround(pitches));
  if (k == 0 || std::fabs(pitches - k) > kMisreadWindowPitches) return 0;
  const Vec3<double> corrected = W * (error - Vec3<double>(k * pitch, 0.0, 0.0));
  *fits = true;
  for (int c = 0; c < 3; ++c) {
    if (test.r[c] >= uncontrolled && std::fabs(corrected[c]) / std::sqrt(test.r[c]) > critical) *fits = false;
  }
  return k;
}

void Remove(Working* working, int index) {
  const RulerObservation removed = working->campaign.ruler[static_cast<size_t>(index)];
  working->campaign.ruler.erase(working->campaign.ruler.begin() + index);
  working->origin.erase(working->origin.begin() + index);
  working->original_step.erase(working->original_step.begin() + index);
  if (removed.step != 0) return;
  // The reference image of a placement: the solvers start its ruler pose from it (and the SVD path anchors on it);
  // its placement's next image takes the role.
  int next = -1;
  for (size_t i = 0; i < working->campaign.ruler.size(); ++i) {
    const RulerObservation& o = working->campaign.ruler[i];
    if (o.placement == removed.placement &&
        (next < 0 || o.step < working->campaign.ruler[static_cast<size_t>(next)].step)) {
      next = static_cast<int>(i);
    }
  }
  if (next >= 0) working->campaign.ruler[static_cast<size_t>(next)].step = 0;
}

std::vector<UncontrolledImage> Uncontrolled(const Working& working, const CalibrationResult& result,
                                            double threshold) {
  std::vector<UncontrolledImage> out;
  if (result.redundancy.size() != 3 * working.campaign.ruler.size()) return out;
  for (size_t i = 0; i < working.campaign.ruler.size(); ++i) {
    const RulerObservation& o = working.campaign.ruler[i];
    UncontrolledImage u;
    u.observation = working.origin[i];
    u.placement = o.placement;
    u.step = working.original_step[i];
    u.redundancy = std::min({result.redundancy[3 * i], result.redundancy[3 * i + 1], result.redundancy[3 * i + 2]});
    Mat3<double> W;
    Vec3<double> error;
    const double r_along = result.redundancy[3 * i];
    if (RawError(working.campaign, result, o, &W, &error) && W(0, 0) > 0.0) {
      u.misread_detectable_m = r_along > 0.0 ? kMinimalDetectableBiasFactor / (W(0, 0) * std::sqrt(r_along))
                                             : std::numeric_limits<double>::infinity();
      u.misread_undetectable =
          u.misread_detectable_m > working.campaign.placements[static_cast<size_t>(o.placement)].pitch_m;
    }
    if (u.redundancy < threshold || u.misread_undetectable) out.push_back(u);
  }
  return out;
}

}  // namespace

const char* OutlierReasonName(OutlierReason reason) {
  return reason == OutlierReason::kGraduationMisread ? "graduation_misread" : "residual";
}

CheckedCalibration CalibrateWithOutlierDetection(const RobotModel& nominal, const Campaign& campaign,
                                                 const CalibrationOptions& options,
                                                 const OutlierOptions& outlier_options) {
  CheckedCalibration checked;
  Working working;
  working.campaign = campaign;
  for (size_t i = 0; i < campaign.ruler.size(); ++i) {
    working.origin.push_back(static_cast<int>(i));
    working.original_step.push_back(campaign.ruler[i].step);
  }
  const size_t limit = static_cast<size_t>(outlier_options.max_excluded_fraction * campaign.ruler.size()) + 1;
  bool robust = options.robust_loss == "none";  // a caller's own robust loss is left alone
  while (true) {
    CalibrationOptions solve = options;
    if (robust) {
      solve.robust_loss = "huber";
      solve.robust_loss_scale = outlier_options.robust_scale;
    }
    checked.result = CalibrateWithCeres(nominal, working.campaign, solve);
    ++checked.solves;
    const CalibrationResult& result = checked.result;
    const size_t images = working.campaign.ruler.size();
    if (!result.success || result.redundancy.size() < 3 * images || result.residuals_after.size() < 3 * images) break;
    const std::vector<ImageTest> tests = TestImages(result, images, outlier_options.uncontrolled_redundancy);
    int controlled = 0;
    for (const ImageTest& t : tests) {
      for (int c = 0; c < 3; ++c) controlled += t.r[c] >= outlier_options.uncontrolled_redundancy ? 1 : 0;
    }
    checked.critical_value = SnoopingCriticalValue(controlled, outlier_options.family_alpha);
    std::vector<const ImageTest*> flagged;
    for (const ImageTest& t : tests) {
      if (t.controlled && t.worst > checked.critical_value) flagged.push_back(&t);
    }
    if (flagged.empty()) {
      if (!robust) break;
      // Huber is least squares below its scale: when no residual is beyond it, this is already the plain solve.
      bool beyond = false;
      for (double v : result.residuals_after) beyond = beyond || std::fabs(v) > outlier_options.robust_scale;
      if (!beyond) break;
      robust = false;
      continue;
    }
    if (checked.outliers.size() >= limit) {
      checked.gave_up = true;
      break;
    }
    std::sort(flagged.begin(), flagged.end(), [](const ImageTest* a, const ImageTest* b) { return a->worst > b->worst; });
    // Every misread that fits once corrected is corrected now (its signature is unmistakable); of the rest only the
    // worst image goes, since one gross error can raise its neighbours' residuals.
    std::vector<int> to_remove;
    for (const ImageTest* t : flagged) {
      RulerObservation& o = working.campaign.ruler[static_cast<size_t>(t->index)];
      bool fits = false;
      const int k = MisreadShift(working.campaign, result, o, *t, checked.critical_value,
                                 outlier_options.uncontrolled_redundancy, &fits);
      Outlier outlier;
      outlier.observation = working.origin[static_cast<size_t>(t->index)];
      outlier.placement = o.placement;
      outlier.step = working.original_step[static_cast<size_t>(t->index)];
      outlier.normalized_residual = t->worst;
      outlier.reason = k != 0 ? OutlierReason::kGraduationMisread : OutlierReason::kResidual;
      outlier.graduation_shift = k;
      if (k != 0 && fits) {
        o.graduation -= k;
        outlier.corrected = true;
        checked.outliers.push_back(outlier);
      } else if (t == flagged.front()) {
        to_remove.push_back(t->index);
        checked.outliers.push_back(outlier);
      }
    }
    std::sort(to_remove.rbegin(), to_remove.rend());
    for (int index : to_remove) Remove(&working, index);
    // A correction or removal changes the solution: solve again (robustly while outliers are being found).
  }
  checked.cleaned = working.campaign;
  checked.uncontrolled = Uncontrolled(working, checked.result, outlier_options.uncontrolled_redundancy);
  checked.variance_test = TestVarianceFactor(checked.result.variance_factor, checked.result.degrees_of_freedom);
  return checked;
}

}  // namespace rmc

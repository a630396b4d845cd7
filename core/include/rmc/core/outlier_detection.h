// Bad measurements, found and named (docs/calibration.md, "How rmc checks its answer").
//
// The campaign is solved robustly first (Huber loss), so that a few gross errors cannot pull the solution towards
// themselves; then every image's whitened residuals are tested (data snooping, Baarda): w = v / sqrt(r), v the
// whitened residual of a component, r its redundancy number, against the critical value of the normal distribution
// for all the components tested together. The worst image above it is taken out and the campaign solved again,
// until none is left; the last solve is plain least squares, which the variance-factor test then judges.
//
// An along residual near a whole number k of graduation pitches, with the other components normal, is a misread
// graduation (the offset measured from the graduation seen, the index naming another): when the image fits once
// its graduation index is moved by k, it is corrected and kept; otherwise it is excluded. Images whose errors the
// design cannot show in their own residuals (redundancy near 0, or a misread graduation smaller than what the test
// could detect) are listed: nothing can say whether they are right.
#pragma once

#include <string>
#include <vector>

#include "rmc/core/calibration.h"
#include "rmc/core/campaign.h"
#include "rmc/core/robot_model.h"
#include "rmc/core/statistical_tests.h"

namespace rmc {

struct OutlierOptions {
  double family_alpha = 0.01;       // the chance of flagging a good image anywhere in a clean campaign
  double robust_scale = 4.0;        // Huber loss scale of the first solves, in sigmas
  double uncontrolled_redundancy = 0.05;  // below it an error hardly shows in its own residual
  double max_excluded_fraction = 0.1;     // give up (and say so) beyond this share of the images
};

enum class OutlierReason { kGraduationMisread, kResidual };
const char* OutlierReasonName(OutlierReason reason);  // "graduation_misread", "residual"

struct Outlier {
  int observation = 0;  // index into the input Campaign::ruler
  int placement = 0;    // 0-based, as in Campaign
  int step = 0;
  double normalized_residual = 0.0;  // the image's largest |w| when it was found
  OutlierReason reason = OutlierReason::kResidual;
  bool corrected = false;    // a misread graduation whose index was corrected (kept), rather than excluded
  int graduation_shift = 0;  // k: the graduation seen is the one named minus k
};

struct UncontrolledImage {
  int observation = 0;
  int placement = 0;
  int step = 0;
  double redundancy = 0.0;   // the smallest of its components'
  double misread_detectable_m = 0.0;  // minimal detectable bias of its along offset (alpha 0.001, power 0.8)
  bool misread_undetectable = false;  // that bias exceeds one graduation pitch
};

struct CheckedCalibration {
  CalibrationResult result;  // the final solve, of `cleaned`
  Campaign cleaned;          // the campaign with misreads corrected and outliers removed
  std::vector<Outlier> outliers;
  std::vector<UncontrolledImage> uncontrolled;
  double critical_value = 0.0;
  VarianceFactorTest variance_test;  // of the final solve
  int solves = 0;
  bool gave_up = false;  // more outliers than max_excluded_fraction: the data or the model are wrong
};

// The Ceres identification with data snooping (CalibrateWithCeres for every solve, with `options`).
CheckedCalibration CalibrateWithOutlierDetection(const RobotModel& nominal, const Campaign& campaign,
                                                 const CalibrationOptions& options = {},
                                                 const OutlierOptions& outlier_options = {});

}  // namespace rmc

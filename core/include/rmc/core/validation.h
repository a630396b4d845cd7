// How accurate a model is: tool positions predicted by a model against those of the real robot, at configurations
// not used for identification, and the joint commands that compensate a target with the calibrated model.
//
// Relative measurements cannot see where the base is (the gauge freedoms), so a model is compared the way a user
// would put it to work: by teaching it one reference point first. The same alignment is applied to the nominal and
// to the calibrated model, so "before" and "after" are comparable.
#pragma once

#include <cstdint>
#include <vector>

#include "rmc/core/frame.h"
#include "rmc/core/inverse_kinematics.h"
#include "rmc/core/robot_model.h"

namespace rmc {

enum class GaugeAlignment {
  kNone,               // compare in the base frame as it is
  kOneReferencePoint,  // shift the model's predictions by its error at one taught reference configuration
};

struct ValidationOptions {
  int configurations = 1000;
  uint64_t seed = 20261212;
  GaugeAlignment alignment = GaugeAlignment::kOneReferencePoint;
  // The taught reference configuration; by default the middle of every joint's range.
  bool use_default_reference = true;
  JointVector reference{};
};

struct AccuracyFigures {
  double rms_m = 0.0;
  double max_m = 0.0;
};

struct ValidationReport {
  int configurations = 0;
  AccuracyFigures nominal;     // the nominal model's position error
  AccuracyFigures calibrated;  // the calibrated model's
  double repeatability_m = 0.0;  // the robot's stated repeatability, for comparison
};

// The model with its base translation corrected so that it predicts `measured_point` for the tool at `q`: what
// teaching one reference point does. Exact: the base translation shifts every prediction by the same vector.
RobotModel AlignedToReferencePoint(const RobotModel& model, const JointVector& q, const Vec3<double>& measured_point);

// Position error |p_model(q) + alignment - p_actual(q)| of both models over random configurations within limits.
ValidationReport ValidateAccuracy(const RobotModel& nominal, const RobotModel& calibrated, const RobotModel& actual,
                                  const ValidationOptions& options = {});

struct CompensationReport {
  int targets = 0;
  int reached = 0;             // targets the calibrated model's IK solved within limits
  AccuracyFigures uncompensated;  // real robot at the nominal model's joint commands
  AccuracyFigures compensated;    // real robot at the calibrated model's joint commands
};

// For each target tool pose: joint commands from the nominal and from the calibrated model (nearest to `seed`),
// then where the real robot goes with each. Targets the calibrated model cannot reach are counted and skipped.
CompensationReport EvaluateCompensation(const RobotModel& nominal, const RobotModel& calibrated,
                                        const RobotModel& actual, const std::vector<Frame<double>>& targets,
                                        const JointVector& seed);

}  // namespace rmc

#include "rmc/core/validation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "rmc/core/campaign_simulation.h"
#include "rmc/core/forward_kinematics.h"

namespace rmc {

namespace {

struct Accumulator {
  double sum_squares = 0.0;
  double max = 0.0;
  int count = 0;
  void Add(double error) {
    sum_squares += error * error;
    max = std::max(max, error);
    ++count;
  }
  AccuracyFigures Figures() const { return {count > 0 ? std::sqrt(sum_squares / count) : 0.0, max}; }
};

JointVector MiddleOfRanges(const RobotModel& model) {
  JointVector q{};
  for (int i = 0; i < 6; ++i) q[i] = 0.5 * (model.joint_limits[i].lower + model.joint_limits[i].upper);
  return q;
}

}  // namespace

RobotModel AlignedToReferencePoint(const RobotModel& model, const JointVector& q, const Vec3<double>& measured_point) {
  const Vec3<double> shift = measured_point - Kinematics(model).Tool(q.data()).p;
  RobotModel aligned = model;
  aligned.base.x += shift.x();
  aligned.base.y += shift.y();
  aligned.base.z += shift.z();
  return aligned;
}

ValidationReport ValidateAccuracy(const RobotModel& nominal, const RobotModel& calibrated, const RobotModel& actual,
                                  const ValidationOptions& options) {
  if (options.configurations < 1) throw std::invalid_argument("ValidateAccuracy: at least one configuration");
  const Kinematics fk_nominal(nominal), fk_calibrated(calibrated), fk_actual(actual);
  const JointVector reference = options.use_default_reference ? MiddleOfRanges(actual) : options.reference;
  auto alignment = [&](const Kinematics& model) -> Vec3<double> {
    if (options.alignment == GaugeAlignment::kNone) return Vec3<double>::Zero();
    return fk_actual.Tool(reference.data()).p - model.Tool(reference.data()).p;
  };
  const Vec3<double> shift_nominal = alignment(fk_nominal);
  const Vec3<double> shift_calibrated = alignment(fk_calibrated);
  Accumulator before, after;
  for (const JointVector& q : RandomConfigurations(actual, options.configurations, options.seed)) {
    const Vec3<double> truth = fk_actual.Tool(q.data()).p;
    before.Add((fk_nominal.Tool(q.data()).p + shift_nominal - truth).norm());
    after.Add((fk_calibrated.Tool(q.data()).p + shift_calibrated - truth).norm());
  }
  ValidationReport report;
  report.configurations = options.configurations;
  report.nominal = before.Figures();
  report.calibrated = after.Figures();
  report.repeatability_m = actual.repeatability_m;
  return report;
}

CompensationReport EvaluateCompensation(const RobotModel& nominal, const RobotModel& calibrated,
                                        const RobotModel& actual, const std::vector<Frame<double>>& targets,
                                        const JointVector& seed) {
  const InverseKinematics ik_nominal(nominal), ik_calibrated(calibrated);
  const Kinematics fk_actual(actual);
  CompensationReport report;
  Accumulator uncompensated, compensated;
  for (const Frame<double>& target : targets) {
    ++report.targets;
    const IkResult plain = ik_nominal.SolveNearest(target, seed);
    const IkResult corrected = ik_calibrated.SolveNearest(target, seed);
    if (plain.status != IkStatus::kOk || corrected.status != IkStatus::kOk) continue;
    ++report.reached;
    uncompensated.Add((fk_actual.Tool(plain.solutions[0].q.data()).p - target.p).norm());
    compensated.Add((fk_actual.Tool(corrected.solutions[0].q.data()).p - target.p).norm());
  }
  report.uncompensated = uncompensated.Figures();
  report.compensated = compensated.Figures();
  return report;
}

}  // namespace rmc

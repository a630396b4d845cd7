#include "rmc/exports/compensated_targets.h"

#include "rmc/core/forward_kinematics.h"
#include "rmc/core/rigid_transform.h"
#include "text_files.h"

namespace rmc::exports {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

std::vector<CompensatedTarget> CompensateTargets(const RobotModel& nominal, const RobotModel& calibrated,
                                                 const std::vector<PoseRow>& poses, const JointVector& seed,
                                                 const std::string& source) {
  if (nominal.num_joints() != calibrated.num_joints()) {
    throw std::invalid_argument("the nominal robot has " + std::to_string(nominal.num_joints()) +
                                " joints and the calibrated one " + std::to_string(calibrated.num_joints()));
  }
  const InverseKinematics ik_calibrated(calibrated);
  const Kinematics fk_nominal(nominal);
  std::vector<CompensatedTarget> targets;
  for (const PoseRow& row : poses) {
    const IkResult result = ik_calibrated.SolveNearest(FrameOf(row.pose), seed);
    if (result.status != IkStatus::kOk) {
      throw UnreachablePoseError(source + ":" + std::to_string(row.line) +
                                 ": the calibrated robot cannot reach this pose within its joint limits: " +
                                 IkStatusName(result.status) + " (" + result.message + ")");
    }
    const IkSolution& solution = result.solutions[0];
    CompensatedTarget target;
    target.line = row.line;
    target.q = solution.q;
    target.nominal_location = ParametersOf(fk_nominal.Tool(solution.q.data()));
    target.position_error_m = solution.position_error_m;
    target.orientation_error_rad = solution.orientation_error_rad;
    targets.push_back(target);
  }
  return targets;
}

std::string CompensatedTargetsCsv(const std::vector<CompensatedTarget>& targets, const ControllerJoints& joints) {
  using text_files::FormatNumber;
  std::string csv =
      "line,q1_deg,q2_deg,q3_deg,q4_deg,q5_deg,q6_deg,nominal_x_mm,nominal_y_mm,nominal_z_mm,nominal_yaw_deg,"
      "nominal_pitch_deg,nominal_roll_deg\n";
  for (const CompensatedTarget& target : targets) {
    csv += std::to_string(target.line);
    for (double deg : joints.ToControllerDeg(target.q)) csv += "," + FormatNumber(deg);
    const RigidTransformParameters& l = target.nominal_location;
    for (double v : {l.x * 1000.0, l.y * 1000.0, l.z * 1000.0, l.yaw / kPi * 180.0, l.pitch / kPi * 180.0,
                     l.roll / kPi * 180.0}) {
      csv += "," + FormatNumber(v);
    }
    csv += "\n";
  }
  return csv;
}

}  // namespace rmc::exports

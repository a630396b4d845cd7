// What a465-bridge lets the arm do, and what it believes the controller says: the joint limits of the robot file
// with margins, the largest step of one move, the joints' top speeds, and the plausibility of every reading of the
// joint angles (docs/a465-protocol.md, "Safety"). Pure: no I/O; times are given.
#pragma once

#include <array>
#include <chrono>
#include <optional>
#include <string>

#include "rmc/core/inverse_kinematics.h"
#include "rmc/core/robot_model.h"
#include "rmc/lab/a465_protocol.h"

namespace rmc::lab {

struct MotionLimits {
  // The robot model's joint limits (the robot file's), rad.
  std::array<JointLimit, 6> joints{};
  // A commanded joint angle stays this far inside the limits, rad (0.2 deg: the controller's own limits are
  // close to the file's, and a target on the limit would be refused by it anyway).
  double command_margin_rad = 0.2 * 3.14159265358979323846 / 180.0;
  // A reading may lie this far outside the limits (encoder overshoot, the file's limits a little tighter than the
  // controller's), rad; further out it is not believed.
  double reading_margin_rad = 2.0 * 3.14159265358979323846 / 180.0;
  // The largest change of any joint in one move, rad (rmcd's own max_joint_step_rad, by default).
  JointVector max_step_rad{2.0, 2.0, 2.0, 2.0, 2.0, 6.0};
  // The joints' top speeds, rad/s, as the line sees them (the A465's 180, 180, 180, 171, 173, 171 deg/s; an
  // emulator running time_scale times faster needs them time_scale times higher).
  JointVector max_speed_rad_s{3.1416, 3.1416, 3.1416, 2.9845, 3.0194, 2.9845};
  // A straight-line move's largest translation (m) and rotation (rad, each of yaw, pitch and roll).
  double max_straight_step_m = 0.05;
  double max_straight_turn_rad = 0.2;

  // Empty when usable; otherwise which field is wrong.
  std::string Check() const;
  // "" when every joint of `target_rad` is finite and within the limits less command_margin_rad; otherwise which
  // joint and why ("joint 2: 1.7000 rad is beyond its limit 1.5673 rad (1.5708 less the margin)").
  std::string CheckTarget(const JointVector& target_rad) const;
  // "" when no joint moves by more than max_step_rad from `from_rad` to `target_rad`.
  std::string CheckStep(const JointVector& from_rad, const JointVector& target_rad) const;
  // "" when a straight-line step is finite and within max_straight_step_m / max_straight_turn_rad.
  std::string CheckStraightStep(const RigidTransformParameters& delta) const;
};

// Whether what the controller reports could be true: within the limits plus reading_margin_rad, and reachable from
// the last reading of the same position at the top speeds in the time between the two exchanges. The end point
// (w4) also jumps by what was commanded since its last reading. Nothing is believed across a reconnection (the arm
// may have been jogged meanwhile): Reset() forgets.
class ReadingGuard {
 public:
  using Clock = std::chrono::steady_clock;

  explicit ReadingGuard(MotionLimits limits);

  // "" when `joints_rad` (the model's angles) is plausible for `where`, read in an exchange that started at
  // `sent` and ended at `received`; otherwise why not. A plausible reading becomes the last one.
  std::string Check(a465::Where where, const JointVector& joints_rad, Clock::time_point sent,
                    Clock::time_point received);
  // A motion by `step_rad` (per joint, its magnitude) was commanded: the end point may move by that much more.
  void Commanded(const JointVector& step_rad);
  // The end point may now be anywhere within the limits (a halt moved it back to where the arm stopped).
  void ForgetEndPoint();
  void Reset();

  const MotionLimits& limits() const { return limits_; }

 private:
  struct Last {
    JointVector joints_rad{};
    Clock::time_point sent;
    JointVector extra_rad{};  // commanded since (end point only)
  };
  MotionLimits limits_;
  std::array<std::optional<Last>, 3> last_;  // by a465::Where
};

}  // namespace rmc::lab

// The emulated controller's command interpreter: the CROS shell and the application shell (ash), the joint
// state and its motions in time. No I/O and no clock of its own: the emulator (c500c_emulator.cc) hands it each
// command line with the time, and prints what it returns. Replies come from a465_protocol.h, so that the emulator
// speaks exactly the protocol the host reads. Private to the lab library.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rmc/lab/a465_protocol.h"
#include "rmc/lab/c500c_emulator.h"
#include "rmc/lab/emulated_arm.h"

namespace rmc::lab {

class AshShell {
 public:
  AshShell(EmulatedArm& arm, const EmulatorOptions& options);

  // Executes one command line (without its line end) at emulated time now_s and returns what the controller
  // prints in answer, up to and including the next prompt.
  std::string Execute(const std::string& line, double now_s);
  // What the controller prints for an injected error, with the prompt.
  std::string ErrorReply(const std::string& code) const;
  // The prompt of the shell the controller is in now.
  std::string Prompt() const;

  // Advances motions to now_s.
  void Advance(double now_s);
  // The joints at rest of each motion that ended since the last call, oldest first (for
  // EmulatedArm::MotionFinished).
  std::vector<JointVector> TakeFinished();
  // Emulated time at which the current motion ends, or a negative value when at rest.
  double MotionEnd() const;

  JointVector Actual() const;     // encoders
  JointVector Commanded() const;  // set point
  JointVector EndPoint() const;   // end of the last motion commanded
  bool moving() const { return !segments_.empty(); }
  void set_arm_power(bool on) { arm_power_ = on; }

 private:
  enum class Mode { kCros, kAsh, kExitQuestion };

  // One motion: the set point runs through `waypoints` at a constant pace from start_s for duration_s.
  struct Segment {
    double start_s = 0.0;
    double duration_s = 0.0;
    std::vector<JointVector> waypoints;  // at least two
  };
  struct Variable {
    RigidTransformParameters world;  // m, rad
    JointVector joints_hint{};       // the joints when it was stored: the seed of its inverse kinematics
  };

  std::string ExecuteCros(const a465::CommandLine& command);
  std::string ExecuteAsh(const a465::CommandLine& command, double now_s);
  // The reply of a motion command: checks power and limits, then queues the motion. `path` starts at EndPoint().
  std::string StartMotion(std::vector<JointVector> path, bool straight, double now_s);
  std::string Where(a465::Where where) const;
  // Stops the running motion at its set point and drops the queued ones (after Advance to the time of the halt).
  void Halt();
  std::string Error(a465::ErrorKind kind, int joint = 0) const;
  a465::WireJointsDeg Wire(const JointVector& q) const { return options_.joints.ToWire(q); }

  EmulatedArm& arm_;
  EmulatorOptions options_;
  Mode mode_;
  int process_ = 31;  // RAPL-3 process number of ash, in its exception lines
  int speed_percent_;
  bool arm_power_ = true;
  bool online_ = true;
  std::map<std::string, Variable> variables_;
  JointVector commanded_rest_{};  // set point when no motion runs
  JointVector actual_rest_{};     // encoders when no motion runs
  JointVector set_point_{};       // while a motion runs, as of the last Advance
  std::vector<Segment> segments_;  // queued motions, the running one first
  std::vector<JointVector> finished_;  // motions ended and not yet taken
};

}  // namespace rmc::lab

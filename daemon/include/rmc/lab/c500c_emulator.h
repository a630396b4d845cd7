// A C500C controller on a pseudo-terminal: a program that opens device_path() as a serial port talks to it as to
// the real controller's front port, in the same shell with the same prompts, replies and errors
// (a465_protocol.h). It holds the joint state, runs motions in (optionally accelerated) time at the commanded
// speed, and injects faults on request: noise on the line, lost commands, dropped or delayed replies, error replies,
// arm power off, a disconnect. The arm's kinematics come from an EmulatedArm (emulated_arm.h). No vision here.
//
// The emulator runs its own thread from construction to destruction; every public function may be called from any
// thread. EmulatedArm's functions are called from the emulator's thread.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rmc/lab/a465_protocol.h"
#include "rmc/lab/emulated_arm.h"

namespace rmc::lab {

struct EmulatorOptions {
  std::string app = "test";        // the application shell "ash APP"; its prompt is a465::AshPrompt(app)
  bool start_in_ash = true;        // false: the CROS prompt "$ " until the host types "ash APP"
  bool echo = true;                // echo every line received, as the controller's terminal does
  // Emulated time runs this many times faster than real time (tests run motions in milliseconds).
  double time_scale = 1.0;
  // At speed 100 %. The A465's joint speeds (robots-and-controller.md: 180, 180, 180, 171, 173, 171 deg/s).
  JointVector max_joint_speed_rad_s{3.1416, 3.1416, 3.1416, 2.9845, 3.0194, 2.9845};
  double max_linear_speed_m_s = 0.5;        // straight-line moves at 100 % (assumed)
  double max_angular_speed_rad_s = 3.1416;  // tool rotation of straight-line moves at 100 % (assumed)
  int speed_percent = 50;                   // at start
  JointVector initial_joints_rad{};
  JointVector ready_joints_rad{};           // where "ready" goes
  a465::JointConvention joints;             // the controller's joint angles against the model's
  // A symbolic link kept pointing at the pseudo-terminal, also across a disconnect (which makes a new one, as
  // re-plugging a USB adapter would); empty: none, and device_path() is the terminal itself.
  std::string link_path;
  uint64_t noise_seed = 1;  // of the noise bytes

  // Empty when usable; otherwise which field is wrong.
  std::string Check() const;
};

class C500cEmulator {
 public:
  // Opens the pseudo-terminal and starts answering. Throws std::runtime_error when the terminal cannot be made,
  // std::invalid_argument for bad options.
  C500cEmulator(std::shared_ptr<EmulatedArm> arm, EmulatorOptions options);
  ~C500cEmulator();
  C500cEmulator(const C500cEmulator&) = delete;
  C500cEmulator& operator=(const C500cEmulator&) = delete;

  // What to open as the serial port: link_path if given, else the terminal's /dev/pts/N.
  std::string device_path() const;

  // ---- Faults. Each applies to the next `count` command lines received whose verb is `verb` ("" matches every
  // line, the empty line included), and replaces what was set before for that kind of fault.
  // `bytes` bytes of line noise before the next reply; printable: include printable ASCII (which the host cannot
  // tell from text), otherwise only bytes no reply contains (control and 8-bit bytes).
  void InjectNoise(int bytes, bool printable = false);
  // Commands executed but their reply and prompt never sent (the echo is).
  void DropReplies(int count, const std::string& verb = "");
  // Commands lost on the line: not echoed, not executed, not answered.
  void LoseCommands(int count, const std::string& verb = "");
  // Replies (and prompts) sent `delay` late (real time).
  void DelayReplies(int count, std::chrono::milliseconds delay, const std::string& verb = "");
  // Commands answered with "exception raised (code = 'CODE')" instead of being executed.
  void FailCommands(int count, const std::string& code, const std::string& verb = "");
  // Arm power off: every motion command answers "Arm power is OFF".
  void SetArmPower(bool on);
  // A hostile controller: the next `count` replies (the prompt included, the echo not) are replaced by what
  // `transform` makes of them (a number corrupted, a reply cut short, an extra line).
  void CorruptReplies(int count, std::function<std::string(const std::string& reply)> transform,
                      const std::string& verb = "");
  // Sends `bytes` now, unasked (garbage between replies, a line that never ends). Bytes beyond the terminal's
  // pending output bound (64 KiB) are dropped, as a line nobody reads would.
  void SendUnasked(const std::string& bytes);
  // Hangs up the line at once (the host reads a hang-up); after `down_time` a new terminal appears (at link_path).
  void Disconnect(std::chrono::milliseconds down_time);

  // ---- The teach pendant (what the operator does by hand, not over the line).
  // Jogs the arm to `target_rad` (model joint angles) with one joint motion per joint that changes, at the current
  // speed, queued after any motion under way: the host sees it in w0/w2/w4 like any other motion, and the arm comes
  // to rest through EmulatedArm::Settle. Each joint ends within the wire's 0.00005 deg of the target (the motions are
  // the shell's own `joint` commands). Returns "" when the motions are queued, otherwise the controller's error text
  // (a target beyond a joint limit, checked first, or arm power off), and then nothing moves. Line faults (lost or
  // failed commands) do not apply: the pendant is not on the line.
  std::string Jog(const JointVector& target_rad);

  // ---- State.
  JointVector actual_joints() const;
  bool moving() const;
  int commands_received() const;  // complete lines, lost ones excluded
  // Every complete command line received, in order (lost ones excluded), for tests of what a host sent.
  std::vector<std::string> lines_received() const;
  bool connected() const;         // false during a disconnect

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace rmc::lab

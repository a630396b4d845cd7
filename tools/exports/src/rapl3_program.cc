#include "rmc/exports/rapl3_program.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace rmc::exports {
namespace {

// A RAPL-3 comment runs from ";;" to the end of the line: keep names on one line of printable ASCII.
std::string OneLine(const std::string& text) {
  std::string out;
  for (char c : text) out += (c >= 0x20 && c < 0x7f) ? c : '?';
  return out;
}

std::string Degrees(double value) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", kRapl3JointDecimals, value);
  std::string out = text;
  // Never "-0.0000", as on the serial line (a465_protocol.cc).
  if (out.find_first_not_of("-0.") == std::string::npos && out[0] == '-') out.erase(0, 1);
  return out;
}

std::string StepLabel(const RulerProgram& program, size_t k) {
  if (k == 0) return "step 0: reference image at the taught pose";
  if (static_cast<int>(k) <= program.line_steps) {
    return "step " + std::to_string(k) + " of " + std::to_string(program.line_steps) + " along the ruler";
  }
  return "step " + std::to_string(k) + ": pivot turn " + std::to_string(k - program.line_steps) + " of " +
         std::to_string(program.path.size() - 1 - program.line_steps);
}

void Check(const RulerProgram& program) {
  if (program.path.empty()) throw std::invalid_argument("RAPL-3 program: the path has no image");
  if (program.line_steps < 0 || program.line_steps >= static_cast<int>(program.path.size())) {
    throw std::invalid_argument("RAPL-3 program: line_steps " + std::to_string(program.line_steps) +
                                " does not fit a path of " + std::to_string(program.path.size()) + " images");
  }
  if (program.speed_percent < 1 || program.speed_percent > 100) {
    throw std::invalid_argument("RAPL-3 program: speed " + std::to_string(program.speed_percent) +
                                " % is not within 1 .. 100");
  }
  if (program.pause_ms < 0) throw std::invalid_argument("RAPL-3 program: the pause must not be negative");
  const std::string joints = program.joints.Check();
  if (!joints.empty()) throw std::invalid_argument("RAPL-3 program: joint convention: " + joints);
  for (size_t k = 0; k < program.path.size(); ++k) {
    for (int j = 0; j < 6; ++j) {
      if (!std::isfinite(program.path[k][j])) {
        throw std::invalid_argument("RAPL-3 program: image " + std::to_string(k) + ", joint " + std::to_string(j + 1) +
                                    " is not a finite angle");
      }
    }
  }
}

}  // namespace

std::string RulerProgramRapl3(const RulerProgram& program) {
  Check(program);
  const std::string placement = "placement " + std::to_string(program.placement_number) +
                                (program.placement_name.empty() ? "" : " '" + OneLine(program.placement_name) + "'");
  std::ostringstream r3;
  r3 << ";; rmc ruler campaign, " << placement << ", robot " << OneLine(program.robot) << ", plan "
     << OneLine(program.plan) << ".\n"
     << ";; Written by rmc-plan: " << program.path.size() << " images (the reference, " << program.line_steps
     << " steps along the ruler, " << program.path.size() - 1 - program.line_steps << " pivot turns).\n"
     << ";; Joint angles in degrees as the controller counts them; each move is joint-interpolated to a precision\n"
     << ";; location, then the program waits for the end of the motion, prints the image's name and pauses "
     << program.pause_ms << " ms.\n"
     << ";; Start with the camera at the taught pose over graduation 0 (step 0 moves there).\n"
     << "main\n"
     << "    float[8] angles\n"
     << "    ploc target\n"
     << "    int speed_percent = " << program.speed_percent << "\n"
     << "    int pause_ms = " << program.pause_ms << "\n"
     << "\n"
     << "    ;; A precision location, initialised from where the arm is (flags and machine type), and all eight\n"
     << "    ;; joint angles from it, so that axes 7 and 8 stay where they are.\n"
     << "    loc_class_set(target, loc_precision)\n"
     << "    here(target)\n"
     << "    motor_to_joint(target, angles)\n"
     << "    ctl_get()\n"
     << "    speed_set(speed_percent)\n";
  for (size_t k = 0; k < program.path.size(); ++k) {
    const ControllerDegrees deg = program.joints.ToControllerDeg(program.path[k]);
    r3 << "\n    ;; " << placement << ", " << StepLabel(program, k) << "\n";
    for (int j = 0; j < 6; ++j) r3 << "    angles[" << j << "] = " << Degrees(deg[j]) << "\n";
    r3 << "    joint_to_motor(angles, target)\n"
       << "    move(target)\n"
       << "    finish()\n"
       << "    printf(\"rmc image placement " << program.placement_number << " step " << k << "\\n\")\n"
       << "    delay(pause_ms)\n";
  }
  r3 << "end main\n";
  return r3.str();
}

}  // namespace rmc::exports

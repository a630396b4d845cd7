// The text commands of rmc-labsim's control channel (labsim.h, docs/labsim.md "The control channel"): "place 2",
// "fault drop_frames 3 0.5 2", "fault disconnect 0.5", ... Parsing only; Labsim::Control carries them out.
#pragma once

#include <optional>
#include <string>

#include "rmc/labsim/fault_rule.h"
#include "rmc/labsim/labsim_config.h"

namespace rmc::lab {

struct ControlCommand {
  enum class Kind { kPlace, kDropFrames, kCorruptFrames, kDropReadings, kStallCamera, kController };
  Kind kind = Kind::kPlace;
  int placement = 0;           // kPlace: from 0
  FaultRule rule;              // kDropFrames, kCorruptFrames, kDropReadings
  double stall_s = 0.0;        // kStallCamera
  ControllerFault controller;  // kController (at_s unused: armed at once)
};

// The command of `text`; nullopt, with *problem saying why ("stall_camera: give SECONDS > 0"), for text that is not
// one.
std::optional<ControlCommand> ParseControlCommand(const std::string& text, std::string* problem);

}  // namespace rmc::lab

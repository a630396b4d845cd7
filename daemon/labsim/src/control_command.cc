// The text commands of rmc-labsim's control channel (control_command.h).
#include "rmc/labsim/control_command.h"

#include <cmath>
#include <sstream>
#include <vector>

namespace rmc::lab {

namespace {

// The words of a control command.
std::vector<std::string> Words(const std::string& text) {
  std::istringstream stream(text);
  std::vector<std::string> words;
  for (std::string word; stream >> word;) words.push_back(word);
  return words;
}

// A number of a control command, or nullopt.
std::optional<double> NumberOf(const std::string& word) {
  try {
    std::size_t used = 0;
    const double value = std::stod(word, &used);
    if (used != word.size() || !std::isfinite(value)) return std::nullopt;
    return value;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::optional<int> CountOf(const std::string& word) {
  const std::optional<double> value = NumberOf(word);
  if (!value || *value < 0 || *value != std::floor(*value) || *value > 1e9) return std::nullopt;
  return static_cast<int>(*value);
}

}  // namespace

std::optional<ControlCommand> ParseControlCommand(const std::string& text, std::string* problem) {
  const std::vector<std::string> words = Words(text);
  auto refuse = [problem](const std::string& why) -> std::optional<ControlCommand> {
    *problem = why;
    return std::nullopt;
  };
  const std::string usage = "unknown command '" + text + "' (docs/labsim.md: place I, fault KIND ...)";
  ControlCommand command;
  if (words.empty()) return refuse(usage);
  if (words[0] == "place") {
    const std::optional<int> placement = words.size() == 2 ? CountOf(words[1]) : std::nullopt;
    if (!placement) return refuse("place: give one placement index from 0, got '" + text + "'");
    command.kind = ControlCommand::Kind::kPlace;
    command.placement = *placement;
    return command;
  }
  if (words[0] != "fault" || words.size() < 3) return refuse(usage);
  const std::string& kind = words[1];
  // Camera faults: fault drop_frames|corrupt_frames|drop_readings COUNT [PROBABILITY [AFTER]].
  if (kind == "drop_frames" || kind == "corrupt_frames" || kind == "drop_readings") {
    FaultRule rule;
    const std::optional<int> count = CountOf(words[2]);
    const std::optional<double> probability = words.size() > 3 ? NumberOf(words[3]) : std::optional<double>(1.0);
    const std::optional<int> after = words.size() > 4 ? CountOf(words[4]) : std::optional<int>(0);
    if (!count || !probability || !after || words.size() > 5) return refuse(kind + ": give COUNT [PROBABILITY [AFTER]]");
    rule.count = *count;
    rule.probability = *probability;
    rule.after = *after;
    const std::string rule_problem = rule.Check();
    if (!rule_problem.empty()) return refuse(kind + ": " + rule_problem);
    command.kind = kind == "drop_frames"      ? ControlCommand::Kind::kDropFrames
                   : kind == "corrupt_frames" ? ControlCommand::Kind::kCorruptFrames
                                              : ControlCommand::Kind::kDropReadings;
    command.rule = rule;
    return command;
  }
  if (kind == "stall_camera") {
    const std::optional<double> seconds = NumberOf(words[2]);
    if (!seconds || *seconds <= 0.0 || words.size() != 3) return refuse("stall_camera: give SECONDS > 0");
    command.kind = ControlCommand::Kind::kStallCamera;
    command.stall_s = *seconds;
    return command;
  }
  // Controller faults: as in the configuration's faults.controller (docs/labsim.md).
  ControllerFault& fault = command.controller;
  command.kind = ControlCommand::Kind::kController;
  using Kind = ControllerFault::Kind;
  const std::optional<int> count = CountOf(words[2]);
  auto verb_at = [&](std::size_t i) { return words.size() > i && words[i] != "*" ? words[i] : std::string(); };
  if (kind == "drop_replies" || kind == "lose_commands") {
    if (!count || *count < 1 || words.size() > 4) return refuse(kind + ": give COUNT [VERB]");
    fault.kind = kind == "drop_replies" ? Kind::kDropReplies : Kind::kLoseCommands;
    fault.count = *count;
    fault.verb = verb_at(3);
  } else if (kind == "delay_replies") {
    // -1 stands for a missing or unreadable delay (an optional here trips GCC 12's maybe-uninitialized).
    const double delay_s = words.size() > 3 ? NumberOf(words[3]).value_or(-1.0) : -1.0;
    if (!count || *count < 1 || !(delay_s >= 0.0) || words.size() > 5) return refuse(kind + ": give COUNT DELAY_S [VERB]");
    fault.kind = Kind::kDelayReplies;
    fault.count = *count;
    fault.delay_s = delay_s;
    fault.verb = verb_at(4);
  } else if (kind == "fail_commands") {
    if (!count || *count < 1 || words.size() < 5) return refuse(kind + ": give COUNT VERB|* CODE TEXT");
    fault.kind = Kind::kFailCommands;
    fault.count = *count;
    fault.verb = verb_at(3);
    for (std::size_t i = 4; i < words.size(); ++i) fault.code += (i > 4 ? " " : "") + words[i];
  } else if (kind == "noise") {
    if (!count || *count < 1 || words.size() > 4 || (words.size() == 4 && words[3] != "printable")) {
      return refuse(kind + ": give BYTES [printable]");
    }
    fault.kind = Kind::kNoise;
    fault.bytes = *count;
    fault.printable = words.size() == 4;
  } else if (kind == "disconnect") {
    const std::optional<double> down = NumberOf(words[2]);
    if (!down || *down <= 0.0 || words.size() != 3) return refuse(kind + ": give DOWN_S > 0");
    fault.kind = Kind::kDisconnect;
    fault.down_s = *down;
  } else if (kind == "arm_power") {
    if (words.size() != 3 || (words[2] != "on" && words[2] != "off")) return refuse(kind + ": give on or off");
    fault.kind = Kind::kArmPower;
    fault.power_on = words[2] == "on";
  } else {
    return refuse(usage);
  }
  return command;
}


}  // namespace rmc::lab

// What rmc-export and rmc-plan read alike: a robot file whose problems are bad input (exit code 2, the file's own
// "FILE:LINE: KEY: problem" message). Header-only, for the two programs of this folder.
#pragma once

#include <string>

#include "cli_common.h"
#include "rmc/core/robot_file.h"

namespace rmc::exports {

inline RobotModel LoadRobotOrBadInput(const std::string& path) {
  try {
    return LoadRobotFile(path);
  } catch (const RobotFileError& e) {
    throw cli::BadInput(e.what());
  }
}

}  // namespace rmc::exports

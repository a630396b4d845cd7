// Robot files (config/robots/*.yaml): loading with full validation, and writing. Format: docs/formats.md.
#pragma once

#include <stdexcept>
#include <string>

#include "rmc/core/robot_model.h"

namespace rmc {

// A robot file that cannot be used. what() reads "FILE:LINE: KEY: problem", so a person can go straight to it.
class RobotFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads and validates a robot file; throws RobotFileError.
RobotModel LoadRobotFile(const std::string& path);

// The same from YAML text; source_name stands for the file name in error messages.
RobotModel ParseRobotYaml(const std::string& yaml_text, const std::string& source_name);

// YAML text of a model in the robot-file format (lengths in m; angles in deg where the degree value converts back
// exactly, else in rad; the shortest digits that read back as the same double), so that loading it again gives
// the same doubles bit for bit. Throws std::invalid_argument for a model the format cannot hold or the loader
// would refuse.
std::string RobotToYaml(const RobotModel& model);

// Writes the file atomically (a temporary file in the same folder, then rename), so a failure never leaves a
// half-written robot file; throws std::runtime_error naming the path on failure.
void SaveRobotFile(const RobotModel& model, const std::string& path);

}  // namespace rmc

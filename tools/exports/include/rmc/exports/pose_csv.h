// Lists of tool poses to compensate (docs/exports.md, "Compensated targets"): CSV with the header
//   x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg
// then one pose per line, the tool frame in the world frame with R = Rz(yaw) Ry(pitch) Rx(roll) (the controller's
// location order). Empty lines and lines starting with '#' are skipped; CR LF line ends are accepted.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "rmc/core/robot_model.h"

namespace rmc::exports {

// A pose file that cannot be used; what() reads "FILE:LINE: problem" (line 1 for the file as a whole).
class PoseCsvError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct PoseRow {
  int line = 0;  // 1-based line in the file
  RigidTransformParameters pose;  // SI: m, rad
};

// The poses of `text`; `source` names the file in messages. Throws PoseCsvError for a wrong header, a row of
// other than six cells, a cell that is not a finite decimal number, or a file without any pose.
std::vector<PoseRow> ParsePoseCsv(const std::string& text, const std::string& source);

// The same from a file (at most 64 MiB). Throws PoseCsvError, also when the file cannot be read.
std::vector<PoseRow> LoadPoseCsv(const std::string& path);

}  // namespace rmc::exports

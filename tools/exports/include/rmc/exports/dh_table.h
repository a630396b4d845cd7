// The geometry of a robot as a table of DH or modified-DH values, for entering by hand into a controller
// (docs/exports.md, "DH tables"): theta offset, d, a, alpha and (Hayati links) beta per joint, the flange pair of
// modified DH, and the base and tool transforms. Any model converts to either convention with core's exact
// conversions (convention_conversion.h); the values are those of the converted model, in mm and deg.
#pragma once

#include <string>
#include <vector>

#include "rmc/core/robot_model.h"

namespace rmc::exports {

struct DhTableRow {
  int joint = 0;  // 1-based
  bool hayati = false;  // beta, not d, is this link's parameter
  // Standard DH: link i's own values. Modified DH (Craig): alpha, a, beta are alpha_{i-1}, a_{i-1}, beta_{i-1}.
  double theta_offset_deg = 0.0;
  double d_mm = 0.0;
  double a_mm = 0.0;
  double alpha_deg = 0.0;
  double beta_deg = 0.0;
};

struct TransformRow {
  double x_mm = 0.0, y_mm = 0.0, z_mm = 0.0;
  double roll_deg = 0.0, pitch_deg = 0.0, yaw_deg = 0.0;  // Rz(yaw) Ry(pitch) Rx(roll)
};

struct DhTable {
  std::string robot;
  Convention convention = Convention::kStandardDH;
  std::vector<DhTableRow> rows;
  double flange_a_mm = 0.0;  // modified DH only: a_n
  double flange_alpha_deg = 0.0;  // modified DH only: alpha_n
  TransformRow base;
  TransformRow tool;
  // A beta column is printed when some link has one (a Hayati link, or a non-zero value).
  bool has_beta = false;
};

// The table of `model` in `convention`, converting when the model is in the other one. Throws
// std::invalid_argument when the conversion does not exist (a Hayati last link has no modified-DH form) or the
// model is invalid.
DhTable MakeDhTable(const RobotModel& model, Convention convention);

// Aligned columns with the units in the headers, one row per joint, then the flange (modified DH), base and tool;
// lengths with 6 decimals (1 nm), angles with 7 (2e-9 rad), which keeps a calibrated robot's micrometre and
// microradian corrections.
std::string DhTableText(const DhTable& table);

// The same values as CSV, every number in the shortest text that reads back as the same double: a table of the
// joints (and the flange row of modified DH), an empty line, then a table of the base and tool transforms.
std::string DhTableCsv(const DhTable& table);

}  // namespace rmc::exports

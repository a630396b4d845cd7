// The validation and compensation figures as JSON (SI units), one shape for rmc-solve --json and report.json.
#pragma once

#include <nlohmann/json.hpp>

#include "rmc/core/validation.h"

namespace rmc::report {

// {"configurations", "alignment", "nominal": {"rms_m", "max_m"}, "calibrated": {...}, "by_alignment": [...],
//  "frame_configurations_rad", "repeatability_m"}
nlohmann::json ValidationJson(const ValidationReport& validation);

// {"targets", "reached", "uncompensated": {"rms_m", "max_m"}, "compensated": {...}}
nlohmann::json CompensationJson(const CompensationReport& compensation);

}  // namespace rmc::report

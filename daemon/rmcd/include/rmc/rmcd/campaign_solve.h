// The solve at the end of a calibration campaign, as rmc-solve does it (core's Ceres calibration), and what it
// leaves in the campaign directory: the calibrated robot file, solve.json and the campaign file of what was
// measured (docs/rmcd.md, "Results").
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "rmc/core/calibration.h"
#include "rmc/core/campaign.h"
#include "rmc/rmcd/campaign_machine.h"
#include "rmc/rmcd/rmcd_config.h"
#include "rmc_lcm/calibration_result_t.hpp"

namespace rmc::lab {

// File names inside a campaign directory.
inline constexpr char kLogFileName[] = "campaign.lcmlog";
inline constexpr char kCalibratedRobotFileName[] = "calibrated_robot.yaml";
inline constexpr char kSolveReportFileName[] = "solve.json";
inline constexpr char kReportDirectoryName[] = "report";  // index.html and report.json (docs/report.md)
inline constexpr char kCampaignFileName[] = "campaign.csv";
inline constexpr char kRepeatabilityFileName[] = "repeatability.json";

// The solve's report (a subset of `rmc-solve --json`, same keys).
nlohmann::json SolveJson(const std::string& campaign_name, const RobotModel& nominal, const Campaign& campaign,
                         const CalibrationResult& result);

// The result message of a solve.
rmc_lcm::calibration_result_t ResultMessage(const std::string& campaign_name, const RobotModel& nominal,
                                            const Campaign& campaign, const CalibrationResult& result,
                                            int64_t now);

// Solves `campaign` and writes the three files into `directory` (atomically); never throws: a failure is a result
// with success false and the reason in its message.
rmc_lcm::calibration_result_t SolveAndWrite(const std::string& campaign_name, const RmcdConfig& config,
                                            const Campaign& campaign, const std::string& directory);

// repeatability.json of a repeatability campaign, written atomically. Throws std::runtime_error.
void WriteRepeatabilityFile(const std::string& campaign_name, const RepeatabilityResult& result,
                            const std::string& path);

}  // namespace rmc::lab

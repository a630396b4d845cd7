// What rmc-status prints of a campaign_status_t (and the last ruler_measurement_t): pure, for tests.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "rmc_lcm/campaign_status_t.hpp"
#include "rmc_lcm/ruler_measurement_t.hpp"

namespace rmc::lab {

const char* CampaignStateName(int8_t state);  // "IDLE", "WAITING_FOR_PLACEMENT", ...

// "[#########...........]  45% " for done of total, `width` characters between the brackets.
std::string ProgressBar(int done, int total, int width);

std::string StatusText(const rmc_lcm::campaign_status_t& status,
                       const std::optional<rmc_lcm::ruler_measurement_t>& last_measurement);
nlohmann::json StatusJson(const rmc_lcm::campaign_status_t& status,
                          const std::optional<rmc_lcm::ruler_measurement_t>& last_measurement);

}  // namespace rmc::lab

#include "rmc/rmcd/status_view.h"

#include <algorithm>
#include <cstdio>
#include <string>

namespace rmc::lab {

const char* CampaignStateName(int8_t state) {
  using S = rmc_lcm::campaign_status_t;
  switch (state) {
    case S::STATE_IDLE: return "IDLE";
    case S::STATE_WAITING_FOR_PLACEMENT: return "WAITING_FOR_PLACEMENT";
    case S::STATE_STEPPING: return "STEPPING";
    case S::STATE_PAUSED: return "PAUSED";
    case S::STATE_SOLVING: return "SOLVING";
    case S::STATE_DONE: return "DONE";
    case S::STATE_ABORTED: return "ABORTED";
    case S::STATE_ESTOPPED: return "ESTOPPED";
    case S::STATE_FAILED: return "FAILED";
    default: return "UNKNOWN";
  }
}

std::string ProgressBar(int done, int total, int width) {
  const double fraction = total > 0 ? std::clamp(static_cast<double>(done) / total, 0.0, 1.0) : 0.0;
  const int filled = static_cast<int>(fraction * width + 1e-9);
  char percent[16];
  std::snprintf(percent, sizeof(percent), " %3d%%", static_cast<int>(fraction * 100.0 + 1e-9));
  return "[" + std::string(static_cast<size_t>(filled), '#') + std::string(static_cast<size_t>(width - filled), '.') +
         "]" + percent;
}

std::string StatusText(const rmc_lcm::campaign_status_t& s,
                       const std::optional<rmc_lcm::ruler_measurement_t>& m) {
  std::string out = std::string(CampaignStateName(s.state));
  if (!s.campaign.empty()) out += "  " + s.kind + " campaign '" + s.campaign + "'";
  out += "\n  " + ProgressBar(s.measurements_done, s.measurements_total, 40) + "  " +
         std::to_string(s.measurements_done) + "/" + std::to_string(s.measurements_total) + " measurements";
  if (s.placement_index >= 0) {
    out += "; placement " + std::to_string(s.placement_index) + " of " + std::to_string(s.num_placements);
    if (s.step_index >= 0) out += ", step " + std::to_string(s.step_index) + " of " + std::to_string(s.num_steps);
  }
  out += "\n  " + s.reason;
  if (s.last_command_id != 0) {
    out += "\n  last command " + std::to_string(s.last_command_id) + ": " + s.last_command_result;
  }
  if (m) {
    char line[200];
    if (m->status == rmc_lcm::ruler_measurement_t::STATUS_OK) {
      std::snprintf(line, sizeof(line),
                    "\n  last measurement: placement %d step %d graduation %d: along %.2f um, across %.2f um, "
                    "distance %.3f mm, quality %.2f",
                    m->placement_index, m->step_index, m->graduation_index, m->along_offset_m * 1e6,
                    m->across_offset_m * 1e6, m->distance_m * 1e3, m->quality);
      out += line;
    } else {
      out += "\n  last measurement: placement " + std::to_string(m->placement_index) + " step " +
             std::to_string(m->step_index) + " failed: " + m->reason;
    }
  }
  for (const std::string& e : s.errors) out += "\n  error: " + e;
  return out;
}

nlohmann::json StatusJson(const rmc_lcm::campaign_status_t& s,
                          const std::optional<rmc_lcm::ruler_measurement_t>& m) {
  nlohmann::json j = {{"state", CampaignStateName(s.state)},
                      {"campaign", s.campaign},
                      {"kind", s.kind},
                      {"placement_index", s.placement_index},
                      {"num_placements", s.num_placements},
                      {"step_index", s.step_index},
                      {"num_steps", s.num_steps},
                      {"measurements_done", s.measurements_done},
                      {"measurements_total", s.measurements_total},
                      {"last_command_id", s.last_command_id},
                      {"last_command_result", s.last_command_result},
                      {"reason", s.reason},
                      {"errors", s.errors}};
  j["last_measurement"] = nullptr;
  if (m) {
    const bool ok = m->status == rmc_lcm::ruler_measurement_t::STATUS_OK;
    j["last_measurement"] = {{"placement_index", m->placement_index},
                             {"step_index", m->step_index},
                             {"ok", ok},
                             {"reason", m->reason},
                             {"graduation_index", m->graduation_index},
                             {"along_offset_m", ok ? nlohmann::json(m->along_offset_m) : nlohmann::json(nullptr)},
                             {"across_offset_m", ok ? nlohmann::json(m->across_offset_m) : nlohmann::json(nullptr)},
                             {"distance_m", ok ? nlohmann::json(m->distance_m) : nlohmann::json(nullptr)},
                             {"quality", m->quality}};
  }
  return j;
}

}  // namespace rmc::lab

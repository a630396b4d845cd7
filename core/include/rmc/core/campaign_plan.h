// Campaign plans (config/campaigns/*.yaml): everything rmc-sim needs to simulate a ruler campaign — the nominal
// robot (a robot file, with the camera as its tool), the deviations that make the "real" robot, the noise, and the
// placements of the ruler. Loading validates every value and names the line of any problem. Format:
// docs/plan-format.md.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "rmc/core/campaign.h"
#include "rmc/core/campaign_simulation.h"
#include "rmc/core/deviations.h"
#include "rmc/core/robot_model.h"

namespace rmc {

// A plan that cannot be used. what() reads "FILE:LINE: KEY: problem", as robot files' errors do.
class CampaignPlanError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CampaignPlan {
  std::string description;
  std::string robot_path;  // the robot file, as resolved against the plan's folder
  // The robot file's model with the plan's tool (when the plan has one): the robot the controller believes in, and
  // the robot file rmc-solve needs.
  RobotModel nominal;
  std::vector<Deviation> deviations;  // SI, with the names of DescribeGeometry
  RobotModel actual;                  // nominal + deviations
  // How the deviations were made, for reports: "random (length 0.0001 m, angle 0.0001 rad, seed 7)" or
  // "table tests/data/seed-tables.csv, column table3_specified, scale 1e-06".
  std::string deviation_source;
  std::string deviation_table_path;  // the table the deviations were read from, as resolved; "" for random ones
  SimulationOptions simulation;  // noise, seed, placement errors, teach posture
  std::vector<RulerPlacement> placements;
};

// Reads and validates a plan; the robot file and a deviation table are read too, their paths relative to the
// plan's folder. Throws CampaignPlanError.
CampaignPlan LoadCampaignPlan(const std::string& path);

// The same from YAML text: source_name stands for the file name in messages, base_folder is what relative paths
// are resolved against ("" for the current folder).
CampaignPlan ParseCampaignPlan(const std::string& yaml_text, const std::string& source_name,
                               const std::string& base_folder);

// Writes a plan that is the plan at `source_plan_path` with its placements replaced by `placements` (what the
// experiment-design planner chose), atomically. Everything else (robot, tool, deviations, noise, simulation) is
// kept as the source has it, with relative file paths rewritten for the new file's folder; the placements are
// written in SI keys with 17 significant digits, so loading the new plan gives exactly these placements. `comment`
// becomes the file's leading comment (how it was made). Throws CampaignPlanError for an unreadable source plan,
// std::runtime_error when the file cannot be written.
void SavePlanWithPlacements(const std::string& source_plan_path, const std::vector<RulerPlacement>& placements,
                            const std::string& comment, const std::string& out_path);

}  // namespace rmc

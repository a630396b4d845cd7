// Campaign files: the measurements of one campaign (what rmc-sim writes, the lab daemon records and rmc-solve
// reads) and, for simulated campaigns, the ground truth in a separate file. Formats: docs/formats.md.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "rmc/core/campaign.h"
#include "rmc/core/deviations.h"

namespace rmc {

// A campaign or truth file that cannot be used. what() reads "FILE:LINE: FIELD: problem".
class CampaignFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Ground truth of a simulated campaign: the deviations that made the actual robot and the true ruler poses.
struct CampaignTruth {
  std::string robot_name;
  std::vector<Deviation> deviations;                  // SI
  std::vector<RigidTransformParameters> ruler_poses;  // one per placement, in placement order
};

// Reads and validates a measurement file; throws CampaignFileError. Checks: the format line, every field's type and
// finiteness, offsets the measurement head can measure (docs/formats.md, "Physical bounds"), joint count 6,
// placement references, step 0 present for every used placement, no duplicate (placement, step), a file that ends
// in the middle of a row or before its "end" line (a truncated recording).
// Placements keep their pivot turns (a table of their own in the file). ParseCampaign: source_name stands for the
// file name in messages.
Campaign LoadCampaignFile(const std::string& path);
Campaign ParseCampaign(const std::string& text, const std::string& source_name);

// The same, checked against the robot the campaign was taken with (what rmc-solve reads): the robot line must name
// robot.name, the robot must have six joints, and every joint angle must lie within the robot's joint limits
// widened by kJointLimitMarginRad (input_bounds.h). The file alone cannot know the limits.
Campaign LoadCampaignFile(const std::string& path, const RobotModel& robot);
Campaign ParseCampaign(const std::string& text, const std::string& source_name, const RobotModel& robot);

// Text of a measurement file (17 significant digits: a round trip gives the same doubles). Throws
// std::invalid_argument for a campaign the file could not hold or that would not load again (a name with a comma,
// a non-finite value, a bad placement reference, a duplicate step, ...).
std::string CampaignToText(const Campaign& campaign);

// Atomic write (temporary file in the same folder, then rename); throws std::runtime_error naming the path.
void SaveCampaignFile(const Campaign& campaign, const std::string& path);

CampaignTruth LoadTruthFile(const std::string& path);
CampaignTruth ParseTruth(const std::string& text, const std::string& source_name);
std::string TruthToText(const CampaignTruth& truth);  // std::invalid_argument as CampaignToText
void SaveTruthFile(const CampaignTruth& truth, const std::string& path);

}  // namespace rmc

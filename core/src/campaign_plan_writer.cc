// SavePlanWithPlacements (campaign_plan.h): a plan rewritten with other placements, for the experiment-design tool.
#include <filesystem>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "rmc/core/campaign_plan.h"
#include "text_files.h"

namespace rmc {

namespace {

namespace fs = std::filesystem;

// `path` as written in the source plan (relative to its folder), rewritten relative to the new plan's folder.
std::string Rebased(const std::string& path, const fs::path& source_folder, const fs::path& out_folder) {
  const fs::path original(path);
  if (original.is_absolute()) return path;
  const fs::path target = fs::absolute(source_folder / original).lexically_normal();
  return fs::absolute(target).lexically_relative(fs::absolute(out_folder).lexically_normal()).string();
}

// A flow sequence of numbers in shortest round-trip form.
void EmitNumbers(YAML::Emitter& out, const double* values, int count) {
  out << YAML::Flow << YAML::BeginSeq;
  for (int k = 0; k < count; ++k) out << text_files::FormatNumber(values[k]);
  out << YAML::EndSeq;
}

void EmitPlacement(YAML::Emitter& out, const RulerPlacement& p) {
  using text_files::FormatNumber;
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << p.name;
  out << YAML::Key << "x_m" << YAML::Value << FormatNumber(p.nominal_pose.x);
  out << YAML::Key << "y_m" << YAML::Value << FormatNumber(p.nominal_pose.y);
  out << YAML::Key << "z_m" << YAML::Value << FormatNumber(p.nominal_pose.z);
  out << YAML::Key << "roll_rad" << YAML::Value << FormatNumber(p.nominal_pose.roll);
  out << YAML::Key << "pitch_rad" << YAML::Value << FormatNumber(p.nominal_pose.pitch);
  out << YAML::Key << "yaw_rad" << YAML::Value << FormatNumber(p.nominal_pose.yaw);
  out << YAML::Key << "pitch_m" << YAML::Value << FormatNumber(p.pitch_m);
  out << YAML::Key << "steps" << YAML::Value << p.steps;
  out << YAML::Key << "step_m" << YAML::Value;
  EmitNumbers(out, p.step_m.data(), 3);
  out << YAML::Key << "standoff_m" << YAML::Value << FormatNumber(p.standoff_m);
  out << YAML::Key << "camera_roll_rad" << YAML::Value << FormatNumber(p.camera_roll_rad);
  out << YAML::Key << "camera_tilt_x_rad" << YAML::Value << FormatNumber(p.camera_tilt_x_rad);
  out << YAML::Key << "camera_tilt_y_rad" << YAML::Value << FormatNumber(p.camera_tilt_y_rad);
  out << YAML::Key << "pivot_step" << YAML::Value << p.pivot_step;
  if (!p.pivot_turns_rad.empty()) {
    out << YAML::Key << "pivot_turns_rad" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const std::array<double, 3>& turn : p.pivot_turns_rad) EmitNumbers(out, turn.data(), 3);
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
}

}  // namespace

void SavePlanWithPlacements(const std::string& source_plan_path, const std::vector<RulerPlacement>& placements,
                            const std::string& comment, const std::string& out_path) {
  // Validates the source completely (and the placements' robot) before anything is written.
  LoadCampaignPlan(source_plan_path);
  const std::string text = text_files::ReadWholeFile(source_plan_path, "campaign plan", 1 << 24);
  YAML::Node root = YAML::Load(text);
  // A bare file name is in the current folder (its parent_path is empty, which fs::absolute refuses).
  auto folder_of = [](const std::string& path) {
    const fs::path parent = fs::path(path).parent_path();
    return parent.empty() ? fs::path(".") : parent;
  };
  const fs::path source_folder = folder_of(source_plan_path);
  const fs::path out_folder = folder_of(out_path);
  root["robot"] = Rebased(root["robot"].as<std::string>(), source_folder, out_folder);
  if (root["deviations"] && root["deviations"]["table"]) {
    root["deviations"]["table"] = Rebased(root["deviations"]["table"].as<std::string>(), source_folder, out_folder);
  }

  YAML::Emitter out;
  out << YAML::BeginMap;
  // The source's keys in its order, placements last and replaced.
  for (const auto& entry : root) {
    const std::string key = entry.first.as<std::string>();
    if (key == "placements") continue;
    out << YAML::Key << key << YAML::Value << entry.second;
  }
  out << YAML::Key << "placements" << YAML::Value << YAML::BeginSeq;
  for (const RulerPlacement& p : placements) EmitPlacement(out, p);
  out << YAML::EndSeq << YAML::EndMap;
  if (!out.good()) throw std::runtime_error("cannot save campaign plan '" + out_path + "': " + out.GetLastError());

  std::ostringstream file;
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) file << "# " << line << "\n";
  file << out.c_str() << "\n";
  text_files::SaveTextAtomically("campaign plan", file.str(), out_path);
}

}  // namespace rmc

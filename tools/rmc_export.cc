// rmc-export: a robot file (nominal or calibrated) in the forms other software and controllers read
// (docs/exports.md):
//   rmc-export ROBOT.yaml --urdf OUT | --dh-table OUT | --mdh-table OUT [--csv] | --yaml OUT
// OUT "-" writes to standard output. Exit codes: 0 done, 1 the output cannot be written, 2 bad input (an invalid
// robot file, a model the asked-for form cannot hold).
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "finite_output.h"
#include "library_logs.h"
#include "rmc/core/robot_file.h"
#include "rmc/exports/dh_table.h"
#include "rmc/exports/urdf.h"
#include "text_files.h"
#include "tool_inputs.h"

namespace rmc {
namespace {

using cli::BadInput;

struct Options {
  std::string robot_path;
  std::string urdf_path, dh_path, mdh_path, yaml_path;
  bool csv = false;
  bool json = false;
};

nlohmann::json TableJson(const exports::DhTable& table) {
  nlohmann::json rows = nlohmann::json::array();
  for (const exports::DhTableRow& r : table.rows) {
    rows.push_back({{"joint", r.joint}, {"parameterisation", r.hayati ? "hayati" : "dh"},
                    {"theta_offset_deg", r.theta_offset_deg}, {"d_mm", r.d_mm}, {"a_mm", r.a_mm},
                    {"alpha_deg", r.alpha_deg}, {"beta_deg", r.beta_deg}});
  }
  auto transform = [](const exports::TransformRow& t) {
    return nlohmann::json{{"x_mm", t.x_mm},         {"y_mm", t.y_mm},           {"z_mm", t.z_mm},
                          {"roll_deg", t.roll_deg}, {"pitch_deg", t.pitch_deg}, {"yaw_deg", t.yaw_deg}};
  };
  nlohmann::json j = {{"convention", ConventionName(table.convention)}, {"rows", rows},
                      {"base", transform(table.base)}, {"tool", transform(table.tool)}};
  if (table.convention == Convention::kModifiedDH) {
    j["flange"] = {{"a_mm", table.flange_a_mm}, {"alpha_deg", table.flange_alpha_deg}};
  }
  return j;
}

int Run(const Options& options) {
  const RobotModel model = exports::LoadRobotOrBadInput(options.robot_path);
  nlohmann::json summary = {{"robot", model.name}, {"convention", ConventionName(model.convention)}};
  std::string text, format, out_path;
  try {
    if (!options.urdf_path.empty()) {
      text = exports::RobotToUrdf(model, options.robot_path);
      format = "urdf";
      out_path = options.urdf_path;
    } else if (!options.yaml_path.empty()) {
      text = RobotToYaml(model);
      format = "yaml";
      out_path = options.yaml_path;
    } else {
      const bool modified = !options.mdh_path.empty();
      const exports::DhTable table =
          exports::MakeDhTable(model, modified ? Convention::kModifiedDH : Convention::kStandardDH);
      text = options.csv ? exports::DhTableCsv(table) : exports::DhTableText(table);
      format = std::string(modified ? "mdh-table" : "dh-table") + (options.csv ? "-csv" : "");
      out_path = modified ? options.mdh_path : options.dh_path;
      summary["table"] = TableJson(table);
    }
  } catch (const std::invalid_argument& e) {
    throw BadInput(options.robot_path + ": " + e.what());
  }
  if (out_path == "-") {
    std::cout << text;  // to standard output, and nothing else there
    return 0;
  }
  cli::RequireOutputsApart({{"the robot file", options.robot_path}}, {{"the output", out_path}});
  text_files::SaveTextAtomically(format, text, out_path);
  if (format == "yaml") {
    // What the robot-file writer promises (loadable again, the same doubles) is checked before anyone relies on it.
    try {
      LoadRobotFile(out_path);
    } catch (const RobotFileError& e) {
      std::remove(out_path.c_str());
      throw std::runtime_error(std::string("the written robot file does not load again: ") + e.what());
    }
  }
  summary["format"] = format;
  summary["out"] = out_path;
  if (options.json) {
    cli::RequireFinite(summary, "rmc-export");
    std::cout << summary.dump(2) << "\n";
  } else {
    std::cout << "wrote " << out_path << ": " << format << " of " << model.name << "\n";
  }
  return 0;
}

int Main(int argc, char** argv) {
  cli::RouteLibraryLogs("rmc-export");  // before any library can log
  CLI::App app{"rmc-export: a robot file as URDF, a DH or modified-DH table, or rmc YAML (docs/exports.md). Exit "
               "codes: 0 done, 1 output not written, 2 bad input."};
  Options options;
  app.add_option("robot", options.robot_path, "robot file (config/robots/*.yaml, or rmc-solve --out-robot)")
      ->required();
  CLI::Option* urdf = app.add_option("--urdf", options.urdf_path, "write a URDF (joint angles as rmc's)");
  CLI::Option* dh = app.add_option("--dh-table", options.dh_path, "write the standard-DH table (mm, deg)");
  CLI::Option* mdh = app.add_option("--mdh-table", options.mdh_path, "write the modified-DH (Craig) table (mm, deg)");
  CLI::Option* yaml = app.add_option("--yaml", options.yaml_path, "write the robot file again (rmc YAML)");
  CLI::Option* csv = app.add_flag("--csv", options.csv, "tables as CSV instead of aligned text");
  app.add_flag("--json", options.json, "print what was written as JSON (tables: every value)");
  std::vector<CLI::Option*> outputs = {urdf, dh, mdh, yaml};
  for (CLI::Option* a : outputs) {
    for (CLI::Option* b : outputs) {
      if (a != b) a->excludes(b);
    }
  }
  csv->excludes(urdf)->excludes(yaml);
  if (const std::optional<int> exit_code = cli::Parse(app, "rmc-export", argc, argv)) return *exit_code;
  if (urdf->count() + dh->count() + mdh->count() + yaml->count() == 0) {
    std::cerr << "rmc-export: give one of --urdf, --dh-table, --mdh-table, --yaml (see rmc-export --help)\n";
    return cli::kExitBadInput;
  }
  return cli::RunReporting("rmc-export", [&] { return Run(options); });
}

}  // namespace
}  // namespace rmc

int main(int argc, char** argv) { return rmc::Main(argc, argv); }

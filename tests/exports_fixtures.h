// Shared helpers of the exports tests (tests/test_exports_*.cc): a calibrated-looking A465, a small reader of the
// XML that rmc-export writes, the joint values of a RAPL-3 program, pose files and number CSV. (Not test_*.cc:
// tests/CMakeLists.txt builds each of those as a program.)
#pragma once

#include <array>
#include <cstdio>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <random>
#include <string>
#include <vector>

#include "rmc/core/convention_conversion.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/rigid_transform.h"
#include "robot_fixtures.h"

namespace rmc::testing {

// The A465 as a calibration leaves it: joint 2 a Hayati link (the paper's GDH), every value moved by up to 0.5 mm
// or 0.5 mrad, with a base and the camera tool of the lab plan.
inline RobotModel CalibratedA465(unsigned seed = 11) {
  RobotModel model = ToHayati(LoadConfigRobot("crs_a465"), 2);
  model.base = {0.01, -0.02, 0.005, 0.001, -0.002, 0.3};
  model.tool = {0.020, 0.010, 0.150, 0.01, -0.02, 0.03};
  std::mt19937 rng(seed);
  model = PerturbedModel(model, 5e-4, rng);
  model.name = "crs_a465_calibrated";
  return model;
}

// One element of an XML document: its name and attributes (no text content: rmc's URDF has none).
struct XmlElement {
  std::string name;
  std::map<std::string, std::string> attributes;
  bool closing = false;  // </name>
};

// The elements of `xml` in document order, comments and the declaration skipped. Enough for the URDF rmc writes
// (double-quoted attributes, no CDATA); fails the test on anything it cannot read.
inline std::vector<XmlElement> ReadXmlElements(const std::string& xml) {
  std::vector<XmlElement> elements;
  size_t at = 0;
  while ((at = xml.find('<', at)) != std::string::npos) {
    if (xml.compare(at, 4, "<!--") == 0) {
      at = xml.find("-->", at);
      if (at == std::string::npos) throw std::runtime_error("unterminated comment");
      continue;
    }
    const size_t end = xml.find('>', at);
    if (end == std::string::npos) throw std::runtime_error("unterminated tag");
    std::string tag = xml.substr(at + 1, end - at - 1);
    at = end + 1;
    if (tag.empty() || tag[0] == '?') continue;
    XmlElement element;
    if (tag[0] == '/') {
      element.closing = true;
      tag.erase(0, 1);
    }
    if (!tag.empty() && tag.back() == '/') tag.pop_back();
    size_t i = tag.find_first_of(" \n\t");
    element.name = tag.substr(0, i);
    while (i != std::string::npos && i < tag.size()) {
      const size_t key_start = tag.find_first_not_of(" \n\t", i);
      if (key_start == std::string::npos) break;
      const size_t eq = tag.find('=', key_start);
      if (eq == std::string::npos || eq + 1 >= tag.size() || tag[eq + 1] != '"') {
        throw std::runtime_error("bad attribute in <" + tag + ">");
      }
      const size_t close = tag.find('"', eq + 2);
      if (close == std::string::npos) throw std::runtime_error("unterminated attribute in <" + tag + ">");
      element.attributes[tag.substr(key_start, eq - key_start)] = tag.substr(eq + 2, close - eq - 2);
      i = close + 1;
    }
    elements.push_back(element);
  }
  return elements;
}

// Every "angles[j] = V" of the program, grouped by move (six per move).
inline std::vector<std::array<double, 6>> ProgramJoints(const std::string& r3) {
  std::vector<std::array<double, 6>> moves;
  std::istringstream in(r3);
  std::string line;
  std::array<double, 6> current{};
  int seen = 0;
  while (std::getline(in, line)) {
    int j = -1;
    double value = 0.0;
    if (std::sscanf(line.c_str(), " angles[%d] = %lf", &j, &value) == 2) {
      if (j != seen % 6) throw std::runtime_error("angles out of order: " + line);
      current[j] = value;
      if (++seen % 6 == 0) moves.push_back(current);
    }
  }
  if (seen % 6 != 0) throw std::runtime_error("a move without all six angles");
  return moves;
}

// A pose file (docs/exports.md) of `model`'s tool at `count` random configurations within its limits, kept away
// from the wrist singularity (where only q4 + q6 is determined); the configurations and poses too, if asked.
inline std::string PoseFileOf(const RobotModel& model, int count, unsigned seed,
                              std::vector<JointVector>* configurations = nullptr,
                              std::vector<RigidTransformParameters>* poses = nullptr) {
  std::mt19937 rng(seed);
  const Kinematics fk(model);
  std::ostringstream csv;
  csv << "# poses for the test\nx_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg\n";
  csv.precision(17);
  for (int k = 0; k < count; ++k) {
    std::vector<double> q = RandomConfiguration(model, rng);
    if (std::abs(std::sin(q[4])) < 0.1) q[4] = 0.5;
    JointVector v{};
    std::copy(q.begin(), q.end(), v.begin());
    if (configurations != nullptr) configurations->push_back(v);
    const RigidTransformParameters t = ParametersOf(fk.Tool(q.data()));
    if (poses != nullptr) poses->push_back(t);
    csv << t.x * 1000 << "," << t.y * 1000 << "," << t.z * 1000 << "," << t.yaw * 180 / M_PI << ","
        << t.pitch * 180 / M_PI << "," << t.roll * 180 / M_PI << "\n";
  }
  return csv.str();
}

// The rows of a CSV of numbers after its header line, each split at the commas.
inline std::vector<std::vector<double>> CsvNumberRows(const std::string& csv) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<double> cells;
    std::istringstream row(line);
    std::string cell;
    while (std::getline(row, cell, ',')) cells.push_back(std::stod(cell));
    rows.push_back(cells);
  }
  return rows;
}

}  // namespace rmc::testing

// Campaigns of the test programs: the A465 lab set-up of the paper's section 5 (a ruler in several of the
// measurement table's holes, within the arm's reach) and a camera on the flange.
#pragma once

#include <cmath>
#include <vector>

#include "rmc/core/campaign.h"
#include "rmc/core/robot_model.h"

namespace rmc::testing {

// The camera of the lab's measurement head: 150 mm out from the flange, offset 20 mm and 10 mm sideways.
inline RobotModel WithCamera(RobotModel model) {
  model.tool = {0.020, 0.010, 0.150, 0.0, 0.0, 0.0};
  return model;
}

// `count` placements of a 600 mm ruler (60 steps of 10 mm), each a chord of the A465's reach 450 mm from the base
// at a different heading, table at 120 mm (the A465 reaches about 0.7 m, less than the paper's KR 15/2 with its
// 800 mm line); the camera's roll differs between placements. With pivot turns each
// placement ends by turning the camera about its middle graduation.
inline std::vector<RulerPlacement> A465Placements(int count, bool pivot_turns) {
  std::vector<RulerPlacement> placements;
  for (int i = 0; i < count; ++i) {
    // Headings from -1.6 to 0.4 rad keep joint 1 inside its +-175 deg along every line.
    const double heading = count == 1 ? -0.6 : -1.6 + 2.0 * i / (count - 1);
    const double c = std::cos(heading), s = std::sin(heading);
    RulerPlacement p;
    p.name = "hole-" + std::to_string(i + 1);
    p.nominal_pose = {c * -0.3 - s * 0.45, s * -0.3 + c * 0.45, 0.12, 0.0, 0.0, heading};
    p.steps = 60;
    p.camera_roll_rad = 0.6 * i;
    if (pivot_turns) {
      // About the middle graduation, nearest the base, where the arm has room to turn.
      p.pivot_step = p.steps / 2;
      p.pivot_turns_rad = {{0.7, 0.0, 0.0}, {-0.7, 0.0, 0.0}, {1.2, 0.0, 0.0}, {0.0, 0.15, 0.0}, {0.0, -0.15, 0.0},
                           {0.0, 0.0, 0.15}, {0.0, 0.0, -0.15}, {0.7, 0.1, -0.1}};
    }
    placements.push_back(p);
  }
  return placements;
}

// The posture the operator teaches from: elbow up, wrist down towards the table.
inline JointVector A465TeachPosture() { return {0.0, 0.3, 1.2, 0.0, 1.0, 0.0}; }

}  // namespace rmc::testing

# The A465 lab campaign cut short for the end-to-end test and a quick demonstration (tests/test_lab_end_to_end.cc,
# scripts/simulated-lab): config/campaigns/a465_lab.yaml with 10 steps instead of 60 per placement, turning about the
# 5th. Everything else is that plan's:
#
# The A465 lab campaign (tests/campaign_fixtures.h, A465Placements(3, true)): a 600 mm ruler in three holes of the
# measurement table, each a chord of the arm's reach 450 mm from the base at headings -1.6, -0.6 and 0.4 rad
# (x = -0.3 cos h - 0.45 sin h, y = -0.3 sin h + 0.45 cos h), table at 120 mm; the camera's roll differs between
# placements, and each placement ends with eight turns of the camera about its middle graduation. Format:
# docs/plan-format.md.
schema: rmc-plan/1
description: >-
  Thermo CRS A465 with the lab's measurement head: three placements of 10 steps of 10 mm and pivot turns about
  the middle graduation; 0.1 mm / 0.1 mrad random deviations, 10 um image and sensor noise.
robot: ../robots/crs_a465.yaml
# The camera of the measurement head: 150 mm out from the flange, offset 20 mm and 10 mm sideways; its six numbers
# are calibrated too (the pivot turns make its position observable).
tool: {x_mm: 20, y_mm: 10, z_mm: 150, identify: true}
# 0.1 mm and 0.1 mrad (one sigma) per parameter: a robot with a few millimetres of error at the tool.
deviations:
  random: {length_m: 1e-4, angle_rad: 1e-4, seed: 3}
noise:
  offset_xy_m: 10e-6
  offset_z_m: 10e-6
  # About 17 um of tool position per joint at the A465's reach: ISO 9283 repeatability near the stated +-0.05 mm.
  joint_repeatability_rad: 2.5e-5
simulation:
  seed: 1003
  placement_position_error_m: 0.002
  placement_angle_error_rad: 0.002
  # Elbow up, wrist down towards the table (A465TeachPosture).
  teach_posture_rad: [0, 0.3, 1.2, 0, 1.0, 0]
placements:
  - name: hole-1
    x_mm: 458.57
    y_mm: 286.73
    z_mm: 120
    yaw_rad: -1.6
    pitch_m: 0.010
    steps: 10
    standoff_m: 0.050
    camera_roll_rad: 0
    pivot_step: 5
    # [roll about the optical axis, tilt about the camera's x, tilt about its y]
    pivot_turns_rad: &turns
      - [0.7, 0, 0]
      - [-0.7, 0, 0]
      - [1.2, 0, 0]
      - [0, 0.15, 0]
      - [0, -0.15, 0]
      - [0, 0, 0.15]
      - [0, 0, -0.15]
      - [0.7, 0.1, -0.1]
  - name: hole-2
    x_mm: 6.49
    y_mm: 540.79
    z_mm: 120
    yaw_rad: -0.6
    pitch_m: 0.010
    steps: 10
    standoff_m: 0.050
    camera_roll_rad: 0.6
    pivot_step: 5
    pivot_turns_rad: *turns
  - name: hole-3
    x_mm: -451.56
    y_mm: 297.65
    z_mm: 120
    yaw_rad: 0.4
    pitch_m: 0.010
    steps: 10
    standoff_m: 0.050
    camera_roll_rad: 1.2
    pivot_step: 5
    pivot_turns_rad: *turns

# The set-up of the paper's relative-measurement simulation (Simpson and Hayes, section 4.3 and Table 3): a KUKA
# KR 15/2 with the deviations the paper specified, three measurement sets, each 80 steps of 10 mm (the 80 cm of
# the Leoben experiment) along a ruler, the camera perpendicular to it. As in the paper, the camera sits on the
# flange axis (no tool offset: the robot file's 24 DH parameters are the candidates) and the measurements are free
# of noise. The three rulers lie on a table 500 mm above the robot's base, within the KR 15/2's reach. Format:
# docs/plan-format.md.
schema: rmc-plan/1
description: >-
  KUKA KR 15/2, the paper's Table 3 deviations, three lines of 80 steps of 10 mm, noise-free measurements.
robot: ../robots/kuka_kr15_2.yaml
deviations:
  # A copy of shared/reference/seed-tables.csv: micro-units (1e-6 m, 1e-6 rad), the paper's names (theta1, d1, ...).
  table: ../../tests/data/seed-tables.csv
  column: table3_specified
  scale: 1e-6
noise:
  offset_xy_m: 0
  offset_z_m: 0
  joint_repeatability_rad: 0
simulation:
  seed: 15
  placement_position_error_m: 0.002
  placement_angle_error_rad: 0.002
  # Upper arm vertical (A2 = -90 deg), forearm horizontal (A3 = +90 deg), flange facing down at the table.
  teach_posture_deg: [0, -90, 90, 0, 90, 0]
placements:
  # Across the front of the robot, 1.1 m out: graduation 0 at y = -0.4 m, stepping towards +y.
  - {name: front, x_m: 1.1, y_m: -0.4, z_m: 0.5, yaw_deg: 90, pitch_m: 0.010, steps: 80, standoff_m: 0.050}
  # Away from the robot on its left, from 0.7 m to 1.5 m out.
  - {name: left-radial, x_m: 0.7, y_m: 0.35, z_m: 0.5, yaw_deg: 0, pitch_m: 0.010, steps: 80, standoff_m: 0.050,
     camera_roll_deg: 30}
  # A diagonal on the right, heading back towards the robot's side.
  - {name: right-diagonal, x_m: 1.25, y_m: -0.25, z_m: 0.5, yaw_deg: -135, pitch_m: 0.010, steps: 80,
     standoff_m: 0.050, camera_roll_deg: -30}

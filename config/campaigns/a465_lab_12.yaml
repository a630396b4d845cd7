# The lab's calibration campaign of the A465 (config/daemon/rmcd.yaml, config/labsim/a465_lab.yaml, the README's main
# job): twelve placements in the holes of the nine-hole table, chosen by rmc-design for the lab's measurement head
# (camera tilts of at most 10 deg at the taught pose, pivot turns of 15 and 25 deg, which the vision pipeline
# measures; docs/experiment-design.md). 680 images. Simulated with rmc-sim and solved, the calibrated A465's
# validation error is 26 um RMS (taught work frame; 1331 um nominal) against its 50 um repeatability. Made with
#   build/tools/rmc-design config/campaigns/a465_nine_holes.yaml --choose 12 \
#     --camera-rolls-deg 0,35,70,105,140,175,-35,-70,-105,-140 --tilts-deg 0,10 --pivot-steps 0,30,60 \
#     --pivot-tilts-deg 15,25 --rise-steps 20 --out config/campaigns/a465_lab_12.yaml
# Written by rmc-design from config/campaigns/a465_nine_holes.yaml: 12 of 825 feasible candidate placements (3600 made), chosen by the d-optimal objective.
# Predicted validation RMS (tool position, rigid motion removed): 159.654 um for the source plan, 23.4194 um for this one (docs/experiment-design.md).
schema: rmc-plan/1
description: "Thermo CRS A465 with the lab's measurement head: nine placements of 60 steps of 10 mm at three heights and pivot turns about the middle graduation; 0.1 mm / 0.1 mrad random deviations, 10 um image and sensor noise."
robot: ../robots/crs_a465.yaml
tool: {x_mm: 20, y_mm: 10, z_mm: 150, identify: true}
deviations:
  random: {length_m: 1e-4, angle_rad: 1e-4, seed: 3}
noise:
  offset_xy_m: 10e-6
  offset_z_m: 10e-6
  joint_repeatability_rad: 2.5e-5
simulation:
  seed: 1003
  placement_position_error_m: 0.002
  placement_angle_error_rad: 0.002
  teach_posture_rad: [0, 0.3, 1.2, 0, 1.0, 0]
placements:
  - name: hole-1/roll-35/tilt0x0y/turns25/pivot60
    x_m: 0.40858999999999995
    y_m: 0.28819
    z_m: 0.05
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: -1.6
    pitch_m: 0.01
    steps: 60
    step_m: [0.01, 0, 0]
    standoff_m: 0.05
    camera_roll_rad: -0.21086523819801528
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: 0
    pivot_step: 60
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.4363323129985824, 0], [0, -0.4363323129985824, 0], [0, 0, 0.4363323129985824], [0, 0, -0.4363323129985824], [0.7, 0.30543261909900765, -0.30543261909900765], [-0.7, -0.30543261909900765, 0.30543261909900765]]
  - name: hole-1/roll-105/tilt0x0y/turns25/rise
    x_m: 0.40858999999999995
    y_m: 0.28819
    z_m: 0.05
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: -1.6
    pitch_m: 0.01
    steps: 20
    step_m: [0, 0, 0.002]
    standoff_m: 0.05
    camera_roll_rad: -1.4325957145940462
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: 0
    pivot_step: 0
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.4363323129985824, 0], [0, -0.4363323129985824, 0], [0, 0, 0.4363323129985824], [0, 0, -0.4363323129985824], [0.7, 0.30543261909900765, -0.30543261909900765], [-0.7, -0.30543261909900765, 0.30543261909900765]]
  - name: hole-5/roll175/tilt-10x0y/turns15/pivot30
    x_m: 0.00649
    y_m: 0.54079
    z_m: 0.2
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: -0.6
    pitch_m: 0.01
    steps: 60
    step_m: [0.01, 0, 0]
    standoff_m: 0.05
    camera_roll_rad: 3.4543261909900767
    camera_tilt_x_rad: -0.17453292519943295
    camera_tilt_y_rad: 0
    pivot_step: 30
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.2617993877991494, 0], [0, -0.2617993877991494, 0], [0, 0, 0.2617993877991494], [0, 0, -0.2617993877991494], [0.7, 0.18325957145940458, -0.18325957145940458], [-0.7, -0.18325957145940458, 0.18325957145940458]]
  - name: hole-2/roll140/tilt0x-10y/turns25/pivot0
    x_m: -0.02174
    y_m: 0.49953
    z_m: 0.05
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: -0.6
    pitch_m: 0.01
    steps: 60
    step_m: [0.01, 0, 0]
    standoff_m: 0.05
    camera_roll_rad: 3.243460952792061
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: -0.17453292519943295
    pivot_step: 0
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.4363323129985824, 0], [0, -0.4363323129985824, 0], [0, 0, 0.4363323129985824], [0, 0, -0.4363323129985824], [0.7, 0.30543261909900765, -0.30543261909900765], [-0.7, -0.30543261909900765, 0.30543261909900765]]
  - name: hole-2/roll35/tilt0x0y/turns25/rise
    x_m: -0.02174
    y_m: 0.49953
    z_m: 0.05
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: -0.6
    pitch_m: 0.01
    steps: 20
    step_m: [0, 0, 0.002]
    standoff_m: 0.05
    camera_roll_rad: 1.4108652381980153
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: 0
    pivot_step: 0
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.4363323129985824, 0], [0, -0.4363323129985824, 0], [0, 0, 0.4363323129985824], [0, 0, -0.4363323129985824], [0.7, 0.30543261909900765, -0.30543261909900765], [-0.7, -0.30543261909900765, 0.30543261909900765]]
  - name: hole-5/roll-105/tilt0x0y/turns15/rise
    x_m: 0.00649
    y_m: 0.54079
    z_m: 0.2
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: -0.6
    pitch_m: 0.01
    steps: 20
    step_m: [0, 0, 0.002]
    standoff_m: 0.05
    camera_roll_rad: -1.4325957145940462
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: 0
    pivot_step: 0
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.2617993877991494, 0], [0, -0.2617993877991494, 0], [0, 0, 0.2617993877991494], [0, 0, -0.2617993877991494], [0.7, 0.18325957145940458, -0.18325957145940458], [-0.7, -0.18325957145940458, 0.18325957145940458]]
  - name: hole-1/roll175/tilt-10x0y/turns25/pivot0
    x_m: 0.40858999999999995
    y_m: 0.28819
    z_m: 0.05
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: -1.6
    pitch_m: 0.01
    steps: 60
    step_m: [0.01, 0, 0]
    standoff_m: 0.05
    camera_roll_rad: 3.4543261909900767
    camera_tilt_x_rad: -0.17453292519943295
    camera_tilt_y_rad: 0
    pivot_step: 0
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.4363323129985824, 0], [0, -0.4363323129985824, 0], [0, 0, 0.4363323129985824], [0, 0, -0.4363323129985824], [0.7, 0.30543261909900765, -0.30543261909900765], [-0.7, -0.30543261909900765, 0.30543261909900765]]
  - name: hole-3/roll140/tilt0x0y/turns25/pivot60
    x_m: -0.43209
    y_m: 0.2516
    z_m: 0.05
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: 0.4
    pitch_m: 0.01
    steps: 60
    step_m: [0.01, 0, 0]
    standoff_m: 0.05
    camera_roll_rad: 3.6434609527920614
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: 0
    pivot_step: 60
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.4363323129985824, 0], [0, -0.4363323129985824, 0], [0, 0, 0.4363323129985824], [0, 0, -0.4363323129985824], [0.7, 0.30543261909900765, -0.30543261909900765], [-0.7, -0.30543261909900765, 0.30543261909900765]]
  - name: hole-5/roll-35/tilt10x0y/turns25/pivot60
    x_m: 0.00649
    y_m: 0.54079
    z_m: 0.2
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: -0.6
    pitch_m: 0.01
    steps: 60
    step_m: [0.01, 0, 0]
    standoff_m: 0.05
    camera_roll_rad: -0.21086523819801528
    camera_tilt_x_rad: 0.17453292519943295
    camera_tilt_y_rad: 0
    pivot_step: 60
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.4363323129985824, 0], [0, -0.4363323129985824, 0], [0, 0, 0.4363323129985824], [0, 0, -0.4363323129985824], [0.7, 0.30543261909900765, -0.30543261909900765], [-0.7, -0.30543261909900765, 0.30543261909900765]]
  - name: hole-1/roll140/tilt0x0y/turns15/rise
    x_m: 0.40858999999999995
    y_m: 0.28819
    z_m: 0.05
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: -1.6
    pitch_m: 0.01
    steps: 20
    step_m: [0, 0, 0.002]
    standoff_m: 0.05
    camera_roll_rad: 2.843460952792061
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: 0
    pivot_step: 0
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.2617993877991494, 0], [0, -0.2617993877991494, 0], [0, 0, 0.2617993877991494], [0, 0, -0.2617993877991494], [0.7, 0.18325957145940458, -0.18325957145940458], [-0.7, -0.18325957145940458, 0.18325957145940458]]
  - name: hole-1/roll-35/tilt0x10y/turns25/pivot60
    x_m: 0.40858999999999995
    y_m: 0.28819
    z_m: 0.05
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: -1.6
    pitch_m: 0.01
    steps: 60
    step_m: [0.01, 0, 0]
    standoff_m: 0.05
    camera_roll_rad: -0.21086523819801528
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: 0.17453292519943295
    pivot_step: 60
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.4363323129985824, 0], [0, -0.4363323129985824, 0], [0, 0, 0.4363323129985824], [0, 0, -0.4363323129985824], [0.7, 0.30543261909900765, -0.30543261909900765], [-0.7, -0.30543261909900765, 0.30543261909900765]]
  - name: hole-1/roll-140/tilt0x10y/turns15/pivot60
    x_m: 0.40858999999999995
    y_m: 0.28819
    z_m: 0.05
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: -1.6
    pitch_m: 0.01
    steps: 60
    step_m: [0.01, 0, 0]
    standoff_m: 0.05
    camera_roll_rad: -2.0434609527920613
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: 0.17453292519943295
    pivot_step: 60
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.2617993877991494, 0], [0, -0.2617993877991494, 0], [0, 0, 0.2617993877991494], [0, 0, -0.2617993877991494], [0.7, 0.18325957145940458, -0.18325957145940458], [-0.7, -0.18325957145940458, 0.18325957145940458]]

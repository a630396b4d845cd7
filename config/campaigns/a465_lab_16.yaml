# The lab's calibration campaign of the A465 (config/daemon/rmcd.yaml, config/labsim/a465_lab.yaml, the README's main
# job): sixteen placements in the holes of the nine-hole table, chosen by rmc-design for the smallest predicted
# validation error within what the lab's measurement head measures: camera tilts of at most 8 deg at the taught pose
# and pivot turns of 10 and 12 deg on top (at most 20 deg in all: steeper frames failed in the vision pipeline in the
# simulated lab), about steps 10, 30 and 50 of the 60 (graduations on both sides of the image), rise lines of 20 steps
# of 0.45 mm, which keep the displacement sensor within its 40-60 mm range (config/sensors/lab_laser_triangulation.yaml;
# from the 50 mm standoff to 59 mm), and no joint move the daemon would refuse (rmc-design's max_joint_step_rad).
# 880 images. Simulated with rmc-sim and solved, the calibrated A465's validation error is 54.5 and 46.7 um RMS for
# seeds 1003 and 11 (taught work frame; about 480 um nominal) against its 50 um repeatability
# (docs/experiment-design.md). Made with
#   build/tools/rmc-design config/campaigns/a465_nine_holes.yaml --choose 16 --objective accuracy \
#     --camera-rolls-deg 0,35,70,105,140,175,-35,-70,-105,-140 --tilts-deg 0,8 --pivot-steps 10,30,50 \
#     --pivot-tilts-deg 10,12 --rise-steps 20 --rise-step-mm 0.45 --out config/campaigns/a465_lab_16.yaml
# Written by rmc-design from config/campaigns/a465_nine_holes.yaml: 16 of 1754 feasible candidate placements (3600 made), chosen by the accuracy objective.
# Predicted validation RMS (tool position, rigid motion removed): 159.654 um for the source plan, 52.093 um for this one (docs/experiment-design.md).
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
  - name: hole-6/roll-35/tilt0x-8y/turns12/pivot10
    x_m: -0.45156
    y_m: 0.29764999999999997
    z_m: 0.2
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: 0.4
    pitch_m: 0.01
    steps: 60
    step_m: [0.01, 0, 0]
    standoff_m: 0.05
    camera_roll_rad: 0.18913476180198474
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: -0.13962634015954636
    pivot_step: 10
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.20943951023931956, 0], [0, -0.20943951023931956, 0], [0, 0, 0.20943951023931956], [0, 0, -0.20943951023931956], [0.7, 0.1466076571675237, -0.1466076571675237], [-0.7, -0.1466076571675237, 0.1466076571675237]]
  - name: hole-9/roll-140/tilt8x0y/turns12/pivot50
    x_m: -0.43209
    y_m: 0.2516
    z_m: 0.35
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: 0.4
    pitch_m: 0.01
    steps: 60
    step_m: [0.01, 0, 0]
    standoff_m: 0.05
    camera_roll_rad: -2.0434609527920613
    camera_tilt_x_rad: 0.13962634015954636
    camera_tilt_y_rad: 0
    pivot_step: 50
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.20943951023931956, 0], [0, -0.20943951023931956, 0], [0, 0, 0.20943951023931956], [0, 0, -0.20943951023931956], [0.7, 0.1466076571675237, -0.1466076571675237], [-0.7, -0.1466076571675237, 0.1466076571675237]]
  - name: hole-3/roll175/tilt0x-8y/turns12/pivot10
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
    camera_roll_rad: 4.254326190990077
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: -0.13962634015954636
    pivot_step: 10
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.20943951023931956, 0], [0, -0.20943951023931956, 0], [0, 0, 0.20943951023931956], [0, 0, -0.20943951023931956], [0.7, 0.1466076571675237, -0.1466076571675237], [-0.7, -0.1466076571675237, 0.1466076571675237]]
  - name: hole-1/roll-105/tilt0x0y/turns12/rise
    x_m: 0.40858999999999995
    y_m: 0.28819
    z_m: 0.05
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: -1.6
    pitch_m: 0.01
    steps: 20
    step_m: [0, 0, 0.00045000000000000004]
    standoff_m: 0.05
    camera_roll_rad: -1.4325957145940462
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: 0
    pivot_step: 0
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.20943951023931956, 0], [0, -0.20943951023931956, 0], [0, 0, 0.20943951023931956], [0, 0, -0.20943951023931956], [0.7, 0.1466076571675237, -0.1466076571675237], [-0.7, -0.1466076571675237, 0.1466076571675237]]
  - name: hole-1/roll105/tilt0x8y/turns12/pivot10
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
    camera_roll_rad: 2.232595714594046
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: 0.13962634015954636
    pivot_step: 10
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.20943951023931956, 0], [0, -0.20943951023931956, 0], [0, 0, 0.20943951023931956], [0, 0, -0.20943951023931956], [0.7, 0.1466076571675237, -0.1466076571675237], [-0.7, -0.1466076571675237, 0.1466076571675237]]
  - name: hole-8/roll140/tilt0x0y/turns12/pivot30
    x_m: -0.02174
    y_m: 0.49953
    z_m: 0.35
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: -0.6
    pitch_m: 0.01
    steps: 60
    step_m: [0.01, 0, 0]
    standoff_m: 0.05
    camera_roll_rad: 2.443460952792061
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: 0
    pivot_step: 30
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.20943951023931956, 0], [0, -0.20943951023931956, 0], [0, 0, 0.20943951023931956], [0, 0, -0.20943951023931956], [0.7, 0.1466076571675237, -0.1466076571675237], [-0.7, -0.1466076571675237, 0.1466076571675237]]
  - name: hole-4/roll105/tilt0x0y/turns12/rise
    x_m: 0.45857
    y_m: 0.28673000000000004
    z_m: 0.2
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: -1.6
    pitch_m: 0.01
    steps: 20
    step_m: [0, 0, 0.00045000000000000004]
    standoff_m: 0.05
    camera_roll_rad: 1.8325957145940461
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: 0
    pivot_step: 0
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.20943951023931956, 0], [0, -0.20943951023931956, 0], [0, 0, 0.20943951023931956], [0, 0, -0.20943951023931956], [0.7, 0.1466076571675237, -0.1466076571675237], [-0.7, -0.1466076571675237, 0.1466076571675237]]
  - name: hole-9/roll-140/tilt0x0y/turns12/pivot30
    x_m: -0.43209
    y_m: 0.2516
    z_m: 0.35
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: 0.4
    pitch_m: 0.01
    steps: 60
    step_m: [0.01, 0, 0]
    standoff_m: 0.05
    camera_roll_rad: -2.0434609527920613
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: 0
    pivot_step: 30
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.20943951023931956, 0], [0, -0.20943951023931956, 0], [0, 0, 0.20943951023931956], [0, 0, -0.20943951023931956], [0.7, 0.1466076571675237, -0.1466076571675237], [-0.7, -0.1466076571675237, 0.1466076571675237]]
  - name: hole-3/roll140/tilt0x0y/turns12/rise
    x_m: -0.43209
    y_m: 0.2516
    z_m: 0.05
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: 0.4
    pitch_m: 0.01
    steps: 20
    step_m: [0, 0, 0.00045000000000000004]
    standoff_m: 0.05
    camera_roll_rad: 3.6434609527920614
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: 0
    pivot_step: 0
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.20943951023931956, 0], [0, -0.20943951023931956, 0], [0, 0, 0.20943951023931956], [0, 0, -0.20943951023931956], [0.7, 0.1466076571675237, -0.1466076571675237], [-0.7, -0.1466076571675237, 0.1466076571675237]]
  - name: hole-2/roll-70/tilt0x-8y/turns12/pivot50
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
    camera_roll_rad: -0.42173047639603056
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: -0.13962634015954636
    pivot_step: 50
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.20943951023931956, 0], [0, -0.20943951023931956, 0], [0, 0, 0.20943951023931956], [0, 0, -0.20943951023931956], [0.7, 0.1466076571675237, -0.1466076571675237], [-0.7, -0.1466076571675237, 0.1466076571675237]]
  - name: hole-6/roll-35/tilt0x0y/turns12/rise
    x_m: -0.45156
    y_m: 0.29764999999999997
    z_m: 0.2
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: 0.4
    pitch_m: 0.01
    steps: 20
    step_m: [0, 0, 0.00045000000000000004]
    standoff_m: 0.05
    camera_roll_rad: 0.18913476180198474
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: 0
    pivot_step: 0
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.20943951023931956, 0], [0, -0.20943951023931956, 0], [0, 0, 0.20943951023931956], [0, 0, -0.20943951023931956], [0.7, 0.1466076571675237, -0.1466076571675237], [-0.7, -0.1466076571675237, 0.1466076571675237]]
  - name: hole-9/roll-70/tilt8x0y/turns12/pivot30
    x_m: -0.43209
    y_m: 0.2516
    z_m: 0.35
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: 0.4
    pitch_m: 0.01
    steps: 60
    step_m: [0.01, 0, 0]
    standoff_m: 0.05
    camera_roll_rad: -0.8217304763960306
    camera_tilt_x_rad: 0.13962634015954636
    camera_tilt_y_rad: 0
    pivot_step: 30
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.20943951023931956, 0], [0, -0.20943951023931956, 0], [0, 0, 0.20943951023931956], [0, 0, -0.20943951023931956], [0.7, 0.1466076571675237, -0.1466076571675237], [-0.7, -0.1466076571675237, 0.1466076571675237]]
  - name: hole-3/roll175/tilt0x8y/turns12/pivot50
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
    camera_roll_rad: 4.254326190990077
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: 0.13962634015954636
    pivot_step: 50
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.20943951023931956, 0], [0, -0.20943951023931956, 0], [0, 0, 0.20943951023931956], [0, 0, -0.20943951023931956], [0.7, 0.1466076571675237, -0.1466076571675237], [-0.7, -0.1466076571675237, 0.1466076571675237]]
  - name: hole-6/roll70/tilt0x0y/turns12/rise
    x_m: -0.45156
    y_m: 0.29764999999999997
    z_m: 0.2
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: 0.4
    pitch_m: 0.01
    steps: 20
    step_m: [0, 0, 0.00045000000000000004]
    standoff_m: 0.05
    camera_roll_rad: 2.021730476396031
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: 0
    pivot_step: 0
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.20943951023931956, 0], [0, -0.20943951023931956, 0], [0, 0, 0.20943951023931956], [0, 0, -0.20943951023931956], [0.7, 0.1466076571675237, -0.1466076571675237], [-0.7, -0.1466076571675237, 0.1466076571675237]]
  - name: hole-9/roll175/tilt8x0y/turns12/pivot50
    x_m: -0.43209
    y_m: 0.2516
    z_m: 0.35
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: 0.4
    pitch_m: 0.01
    steps: 60
    step_m: [0.01, 0, 0]
    standoff_m: 0.05
    camera_roll_rad: 3.4543261909900767
    camera_tilt_x_rad: 0.13962634015954636
    camera_tilt_y_rad: 0
    pivot_step: 50
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.20943951023931956, 0], [0, -0.20943951023931956, 0], [0, 0, 0.20943951023931956], [0, 0, -0.20943951023931956], [0.7, 0.1466076571675237, -0.1466076571675237], [-0.7, -0.1466076571675237, 0.1466076571675237]]
  - name: hole-6/roll-140/tilt0x0y/turns12/rise
    x_m: -0.45156
    y_m: 0.29764999999999997
    z_m: 0.2
    roll_rad: 0
    pitch_rad: 0
    yaw_rad: 0.4
    pitch_m: 0.01
    steps: 20
    step_m: [0, 0, 0.00045000000000000004]
    standoff_m: 0.05
    camera_roll_rad: -1.6434609527920612
    camera_tilt_x_rad: 0
    camera_tilt_y_rad: 0
    pivot_step: 0
    pivot_turns_rad: [[0.7, 0, 0], [-0.7, 0, 0], [1.2, 0, 0], [0, 0.20943951023931956, 0], [0, -0.20943951023931956, 0], [0, 0, 0.20943951023931956], [0, 0, -0.20943951023931956], [0.7, 0.1466076571675237, -0.1466076571675237], [-0.7, -0.1466076571675237, 0.1466076571675237]]

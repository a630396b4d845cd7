# The simulated lab of the CRS A465 (docs/labsim.md): the lab's campaign plan (sixteen placements of the 600 mm
# ruler, config/campaigns/a465_lab_16.yaml: the nominal robot with the measurement head as its tool, the placements,
# the placement errors, the teach posture), the measurement head's camera, ruler and displacement sensor, the
# A465's repeatability, and a controller at its real speed. Start it with
#   build/daemon/labsim/rmc-labsim --config config/labsim/a465_lab.yaml --verbose
# then a465-bridge on the link below (docs/labsim.md, "By hand").
schema: rmc-labsim/1
plan: ../campaigns/a465_lab_16.yaml
# The truth is the plan's own: random deviations of 0.1 mm and 0.1 mrad (seed 3). To replace it:
#   truth: {random: {length_m: 1e-4, angle_rad: 1e-4, seed: 5}}
camera: ../cameras/pulnix_1x.yaml
ruler: ../rulers/lab_600mm_1mm.yaml
sensor: ../sensors/lab_laser_triangulation.yaml
camera_name: flange
# The plan's 25 urad per joint: about 17 um at the tool, near the A465's stated +-0.05 mm.
joint_repeatability_rad: 2.5e-5
seed: 1003
controller:
  link: /tmp/rmc-labsim-a465        # a465-bridge opens this (serial.device)
  time_scale: 1                     # real time; tests use 10 to 50
  speed_percent: 50
lcm_url: "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
heartbeat_period_s: 1
truth_file: /tmp/rmc-labsim-a465-truth.csv
nominal_robot_file: /tmp/rmc-labsim-a465-nominal.yaml
operator:
  mode: auto
  teaching_error_rad: 0             # the operator centres the camera on graduation 0 exactly (then repeatability)
  wait_for_joint_state: true
  confirm_retry_s: 3
image:
  encoding: png
  blur_sigma_px: 0.7                # a focused 1X lens, a little softer than one pixel
  shot_noise: true                  # the camera file's read noise (1 grey level) is used
  vignetting_power: 4
  white_grey: 250
# No faults in the lab's own simulation; docs/labsim.md lists them, for example
# faults:
#   drop_frames: {count: 2, probability: 0.1, after: 5}
#   stall_camera: {count: 1, after: 20, duration_s: 3}
#   controller:
#     - {kind: drop_replies, at_s: 30, count: 1, verb: moves}
#     - {kind: disconnect, at_s: 60, down_s: 2}

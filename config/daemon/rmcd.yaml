# rmcd's configuration for the lab's Thermo CRS A465 with the measurement head (docs/rmcd.md, "Configuration").
# Paths are relative to this file's folder.
schema: rmc-rmcd/1
# The campaign: its placements and steps, and the nominal robot with the camera as its tool (the plan's robot file
# and tool). A `robot:` key would replace that robot (it must carry the camera as its tool).
plan: ../campaigns/a465_lab_16.yaml
camera: ../cameras/pulnix_1x.yaml
ruler: ../rulers/lab_600mm_1mm.yaml
sensor: ../sensors/lab_laser_triangulation.yaml
# ttl=0: nothing leaves the host (docs/messages.md, "Providers").
# recv_buf_size: frames are 0.6 MB PNGs, which the kernel's default socket buffer (208 kB) drops now and then.
lcm_url: "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"
# Campaigns go into OUTPUT_DIR/<campaign name>/ (the unit file's StateDirectory).
output_dir: /var/lib/rmcd/campaigns
bridge_source: a465-bridge
# The key a465-bridge reads too (its auth.key_file): every move rmcd sends is signed with it.
bridge_key_file: /etc/rmc/bridge.key
# 0: the controller's own speed.
move_speed_percent: 20
safety:
  # The camera (tool) by the nominal kinematics of every target, world frame: within the arm's reach over the
  # nine-hole table, never lower than 20 mm above its lowest top (z = 50 mm; the camera works at 100 mm there,
  # and the repeatability campaign approaches from 20 mm below that).
  workspace_min_m: [-0.75, -0.75, 0.07]
  workspace_max_m: [0.75, 0.75, 0.80]
  # Per joint, rad. A step of 10 mm moves no joint by more than a few hundredths of a rad; the returns along a line
  # to its pivot step move the arm by up to 1.4 rad, the pivot turns the wrist by up to 1.5 rad (test_rmcd_config
  # prints the lab plan's largest steps). Below pi for joints 1-5, so that a jump to another IK branch is still
  # refused; joint 6 (the camera's roll about the flange axis) unwinds by up to 5.3 rad where the turns reach its
  # limit, which moves nothing but the camera about its own axis.
  max_joint_step_rad: [2.0, 2.0, 2.0, 2.0, 2.0, 6.0]
  heartbeat_stale_s: 2.0
retries:
  capture: 3
  move: 2
timeouts:
  move_s: 30
  capture_s: 5
  joint_state_s: 1.0
repeatability:
  cycles: 5
  approach_m: 0.02

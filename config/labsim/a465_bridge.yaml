# a465-bridge's configuration for the simulated lab (docs/labsim.md, "By hand"): the controller is rmc-labsim's
# C500C emulator behind the link that config/labsim/a465_lab.yaml makes (controller.link). Make the key first:
#   build/daemon/a465-bridge --new-key /tmp/rmc-labsim-bridge.key
# (rmcd reads the same file: bridge_key_file).
schema: rmc-a465-bridge/1
serial:
  device: /tmp/rmc-labsim-a465
  baud_rate: 57600
  framing: 8N1
controller:
  app: test
  reply_timeout_s: 2
  move_timeout_s: 60
# The joint limits the bridge keeps every command within.
robot: ../robots/crs_a465.yaml
limits:
  # The emulator runs in real time here (time_scale: 1): the A465's own top speeds.
  max_joint_speed_deg_s: [180, 180, 180, 171, 173, 171]
  # rmcd's safety.max_joint_step_rad (2.0 rad, 6.0 rad for the camera's roll), in degrees.
  max_joint_step_deg: [115, 115, 115, 115, 115, 344]
auth:
  key_file: /tmp/rmc-labsim-bridge.key
  sender: rmcd
lcm_url: "udpm://239.255.76.67:7667?ttl=0"
joint_state_period_s: 0.1
heartbeat_period_s: 1
reconnect_period_s: 1

# a465-bridge's configuration for the lab's Thermo CRS A465 on the C500C's front serial port (docs/a465-protocol.md).
# Install as /etc/rmc/a465-bridge.yaml (with the robot file beside it, or an absolute path below) and make the key
# both a465-bridge and rmcd read (group rmc, not readable by others):
#   a465-bridge --new-key /etc/rmc/bridge.key && chgrp rmc /etc/rmc/bridge.key
schema: rmc-a465-bridge/1
serial:
  device: /dev/ttyS0
  baud_rate: 57600
  framing: 8N1
controller:
  app: test
  reply_timeout_s: 2
  move_timeout_s: 60
  # Check against the real controller before the first move (docs/a465-protocol.md, "To check").
  joint_signs: [1, 1, 1, 1, 1, 1]
  joint_offsets_deg: [0, 0, 0, 0, 0, 0]
# The joint limits the bridge keeps every command within, less limits.command_margin_deg.
robot: ../robots/crs_a465.yaml
limits:
  command_margin_deg: 0.2
  reading_margin_deg: 2
  # rmcd's safety.max_joint_step_rad (2.0 rad, 6.0 rad for the camera's roll), in degrees.
  max_joint_step_deg: [115, 115, 115, 115, 115, 344]
  # The A465's (robots-and-controller.md): a reading that changes faster is not believed.
  max_joint_speed_deg_s: [180, 180, 180, 171, 173, 171]
  max_straight_step_m: 0.05
  max_straight_turn_deg: 11.5
auth:
  key_file: /etc/rmc/bridge.key
  sender: rmcd
  max_command_age_s: 5
lcm_url: "udpm://239.255.76.67:7667?ttl=0"
joint_state_period_s: 0.1
heartbeat_period_s: 1
reconnect_period_s: 1

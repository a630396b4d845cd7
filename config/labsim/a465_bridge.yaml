# a465-bridge's configuration for the simulated lab (docs/labsim.md, "By hand"): the controller is rmc-labsim's
# C500C emulator behind the link that config/labsim/a465_lab.yaml makes (controller.link).
schema: rmc-a465-bridge/1
serial:
  device: /tmp/rmc-labsim-a465
  baud_rate: 57600
  framing: 8N1
controller:
  app: test
  reply_timeout_s: 2
  move_timeout_s: 60
lcm_url: "udpm://239.255.76.67:7667?ttl=0"
joint_state_period_s: 0.1
heartbeat_period_s: 1
reconnect_period_s: 1

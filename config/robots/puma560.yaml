# Puma 560, the cross-check reference: the standard-DH model of Peter Corke's Robotics Toolbox.
schema: rmc-robot/1
name: puma560
description: Unimation Puma 560 as roboticstoolbox.models.DH.Puma560 (no base or tool transform, no offsets).
convention: standard_dh
joints:
  - {theta_offset_deg: 0, d_m: 0.67183, a_m: 0, alpha_deg: 90, limits_deg: [-160, 160]}
  - {theta_offset_deg: 0, d_m: 0, a_m: 0.4318, alpha_deg: 0, limits_deg: [-45, 225]}
  - {theta_offset_deg: 0, d_m: 0.15005, a_m: 0.0203, alpha_deg: -90, limits_deg: [-225, 45]}
  - {theta_offset_deg: 0, d_m: 0.4318, a_m: 0, alpha_deg: 90, limits_deg: [-110, 170]}
  - {theta_offset_deg: 0, d_m: 0, a_m: 0, alpha_deg: -90, limits_deg: [-100, 100]}
  - {theta_offset_deg: 0, d_m: 0, a_m: 0, alpha_deg: 0, limits_deg: [-266, 266]}
repeatability_m: 0.0001
sources:
  geometry: Robotics Toolbox for Python 1.5.0, roboticstoolbox.models.DH.Puma560 (d, a, alpha as listed).
  joint_limits: The same model's qlim.
  repeatability: Unimation's stated +-0.1 mm for the Puma 560.

# Thermo CRS A465, the lab robot (C500C controller). Standard DH.
# Verify joint zeros and signs against the real controller before trusting this table for the real robot.
schema: rmc-robot/1
name: crs_a465
description: >-
  Thermo CRS A465 six-axis arm, nominal geometry. Joint angles are those of this model: at all zeros the arm
  points straight up (shoulder, elbow and wrist axes horizontal, flange facing up).
convention: standard_dh
# Rows: the link transform Rz(q + theta_offset) Tz(d) Tx(a) Rx(alpha).
joints:
  - {theta_offset_deg: 0, d_m: 0.3302, a_m: 0, alpha_deg: -90, limits_deg: [-175, 175]}
  - {theta_offset_deg: -90, d_m: 0, a_m: 0.3048, alpha_deg: 0, limits_deg: [-90, 90]}
  - {theta_offset_deg: -90, d_m: 0, a_m: 0, alpha_deg: -90, limits_deg: [-110, 110]}
  - {theta_offset_deg: 0, d_m: 0.3302, a_m: 0, alpha_deg: 90, limits_deg: [-180, 180]}
  - {theta_offset_deg: 0, d_m: 0, a_m: 0, alpha_deg: -90, limits_deg: [-105, 105]}
  - {theta_offset_deg: 180, d_m: 0.0762, a_m: 0, alpha_deg: 0, limits_deg: [-180, 180]}
repeatability_m: 0.00005
sources:
  geometry: >-
    Link lengths 13, 12, 13 and 3 in (0.3302, 0.3048, 0.3302, 0.0762 m), no shoulder or elbow offset:
    mikael-s-persson/ReaK build_P3R3R_model.cc and cvut/pyrocon robotCRS.py ("read from documentation").
    Frame layout, joint zeros and signs: the RoboDK modified-DH table (SaltworkerMLU/robotkinematicscatalogue
    CRS_A465.py) rows (alpha, a, d, theta0) (0,0,330,0) (-90,0,0,-90) (0,305,0,-90) (-90,0,330,0) (90,0,0,0)
    (-90,0,76,180), converted exactly to standard DH.
  joint_limits: ReaK and RoboDK CRS_A465.py, +-175, +-90, +-110, +-180, +-105, +-180 deg.
  repeatability: Stated +-0.05 mm (Simpson and Hayes, section 5), confirmed in their lab.

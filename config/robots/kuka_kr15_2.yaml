# KUKA KR 15/2, the robot of the paper's simulation. Standard DH.
schema: rmc-robot/1
name: kuka_kr15_2
description: >-
  KUKA KR 15/2, nominal geometry of the only public DH table. Joint angles follow KUKA's zeros for A2 and A3
  (A2 = -90 deg: upper arm vertical; A3 = +90 deg: forearm horizontal); joints 1, 4 and 6 turn right-handed about
  their DH axes, the opposite of KUKA's left-handed A1, A4, A6, so negate those three when reading a KUKA pendant.
convention: standard_dh
joints:
  - {theta_offset_deg: 0, d_m: 0.675, a_m: 0.300, alpha_deg: -90, limits_deg: [-185, 185]}
  - {theta_offset_deg: 0, d_m: 0, a_m: 0.650, alpha_deg: 0, limits_deg: [-155, 35]}
  - {theta_offset_deg: -90, d_m: 0, a_m: 0.150, alpha_deg: -90, limits_deg: [-130, 154]}
  - {theta_offset_deg: 0, d_m: 0.600, a_m: 0, alpha_deg: 90, limits_deg: [-350, 350]}
  - {theta_offset_deg: 0, d_m: 0, a_m: 0, alpha_deg: 90, limits_deg: [-130, 130]}
  - {theta_offset_deg: 0, d_m: -0.140, a_m: 0, alpha_deg: 180, limits_deg: [-350, 350]}
repeatability_m: 0.0001
sources:
  geometry: >-
    Rows (d, a, alpha) from the student script Celula_IDF_corte.m (public repository gn6ks/kuka_15dimension,
    written for Corke's toolbox): J1 0.675, 0.300, -90; J2 0, 0.650, 0; J3 0, 0.150, -90; J4 0.600, 0, 90;
    J5 0, 0, 90; J6 -0.140, 0, 180. 300 + 650 + sqrt(600^2 + 150^2) = 1568.5 mm against the 1570 mm reach quoted.
    The script's q3 = 0 has the forearm at A3 = +90 deg, hence theta_offset -90 deg on joint 3.
  joint_limits: >-
    Not published for the KR 15/2; these are its successor KR 16-2's (ros-industrial kuka_experimental,
    kr16_2_macro.xacro): A1 +-185, A2 -155/+35, A3 -130/+154, A4 +-350, A5 +-130, A6 +-350 deg.
  repeatability: KUKA's usual figure for the KR 15/2 class, +-0.1 mm (datasheet value, not verified here).

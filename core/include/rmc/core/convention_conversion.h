// Exact conversions of one robot's geometry between standard DH, modified DH (Craig) and Hayati links.
//
// Standard DH link i is Rz Tz Tx Rx Ry; regrouping the product of all links as
//   [Rz(q1) Tz(d1)] [Tx(a1) Rx(alpha1) Ry(beta1) Rz(q2) Tz(d2)] ... [Tx(an) Rx(alphan) Ry(betan)]
// gives the modified-DH links, with (a_n, alpha_n) carried to the flange. No value is recomputed, so both forms
// give the same flange and tool poses to rounding. See docs/kinematics.md.
#pragma once

#include "rmc/core/robot_model.h"

namespace rmc {

// Throws std::invalid_argument if the model is not standard DH, or if its last link has a Hayati beta (which
// modified DH cannot carry to the flange).
RobotModel ToModifiedDH(const RobotModel& standard_dh);

// Throws std::invalid_argument if the model is not modified DH. The first link's (alpha_0, a_0, beta_0) become
// part of the base transform.
RobotModel ToStandardDH(const RobotModel& modified_dh);

// Makes standard-DH joint `joint` (1-based) a Hayati link: beta replaces d as its parameter and d moves to the
// next joint, which is exact because the two axes are parallel. Requires alpha and beta of that joint to be
// exactly zero and a next joint; throws std::invalid_argument naming the joint otherwise.
RobotModel ToHayati(const RobotModel& standard_dh, int joint);

// Makes Hayati joint `joint` a DH link again; requires its beta to be zero (a non-zero beta has no DH form).
RobotModel FromHayati(const RobotModel& standard_dh, int joint);

}  // namespace rmc

// Forward kinematics of four configurations at once, in SIMD lanes (lanes.h): how inverse kinematics checks its
// closed-form candidates. It applies the elementary motions of ToolPose (forward_kinematics.h) for a modified-DH
// chain, with the same prepared values (PreparedChain of the real geometry, Hayati betas included) and the joint
// angles' sines and cosines from SLEEF's sincos of the same accuracy (3.5 ulp), but from the last link inwards: on
// the tool point and on frame 6's x and z axes (its y axis is z x x), which is all a pose needs and cheaper than
// composing matrices.
//
// It works in frame 0', after the base transform and the first link's alpha_0, a_0, beta_0 (they carry no joint):
// the caller compares with the target brought into frame 0', which changes neither a distance nor the angle
// between two orientations. The tool's orientation is frame 6's turned by a constant, so its orientation error is
// frame 6's.
//
// The chain's values are prepared once (LaneChain, plain); the kinematics itself is compiled once per SIMD target
// (simd_target.h), hence its inline namespace.
#pragma once

#include <array>

#include "lanes.h"
#include "rmc/core/forward_kinematics.h"
#include "rmc/core/frame.h"

namespace rmc::internal {

// The chain as the lane forward kinematics applies it, prepared once per robot (plain values).
struct LaneChain {
  struct Link {
    double d = 0.0;  // joint i + 1's offset along its axis
    // The common normal before joint i + 1 (link 0's is not applied: it is part of frame 0').
    double a = 0.0;
    CosSin<double> alpha{1.0, 0.0}, beta{1.0, 0.0};
    bool has_beta = false;
    double theta_offset = 0.0;
  };
  std::array<Link, 6> links{};
  Vec3<double> tool_point_6 = Vec3<double>::Zero();  // the tool frame's origin in frame 6
};

inline namespace RMC_SIMD_NAMESPACE {

struct LanePose {
  Lanes p[3];  // the tool frame's origin in frame 0'
  Lanes x[3];  // frame 6's axes in frame 0'
  Lanes y[3];
  Lanes z[3];
};

// chain: a 6-joint modified-DH chain (std::invalid_argument otherwise). tool_point_6: the tool frame's origin in
// frame 6 (flange pair and tool transform).
LaneChain MakeLaneChain(const PreparedChain<double>& chain, const Vec3<double>& tool_point_6);

// q: joint angles (rad) per lane, as forward kinematics takes them (theta offsets are added here).
void LanePoses(const LaneChain& chain, const Lanes q[6], LanePose* pose);

}  // namespace RMC_SIMD_NAMESPACE
}  // namespace rmc::internal

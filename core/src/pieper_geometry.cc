// The ideal geometry's constants for Pieper's method (pieper.h), prepared once per robot.
#include <cmath>
#include <stdexcept>
#include <string>

#include "pieper.h"

namespace rmc::internal {

namespace {

// An offset or a sine below this, relative to the arm's size, is a zero of the nominal table (sin(180 deg) comes
// out as 1.2e-16, not 0): the equation that it would weight is left out rather than divided by rounding noise.
constexpr double kZeroFraction = 1e-12;
// The wrist is degenerate when axis 5 is this close to parallel to axis 4 or 6 (|sin(alpha4) sin(alpha5)|): the
// three axes then no longer span the orientations, and theta5 would come from dividing by almost nothing.
constexpr double kMinWristSine = 1e-6;
// theta3 must move the wrist centre in the equation that determines it by at least this, relative to the arm's
// size; otherwise the elbow angle is undetermined by the position (a degenerate arm).
constexpr double kMinElbowEffect = 1e-9;
// |cos(alpha4)| and |cos(alpha5)| up to this make the wrist perpendicular (alpha4, alpha5 = +-90 deg given in double
// come out with cosines of about 6e-17): its two solutions are then mirror images, (t4 + pi, -t5, t6 + pi).
constexpr double kPerpendicularCosine = 1e-15;

void Require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument("InverseKinematics: " + message);
}

}  // namespace

PieperGeometry MakePieperGeometry(const RobotModel& mdh) {
  Require(mdh.convention == Convention::kModifiedDH && mdh.num_joints() == 6,
          "Pieper's method needs a 6-joint modified-DH chain");
  const std::vector<Link>& L = mdh.links;  // L[i] holds alpha_i, a_i, beta_i, theta_{i+1}, d_{i+1}
  PieperGeometry g;
  g.d1 = L[0].d;
  g.a1 = L[1].a;
  g.alpha1 = MakeCosSin(L[1].alpha);
  g.d2 = L[1].d;
  g.a2 = L[2].a;
  g.alpha2 = MakeCosSin(L[2].alpha);
  g.d3 = L[2].d;
  g.a3 = L[3].a;
  g.alpha3 = MakeCosSin(L[3].alpha);
  g.d4 = L[3].d;
  g.alpha4 = MakeCosSin(L[4].alpha);
  g.alpha5 = MakeCosSin(L[5].alpha);
  g.d6 = L[5].d;
  g.length_scale = 0.0;
  for (const Link& link : L) g.length_scale += std::abs(link.a) + std::abs(link.d);
  Require(g.length_scale > 0.0, "robot '" + mdh.name + "' has no link lengths");

  Require(std::abs(g.alpha4.s * g.alpha5.s) >= kMinWristSine,
          "robot '" + mdh.name + "': the wrist is degenerate, axis 5 is parallel to axis 4 or 6 (alpha_4 = " +
              std::to_string(L[4].alpha) + " rad, alpha_5 = " + std::to_string(L[5].alpha) + " rad)");
  const bool no_shoulder_offset = std::abs(g.a1) <= kZeroFraction * g.length_scale;
  const bool parallel_shoulder = std::abs(g.alpha1.s) <= kZeroFraction;
  Require(!(no_shoulder_offset && parallel_shoulder),
          "robot '" + mdh.name + "': axes 1 and 2 coincide (a_1 = 0 and sin(alpha_1) = 0), the arm is degenerate");
  g.elbow = no_shoulder_offset  ? ElbowEquation::kDistance
            : parallel_shoulder ? ElbowEquation::kHeight
                                : ElbowEquation::kQuartic;
  if (no_shoulder_offset) g.a1 = 0.0;
  if (parallel_shoulder) g.alpha1.s = 0.0;

  // Craig 4.7: (f1, f2, f3) = Rx(alpha2) [(a2, 0, 0) + Rz(theta3) (a3, -sin(alpha3) d4, cos(alpha3) d4 + d3)].
  const double sa2 = g.alpha2.s, ca2 = g.alpha2.c, sa3 = g.alpha3.s, ca3 = g.alpha3.c;
  const double along_axis3 = ca3 * g.d4 + g.d3;
  g.f1 = {g.a2, g.a3, g.d4 * sa3};
  g.f2 = {-sa2 * along_axis3, -ca2 * sa3 * g.d4, ca2 * g.a3};
  g.f3 = {ca2 * along_axis3, -sa2 * sa3 * g.d4, sa2 * g.a3};
  g.f_squared = {g.a2 * g.a2 + g.a3 * g.a3 + sa3 * sa3 * g.d4 * g.d4 + along_axis3 * along_axis3,
                 2.0 * g.a2 * g.a3, 2.0 * g.a2 * sa3 * g.d4};

  // theta3's effect on r (the wrist centre's squared distance from frame 1) and on its height z.
  const double scale = g.length_scale;
  const double r_effect = std::hypot(g.f_squared.A + 2.0 * g.d2 * g.f3.A, g.f_squared.B + 2.0 * g.d2 * g.f3.B);
  const double z_effect = std::hypot(g.f3.A, g.f3.B);
  const bool r_moves = r_effect > kMinElbowEffect * scale * scale;
  const bool z_moves = z_effect > kMinElbowEffect * scale;
  Require(g.elbow == ElbowEquation::kDistance   ? r_moves
          : g.elbow == ElbowEquation::kHeight ? z_moves
                                              : (r_moves || z_moves),
          "robot '" + mdh.name + "': theta3 does not move the wrist centre, the elbow angle is undetermined");
  // The factored quartic needs theta3 to move the wrist centre within the arm's plane (|f|^2 not constant).
  g.quartic_factors = g.elbow == ElbowEquation::kQuartic && std::abs(g.alpha1.c) <= kZeroFraction &&
                      std::abs(g.f3.A) + std::abs(g.f3.B) <= kZeroFraction * scale &&
                      std::hypot(g.f_squared.A, g.f_squared.B) > kMinElbowEffect * scale * scale;
  if (g.quartic_factors) {
    g.alpha1.c = 0.0;
    g.f3.A = g.f3.B = 0.0;
  }
  g.perpendicular_wrist = std::abs(g.alpha4.c) <= kPerpendicularCosine && std::abs(g.alpha5.c) <= kPerpendicularCosine;
  return g;
}

}  // namespace rmc::internal

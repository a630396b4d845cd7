#include "pieper.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "fast_atan2.h"
#include "polynomial_roots.h"

namespace rmc::internal {

namespace {

constexpr double kPi = 3.14159265358979323846;

// An offset or a sine below this, relative to the arm's size, is a zero of the nominal table (sin(180 deg) comes
// out as 1.2e-16, not 0): the equation that it would weight is left out rather than divided by rounding noise.
constexpr double kZeroFraction = 1e-12;
// The wrist is degenerate when axis 5 is this close to parallel to axis 4 or 6 (|sin(alpha4) sin(alpha5)|): the
// three axes then no longer span the orientations, and theta5 would come from dividing by almost nothing.
constexpr double kMinWristSine = 1e-6;
// theta3 must move the wrist centre in the equation that determines it by at least this, relative to the arm's
// size; otherwise the elbow angle is undetermined by the position (a degenerate arm).
constexpr double kMinElbowEffect = 1e-9;
// The wrist centre is this close to axis 1 or 2 (relative to the arm's size) only in the singular configuration
// itself. The angle about that axis then moves the wrist centre by less than rounding and the wrist takes up the
// orientation, so any value serves: the caller's free value is kept instead of dividing rounding noise.
constexpr double kOnAxisFraction = 1e-13;
// A square that rounding made slightly negative (|cos theta5| or the shoulder's circle just past 1 at the boundary
// of the workspace) is taken as zero up to this relative size; a spurious candidate this admits fails the
// forward-kinematics check of the caller.
constexpr double kSquareSlack = 1e-12;

// R * Rz(angle) and R * Rx(angle) in place: Frame::RotateLocal with the axis fixed, written out because GCC does
// not inline the general one here, and these run six times for each arm solution.
inline void TurnAboutZ(Mat3<double>* R, const CosSin<double>& cs) {
  const Vec3<double> x = R->col(0), y = R->col(1);
  R->col(0) = x * cs.c + y * cs.s;
  R->col(1) = y * cs.c - x * cs.s;
}
inline void TurnAboutX(Mat3<double>* R, const CosSin<double>& cs) {
  const Vec3<double> y = R->col(1), z = R->col(2);
  R->col(1) = y * cs.c + z * cs.s;
  R->col(2) = z * cs.c - y * cs.s;
}

Harmonic2 Product(const Harmonic1& x, const Harmonic1& y) {
  // cos^2 = (1 + cos 2t) / 2, sin^2 = (1 - cos 2t) / 2, cos sin = sin 2t / 2.
  Harmonic2 out;
  out.a0 = x.C * y.C + 0.5 * (x.A * y.A + x.B * y.B);
  out.a1 = x.A * y.C + y.A * x.C;
  out.b1 = x.B * y.C + y.B * x.C;
  out.a2 = 0.5 * (x.A * y.A - x.B * y.B);
  out.b2 = 0.5 * (x.A * y.B + y.A * x.B);
  return out;
}

Harmonic2 Combine(double wx, const Harmonic2& x, double wy, const Harmonic2& y) {
  return {wx * x.a0 + wy * y.a0, wx * x.a1 + wy * y.a1, wx * x.b1 + wy * y.b1, wx * x.a2 + wy * y.a2,
          wx * x.b2 + wy * y.b2};
}

Harmonic2 AsHarmonic2(const Harmonic1& x) { return {x.C, x.A, x.B, 0.0, 0.0}; }

double WrapAngle(double angle) {
  // Into (-pi, pi]; std::remainder only for the rare angle many turns out (a caller's free value).
  if (std::abs(angle) > 8.0 * kPi) angle = std::remainder(angle, 2.0 * kPi);
  while (angle > kPi) angle -= 2.0 * kPi;
  while (angle <= -kPi) angle += 2.0 * kPi;
  return angle;
}

// cos and sin of k pi / 4 and of 2 k pi / 4, the sample points for placing the substitution's point at infinity.
constexpr double kHalfSqrt2 = 0.70710678118654752440;
constexpr CosSin<double> kEighth[8] = {{1, 0},           {kHalfSqrt2, kHalfSqrt2},   {0, 1},  {-kHalfSqrt2, kHalfSqrt2},
                                      {-1, 0},          {-kHalfSqrt2, -kHalfSqrt2}, {0, -1}, {kHalfSqrt2, -kHalfSqrt2}};
constexpr CosSin<double> kQuarter[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};

struct ElbowRoot {
  double theta3;
  CosSin<double> cs;
};

// The real roots theta3 of F(theta3) = 0, F of degree 2 in theta3 (quartic) or 1 (quadratic).
//
// The substitution u = tan(psi / 2) turns F into a polynomial in u but loses the root psi = pi, which sits at
// u = infinity (the polynomial's leading coefficient is F there); a root near it would make the polynomial's
// leading coefficient tiny and its roots ill-conditioned. So F is written about a shifted angle,
// theta3 = phi + psi, with phi chosen among eight so that F(phi + pi) is the largest sample of |F|: the leading
// coefficient is then of the size of F itself and every root u is of moderate size.
int ElbowAngles(const Harmonic2& F, bool quartic, double near_miss, ElbowRoot roots[4]) {
  int best = 0;
  double best_value = -1.0;
  for (int k = 0; k < 8; ++k) {
    const double value = std::abs(F.a0 + F.a1 * kEighth[k].c + F.b1 * kEighth[k].s + F.a2 * kQuarter[k % 4].c +
                                  F.b2 * kQuarter[k % 4].s);
    if (value > best_value) {
      best = k;
      best_value = value;
    }
  }
  if (!(best_value > 0.0)) return 0;
  // phi = best pi/4 - pi: its cosine and sine are the sample's negated, those of 2 phi the sample's own.
  const CosSin<double> phi{-kEighth[best].c, -kEighth[best].s};
  const CosSin<double> two_phi = kQuarter[best % 4];
  // F(phi + psi) = a0 + a1' cos psi + b1' sin psi + a2' cos 2psi + b2' sin 2psi.
  const double a0 = F.a0;
  const double a1 = F.a1 * phi.c + F.b1 * phi.s;
  const double b1 = F.b1 * phi.c - F.a1 * phi.s;
  const double a2 = F.a2 * two_phi.c + F.b2 * two_phi.s;
  const double b2 = F.b2 * two_phi.c - F.a2 * two_phi.s;
  // (1 + u^2)^2 F with cos psi = (1 - u^2)/(1 + u^2), sin psi = 2u/(1 + u^2), cos 2psi = (1 - 6u^2 + u^4)/(1 + u^2)^2,
  // sin 2psi = 4u(1 - u^2)/(1 + u^2)^2; (1 + u^2) F for the quadratic. A near miss u0 +- i y becomes the two starts
  // u0 +- y, about 2 y / (1 + u0^2) either side in theta3.
  double u[4];
  int count = 0;
  if (quartic) {
    const double c[5] = {a0 - a1 + a2, 2.0 * b1 - 4.0 * b2, 2.0 * a0 - 6.0 * a2, 2.0 * b1 + 4.0 * b2, a0 + a1 + a2};
    count = RealRootsQuartic(c, u, near_miss);
  } else {
    count = RealRootsQuadratic(a0 - a1, 2.0 * b1, a0 + a1, u, near_miss);
  }
  for (int k = 0; k < count; ++k) {
    const double uu = u[k] * u[k];
    const double cos_psi = (1.0 - uu) / (1.0 + uu);
    const double sin_psi = 2.0 * u[k] / (1.0 + uu);
    roots[k].cs = {phi.c * cos_psi - phi.s * sin_psi, phi.s * cos_psi + phi.c * sin_psi};
    roots[k].theta3 = FastAtan2(roots[k].cs.s, roots[k].cs.c);
  }
  return count;
}

// theta4, theta5, theta6 from M = Rz(t4) Rx(alpha4) Rz(t5) Rx(alpha5) Rz(t6), the orientation of frame 6 in frame 3
// turned by alpha3. Returns the number of solutions (0, 1 when singular, 2).
int WristAngles(const PieperGeometry& g, const Mat3<double>& M, double free_theta4, double singularity_threshold,
                double near_miss, double out[2][3], bool* singular) {
  const double ca4 = g.alpha4.c, sa4 = g.alpha4.s, ca5 = g.alpha5.c, sa5 = g.alpha5.s;
  // Axis 6 seen from axis 4: M(2,2) = cos(alpha4) cos(alpha5) - sin(alpha4) sin(alpha5) cos(t5).
  double c5 = (ca4 * ca5 - M(2, 2)) / (sa4 * sa5);
  if (std::abs(c5) > 1.0 + kSquareSlack + 0.5 * near_miss * near_miss) return 0;
  if (std::abs(c5) > 1.0) c5 = std::copysign(2.0, c5) - c5;  // a near miss mirrored inside, as for the elbow
  // Third column: (M02, M12) = Rz(t4) (v0, v1) with v0 = sin(t5) sin(alpha5) and v1 as below. |sin t5| from
  // v0^2 = M02^2 + M12^2 - v1^2 is exact to rounding near t5 = 0 when the wrist is perpendicular (v1 = 0); the
  // textbook sqrt(1 - c5^2) would lose half the digits there.
  const double v1 = -(ca4 * sa5 * c5 + sa4 * ca5);
  const double v0_squared = M(0, 2) * M(0, 2) + M(1, 2) * M(1, 2) - v1 * v1;
  const double s5_magnitude = std::sqrt(std::max(v0_squared, 0.0)) / std::abs(sa5);
  if (s5_magnitude < singularity_threshold) {
    // Axes 4 and 6 aligned: only t4 + t6 (t5 = 0) or t4 - t6 (t5 = pi) is determined. t4 is the free value and
    // t6 takes the rest: Rz(t6) = (Rz(t4) Rx(alpha4) Rz(t5) Rx(alpha5))^T M.
    *singular = true;
    const double t5 = c5 > 0.0 ? 0.0 : kPi;
    Frame<double> W;
    W.RotateLocal(Axis::kZ, MakeCosSin(free_theta4));
    W.RotateLocal(Axis::kX, g.alpha4);
    W.RotateLocal(Axis::kZ, {c5 > 0.0 ? 1.0 : -1.0, 0.0});
    W.RotateLocal(Axis::kX, g.alpha5);
    const double n00 = W.R.col(0).dot(M.col(0));
    const double n10 = W.R.col(1).dot(M.col(0));
    out[0][0] = WrapAngle(free_theta4);
    out[0][1] = t5;
    out[0][2] = FastAtan2(n10, n00);
    return 1;
  }
  *singular = false;
  for (int k = 0; k < 2; ++k) {
    const double s5 = k == 0 ? s5_magnitude : -s5_magnitude;
    // Rz(t4) (v0, v1) = (M02, M12) gives t4; the third row (M20, M21) = (w0, w1) Rz(t6) gives t6.
    const double v0 = s5 * sa5;
    const double w0 = s5 * sa4;
    const double w1 = ca5 * c5 * sa4 + sa5 * ca4;
    out[k][0] = FastAtan2(v0 * M(1, 2) - v1 * M(0, 2), v0 * M(0, 2) + v1 * M(1, 2));
    out[k][1] = k == 0 ? FastAtan2(s5, c5) : -out[0][1];
    out[k][2] = FastAtan2(w1 * M(2, 0) - w0 * M(2, 1), w0 * M(2, 0) + w1 * M(2, 1));
  }
  return 2;
}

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
  return g;
}

void SolvePieper(const PieperGeometry& g, const Frame<double>& X_06, const std::array<double, 6>& free_theta,
                 double wrist_singularity_threshold, double near_miss, PieperSolutions* solutions) {
  solutions->count = 0;
  solutions->outcome = PieperOutcome::kWristCentreOutOfReach;
  const double sa1 = g.alpha1.s, ca1 = g.alpha1.c;

  // The wrist centre (origin of frames 4, 5 and 6) lies d6 back along z6; seen from frame 1's origin it is at
  // height z and squared distance r (Craig's r and z).
  const Vec3<double> p = X_06.p - g.d6 * X_06.R.col(2);
  const double z = p.z() - g.d1;
  const double r = p.x() * p.x() + p.y() * p.y() + z * z;

  // With (h1, h2) = Rz(theta2) (f1, f2) and F3 = f3 + d2, the wrist centre in frame 1 is
  // g = (a1 + h1, cos(alpha1) h2 - sin(alpha1) F3, sin(alpha1) h2 + cos(alpha1) F3). Then
  //   r = a1^2 + 2 a1 h1 + |f|^2 + 2 d2 f3 + d2^2   gives   Rh(theta3) := 2 a1 h1,
  //   z = sin(alpha1) h2 + cos(alpha1) F3          gives   Zh(theta3) := sin(alpha1) h2,
  // and h1^2 + h2^2 = f1^2 + f2^2 eliminates theta2.
  const Harmonic1& f1 = g.f1;
  const Harmonic1& f2 = g.f2;
  const Harmonic1& f3 = g.f3;
  const Harmonic1 Rh{r - g.a1 * g.a1 - g.d2 * g.d2 - g.f_squared.C - 2.0 * g.d2 * f3.C,
                     -g.f_squared.A - 2.0 * g.d2 * f3.A, -g.f_squared.B - 2.0 * g.d2 * f3.B};
  const Harmonic1 Zh{z - ca1 * (f3.C + g.d2), -ca1 * f3.A, -ca1 * f3.B};

  ElbowRoot elbow[4];
  int elbow_count = 0;
  switch (g.elbow) {
    case ElbowEquation::kQuartic: {
      // sin^2(alpha1) Rh^2 + 4 a1^2 Zh^2 - 4 a1^2 sin^2(alpha1) (f1^2 + f2^2) = 0.
      const Harmonic2 f12 = Combine(1.0, Product(f1, f1), 1.0, Product(f2, f2));
      const Harmonic2 lhs = Combine(sa1 * sa1, Product(Rh, Rh), 4.0 * g.a1 * g.a1, Product(Zh, Zh));
      elbow_count = ElbowAngles(Combine(1.0, lhs, -4.0 * g.a1 * g.a1 * sa1 * sa1, f12), true, near_miss, elbow);
      break;
    }
    case ElbowEquation::kDistance:
      elbow_count = ElbowAngles(AsHarmonic2(Rh), false, near_miss, elbow);
      break;
    case ElbowEquation::kHeight:
      elbow_count = ElbowAngles(AsHarmonic2(Zh), false, near_miss, elbow);
      break;
  }

  const double on_axis = kOnAxisFraction * g.length_scale;
  bool any_arm = false;
  for (int e = 0; e < elbow_count; ++e) {
    const double c3 = elbow[e].cs.c, s3 = elbow[e].cs.s;
    const double f1v = f1(c3, s3), f2v = f2(c3, s3), F3 = f3(c3, s3) + g.d2;
    const double f12_squared = f1v * f1v + f2v * f2v;
    const double R = Rh(c3, s3), Z = Zh(c3, s3);
    // (h1, h2) for theta2: both from the equations, or one of them and either sign of the other on the circle.
    double h[2][2];
    int h_count = 0;
    auto other_on_circle = [&](double known, int known_index) {
      const double other_squared = f12_squared - known * known;
      if (other_squared < -(kSquareSlack + near_miss * near_miss) * (f12_squared + known * known)) return;
      const double other = std::sqrt(std::abs(other_squared));  // a near miss mirrored inside, as for the elbow
      for (double sign : {1.0, -1.0}) {
        h[h_count][known_index] = known;
        h[h_count][1 - known_index] = sign * other;
        ++h_count;
      }
    };
    switch (g.elbow) {
      case ElbowEquation::kQuartic:
        h[0][0] = R / (2.0 * g.a1);
        h[0][1] = Z / sa1;
        h_count = 1;
        break;
      case ElbowEquation::kDistance:
        other_on_circle(Z / sa1, 1);
        break;
      case ElbowEquation::kHeight:
        other_on_circle(R / (2.0 * g.a1), 0);
        break;
    }
    for (int k = 0; k < h_count; ++k) {
      // theta2 turns (f1, f2) onto (h1, h2).
      double theta2 = free_theta[1];
      CosSin<double> cs2;
      if (f12_squared > on_axis * on_axis) {
        const double x = f1v * h[k][0] + f2v * h[k][1];
        const double y = f1v * h[k][1] - f2v * h[k][0];
        const double n = std::sqrt(x * x + y * y);
        if (!(n > 0.0)) continue;  // (h1, h2) = 0: only a near miss far off the circle gives that
        theta2 = FastAtan2(y, x);
        cs2 = {x / n, y / n};
      } else {
        cs2 = MakeCosSin(theta2);
      }
      // The wrist centre in frame 1 with this theta2, then theta1 turns (g1, g2) onto (px, py).
      const double h1 = cs2.c * f1v - cs2.s * f2v;
      const double h2 = cs2.s * f1v + cs2.c * f2v;
      const double g1 = g.a1 + h1;
      const double g2 = ca1 * h2 - sa1 * F3;
      double theta1 = free_theta[0];
      CosSin<double> cs1;
      if (g1 * g1 + g2 * g2 > on_axis * on_axis) {
        const double x = g1 * p.x() + g2 * p.y();
        const double y = g1 * p.y() - g2 * p.x();
        const double n = std::sqrt(x * x + y * y);
        if (!(n > 0.0)) continue;  // the arm's wrist centre is off axis 1 but the target's is on it
        theta1 = FastAtan2(y, x);
        cs1 = {x / n, y / n};
      } else {
        cs1 = MakeCosSin(theta1);
      }
      any_arm = true;
      // M = (R_03 Rx(alpha3))^T R_06, R_03 = Rz(theta1) Rx(alpha1) Rz(theta2) Rx(alpha2) Rz(theta3).
      Mat3<double> R_03 = Mat3<double>::Identity();
      TurnAboutZ(&R_03, cs1);
      TurnAboutX(&R_03, g.alpha1);
      TurnAboutZ(&R_03, cs2);
      TurnAboutX(&R_03, g.alpha2);
      TurnAboutZ(&R_03, elbow[e].cs);
      TurnAboutX(&R_03, g.alpha3);  // now R_03 Rx(alpha3)
      const Mat3<double> M = R_03.transpose() * X_06.R;
      double wrist[2][3];
      bool singular = false;
      const int wrist_count = WristAngles(g, M, free_theta[3], wrist_singularity_threshold, near_miss, wrist, &singular);
      for (int w = 0; w < wrist_count; ++w) {
        PieperCandidate& out = solutions->candidates[solutions->count++];
        out.theta = {theta1, theta2, elbow[e].theta3, wrist[w][0], wrist[w][1], wrist[w][2]};
        out.wrist_singular = singular;
      }
    }
  }
  if (solutions->count > 0) {
    solutions->outcome = PieperOutcome::kSolved;
  } else if (any_arm) {
    solutions->outcome = PieperOutcome::kOrientationOutOfReach;
  }
}

}  // namespace rmc::internal

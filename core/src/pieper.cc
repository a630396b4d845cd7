#include "pieper.h"

#include <algorithm>
#include <cmath>

#include "fast_atan2.h"
#include "polynomial_roots.h"

namespace rmc::internal {
inline namespace RMC_SIMD_NAMESPACE {

namespace {

constexpr double kPi = 3.14159265358979323846;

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

// The real roots theta3 of F(theta3) = 0, F of degree 2 in theta3 (the quartic), as cosines and sines.
//
// The substitution u = tan(psi / 2) turns F into a polynomial in u but loses the root psi = pi, which sits at
// u = infinity (the polynomial's leading coefficient is F there); a root near it would make the polynomial's
// leading coefficient tiny and its roots ill-conditioned. So F is written about a shifted angle,
// theta3 = phi + psi, with phi chosen among eight so that F(phi + pi) is the largest sample of |F|: the leading
// coefficient is then of the size of F itself and every root u is of moderate size.
int QuarticElbowRoots(const Harmonic2& F, double near_miss, CosSin<double> roots[4]) {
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
  // sin 2psi = 4u(1 - u^2)/(1 + u^2)^2. A near miss u0 +- i y becomes the two starts u0 +- y, about 2 y / (1 + u0^2)
  // either side in theta3.
  double u[4];
  const double c[5] = {a0 - a1 + a2, 2.0 * b1 - 4.0 * b2, 2.0 * a0 - 6.0 * a2, 2.0 * b1 + 4.0 * b2, a0 + a1 + a2};
  const int count = RealRootsQuartic(c, u, near_miss);
  for (int k = 0; k < count; ++k) {
    const double uu = u[k] * u[k];
    const double inverse = 1.0 / (1.0 + uu);
    const double cos_psi = (1.0 - uu) * inverse;
    const double sin_psi = 2.0 * u[k] * inverse;
    roots[k] = {phi.c * cos_psi - phi.s * sin_psi, phi.s * cos_psi + phi.c * sin_psi};
  }
  return count;
}

// The roots t of F.A cos(t) + F.B sin(t) + F.C = 0 as cosines and sines: with (A, B) = rho (cos psi, sin psi),
// cos(t - psi) = -C / rho =: k and sin(t - psi) = +-sqrt((1 - k)(1 + k)), so t = psi +- acos(k) without computing
// either angle. |k| up to 1 + slack counts (rounding at a double root, or a near miss), mirrored inside [-1, 1].
int HarmonicRoots(const Harmonic1& F, double slack, CosSin<double> roots[2]) {
  const double rho_squared = F.A * F.A + F.B * F.B;
  if (!(rho_squared > 0.0)) return 0;
  const double inverse_rho = 1.0 / std::sqrt(rho_squared);
  double k = -F.C * inverse_rho;
  if (!(std::abs(k) <= 1.0 + slack)) return 0;
  if (std::abs(k) > 1.0) k = std::copysign(2.0, k) - k;
  const double sine = std::sqrt((1.0 - k) * (1.0 + k));
  const double c_psi = F.A * inverse_rho;
  const double s_psi = F.B * inverse_rho;
  roots[0] = {c_psi * k - s_psi * sine, s_psi * k + c_psi * sine};
  roots[1] = {c_psi * k + s_psi * sine, s_psi * k - c_psi * sine};
  return 2;
}

// Where the arm solutions start: per lane an elbow angle and the (h1, h2) that Rz(theta2) must turn (f1, f2) into.
struct ArmStarts {
  Lanes c3, s3, h1, h2;
  LaneMask valid;
};

// The wrist centre p (frame 0'), its height z above frame 1 and the harmonics Rh, Zh of SolvePieper.
struct WristCentre {
  Vec3<double> p;
  double z;
  Harmonic1 Rh, Zh;
};

// Fills lanes with (elbow root, shoulder branch) pairs; returns whether any is valid.
bool FindArmStarts(const PieperGeometry& g, const WristCentre& w, double near_miss, ArmStarts* out) {
  const double sa1 = g.alpha1.s;
  const double circle_slack = kSquareSlack + near_miss * near_miss;
  // A near miss u0 +- i y of the elbow is about 2 y in theta3, and cos(t - psi) = cosh(2 y) ~ 1 + 2 y^2 there.
  const double elbow_slack = kSquareSlack + 2.0 * near_miss * near_miss;
  double c3[kLanes] = {1.0, 1.0, 1.0, 1.0}, s3[kLanes] = {0.0, 0.0, 0.0, 0.0};
  int count = 0;
  switch (g.elbow) {
    case ElbowEquation::kQuartic: {
      if (g.quartic_factors) {
        // (px, py) = Rz(theta1) (g1, g2) with g2 = -sin(alpha1) (f3 + d2) fixed: g1 = +-sqrt(px^2 + py^2 - g2^2),
        // then h1 = g1 - a1, h2 = z / sin(alpha1), and h1^2 + h2^2 = f1^2 + f2^2 = |f|^2 - f3^2 gives theta3.
        const double g2 = -sa1 * (g.f3.C + g.d2);
        const double rho_squared = w.p.x() * w.p.x() + w.p.y() * w.p.y();
        const double g1_squared = rho_squared - g2 * g2;
        if (g1_squared < -circle_slack * (rho_squared + g2 * g2)) return false;
        const double h2 = w.Zh.C / sa1;
        // Each branch gives both its roots or none: lanes (first branch with roots) 0, 1 and (the other) 2, 3, or
        // the lanes 2, 3 empty (cos 1, sin 0, h1 0) when only one branch has roots.
        CosSin<double> roots[2][2];
        double branch_h1[2];
        int roots_of[2];
        for (int branch = 0; branch < 2; ++branch) {
          branch_h1[branch] = (branch == 0 ? 1.0 : -1.0) * std::sqrt(std::abs(g1_squared)) - g.a1;
          const Harmonic1 F{g.f_squared.C - g.f3.C * g.f3.C - branch_h1[branch] * branch_h1[branch] - h2 * h2,
                            g.f_squared.A, g.f_squared.B};
          roots_of[branch] = HarmonicRoots(F, elbow_slack, roots[branch]);
        }
        count = roots_of[0] + roots_of[1];
        if (count == 0) return false;
        const int first = roots_of[0] > 0 ? 0 : 1;
        const bool both = count == 4;
        const CosSin<double> empty{1.0, 0.0};
        const CosSin<double>& third = both ? roots[1][0] : empty;
        const CosSin<double>& fourth = both ? roots[1][1] : empty;
        const double other_h1 = both ? branch_h1[1] : 0.0;
        out->c3 = Lanes(roots[first][0].c, roots[first][1].c, third.c, fourth.c);
        out->s3 = Lanes(roots[first][0].s, roots[first][1].s, third.s, fourth.s);
        out->h1 = Lanes(branch_h1[first], branch_h1[first], other_h1, other_h1);
        out->h2 = Lanes(h2);
        out->valid = FirstLanes(count);
        return count > 0;
      }
      // sin^2(alpha1) Rh^2 + 4 a1^2 Zh^2 - 4 a1^2 sin^2(alpha1) (f1^2 + f2^2) = 0; then h1 = Rh / (2 a1), h2 = Zh / sin(alpha1).
      const Harmonic2 f12 = Combine(1.0, Product(g.f1, g.f1), 1.0, Product(g.f2, g.f2));
      const Harmonic2 lhs = Combine(sa1 * sa1, Product(w.Rh, w.Rh), 4.0 * g.a1 * g.a1, Product(w.Zh, w.Zh));
      CosSin<double> roots[4];
      count = QuarticElbowRoots(Combine(1.0, lhs, -4.0 * g.a1 * g.a1 * sa1 * sa1, f12), near_miss, roots);
      for (int k = 0; k < count; ++k) {
        c3[k] = roots[k].c;
        s3[k] = roots[k].s;
      }
      out->c3 = Lanes(c3[0], c3[1], c3[2], c3[3]);
      out->s3 = Lanes(s3[0], s3[1], s3[2], s3[3]);
      out->h1 = Evaluate(w.Rh, out->c3, out->s3) * (1.0 / (2.0 * g.a1));
      out->h2 = Evaluate(w.Zh, out->c3, out->s3) * (1.0 / sa1);
      out->valid = FirstLanes(count);
      return count > 0;
    }
    case ElbowEquation::kDistance:
    case ElbowEquation::kHeight: {
      // Rh(theta3) = 0 (a1 = 0) or Zh(theta3) = 0 (sin(alpha1) = 0) gives theta3; the other equation one of h1, h2,
      // and the circle h1^2 + h2^2 = f1^2 + f2^2 the other with either sign. Lanes: (root 0, +), (root 0, -), ...
      const bool distance = g.elbow == ElbowEquation::kDistance;
      CosSin<double> roots[2];
      // HarmonicRoots gives both roots or none.
      if (HarmonicRoots(distance ? w.Rh : w.Zh, elbow_slack, roots) == 0) return false;
      count = 4;
      out->c3 = Lanes(roots[0].c, roots[0].c, roots[1].c, roots[1].c);
      out->s3 = Lanes(roots[0].s, roots[0].s, roots[1].s, roots[1].s);
      const Lanes f1 = Evaluate(g.f1, out->c3, out->s3);
      const Lanes f2 = Evaluate(g.f2, out->c3, out->s3);
      const Lanes f12_squared = f1 * f1 + f2 * f2;
      const Lanes known = distance ? Evaluate(w.Zh, out->c3, out->s3) * (1.0 / sa1)
                                   : Evaluate(w.Rh, out->c3, out->s3) * (1.0 / (2.0 * g.a1));
      const Lanes other_squared = f12_squared - known * known;
      // A near miss is mirrored inside, as for the elbow.
      const Lanes other = Lanes(1.0, -1.0, 1.0, -1.0) * Sqrt(Abs(other_squared));
      out->h1 = distance ? other : known;
      out->h2 = distance ? known : other;
      out->valid = FirstLanes(count) & (other_squared >= -circle_slack * (f12_squared + known * known));
      return Any(out->valid);
    }
  }
  return false;
}

// theta4, theta5, theta6 of a singular wrist (axes 4 and 6 aligned, sin t5 = 0), where only t4 + t6 (t5 = 0) or
// t4 - t6 (t5 = pi) is determined: t4 is the free value and t6 takes the rest, Rz(t6) = (Rz(t4) Rx(alpha4) Rz(t5)
// Rx(alpha5))^T M with M = (R_03 Rx(alpha3))^T R_06 built here in full from the arm's cosines and sines.
void SingularWrist(const PieperGeometry& g, const Mat3<double>& R_06, const CosSin<double> arm[3], double c5,
                   double free_theta4, double out[3]) {
  Mat3<double> R_03 = Mat3<double>::Identity();
  TurnAboutZ(&R_03, arm[0]);
  TurnAboutX(&R_03, g.alpha1);
  TurnAboutZ(&R_03, arm[1]);
  TurnAboutX(&R_03, g.alpha2);
  TurnAboutZ(&R_03, arm[2]);
  TurnAboutX(&R_03, g.alpha3);
  const Mat3<double> M = R_03.transpose() * R_06;
  Mat3<double> W = Mat3<double>::Identity();
  TurnAboutZ(&W, MakeCosSin(free_theta4));
  TurnAboutX(&W, g.alpha4);
  TurnAboutZ(&W, {c5 > 0.0 ? 1.0 : -1.0, 0.0});
  TurnAboutX(&W, g.alpha5);
  out[0] = WrapAngle(free_theta4);
  out[1] = c5 > 0.0 ? 0.0 : kPi;
  out[2] = FastAtan2(W.col(1).dot(M.col(0)), W.col(0).dot(M.col(0)));
}

// The cosine and sine of atan2(y, x) in each lane, and where `free` (the wrist centre on the axis of this angle)
// those of free_angle. A lane with (x, y) = (0, 0) that is not free drops out of `valid`.
void Direction(const Lanes& x, const Lanes& y, const LaneMask& free, double free_angle, LaneMask* valid, Lanes* c,
               Lanes* s) {
  const Lanes n_squared = x * x + y * y;
  *valid = *valid & (free | (n_squared > 0.0));
  const Lanes inverse_n = 1.0 / Sqrt(n_squared);
  *c = x * inverse_n;
  *s = y * inverse_n;
  if (Any(free & *valid)) {
    const CosSin<double> cs = MakeCosSin(free_angle);
    *c = Select(free, cs.c, *c);
    *s = Select(free, cs.s, *s);
  }
}

// Rotations of four vectors (x, y, z) about z or x of their own frame: v <- R v, or v <- R^T v with `inverse`.
inline void RotateZ(const Lanes& c, const Lanes& s, Lanes* x, Lanes* y) {
  const Lanes x0 = *x;
  *x = c * x0 - s * *y;
  *y = s * x0 + c * *y;
}
inline void RotateZInverse(const Lanes& c, const Lanes& s, Lanes* x, Lanes* y) {
  const Lanes x0 = *x;
  *x = c * x0 + s * *y;
  *y = c * *y - s * x0;
}
inline void RotateX(const CosSin<double>& cs, Lanes* y, Lanes* z) {
  const Lanes y0 = *y;
  *y = cs.c * y0 - cs.s * *z;
  *z = cs.s * y0 + cs.c * *z;
}
inline void RotateXInverse(const CosSin<double>& cs, Lanes* y, Lanes* z) {
  const Lanes y0 = *y;
  *y = cs.c * y0 + cs.s * *z;
  *z = cs.c * *z - cs.s * y0;
}

}  // namespace

void SolvePieper(const PieperGeometry& g, const Frame<double>& X_06, const std::array<double, 6>& free_theta,
                 double wrist_singularity_threshold, double near_miss, PieperArms* out) {
  out->wrist = out->singular = FirstLanes(0);
  out->outcome = PieperOutcome::kWristCentreOutOfReach;
  const double sa1 = g.alpha1.s, ca1 = g.alpha1.c;

  // The wrist centre (origin of frames 4, 5 and 6) lies d6 back along z6; seen from frame 1's origin it is at
  // height z and squared distance r (Craig's r and z).
  //
  // With (h1, h2) = Rz(theta2) (f1, f2) and F3 = f3 + d2, the wrist centre in frame 1 is
  // g = (a1 + h1, cos(alpha1) h2 - sin(alpha1) F3, sin(alpha1) h2 + cos(alpha1) F3). Then
  //   r = a1^2 + 2 a1 h1 + |f|^2 + 2 d2 f3 + d2^2   gives   Rh(theta3) := 2 a1 h1,
  //   z = sin(alpha1) h2 + cos(alpha1) F3          gives   Zh(theta3) := sin(alpha1) h2,
  // and h1^2 + h2^2 = f1^2 + f2^2 eliminates theta2.
  WristCentre w;
  w.p = X_06.p - g.d6 * X_06.R.col(2);
  w.z = w.p.z() - g.d1;
  const double r = w.p.x() * w.p.x() + w.p.y() * w.p.y() + w.z * w.z;
  w.Rh = {r - g.a1 * g.a1 - g.d2 * g.d2 - g.f_squared.C - 2.0 * g.d2 * g.f3.C, -g.f_squared.A - 2.0 * g.d2 * g.f3.A,
          -g.f_squared.B - 2.0 * g.d2 * g.f3.B};
  w.Zh = {w.z - ca1 * (g.f3.C + g.d2), -ca1 * g.f3.A, -ca1 * g.f3.B};

  ArmStarts arms;
  if (!FindArmStarts(g, w, near_miss, &arms)) return;
  const Lanes& c3 = arms.c3;
  const Lanes& s3 = arms.s3;
  LaneMask valid = arms.valid;

  // theta2 turns (f1, f2) onto (h1, h2); then theta1 turns (g1, g2), the wrist centre in frame 1, onto (px, py).
  // Where the wrist centre lies on axis 2 or 1 the angle about it is free: the caller's value is kept.
  const double on_axis_squared = kOnAxisFraction * g.length_scale * kOnAxisFraction * g.length_scale;
  const Lanes f1 = Evaluate(g.f1, c3, s3);
  const Lanes f2 = Evaluate(g.f2, c3, s3);
  const Lanes F3 = Evaluate(g.f3, c3, s3) + g.d2;
  const Lanes x2 = f1 * arms.h1 + f2 * arms.h2;
  const Lanes y2 = f1 * arms.h2 - f2 * arms.h1;
  // (h1, h2) = 0 drops a lane: only a near miss far off the circle gives that.
  const LaneMask free2 = f1 * f1 + f2 * f2 <= on_axis_squared;
  Lanes c2, s2;
  Direction(x2, y2, free2, free_theta[1], &valid, &c2, &s2);
  const Lanes g1 = g.a1 + (c2 * f1 - s2 * f2);
  const Lanes g2 = ca1 * (s2 * f1 + c2 * f2) - sa1 * F3;
  const Lanes x1 = g1 * w.p.x() + g2 * w.p.y();
  const Lanes y1 = g1 * w.p.y() - g2 * w.p.x();
  // (x1, y1) = 0 off axis 1 drops a lane: the arm's wrist centre is off axis 1 but the target's is on it.
  const LaneMask free1 = g1 * g1 + g2 * g2 <= on_axis_squared;
  Lanes c1, s1;
  Direction(x1, y1, free1, free_theta[0], &valid, &c1, &s1);

  // The wrist: M = (R_03 Rx(alpha3))^T R_06 = Rz(t4) Rx(alpha4) Rz(t5) Rx(alpha5) Rz(t6). Only M's third column
  // (z6 seen from frame 3 turned by alpha3) and third row (axis 4 in frame 0' against R_06) are needed.
  Lanes m02(X_06.R(0, 2)), m12(X_06.R(1, 2)), m22(X_06.R(2, 2));
  RotateZInverse(c1, s1, &m02, &m12);
  RotateXInverse(g.alpha1, &m12, &m22);
  RotateZInverse(c2, s2, &m02, &m12);
  RotateXInverse(g.alpha2, &m12, &m22);
  RotateZInverse(c3, s3, &m02, &m12);
  RotateXInverse(g.alpha3, &m12, &m22);
  Lanes ax(0.0), ay(-g.alpha3.s), az(g.alpha3.c);  // Rx(alpha3) e_z, then turned out to frame 0'
  RotateZ(c3, s3, &ax, &ay);
  RotateX(g.alpha2, &ay, &az);
  RotateZ(c2, s2, &ax, &ay);
  RotateX(g.alpha1, &ay, &az);
  RotateZ(c1, s1, &ax, &ay);
  const Lanes m20 = ax * X_06.R(0, 0) + ay * X_06.R(1, 0) + az * X_06.R(2, 0);
  const Lanes m21 = ax * X_06.R(0, 1) + ay * X_06.R(1, 1) + az * X_06.R(2, 1);

  // Axis 6 seen from axis 4: M22 = cos(alpha4) cos(alpha5) - sin(alpha4) sin(alpha5) cos(t5).
  const double ca4 = g.alpha4.c, sa4 = g.alpha4.s, ca5 = g.alpha5.c, sa5 = g.alpha5.s;
  Lanes c5 = (ca4 * ca5 - m22) * (1.0 / (sa4 * sa5));
  const LaneMask wrist_reached = valid & (Abs(c5) <= 1.0 + kSquareSlack + 0.5 * near_miss * near_miss);
  c5 = Select(c5 > 1.0, 2.0 - c5, Select(c5 < -1.0, -2.0 - c5, c5));  // a near miss mirrored inside
  // Third column: (M02, M12) = Rz(t4) (v0, v1) with v0 = sin(t5) sin(alpha5) and v1 as below. |sin t5| from
  // v0^2 = M02^2 + M12^2 - v1^2 is exact to rounding near t5 = 0 when the wrist is perpendicular (v1 = 0); the
  // textbook sqrt(1 - c5^2) would lose half the digits there.
  const Lanes v1 = -(ca4 * sa5 * c5 + sa4 * ca5);
  const Lanes v0_squared = m02 * m02 + m12 * m12 - v1 * v1;
  const Lanes s5 = Sqrt(Max(v0_squared, 0.0)) * (1.0 / std::abs(sa5));
  const LaneMask singular = s5 < wrist_singularity_threshold;
  // Rz(t4) (v0, v1) = (M02, M12) gives t4; the third row (M20, M21) = (w0, w1) Rz(t6) gives t6.
  const Lanes v0 = s5 * sa5;
  const Lanes w0 = s5 * sa4;
  const Lanes w1 = ca5 * sa4 * c5 + sa5 * ca4;

  // Every angle from one atan2 of the lanes.
  out->wrist = wrist_reached;
  out->singular = wrist_reached & singular;
  out->theta[0] = Select(free1, free_theta[0], FastAtan2(y1, x1));
  out->theta[1] = Select(free2, free_theta[1], FastAtan2(y2, x2));
  out->theta[2] = FastAtan2(s3, c3);
  Lanes* first = out->wrist_theta[0];
  Lanes* second = out->wrist_theta[1];
  first[0] = FastAtan2(v0 * m12 - v1 * m02, v0 * m02 + v1 * m12);
  first[1] = FastAtan2(s5, c5);
  first[2] = FastAtan2(w1 * m20 - w0 * m21, w0 * m20 + w1 * m21);
  // The second wrist solution, sin(t5) < 0: v0 and w0 change sign. On a perpendicular wrist (v1 = w1 = 0) that
  // turns t4 and t6 by pi exactly.
  out->mirrored = g.perpendicular_wrist;
  if (g.perpendicular_wrist) {
    second[0] = first[0] + Select(first[0] > 0.0, -kPi, kPi);
    second[2] = first[2] + Select(first[2] > 0.0, -kPi, kPi);
  } else {
    second[0] = FastAtan2(-v0 * m12 - v1 * m02, -v0 * m02 + v1 * m12);
    second[2] = FastAtan2(w1 * m20 + w0 * m21, -w0 * m20 + w1 * m21);
  }
  second[1] = -first[1];
  // Lanes without a candidate may hold anything (NaN where a division by zero made them); their angles are set to
  // zero so that callers may process all four lanes alike.
  for (Lanes* angle : {&out->theta[0], &out->theta[1], &out->theta[2], &first[0], &first[1], &first[2], &second[0],
                       &second[1], &second[2]}) {
    *angle = Select(wrist_reached, *angle, 0.0);
  }
  if (Any(out->singular)) {
    for (int lane = 0; lane < kLanes; ++lane) {
      if (!out->singular[lane]) continue;
      const CosSin<double> arm[3] = {{c1[lane], s1[lane]}, {c2[lane], s2[lane]}, {c3[lane], s3[lane]}};
      double angles[3];
      SingularWrist(g, X_06.R, arm, c5[lane], free_theta[3], angles);
      for (int i = 0; i < 3; ++i) first[i].Set(lane, angles[i]);
    }
  }
  if (Any(wrist_reached)) {
    out->outcome = PieperOutcome::kSolved;
  } else if (Any(valid)) {
    out->outcome = PieperOutcome::kOrientationOutOfReach;
  }
}

}  // namespace RMC_SIMD_NAMESPACE
}  // namespace rmc::internal

// Real roots of polynomials of degree 2 to 4 in closed form, for the elbow equation of inverse kinematics.
//
// Coefficients are given highest degree first: c[0] x^n + c[1] x^(n-1) + ... + c[n]. Roots come back in no
// particular order; a double root is returned twice. Each root of the cubic and the quartic is polished by Newton
// steps on the original polynomial, so its accuracy does not depend on the cancellation inside the closed form.
//
// Near a double root the discriminant of a quadratic factor can come out slightly negative from rounding when the
// exact one is zero (a pose on the boundary of the workspace); discriminants within kDiscriminantSlack of zero,
// relative to the size of their terms, count as zero (the pair comes back as two real roots a rounding error
// apart). A spurious root admitted this way is harmless to inverse kinematics, which checks every solution by
// forward kinematics.
#pragma once

namespace rmc::internal {

// Relative size below which a negative discriminant is rounding noise around zero: a few thousand ulp, so the
// double roots of tangent cases survive, yet far below any real separation of roots.
inline constexpr double kDiscriminantSlack = 1e-12;

// a x^2 + b x + c = 0. With a = 0 it is solved as linear (one root, or none when b = 0 too).
// max_imaginary > 0 also admits a complex pair x0 +- i y with |y| <= max_imaginary, as the two real values x0 +- y:
// a near miss that a caller may want as starting points (see RealRootsQuartic).
int RealRootsQuadratic(double a, double b, double c, double roots[2], double max_imaginary = 0.0);

// c[0] x^3 + c[1] x^2 + c[2] x + c[3] = 0, c[0] != 0 (otherwise solved as a quadratic).
int RealRootsCubic(const double c[4], double roots[3]);

// c[0] x^4 + ... + c[4] = 0 by Ferrari's method (resolvent cubic, two quadratic factors), c[0] != 0 (otherwise
// solved as a cubic). Meant for well-scaled quartics whose leading coefficient is not small next to the others;
// the caller arranges that (inverse_kinematics picks its substitution so that no root lies near infinity).
// max_imaginary > 0 admits near misses: a complex pair x0 +- i y of a quadratic factor with |y| <= max_imaginary
// comes back as x0 +- y (polishing keeps them unless it finds a smaller |p| nearby).
int RealRootsQuartic(const double c[5], double roots[4], double max_imaginary = 0.0);

}  // namespace rmc::internal

#include "lane_kinematics.h"

#include <stdexcept>

#if defined(RMC_HAVE_SLEEF) && defined(__SSE2__)
#include <immintrin.h>
#include <sleef.h>
#define RMC_LANE_SLEEF 1
#endif

namespace rmc::internal {
inline namespace RMC_SIMD_NAMESPACE {

namespace {

// The cosines and sines of four angles, from the routine that JointCosSinBatch uses (SLEEF's sincos, 3.5 ulp),
// so that a candidate is checked with the trigonometry that forward kinematics itself would use.
void CosSinLanes(const Lanes& angle, Lanes* c, Lanes* s) {
#if defined(RMC_LANE_SLEEF) && defined(__AVX2__)
  // SLEEF's AVX2 routine itself rather than its dispatcher: this build runs only where AVX2 is there.
  const Sleef___m256d_2 both = Sleef_sincosd4_u35avx2(angle.v);
  *s = Lanes(both.x);
  *c = Lanes(both.y);
#elif defined(RMC_LANE_SLEEF)
  const Sleef___m128d_2 low = Sleef_sincosd2_u35(angle.lo);
  const Sleef___m128d_2 high = Sleef_sincosd2_u35(angle.hi);
  *s = Lanes(low.x, high.x);
  *c = Lanes(low.y, high.y);
#else
  for (int i = 0; i < kLanes; ++i) {
    c->Set(i, std::cos(angle[i]));
    s->Set(i, std::sin(angle[i]));
  }
#endif
}

// v <- R v for one elementary rotation, on (u, w) = the two coordinates it mixes: about z (x, y), about x (y, z),
// about y (z, x).
inline void Turn(const Lanes& c, const Lanes& s, Lanes* u, Lanes* w) {
  const Lanes u0 = *u;
  *u = c * u0 - s * *w;
  *w = s * u0 + c * *w;
}
inline void Turn(const CosSin<double>& cs, Lanes* u, Lanes* w) {
  const Lanes u0 = *u;
  *u = cs.c * u0 - cs.s * *w;
  *w = cs.s * u0 + cs.c * *w;
}

}  // namespace

LaneChain MakeLaneChain(const PreparedChain<double>& chain, const Vec3<double>& tool_point_6) {
  if (chain.layout.convention != Convention::kModifiedDH || chain.layout.num_joints != 6) {
    throw std::invalid_argument("LaneKinematics needs a 6-joint modified-DH chain");
  }
  LaneChain out;
  out.tool_point_6 = tool_point_6;
  for (int i = 0; i < 6; ++i) {
    const PreparedLink<double>& from = chain.links[i];
    LaneChain::Link& to = out.links[i];
    to.d = from.d;
    to.a = from.a;
    to.alpha = from.alpha;
    to.beta = from.beta;
    to.has_beta = from.has_beta;
    to.theta_offset = from.theta_offset;
  }
  return out;
}

void LanePoses(const LaneChain& chain, const Lanes q[6], LanePose* pose) {
  const std::array<LaneChain::Link, 6>& links = chain.links;
  const Vec3<double>& tool_point_6 = chain.tool_point_6;
  // From frame 6 inwards: link i is Tx(a_i) Rx(alpha_i) Ry(beta_i) Rz(theta_{i+1}) Tz(d_{i+1}) (0-based i), so a
  // point v of frame i + 1 is (a_i, 0, 0) + Rx(alpha_i) Ry(beta_i) Rz(theta) (v + d e_z) in frame i.
  Lanes* p = pose->p;
  Lanes* x = pose->x;
  Lanes* z = pose->z;
  // Joint 6 on e_x, e_z and the tool point.
  Lanes c, s;
  CosSinLanes(q[5] + links[5].theta_offset, &c, &s);
  const double px = tool_point_6.x(), py = tool_point_6.y();
  p[0] = c * px - s * py;
  p[1] = s * px + c * py;
  p[2] = Lanes(tool_point_6.z() + links[5].d);
  x[0] = c;
  x[1] = s;
  x[2] = Lanes(0.0);
  z[0] = Lanes(0.0);
  z[1] = Lanes(0.0);
  z[2] = Lanes(1.0);
  for (int i = 5; i >= 1; --i) {
    // The common normal before joint i + 1 (link 0's belongs to frame 0'), then joint i.
    const LaneChain::Link& link = links[i];
    if (link.has_beta) {
      for (Lanes* v : {p, x, z}) Turn(link.beta, &v[2], &v[0]);
    }
    for (Lanes* v : {p, x, z}) Turn(link.alpha, &v[1], &v[2]);
    p[0] = p[0] + link.a;
    const LaneChain::Link& joint = links[i - 1];
    p[2] = p[2] + joint.d;
    CosSinLanes(q[i - 1] + joint.theta_offset, &c, &s);
    for (Lanes* v : {p, x, z}) Turn(c, s, &v[0], &v[1]);
  }
  // y = z x x.
  Lanes* y = pose->y;
  y[0] = z[1] * x[2] - z[2] * x[1];
  y[1] = z[2] * x[0] - z[0] * x[2];
  y[2] = z[0] * x[1] - z[1] * x[0];
}

}  // namespace RMC_SIMD_NAMESPACE
}  // namespace rmc::internal

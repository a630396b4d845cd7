#include "rmc/core/joint_trigonometry.h"

#include <cmath>

#if defined(RMC_HAVE_SLEEF) && defined(__SSE2__)
#include <emmintrin.h>
#include <sleef.h>
#define RMC_SLEEF_SSE2 1
#endif

namespace rmc {

void JointCosSinBatch(const double* q, const double* offset, int n, CosSin<double>* out) {
  int i = 0;
#if defined(RMC_SLEEF_SSE2)
  for (; i + 1 < n; i += 2) {
    const __m128d angles = _mm_add_pd(_mm_loadu_pd(q + i), _mm_loadu_pd(offset + i));
    const Sleef___m128d_2 sin_cos = Sleef_sincosd2_u35(angles);
    alignas(16) double s[2];
    alignas(16) double c[2];
    _mm_store_pd(s, sin_cos.x);
    _mm_store_pd(c, sin_cos.y);
    out[i] = {c[0], s[0]};
    out[i + 1] = {c[1], s[1]};
  }
#endif
  for (; i < n; ++i) out[i] = MakeCosSin(q[i] + offset[i]);
}

}  // namespace rmc

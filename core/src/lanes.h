// Four doubles computed side by side, for the hot path of inverse kinematics: Pieper's method has up to four arm
// solutions (elbow roots times shoulder branches) that go through the same arithmetic, and the forward kinematics
// that checks the candidates runs for four configurations at once.
//
// Each value is one GCC/Clang vector of four doubles where AVX2 is there (one instruction an operation), and two
// vector pairs otherwise, so with SSE2 (every x86-64) an operation is two packed instructions instead of four
// scalar ones (GCC lowers a four-double vector to SSE2 poorly, through memory, hence the pairs); on other targets the
// compiler lowers the same types to what the target has. Both forms give the same results to the last bit: the
// same IEEE operations in the same order, and no fused multiply-add (the AVX2 build does not enable FMA). Eigen's
// fixed-size arrays vectorise the arithmetic too, but Eigen 3.4 evaluates select() one element at a time with a
// branch, and the branchless selects are the point here (random targets mispredict every data-dependent branch).
// Lanes that hold no solution carry whatever the arithmetic gives them (possibly NaN); callers mask them out.
#pragma once

#include <cmath>

#include "simd_target.h"

#if defined(__AVX2__)
#include <immintrin.h>
#elif defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace rmc::internal {

inline constexpr int kLanes = 4;  // in every build

inline namespace RMC_SIMD_NAMESPACE {

#if defined(__AVX2__)

typedef double DoubleQuad __attribute__((vector_size(32)));
typedef long long MaskQuad __attribute__((vector_size(32)));

// Per lane all ones (true) or all zeros (false), as packed comparisons give them.
struct LaneMask {
  MaskQuad m;
  bool operator[](int i) const { return m[i] != 0; }
  void Clear(int i) { m[i] = 0; }
};

struct Lanes {
  DoubleQuad v;
  Lanes() : v{0.0, 0.0, 0.0, 0.0} {}
  explicit Lanes(DoubleQuad value) : v(value) {}
  explicit Lanes(double all) : v{all, all, all, all} {}
  Lanes(double a, double b, double c, double d) : v{a, b, c, d} {}
  double operator[](int i) const { return v[i]; }
  // One lane changed: for rare fix-ups only (see the pair form).
  void Set(int i, double value) { v[i] = value; }
  void Store(double out[4]) const { __builtin_memcpy(out, &v, sizeof(v)); }
};

inline Lanes operator+(const Lanes& a, const Lanes& b) { return Lanes(a.v + b.v); }
inline Lanes operator-(const Lanes& a, const Lanes& b) { return Lanes(a.v - b.v); }
inline Lanes operator*(const Lanes& a, const Lanes& b) { return Lanes(a.v * b.v); }
inline Lanes operator/(const Lanes& a, const Lanes& b) { return Lanes(a.v / b.v); }
inline Lanes operator+(const Lanes& a, double b) { return Lanes(a.v + b); }
inline Lanes operator-(const Lanes& a, double b) { return Lanes(a.v - b); }
inline Lanes operator*(const Lanes& a, double b) { return Lanes(a.v * b); }
inline Lanes operator+(double a, const Lanes& b) { return Lanes(a + b.v); }
inline Lanes operator-(double a, const Lanes& b) { return Lanes(a - b.v); }
inline Lanes operator*(double a, const Lanes& b) { return Lanes(a * b.v); }
inline Lanes operator/(double a, const Lanes& b) { return Lanes(a / b.v); }
inline Lanes operator-(const Lanes& a) { return Lanes(-a.v); }

inline LaneMask operator<(const Lanes& a, const Lanes& b) { return {a.v < b.v}; }
inline LaneMask operator<=(const Lanes& a, const Lanes& b) { return {a.v <= b.v}; }
inline LaneMask operator>(const Lanes& a, const Lanes& b) { return {a.v > b.v}; }
inline LaneMask operator>=(const Lanes& a, const Lanes& b) { return {a.v >= b.v}; }
inline LaneMask operator<(const Lanes& a, double b) { return {a.v < b}; }
inline LaneMask operator<=(const Lanes& a, double b) { return {a.v <= b}; }
inline LaneMask operator>(const Lanes& a, double b) { return {a.v > b}; }
inline LaneMask operator>=(const Lanes& a, double b) { return {a.v >= b}; }
inline LaneMask operator==(const Lanes& a, double b) { return {a.v == b}; }

inline LaneMask operator&(const LaneMask& a, const LaneMask& b) { return {a.m & b.m}; }
inline LaneMask operator|(const LaneMask& a, const LaneMask& b) { return {a.m | b.m}; }
inline LaneMask operator!(const LaneMask& a) { return {~a.m}; }

inline bool Any(const LaneMask& m) {
  const __m256i bits = __builtin_bit_cast(__m256i, m.m);
  return !_mm256_testz_si256(bits, bits);
}

// The lanes turned by one or two places: lane i of the result is lane (i + places) mod 4 of a.
inline Lanes RotateLanesBy1(const Lanes& a) { return Lanes(__builtin_shufflevector(a.v, a.v, 1, 2, 3, 0)); }
inline Lanes RotateLanesBy2(const Lanes& a) { return Lanes(__builtin_shufflevector(a.v, a.v, 2, 3, 0, 1)); }
inline LaneMask RotateLanesBy1(const LaneMask& m) { return {__builtin_shufflevector(m.m, m.m, 1, 2, 3, 0)}; }
inline LaneMask RotateLanesBy2(const LaneMask& m) { return {__builtin_shufflevector(m.m, m.m, 2, 3, 0, 1)}; }

// mask ? a : b, lane by lane, without branches.
inline Lanes Select(const LaneMask& mask, const Lanes& a, const Lanes& b) { return Lanes(mask.m ? a.v : b.v); }

// Sign-bit arithmetic on the bits of the doubles: |a|, -a where mask, and a where not mask (else 0).
inline Lanes Abs(const Lanes& a) {
  const long long magnitude_bits = 0x7fffffffffffffffLL;
  const MaskQuad magnitude = {magnitude_bits, magnitude_bits, magnitude_bits, magnitude_bits};
  return Lanes(__builtin_bit_cast(DoubleQuad, __builtin_bit_cast(MaskQuad, a.v) & magnitude));
}
inline Lanes NegateWhere(const LaneMask& mask, const Lanes& a) {
  const long long sign_bit = static_cast<long long>(0x8000000000000000ULL);
  const MaskQuad sign = {sign_bit, sign_bit, sign_bit, sign_bit};
  return Lanes(__builtin_bit_cast(DoubleQuad, __builtin_bit_cast(MaskQuad, a.v) ^ (mask.m & sign)));
}
inline Lanes ZeroWhere(const LaneMask& mask, const Lanes& a) {
  return Lanes(__builtin_bit_cast(DoubleQuad, __builtin_bit_cast(MaskQuad, a.v) & ~mask.m));
}
// min(a, b) and max(a, b) for numbers (not NaN).
inline Lanes Min(const Lanes& a, const Lanes& b) { return Lanes(_mm256_min_pd(a.v, b.v)); }
inline Lanes Max(const Lanes& a, const Lanes& b) { return Lanes(_mm256_max_pd(a.v, b.v)); }
inline Lanes Sqrt(const Lanes& a) { return Lanes(_mm256_sqrt_pd(a.v)); }

#else  // two vector pairs

typedef double DoublePair __attribute__((vector_size(16)));
typedef long long MaskPair __attribute__((vector_size(16)));

// Per lane all ones (true) or all zeros (false), as packed comparisons give them.
struct LaneMask {
  MaskPair lo, hi;
  bool operator[](int i) const { return (i < 2 ? lo[i] : hi[i - 2]) != 0; }
  void Clear(int i) {
    if (i < 2) {
      lo[i] = 0;
    } else {
      hi[i - 2] = 0;
    }
  }
};

struct Lanes {
  DoublePair lo, hi;
  Lanes() : lo{0.0, 0.0}, hi{0.0, 0.0} {}
  Lanes(DoublePair low, DoublePair high) : lo(low), hi(high) {}
  explicit Lanes(double all) : lo{all, all}, hi{all, all} {}
  Lanes(double a, double b, double c, double d) : lo{a, b}, hi{c, d} {}
  double operator[](int i) const { return i < 2 ? lo[i] : hi[i - 2]; }
  // One lane changed. Slow where the whole value is read right after (the write cannot be forwarded to the read):
  // for rare fix-ups only; build lanes from four scalars and read them with Store instead.
  void Set(int i, double value) {
    if (i < 2) {
      lo[i] = value;
    } else {
      hi[i - 2] = value;
    }
  }
  void Store(double out[4]) const {
    __builtin_memcpy(out, &lo, sizeof(lo));
    __builtin_memcpy(out + 2, &hi, sizeof(hi));
  }
};

inline Lanes operator+(const Lanes& a, const Lanes& b) { return {a.lo + b.lo, a.hi + b.hi}; }
inline Lanes operator-(const Lanes& a, const Lanes& b) { return {a.lo - b.lo, a.hi - b.hi}; }
inline Lanes operator*(const Lanes& a, const Lanes& b) { return {a.lo * b.lo, a.hi * b.hi}; }
inline Lanes operator/(const Lanes& a, const Lanes& b) { return {a.lo / b.lo, a.hi / b.hi}; }
inline Lanes operator+(const Lanes& a, double b) { return {a.lo + b, a.hi + b}; }
inline Lanes operator-(const Lanes& a, double b) { return {a.lo - b, a.hi - b}; }
inline Lanes operator*(const Lanes& a, double b) { return {a.lo * b, a.hi * b}; }
inline Lanes operator+(double a, const Lanes& b) { return {a + b.lo, a + b.hi}; }
inline Lanes operator-(double a, const Lanes& b) { return {a - b.lo, a - b.hi}; }
inline Lanes operator*(double a, const Lanes& b) { return {a * b.lo, a * b.hi}; }
inline Lanes operator/(double a, const Lanes& b) { return {a / b.lo, a / b.hi}; }
inline Lanes operator-(const Lanes& a) { return {-a.lo, -a.hi}; }

inline LaneMask operator<(const Lanes& a, const Lanes& b) { return {a.lo < b.lo, a.hi < b.hi}; }
inline LaneMask operator<=(const Lanes& a, const Lanes& b) { return {a.lo <= b.lo, a.hi <= b.hi}; }
inline LaneMask operator>(const Lanes& a, const Lanes& b) { return {a.lo > b.lo, a.hi > b.hi}; }
inline LaneMask operator>=(const Lanes& a, const Lanes& b) { return {a.lo >= b.lo, a.hi >= b.hi}; }
inline LaneMask operator<(const Lanes& a, double b) { return {a.lo < b, a.hi < b}; }
inline LaneMask operator<=(const Lanes& a, double b) { return {a.lo <= b, a.hi <= b}; }
inline LaneMask operator>(const Lanes& a, double b) { return {a.lo > b, a.hi > b}; }
inline LaneMask operator>=(const Lanes& a, double b) { return {a.lo >= b, a.hi >= b}; }
inline LaneMask operator==(const Lanes& a, double b) { return {a.lo == b, a.hi == b}; }

inline LaneMask operator&(const LaneMask& a, const LaneMask& b) { return {a.lo & b.lo, a.hi & b.hi}; }
inline LaneMask operator|(const LaneMask& a, const LaneMask& b) { return {a.lo | b.lo, a.hi | b.hi}; }
inline LaneMask operator!(const LaneMask& a) { return {~a.lo, ~a.hi}; }

inline bool Any(const LaneMask& m) {
  const MaskPair both = m.lo | m.hi;
  return (both[0] | both[1]) != 0;
}

// The lanes turned by one or two places: lane i of the result is lane (i + places) mod 4 of a.
inline Lanes RotateLanesBy1(const Lanes& a) {
  return {__builtin_shufflevector(a.lo, a.hi, 1, 2), __builtin_shufflevector(a.hi, a.lo, 1, 2)};
}
inline Lanes RotateLanesBy2(const Lanes& a) { return {a.hi, a.lo}; }
inline LaneMask RotateLanesBy1(const LaneMask& m) {
  return {__builtin_shufflevector(m.lo, m.hi, 1, 2), __builtin_shufflevector(m.hi, m.lo, 1, 2)};
}
inline LaneMask RotateLanesBy2(const LaneMask& m) { return {m.hi, m.lo}; }

// mask ? a : b, lane by lane, without branches.
inline Lanes Select(const LaneMask& mask, const Lanes& a, const Lanes& b) {
  return {mask.lo ? a.lo : b.lo, mask.hi ? a.hi : b.hi};
}

// Sign-bit arithmetic on the bits of the doubles: |a|, -a where mask, and a where not mask (else 0).
inline Lanes Abs(const Lanes& a) {
  const MaskPair magnitude = {0x7fffffffffffffffLL, 0x7fffffffffffffffLL};
  return {__builtin_bit_cast(DoublePair, __builtin_bit_cast(MaskPair, a.lo) & magnitude),
          __builtin_bit_cast(DoublePair, __builtin_bit_cast(MaskPair, a.hi) & magnitude)};
}
inline Lanes NegateWhere(const LaneMask& mask, const Lanes& a) {
  const MaskPair sign = {static_cast<long long>(0x8000000000000000ULL), static_cast<long long>(0x8000000000000000ULL)};
  return {__builtin_bit_cast(DoublePair, __builtin_bit_cast(MaskPair, a.lo) ^ (mask.lo & sign)),
          __builtin_bit_cast(DoublePair, __builtin_bit_cast(MaskPair, a.hi) ^ (mask.hi & sign))};
}
inline Lanes ZeroWhere(const LaneMask& mask, const Lanes& a) {
  return {__builtin_bit_cast(DoublePair, __builtin_bit_cast(MaskPair, a.lo) & ~mask.lo),
          __builtin_bit_cast(DoublePair, __builtin_bit_cast(MaskPair, a.hi) & ~mask.hi)};
}
// min(a, b) and max(a, b) for numbers (not NaN).
inline Lanes Min(const Lanes& a, const Lanes& b) {
#if defined(__SSE2__)
  return {_mm_min_pd(a.lo, b.lo), _mm_min_pd(a.hi, b.hi)};
#else
  return Select(b < a, b, a);
#endif
}
inline Lanes Max(const Lanes& a, const Lanes& b) {
#if defined(__SSE2__)
  return {_mm_max_pd(a.lo, b.lo), _mm_max_pd(a.hi, b.hi)};
#else
  return Select(b > a, b, a);
#endif
}

inline Lanes Sqrt(const Lanes& a) {
#if defined(__SSE2__)
  return {_mm_sqrt_pd(a.lo), _mm_sqrt_pd(a.hi)};
#else
  return {DoublePair{std::sqrt(a.lo[0]), std::sqrt(a.lo[1])}, DoublePair{std::sqrt(a.hi[0]), std::sqrt(a.hi[1])}};
#endif
}

#endif

// What both forms share.

// True in lanes 0 .. count - 1.
inline LaneMask FirstLanes(int count) {
  const Lanes index(0.0, 1.0, 2.0, 3.0);
  return index < static_cast<double>(count);
}

inline Lanes Select(const LaneMask& mask, double a, const Lanes& b) { return Select(mask, Lanes(a), b); }
inline Lanes Select(const LaneMask& mask, const Lanes& a, double b) { return Select(mask, a, Lanes(b)); }
inline Lanes Select(const LaneMask& mask, double a, double b) { return Select(mask, Lanes(a), Lanes(b)); }
inline Lanes Max(const Lanes& a, double b) { return Select(a > b, a, Lanes(b)); }

// A cos(t) + B sin(t) + C with the cosines and sines of four angles.
template <typename Harmonic>
Lanes Evaluate(const Harmonic& h, const Lanes& c, const Lanes& s) {
  return h.A * c + h.B * s + h.C;
}

}  // namespace RMC_SIMD_NAMESPACE
}  // namespace rmc::internal

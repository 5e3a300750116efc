#pragma once
// The elementary functions of the flown loop — sin, cos, sincos and tanh, and the log of its
// random draws — written once over
// the value type V, so that a flight gives the same bits on every CPU and in every lane
// width (docs/lanes.md, "Reproducibility").
//
// V is double, an xsimd batch of doubles or vtol::lanes::Pair (sim/lane_ops.hpp). The
// algorithms use only +, -, *, /, comparisons and a lane-wise select, each an IEEE-754
// operation that rounds correctly and identically in SSE2, AVX2 and AVX-512 code; no fused
// multiply-add (the build compiles with -ffp-contract=off), no bit manipulation and no
// library call (log's exact frexp aside). Rounding to an integer is the exact addition trick
// (v + 1.5·2^52) − 1.5·2^52, valid for |v| < 2^51. The same source therefore performs the
// same operations in the same order for each lane, whatever the vector width.
//
// Accuracy (measured against Arb by tests/test_elementary.cpp and reported in
// docs/lanes.md): within about one ulp of the exact value.
//   sin, cos: Cody–Waite reduction by π/2 split into three 27-bit pieces and a tail (the
//     products n·P_i are exact for |n| < 2^26), the remainder kept as a double-double, then
//     the Taylor polynomials of sin to degree 17 and cos to degree 16 on |y| <= π/4 (their
//     truncation errors are below 1.2e-19 and 3e-18 relative). Domain |x| < 1e8 rad; beyond
//     it (and for ±inf) the result is NaN, so a flight that reaches it fails as non-finite.
//   tanh: tanh|x| = e / (e + 2) with e = expm1(2|x|) = 2^k (expm1(r) + 1) − 1,
//     2|x| = k ln 2 + r, |r| <= ln 2 / 2, expm1(r) by its Taylor polynomial to degree 14
//     (truncation below 4e-19 relative); |x| is clamped at 22, where tanh rounds to 1. NaN passes
//     through.
#include <array>
#include <cmath>
#include <limits>

// Reassociation would fold (v + M) - M to v and TwoSum's error terms to 0, and finite-math
// would drop the NaN checks: the functions are only what they claim under IEEE semantics.
// (The library's targets also carry -ffp-contract=off to every unit that links them.)
#if defined(__FAST_MATH__) || (defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__)
#error "vtolverify/model/elementary.hpp needs IEEE semantics: compile without -ffast-math / -ffinite-math-only"
#endif

namespace vtol::elem {

inline double select(bool m, double a, double b) { return m ? a : b; }

namespace detail {

constexpr double kRoundMagic = 0x1.8p52;  // 1.5 * 2^52

/// v rounded to the nearest integer (ties to even), exactly, for |v| < 2^51.
template <class V>
V round_nearest(const V& v) {
  return (v + kRoundMagic) - kRoundMagic;
}

/// 1/k! for k = 0 .. 17, each computed in long double and rounded once to double, at
/// compile time (a table, so no unit ever evaluates it at run time in another precision).
inline constexpr std::array<double, 18> kInvFactorial = [] {
  std::array<double, 18> t{};
  long double f = 1.0L;
  for (int k = 0; k < 18; ++k) {
    if (k > 1) f /= static_cast<long double>(k);
    t[static_cast<std::size_t>(k)] = static_cast<double>(f);
  }
  return t;
}();
constexpr double inv_factorial(int k) { return kInvFactorial[static_cast<std::size_t>(k)]; }

// π/2 = P1 + P2 + P3 + P4 + O(2^-142); P1..P3 have at most 27 significant bits.
constexpr double kP1 = 0x1.921fb54000000p+0;
constexpr double kP2 = 0x1.10b4610000000p-30;
constexpr double kP3 = 0x1.a626330000000p-58;
constexpr double kP4 = 0x1.45c06e0e68948p-86;
constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;
constexpr double kTrigLimit = 1e8;  // < 2^26 π/2: the products n P_i stay exact

// ln 2 = L1 + L2 + O(2^-101); L1 has 40 significant bits, so k L1 is exact for k <= 2^13.
constexpr double kL1 = 0x1.62e42fefa2000p-1;
constexpr double kL2 = 0x1.9ef35793c7673p-41;
constexpr double kInvLn2 = 0x1.71547652b82fep+0;
constexpr double kTanhSplit = 0x1.193ea7aad030bp-1;  // atanh(1/2), correctly rounded
constexpr double kTanhClamp = 22.0;  // tanh(22) = 1 - 1.6e-19: rounds to 1

/// Knuth's TwoSum: s + e = a + b exactly, s = fl(a + b).
template <class V>
void two_sum(const V& a, const V& b, V& s, V& e) {
  s = a + b;
  const V bb = s - a;
  e = (a - (s - bb)) + (b - bb);
}

/// x = n π/2 + (y0 + y1), |y0 + y1| <= π/4 (up to rounding), y1 below half an ulp of y0.
template <class V>
void reduce_half_pi(const V& x, V& n, V& y0, V& y1) {
  n = round_nearest(x * kTwoOverPi);
  const V r = x - n * kP1;  // exact (Sterbenz for n != 0)
  V s, e, s2, e2;
  two_sum(r, V(-(n * kP2)), s, e);  // n P2, n P3 exact
  two_sum(s, V(-(n * kP3)), s2, e2);
  const V lo = (e + e2) - n * kP4;
  y0 = s2 + lo;
  y1 = (s2 - y0) + lo;
}

/// sin(y0 + y1) on |y| <= π/4: Taylor to degree 17, plus y1 cos(y0) to first order.
template <class V>
V kernel_sin(const V& y0, const V& y1) {
  const V z = y0 * y0;
  V p(inv_factorial(17));
  for (int k = 15; k >= 3; k -= 2) p = p * z + ((k / 2) % 2 == 1 ? -inv_factorial(k) : inv_factorial(k));
  return y0 + ((z * y0) * p + y1 * (1.0 - 0.5 * z));
}

/// cos(y0 + y1) on |y| <= π/4: Taylor to degree 16, the 1 − z/2 step compensated.
template <class V>
V kernel_cos(const V& y0, const V& y1) {
  const V z = y0 * y0;
  V p(inv_factorial(16));
  for (int k = 14; k >= 4; k -= 2) p = p * z + ((k / 2) % 2 == 1 ? -inv_factorial(k) : inv_factorial(k));
  const V hz = 0.5 * z;
  const V w = 1.0 - hz;
  return w + (((1.0 - w) - hz) + ((z * z) * p - y0 * y1));
}

/// The quadrant n mod 4 in {0, 1, 2, 3}, exactly.
template <class V>
V quadrant(const V& n) {
  return n - 4.0 * round_nearest(n * 0.25 - 0.375);
}

}  // namespace detail

/// sin(x) and cos(x) from one range reduction (x in rad).
template <class V>
void sincos(const V& x, V& s, V& c) {
  V n, y0, y1;
  detail::reduce_half_pi(x, n, y0, y1);
  const V ks = detail::kernel_sin(y0, y1), kc = detail::kernel_cos(y0, y1);
  const V q = detail::quadrant(n);
  const V q2 = (q - 2.0) * (q - 2.0), q15 = (q - 1.5) * (q - 1.5);
  const auto odd = q2 == V(1.0);        // q = 1 or 3
  const auto s_neg = q > V(1.5);        // q = 2 or 3
  const auto c_neg = q15 < V(1.0);      // q = 1 or 2
  const V sb = select(odd, kc, ks), cb = select(odd, ks, kc);
  const auto inside = select(x < V(0.0), -x, x) < V(detail::kTrigLimit);  // NaN: outside
  const V nan(std::numeric_limits<double>::quiet_NaN());
  s = select(inside, select(s_neg, -sb, sb), nan);
  s = select(x == V(0.0), x, s);  // sin(±0) = ±0
  c = select(inside, select(c_neg, -cb, cb), nan);
}

template <class V>
V sin(const V& x) {
  V s, c;
  sincos(x, s, c);
  return s;
}

template <class V>
V cos(const V& x) {
  V s, c;
  sincos(x, s, c);
  return c;
}

template <class V>
V tanh(const V& x) {
  using namespace detail;
  const auto negative = x < V(0.0);
  V a = select(negative, -x, x);
  a = select(a > V(kTanhClamp), V(kTanhClamp), a);  // NaN stays NaN
  const V y = 2.0 * a;
  V k = round_nearest(y * kInvLn2);  // 0 <= k <= 64
  const V r = (y - k * kL1) - k * kL2;
  V p(inv_factorial(14));
  for (int i = 13; i >= 2; --i) p = p * r + inv_factorial(i);
  const V em = r + (r * r) * p;  // expm1(r)
  // 2^k from k's seven bits, exactly.
  V two_k(1.0);
  double factor = 2.0;
  for (int b = 0; b < 7; ++b, factor *= factor) {
    const V half = round_nearest(k * 0.5 - 0.25);  // floor(k / 2)
    two_k = select(k - 2.0 * half > V(0.5), two_k * factor, two_k);
    k = half;
  }
  const V e = two_k * em + (two_k - 1.0);  // expm1(2|x|)
  // e / (e + 2) where tanh < 1/2; 1 - 2 / (e + 2) above, where it has the smaller error.
  const V t = select(a < V(kTanhSplit), e / (e + 2.0), 1.0 - 2.0 / (e + 2.0));
  return select(x == V(0.0), x, select(negative, -t, t));  // tanh(±0) = ±0
}

/// ln x (double only: the random draws of rng.hpp, which are scalar). x = m 2^e with m in
/// [√½, √2) exactly (frexp); f = m − 1 (exact), s = f / (2 + f), |s| <= 0.1716, and
/// ln m = 2 atanh(s) = f − (f²/2 − s (f²/2 + R)), R = 2s²/3 + 2s⁴/5 + ... to s^24
/// (truncation below 1e-20 relative), so the exact f leads; then e L1 (exact) + (e L2 + ln m).
/// ln 0 = −inf, ln inf = inf, NaN for x < 0 or NaN.
inline double log(double x) {
  if (!(x > 0.0) || x == std::numeric_limits<double>::infinity()) {
    if (x == 0.0) return -std::numeric_limits<double>::infinity();
    return x > 0.0 ? x : std::numeric_limits<double>::quiet_NaN();
  }
  int e = 0;
  double m = std::frexp(x, &e);  // exact: x = m 2^e, 1/2 <= m < 1
  if (m < 0x1.6a09e667f3bcdp-1) {  // √½
    m *= 2.0;
    --e;
  }
  const double f = m - 1.0;  // exact (Sterbenz)
  const double s = f / (2.0 + f);
  const double z = s * s;
  double p = 2.0 / 25.0;
  for (int k = 23; k >= 3; k -= 2) p = p * z + 2.0 / static_cast<double>(k);
  const double R = z * p;
  const double hfsq = 0.5 * f * f;
  const double ln_m = f - (hfsq - s * (hfsq + R));
  const double de = static_cast<double>(e);
  return de * detail::kL1 + (de * detail::kL2 + ln_m);
}

}  // namespace vtol::elem

#pragma once
// Lane-wise arithmetic for code that runs W flights at once, one per SIMD lane. The value
// type V is either double (one lane: the standard library's functions) or an xsimd batch
// of doubles (W lanes: xsimd's inline vector functions). Code written against the
// functions here, the four arithmetic operators and the comparisons compiles unchanged for
// both; a mask (Mask<V>) is bool or an xsimd batch_bool.
//
// Reproducibility: every operation here is lane-wise, so a lane's value never depends on
// the other lanes of its vector. Translation units that instantiate lane code are compiled
// with -ffp-contract=off (no fused multiply-add the source does not ask for), so vectors of
// 4 and of 8 lanes perform the same IEEE operations in the same order and agree bit for
// bit. sin, cos and tanh are vtol::elem's (model/elementary.hpp), one algorithm of IEEE
// operations for every value type, so one lane, 4 lanes and 8 lanes — and simulate(), which
// calls the same functions — agree bit for bit on every CPU (docs/lanes.md).
#include <cmath>
#include <cstddef>

#include <xsimd/xsimd.hpp>

#include "vtolverify/model/elementary.hpp"

namespace vtol::lanes {

template <class V>
struct Traits;
template <>
struct Traits<double> {
  using Mask = bool;
  static constexpr std::size_t width = 1;
};
template <class A>
struct Traits<xsimd::batch<double, A>> {
  using Mask = xsimd::batch_bool<double, A>;
  static constexpr std::size_t width = xsimd::batch<double, A>::size;
};

template <class V>
using Mask = typename Traits<V>::Mask;
template <class V>
inline constexpr std::size_t width = Traits<V>::width;

// One lane.
inline double select(bool m, double a, double b) { return m ? a : b; }
inline bool any(bool m) { return m; }
inline bool lane_and(bool a, bool b) { return a && b; }
inline bool lane_or(bool a, bool b) { return a || b; }
inline bool lane_not(bool a) { return !a; }
inline double abs(double x) { return std::abs(x); }
inline double max(double a, double b) { return a < b ? b : a; }
inline double sin(double x) { return elem::sin(x); }
inline double cos(double x) { return elem::cos(x); }
inline double tanh(double x) { return elem::tanh(x); }
inline void sincos(double x, double& s, double& c) { elem::sincos(x, s, c); }
inline double round(double x) { return std::round(x); }  // half away from zero
inline bool isfinite(double x) { return std::isfinite(x); }

// W lanes (one xsimd vector).
template <class A>
using B = xsimd::batch<double, A>;
template <class A>
using BM = xsimd::batch_bool<double, A>;

template <class A>
B<A> select(const BM<A>& m, const B<A>& a, const B<A>& b) { return xsimd::select(m, a, b); }
template <class A>
bool any(const BM<A>& m) { return xsimd::any(m); }
template <class A>
BM<A> lane_and(const BM<A>& a, const BM<A>& b) { return a && b; }
template <class A>
BM<A> lane_or(const BM<A>& a, const BM<A>& b) { return a || b; }
template <class A>
BM<A> lane_not(const BM<A>& a) { return !a; }
template <class A>
B<A> abs(const B<A>& x) { return xsimd::abs(x); }
// max as a select on a comparison, so that its NaN rule is the one-lane rule above.
template <class A>
B<A> max(const B<A>& a, const B<A>& b) { return xsimd::select(a < b, b, a); }
template <class A>
B<A> sin(const B<A>& x) { return elem::sin(x); }
template <class A>
B<A> cos(const B<A>& x) { return elem::cos(x); }
template <class A>
B<A> tanh(const B<A>& x) { return elem::tanh(x); }
template <class A>
void sincos(const B<A>& x, B<A>& s, B<A>& c) { elem::sincos(x, s, c); }
template <class A>
B<A> round(const B<A>& x) { return xsimd::round(x); }
template <class A>
BM<A> isfinite(const B<A>& x) { return xsimd::isfinite(x); }

// Two vectors as one of twice the width (8 lanes from two AVX2 vectors): every operation is
// the vector operation on each half, so a lane's values are those it has in a single
// vector, and the two halves' independent work overlaps in the CPU.
template <class Bt>
struct Pair;
template <class Bt>
struct PairMask {
  typename Bt::batch_bool_type lo, hi;
};
template <class Bt>
struct Pair {
  Bt lo, hi;
  Pair() = default;
  Pair(double v) : lo(v), hi(v) {}  // NOLINT: broadcasts, like an xsimd batch
  Pair(const Bt& a, const Bt& b) : lo(a), hi(b) {}
  static constexpr std::size_t half = Bt::size;
  static Pair load_unaligned(const double* p) { return {Bt::load_unaligned(p), Bt::load_unaligned(p + half)}; }
  void store_unaligned(double* p) const {
    lo.store_unaligned(p);
    hi.store_unaligned(p + half);
  }
  Pair& operator+=(const Pair& o) { lo += o.lo; hi += o.hi; return *this; }
  Pair& operator-=(const Pair& o) { lo -= o.lo; hi -= o.hi; return *this; }
  Pair& operator*=(const Pair& o) { lo *= o.lo; hi *= o.hi; return *this; }
  Pair& operator/=(const Pair& o) { lo /= o.lo; hi /= o.hi; return *this; }
  Pair operator-() const { return {-lo, -hi}; }
};
#define VTOL_PAIR_OP(OP)                                                                                \
  template <class Bt>                                                                                   \
  Pair<Bt> operator OP(const Pair<Bt>& a, const Pair<Bt>& b) { return {a.lo OP b.lo, a.hi OP b.hi}; } \
  template <class Bt>                                                                                   \
  Pair<Bt> operator OP(const Pair<Bt>& a, double b) { return {a.lo OP b, a.hi OP b}; }               \
  template <class Bt>                                                                                   \
  Pair<Bt> operator OP(double a, const Pair<Bt>& b) { return {a OP b.lo, a OP b.hi}; }
VTOL_PAIR_OP(+)
VTOL_PAIR_OP(-)
VTOL_PAIR_OP(*)
VTOL_PAIR_OP(/)
#undef VTOL_PAIR_OP
#define VTOL_PAIR_CMP(OP)                                                                                  \
  template <class Bt>                                                                                      \
  PairMask<Bt> operator OP(const Pair<Bt>& a, const Pair<Bt>& b) { return {a.lo OP b.lo, a.hi OP b.hi}; }
VTOL_PAIR_CMP(<)
VTOL_PAIR_CMP(>)
VTOL_PAIR_CMP(<=)
VTOL_PAIR_CMP(>=)
VTOL_PAIR_CMP(==)
VTOL_PAIR_CMP(!=)
#undef VTOL_PAIR_CMP
template <class Bt>
PairMask<Bt> operator!(const PairMask<Bt>& m) { return {!m.lo, !m.hi}; }

template <class Bt>
struct Traits<Pair<Bt>> {
  using Mask = PairMask<Bt>;
  static constexpr std::size_t width = 2 * Bt::size;
};

template <class Bt>
Pair<Bt> select(const PairMask<Bt>& m, const Pair<Bt>& a, const Pair<Bt>& b) {
  return {vtol::lanes::select(m.lo, a.lo, b.lo), vtol::lanes::select(m.hi, a.hi, b.hi)};
}
template <class Bt>
bool any(const PairMask<Bt>& m) { return vtol::lanes::any(m.lo) || vtol::lanes::any(m.hi); }
template <class Bt>
PairMask<Bt> lane_and(const PairMask<Bt>& a, const PairMask<Bt>& b) { return {vtol::lanes::lane_and(a.lo, b.lo), vtol::lanes::lane_and(a.hi, b.hi)}; }
template <class Bt>
PairMask<Bt> lane_or(const PairMask<Bt>& a, const PairMask<Bt>& b) { return {vtol::lanes::lane_or(a.lo, b.lo), vtol::lanes::lane_or(a.hi, b.hi)}; }
template <class Bt>
PairMask<Bt> lane_not(const PairMask<Bt>& a) { return {vtol::lanes::lane_not(a.lo), vtol::lanes::lane_not(a.hi)}; }
#define VTOL_PAIR_FN(F) \
  template <class Bt>   \
  Pair<Bt> F(const Pair<Bt>& x) { return {vtol::lanes::F(x.lo), vtol::lanes::F(x.hi)}; }
VTOL_PAIR_FN(abs)
VTOL_PAIR_FN(sin)
VTOL_PAIR_FN(cos)
VTOL_PAIR_FN(tanh)
VTOL_PAIR_FN(round)
#undef VTOL_PAIR_FN
template <class Bt>
Pair<Bt> max(const Pair<Bt>& a, const Pair<Bt>& b) { return {vtol::lanes::max(a.lo, b.lo), vtol::lanes::max(a.hi, b.hi)}; }
template <class Bt>
PairMask<Bt> isfinite(const Pair<Bt>& x) { return {vtol::lanes::isfinite(x.lo), vtol::lanes::isfinite(x.hi)}; }
template <class Bt>
void sincos(const Pair<Bt>& x, Pair<Bt>& s, Pair<Bt>& c) {
  vtol::lanes::sincos(x.lo, s.lo, c.lo);
  vtol::lanes::sincos(x.hi, s.hi, c.hi);
}

/// The W lanes of p[0 .. W-1] as a value of type V.
template <class V>
V load_lanes(const double* p) {
  if constexpr (width<V> == 1) {
    return *p;
  } else {
    return V::load_unaligned(p);
  }
}
template <class V>
void store_lanes(const V& v, double* p) {
  if constexpr (width<V> == 1) {
    *p = v;
  } else {
    v.store_unaligned(p);
  }
}
/// A mask from W bools.
template <class V>
Mask<V> mask_lanes(const bool* p) {
  if constexpr (width<V> == 1) {
    return *p;
  } else {
    double d[width<V>];
    for (std::size_t i = 0; i < width<V>; ++i) d[i] = p[i] ? 1.0 : 0.0;
    return V::load_unaligned(d) != V(0.0);
  }
}
template <class V>
void store_mask_lanes(const Mask<V>& m, bool* p) {
  if constexpr (width<V> == 1) {
    *p = m;
  } else {
    double d[width<V>];
    select(m, V(1.0), V(0.0)).store_unaligned(d);
    for (std::size_t i = 0; i < width<V>; ++i) p[i] = d[i] != 0.0;
  }
}

}  // namespace vtol::lanes

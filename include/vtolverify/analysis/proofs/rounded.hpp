#pragma once
// Rounding, proven from the code that flies: a value type that carries, through any program
// written over the value type V (model/kernel.hpp, model/elementary.hpp), both
//   x   a Ball containing the program's value in exact real arithmetic, for every input in
//       the input balls, and
//   err an upper bound of |flown - exact|, the flown value being the same program run in
//       IEEE-754 binary64 with round-to-nearest on the same (double) inputs.
// It is a running error analysis in the standard model: fl(a op b) = (a op b)(1 + delta) +
// eta, |delta| <= u = 2^-53, |eta| <= 2^-1075 for * and / (underflow; + and - are exact
// there), with the flown operands a^ = a + (a^ - a):
//   a^ + b^ - (a + b)  <= err_a + err_b                        (then + u |a^ + b^|)
//   a^ b^ - a b        <= err_a (|b| + err_b) + |a| err_b      (then + u |a^ b^| + eta)
//   a^ / b^ - a / b    <= (err_a + |a / b| err_b) / |b^|       (then + u |a^ / b^| + eta)
// with every magnitude the Ball's sup (outward rounded). Unary minus is exact.
//
// Exact cases the analysis knows (so that an error-free transformation's terms come out 0,
// as they are, rather than a dependency-widened range): a +- 0, 0 x a, a x 2^k (k >= 0), and
// v - v for the same value (a copy keeps its provenance id).
//
// Branches. A comparison is `decided` when the exact and the flown operands lie on one side
// for every input (so both programs take the same branch); otherwise select() returns the
// hull of both branches with err = the larger err + the hull's diameter, which bounds any
// mixing of a flown branch with an exact one. round_nearest (the elementary functions'
// exact rounding trick) returns the integer the flown value rounds to, exact in both programs
// (the algorithms are exact for any integer they reduce by); an integer that is not decided
// throws std::domain_error.
//
// Non-finite constants (the NaN of a domain check) are carried as `poison`: an error if a
// decided branch selects one, or if a result read from it.
//
// Two instantiations: Rounded for the law and the plant, whose tanh, sin and cos are
// replaced by the functions' exact enclosures plus a proven bound of the flown function's
// error (elementary_error_bound, below); RoundedCode for the elementary functions' own code,
// from which that bound is proven.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "vtolverify/analysis/proofs/affine.hpp"
#include "vtolverify/analysis/proofs/interval.hpp"
#include "vtolverify/model/elementary.hpp"

namespace vtol {

/// A comparison's outcome over every input: may it be true, may it be false.
struct RoundedMask {
  bool can_true = true, can_false = true;
  bool decided() const { return can_true != can_false; }
};

template <int Tag>
class RoundedT {
 public:
  static constexpr double kU = 0x1p-53;      // unit roundoff of binary64
  static constexpr double kEta = 0x1p-1074;  // >= the underflow error of * and /

  RoundedT() : id_(fresh()) {}
  /// A double input or constant: exact, no error.
  RoundedT(double v) : id_(fresh()) {  // NOLINT: implicit, as the templates mix doubles in
    if (std::isfinite(v)) {
      x_ = Affine(Ball(v));
      range_ = x_.range();
    } else {
      poison_ = true;
    }
  }
  RoundedT(Affine x, double err) : x_(std::move(x)), range_(x_.range()), err_(err), id_(fresh()) {}
  RoundedT(const Ball& x, double err) : RoundedT(Affine(x), err) {}
  /// Every double in [lo, hi] (a fresh noise symbol), exact; with err, a flown value within
  /// err of each.
  static RoundedT input(double lo, double hi, double err = 0.0) { return RoundedT(Affine::symbol(lo, hi), err); }

  /// The exact value's range over every input.
  const Ball& x() const { return checked().range_; }
  /// The exact value as an affine form of the inputs' symbols.
  const Affine& form() const { return checked().x_; }
  double err() const { return checked().err_; }
  bool poison() const { return poison_; }
  /// sup over inputs of |value| for the exact and the flown program (rounded up).
  double mag() const { return (Ball(x().mag()) + Ball(err_)).upper(); }

  RoundedT operator-() const { return poison_ ? *this : RoundedT(-x_, err_); }
  /// f(this) for an exact function with derivative df (Ball functions), and err_f the flown
  /// function's own error bound: err = Lip * err + err_f, Lip = sup |f'| over the range
  /// widened by err (both programs' arguments).
  template <class F, class DF>
  RoundedT apply(F f, DF df, double err_f) const {
    if (poison_) return *this;
    const Ball wide = x() + Ball::symmetric(err_);
    return RoundedT(x_.apply(f, df), (Ball(df(wide).mag()) * Ball(err_) + Ball(err_f)).upper());
  }

  friend RoundedT operator+(const RoundedT& a, const RoundedT& b) { return sum(a, b, false); }
  friend RoundedT operator-(const RoundedT& a, const RoundedT& b) { return sum(a, b, true); }
  friend RoundedT operator*(const RoundedT& a, const RoundedT& b) {
    if (a.poison_ || b.poison_) return poisoned();
    if (a.is_exact(0.0) || b.is_exact(0.0)) return RoundedT(0.0);  // 0 x finite = 0, exactly
    if (b.is_scale()) return a.scaled(b.x_.center().upper());
    if (a.is_scale()) return b.scaled(a.x_.center().upper());
    const Ball ea(a.err_), eb(b.err_), ma(a.x().mag()), mb(b.x().mag());
    const Ball prop = ea * (mb + eb) + ma * eb;
    const Ball flown = (ma + ea) * (mb + eb);
    return RoundedT(a.x_ * b.x_, (prop + Ball(kU) * flown + Ball(kEta)).upper());
  }
  friend RoundedT operator/(const RoundedT& a, const RoundedT& b) {
    if (a.poison_ || b.poison_) return poisoned();
    const Ball lo_b(b.low_mag()), lo_hat = lo_b - Ball(b.err_);
    if (!lo_hat.positive()) throw std::domain_error("rounded: a divisor whose range (flown or exact) reaches 0");
    const Ball ea(a.err_), ma(a.x().mag());
    const Ball prop = (ea + ma / lo_b * Ball(b.err_)) / lo_hat;
    const Ball flown = (ma + ea) / lo_hat;
    // -1/x^2 over a range without 0 from its ends (monotone in |x|): a product of a wide
    // ball with itself would reach 0 (mid-radius arithmetic) and make the derivative infinite.
    const Affine inv = b.x_.apply([](const Ball& v) { return Ball(1.0) / v; },
                                  [](const Ball& v) {
                                    const Ball lo(v.lower()), hi(v.upper());
                                    return hull(-(Ball(1.0) / (lo * lo)), -(Ball(1.0) / (hi * hi)));
                                  });
    return RoundedT(a.x_ * inv, (prop + Ball(kU) * flown + Ball(kEta)).upper());
  }
  RoundedT& operator+=(const RoundedT& b) { return *this = *this + b; }
  RoundedT& operator*=(const RoundedT& b) { return *this = *this * b; }

  friend RoundedMask operator<(const RoundedT& a, const RoundedT& b) { return less(a, b, false); }
  friend RoundedMask operator>(const RoundedT& a, const RoundedT& b) { return less(b, a, false); }
  friend RoundedMask operator<=(const RoundedT& a, const RoundedT& b) { return less(a, b, true); }
  /// Equal for every input only when both are the same exact point; never when the ranges
  /// (flown included) are disjoint; otherwise not decided.
  friend RoundedMask operator==(const RoundedT& a, const RoundedT& b) {
    if (a.poison_ || b.poison_) return {true, true};
    if (!less(a, b, false).can_false || !less(b, a, false).can_false) return {false, true};
    if (a.is_exact_point() && b.is_exact_point() && a.x().upper() == b.x().upper()) return {true, false};
    return {true, true};
  }

  friend RoundedT select(const RoundedMask& m, const RoundedT& a, const RoundedT& b) {
    if (!m.can_false) return a;
    if (!m.can_true) return b;
    if (a.poison_ || b.poison_) return poisoned();
    const Ball h = hull(a.x(), b.x());
    const Ball diam = Ball(h.upper()) - Ball(h.lower());
    return RoundedT(h, (Ball(std::max(a.err_, b.err_)) + diam).upper());
  }
  friend RoundedT select(bool m, const RoundedT& a, const RoundedT& b) { return m ? a : b; }

  /// The elementary functions' exact rounding to an integer (elementary.hpp, round_nearest).
  friend RoundedT round_nearest(const RoundedT& v) {
    const double lo = (Ball(v.x().lower()) - Ball(v.err_)).lower(), hi = (Ball(v.x().upper()) + Ball(v.err_)).upper();
    const double n = std::nearbyint(lo);
    if (!(std::abs(n) < 0x1p51) || !(lo > n - 0.5 && hi < n + 0.5)) {
      throw std::domain_error("rounded: an argument reduction whose integer is not decided by the input range");
    }
    return RoundedT(n);
  }

 private:
  Affine x_;
  Ball range_;  // x_.range(), formed once
  double err_ = 0.0;
  bool poison_ = false;
  // Provenance: a copy keeps its id, so v - v is seen to be 0 in both programs.
  unsigned long long id_ = 0;

  static unsigned long long fresh() {
    static std::atomic<unsigned long long> next{0};  // unique across threads
    return ++next;
  }
  bool is_exact(double v) const { return !poison_ && err_ == 0.0 && x_.is_point() && x_.center().upper() == v; }
  // An exact point +-2^k, k >= 0: a product with it is exact in binary64 (short of overflow,
  // which the flown program would show as inf).
  bool is_scale() const {
    if (poison_ || err_ != 0.0 || !x_.is_point()) return false;
    int e = 0;
    const double m = std::frexp(x_.center().upper(), &e);
    return std::abs(m) == 0.5 && e >= 1;
  }
  RoundedT scaled(double f) const { return RoundedT(x_.scale(Ball(f)), (Ball(err_) * Ball(std::abs(f))).upper()); }

  static RoundedT poisoned() {
    RoundedT r;
    r.poison_ = true;
    return r;
  }
  const RoundedT& checked() const {
    if (poison_) throw std::domain_error("rounded: a non-finite constant reached the result");
    return *this;
  }
  bool is_exact_point() const { return err_ == 0.0 && x_.is_point(); }
  // inf |x| over the exact range (0 when it contains 0), rounded down.
  double low_mag() const {
    const Ball& r = range_;
    if (r.positive()) return r.lower();
    if (r.negative()) return -r.upper();
    return 0.0;
  }
  static RoundedT sum(const RoundedT& a, const RoundedT& b, bool minus) {
    if (a.poison_ || b.poison_) return poisoned();
    if (b.is_exact(0.0)) return a;  // a +- 0 = a, exactly (the same value: the id is kept)
    if (a.is_exact(0.0)) return minus ? -b : b;
    if (minus && a.id_ == b.id_) return RoundedT(0.0);  // v - v
    const Affine s = minus ? a.x_ - b.x_ : a.x_ + b.x_;
    const Ball e = Ball(a.err_) + Ball(b.err_);
    return RoundedT(s, (e + Ball(kU) * (Ball(s.range().mag()) + e)).upper());
  }
  // a < b (or <=) for every input of both programs: decided true when a's sup (flown
  // included) is below b's inf; decided false when a's inf is at or above b's sup.
  static RoundedMask less(const RoundedT& a, const RoundedT& b, bool or_equal) {
    if (a.poison_ || b.poison_) return {true, true};
    const Ball &ra = a.range_, &rb = b.range_;
    const double a_hi = (Ball(ra.upper()) + Ball(a.err_)).upper(), a_lo = (Ball(ra.lower()) - Ball(a.err_)).lower();
    const double b_hi = (Ball(rb.upper()) + Ball(b.err_)).upper(), b_lo = (Ball(rb.lower()) - Ball(b.err_)).lower();
    const bool always = or_equal ? a_hi <= b_lo : a_hi < b_lo;
    const bool never = or_equal ? a_lo > b_hi : a_lo >= b_hi;
    return {!never, !always};
  }
};

using Rounded = RoundedT<0>;
using RoundedCode = RoundedT<1>;

/// The elementary functions of elementary.hpp whose flown error is bounded here.
enum class ElementaryFunction { sin, cos, tanh };

/// A proven bound of |elem::f(x) - f(x)| over every double x with |x| <= a: the error of the
/// flown code (its own source instantiated over RoundedCode, on dyadic pieces [2^(i-1), 2^i]
/// down to the subnormals, so that every branch is decided) plus the truncation of its Taylor
/// polynomial and the rounding of its coefficients, both bounded in Arb; the largest over the
/// pieces below a. Domain: a < 0.78 (< pi/4) for sin and cos (one quadrant), a < 22 for tanh
/// (its clamp; beyond the first cell of its reduction by ln 2 the cells between the points where
/// k changes, and the doubles next to those points one by one against Arb: rounded.cpp);
/// throws std::domain_error beyond. The pieces are proven once per process (thread-safe).
double elementary_error_bound(ElementaryFunction f, double a);

}  // namespace vtol

// The law's and the plant's elementary functions over Rounded: the exact function's affine
// enclosure; err = sup |f'| times the argument's err + the flown function's proven error.
namespace vtol::elem {
template <>
inline vtol::Rounded tanh<vtol::Rounded>(const vtol::Rounded& v) {
  using vtol::Ball;
  const double e = elementary_error_bound(vtol::ElementaryFunction::tanh, v.mag());
  return v.apply([](const Ball& x) { return tanh(x); },
                 [](const Ball& x) { const Ball t = tanh(x); return Ball(1.0) - t * t; }, e);
}
template <>
inline void sincos<vtol::Rounded>(const vtol::Rounded& v, vtol::Rounded& s, vtol::Rounded& c) {
  using vtol::Ball;
  const double a = v.mag();
  s = v.apply([](const Ball& x) { return sin(x); }, [](const Ball& x) { return cos(x); },
              elementary_error_bound(vtol::ElementaryFunction::sin, a));
  c = v.apply([](const Ball& x) { return cos(x); }, [](const Ball& x) { return -sin(x); },
              elementary_error_bound(vtol::ElementaryFunction::cos, a));
}
}  // namespace vtol::elem

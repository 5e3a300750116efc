#include "vtolverify/analysis/proofs/rounded.hpp"

#include <algorithm>
#include <cmath>
#include <vector>
#include <string>
#include <utility>

namespace vtol {

namespace {

// h^n as a Ball (h >= 0).
Ball power(const Ball& h, int n) {
  Ball p(1.0);
  for (int i = 0; i < n; ++i) p = p * h;
  return p;
}

Ball factorial(int n) {
  Ball f(1.0);
  for (int i = 2; i <= n; ++i) f = f * Ball(static_cast<double>(i));
  return f;
}

// sum over k in `ks` of |c_k - 1/k!| h^k: the coefficients' rounding (c_k = inv_factorial(k)).
Ball coefficient_error(const Ball& h, int k0, int k1, int step) {
  Ball s;
  for (int k = k0; k <= k1; k += step) {
    s += abs(Ball(elem::detail::inv_factorial(k)) - Ball(1.0) / factorial(k)) * power(h, k);
  }
  return s;
}

// tanh beyond the first cell. k = round(2|x| / ln 2) changes at b_k = (k + 1/2) ln 2 / 2; between
// two of them (a cell) every branch of the code is decided and its error is proven over
// RoundedCode as above, the exact program then being
//   e = 2^k (P(r) + 1) - 1,  r = (2|x| - k L1) - k L2,  |r| <= ln 2 / 2 + tiny < 0.35,
// against the true expm1(2|x|) = 2^k (expm1(r*) + 1) - 1, r* = 2|x| - k ln 2:
//   |de| <= 2^k (|P(r) - expm1(r)| + |expm1(r) - expm1(r*)|)
//        <= 2^k (2 h^15 / 15! + coefficients(h) + 2 k |ln 2 - L1 - L2|),  h = 0.35, e^h < 2,
// and t = e / (e + 2) (the same as 1 - 2 / (e + 2) in exact arithmetic) moves by at most
// |de| 2 / (e_lo + 2 - |de|)^2, e_lo = expm1(2 lo) from Arb.
// About each b_k the integer is not decided for a range of about 2^-52 relative (the
// analysis's own, for a piece of radius r, of some r 2^-30 more: Arb's radii carry 30 bits,
// so a cell next to b_k is halved until decided): there the
// doubles of [b_k (1 - kZone), b_k (1 + kZone)] are checked one by one, the flown value against
// Arb's tanh. A cell the analysis does not decide is halved, down to kPointsAtMost doubles,
// which are then checked one by one. The split at atanh(1/2) (the formula's choice) gets a
// zone of its own.
constexpr double kZone = 0x1p-44;
constexpr double kH = 0.35;
constexpr long kPointsAtMost = 4096;
const double kCell0 = 0.5 * std::log(2.0) / 2.0 * (1.0 - kZone);  // below it k = 0: the first cell

double tanh_point_error(double x) { return abs(Ball(elem::tanh(x)) - tanh(Ball(x))).upper(); }

double tanh_points_error(double lo, double hi) {
  double worst = 0.0;
  for (double x = lo; x <= hi; x = std::nextafter(x, INFINITY)) worst = std::max(worst, tanh_point_error(x));
  return worst;
}

// A cell's bound (header); halved while the analysis cannot decide a branch (it throws, or a
// select() over both of e / (e + 2) and 1 - 2 / (e + 2) returns their hull, whose diameter shows
// as an error above kCellTarget), down to kPointsAtMost doubles or kMaxDepth halvings.
constexpr double kCellTarget = 2e-15;
constexpr int kMaxDepth = 48;
// At most this many cells in all (any bound returned is sound, a larger one only looser): the
// halving is meant for the few cells next to an undecided branch, not to chase a bound that is
// large everywhere.
constexpr long kMaxCells = 20000;

double tanh_cell_error(double lo, double hi, long& cells, int depth = 0) {
  ++cells;
  double bound = INFINITY;
  try {
    const RoundedCode t = elem::tanh(RoundedCode::input(lo, hi));
    const int k = static_cast<int>(std::nearbyint(lo * 2.0 * elem::detail::kInvLn2));
    const Ball two_k(std::ldexp(1.0, k)), h(kH);
    const Ball split = abs(Ball(elem::detail::kL1) + Ball(elem::detail::kL2) - log2_constant());
    const Ball de = two_k * (Ball(2.0) * power(h, 15) / factorial(15) + coefficient_error(h, 2, 14, 1) +
                             Ball(2.0) * Ball(static_cast<double>(k)) * split);
    const Ball e_lo = exp(Ball(2.0) * Ball(lo)) - Ball(1.0);
    const Ball den = Ball(std::max(0.0, (e_lo + Ball(2.0) - de).lower()));
    if (den.lower() > 0.0) bound = (Ball(t.err()) + de * Ball(2.0) / (den * den)).upper();
  } catch (const std::domain_error&) {
  }
  if (bound <= kCellTarget || depth >= kMaxDepth || cells >= kMaxCells) return bound;
  const double mid = 0.5 * (lo + hi);
  if (static_cast<double>(kPointsAtMost) * (std::nextafter(lo, INFINITY) - lo) >= hi - lo || mid <= lo || mid >= hi) {
    return tanh_points_error(lo, hi);
  }
  return std::max(tanh_cell_error(lo, mid, cells, depth + 1), tanh_cell_error(std::nextafter(mid, INFINITY), hi, cells, depth + 1));
}

// tanh's error over the doubles in [lo, hi] beyond the first cell (lo >= kCell0).
double tanh_reduced_error(double lo, double hi) {
  double worst = 0.0, from = lo;
  long cells = 0;
  const double ln2_2 = std::log(2.0) / 2.0;
  for (int k = 0; from <= hi; ++k) {
    const double b = (k + 0.5) * ln2_2;
    const double zlo = b * (1.0 - kZone), zhi = b * (1.0 + kZone);
    if (zhi < from) continue;
    const double cell_end = std::min(hi, std::nextafter(zlo, 0.0));
    if (from <= cell_end) {  // a cell, with a zone about atanh(1/2) where it falls inside
      const double sp = elem::detail::kTanhSplit, slo = sp * (1.0 - kZone), shi = sp * (1.0 + kZone);
      if (from < slo && shi < cell_end) {
        worst = std::max({worst, tanh_cell_error(from, std::nextafter(slo, 0.0), cells), tanh_points_error(slo, shi),
                          tanh_cell_error(std::nextafter(shi, INFINITY), cell_end, cells)});
      } else {
        worst = std::max(worst, tanh_cell_error(from, cell_end, cells));
      }
    }
    if (zlo <= hi) worst = std::max(worst, tanh_points_error(std::max(from, zlo), std::min(hi, zhi)));
    from = std::nextafter(zhi, INFINITY);
  }
  return worst;
}

// The flown function's error over the doubles in [lo, hi] (0 < lo < hi): its code over
// RoundedCode (the exact-arithmetic program against the flown one) plus the exact program's
// distance from the function (truncation and coefficients), at the piece's top h = hi.
//   sin: the exact program is the Taylor polynomial to degree 17 (n = 0: y0 = x, y1 = 0);
//        truncation <= h^19 / 19!.
//   cos: to degree 16; truncation <= h^18 / 18!.
//   tanh: k = 0, r = 2x, e = expm1's Taylor polynomial to degree 14 (>= 0), truncation
//        <= r^15 / 15! e^r <= 2 r^15 / 15! (r < 0.34 < ln 2); t = e / (e + 2) moves by at most
//        |de| / 2 (dt/de = 2 / (e + 2)^2, e >= 0 for both).
double piece_error(ElementaryFunction f, double lo, double hi) {
  if (f == ElementaryFunction::tanh && hi > kCell0) {
    long cells = 0;
    return std::max(lo < kCell0 ? tanh_cell_error(lo, std::nextafter(kCell0, 0.0), cells) : 0.0,
                    tanh_reduced_error(std::max(lo, kCell0), hi));
  }
  const RoundedCode x = RoundedCode::input(lo, hi);
  const Ball h(hi);
  if (f == ElementaryFunction::tanh) {
    const RoundedCode t = elem::tanh(x);
    const Ball r = Ball(2.0) * h;
    const Ball de = Ball(2.0) * power(r, 15) / factorial(15) + coefficient_error(r, 2, 14, 1);
    return (Ball(t.err()) + de / Ball(2.0)).upper();
  }
  RoundedCode s, c;
  elem::sincos(x, s, c);
  if (f == ElementaryFunction::sin) {
    return (Ball(s.err()) + power(h, 19) / factorial(19) + coefficient_error(h, 3, 17, 2)).upper();
  }
  return (Ball(c.err()) + power(h, 18) / factorial(18) + coefficient_error(h, 4, 16, 2)).upper();
}

// Every double x with 0 < |x| <= a: the dyadic pieces [2^(i-1), min(2^i, domain)], i from
// -1073 (the smallest subnormal 2^-1074 up) to the domain's top, each proven once (a table per
// function, built on first use), and the bound for a the largest over the pieces below it. x = 0
// is exact in all three (sin, tanh return x, cos gives 1 exactly); negative x by symmetry
// (every operation of the code is odd or even in x under round-to-nearest, so the flown sin and
// tanh are odd and cos even, as the functions are).
constexpr int kLowest = -1073;

struct Table {
  int top = 0;               // the last piece's i: 2^(top-1) < domain <= 2^top
  std::vector<double> upto;  // upto[i - kLowest]: the largest piece error for pieces <= i
};

Table build(ElementaryFunction f, double domain) {
  Table t;
  std::frexp(domain, &t.top);  // domain < 2^top (domain is not a power of 2)
  double worst = 0.0;
  for (int i = kLowest; i <= t.top; ++i) {
    const double lo = std::ldexp(1.0, i - 1), hi = std::min(std::ldexp(1.0, i), domain);
    worst = std::max(worst, piece_error(f, lo, hi));
    t.upto.push_back(worst);
  }
  return t;
}

// sin, cos: < pi/4 = 0.785 (one quadrant); tanh: below the clamp at 22 (elementary.hpp).
double domain_of(ElementaryFunction f) { return f == ElementaryFunction::tanh ? elem::detail::kTanhClamp : 0.78; }

}  // namespace

double elementary_error_bound(ElementaryFunction f, double a) {
  const double domain = domain_of(f);
  if (!(a >= 0.0) || !(a < domain)) {
    throw std::domain_error(std::string("the flown ") + (f == ElementaryFunction::tanh ? "tanh" : "sin/cos") +
                            "'s rounding is bounded for |x| < " + std::to_string(domain) + " only (argument up to " +
                            std::to_string(a) + ")");
  }
  if (a == 0.0) return 0.0;
  static const Table tables[3] = {build(ElementaryFunction::sin, domain_of(ElementaryFunction::sin)),
                                  build(ElementaryFunction::cos, domain_of(ElementaryFunction::cos)),
                                  build(ElementaryFunction::tanh, domain_of(ElementaryFunction::tanh))};
  const Table& t = tables[static_cast<int>(f)];
  int e = 0;
  std::frexp(a, &e);  // 2^(e-1) <= a < 2^e: the pieces i <= e cover [0, a]
  return t.upto[static_cast<std::size_t>(std::clamp(e, kLowest, t.top) - kLowest)];
}

}  // namespace vtol

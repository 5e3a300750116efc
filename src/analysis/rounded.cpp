#include "vtolverify/analysis/rounded.hpp"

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

double domain_of(ElementaryFunction f) { return f == ElementaryFunction::tanh ? 0.17 : 0.78; }  // < pi/4 = 0.785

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

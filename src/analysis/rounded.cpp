#include "vtolverify/analysis/rounded.hpp"

#include <cmath>
#include <map>
#include <mutex>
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

// Every double x with |x| <= a (a a power of 2): the dyadic pieces [a 2^-(j+1), a 2^-j] down
// to the smallest subnormal; x = 0 is exact in all three (sin, tanh return x, cos gives 1
// exactly); negative x by symmetry (every operation of the code is odd or even in x under
// round-to-nearest, so the flown sin and tanh are odd and cos even, as the functions are).
double bound_to(ElementaryFunction f, double a) {
  double worst = 0.0;
  for (double hi = a; hi > 0.0; hi /= 2.0) {
    const double lo = std::max(hi / 2.0, 0x1p-1074);
    if (!(lo < hi)) break;
    worst = std::max(worst, piece_error(f, lo, hi));
  }
  return worst;
}

}  // namespace

double elementary_error_bound(ElementaryFunction f, double a) {
  const double domain = f == ElementaryFunction::tanh ? 0.17 : 0.78;  // < pi/4 = 0.785
  if (!(a >= 0.0) || !(a < domain)) {
    throw std::domain_error(std::string("the flown ") + (f == ElementaryFunction::tanh ? "tanh" : "sin/cos") +
                            "'s rounding is bounded for |x| < " + std::to_string(domain) + " only (argument up to " +
                            std::to_string(a) + ")");
  }
  if (a == 0.0) return 0.0;
  int e = 0;
  std::frexp(a, &e);  // a < 2^e
  const double top = std::min(std::ldexp(1.0, e), domain);
  static std::mutex mutex;
  static std::map<std::pair<int, int>, double> memo;
  const std::pair<int, int> key{static_cast<int>(f), e};
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (auto it = memo.find(key); it != memo.end()) return it->second;
  }
  const double b = bound_to(f, top);
  const std::lock_guard<std::mutex> lock(mutex);
  memo.emplace(key, b);
  return b;
}

}  // namespace vtol

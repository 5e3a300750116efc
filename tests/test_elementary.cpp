// The loop's elementary functions (model/elementary.hpp) against Arb, a second method: the
// exact value of sin, cos and tanh at each double argument, evaluated at 200 bits, and the
// error of the double result in units in the last place of the exact value. Plus the
// constants the reductions rest on, and the special values.
#define BOOST_TEST_MODULE elementary
#include <arb.h>
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "vtolverify/model/elementary.hpp"

namespace {

using ArbFn = void (*)(arb_t, const arb_t, slong);
constexpr slong kPrec = 200;

// |y - f(x)| in ulps of f(x) (2^(e-53) for f(x) = m 2^e, 1/2 <= |m| < 1).
double ulp_error(double y, double x, ArbFn f) {
  arb_t a, r, d;
  arb_init(a);
  arb_init(r);
  arb_init(d);
  arb_set_d(a, x);
  f(r, a, kPrec);
  const double exact = arf_get_d(arb_midref(r), ARF_RND_NEAR);
  arb_set_d(d, y);
  arb_sub(d, d, r, kPrec);
  const double diff = arf_get_d(arb_midref(d), ARF_RND_NEAR);
  arb_clear(a);
  arb_clear(r);
  arb_clear(d);
  int e = 0;
  std::frexp(exact, &e);
  return std::abs(diff) / std::ldexp(1.0, e - 53);
}

struct Worst {
  double sin = 0.0, cos = 0.0, tanh = 0.0;
};

// The largest errors over n uniform arguments in [-range, range].
Worst worst_over(double range, int n, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(-range, range);
  Worst w;
  for (int i = 0; i < n; ++i) {
    const double x = u(g);
    double s = 0.0, c = 0.0;
    vtol::elem::sincos(x, s, c);
    w.sin = std::max(w.sin, ulp_error(s, x, arb_sin));
    w.cos = std::max(w.cos, ulp_error(c, x, arb_cos));
    if (range <= 30.0) w.tanh = std::max(w.tanh, ulp_error(vtol::elem::tanh(x), x, arb_tanh));
  }
  return w;
}

}  // namespace

// The ranges the loop sees: attitude angles and tanh(S) near zero, the attitude range
// |x| <= π/2, and disturbance phases ω t up to the domain's end (1e8 rad). Measured on
// 2e4 arguments a range: sin and cos at most 0.78 ulp, tanh at most 2.37 ulp (glibc's tanh
// measured the same way: 2.09). Bounds: 1 ulp and 3 ulps, regression bounds above those.
BOOST_AUTO_TEST_CASE(within_one_ulp_for_sin_and_cos_and_three_for_tanh) {
  unsigned seed = 1;
  for (const double range : {1e-8, 1e-2, 1.6, 10.0, 30.0, 1e3, 1e5, 9.9e7}) {
    const Worst w = worst_over(range, 20000, seed++);
    BOOST_TEST_MESSAGE("range " << range << ": sin " << w.sin << ", cos " << w.cos << ", tanh " << w.tanh << " ulp");
    BOOST_TEST(w.sin <= 1.0, "sin, range " << range << ": " << w.sin << " ulp");
    BOOST_TEST(w.cos <= 1.0, "cos, range " << range << ": " << w.cos << " ulp");
    BOOST_TEST(w.tanh <= 3.0, "tanh, range " << range << ": " << w.tanh << " ulp");
  }
}

// Arguments next to multiples of π/2, where the reduction cancels most: n π/2 rounded to a
// double, for n up to 2^26, and its neighbours.
BOOST_AUTO_TEST_CASE(accurate_next_to_multiples_of_half_pi) {
  double worst = 0.0;
  for (double n = 1.0; n < 6.0e7; n = std::floor(n * 1.7) + 1.0) {
    const double x0 = n * (std::numbers::pi / 2.0);
    for (const double x : {std::nextafter(x0, 0.0), x0, std::nextafter(x0, 1e9)}) {
      double s = 0.0, c = 0.0;
      vtol::elem::sincos(x, s, c);
      worst = std::max({worst, ulp_error(s, x, arb_sin), ulp_error(c, x, arb_cos)});
    }
  }
  BOOST_TEST_MESSAGE("next to n pi/2: " << worst << " ulp");
  BOOST_TEST(worst <= 1.0);
}

// π/2 = P1 + P2 + P3 + P4 and ln 2 = L1 + L2 to the stated accuracy, with the pieces short
// enough for the products the reductions take to be exact.
BOOST_AUTO_TEST_CASE(reduction_constants_are_what_the_header_says) {
  using namespace vtol::elem::detail;
  auto significant_bits = [](double v) {
    int e = 0;
    double m = std::frexp(v, &e);
    int bits = 0;
    while (m != 0.0) {
      m = m * 2.0 - std::floor(m * 2.0);
      ++bits;
    }
    return bits;
  };
  BOOST_TEST(significant_bits(kP1) <= 27);
  BOOST_TEST(significant_bits(kP2) <= 27);
  BOOST_TEST(significant_bits(kP3) <= 27);
  BOOST_TEST(significant_bits(kL1) <= 40);
  arb_t pi2, sum, t;
  arb_init(pi2);
  arb_init(sum);
  arb_init(t);
  arb_const_pi(pi2, kPrec);
  arb_mul_2exp_si(pi2, pi2, -1);
  arb_zero(sum);
  for (double p : {kP1, kP2, kP3, kP4}) {
    arb_set_d(t, p);
    arb_add(sum, sum, t, kPrec);
  }
  arb_sub(t, sum, pi2, kPrec);
  BOOST_TEST(std::abs(arf_get_d(arb_midref(t), ARF_RND_NEAR)) <= std::ldexp(1.0, -140));
  arb_const_log2(pi2, kPrec);
  arb_set_d(sum, kL1);
  arb_set_d(t, kL2);
  arb_add(sum, sum, t, kPrec);
  arb_sub(t, sum, pi2, kPrec);
  BOOST_TEST(std::abs(arf_get_d(arb_midref(t), ARF_RND_NEAR)) <= std::ldexp(1.0, -100));
  arb_clear(pi2);
  arb_clear(sum);
  arb_clear(t);
}

// Special values: NaN passes through, tanh saturates at ±1, sin and cos are NaN outside the
// domain (so a flight that reaches it fails as non-finite), and exact at zero.
BOOST_AUTO_TEST_CASE(special_values) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  BOOST_TEST(std::isnan(vtol::elem::tanh(nan)));
  BOOST_TEST(vtol::elem::tanh(inf) == 1.0);
  BOOST_TEST(vtol::elem::tanh(-inf) == -1.0);
  BOOST_TEST(vtol::elem::tanh(25.0) == 1.0);
  BOOST_TEST(vtol::elem::tanh(0.0) == 0.0);
  BOOST_TEST(std::isnan(vtol::elem::sin(nan)));
  BOOST_TEST(std::isnan(vtol::elem::cos(inf)));
  BOOST_TEST(std::isnan(vtol::elem::sin(1.0e8)));
  BOOST_TEST(!std::isnan(vtol::elem::sin(0.99e8)));
  BOOST_TEST(vtol::elem::sin(0.0) == 0.0);
  BOOST_TEST(vtol::elem::cos(0.0) == 1.0);
}

// ln over the arguments the random draws see, (0, 1], and beyond. Measured on 2e4
// arguments a range: at most 1.20 ulp; bound 1.5 ulp. Special values as std::log's.
BOOST_AUTO_TEST_CASE(log_within_one_and_a_half_ulp) {
  std::mt19937_64 g(9);
  double worst = 0.0;
  for (const double hi : {1e-300, 1e-10, 0.5, 1.0, 1.5, 1e10, 1e300}) {
    std::uniform_real_distribution<double> u(hi * 1e-3, hi);
    for (int i = 0; i < 20000; ++i) {
      const double x = u(g);
      if (x == 1.0) continue;  // ln 1 = 0 exactly: no ulp to measure in
      worst = std::max(worst, ulp_error(vtol::elem::log(x), x, arb_log));
    }
  }
  for (const double x : {std::nextafter(1.0, 0.0), std::nextafter(1.0, 2.0), 0x1.6a09e667f3bcdp-1, 2.0}) {
    worst = std::max(worst, ulp_error(vtol::elem::log(x), x, arb_log));
  }
  BOOST_TEST_MESSAGE("log: " << worst << " ulp");
  BOOST_TEST(worst <= 1.5);
  BOOST_TEST(vtol::elem::log(1.0) == 0.0);
  BOOST_TEST(vtol::elem::log(0.0) == -std::numeric_limits<double>::infinity());
  BOOST_TEST(std::isnan(vtol::elem::log(-1.0)));
  BOOST_TEST(vtol::elem::log(std::numeric_limits<double>::infinity()) == std::numeric_limits<double>::infinity());
}

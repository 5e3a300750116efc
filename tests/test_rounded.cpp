// The rounding bounds (analysis/rounded.hpp) against a second method: the flown value is the
// program run in double at random points; the exact value is Arb's at 200 bits at the same
// point. Every flown value must lie within err (+ the exact enclosure's radius) of the exact
// one: that is the proof obligation, tested at many random points. And the bound must not be
// vacuous: it is compared with the largest error measured.
#define BOOST_TEST_MODULE rounded
#include <arb.h>
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <random>

#include "vtolverify/analysis/rounded.hpp"

namespace {

using vtol::Ball;
using vtol::ElementaryFunction;
using vtol::Rounded;

// |y - f(x)| for the exact f at the double x (Arb, 200 bits), rounded up.
double error_of(double y, double x, void (*f)(arb_t, const arb_t, slong)) {
  arb_t a, r;
  arb_init(a);
  arb_init(r);
  arb_set_d(a, x);
  f(r, a, 200);
  arb_t yb;
  arb_init(yb);
  arb_set_d(yb, y);
  arb_sub(r, yb, r, 200);  // y - f(x)
  arb_clear(yb);
  arf_t u;
  arf_init(u);
  arb_get_abs_ubound_arf(u, r, 200);
  const double e = arf_get_d(u, ARF_RND_UP);
  arf_clear(u);
  arb_clear(a);
  arb_clear(r);
  return e;
}

double select(bool m, double a, double b) { return m ? a : b; }

// A program with every operation and a branch: over V, with its inputs a, b in ranges.
template <class V>
V program(const V& a, const V& b) {
  const V s = a * b + 0.1 * a - b / (a + 3.0);
  const V t = select(a < V(0.5), s * s - a, s + b * b);
  return (t - 1.0 / 3.0) / (b + 2.0) + s;
}

}  // namespace

// The type's bound over a box holds at random points of it. err is the flown-minus-exact
// bound; x encloses the exact value, so |flown - mid(x)| <= err + rad(x) is the obligation
// (tested as: flown within [x.lower() - err, x.upper() + err]).
BOOST_AUTO_TEST_CASE(operations_enclose_the_flown_program) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> A(-1.0, 2.0), B(0.0, 1.5);
  int inside = 0;
  for (const auto& box : {std::pair{-1.0, 0.4}, std::pair{0.6, 2.0}}) {  // the branch decided in each
    const Rounded r = program(Rounded::input(box.first, box.second), Rounded::input(0.0, 1.5));
    for (int i = 0; i < 20000; ++i) {
      const double a = box.first + (box.second - box.first) * (A(rng) + 1.0) / 3.0, b = B(rng);
      const double flown = program(a, b);
      const Rounded exact = program(Rounded(a), Rounded(b));  // the point: exact enclosure
      BOOST_REQUIRE(flown >= exact.x().lower() - exact.err() && flown <= exact.x().upper() + exact.err());
      BOOST_REQUIRE(flown >= r.x().lower() - r.err() && flown <= r.x().upper() + r.err());
      BOOST_REQUIRE(exact.err() <= r.err());  // the box's bound covers each point's
      ++inside;
    }
    // Not vacuous: the bound is of the rounding's size (magnitudes up to about 10 here, a few
    // dozen operations: well below 1e-12), not of the value's.
    BOOST_TEST(r.err() < 1e-12);
    BOOST_TEST(r.err() > 0.0);
  }
  BOOST_TEST(inside == 40000);
}

// A branch the box does not decide: the hull, with the diameter in err, still encloses.
BOOST_AUTO_TEST_CASE(an_undecided_branch_takes_the_hull) {
  const Rounded r = program(Rounded::input(0.0, 1.0), Rounded::input(0.0, 1.5));
  for (double a = 0.0; a <= 1.0; a += 1.0 / 64.0) {
    const double flown = program(a, 0.75);
    BOOST_TEST((flown >= r.x().lower() - r.err() && flown <= r.x().upper() + r.err()));
  }
  BOOST_TEST(r.err() > 0.1);  // the branches differ by O(1): the diameter is counted
}

BOOST_AUTO_TEST_CASE(a_divisor_reaching_zero_is_refused) {
  BOOST_CHECK_THROW(Rounded(1.0) / Rounded::input(-1.0, 1.0), std::domain_error);
  const Rounded nan(std::numeric_limits<double>::quiet_NaN());
  BOOST_CHECK_THROW((void)(nan + 1.0).x(), std::domain_error);
}

// The flown elementary functions' proven error against their measured error, at random and
// at dyadic-edge arguments of both signs, and the bound at most a small factor above the
// largest measured (a bound 100x too large would hide a wrong derivation as surely as a
// bound too small).
BOOST_AUTO_TEST_CASE(elementary_bounds_hold_and_are_tight) {
  std::mt19937_64 rng(11);
  struct Case {
    ElementaryFunction f;
    double (*flown)(const double&);
    void (*exact)(arb_t, const arb_t, slong);
    double a;
  };
  const Case cases[] = {
      {ElementaryFunction::tanh, [](const double& x) { return vtol::elem::tanh(x); }, arb_tanh, 0.125},
      {ElementaryFunction::tanh, [](const double& x) { return vtol::elem::tanh(x); }, arb_tanh, 1e-4},
      {ElementaryFunction::sin, [](const double& x) { return vtol::elem::sin(x); }, arb_sin, 0.5},
      {ElementaryFunction::cos, [](const double& x) { return vtol::elem::cos(x); }, arb_cos, 0.5},
      {ElementaryFunction::sin, [](const double& x) { return vtol::elem::sin(x); }, arb_sin, 0.01},
      {ElementaryFunction::cos, [](const double& x) { return vtol::elem::cos(x); }, arb_cos, 0.01},
  };
  for (const Case& c : cases) {
    const double bound = vtol::elementary_error_bound(c.f, c.a);
    std::uniform_real_distribution<double> X(-c.a, c.a);
    double worst = 0.0;
    for (int i = 0; i < 20000; ++i) {
      const double x = i < 64 ? std::ldexp(c.a, -i) * (i % 2 ? -1.0 : 1.0) : X(rng);
      const double e = error_of(c.flown(x), x, c.exact);
      worst = std::max(worst, e);
      BOOST_REQUIRE(e <= bound);
    }
    // Measured: the bound is 1.7-11x the worst error seen in 20 000 points (the running
    // analysis sums each operation's worst case); 20x is the regression limit.
    BOOST_TEST(bound <= 20.0 * worst);
    BOOST_TEST_MESSAGE("bound " << bound << " worst " << worst);
  }
  BOOST_CHECK_THROW(vtol::elementary_error_bound(ElementaryFunction::tanh, 0.2), std::domain_error);
  BOOST_CHECK_THROW(vtol::elementary_error_bound(ElementaryFunction::sin, 0.8), std::domain_error);
  BOOST_TEST(vtol::elementary_error_bound(ElementaryFunction::sin, 0.0) == 0.0);
}

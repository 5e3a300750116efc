// The rounding bounds (analysis/proofs/rounded.hpp) against a second method: the flown value is the
// program run in double at random points; the exact value is Arb's at 200 bits at the same
// point. Every flown value must lie within err (+ the exact enclosure's radius) of the exact
// one: that is the proof obligation, tested at many random points. And the bound must not be
// vacuous: it is compared with the largest error measured.
#define BOOST_TEST_MODULE rounded
#include <arb.h>
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <random>

#include "vtolverify/analysis/proofs/rounded.hpp"
// rounded.hpp first: the kernel over Rounded uses its elementary functions
#include "vtolverify/analysis/proofs/flown_rounding.hpp"
#include "vtolverify/model/controller.hpp"
#include "vtolverify/model/kernel.hpp"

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

// Each operation on points (doubles): the flown result lies within err of the exact one, Arb
// at 200 bits (the obligation for one operation, where no other term can hide a missing one).
BOOST_AUTO_TEST_CASE(each_operation_bounds_its_own_rounding) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> X(-3.0, 3.0);
  int inexact = 0;
  for (int i = 0; i < 20000; ++i) {
    const double a = X(rng), b = X(rng) + 4.0;  // b in [1, 7]: a divisor away from 0
    const Rounded A(a), B(b);
    const std::pair<double, Rounded> ops[] = {{a + b, A + B}, {a - b, A - B}, {a * b, A * B}, {a / b, A / B}};
    for (const auto& [flown, r] : ops) {
      // The exact value lies in r.x() (here a point: products and quotients of doubles at 128
      // bits), so the flown value's least distance to it must be within err.
      BOOST_REQUIRE(abs(Ball(flown) - r.x()).lower() <= r.err());
      inexact += flown != r.x().upper() || flown != r.x().lower();
    }
  }
  BOOST_TEST(inexact > 1000);  // most results round: the check is not on exact cases only
}

// The exact value's range of a nonlinear function over an input range contains its values at
// the ends: 1 / x over [1, 3] (the divisor's affine form) holds 1 and 1/3.
BOOST_AUTO_TEST_CASE(a_nonlinear_range_encloses_the_function) {
  const Rounded inv = Rounded(1.0) / Rounded::input(1.0, 3.0);
  BOOST_TEST(inv.x().contains(1.0));
  BOOST_TEST(inv.x().lower() <= 1.0 / 3.0);
  const Rounded t = vtol::elem::tanh(Rounded::input(-0.1, 0.1));
  BOOST_TEST(t.x().upper() >= std::tanh(0.1));
  BOOST_TEST(t.x().lower() <= -std::tanh(0.1));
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
      {ElementaryFunction::tanh, [](const double& x) { return vtol::elem::tanh(x); }, arb_tanh, 1.0},
      {ElementaryFunction::tanh, [](const double& x) { return vtol::elem::tanh(x); }, arb_tanh, 21.9},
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
  // tanh's reduction by ln 2 changes k at b_k = (k + 1/2) ln 2 / 2: the doubles next to each,
  // where the integer flips, against the bound for the whole domain.
  const double all = vtol::elementary_error_bound(ElementaryFunction::tanh, 21.9);
  double worst_edge = 0.0;
  for (int k = 0; (k + 0.5) * std::log(2.0) / 2.0 < 21.9; ++k) {
    double x = (k + 0.5) * std::log(2.0) / 2.0;
    for (int i = 0; i < 40; ++i) x = std::nextafter(x, 0.0);
    for (int i = 0; i < 80; ++i, x = std::nextafter(x, INFINITY)) {
      const double e = error_of(vtol::elem::tanh(x), x, arb_tanh);
      worst_edge = std::max(worst_edge, e);
      BOOST_REQUIRE(e <= all);
    }
  }
  BOOST_TEST_MESSAGE("tanh: bound " << all << ", worst next to the cells' edges " << worst_edge);
  BOOST_CHECK_THROW(vtol::elementary_error_bound(ElementaryFunction::tanh, 22.0), std::domain_error);
  BOOST_CHECK_THROW(vtol::elementary_error_bound(ElementaryFunction::sin, 0.8), std::domain_error);
  BOOST_TEST(vtol::elementary_error_bound(ElementaryFunction::sin, 0.0) == 0.0);
}

// ---- the flown law and mission (analysis/proofs/flown_rounding.hpp) -------------------------

namespace {

vtol::Scenario paper_scenario(double t_s) {
  vtol::Scenario s;
  vtol::apply_gain_preset(s, "paper86");
  s.sim.t_s = t_s;
  s.controller.feedforward = vtol::Feedforward::consistent;
  return s;
}

// A second method for z's thrust: (33)/(35) written out in Arb, with the consistent
// feed-forward (controller.hpp) and the Euler design (beta = 1):
//   B = lambda e + (t_s lambda + 1) e_dot + lambda (r + t_s r_dot - r1) - (r1_dot - r_dot)
//       + t_s (-g - (k1 / t_s) S + k2 tanh S),   u_t = m (-B / t_s) / (cos phi cos theta).
Ball exact_thrust(const vtol::Scenario& s, const double* X, double r, double rd, double r1, double r1d) {
  const vtol::Gains& G = s.controller.gains;
  const Ball L(G.lambda[0]), T(s.sim.t_s), one(1.0);
  const Ball e = Ball(X[vtol::kZ]) - Ball(r), ed = Ball(X[vtol::kZDot]) - Ball(rd);
  const Ball S = L * e + ed;
  const Ball ff = L * (Ball(r) + T * Ball(rd) - Ball(r1)) - (Ball(r1d) - Ball(rd));
  const Ball B = L * e + (T * L + one) * ed + ff + T * (-Ball(s.model().g) - Ball(G.k1[0]) / T * S + Ball(G.k2[0]) * tanh(S));
  return Ball(s.model().m) * (-B / T) / (cos(Ball(X[vtol::kPhi])) * cos(Ball(X[vtol::kTheta])));
}

}  // namespace

// Over an envelope of the certificate's size at z = 10 m (the position-scaled terms), every
// flown thrust lies within u_err of the exact one (a second method, above) and every logged
// S_z within S_err, at random points of it; the bound is of the rounding's size.
BOOST_AUTO_TEST_CASE(the_law_rounding_holds_at_random_points_of_its_envelope) {
  const vtol::Scenario s = paper_scenario(0.001);
  const vtol::Gains& G = s.controller.gains;
  vtol::LawEnvelope env;
  env.ref_pos = {vtol::Range{0.0, 5.0}, vtol::Range{0.0, 5.0}, vtol::Range{0.0, 10.0}};
  env.ref_vel = {vtol::Range{0.0, 0.3}, vtol::Range{0.0, 0.3}, vtol::Range{-1.9, 1.9}};
  env.ref_acc = {0.05, 0.05, 0.6};
  env.e_xy = {1e-3, 1e-3}, env.edot_xy = {1e-3, 1e-3};
  env.S = {1e-4, 2e-4, 2e-4, 1e-5}, env.e = {1e-4, 1e-4, 1e-4, 1e-5};
  env.att_rate = {1e-2, 1e-2};
  const vtol::LawRounding R = vtol::law_rounding(s, env);
  std::mt19937_64 rng(3);
  // 0.9 of each width: the doubles built from the draws (z = z_d + e rounded) stay inside.
  auto in = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo))(rng); };
  auto sym = [&](double r) { return in(-r, r); };
  double worst_u = 0.0;
  for (int n = 0; n < 3000; ++n) {
    double X[vtol::kStateDim], pos[3], vel[3], pos1[3], vel1[3];
    for (std::size_t a = 0; a < 3; ++a) {
      pos[a] = in(env.ref_pos[a].lo, env.ref_pos[a].hi), vel[a] = in(env.ref_vel[a].lo, env.ref_vel[a].hi);
      pos1[a] = pos[a] + s.sim.t_s * vel[a] + sym(env.ref_acc[a] * s.sim.t_s * s.sim.t_s / 2.0);
      vel1[a] = vel[a] + sym(env.ref_acc[a] * s.sim.t_s);
    }
    const double ex = sym(1e-3), ey = sym(1e-3), exd = sym(1e-3), eyd = sym(1e-3);
    X[vtol::kX] = pos[0] + ex, X[vtol::kY] = pos[1] + ey, X[vtol::kXDot] = vel[0] + exd, X[vtol::kYDot] = vel[1] + eyd;
    const double phi_d = G.lambda_y1 * ey + G.lambda_y2 * eyd, theta_d = -G.lambda_x1 * ex - G.lambda_x2 * exd;
    const double prev[2] = {phi_d - s.sim.t_s * sym(1e-2), theta_d - s.sim.t_s * sym(1e-2)};
    const double ref[4] = {pos[2], phi_d, theta_d, 0.0};
    const double ref_dot[4] = {vel[2], (phi_d - prev[0]) / s.sim.t_s, (theta_d - prev[1]) / s.sim.t_s, 0.0};
    const int q[4] = {vtol::kZ, vtol::kPhi, vtol::kTheta, vtol::kPsi}, qd[4] = {vtol::kZDot, vtol::kPhiDot, vtol::kThetaDot, vtol::kPsiDot};
    for (int c = 0; c < 4; ++c) {
      const double e = sym(env.e[c]), S = sym(env.S[c]);
      X[q[c]] = ref[c] + e;
      X[qd[c]] = ref_dot[c] + (S - G.lambda[c] * e);
    }
    const auto P = vtol::law_params(s.controller, s.model(), s.sim.t_s);
    vtol::kernel::LawMemory<double> mem;
    mem.first = false, mem.prev_att[0] = prev[0], mem.prev_att[1] = prev[1];
    vtol::kernel::LawOut<double> o;
    vtol::kernel::law_step(P, mem, X, vtol::kernel::trig(X), pos, vel, pos1, vel1, o);
    const Ball ut = exact_thrust(s, X, pos[2], vel[2], pos1[2], vel1[2]);
    const double du = abs(Ball(o.u_cmd[vtol::kUt]) - ut).upper();
    worst_u = std::max(worst_u, du);
    BOOST_REQUIRE(du <= R.u_err[vtol::kUt]);
    const Ball Sz = Ball(G.lambda[0]) * (Ball(X[vtol::kZ]) - Ball(pos[2])) + (Ball(X[vtol::kZDot]) - Ball(vel[2]));
    BOOST_REQUIRE(abs(Ball(o.S[vtol::kChZ]) - Sz).upper() <= R.S_err[vtol::kChZ]);
  }
  // Not vacuous: of the size of lambda ulp(10 m) / t_s^2 (about 1e-9 N here), and within
  // a small factor of the worst measured (see the message; 50x is the regression limit).
  BOOST_TEST(R.u_err[vtol::kUt] < 1e-6);
  BOOST_TEST(R.u_err[vtol::kUt] <= 50.0 * worst_u);
  BOOST_TEST_MESSAGE("thrust rounding bound " << R.u_err[vtol::kUt] << " N, worst measured " << worst_u << " N");
  for (int c = 0; c < vtol::kChannelCount; ++c) BOOST_TEST(R.S_err[c] < 1e-12);
}

BOOST_AUTO_TEST_CASE(the_law_rounding_refuses_what_it_cannot_bound) {
  const vtol::Scenario s = paper_scenario(0.001);
  vtol::LawEnvelope env;
  env.ref_pos = {vtol::Range{0.0, 5.0}, vtol::Range{0.0, 5.0}, vtol::Range{0.0, 10.0}};
  env.e = {1e-4, 1.0, 1e-4, 1e-4};  // phi up to 1 rad: beyond pi/4, sin and cos not bounded there
  BOOST_CHECK_THROW(vtol::law_rounding(s, env), std::domain_error);
  env.e = {1e-4, 1e-4, 1e-4, 1e-4};
  env.S = {23.0, 0.0, 0.0, 0.0};  // S_z up to 23: beyond tanh's proven domain (its clamp at 22)
  BOOST_CHECK_THROW(vtol::law_rounding(s, env), std::domain_error);
  env.S = {1.0, 0.0, 0.0, 0.0};  // within it since tanh's reduction by ln 2 is proven too
  BOOST_CHECK_NO_THROW(vtol::law_rounding(s, env));
}

// The mission at every flown instant of a 50 s flight against its exact value: the
// quintic expanded (10 tau^3 - 15 tau^4 + 6 tau^5, a second form) in Arb at fl(k t_s).
BOOST_AUTO_TEST_CASE(the_mission_rounding_holds_at_every_sample) {
  const vtol::Mission m = vtol::Mission::paper();
  const double t_s = 0.001, T = 50.0;
  const vtol::ReferenceRounding R = vtol::reference_rounding(m, t_s, T);
  double worst = 0.0;
  for (long k = 0; static_cast<double>(k) * t_s <= T; k += 7) {
    const Ball t(static_cast<double>(k) * t_s);
    const auto f = m.at(static_cast<double>(k) * t_s);
    for (std::size_t a = 0; a < 3; ++a) {
      Ball pos(m.axes[a].initial), held(m.axes[a].initial);
      for (const vtol::Segment& g : m.axes[a].segments) {
        if (t.le(Ball(g.t_start)) && !Ball(g.t_start).le(t)) break;
        if (Ball(g.t_end).le(t)) {
          held = pos = Ball(g.to);
          continue;
        }
        const Ball tau = (t - Ball(g.t_start)) / (Ball(g.t_end) - Ball(g.t_start));
        const Ball t3 = tau * tau * tau;
        pos = held + (Ball(g.to) - held) * (Ball(10.0) * t3 - Ball(15.0) * t3 * tau + Ball(6.0) * t3 * tau * tau);
        break;
      }
      const double e = abs(Ball(f[a].pos) - pos).upper();
      worst = std::max(worst, e);
      BOOST_REQUIRE(e <= R.pos[a]);
    }
  }
  BOOST_TEST(R.pos[2] <= 20.0 * worst);  // measured 5.8x (the quintic's pieces widen by dependency)
  BOOST_TEST_MESSAGE("mission position rounding bound " << R.pos[2] << " m, worst measured " << worst << " m");
}

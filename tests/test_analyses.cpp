// QSM band, chattering and one-step mismatch against independent computations.
#define BOOST_TEST_MODULE analyses
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <random>

#include "vtolverify/analysis/measures/chattering.hpp"
#include "vtolverify/sim/held_plant.hpp"
#include "vtolverify/analysis/measures/mismatch.hpp"
#include "vtolverify/analysis/measures/qsm.hpp"
#include "vtolverify/sim/simulator.hpp"

using namespace vtol;

namespace {

double sigma(ControllerType t, double S) { return t == ControllerType::dtqsmc ? std::tanh(S) : sgn(S); }

// A second method for the tanh band: the bound iteration b <- sup |g| + t_s d with the sup
// taken on a grid of 20001 points of [0, b] (no calculus), from b = 100, to a relative step
// of 1e-13. The grid misses the sup by at most |g''| h^2 / 8 at an interior maximum (h = b /
// 20000; about 1e-8 relative for the bands here) or not at all at b itself.
double grid_band(double k1, double k2, double t_s, double d) {
  double b = 100.0;
  for (int it = 0; it < 100000; ++it) {
    double sup = 0.0;
    for (int i = 0; i <= 20000; ++i) {
      const double S = b * i / 20000.0;
      sup = std::max(sup, std::abs(k1 * S - t_s * k2 * std::tanh(S)));
    }
    const double next = sup + t_s * d;
    if (std::abs(next - b) <= 1e-13 * b) return next;
    b = next;
  }
  return b;
}

// Brute force: iterate S(k+1) = k1 S - t_s k2 sigma(S) + t_s delta from many starts, with
// (a) random disturbances in [-d, d] and (b) the greedy worst case delta = d sgn(g(S)),
// which pushes |S(k+1)| as far out as one step allows. Returns the largest |S| seen after
// a transient of `burn` steps, for each.
std::pair<double, double> brute_force(ControllerType t, double k1, double k2, double t_s, double d) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-d, d);
  double random_max = 0.0, greedy_max = 0.0;
  const int burn = 2000, steps = 3000;
  for (double S0 : {-5.0, -0.3, -1e-3, 0.0, 2e-4, 0.07, 1.0, 40.0}) {
    double Sr = S0, Sg = S0;
    for (int k = 0; k < burn + steps; ++k) {
      Sr = k1 * Sr - t_s * k2 * sigma(t, Sr) + t_s * u(rng);
      const double g = k1 * Sg - t_s * k2 * sigma(t, Sg);
      Sg = g + t_s * d * (g >= 0 ? 1.0 : -1.0);
      if (k >= burn) {
        random_max = std::max(random_max, std::abs(Sr));
        greedy_max = std::max(greedy_max, std::abs(Sg));
      }
    }
  }
  return {random_max, greedy_max};
}

}  // namespace

BOOST_AUTO_TEST_CASE(tanh_band_against_brute_force_iteration) {
  struct G { double k1, k2, t_s, d, tight; };
  // Gains (84) for phi, theta, psi, z at 1 ms and 12.5 ms and a positive k1 (all near the
  // linear regime of tanh: the greedy worst case reaches the edge to 1e-6); and two strongly
  // nonlinear maps (t_s k2 = 1.8 and 2, bands of order 1 and 20) and one whose sup of |g|
  // lies at g's interior critical point (below), where the greedy sequence, not optimal there,
  // still comes within 1e-3.
  const G cases[] = {{-0.5, 5, 0.001, 0.1, 1e-6}, {-0.5, 10, 0.0125, 0.12, 1e-6}, {-0.5, 7, 0.005, 0.06, 1e-6},
                     {-1e-5, 1, 0.001, 0.1, 1e-6}, {0.6, 3, 0.01, 0.2, 1e-6},
                     {0.5, 180, 0.01, 0.1, 1e-3}, {-0.9, 200, 0.01, 0.1, 1e-3},
                     // k1 = 0.9, t_s k2 = 5: g's critical point S* = acosh(sqrt(5 / 0.9)) = 1.51
                     // lies inside the band, b = |g(S*)| + t_s d = 3.17 (by hand), where the
                     // band's edge alone gives the fixed point 2.6 of |g(b)| + t_s d = b.
                     // The greedy sequence stays near 2.6 there: no tightness is claimed (1).
                     {0.9, 500, 0.01, 0.1, 1.0}};
  for (const G& g : cases) {
    const auto band = qsm_band(ControllerType::dtqsmc, g.k1, g.k2, g.t_s, g.d);
    BOOST_TEST_REQUIRE(band.has_value());
    const auto [random_max, greedy_max] = brute_force(ControllerType::dtqsmc, g.k1, g.k2, g.t_s, g.d);
    // Every admissible sequence stays inside (room for the 1e-14 convergence of the
    // bound iteration); the greedy worst case comes within 1e-6 of the edge, so the band
    // is not loose.
    BOOST_TEST(random_max <= *band * (1 + 1e-12), "k1=" << g.k1 << ": random " << random_max << " band " << *band);
    BOOST_TEST(greedy_max <= *band * (1 + 1e-12));
    BOOST_TEST(greedy_max >= *band * (1 - g.tight), "k1=" << g.k1 << ": greedy " << greedy_max << " band " << *band);
    // The band equals the grid method's to 1e-6 (above the grid's error, header of grid_band).
    const double grid = grid_band(g.k1, g.k2, g.t_s, g.d);
    BOOST_TEST(std::abs(*band - grid) <= 1e-6 * grid, "k1=" << g.k1 << ": band " << *band << " grid " << grid);
    // Near S = 0 the map is linear with slope c = k1 - t_s k2; for |c| < 1 and a small band
    // the bound is ~ t_s d / (1 - |c|) (exact for the linear map).
    const double c = g.k1 - g.t_s * g.k2;
    if (*band < 1e-2) BOOST_TEST(std::abs(*band - g.t_s * g.d / (1 - std::abs(c))) <= 1e-3 * *band);
  }
}

BOOST_AUTO_TEST_CASE(sgn_band_closed_form_against_brute_force) {
  struct G { double k1, k2, t_s, d; };
  const G cases[] = {{-0.5, 5, 0.001, 0.1}, {-0.25, 2.5, 0.0125, 0.1}, {0.3, 1, 0.01, 0.1}, {-1e-5, 1, 0.005, 0.1}};
  for (const G& g : cases) {
    const auto band = qsm_band(ControllerType::dtsmc, g.k1, g.k2, g.t_s, g.d);
    BOOST_TEST_REQUIRE(band.has_value());
    // By hand: t_s (k2 + d) / (1 + min(k1, 0)).
    BOOST_TEST(std::abs(*band - g.t_s * (g.k2 + g.d) / (1 + std::min(g.k1, 0.0))) <= 1e-15);
    const auto [random_max, greedy_max] = brute_force(ControllerType::dtsmc, g.k1, g.k2, g.t_s, g.d);
    BOOST_TEST(random_max <= *band * (1 + 1e-12));
    BOOST_TEST(greedy_max <= *band * (1 + 1e-12));
    // For k1 < 0 the band is tight: the greedy sequence approaches its edge geometrically
    // at rate |k1| (within 1e-3 after the burn-in). For k1 >= 0 it is invariant but not
    // tight (its edge is the image of S -> 0+, which cannot be reached again), so only the
    // upper-bound property is asserted there.
    if (g.k1 < 0) {
      BOOST_TEST(greedy_max >= *band * (1 - 1e-3), "k1=" << g.k1 << ": greedy " << greedy_max << " band " << *band);
    }
  }
  BOOST_TEST(!qsm_band(ControllerType::dtsmc, -1.5, 1, 0.001, 0.1).has_value());   // |k1| >= 1
  BOOST_TEST(!qsm_band(ControllerType::dtqsmc, 1.0, 1, 0.001, 0.1).has_value());
}

BOOST_AUTO_TEST_CASE(qsm_measures_of_a_constructed_sequence) {
  Trajectory t;
  const double S[] = {5.0, -2.0, 0.5, -0.05, 0.04, -0.03, 0.2, -0.01};  // band 0.1
  for (double v : S) {
    Sample s;
    s.ctrl.S[kChPhi] = v;
    t.samples.push_back(s);
  }
  const QsmResult r = analyse_qsm(t, kChPhi, 0.1);
  BOOST_TEST_REQUIRE(r.reaching_step.has_value());
  BOOST_TEST(*r.reaching_step == 3);              // first |S| <= 0.1
  BOOST_TEST(r.max_abs_after_reaching == 0.2);
  BOOST_TEST(r.inside_fraction == 4.0 / 5.0);     // 0.2 is outside
  BOOST_TEST(r.sign_alternation_rate == 1.0);     // -,+,-,+,- after reaching
  BOOST_TEST(r.verdict == "fails");
  BOOST_TEST(analyse_qsm(t, kChPhi, 1e-3).verdict == "not reached");
  BOOST_TEST(analyse_qsm(t, kChPhi, std::nullopt).verdict == "no band");
}

// The band near Nyquist is [0.8, 1] x the Nyquist frequency: a sine at 0.7 x Nyquist puts no
// power there, one at 0.9 x Nyquist all of it (integer periods over the window, so each sits
// in one FFT bin: 1000 samples, bins 350 and 450 of the 500 below Nyquist).
BOOST_AUTO_TEST_CASE(nyquist_band_edges) {
  std::vector<double> low(1000), high(1000);
  for (int k = 0; k < 1000; ++k) {
    low[k] = std::sin(2 * M_PI * 350.0 * k / 1000.0);
    high[k] = std::sin(2 * M_PI * 450.0 * k / 1000.0);
  }
  BOOST_TEST(high_frequency_power_share(low, 0.8) < 1e-20);
  BOOST_TEST(high_frequency_power_share(high, 0.8) > 1 - 1e-12);
  // A sum with 3 parts of power at 0.7 and 1 part at 0.9 (amplitudes sqrt 3 and 1).
  std::vector<double> mix(1000);
  for (int k = 0; k < 1000; ++k) mix[k] = std::sqrt(3.0) * low[k] + high[k];
  BOOST_TEST(std::abs(high_frequency_power_share(mix, 0.8) - 0.25) < 1e-12);
  // And the analysis uses that band: a torque at 0.7 x Nyquist does not count as near it.
  Trajectory t;
  for (int k = 0; k < 1000; ++k) {
    Sample smp;
    smp.ctrl.u_cmd = InputVec(30.0, low[k], high[k], 0.0);
    smp.ctrl.u_applied = smp.ctrl.u_cmd;
    t.samples.push_back(smp);
  }
  const auto c = analyse_chattering(t, 0.01);
  BOOST_TEST(c[kTauPhi].nyquist_power_share < 1e-20);
  BOOST_TEST(c[kTauTheta].nyquist_power_share > 1 - 1e-12);
}

BOOST_AUTO_TEST_CASE(chattering_of_constructed_inputs) {
  const double t_s = 0.01;
  Trajectory t;
  for (int k = 0; k < 1000; ++k) {
    Sample s;
    s.ctrl.u_cmd = InputVec(30.0, (k % 2 ? 1.0 : -1.0), std::sin(2 * M_PI * 0.5 * k * t_s), 3.0);
    s.ctrl.u_applied = s.ctrl.u_cmd;
    s.ctrl.u_applied[kTauPsi] = 2.0;  // clamped every sample
    t.samples.push_back(s);
  }
  const auto c = analyse_chattering(t, t_s);
  // Constant thrust: nothing moves.
  BOOST_TEST(c[kUt].total_variation_per_s == 0.0);
  BOOST_TEST(c[kUt].sign_flip_rate == 0.0);
  BOOST_TEST(c[kUt].nyquist_power_share == 0.0);
  // +-1 alternation: every pair flips sign, every increment reverses, |du| = 2 per sample,
  // and all its power sits at the Nyquist frequency.
  BOOST_TEST(c[kTauPhi].sign_flip_rate == 1.0);
  BOOST_TEST(c[kTauPhi].increment_reversal_rate == 1.0);
  BOOST_TEST(std::abs(c[kTauPhi].total_variation_per_s - 2.0 * 999 / (1000 * t_s)) <= 1e-9);
  BOOST_TEST(c[kTauPhi].nyquist_power_share > 1 - 1e-12);
  // A 0.5 Hz sine sampled at 100 Hz (an integer number of periods): no power near 50 Hz.
  BOOST_TEST(c[kTauTheta].nyquist_power_share < 1e-20);
  // 5 periods have 10 extrema, each one reversal among 998 increment pairs (9 if round-off
  // makes one increment at an extremum exactly zero).
  BOOST_TEST(c[kTauTheta].increment_reversal_rate <= 10.0 / 998 + 1e-15);
  BOOST_TEST(c[kTauTheta].increment_reversal_rate >= 9.0 / 998 - 1e-15);
  BOOST_TEST(c[kTauPsi].saturation_fraction == 1.0);
  BOOST_TEST(c[kTauPhi].saturation_fraction == 0.0);
}

namespace {
// A smooth scalar test problem: dx/dt = -x + sin(3 t).
class Smooth final : public OdeSystem {
 public:
  int dim() const override { return 1; }
  void rhs(double t, const double* x, double* xdot) override { xdot[0] = -x[0] + std::sin(3 * t); }
};
}  // namespace

BOOST_AUTO_TEST_CASE(one_step_mismatch_order_on_a_smooth_problem) {
  Smooth sys;
  CvodeOptions o;
  o.rtol = 1e-13;
  o.atol = 1e-15;
  CvodeIntegrator cv(sys, o);
  std::vector<double> hs, err;
  for (double h : {1e-3, 2e-3, 4e-3, 8e-3, 1.6e-2}) {
    const double x0 = 0.7;
    double d = 0.0;
    BOOST_TEST_REQUIRE(euler_defect(sys, cv, 0.4, &x0, h, &d) == 0);
    hs.push_back(h);
    err.push_back(std::abs(d));
    // Taylor: d = h^2/2 x2 + h^3/6 x3 + O(h^4), with x1 = -x + sin 3t, x2 = -x1 + 3 cos 3t,
    // x3 = -x2 - 9 sin 3t at t = 0.4 (xk the k-th derivative); |x4|/24 ~ 0.02, so h^4
    // bounds the remainder with a wide margin (CVODE's error is ~1e-13).
    const double x1 = -x0 + std::sin(1.2), x2 = -x1 + 3 * std::cos(1.2), x3 = -x2 - 9 * std::sin(1.2);
    BOOST_TEST(std::abs(d - (0.5 * h * h * x2 + h * h * h / 6 * x3)) <= h * h * h * h);
  }
  // Forward Euler's local error is second order: slope 2 up to the h^3 term, whose
  // relative size 3.6 h (< 6 % here) bends the fit by < 0.05.
  BOOST_TEST(std::abs(fitted_order(hs, err) - 2.0) <= 0.05);
}

BOOST_AUTO_TEST_CASE(one_step_defect_of_the_plant_at_hover_climb) {
  // Zero angles, constant thrust: z'' = a exactly, so Euler misses z by h^2 a / 2 and
  // z_dot not at all (the held input keeps the acceleration constant).
  PlantParams p;
  HeldPlant plant(p, Disturbance{});
  const double a = 1.25;
  plant.hold(InputVec(p.m * (p.g + a), 0, 0, 0));
  CvodeOptions o;
  o.rtol = 1e-13;
  o.atol = 1e-15;
  CvodeIntegrator cv(plant, o);
  StateVec X = StateVec::Zero(), D;
  X[kZDot] = 0.4;
  const double h = 0.01;
  BOOST_TEST_REQUIRE(euler_defect(plant, cv, 0.0, X.data(), h, D.data()) == 0);
  BOOST_TEST(std::abs(D[kZ] - 0.5 * a * h * h) <= 1e-12);
  BOOST_TEST(std::abs(D[kZDot]) <= 1e-12);
}

// The hold-term bound and the sampled-data band of z against a hand calculation for the
// reconstructed mission (qsm.hpp): z_d a quintic 0 -> 10 m over 10 s, so
// A = 10 * (10 / sqrt 3) / 10^2 = 0.57735 m/s^2 (peak of 60 u - 180 u^2 + 120 u^3 at
// u = (3 - sqrt 3) / 6) and J = 0.1 m/s^3 from delta_z = 0.1 sin t alone (the thrust held
// over a step, the reference's jerk never acts within one). Gains (84): lambda_z = 50,
// k_z1 = -1e-5, k_z2 = 1; t_s = 5 ms, d_z = 0.1.
BOOST_AUTO_TEST_CASE(z_sampled_data_band_by_hand) {
  Scenario s;
  s.sim.t_s = 0.005;
  const HoldTermBound b = z_hold_term_bound(s);
  const double A = 10.0 / std::sqrt(3.0) / 10.0, J = 0.1;
  // Sampling every 0.1 ms misses the peak of A by at most |z_d^(4)| dt^2 / 8: below 1e-4
  // relative. J is the disturbance model's rate, exact.
  BOOST_TEST(std::abs(b.acc_max - A) <= 1e-4 * A);
  BOOST_TEST(std::abs(b.jerk_max - J) <= 1e-4 * J);
  const double eps = 0.005 * 0.005 / 2.0 * (50.0 * A + J);  // 3.6209e-4 m/s
  BOOST_TEST(std::abs(b.epsilon - eps) <= 1e-4 * eps);
  BOOST_TEST(std::abs(hold_term_epsilon(50.0, 0.005, A, J) - eps) <= 1e-15);
  // tanh with tanh S ~ S on a band of 1e-3 (relative error S^2 / 3 < 1e-6):
  // b = (t_s d + eps) / (1 - |k1| - t_s k2) = 8.6643e-4 m/s.
  const double hand = (0.005 * 0.1 + eps) / (1.0 - 1e-5 - 0.005 * 1.0);
  const auto band = sampled_data_band(ControllerType::dtqsmc, -1e-5, 1.0, 0.005, 0.1, b.epsilon);
  BOOST_TEST_REQUIRE(band.has_value());
  BOOST_TEST(std::abs(*band - hand) <= 1e-4 * hand);
  // With epsilon = 0 it is the Euler band.
  BOOST_TEST(*sampled_data_band(ControllerType::dtqsmc, -1e-5, 1.0, 0.005, 0.1, 0.0) ==
             *qsm_band(ControllerType::dtqsmc, -1e-5, 1.0, 0.005, 0.1));
}

// A second method: the climb flown on the true plant with the consistent feed-forward and
// no disturbance, so the Euler band is 0 and S_z is driven by the hold term alone. Its
// largest |S_z| must come within the sampled-data band and close to it: with no disturbance
// the bound is the peak of lambda_z |z_d_ddot| (28.87, the hold term; J = 0), and the
// O(t_s^3) remainder is below t_s lambda_z / 3 ~ 8 % of it at 5 ms (the floor 0.9 is that
// remainder below the measured value).
BOOST_AUTO_TEST_CASE(z_sampled_data_band_against_a_flight) {
  Scenario s;
  s.sim.t_s = 0.005;
  s.sim.T = 12.0;  // the climb, 0 -> 10 m over [0, 10] s
  s.sim.plant = PlantKind::hybrid;
  s.controller.feedforward = Feedforward::consistent;
  for (auto& ch : s.disturbance.ch) ch.kind = DistKind::none;
  const Trajectory t = simulate(s);
  BOOST_TEST_REQUIRE(t.status == RunStatus::ok);
  double max_s = 0.0;
  for (const Sample& k : t.samples) max_s = std::max(max_s, std::abs(k.ctrl.S[kChZ]));
  const HoldTermBound b = z_hold_term_bound(s);
  const Gains& G = s.controller.gains;
  const double band = *sampled_data_band(ControllerType::dtqsmc, G.k1[kChZ], G.k2[kChZ], 0.005, 0.0, b.epsilon);
  BOOST_TEST(max_s <= band, "max|S_z| " << max_s << " vs sampled-data band " << band);
  BOOST_TEST(max_s >= 0.9 * band, "max|S_z| " << max_s << " vs sampled-data band " << band);
}

// The falsifier (analysis/searches/falsifier.hpp) against suprema derived by hand: on the Euler plant
// the reaching law is the scalar map S(k+1) = g(S(k)) + t_s delta(k), whose largest |S(k*)|
// over |delta| <= d from S = 0 is t_s d sum_{j<W} |kappa|^j (linear part); on the true plant
// under ZOH the same sum over the 2x2 loop's impulse response. Budgets are small: the seeds
// of the initial population carry the seeded cases, and the one unseeded case is the search
// alone.
#define BOOST_TEST_MODULE falsifier
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <iomanip>
#include <stdexcept>

#include <Eigen/Core>

#include "vtolverify/analysis/linear/admissibility.hpp"
#include "vtolverify/analysis/proofs/certificate.hpp"
#include "vtolverify/analysis/searches/falsifier.hpp"
#include "vtolverify/analysis/searches/horizon_falsifier.hpp"
#include "vtolverify/analysis/measures/qsm.hpp"
#include "vtolverify/sim/simulator.hpp"

using namespace vtol;

namespace {

// t_s d sum_{j<W} |kappa|^j, kappa = k1 - t_s k2: the linearised law's supremum from rest.
double euler_sup(const Scenario& s, int c, int W) {
  const Gains& g = s.controller.gains;
  const double kappa = std::abs(g.k1[c] - s.sim.t_s * g.k2[c]);
  double sum = 0.0, p = 1.0;
  for (int j = 0; j < W; ++j, p *= kappa) sum += p;
  return s.sim.t_s * s.disturbance.ch[c].bound() * sum;
}

// d sum_{j<W} |h A^j b| for the ZOH loop: A the closed loop (admissibility.hpp, derived
// there), b = [t_s^2 / 2, t_s] (a held acceleration over one step), h = [lambda, 1].
double zoh_sup(const Scenario& s, int c, int W) {
  const Gains& g = s.controller.gains;
  const double t_s = s.sim.t_s;
  const Eigen::Matrix2d A = zoh_closed_loop(g.k1[c], g.k2[c], g.lambda[c], t_s);
  Eigen::Vector2d b(t_s * t_s / 2.0, t_s);
  double sum = 0.0;
  for (int j = 0; j < W; ++j, b = A * b) sum += std::abs(g.lambda[c] * b[0] + b[1]);
  return s.disturbance.ch[c].bound() * sum;
}

// max |S_c(k)| over k* - W <= k <= k*, by hand from the samples.
double peak(const Trajectory& t, int c, long k_star, int W) {
  double m = 0.0;
  for (long k = k_star - W; k <= k_star; ++k) m = std::max(m, std::abs(t.samples.at(static_cast<std::size_t>(k)).ctrl.S[c]));
  return m;
}

Scenario euler_scenario() {
  Scenario s;
  s.sim.plant = PlantKind::euler;
  // The consistent feed-forward makes the Euler S(k+1) obey the reaching law exactly
  // (controller.hpp), the outer loop included.
  s.controller.feedforward = Feedforward::consistent;
  return s;
}

}  // namespace

// Soundness and the seed (a). With k1 < 0, S and tanh S share their sign, so
// |g(S)| = |k1| |S| + t_s k2 |tanh S| <= |kappa| |S|: the true supremum is at most the linear
// one (above it only by round-off, 1e-15 relative: hence 1e-12). The bang-bang seed reaches
// it but for t_s k2 (S - tanh S) ~ t_s k2 S^3 / 3, relative to |kappa| S at most
// t_s k2 S^2 / (3 |kappa|): 3.3e-9 on z (|S| <= 1e-4, |kappa| = 1e-3), 4e-10 on theta
// (|S| <= 2.5e-4): hence 1 - 1e-8. That is tight enough to tell seed (a) from the ZOH seed
// (c), whose signs first differ at j = 21 on phi, theta, psi (a loss of 7.9e-7 relative on
// the Euler plant). k* = W + 16 = 64: from rest
// S is 0 before the window (round-off aside) on every channel. Unthresholded trials spend the
// budget exactly.
BOOST_AUTO_TEST_CASE(euler_plant_reaches_the_hand_supremum_and_never_exceeds_it) {
  const Scenario s = euler_scenario();
  FalsifierOptions o;
  o.budget = 30;
  o.trials = 1;
  for (int c = 0; c < kChannelCount; ++c) {
    const FalsifierResult r = falsify(s, c, o);
    const double sup = euler_sup(s, c, o.window);
    BOOST_TEST(r.target_k == 64, kChannelNames[c]);
    BOOST_TEST(r.witness_band_search <= sup * (1.0 + 1e-12), kChannelNames[c]);
    BOOST_TEST(r.witness_band_search >= sup * (1.0 - 1e-8), kChannelNames[c]);
    // The Euler plant takes no integrator: the confirmation is the same flight.
    BOOST_TEST(r.witness_band == r.witness_band_search, kChannelNames[c]);
    BOOST_TEST(r.trials.at(0).simulations == o.budget, kChannelNames[c]);
    BOOST_TEST(!r.trials.at(0).simulations_to_falsify.has_value());
    BOOST_TEST(r.falsification_rate == 0.0);
  }
}

// The search alone: all random, a uniform point of [-1, 1]^48 gives S(k*) with standard
// deviation t_s d (sum kappa^2j / 3)^(1/2) = 0.67 t_s d against the supremum 2.02 t_s d, so
// the best of the 15 initial points is near 0.66 of it; 1500 flights of CMA-ES climb above
// 0.98 (0.993 measured), what the random start alone does not reach.
BOOST_AUTO_TEST_CASE(the_unseeded_search_climbs_toward_the_supremum) {
  const Scenario s = euler_scenario();
  FalsifierOptions o;
  o.trials = 1;
  o.seeded = false;
  const FalsifierResult r = falsify(s, kChPhi, o);
  const double sup = euler_sup(s, kChPhi, o.window);
  BOOST_TEST(r.witness_band_search >= 0.98 * sup);
  BOOST_TEST(r.witness_band_search <= sup * (1.0 + 1e-12));
}

// On the true plant (CVODE) at 1 ms the sampled-data loop is the ZOH 2x2 loop; the witness is
// its supremum d sum |h A^j b| but for the outer loop's coupling and tanh (1.4e-6 relative
// measured; 1e-4 allowed), and it is above the Euler band (qsm_band): the paper's band fails
// on the true plant by a quarter on phi, theta, psi.
BOOST_AUTO_TEST_CASE(true_plant_witness_is_the_zoh_supremum_and_breaks_the_euler_band) {
  Scenario s;
  FalsifierOptions o;
  o.budget = 30;
  o.trials = 1;
  // k* = W + 16, before the x, y moves: the outer loop is idle and the channels are the
  // linear ZOH loop. (At the default k*, where the moves tilt the vehicle most, phi reaches
  // 2.6e-4 > 2.53e-4: the coupling the linear supremum does not hold.)
  o.target_t = (o.window + 16) * s.sim.t_s;
  for (int c : {kChPhi, kChTheta, kChPsi}) {
    const FalsifierResult r = falsify(s, c, o);
    const double sup = zoh_sup(s, c, o.window);
    BOOST_TEST(std::abs(r.witness_band / sup - 1.0) < 1e-4, kChannelNames[c] << ": " << r.witness_band << " vs " << sup);
    const Gains& g = s.controller.gains;
    const double band = *qsm_band(s.controller.type, g.k1[c], g.k2[c], s.sim.t_s, s.disturbance.ch[c].bound());
    BOOST_TEST(r.witness_band > 1.2 * band, kChannelNames[c]);
  }
}

// (84) at 5 ms on phi: the ZOH loop's characteristic polynomial is z^2 + 0.40625 z - 0.64375
// (by hand from admissibility.hpp's A: c = -0.525, t_s lambda = 0.5), with the root
// (-0.40625 - sqrt(0.40625^2 + 4 * 0.64375)) / 2 = -1.0308: unstable. The alternating seed
// excites that mode, so every trial falsifies the Euler band at once, and searches on to
// its budget; with a stop_at band below what the seed reaches it stops there instead.
BOOST_AUTO_TEST_CASE(phi_at_5_ms_unstable_under_zoh_is_falsified_in_every_trial) {
  Scenario s;
  s.sim.t_s = 0.005;
  const Gains& g = s.controller.gains;
  BOOST_TEST(spectral_radius(zoh_closed_loop(g.k1[kChPhi], g.k2[kChPhi], g.lambda[kChPhi], 0.005)) > 1.03);
  FalsifierOptions o;
  o.budget = 60;
  o.trials = 3;
  o.threshold = qsm_band(s.controller.type, g.k1[kChPhi], g.k2[kChPhi], 0.005, s.disturbance.ch[kChPhi].bound());
  const FalsifierResult r = falsify(s, kChPhi, o);
  BOOST_TEST(r.falsification_rate == 1.0);
  BOOST_TEST_REQUIRE(r.median_simulations_to_falsify.has_value());
  BOOST_TEST(*r.median_simulations_to_falsify <= 6.0);  // within the six seeds
  for (const FalsifierTrial& t : r.trials) {
    BOOST_TEST_REQUIRE(t.simulations_to_falsify.has_value());
    BOOST_TEST(t.simulations == o.budget);  // not stopped at the claim: the whole budget searched
  }
  BOOST_TEST(r.witness_band > *o.threshold);  // confirmed on CVODE
  o.stop_at = o.threshold;  // now stopped at the first flight above it
  const FalsifierResult stopped = falsify(s, kChPhi, o);
  for (const FalsifierTrial& t : stopped.trials) {
    BOOST_TEST_REQUIRE(t.simulations_to_falsify.has_value());
    BOOST_TEST(t.simulations == *t.simulations_to_falsify);
  }
  for (std::size_t i = 0; i < r.trials.size(); ++i) {
    BOOST_TEST(r.trials[i].best >= stopped.trials[i].best);  // searching on finds no less
  }
}

// Replay and admissibility: simulate(replay) is the witness flight; the table holds values
// within [-d, d] in the window of channel c and zeros everywhere else.
BOOST_AUTO_TEST_CASE(the_replay_reproduces_the_witness_and_the_signal_is_admissible) {
  Scenario s;
  s.sim.t_s = 0.002;
  FalsifierOptions o;
  o.budget = 40;
  o.trials = 2;
  o.window = 20;
  o.target_t = 0.072;  // k* = 36 = W + 16: a short replay (the rule for k* is tested below)
  const FalsifierResult r = falsify(s, kChTheta, o);
  const Trajectory t = simulate(r.replay);
  BOOST_TEST_REQUIRE(t.status == RunStatus::ok);
  BOOST_TEST(static_cast<long>(t.samples.size()) == r.target_k + 1);
  BOOST_TEST((r.replay.sim.integrator == IntegratorKind::cvode));
  BOOST_TEST(std::abs(peak(t, kChTheta, r.target_k, o.window) / r.witness_flown - 1.0) <= 1e-12);
  // The lower end is the flown value less the ladder's error bar, which is small but not 0
  // (CVODE at 1e-12 against 1e-14: measured 1e-10 of S at most, about 1e-6 relative).
  BOOST_TEST(r.witness_band == r.witness_flown - r.witness_error);
  BOOST_TEST(r.witness_error <= 1e-5 * r.witness_flown);
  // The error bar is the difference to the same flight at tolerances 100 times tighter,
  // flown here.
  Scenario fine = r.replay;
  fine.solver.rtol = r.replay.solver.rtol / 100.0, fine.solver.atol = r.replay.solver.atol / 100.0;
  const double w_fine = peak(simulate(fine), kChTheta, r.target_k, o.window);
  BOOST_TEST(r.witness_error == std::abs(r.witness_flown - w_fine));
  BOOST_TEST(r.witness_error > 0.0);
  BOOST_TEST(r.target_k == o.window + 16);

  const double d = s.disturbance.ch[kChTheta].bound();
  BOOST_TEST_REQUIRE(static_cast<long>(r.witness.rows.size()) == r.target_k);
  BOOST_TEST(r.witness.t_s == s.sim.t_s);
  int nonzero = 0;
  for (long k = 0; k < r.target_k; ++k) {
    for (int c = 0; c < kChannelCount; ++c) {
      const double v = r.witness.at(k, c);
      const bool in_window = c == kChTheta && k >= r.target_k - o.window;
      if (!in_window) BOOST_TEST(v == 0.0, "k=" << k << " c=" << c);
      BOOST_TEST(std::abs(v) <= d);
      nonzero += v != 0.0;
    }
  }
  BOOST_TEST(nonzero > 0);
  for (int c = 0; c < kChannelCount; ++c) {
    BOOST_TEST((r.replay.disturbance.ch[c].kind == DistKind::table));
    BOOST_TEST(r.replay.disturbance.ch[c].bound() == s.disturbance.ch[c].bound());
  }
}

BOOST_AUTO_TEST_CASE(target_time_and_bad_input) {
  Scenario s;
  FalsifierOptions o;
  o.target_t = 0.5;
  BOOST_TEST(falsifier_target_k(s, kChPhi, o) == 500);  // 0.5 s / 1 ms
  auto refused = [&](const Scenario& sc, int c, const FalsifierOptions& op) {
    try {
      falsify(sc, c, op);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what()).find("falsifier: ") == 0;
    }
    return false;
  };
  FalsifierOptions small;
  small.budget = 20;
  small.trials = 1;
  BOOST_TEST(refused(s, kChannelCount, small));
  Scenario calm = s;
  calm.disturbance.ch[kChPsi] = ChannelDisturbance{};
  BOOST_TEST(refused(calm, kChPsi, small));
  FalsifierOptions tiny = small;
  tiny.budget = 5;  // below the population of 15
  BOOST_TEST(refused(s, kChPhi, tiny));
  FalsifierOptions early = small;
  early.target_t = 0.01;  // k* = 10 < W = 48
  BOOST_TEST(refused(s, kChPhi, early));
  FalsifierOptions late = small;
  late.target_t = 60.0;  // beyond T = 50 s
  BOOST_TEST(refused(s, kChPhi, late));
}

// k* is where the calm flight loads the channel most over the whole flight: for phi and
// theta at (86), 1 ms, during the x and y moves (which start at 13 s), not in the first
// seconds; |S(k*)| is the calm flight's largest (computed here from its samples).
BOOST_AUTO_TEST_CASE(k_star_is_the_calm_flights_worst_sample_over_the_whole_flight) {
  Scenario s;
  apply_gain_preset(s, "paper86");
  s.sim.integrator = IntegratorKind::rk4;  // the rule does not depend on it; RK4 is fast
  const Trajectory calm = falsifier_calm_flight(s);
  BOOST_REQUIRE(calm.status == RunStatus::ok);
  for (int c : {kChPhi, kChTheta}) {
    double peak_S = 0.0;
    for (const Sample& m : calm.samples) peak_S = std::max(peak_S, std::abs(m.ctrl.S[c]));
    const long k = falsifier_target_k(s, c, FalsifierOptions{});
    BOOST_TEST_CONTEXT(kChannelNames[c] << " k* = " << k) {
      BOOST_TEST(static_cast<double>(k) * s.sim.t_s > 13.0);
      BOOST_TEST(std::abs(calm.samples.at(static_cast<std::size_t>(k)).ctrl.S[c]) >= peak_S * (1.0 - 1e-6));
    }
  }
}

// The warm start (z at 1 ms, as printed). k*: with the printed feed-forward S_z follows the
// reference's acceleration, whose two peaks of equal size are at tau = (3 -+ sqrt 3) / 6 of
// the 10 s climb, i.e. t = 2.1132 s and 7.8868 s, k = 2113 or 7887, and likewise in every
// later z segment of the mission (the law sees them one sample late: 2 allowed; which one is
// the argmax over the whole flight is decided by the last bits). Starting the search's
// flights at k* - W - 16 from the calm flight's state changes only the last bits of the
// mission's time (t - t_start formed from shifted operands): J agrees to 1e-9 relative
// (2.7e-13 measured), while each flight costs 65 samples instead of k* + 2.
BOOST_AUTO_TEST_CASE(the_warm_start_flies_the_same_signal_to_the_same_peak) {
  Scenario s;
  s.sim.T = 10.0;  // the climb: k* at one of its two peaks
  FalsifierOptions o;
  o.population = 6;
  o.budget = 8;  // the cold flights fly the whole k* + 1 samples
  o.trials = 1;
  const FalsifierResult warm = falsify(s, kChZ, o);
  o.warm_start = false;
  const FalsifierResult cold = falsify(s, kChZ, o);
  bool at_a_peak = false;  // of any z segment of the mission, by the closed form above
  for (const Segment& g : s.mission.axes[2].segments) {
    for (double tau : {(3.0 - std::sqrt(3.0)) / 6.0, (3.0 + std::sqrt(3.0)) / 6.0}) {
      const double k = (g.t_start + tau * (g.t_end - g.t_start)) / s.sim.t_s;
      at_a_peak = at_a_peak || std::abs(static_cast<double>(warm.target_k) - k) <= 2.0;
    }
  }
  BOOST_TEST(at_a_peak, warm.target_k);
  BOOST_TEST(warm.target_k == cold.target_k);
  BOOST_TEST(std::abs(warm.trials.at(0).best / cold.trials.at(0).best - 1.0) < 1e-9);
  BOOST_TEST(std::abs(warm.witness_band_search / cold.witness_band_search - 1.0) < 1e-9);
  BOOST_TEST(std::abs(warm.witness_band / cold.witness_band - 1.0) < 1e-9);
  // Both confirmations fly from t = 0: the replay is as long as the flight from rest.
  BOOST_TEST(static_cast<long>(simulate(warm.replay).samples.size()) == warm.target_k + 1);
}

// A flight that fails is a falsification even without a threshold, and ends its trial at
// once: with a divergence limit of 1 nm the z error of the climb (z_d = 1e-4 m at 0.1 s)
// stops every flight as diverged before k* = 100.
BOOST_AUTO_TEST_CASE(a_failed_flight_falsifies_and_ends_the_trial) {
  Scenario s;
  s.sim.divergence_limit = 1e-9;
  FalsifierOptions o;
  o.budget = 20;
  o.trials = 2;
  o.target_t = 0.1;
  const FalsifierResult r = falsify(s, kChPhi, o);
  BOOST_TEST(r.falsification_rate == 1.0);
  for (const FalsifierTrial& t : r.trials) {
    BOOST_TEST(t.flight_failed);
    BOOST_TEST(t.simulations == 1);
    BOOST_TEST(t.simulations_to_falsify.value_or(0) == 1);
    BOOST_TEST(std::isfinite(t.best));
  }
  BOOST_TEST((r.witness_status == RunStatus::diverged));
  BOOST_TEST(std::isfinite(r.witness_band));
}

// flight_ratio (certificate.hpp) against bounds and samples set by hand: the ratios are
// quotients of exactly representable numbers, so they are compared to 1e-15 relative (one
// division's rounding). Each certified channel's bounds hold at t_k < until where its status
// is "certified up to T_cert" and at t_k <= until where it is "certified"; the outer loop's to
// the latest until of the channels reading it.
BOOST_AUTO_TEST_CASE(flight_ratio_takes_every_bound_at_the_samples_it_covers) {
  Scenario s;  // feed-forward as printed: the enclosure's predicted quantities are not measured
  Certificate cert;
  ChannelCertificate z;
  z.channel = kChZ;
  z.status = "certified up to T_cert";
  z.band = 2.0, z.e_bound = 1.0, z.torque_bound = 10.0, z.until = 0.2, z.reads_outer_loop = true;
  cert.channels.push_back(z);
  Trajectory tr;
  const double S[] = {1.0, 1.5, 3.0}, e[] = {0.25, 0.5, 0.0}, u[] = {6.0, 6.0, 6.0};
  for (int k = 0; k < 3; ++k) {
    Sample m;
    m.k = k;
    m.t = 0.1 * k;
    m.ctrl.S[kChZ] = -S[k];
    m.X[kZ] = 10.0 + e[k];
    m.ref[2].pos = 10.0;
    m.ctrl.u_cmd[kUt] = u[k];
    tr.samples.push_back(m);
  }
  FlightRatio r = flight_ratio(cert, tr, s);  // t = 0.2 excluded: max(1.5 / 2, 0.5 / 1, 6 / 10)
  BOOST_CHECK_CLOSE_FRACTION(r.ratio, 0.75, 1e-15);
  BOOST_CHECK_EQUAL(r.bound, "|S_z|");
  BOOST_CHECK_CLOSE_FRACTION(r.t, 0.1, 1e-15);
  BOOST_CHECK(!r.leaves());
  cert.channels[0].status = "certified";  // now t = 0.2 counts: 3 / 2
  r = flight_ratio(cert, tr, s);
  BOOST_CHECK_CLOSE_FRACTION(r.ratio, 1.5, 1e-15);
  BOOST_CHECK(r.leaves() && !r.failed);
  cert.channels[0].band = 4.0;  // 3 / 4, still above the torque's 6 / 10
  r = flight_ratio(cert, tr, s);
  BOOST_CHECK_CLOSE_FRACTION(r.ratio, 0.75, 1e-15);
  cert.channels[0].band = 8.0;
  r = flight_ratio(cert, tr, s);
  BOOST_CHECK_CLOSE_FRACTION(r.ratio, 0.6, 1e-15);
  BOOST_CHECK_EQUAL(r.bound, "|u_t|");
  // The outer loop: |e_x| = 0.3 m against 0.1 m (the enclosure is read to T_cert > 0).
  cert.T_cert = 0.2;
  cert.outer.e = {1.0, 0.1};
  cert.outer.r = cert.outer.r_dot = cert.outer.d2 = {1.0, 1.0};
  tr.samples[1].X[kX] = 0.3;
  r = flight_ratio(cert, tr, s);
  BOOST_CHECK_CLOSE_FRACTION(r.ratio, 3.0, 1e-15);
  BOOST_CHECK_EQUAL(r.bound, "|e_x|");
  tr.samples[1].X[kX] = 0.0;  // and the y axis against e[0] = 1 m: 2.5 m
  tr.samples[1].X[kY] = 2.5;
  r = flight_ratio(cert, tr, s);
  BOOST_CHECK_CLOSE_FRACTION(r.ratio, 2.5, 1e-15);
  BOOST_CHECK_EQUAL(r.bound, "|e_y|");
  tr.samples[1].X[kY] = 0.0;
  // A flight that fails leaves the certificate when the first sample it did not reach is
  // covered: with t_s = 0.1 s and samples k = 0, 1 that is t = 0.2 s, inside t_k <= 0.2 (the
  // status "certified") but not inside t_k < 0.2.
  s.sim.t_s = 0.1;
  tr.samples.pop_back();
  tr.status = RunStatus::diverged;
  r = flight_ratio(cert, tr, s);
  BOOST_CHECK(r.failed && r.leaves());
  cert.channels[0].status = "certified up to T_cert";
  BOOST_CHECK(!flight_ratio(cert, tr, s).failed);
  cert.channels[0].until = 0.3;
  BOOST_CHECK(flight_ratio(cert, tr, s).failed);
  tr.status = RunStatus::solver_failure;  // numerical, not the flight's
  BOOST_CHECK(!flight_ratio(cert, tr, s).failed);
  tr.status = RunStatus::interrupted;  // a stop request is not a result
  BOOST_CHECK(!flight_ratio(cert, tr, s).failed);
}

namespace {

// (86), 1 ms, consistent feed-forward, 2 s: every channel certified (test_certificate).
Scenario short_paper86() {
  Scenario s;
  apply_gain_preset(s, "paper86");
  s.sim.t_s = 0.001;
  s.sim.T = 2.0;
  s.controller.feedforward = Feedforward::consistent;
  return s;
}

HorizonFalsifierOptions small_search() {
  HorizonFalsifierOptions o;
  o.trials = 1;
  o.budget = 40;
  o.threads = 2;
  return o;
}

}  // namespace

// The horizon falsifier on a right proof and on wrong ones. On the certificate itself no
// flight may leave a bound: its witness's lower end is at most 1 and nothing is a
// contradiction. A proof that claims 0.7 of theta's band is wrong: the ZOH linear optimum
// seeded on every channel reaches 1 / 1.23 of the true band (bench_certify, tightness), so
// above 0.7 of it, and the falsifier must report the contradiction from its seeds. The same
// for the outer loop: an enclosure of half the x error the seeded flights reach.
BOOST_AUTO_TEST_CASE(the_horizon_falsifier_keeps_a_right_certificate_and_catches_wrong_ones) {
  const Scenario s = short_paper86();
  const Certificate cert = certify(s, {kChZ, kChPhi, kChTheta, kChPsi});
  for (const ChannelCertificate& cc : cert.channels) BOOST_REQUIRE(cc.band);
  const HorizonFalsifierResult right = falsify_horizon(s, cert, small_search());
  BOOST_TEST_MESSAGE("right certificate: ratio " << std::setprecision(17) << right.witness.ratio << " (" << right.witness.bound << "), lower end "
                                                 << right.witness_low);
  BOOST_CHECK(!right.contradiction);
  BOOST_CHECK_LE(right.witness_low, 1.0);
  BOOST_CHECK_EQUAL(right.falsification_rate, 0.0);
  BOOST_CHECK_CLOSE_FRACTION(right.horizon, 2.0, 1e-15);
  BOOST_CHECK_EQUAL(right.trials.at(0).simulations, 40);  // nothing stops a search of a right proof early

  Certificate wrong = cert;
  wrong.channels[kChTheta].band = 0.7 * *cert.channels[kChTheta].band;  // and what a logged S is held to
  wrong.channels[kChTheta].logged_band = wrong.channels[kChTheta].band;
  const HorizonFalsifierResult caught = falsify_horizon(s, wrong, small_search());
  BOOST_TEST_MESSAGE("theta's band at 0.7: ratio " << caught.witness.ratio << " (" << caught.witness.bound << ")");
  BOOST_CHECK(caught.contradiction);
  BOOST_CHECK_EQUAL(caught.falsification_rate, 1.0);
  BOOST_CHECK_EQUAL(caught.witness.bound, "|S_theta|");
  BOOST_CHECK_LT(caught.trials.at(0).simulations, 40);  // it stops at the first flight out of the proof

  Certificate narrow = cert;
  const double reached = measure_outer_envelope(simulate(right.replay), right.replay).e[1];
  narrow.outer.e[1] = 0.5 * reached;
  narrow.outer_logged->e[1] = 0.5 * reached;
  const HorizonFalsifierResult outer = falsify_horizon(s, narrow, small_search());
  BOOST_TEST_MESSAGE("e_x's enclosure at half the witness's: ratio " << outer.witness.ratio << " (" << outer.witness.bound << ")");
  BOOST_CHECK(outer.contradiction);

  // A stated bound of 0 that a flight exceeds: an infinite ratio, still a contradiction.
  Certificate zero = cert;
  zero.channels[kChZ].band = zero.channels[kChZ].logged_band = 0.0;
  const HorizonFalsifierResult inf = falsify_horizon(s, zero, small_search());
  BOOST_CHECK(std::isinf(inf.witness_low));
  BOOST_CHECK(inf.contradiction);
}

// The witness: admissible on every channel over the whole horizon (|delta_c| <= d_c, one row
// per sample), flown again by its replay to the same ratio bit for bit (the same scenario and
// CVODE settings), and the outer-excursion objective measured against the nominal flight.
BOOST_AUTO_TEST_CASE(the_horizon_witness_is_admissible_and_replays) {
  const Scenario s = short_paper86();
  const Certificate cert = certify(s, {kChZ, kChPhi, kChTheta, kChPsi});
  HorizonFalsifierOptions o = small_search();
  o.objective = HorizonObjective::outer_excursion;
  const HorizonFalsifierResult r = falsify_horizon(s, cert, o);
  // One row per sample flown: t_k <= T (simulate logs t_k < T, so the flight runs to T + t_s).
  BOOST_REQUIRE_EQUAL(static_cast<long>(r.signal.rows.size()), s.sample_count() + 1);
  BOOST_CHECK_CLOSE_FRACTION(r.replay.sim.T, s.sim.T + s.sim.t_s, 1e-15);
  const DistVec d = s.disturbance.bounds();
  std::array<double, 4> reached{};
  for (const auto& row : r.signal.rows) {
    for (int c = 0; c < kChannelCount; ++c) {
      BOOST_REQUIRE_LE(std::abs(row[c]), d[c]);
      reached[c] = std::max(reached[c], std::abs(row[c]));
    }
  }
  // Scaled by d_c, not below it: the windows' seeds are at +-1, so every channel reaches d_c.
  for (int c = 0; c < kChannelCount; ++c) BOOST_CHECK_EQUAL(reached[c], d[c]);
  for (int c = 0; c < kChannelCount; ++c) {
    BOOST_CHECK(r.replay.disturbance.ch[c].kind == DistKind::table);
    BOOST_CHECK_EQUAL(r.replay.disturbance.ch[c].amplitude, d[c]);
  }
  const Trajectory again = simulate(r.replay);
  BOOST_CHECK_EQUAL(flight_ratio(cert, again, r.replay).ratio, r.witness.ratio);
  BOOST_CHECK_GT(r.outer_to_nominal, 1.0);  // the search's best beats the nominal flight's own outer loop
  BOOST_CHECK_GE(r.best_search, 1.0);
}

// Each refusal names its problem.
BOOST_AUTO_TEST_CASE(the_horizon_falsifier_refuses_bad_input) {
  const Scenario s = short_paper86();
  auto refuses = [](auto f, const std::string& what) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      BOOST_CHECK_MESSAGE(std::string(e.what()).find(what) != std::string::npos, e.what());
      return;
    }
    BOOST_ERROR("no refusal: " << what);
  };
  Certificate none = certify(s, {kChPsi});
  none.channels[0].band.reset();
  refuses([&] { falsify_horizon(s, none, small_search()); }, "certifies no channel");
  const Certificate cert = certify(s, {kChPsi});
  HorizonFalsifierOptions o = small_search();
  o.budget = 3;
  refuses([&] { falsify_horizon(s, cert, o); }, "the budget (3) is below the population");
  o = small_search();
  o.window = 0;
  refuses([&] { falsify_horizon(s, cert, o); }, "window must be at least 1");
  o = small_search();
  o.trials = 0;
  refuses([&] { falsify_horizon(s, cert, o); }, "trials and threads must be at least 1");
  Scenario calm = s;
  for (ChannelDisturbance& c : calm.disturbance.ch) c.amplitude = 0.0;
  refuses([&] { falsify_horizon(calm, cert, small_search()); }, "every disturbance bound d_c is 0");
  Certificate rest = cert;
  rest.nominal_outer = OuterEnvelope{};
  o = small_search();
  o.objective = HorizonObjective::outer_excursion;
  refuses([&] { falsify_horizon(s, rest, o); }, "outer loop is at rest");
}

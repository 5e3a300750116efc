// The online analyses (analysis/measures/online.hpp) against the whole-trajectory ones they replace:
// compute_metrics, analyse_qsm, analyse_chattering; vector lanes against one lane; the
// power share's filter against the FFT. Built with -mavx2 -mfma -ffp-contract=off.
#define BOOST_TEST_MODULE online
#include <boost/test/unit_test.hpp>

#include <bit>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdint>
#include <iostream>
#include <numbers>
#include <random>

#include "analysis/measures/online.hpp"
#include "online_lanes.hpp"
#include "vtolverify/analysis/measures/chattering.hpp"
#include "vtolverify/analysis/measures/metrics.hpp"
#include "vtolverify/analysis/measures/qsm.hpp"
#include "vtolverify/sim/simulator.hpp"

using namespace vtol;

namespace {

LaneSample<double> lane_sample(const Sample& k) {
  LaneSample<double> s{};
  s.t = k.t;
  for (int i = 0; i < kStateDim; ++i) s.X[i] = k.X[i];
  for (int a = 0; a < 3; ++a) s.ref_pos[a] = k.ref[a].pos;
  for (int a = 0; a < 3; ++a) s.att_d[a] = k.ctrl.att_d[a];
  for (int c = 0; c < kChannelCount; ++c) s.S[c] = k.ctrl.S[c];
  for (int i = 0; i < kInputDim; ++i) {
    s.u_cmd[i] = k.ctrl.u_cmd[i];
    s.u_applied[i] = k.ctrl.u_applied[i];
  }
  return s;
}

template <int Order = kShareFilterOrder>
FlightStats online(const Trajectory& t, const FlightSetup& setup) {
  FlightAccumulator<double, Order> acc(std::span<const FlightSetup>(&setup, 1));
  for (const Sample& k : t.samples) acc.sample(true, lane_sample(k));
  return acc.result(0);
}

// The share of one signal through the accumulator (the signal as u_t, all else zero).
template <int Order = kShareFilterOrder>
double online_share(const std::vector<double>& x) {
  const FlightSetup setup{{}, 0.001};
  FlightAccumulator<double, Order> acc(std::span<const FlightSetup>(&setup, 1));
  LaneSample<double> s{};
  for (double v : x) {
    s.u_cmd[kUt] = s.u_applied[kUt] = v;
    acc.sample(true, s);
  }
  return acc.result(0).input[kUt].nyquist_power_share;
}

FlightSetup setup_of(const Scenario& s) {
  FlightSetup f;
  f.t_s = s.sim.t_s;
  const DistVec d = s.disturbance.bounds();
  for (int ch = 0; ch < kChannelCount; ++ch)
    f.band[ch] = qsm_band(s.controller.type, s.controller.gains.k1[ch], s.controller.gains.k2[ch], s.sim.t_s, d[ch]);
  return f;
}

Scenario paper_at(double t_s) {
  Scenario s;  // the embedded scenario: the paper's mission and disturbance, gains (84)
  s.sim.t_s = t_s;
  return s;
}

std::vector<LaneSample<double>> lane_samples(const Trajectory& t, std::size_t n) {
  std::vector<LaneSample<double>> out;
  for (std::size_t k = 0; k < n && k < t.samples.size(); ++k) out.push_back(lane_sample(t.samples[k]));
  return out;
}

Trajectory truncated(Trajectory t, std::size_t n) {
  if (t.samples.size() > n) t.samples.resize(n);
  return t;
}

// Every field against compute_metrics, analyse_qsm and analyse_chattering, which run the
// same accumulator over the stored samples (online.hpp's analyse_stored): exact equality
// checks this file's hand-off of a Sample against the library's, and the power share, the
// high-pass's estimate here, against the FFT's. The sums themselves are held to hand values
// in test_metrics and test_analyses.
void check_against_trajectory(const Trajectory& t, const FlightSetup& setup, double share_tol) {
  const FlightStats o = online(t, setup);
  const Metrics m = compute_metrics(t);
  BOOST_TEST(o.samples == m.samples);
  for (int j = 0; j < kTrackedCount; ++j) {
    BOOST_TEST(o.fitness[j].has_value() == m.fitness[j].has_value(), kTrackedNames[j]);
    if (o.fitness[j] && m.fitness[j]) BOOST_TEST(*o.fitness[j] == *m.fitness[j], kTrackedNames[j]);
    BOOST_TEST(o.max_abs_error[j] == m.max_abs_error[j], kTrackedNames[j]);
  }
  BOOST_TEST(o.fitness_average.has_value() == m.fitness_average.has_value());
  if (o.fitness_average && m.fitness_average) BOOST_TEST(*o.fitness_average == *m.fitness_average);
  for (int ch = 0; ch < kChannelCount; ++ch) {
    const QsmResult q = analyse_qsm(t, ch, setup.band[ch]);
    const FlightStats::Qsm& p = o.qsm[ch];
    BOOST_TEST(std::string(to_string(p.verdict)) == q.verdict, kChannelNames[ch]);
    BOOST_TEST(p.reaching_step.has_value() == q.reaching_step.has_value(), kChannelNames[ch]);
    if (p.reaching_step && q.reaching_step) BOOST_TEST(*p.reaching_step == *q.reaching_step, kChannelNames[ch]);
    BOOST_TEST(p.max_abs_after_reaching == q.max_abs_after_reaching, kChannelNames[ch]);
    BOOST_TEST(p.inside_fraction == q.inside_fraction, kChannelNames[ch]);
  }
  const auto c = analyse_chattering(t, setup.t_s);
  for (int i = 0; i < kInputDim; ++i) {
    BOOST_TEST_MESSAGE("n " << t.samples.size() << " " << kInputNames[i] << " share online "
                            << o.input[i].nyquist_power_share << " FFT " << c[i].nyquist_power_share);
    BOOST_TEST(o.input[i].saturation_fraction == c[i].saturation_fraction, kInputNames[i]);
    BOOST_TEST(o.input[i].total_variation_per_s == c[i].total_variation_per_s, kInputNames[i]);
    BOOST_TEST(std::abs(o.input[i].nyquist_power_share - c[i].nyquist_power_share) <= share_tol,
               kInputNames[i] << ": online " << o.input[i].nyquist_power_share << " FFT " << c[i].nyquist_power_share);
  }
}

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
bool same_bits(const std::optional<double>& a, const std::optional<double>& b) {
  return a.has_value() == b.has_value() && (!a || same_bits(*a, *b));
}

// |H(e^{jw})|^2 of a cascade, evaluated from its coefficients.
double gain2(const std::vector<Biquad>& f, double w) {
  const std::complex<double> z1 = std::polar(1.0, -w), z2 = z1 * z1;
  double g = 1.0;
  for (const Biquad& b : f) g *= std::norm((b.b0 + b.b1 * z1 + b.b2 * z2) / (1.0 + b.a1 * z1 + b.a2 * z2));
  return g;
}

}  // namespace

// The design against the Butterworth magnitude in closed form, |H|^2 = 1 / (1 + (Omega_c /
// Omega)^(2N)) with Omega = tan(w / 2): the coefficients evaluated on the unit circle must
// give it to round-off (1e-12 relative: a few operations per section).
BOOST_AUTO_TEST_CASE(high_pass_design_against_closed_form) {
  for (int order : {2, 8, 12}) {
    const auto f = butterworth_high_pass(order, 0.8);
    BOOST_TEST(f.size() == static_cast<std::size_t>(order / 2));
    const double Wc = std::tan(0.4 * std::numbers::pi);
    for (double r : {0.1, 0.5, 0.7, 0.8, 0.9, 0.99}) {
      const double W = std::tan(0.5 * std::numbers::pi * r);
      const double expect = 1.0 / (1.0 + std::pow(Wc / W, 2.0 * order));
      BOOST_TEST(gain2(f, std::numbers::pi * r) == expect, boost::test_tools::tolerance(1e-12));
    }
    BOOST_TEST(gain2(f, std::numbers::pi) == 1.0, boost::test_tools::tolerance(1e-12));
    for (const Biquad& b : f) BOOST_TEST(b.b0 + b.b1 + b.b2 == 0.0);  // an exact zero at DC
  }
  BOOST_CHECK_THROW(butterworth_high_pass(3, 0.8), std::invalid_argument);
  BOOST_CHECK_THROW(butterworth_high_pass(8, 1.0), std::invalid_argument);
}

// Signals whose share is known, against the FFT (high_frequency_power_share). Measured
// |online - FFT| (order 12, n = 8192 and 8191): white noise 1.1e-3, tone at 0.5 f_N 2.8e-5
// (its switch-on at k = 0; the FFT of the periodic tone gives 0 to 7e-6), tone at 0.95 f_N
// 9.3e-5, step + noise 3.5e-4; tones either side of the edge, at 0.75 and 0.85 f_N (shares
// 0 and 1), 3.2e-3 and 1.0e-3 (the filter's transition band). Tolerances: 2 to 3 times those.
BOOST_AUTO_TEST_CASE(share_against_fft_on_known_signals) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  for (std::size_t n : {std::size_t{8192}, std::size_t{8191}}) {  // even and odd: the Nyquist bin
    std::vector<double> white(n), tone5(n), tone95(n), step(n), tone75(n), tone85(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double kd = static_cast<double>(k);
      white[k] = 3.0 + g(rng);
      tone5[k] = std::sin(0.5 * std::numbers::pi * kd + 0.3);
      tone95[k] = std::sin(0.95 * std::numbers::pi * kd + 0.3);
      tone75[k] = std::sin(0.75 * std::numbers::pi * kd + 0.3);
      tone85[k] = std::sin(0.85 * std::numbers::pi * kd + 0.3);
      step[k] = (k >= n / 3 ? 1.0 : 0.0) + 0.3 * g(rng);
    }
    for (const auto* x : {&white, &tone5, &tone95, &step, &tone75, &tone85})
      BOOST_TEST_MESSAGE("n " << n << " online " << online_share(*x) << " FFT " << high_frequency_power_share(*x, 0.8)
                              << " diff " << online_share(*x) - high_frequency_power_share(*x, 0.8));
    // White noise: 0.2 of its power in the top fifth; the estimate's scatter over 4096 bins
    // of exponentially distributed power is ~0.2 sqrt(1/819) = 0.007, so 0.02 is 3 sigma.
    BOOST_TEST(std::abs(online_share(white) - 0.2) <= 0.02);
    BOOST_TEST(std::abs(online_share(white) - high_frequency_power_share(white, 0.8)) <= 3e-3);
    BOOST_TEST(online_share(tone5) <= 1e-4);
    BOOST_TEST(high_frequency_power_share(tone5, 0.8) <= 1e-4);
    BOOST_TEST(online_share(tone95) >= 0.999);
    BOOST_TEST(std::abs(online_share(tone95) - high_frequency_power_share(tone95, 0.8)) <= 3e-4);
    BOOST_TEST(online_share(tone75) <= 1e-2);
    BOOST_TEST(online_share(tone85) >= 1.0 - 3e-3);
    // Step at n/3 (variance 2/9) + noise of variance 0.09: the step's power below 0.8 f_N but
    // ~1 / n of it, so 0.2 * 0.09 / (0.09 + 2/9) = 0.0577; scatter as above, 3e-3.
    BOOST_TEST(std::abs(online_share(step) - 0.2 * 0.09 / (0.09 + 2.0 / 9.0)) <= 3e-3);
    BOOST_TEST(std::abs(online_share(step) - high_frequency_power_share(step, 0.8)) <= 1.5e-3);
  }
}

// Real flights: the embedded scenario, gains (84), at 1, 5 and 10 ms. Measured largest
// |online - FFT| over the four inputs: 1.0e-5 (1 ms, tau_theta, share 3.7e-5), 1.6e-5
// (5 ms), 2.5e-3 (10 ms, tau_theta, share 0.867: power near 0.8 f_N, on the filter's
// transition). The 10-ms flight is a saturated limit cycle, unstable under the hold, whose
// spectrum near 0.8 f_N moves with the last bits of the flown arithmetic (9.7e-4 with the C
// library's sin and cos, 2.5e-3 with model/elementary.hpp's). Tolerance 5e-3.
BOOST_AUTO_TEST_CASE(share_against_fft_on_flights) {
  for (double t_s : {0.001, 0.005, 0.01}) {
    const Trajectory t = simulate(paper_at(t_s));
    BOOST_TEST_REQUIRE(t.status == RunStatus::ok);
    const FlightStats o = online(t, setup_of(paper_at(t_s)));
    const auto c = analyse_chattering(t, t_s);
    for (int i = 0; i < kInputDim; ++i) {
      const double diff = std::abs(o.input[i].nyquist_power_share - c[i].nyquist_power_share);
      BOOST_TEST_MESSAGE("t_s " << t_s << " " << kInputNames[i] << " online " << o.input[i].nyquist_power_share
                                << " FFT " << c[i].nyquist_power_share << " diff " << diff);
      BOOST_TEST(diff <= 5e-3, "t_s " << t_s << " " << kInputNames[i]);
    }
  }
}

// Every field against the trajectory analyses on: the paper's flight at 5 ms (its bands),
// a flight with the torques saturated, a failed (diverged, short) flight, and set-ups with
// no band on some channels and a band no sample reaches.
BOOST_AUTO_TEST_CASE(every_field_against_the_trajectory_analyses) {
  const Scenario paper = paper_at(0.005);
  const Trajectory t = simulate(paper);
  check_against_trajectory(t, setup_of(paper), 2.5e-3);

  Scenario sat = paper_at(0.01);
  sat.controller.saturation.tau_max = 0.5;  // N*m
  const Trajectory ts = simulate(sat);
  BOOST_TEST_REQUIRE(analyse_chattering(ts, 0.01)[kTauPhi].saturation_fraction > 0.1);
  check_against_trajectory(ts, setup_of(sat), 2.5e-3);  // measured 1.2e-3 (shares 0.3)

  Scenario failing = paper_at(0.005);
  failing.sim.divergence_limit = 1e-3;  // m
  const Trajectory tf = simulate(failing);
  BOOST_TEST_REQUIRE(tf.status != RunStatus::ok);
  BOOST_TEST_REQUIRE(tf.samples.size() < static_cast<std::size_t>(failing.sample_count()));
  BOOST_TEST_MESSAGE("failing flight: " << tf.samples.size() << " samples, " << tf.message);
  // 22 samples: the FFT has 11 bins, the filter a ring-up of a few samples; measured
  // difference 0.021 (tau_theta, tau_psi), tolerance 0.05.
  check_against_trajectory(tf, setup_of(failing), 0.05);

  // Started off the reference (S(0) != 0), with a band of 1e-30 on phi that no sample meets
  // and no band on z.
  Scenario off = paper_at(0.005);
  off.initial_state[kZ] = -0.5;     // m
  off.initial_state[kPhi] = 0.05;   // rad
  const Trajectory to = simulate(off);
  FlightSetup odd = setup_of(off);
  odd.band[kChZ] = std::nullopt;
  odd.band[kChPhi] = 1e-30;
  BOOST_TEST_REQUIRE(analyse_qsm(to, kChPhi, odd.band[kChPhi]).verdict == "not reached");
  check_against_trajectory(to, odd, 2.5e-3);
  // Flights of 1 to 5 samples: every field but the share exact, the share 0 under 4 samples
  // as the FFT's; at 4 and 5 samples (2 bins) the two measures differ by up to 0.22
  // (measured), so the share is only held to [0, 1] there.
  for (std::size_t n : {1, 2, 3}) check_against_trajectory(truncated(t, n), setup_of(paper), 0.0);
  for (std::size_t n : {4, 5}) check_against_trajectory(truncated(t, n), setup_of(paper), 1.0);
}

// Four different flights in the four AVX2 lanes, ended at different k (the mask), each
// lane's result against the one-lane (double) accumulator over the same samples: bit for
// bit, since every operation is lane-wise and neither file contracts to FMA.
BOOST_AUTO_TEST_CASE(avx2_lanes_equal_one_lane_bit_for_bit) {
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) {
    BOOST_TEST_MESSAGE("no AVX2+FMA on this CPU: skipped");
    return;
  }
  Scenario sat = paper_at(0.01);
  sat.controller.saturation.tau_max = 0.5;
  Scenario failing = paper_at(0.005);
  failing.sim.divergence_limit = 1e-3;
  const Scenario sc[test::kLanes] = {paper_at(0.005), paper_at(0.01), sat, failing};
  const std::size_t ends[test::kLanes] = {10000, 3001, 4500, 100000};  // the failing one ends by itself
  std::array<std::vector<LaneSample<double>>, test::kLanes> flights;
  std::array<FlightSetup, test::kLanes> setup;
  for (std::size_t l = 0; l < test::kLanes; ++l) {
    flights[l] = lane_samples(simulate(sc[l]), ends[l]);
    setup[l] = setup_of(sc[l]);
  }
  setup[1].band[kChTheta] = std::nullopt;
  setup[2].band[kChPsi] = 1e-30;
  const auto lanes = test::accumulate_avx2(flights, setup);
  for (std::size_t l = 0; l < test::kLanes; ++l) {
    FlightAccumulator<double> one(std::span<const FlightSetup>(&setup[l], 1));
    for (const auto& k : flights[l]) one.sample(true, k);
    const FlightStats a = one.result(0), b = lanes[l];
    BOOST_TEST(a.samples == b.samples);
    BOOST_TEST(b.samples == static_cast<long>(flights[l].size()));
    for (int j = 0; j < kTrackedCount; ++j) {
      BOOST_TEST(same_bits(a.fitness[j], b.fitness[j]), "lane " << l << " " << kTrackedNames[j]);
      BOOST_TEST(same_bits(a.max_abs_error[j], b.max_abs_error[j]), "lane " << l << " " << kTrackedNames[j]);
    }
    BOOST_TEST(same_bits(a.fitness_average, b.fitness_average));
    for (int ch = 0; ch < kChannelCount; ++ch) {
      BOOST_TEST((a.qsm[ch].verdict == b.qsm[ch].verdict), "lane " << l << " " << kChannelNames[ch]);
      BOOST_TEST((a.qsm[ch].reaching_step == b.qsm[ch].reaching_step), "lane " << l << " " << kChannelNames[ch]);
      BOOST_TEST(same_bits(a.qsm[ch].max_abs_after_reaching, b.qsm[ch].max_abs_after_reaching));
      BOOST_TEST(same_bits(a.qsm[ch].inside_fraction, b.qsm[ch].inside_fraction));
    }
    for (int i = 0; i < kInputDim; ++i) {
      BOOST_TEST(same_bits(a.input[i].saturation_fraction, b.input[i].saturation_fraction), "lane " << l);
      BOOST_TEST(same_bits(a.input[i].total_variation_per_s, b.input[i].total_variation_per_s), "lane " << l);
      BOOST_TEST(same_bits(a.input[i].nyquist_power_share, b.input[i].nyquist_power_share), "lane " << l);
    }
  }
  // The lanes are not all alike (else the check above proves little).
  BOOST_TEST(lanes[0].samples != lanes[3].samples);
  BOOST_TEST(lanes[2].input[kTauPhi].saturation_fraction > 0.0);
}

BOOST_AUTO_TEST_CASE(bad_setup_is_refused) {
  FlightSetup s;
  BOOST_CHECK_THROW(FlightAccumulator<double>(std::span<const FlightSetup>(&s, 1)), std::invalid_argument);
  s.t_s = 0.01;
  BOOST_CHECK_THROW(FlightAccumulator<double>(std::span<const FlightSetup>(&s, 0)), std::invalid_argument);
}

// The cost of the accumulator alone (printed, not asserted): ns per sample per lane over a
// recorded flight, one lane (double) and four (AVX2); and for scale the whole-trajectory
// analyses it replaces (compute_metrics, analyse_qsm per channel, analyse_chattering).
BOOST_AUTO_TEST_CASE(cost_per_sample) {
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) {
    BOOST_TEST_MESSAGE("no AVX2+FMA on this CPU: skipped");
    return;
  }
  const Scenario sc = paper_at(0.005);
  const Trajectory t = simulate(sc);
  const auto flight = lane_samples(t, 10000);
  const FlightSetup setup = setup_of(sc);
  const int reps = 40;
  double sink = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < reps; ++r) {
    FlightAccumulator<double> acc(std::span<const FlightSetup>(&setup, 1));
    for (std::size_t k = 0; k < flight.size(); ++k) acc.sample(true, flight[k % test::kRing]);
    sink += acc.result(0).input[kTauPhi].nyquist_power_share;
  }
  const double ns1 = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
                     (reps * static_cast<double>(flight.size()));
  const double ns4 = test::ns_per_lane_sample_avx2(flight, setup, reps);
  const auto t1 = std::chrono::steady_clock::now();
  for (int r = 0; r < reps; ++r) {
    sink += compute_metrics(t).fitness[kTrZ].value_or(0.0);
    for (int ch = 0; ch < kChannelCount; ++ch) sink += analyse_qsm(t, ch, setup.band[ch]).inside_fraction;
    sink += analyse_chattering(t, sc.sim.t_s)[kTauPhi].nyquist_power_share;
  }
  const double ns_whole = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t1).count() /
                          (reps * static_cast<double>(t.samples.size()));
  std::cout << "FlightAccumulator: " << ns1 << " ns per sample (double), " << ns4
            << " ns per sample per lane (AVX2, 4 lanes); the trajectory analyses " << ns_whole
            << " ns per sample (check " << sink << ")\n";
  BOOST_TEST(ns4 > 0.0);
}

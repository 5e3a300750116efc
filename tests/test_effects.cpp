// Beyond the paper's single case: ARKODE in the sampled-data loop, the disturbance models
// of Assumption 1, timing effects, sensor effects and the counter-based generator.
#define BOOST_TEST_MODULE effects
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <utility>
#include <vector>

#include "vtolverify/model/rng.hpp"
#include "vtolverify/sim/simulator.hpp"

using namespace vtol;

namespace {

double max_position_diff(const Trajectory& a, const Trajectory& b) {
  double worst = 0.0;
  const std::size_t n = std::min(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < n; ++k) {
    for (int i : {kX, kY, kZ}) worst = std::max(worst, std::abs(a.samples[k].X[i] - b.samples[k].X[i]));
  }
  return worst;
}

bool bit_identical(const Trajectory& a, const Trajectory& b) {
  if (a.samples.size() != b.samples.size()) return false;
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    const Sample &x = a.samples[k], &y = b.samples[k];
    if (std::memcmp(x.X.data(), y.X.data(), sizeof(double) * kStateDim) != 0) return false;
    if (std::memcmp(x.ctrl.u_applied.data(), y.ctrl.u_applied.data(), sizeof(double) * kInputDim) != 0) return false;
    if (x.t != y.t) return false;
  }
  return std::memcmp(a.final_state.data(), b.final_state.data(), sizeof(double) * kStateDim) == 0;
}

}  // namespace

// The ARKODE path (one RK4 step per sample) against a tight CVODE reference over the
// paper's 50-s flight at 1 ms. CVODE at rtol = atol = 1e-14 is itself ~2.5e-11 m from
// converged (its error scales with the tolerance: 2.5e-9 at 1e-12, README); the measured
// difference is 2.3e-11 m: bound 1e-10. (docs/benchmark.md reports this difference for
// every integrator and sample time.)
BOOST_AUTO_TEST_CASE(arkode_agrees_with_tight_cvode) {
  Scenario ref;
  ref.solver.rtol = ref.solver.atol = 1e-14;
  Scenario ark;
  ark.sim.integrator = IntegratorKind::arkode;
  const Trajectory a = simulate(ark), r = simulate(ref);
  BOOST_TEST_REQUIRE(a.status == RunStatus::ok);
  BOOST_TEST_REQUIRE(r.status == RunStatus::ok);
  BOOST_TEST_REQUIRE(a.samples.size() == 50000u);
  const double d = max_position_diff(a, r);
  BOOST_TEST_MESSAGE("ARKODE rk4x1 vs CVODE 1e-14: " << d << " m");
  BOOST_TEST(d <= 1e-10);
  BOOST_TEST(a.solver.rhs_evals == 4 * 50000);
}

// Timing effects switched off reproduce the plain hybrid run bit for bit, whatever the
// seed; and the comparison would see a delay of a microsecond.
BOOST_AUTO_TEST_CASE(zero_delay_and_jitter_reproduce_the_plain_run) {
  Scenario plain;
  plain.sim.T = 5.0;
  plain.sim.integrator = IntegratorKind::arkode;
  Scenario zero = plain;
  zero.timing = TimingEffects{0.0, 0.0, 0.0};
  zero.seed = 123456789;  // no random effect is active, so the seed must not matter
  const Trajectory a = simulate(plain), b = simulate(zero);
  BOOST_TEST(bit_identical(a, b));
  Scenario delayed = plain;
  delayed.timing.delay = 1e-3;  // 1 us at t_s = 1 ms
  BOOST_TEST(!bit_identical(a, simulate(delayed)));
}

// A computation delay integrates each interval in two segments. CVODE and ARKODE must
// agree on it (two methods, the same segments). At t_s = 2 ms, where the loops of (84)
// are stable under ZOH (at 5 ms they are not, and 1e-12-level differences grow to 1e-6 m).
BOOST_AUTO_TEST_CASE(delay_is_integrated_alike_by_cvode_and_arkode) {
  Scenario s;
  s.sim.T = 10.0;
  s.sim.t_s = 0.002;
  s.timing.delay = 0.5;
  Scenario a = s;
  a.sim.integrator = IntegratorKind::arkode;
  const Trajectory tc = simulate(s), ta = simulate(a);
  BOOST_TEST_REQUIRE(tc.status == RunStatus::ok);
  BOOST_TEST_REQUIRE(ta.status == RunStatus::ok);
  // 2 segments per interval: ARKODE takes exactly two RK4 steps (8 evaluations) each.
  BOOST_TEST(ta.solver.steps == 2 * 5000);
  // RK4 over half-intervals of 1 ms against CVODE at its default 1e-12 tolerances:
  // measured 1.5e-10 m; bound 1e-9.
  BOOST_TEST_MESSAGE("delay: CVODE vs ARKODE " << max_position_diff(tc, ta) << " m");
  BOOST_TEST(max_position_diff(tc, ta) <= 1e-9);
  // The delay changes the flight (by far more than that bound).
  Scenario nodelay = a;
  nodelay.timing.delay = 0.0;
  BOOST_TEST(max_position_diff(simulate(nodelay), ta) > 1e-6);
}

// Jitter moves every sampling instant within +-jitter t_s of k t_s (k = 0 exact), never
// out of order; the controller still believes k t_s.
BOOST_AUTO_TEST_CASE(jitter_stays_within_its_bound) {
  Scenario s;
  s.sim.T = 2.0;
  s.sim.integrator = IntegratorKind::arkode;
  s.timing.jitter = 0.2;
  s.seed = 42;
  const Trajectory t = simulate(s);
  BOOST_TEST_REQUIRE(t.status == RunStatus::ok);
  double worst = 0.0;
  long moved = 0;
  for (const Sample& smp : t.samples) {
    const double nominal = static_cast<double>(smp.k) * s.sim.t_s;
    worst = std::max(worst, std::abs(smp.t - nominal));
    moved += smp.t != nominal;
  }
  BOOST_TEST(t.samples.front().t == 0.0);
  // The controller is told k t_s: the logged reference is the mission at k t_s exactly (it
  // moves by up to 2e-6 m over a jitter of 0.2 ms), and S_z is formed with it from the state
  // measured at the actual instant (no sensor effect: the logged state).
  const double lam_z = s.controller.gains.lambda[kChZ];
  double s_err = 0.0;
  long ref_mismatch = 0;
  for (const Sample& smp : t.samples) {
    const auto want = s.mission.at(static_cast<double>(smp.k) * s.sim.t_s);
    for (int a = 0; a < 3; ++a) ref_mismatch += smp.ref[a].pos != want[a].pos || smp.ref[a].vel != want[a].vel;
    s_err = std::max(s_err, std::abs(smp.ctrl.S[kChZ] - (lam_z * (smp.X[kZ] - want[2].pos) + (smp.X[kZDot] - want[2].vel))));
  }
  BOOST_TEST_MESSAGE("jitter: S_z deviation " << s_err);
  BOOST_TEST(ref_mismatch == 0);
  BOOST_TEST(s_err <= 1e-13);  // measured 0 (the same sums); a few ulps of lambda_z * 10 m allowed
  // The instants themselves: j_k = jitter t_s (2 u_k - 1), u_k the run's uniform draw k of
  // the jitter stream (rng.hpp), as the scenario documents.
  const CounterRng rng(s.seed);
  double inst_err = 0.0;
  for (const Sample& smp : t.samples) {
    if (smp.k == 0) continue;
    const double j = 0.2 * s.sim.t_s * (2.0 * rng.uniform(Stream::jitter, static_cast<std::uint64_t>(smp.k)) - 1.0);
    inst_err = std::max(inst_err, std::abs(smp.t - (static_cast<double>(smp.k) * s.sim.t_s + j)));
  }
  BOOST_TEST_MESSAGE("jitter: instant deviation " << inst_err);
  BOOST_TEST(inst_err <= 1e-15);  // measured 0; t <= 2 s: ulp(2) = 4.4e-16 per addition
  BOOST_TEST(worst <= 0.2 * s.sim.t_s * (1 + 1e-12));
  BOOST_TEST(worst >= 0.15 * s.sim.t_s);  // 2000 uniform draws reach near the edge
  BOOST_TEST(moved >= 1990);
}

// Dropped samples: the held input is the previous one, exactly; their share matches the
// probability within 5 binomial standard deviations (p = 0.3, n = 4000: sd 0.0072).
BOOST_AUTO_TEST_CASE(dropped_samples_keep_the_previous_input) {
  Scenario s;
  s.sim.T = 4.0;
  s.sim.integrator = IntegratorKind::arkode;
  s.timing.drop_probability = 0.3;
  s.seed = 7;
  const Trajectory t = simulate(s);
  long drops = 0;
  for (std::size_t k = 0; k < t.samples.size(); ++k) {
    if (!t.samples[k].dropped) continue;
    ++drops;
    const InputVec prev = k == 0 ? InputVec::Zero() : t.samples[k - 1].ctrl.u_applied;
    BOOST_TEST((t.samples[k].ctrl.u_applied.array() == prev.array()).all());
  }
  BOOST_TEST(drops == t.dropped);
  const double share = static_cast<double>(drops) / static_cast<double>(t.samples.size());
  BOOST_TEST(std::abs(share - 0.3) <= 5 * std::sqrt(0.3 * 0.7 / 4000.0));
}

// Every random model stays within its bound d: the multi-sine's amplitudes sum to d (so
// |delta| <= d for all t, checked on a dense grid for many seeds), its frequencies lie in
// [0, bandwidth]; the worst-case model is exactly +-d.
BOOST_AUTO_TEST_CASE(disturbance_models_never_exceed_their_bound) {
  const double d = 0.12, bandwidth = 4.0;
  double peak = 0.0;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    Disturbance dist;
    for (auto& c : dist.ch) c = ChannelDisturbance{DistKind::random, d, bandwidth};
    dist.realise(seed);
    for (const auto& c : dist.ch) {
      double sum = 0.0;
      for (int i = 0; i < ChannelDisturbance::kComponents; ++i) {
        BOOST_TEST(c.a[i] > 0.0);
        BOOST_TEST(c.w[i] >= 0.0);
        BOOST_TEST(c.w[i] <= bandwidth);
        sum += c.a[i];
      }
      BOOST_TEST(std::abs(sum - d) <= 1e-15);
    }
    for (int k = 0; k <= 20000; ++k) {
      const DistVec v = dist.at(k * 0.005);
      peak = std::max(peak, v.cwiseAbs().maxCoeff());
    }
    // Different channels draw different components.
    BOOST_TEST(dist.ch[0].w[0] != dist.ch[1].w[0]);
  }
  BOOST_TEST(peak <= d * (1 + 1e-14));
  BOOST_TEST(peak >= 0.5 * d);  // and the model really uses its range
  ChannelDisturbance w{DistKind::worst, -d, 1.0};
  w.held_sign = -1.0;
  BOOST_TEST(w.value(3.0) == -d);
  BOOST_TEST(w.bound() == d);
}

// The worst-case model drives S to the band edge on the Euler design model. With the
// consistent feed-forward S(k+1) = g(S(k)) + t_s delta(k) exactly there, and delta =
// d sgn(g(S)) makes |S(k+1)| = |g(|S(k)|)| + t_s d. For k1 < 0, |g(S)| = |k1| S + t_s k2 tanh S
// for S > 0, increasing and contracting, so |S(k)| converges to the fixed point
//   S* = |k1| S* + t_s k2 tanh S* + t_s d
// (the band edge), the sign alternating. S* is found here by iterating that scalar equation.
// The sinusoids and random models of the same bound stay inside [-S*, S*].
BOOST_AUTO_TEST_CASE(worst_case_drives_s_to_the_band_edge_on_the_euler_model) {
  Scenario base;
  base.sim.plant = PlantKind::euler;
  base.sim.T = 20.0;
  base.controller.feedforward = Feedforward::consistent;
  const Disturbance paper = Disturbance::paper();
  const Gains& G = base.controller.gains;
  const double t_s = base.sim.t_s;
  std::array<double, kChannelCount> edge{};
  for (int c = 0; c < kChannelCount; ++c) {
    BOOST_TEST_REQUIRE(G.k1[c] < 0.0);
    double S = 0.0;
    for (int it = 0; it < 200; ++it) {
      S = -G.k1[c] * S + t_s * G.k2[c] * std::tanh(S) + t_s * paper.ch[c].amplitude;
    }
    edge[c] = S;  // z 1.001e-4, phi 2.020e-4, theta 2.449e-4, psi 1.217e-4; contracts at ~0.5 per step
  }
  // Smallest and largest |S_c| over the second half of the flight.
  auto run = [&](DistKind kind, std::uint64_t seed) {
    Scenario s = base;
    s.seed = seed;
    for (int c = 0; c < kChannelCount; ++c) {
      ChannelDisturbance& ch = s.disturbance.ch[c];
      if (kind == DistKind::random) ch = ChannelDisturbance{DistKind::random, paper.ch[c].amplitude, 5.0};
      if (kind == DistKind::worst) ch = ChannelDisturbance{DistKind::worst, paper.ch[c].amplitude, 1.0};
    }
    const Trajectory t = simulate(s);
    BOOST_TEST_REQUIRE(t.status == RunStatus::ok);
    std::array<std::pair<double, double>, kChannelCount> m;
    for (int c = 0; c < kChannelCount; ++c) {
      m[c] = {1e300, 0.0};
      for (std::size_t k = t.samples.size() / 2; k < t.samples.size(); ++k) {
        const double a = std::abs(t.samples[k].ctrl.S[c]);
        m[c] = {std::min(m[c].first, a), std::max(m[c].second, a)};
      }
    }
    return m;
  };
  // S is lambda e + e_dot with |e| <= 10 m: each evaluation carries lambda ulp(10 m) ~
  // 2e-13 of round-off, against S* >= 1e-4. Measured: the worst case's |S| stays within
  // 4.4e-10 (relative, z; phi to psi 4.4e-13) of S*, both ways; bound 2e-9.
  const auto worst = run(DistKind::worst, 0);
  for (int c = 0; c < kChannelCount; ++c) {
    const double lo = (worst[c].first - edge[c]) / edge[c], hi = (worst[c].second - edge[c]) / edge[c];
    BOOST_TEST_MESSAGE(kChannelNames[c] << ": S* = " << edge[c] << ", |S| in S* (1 + [" << lo << ", " << hi << "])");
    BOOST_TEST(std::abs(lo) <= 2e-9, "channel " << kChannelNames[c] << " min |S| " << worst[c].first << " vs " << edge[c]);
    BOOST_TEST(std::abs(hi) <= 2e-9, "channel " << kChannelNames[c] << " max |S| " << worst[c].second << " vs " << edge[c]);
  }
  std::vector<std::array<std::pair<double, double>, kChannelCount>> others = {run(DistKind::sine, 0)};
  for (std::uint64_t seed : {1, 2, 3}) others.push_back(run(DistKind::random, seed));
  for (const auto& o : others) {
    for (int c = 0; c < kChannelCount; ++c) BOOST_TEST(o[c].second <= edge[c] * (1 + 2e-9), "channel " << kChannelNames[c]);
  }
}

// Sensor noise reaches the controller and is a function of the seed alone.
BOOST_AUTO_TEST_CASE(sensor_noise_is_seeded) {
  Scenario s;
  s.sim.T = 2.0;
  s.sim.integrator = IntegratorKind::arkode;
  s.sensor.noise_std = {1e-3, 1e-4, 1e-3, 1e-3};
  s.seed = 5;
  const Trajectory a = simulate(s), b = simulate(s);
  BOOST_TEST(bit_identical(a, b));
  Scenario other = s;
  other.seed = 6;
  BOOST_TEST(!bit_identical(a, simulate(other)));
  Scenario clean = s;
  clean.sensor = SensorEffects{};
  BOOST_TEST(!bit_identical(a, simulate(clean)));
}

namespace {

// What the controller's logged outputs imply about the state it measured, as residuals
// against the same quantities computed from the true (logged) state, per sample:
//   0: S_z - [lambda_z (z - z_d) + (z_dot - z_d_dot)]                = lambda_z n_z + n_z_dot
//   1: phi_d - [lambda_y1 (y - y_d) + lambda_y2 (y_dot - y_d_dot)]    = lambda_y1 n_y + lambda_y2 n_y_dot
//   2: theta_d - [-lambda_x1 (x - x_d) - lambda_x2 (x_dot - x_d_dot)] = -lambda_x1 n_x - lambda_x2 n_x_dot
//   3..5: S_c - [lambda_c (angle - angle_d) + (rate - angle_d_dot)]     = lambda_c n_angle + n_rate
// with the logged (measured) phi_d, theta_d and their rates in 3..5, so that 3..5 see only
// the attitude and rate groups' errors, 0..2 only the position and velocity groups'.
std::array<double, 6> residuals(const Sample& smp, const Gains& G) {
  const StateVec& X = smp.X;
  const auto& r = smp.ref;
  const ControlOutput& o = smp.ctrl;
  std::array<double, 6> v{};
  v[0] = o.S[kChZ] - (G.lambda[kChZ] * (X[kZ] - r[2].pos) + (X[kZDot] - r[2].vel));
  v[1] = o.att_d[0] - (G.lambda_y1 * (X[kY] - r[1].pos) + G.lambda_y2 * (X[kYDot] - r[1].vel));
  v[2] = o.att_d[1] - (-G.lambda_x1 * (X[kX] - r[0].pos) - G.lambda_x2 * (X[kXDot] - r[0].vel));
  const int angle[3] = {kPhi, kTheta, kPsi}, rate[3] = {kPhiDot, kThetaDot, kPsiDot};
  for (int j = 0; j < 3; ++j) {
    v[3 + j] = o.S[kChPhi + j] - (G.lambda[kChPhi + j] * (X[angle[j]] - o.att_d[j]) + (X[rate[j]] - o.att_d_dot[j]));
  }
  return v;
}

}  // namespace

// Sensor noise acts on its own group with its configured standard deviation. One group at a
// time is noisy (position 1e-6 m, attitude 2e-6 rad, velocity 1e-5 m/s, rate 3e-5 rad/s:
// small enough that the loop stays far from saturation); the residuals above then have the
// standard deviations
//   position: lambda_z s, lambda_y1 s, lambda_x1 s, 0, 0, 0
//   attitude: 0, 0, 0, lambda_phi s, lambda_theta s, lambda_psi s
//   velocity: s, lambda_y2 s, lambda_x2 s, 0, 0, 0
//   rate:     0, 0, 0, s, s, s
// The sample standard deviation of n = 5000 Gaussian values has a relative standard error
// 1/sqrt(2n) = 1 %: bound 5 % (5 standard errors; measured within 2.9 %). The zero
// residuals measured exactly 0 (the test forms the same sums as the controller); the bound
// 1e-13 allows the ulps of lambda * 10 m (1.8e-13 / 2) a different contraction would cost,
// and is far below every noisy residual (>= 1e-9).
BOOST_AUTO_TEST_CASE(sensor_noise_has_its_size_on_its_group_only) {
  const std::array<double, 4> sigma = {1e-6, 2e-6, 1e-5, 3e-5};
  for (int g = 0; g < 4; ++g) {
    Scenario s;
    s.sim.plant = PlantKind::euler;
    s.sim.T = 5.0;
    s.seed = 17 + static_cast<std::uint64_t>(g);
    s.sensor.noise_std[g] = sigma[g];
    const Gains& G = s.controller.gains;
    const double sg = sigma[g];
    std::array<double, 6> want{};
    if (g == 0) want = {G.lambda[kChZ] * sg, G.lambda_y1 * sg, G.lambda_x1 * sg, 0, 0, 0};
    if (g == 1) want = {0, 0, 0, G.lambda[kChPhi] * sg, G.lambda[kChTheta] * sg, G.lambda[kChPsi] * sg};
    if (g == 2) want = {sg, G.lambda_y2 * sg, G.lambda_x2 * sg, 0, 0, 0};
    if (g == 3) want = {0, 0, 0, sg, sg, sg};
    const Trajectory t = simulate(s);
    BOOST_TEST_REQUIRE(t.status == RunStatus::ok);
    BOOST_TEST_REQUIRE(t.samples.size() == 5000u);
    std::array<double, 6> sum{}, sum2{}, peak{};
    for (const Sample& smp : t.samples) {
      const auto v = residuals(smp, G);
      for (int j = 0; j < 6; ++j) {
        sum[j] += v[j];
        sum2[j] += v[j] * v[j];
        peak[j] = std::max(peak[j], std::abs(v[j]));
      }
    }
    const double n = static_cast<double>(t.samples.size());
    for (int j = 0; j < 6; ++j) {
      const double sd = std::sqrt(sum2[j] / n - (sum[j] / n) * (sum[j] / n));
      if (want[j] == 0.0) {
        BOOST_TEST_MESSAGE(kSensorGroups[g] << " noise: zero residual " << j << " peak " << peak[j]);
        BOOST_TEST(peak[j] <= 1e-13, kSensorGroups[g] << " noise: residual " << j << " peak " << peak[j]);
      } else {
        BOOST_TEST_MESSAGE(kSensorGroups[g] << " noise: residual " << j << " sd / expected - 1 = " << sd / want[j] - 1);
        BOOST_TEST(std::abs(sd / want[j] - 1.0) <= 0.05, kSensorGroups[g] << " noise: residual " << j << " sd " << sd
                                                                          << " expected " << want[j]);
      }
    }
  }
}

// Quantisation: the controller measures q round(x / q) (after the noise, here none). With a
// position quantum of 1 um the residuals are exactly lambda_z (q round(z / q) - z) and the
// outer loop's lambda_y1 (q round(y / q) - y), -lambda_x1 (q round(x / q) - x), to the
// round-off of the subtraction (measured 1.7e-16; bound 1e-15, while truncation instead of
// rounding would move them by up to lambda q = 5e-5).
BOOST_AUTO_TEST_CASE(quantisation_rounds_to_the_nearest_step) {
  Scenario s;
  s.sim.plant = PlantKind::euler;
  s.sim.T = 20.0;
  const double q = 1e-6;
  s.sensor.quantum[0] = q;
  const Gains& G = s.controller.gains;
  const Trajectory t = simulate(s);
  BOOST_TEST_REQUIRE(t.status == RunStatus::ok);
  auto quantised = [q](double v) { return q * std::round(v / q); };
  double worst = 0.0;
  long moved = 0;
  for (const Sample& smp : t.samples) {
    const auto v = residuals(smp, G);
    const StateVec& X = smp.X;
    worst = std::max({worst, std::abs(v[0] - G.lambda[kChZ] * (quantised(X[kZ]) - X[kZ])),
                      std::abs(v[1] - G.lambda_y1 * (quantised(X[kY]) - X[kY])),
                      std::abs(v[2] + G.lambda_x1 * (quantised(X[kX]) - X[kX])), std::abs(v[3]), std::abs(v[4]),
                      std::abs(v[5])});
    moved += quantised(X[kZ]) != X[kZ];
  }
  BOOST_TEST_MESSAGE("quantisation: worst deviation " << worst);
  BOOST_TEST(worst <= 1e-15);
  BOOST_TEST(moved >= static_cast<long>(t.samples.size()) - 10);  // the quantum acts nearly everywhere
}

// The generator's moments: uniform mean 1/2 and variance 1/12, normal mean 0 and variance
// 1, over 1e5 draws (standard errors 9e-4, 3e-3, 4.5e-3): bounds at about 5 standard errors.
BOOST_AUTO_TEST_CASE(counter_rng_moments_and_streams) {
  const CounterRng rng(99);
  const int n = 100000;
  double su = 0, su2 = 0, sn = 0, sn2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform(Stream::jitter, static_cast<std::uint64_t>(i));
    BOOST_TEST_REQUIRE(u >= 0.0);
    BOOST_TEST_REQUIRE(u < 1.0);
    su += u;
    su2 += u * u;
    const double z = rng.normal(Stream::noise, static_cast<std::uint64_t>(i));
    sn += z;
    sn2 += z * z;
  }
  const double mu = su / n, vu = su2 / n - mu * mu, mz = sn / n, vz = sn2 / n - mz * mz;
  BOOST_TEST(std::abs(mu - 0.5) < 5e-3);
  BOOST_TEST(std::abs(vu - 1.0 / 12.0) < 2e-3);
  BOOST_TEST(std::abs(mz) < 0.016);
  BOOST_TEST(std::abs(vz - 1.0) < 0.025);
  BOOST_TEST(rng.bits(Stream::jitter, 3) != rng.bits(Stream::drop, 3));
  BOOST_TEST(CounterRng(1).bits(Stream::jitter, 3) != CounterRng(2).bits(Stream::jitter, 3));
  BOOST_TEST(run_seed(1, 0) != run_seed(1, 1));
}

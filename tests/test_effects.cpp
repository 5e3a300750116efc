// Beyond the paper's single case: ARKODE in the sampled-data loop, the disturbance models
// of Assumption 1, timing effects, sensor effects and the counter-based generator.
#define BOOST_TEST_MODULE effects
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <cstring>

#include "vtolverify/analysis/qsm.hpp"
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

// The accuracy goal: the ARKODE path within 1e-8 m of a tight CVODE reference
// over the paper's 50-s flight at 1 ms. CVODE at rtol = atol = 1e-14 is itself ~2.5e-11 m
// from converged (its error scales with the tolerance: 2.5e-9 at 1e-12, README); the
// measured ARKODE difference is 2.3e-11 m.
BOOST_AUTO_TEST_CASE(arkode_meets_1e8_m_against_tight_cvode) {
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
  BOOST_TEST(d <= 1e-8);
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
  // RK4 over half-intervals of 1 ms: local error ~1e-13 m, so the two agree far inside
  // the 1e-8 m accuracy goal; bound 1e-8.
  BOOST_TEST(max_position_diff(tc, ta) <= 1e-8);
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

// The worst-case model is the worst for the reaching law on the Euler design model: with
// the consistent feed-forward, S(k+1) = g(S(k)) + t_s delta(k) exactly there, so choosing
// delta = d sgn(g(S)) maximises |S(k+1)| at every step. Its max |S| after reaching must
// be at least that of the sinusoid and of random models with the same bound, and still
// within the theoretical band (Assumption 1 holds).
BOOST_AUTO_TEST_CASE(worst_case_is_worst_for_the_reaching_law_on_the_euler_model) {
  Scenario base;
  base.sim.plant = PlantKind::euler;
  base.sim.T = 20.0;
  base.controller.feedforward = Feedforward::consistent;
  const Disturbance paper = Disturbance::paper();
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
    std::array<double, kChannelCount> m{};
    for (int c = 0; c < kChannelCount; ++c) {
      const auto band = qsm_band(s.controller.type, s.controller.gains.k1[c], s.controller.gains.k2[c], s.sim.t_s,
                                 s.disturbance.bounds()[c]);
      BOOST_TEST_REQUIRE(band.has_value());
      const QsmResult q = analyse_qsm(t, c, band);
      m[c] = q.max_abs_after_reaching;
      BOOST_TEST(q.verdict == "holds", "channel " << kChannelNames[c] << " model " << to_string(kind));
    }
    return m;
  };
  const auto worst = run(DistKind::worst, 0);
  const auto sine = run(DistKind::sine, 0);  // the paper's models (base)
  for (int c = 0; c < kChannelCount; ++c) BOOST_TEST(worst[c] >= sine[c], "channel " << kChannelNames[c]);
  for (std::uint64_t seed : {1, 2, 3}) {
    const auto rnd = run(DistKind::random, seed);
    for (int c = 0; c < kChannelCount; ++c) BOOST_TEST(worst[c] >= rnd[c], "channel " << kChannelNames[c]);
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

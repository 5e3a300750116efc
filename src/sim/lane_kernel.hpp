#pragma once
// The lane-parallel sampled-data loop: W runs at once, one per SIMD lane, each exactly the
// loop of simulator.hpp with the paper's controller (model/controller.hpp) and one RK4 step
// per sample interval on the true plant (IntegratorKind::rk4), or one step of the Euler
// model. V is double (one lane) or an xsimd batch (sim/lane_ops.hpp).
//
// Structure of arrays: every state component, gain and parameter is a V holding one run
// per lane. Branches become lane masks: saturation is a select, a lane whose run has
// failed or finished is masked out (its state and results are frozen) and the batch ends
// when every lane has stopped. The control law and the plant are the kernel's
// (model/kernel.hpp), the code simulate() runs through Controller::step and plant_rhs;
// the status checks, the disturbance, the timing and sensor effects and the failure rules
// are simulate()'s, in its order. So every lane, in every vector width, equals simulate()
// with IntegratorKind::rk4 bit for bit (docs/lanes.md). A lane never reads another lane.
//
// The observer's sample(logged, LaneSample) sees every logged sample (lane_sample.hpp).
#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <stdexcept>

#include "sim/lane_ops.hpp"
#include "vtolverify/model/kernel.hpp"
#include "sim/lane_run.hpp"
#include "sim/lane_sample.hpp"
#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/sim/rk4.hpp"
#include "vtolverify/sim/simulator.hpp"
#include "vtolverify/sim/trajectory.hpp"

namespace vtol {

// One lane's result: what Trajectory says of a run, without its samples.
struct LaneOutcome {
  RunStatus status = RunStatus::ok;
  double fail_time = 0.0;          // s, the actual instant of the failing sample
  long samples_logged = 0, dropped = 0, steps = 0, rhs_evals = 0;
  std::array<double, kStateDim> final_state{};  // SI, types.hpp
};

template <class V>
class LaneFlight {
 public:
  using M = lanes::Mask<V>;
  static constexpr std::size_t W = lanes::width<V>;

  /// runs[0 .. count-1] (count <= W) share one plant kind; the other lanes stay idle.
  LaneFlight(const LaneRun* const* runs, std::size_t count);

  template <class Observer>
  void fly(Observer& obs);

  const LaneOutcome& outcome(std::size_t lane) const { return out_[lane]; }

 private:
  using Trig = kernel::Trig<V>;
  static Trig trig(const V* x) { return kernel::trig(x); }
  // Per-lane constants, loaded once.
  V t_s_, N_;
  kernel::Body<V> body_;           // true plant
  kernel::LawParams<V, M> law_;    // the law (with the controller's model)
  V As_[kChannelCount], Ac_[kChannelCount], om_[kChannelCount], C_[kChannelCount], dw_[kChannelCount];
  V ra_[kChannelCount][ChannelDisturbance::kComponents], rw_[kChannelCount][ChannelDisturbance::kComponents],
      rp_[kChannelCount][ChannelDisturbance::kComponents];
  V om_shared_, delay_, noise_[4], quantum_[4], limit_, rate_;
  V X0_[kStateDim];
  bool hybrid_ = true, any_random_[kChannelCount]{}, any_worst_ = false, any_table_ = false, any_delay_ = false;
  bool any_jitter_ = false, any_drop_ = false, any_noise_ = false, any_quantum_ = false, same_ref_ = true;
  bool shared_omega_ = true;
  std::size_t count_ = 0;
  const LaneRun* run_[W]{};
  LaneOutcome out_[W];

  // Per-sample state of the loop.
  V X_[kStateDim], u_held_[kInputDim], held_dist_[kChannelCount], sigma_worst_[kChannelCount];
  kernel::LawMemory<V> mem_;

  // The frequency of a lane's first sinusoidal channel (0 if none): the one sin and cos
  // every channel shares when all of its sinusoidal channels have it (the paper's case).
  static double common_omega(const LaneRun& r) {
    for (const LaneChannelDisturbance& d : r.dist) {
      if (d.A_sin != 0.0 || d.A_cos != 0.0) return d.omega;
    }
    return 0.0;
  }
  // The lanes' values of get(run); the idle lanes repeat the first run's.
  template <class F>
  V from(F get) const {
    double v[W];
    for (std::size_t i = 0; i < W; ++i) v[i] = get(*run_[i < count_ ? i : 0]);
    return lanes::load_lanes<V>(v);
  }
  template <class F>
  M flag(F get) const {
    bool v[W];
    for (std::size_t i = 0; i < W; ++i) v[i] = get(*run_[i < count_ ? i : 0]);
    return lanes::mask_lanes<V>(v);
  }
  template <class F>
  bool any_lane(F get) const {
    for (std::size_t i = 0; i < count_; ++i) if (get(*run_[i])) return true;
    return false;
  }
  // The lanes' copies of the Body<double> get(run) returns, and of each run's law_params.
  template <class F>
  void load_body(kernel::Body<V>& b, F get) const {
    b.m = from([&](const LaneRun& r) { return get(r).m; });
    b.g = from([&](const LaneRun& r) { return get(r).g; });
    b.I_x = from([&](const LaneRun& r) { return get(r).I_x; });
    b.I_y = from([&](const LaneRun& r) { return get(r).I_y; });
    b.I_z = from([&](const LaneRun& r) { return get(r).I_z; });
    b.w_phi = from([&](const LaneRun& r) { return get(r).w_phi; });
    b.w_theta = from([&](const LaneRun& r) { return get(r).w_theta; });
    b.w_psi = from([&](const LaneRun& r) { return get(r).w_psi; });
  }
  void load_law();
  void disturbance(const V& t, V d[kChannelCount]) const;
  void rk4(const V& t, const V& h, const V* u, const Trig* first);
  void reference(long k, V pos[3], V vel[3]) const;
  void measured_state(long k, V Xm[kStateDim]) const;
  V instants(long k) const;
  M drops(long k) const;
  void table_values(long k);
  M check(const V& t_k, const V ref_pos[3], const M& active);
  void fail(const M& m, RunStatus st, const V& t);
};

// ---------------------------------------------------------------------------------------

template <class V>
LaneFlight<V>::LaneFlight(const LaneRun* const* runs, std::size_t count) : count_(count) {
  if (count == 0 || count > W) throw std::invalid_argument("LaneFlight: between 1 and W runs to a vector");
  for (std::size_t i = 0; i < count; ++i) {
    run_[i] = runs[i];
    if (runs[i]->hybrid != runs[0]->hybrid) throw std::invalid_argument("LaneFlight: runs of one plant kind to a vector");
  }
  hybrid_ = runs[0]->hybrid;
  t_s_ = from([](const LaneRun& r) { return r.t_s; });
  N_ = from([](const LaneRun& r) { return static_cast<double>(r.N); });
  load_body(body_, [](const LaneRun& r) -> const kernel::Body<double>& { return r.body; });
  load_law();
  for (int c = 0; c < kChannelCount; ++c) {
    As_[c] = from([c](const LaneRun& r) { return r.dist[c].A_sin; });
    Ac_[c] = from([c](const LaneRun& r) { return r.dist[c].A_cos; });
    om_[c] = from([c](const LaneRun& r) { return r.dist[c].omega; });
    C_[c] = from([c](const LaneRun& r) { return r.dist[c].C; });
    dw_[c] = from([c](const LaneRun& r) { return r.dist[c].d_worst; });
    for (int i = 0; i < ChannelDisturbance::kComponents; ++i) {
      ra_[c][i] = from([c, i](const LaneRun& r) { return r.dist[c].a[i]; });
      rw_[c][i] = from([c, i](const LaneRun& r) { return r.dist[c].w[i]; });
      rp_[c][i] = from([c, i](const LaneRun& r) { return r.dist[c].p[i]; });
    }
    for (std::size_t i = 0; i < count_; ++i) {
      any_random_[c] = any_random_[c] || run_[i]->dist[c].random;
      any_worst_ = any_worst_ || run_[i]->dist[c].worst;
      any_table_ = any_table_ || (run_[i]->dist[c].table && run_[i]->table);
      const LaneChannelDisturbance& d = run_[i]->dist[c];
      shared_omega_ = shared_omega_ && ((d.A_sin == 0.0 && d.A_cos == 0.0) || d.omega == common_omega(*run_[i]));
    }
  }
  om_shared_ = from([](const LaneRun& r) { return common_omega(r); });
  limit_ = from([](const LaneRun& r) { return r.divergence_limit; });
  rate_ = from([](const LaneRun& r) { return r.divergence_rate; });
  delay_ = from([](const LaneRun& r) { return r.delay; });
  for (int g = 0; g < 4; ++g) {
    noise_[g] = from([g](const LaneRun& r) { return r.sensor.noise_std[g]; });
    quantum_[g] = from([g](const LaneRun& r) { return r.sensor.quantum[g]; });
  }
  for (int i = 0; i < kStateDim; ++i) X0_[i] = from([i](const LaneRun& r) { return r.X0[i]; });
  any_delay_ = any_lane([](const LaneRun& r) { return r.delay > 0.0; });
  any_jitter_ = any_lane([](const LaneRun& r) { return r.jitter > 0.0; });
  any_drop_ = any_lane([](const LaneRun& r) { return r.drop_probability > 0.0; });
  any_noise_ = any_lane([](const LaneRun& r) {
    for (double s : r.sensor.noise_std) if (s > 0.0) return true;
    return false;
  });
  any_quantum_ = any_lane([](const LaneRun& r) {
    for (double q : r.sensor.quantum) if (q > 0.0) return true;
    return false;
  });
  // One reference for every lane: the same sample time and the same mission.
  for (std::size_t i = 1; i < count_; ++i) same_ref_ = same_ref_ && run_[i]->same_reference(*run_[0]);
}

template <class V>
void LaneFlight<V>::load_law() {
  using P = kernel::LawParams<double, bool>;
  auto num = [this](double P::*f) { return from([f](const LaneRun& r) { return r.law.*f; }); };
  auto mask = [this](bool P::*f) { return flag([f](const LaneRun& r) { return r.law.*f; }); };
  law_.t_s = num(&P::t_s);
  law_.lx1 = num(&P::lx1);
  law_.lx2 = num(&P::lx2);
  law_.ly1 = num(&P::ly1);
  law_.ly2 = num(&P::ly2);
  for (int c = 0; c < kChannelCount; ++c) {
    law_.lam[c] = from([c](const LaneRun& r) { return r.law.lam[c]; });
    law_.k1[c] = from([c](const LaneRun& r) { return r.law.k1[c]; });
    law_.k2[c] = from([c](const LaneRun& r) { return r.law.k2[c]; });
    law_.beta[c] = from([c](const LaneRun& r) { return r.law.beta[c]; });
  }
  law_.h_pred = num(&P::h_pred);
  law_.ut_min = num(&P::ut_min);
  law_.ut_max = num(&P::ut_max);
  law_.tau_max = num(&P::tau_max);
  load_body(law_.model, [](const LaneRun& r) -> const kernel::Body<double>& { return r.law.model; });
  law_.tanh = mask(&P::tanh);
  law_.ff_consistent = mask(&P::ff_consistent);
  law_.vel_measured = mask(&P::vel_measured);
  law_.rate_backward = mask(&P::rate_backward);
  law_.any_consistent = any_lane([](const LaneRun& r) { return r.law.ff_consistent; });
}

// delta(t) per channel (lane_run.hpp): the scalar formula's terms, in its order.
template <class V>
void LaneFlight<V>::disturbance(const V& t, V d[kChannelCount]) const {
  V s, c;
  lanes::sincos(om_shared_ * t, s, c);
  for (int ch = 0; ch < kChannelCount; ++ch) {
    if (!shared_omega_) lanes::sincos(om_[ch] * t, s, c);
    V v = (As_[ch] * s + Ac_[ch] * c) + C_[ch];
    if (any_random_[ch]) {
      for (int i = 0; i < ChannelDisturbance::kComponents; ++i) v += ra_[ch][i] * lanes::sin(rw_[ch][i] * t + rp_[ch][i]);
    }
    d[ch] = (v + dw_[ch] * sigma_worst_[ch]) + held_dist_[ch];
  }
}

// One classical RK4 step over [t, t + h] with u held (sim/ode.cpp's rk4_step); `first`, if
// given, is trig(X_).
template <class V>
void LaneFlight<V>::rk4(const V& t, const V& h, const V* u, const Trig* first) {
  V d[3][kChannelCount];  // the disturbance at t, t + h/2 (both middle stages), t + h
  disturbance(t, d[0]);
  disturbance(t + 0.5 * h, d[1]);
  disturbance(t + h, d[2]);
  auto stage = [&](int i, const V* xs, V* k) {
    kernel::plant_rhs(body_, d[(i + 1) / 2], xs, u, k, i == 0 && first ? *first : trig(xs));
  };
  V work[5 * kStateDim];
  rk4_stages(stage, kStateDim, h, X_, work);
}

// The reference at the nominal time k t_s of each lane (Mission::at).
template <class V>
void LaneFlight<V>::reference(long k, V pos[3], V vel[3]) const {
  double p[3][W], v[3][W];
  for (std::size_t i = 0; i < W; ++i) {
    if (same_ref_ && i > 0) {
      for (int a = 0; a < 3; ++a) p[a][i] = p[a][0], v[a][i] = v[a][0];
      continue;
    }
    double pi[3], vi[3];
    run_[i < count_ ? i : 0]->reference(k, pi, vi);
    for (int a = 0; a < 3; ++a) p[a][i] = pi[a], v[a][i] = vi[a];
  }
  for (int a = 0; a < 3; ++a) pos[a] = lanes::load_lanes<V>(p[a]), vel[a] = lanes::load_lanes<V>(v[a]);
}

#include "sim/lane_loop.ipp"

}  // namespace vtol

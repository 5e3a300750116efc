#pragma once
// The lane-parallel sampled-data loop: W runs at once, one per SIMD lane, each exactly the
// loop of simulator.hpp with the paper's controller (model/controller.hpp) and one RK4 step
// per sample interval on the true plant (IntegratorKind::rk4), or one step of the Euler
// model. V is double (one lane) or an xsimd batch (sim/lane_ops.hpp).
//
// Structure of arrays: every state component, gain and parameter is a V holding one run
// per lane. Branches become lane masks: saturation is a select, a lane whose run has
// failed or finished is masked out (its state and results are frozen) and the batch ends
// when every lane has stopped. Status checks, the control law, the disturbance, the timing and sensor
// effects and the failure rules are those of simulate(); the operations are the scalar
// code's, in its order, so a one-lane flight equals simulate() with IntegratorKind::rk4,
// and a vector lane differs from it only by xsimd's sin, cos and tanh (docs/lanes.md).
// A lane never reads another lane: a run's values do not depend on its neighbours.
//
// The observer's sample(logged, LaneSample) sees every logged sample (lane_sample.hpp).
#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <stdexcept>

#include "sim/lane_ops.hpp"
#include "sim/lane_run.hpp"
#include "sim/lane_sample.hpp"
#include "vtolverify/io/interrupt.hpp"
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
  // sin and cos of phi, theta, psi of one state: computed once per sample for the law and
  // RK4's first stage, which the scalar code evaluates at the same state.
  struct Trig {
    V s[3], c[3];
  };
  static Trig trig(const V* x) {
    Trig t;
    for (int i = 0; i < 3; ++i) lanes::sincos(x[kPhi + i], t.s[i], t.c[i]);
    return t;
  }
  // Per-lane constants, loaded once.
  V t_s_, N_, m_, g_, Ix_, Iy_, Iz_, wphi_, wtheta_, wpsi_;        // true plant
  V cm_, cg_, cIx_, cIy_, cIz_, cwphi_, cwtheta_, cwpsi_;          // the controller's model
  V lx1_, lx2_, ly1_, ly2_, lam_[kChannelCount], k1_[kChannelCount], k2_[kChannelCount];
  V beta_[kChannelCount], h_pred_, ut_min_, ut_max_, tau_max_, limit_;
  M tanh_, ff_consistent_, vel_measured_, rate_backward_;
  V As_[kChannelCount], Ac_[kChannelCount], om_[kChannelCount], C_[kChannelCount], dw_[kChannelCount];
  V ra_[kChannelCount][ChannelDisturbance::kComponents], rw_[kChannelCount][ChannelDisturbance::kComponents],
      rp_[kChannelCount][ChannelDisturbance::kComponents];
  V om_shared_, delay_, noise_[4], quantum_[4];
  V X0_[kStateDim];
  bool hybrid_ = true, any_random_[kChannelCount]{}, any_worst_ = false, any_table_ = false, any_delay_ = false;
  bool any_jitter_ = false, any_drop_ = false, any_noise_ = false, any_quantum_ = false, same_ref_ = true;
  bool shared_omega_ = true;
  std::size_t count_ = 0;
  const LaneRun* run_[W]{};
  LaneOutcome out_[W];

  // Per-sample state of the loop.
  V X_[kStateDim], u_held_[kInputDim], held_[kInputDim], held_dist_[kChannelCount];
  V prev_e_[6], prev_att_[2], sigma_worst_[kChannelCount];
  bool first_ = true;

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
  void disturbance(const V& t, V d[kChannelCount]) const;
  void rhs(const V* dist, const V* x, const V* u, V* dx, const Trig& tr) const;
  void rk4(const V& t, const V& h, const V* u, const Trig* first);
  void reference(long k, V pos[3], V vel[3]) const;
  void control(const V* Xm, const Trig& tm, const V ref_pos[3], const V ref_vel[3], const V ref1_pos[3],
               const V ref1_vel[3], LaneSample<V>& smp, V sigma[kChannelCount]);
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
  m_ = from([](const LaneRun& r) { return r.plant.m; });
  g_ = from([](const LaneRun& r) { return r.plant.g; });
  Ix_ = from([](const LaneRun& r) { return r.plant.I_x; });
  Iy_ = from([](const LaneRun& r) { return r.plant.I_y; });
  Iz_ = from([](const LaneRun& r) { return r.plant.I_z; });
  wphi_ = from([](const LaneRun& r) { return r.plant.w_phi(); });
  wtheta_ = from([](const LaneRun& r) { return r.plant.w_theta(); });
  wpsi_ = from([](const LaneRun& r) { return r.plant.w_psi(); });
  cm_ = from([](const LaneRun& r) { return r.model.m; });
  cg_ = from([](const LaneRun& r) { return r.model.g; });
  cIx_ = from([](const LaneRun& r) { return r.model.I_x; });
  cIy_ = from([](const LaneRun& r) { return r.model.I_y; });
  cIz_ = from([](const LaneRun& r) { return r.model.I_z; });
  cwphi_ = from([](const LaneRun& r) { return r.model.w_phi(); });
  cwtheta_ = from([](const LaneRun& r) { return r.model.w_theta(); });
  cwpsi_ = from([](const LaneRun& r) { return r.model.w_psi(); });
  lx1_ = from([](const LaneRun& r) { return r.controller.gains.lambda_x1; });
  lx2_ = from([](const LaneRun& r) { return r.controller.gains.lambda_x2; });
  ly1_ = from([](const LaneRun& r) { return r.controller.gains.lambda_y1; });
  ly2_ = from([](const LaneRun& r) { return r.controller.gains.lambda_y2; });
  for (int c = 0; c < kChannelCount; ++c) {
    lam_[c] = from([c](const LaneRun& r) { return r.controller.gains.lambda[c]; });
    k1_[c] = from([c](const LaneRun& r) { return r.controller.gains.k1[c]; });
    k2_[c] = from([c](const LaneRun& r) { return r.controller.gains.k2[c]; });
    beta_[c] = from([c](const LaneRun& r) { return r.beta[c]; });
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
  h_pred_ = from([](const LaneRun& r) { return r.h_pred; });
  ut_min_ = from([](const LaneRun& r) { return r.u_t_min; });
  ut_max_ = from([](const LaneRun& r) { return r.u_t_max; });
  tau_max_ = from([](const LaneRun& r) { return r.tau_max; });
  limit_ = from([](const LaneRun& r) { return r.divergence_limit; });
  delay_ = from([](const LaneRun& r) { return r.delay; });
  tanh_ = flag([](const LaneRun& r) { return r.controller.type == ControllerType::dtqsmc; });
  ff_consistent_ = flag([](const LaneRun& r) { return r.controller.feedforward == Feedforward::consistent; });
  vel_measured_ = flag([](const LaneRun& r) { return r.controller.velocity_error == VelocityError::measured; });
  rate_backward_ = flag([](const LaneRun& r) { return r.controller.desired_rate == DesiredRate::backward_difference; });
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

// (1)-(6), as plant_rhs (model/plant.cpp) computes them.
// dist: the disturbance at the evaluation time (HeldPlant evaluates it once for RK4's two
// middle stages, which share their time).
template <class V>
void LaneFlight<V>::rhs(const V* dist, const V* x, const V* u, V* dx, const Trig& tr) const {
  const V &s_phi = tr.s[0], &c_phi = tr.c[0], &s_theta = tr.s[1], &c_theta = tr.c[1];
  const V &s_psi = tr.s[2], &c_psi = tr.c[2];
  const V tpm = u[kUt] / m_;
  for (int i = 0; i < 6; ++i) dx[i] = x[i + 6];
  dx[kXDot] = (c_phi * s_theta * c_psi + s_phi * s_psi) * tpm;    // (1)
  dx[kYDot] = (c_phi * s_theta * s_psi - s_phi * c_psi) * tpm;    // (2)
  dx[kZDot] = -g_ + dist[kChZ] + (c_phi * c_theta) * tpm;         // (3)
  dx[kPhiDot] = wphi_ * x[kThetaDot] * x[kPsiDot] + dist[kChPhi] + u[kTauPhi] / Ix_;        // (4)
  dx[kThetaDot] = wtheta_ * x[kPhiDot] * x[kPsiDot] + dist[kChTheta] + u[kTauTheta] / Iy_;  // (5)
  dx[kPsiDot] = wpsi_ * x[kPhiDot] * x[kThetaDot] + dist[kChPsi] + u[kTauPsi] / Iz_;        // (6)
}

// One classical RK4 step over [t, t + h] with u held (sim/ode.cpp's rk4_step); `first`, if
// given, is trig(X_).
template <class V>
void LaneFlight<V>::rk4(const V& t, const V& h, const V* u, const Trig* first) {
  V k1[kStateDim], k2[kStateDim], k3[kStateDim], k4[kStateDim], xs[kStateDim];
  const V half = 0.5 * h;
  V d0[kChannelCount], d1[kChannelCount], d2[kChannelCount];
  disturbance(t, d0);
  disturbance(t + half, d1);
  disturbance(t + h, d2);
  rhs(d0, X_, u, k1, first ? *first : trig(X_));
  for (int i = 0; i < kStateDim; ++i) xs[i] = X_[i] + half * k1[i];
  rhs(d1, xs, u, k2, trig(xs));
  for (int i = 0; i < kStateDim; ++i) xs[i] = X_[i] + half * k2[i];
  rhs(d1, xs, u, k3, trig(xs));
  for (int i = 0; i < kStateDim; ++i) xs[i] = X_[i] + h * k3[i];
  rhs(d2, xs, u, k4, trig(xs));
  const V sixth = h / 6.0;
  for (int i = 0; i < kStateDim; ++i) X_[i] += sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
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

#include "sim/lane_control.ipp"
#include "sim/lane_loop.ipp"

}  // namespace vtol

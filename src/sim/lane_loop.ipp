// Part of sim/lane_kernel.hpp: the sampled-data loop of simulator.cpp, lane by lane.

// Marks the lanes of m as failed with status st at their instants t.
template <class V>
void LaneFlight<V>::fail(const M& m, RunStatus st, const V& t) {
  bool b[W];
  double tt[W];
  lanes::store_mask_lanes<V>(m, b);
  lanes::store_lanes(t, tt);
  for (std::size_t i = 0; i < count_; ++i) {
    if (b[i] && out_[i].status == RunStatus::ok) {
      out_[i].status = st;
      out_[i].fail_time = tt[i];
    }
  }
}

// simulate()'s checks before sample k, in its order; returns the lanes still flying.
template <class V>
typename LaneFlight<V>::M LaneFlight<V>::check(const V& t_k, const V ref_pos[3], const M& active) {
  M alive = active;
  if (stop_requested()) {
    fail(alive, RunStatus::interrupted, t_k);
    return lanes::lane_and(alive, lanes::lane_not(alive));
  }
  M finite = lanes::isfinite(X_[0]);
  for (int i = 1; i < kStateDim; ++i) finite = lanes::lane_and(finite, lanes::isfinite(X_[i]));
  const M nonfinite = lanes::lane_and(alive, lanes::lane_not(finite));
  if (lanes::any(nonfinite)) fail(nonfinite, RunStatus::nonfinite, t_k);
  alive = lanes::lane_and(alive, finite);
  const V half_pi(std::numbers::pi / 2.0);
  const M singular = lanes::lane_and(alive, lanes::lane_or(!(lanes::abs(X_[kPhi]) < half_pi), !(lanes::abs(X_[kTheta]) < half_pi)));
  if (lanes::any(singular)) fail(singular, RunStatus::attitude_singularity, t_k);
  alive = lanes::lane_and(alive, lanes::lane_not(singular));
  M far = lanes::abs(X_[kX] - ref_pos[0]) > limit_;
  far = lanes::lane_or(far, lanes::abs(X_[kY] - ref_pos[1]) > limit_);
  far = lanes::lane_or(far, lanes::abs(X_[kZ] - ref_pos[2]) > limit_);
  for (int i = kXDot; i < kStateDim; ++i) far = lanes::lane_or(far, lanes::abs(X_[i]) > rate_);
  const M diverged = lanes::lane_and(alive, far);
  if (lanes::any(diverged)) fail(diverged, RunStatus::diverged, t_k);
  return lanes::lane_and(alive, lanes::lane_not(far));
}

// What the controller measures (simulator.cpp's measure): noise, then quantisation.
template <class V>
void LaneFlight<V>::measured_state(long k, V Xm[kStateDim]) const {
  double n[kStateDim][W] = {};
  if (any_noise_) {
    for (std::size_t l = 0; l < count_; ++l) {
      for (int i = 0; i < kStateDim; ++i) {
        if (run_[l]->sensor.noise_std[i / 3] > 0.0) n[i][l] = run_[l]->noise(k, i);
      }
    }
  }
  const V zero(0.0);
  for (int i = 0; i < kStateDim; ++i) {
    const int g = i / 3;
    V x = X_[i];
    if (any_noise_) x = lanes::select(noise_[g] > zero, x + noise_[g] * lanes::load_lanes<V>(n[i]), x);
    if (any_quantum_) x = lanes::select(quantum_[g] > zero, quantum_[g] * lanes::round(x / quantum_[g]), x);
    Xm[i] = x;
  }
}

// The actual instant of sample k per lane: k t_s, plus jitter for 0 < k < N.
template <class V>
V LaneFlight<V>::instants(long k) const {
  if (!any_jitter_) return V(static_cast<double>(k)) * t_s_;
  double t[W];
  for (std::size_t l = 0; l < W; ++l) {
    const LaneRun& r = *run_[l < count_ ? l : 0];
    t[l] = static_cast<double>(k) * r.t_s;
    if (l < count_ && r.jitter != 0.0) t[l] += r.jitter_offset(k);
  }
  return lanes::load_lanes<V>(t);
}

// The lanes whose sample k never reaches the actuators.
template <class V>
typename LaneFlight<V>::M LaneFlight<V>::drops(long k) const {
  bool d[W] = {};
  for (std::size_t l = 0; l < count_; ++l) {
    d[l] = run_[l]->dropped(k);
  }
  return lanes::mask_lanes<V>(d);
}

// The table disturbance's row k (0 beyond the table), for the channels of kind table.
template <class V>
void LaneFlight<V>::table_values(long k) {
  double v[kChannelCount][W] = {};
  for (std::size_t l = 0; l < count_; ++l) {
    for (int c = 0; c < kChannelCount; ++c) v[c][l] = run_[l]->table_value(k, c);
  }
  for (int c = 0; c < kChannelCount; ++c) held_dist_[c] = lanes::load_lanes<V>(v[c]);
}

template <class V>
template <class Observer>
void LaneFlight<V>::fly(Observer& obs) {
  const V zero(0.0);
  for (int i = 0; i < kStateDim; ++i) X_[i] = X0_[i];
  for (V& u : u_held_) u = zero;
  for (V& d : held_dist_) d = zero;
  for (V& s : sigma_worst_) s = V(1.0);
  for (V& e : mem_.prev_e) e = zero;
  mem_.prev_att[0] = mem_.prev_att[1] = zero;
  mem_.first = true;
  bool in_use[W] = {};
  for (std::size_t l = 0; l < count_; ++l) in_use[l] = true;
  M active = lanes::mask_lanes<V>(in_use);
  long k_max = 0;
  for (std::size_t l = 0; l < count_; ++l) k_max = run_[l]->N > k_max ? run_[l]->N : k_max;

  V ref_pos[3], ref_vel[3], ref1_pos[3], ref1_vel[3];
  reference(0, ref_pos, ref_vel);
  V t_k = instants(0);
  V logged(0.0), dropped(0.0);  // counts per lane
  LaneSample<V> smp;
  for (long k = 0; k < k_max; ++k) {
    active = lanes::lane_and(active, V(static_cast<double>(k)) < N_);
    active = check(t_k, ref_pos, active);
    if (!lanes::any(active)) break;
    const V t_k1 = instants(k + 1);
    reference(k + 1, ref1_pos, ref1_vel);
    V Xm[kStateDim];
    const bool sensed = any_noise_ || any_quantum_;
    if (sensed) {
      measured_state(k, Xm);
    } else {
      for (int i = 0; i < kStateDim; ++i) Xm[i] = X_[i];
    }
    const Trig tx = trig(X_);
    kernel::law_step(law_, mem_, Xm, sensed ? trig(Xm) : tx, ref_pos, ref_vel, ref1_pos, ref1_vel, smp);
    M u_finite = lanes::isfinite(smp.u_cmd[0]);
    for (int i = 1; i < kInputDim; ++i) u_finite = lanes::lane_and(u_finite, lanes::isfinite(smp.u_cmd[i]));
    const M bad_u = lanes::lane_and(active, lanes::lane_not(u_finite));
    if (lanes::any(bad_u)) {
      fail(bad_u, RunStatus::nonfinite, t_k);
      active = lanes::lane_and(active, u_finite);
    }
    if (any_worst_) {
      // disturbance.hpp: sgn(g(S)), g(S) = k1 S - t_s k2 sigma(S), +1 when g = 0.
      for (int c = 0; c < kChannelCount; ++c) {
        const V g = law_.k1[c] * smp.S[c] - t_s_ * law_.k2[c] * smp.sigma[c];
        sigma_worst_[c] = lanes::select(g < zero, V(-1.0), V(1.0));
      }
    }
    if (any_table_) table_values(k);
    if (any_drop_) {
      const M d = lanes::lane_and(active, drops(k));
      for (int i = 0; i < kInputDim; ++i) smp.u_applied[i] = lanes::select(d, u_held_[i], smp.u_applied[i]);
      dropped = lanes::select(d, dropped + 1.0, dropped);
    }
    smp.t = t_k;
    for (int i = 0; i < kStateDim; ++i) smp.X[i] = X_[i];
    for (int a = 0; a < 3; ++a) smp.ref_pos[a] = ref_pos[a];
    obs.sample(active, smp);
    logged = lanes::select(active, logged + 1.0, logged);
    const V* U = smp.u_applied;
    V X_prev[kStateDim];
    for (int i = 0; i < kStateDim; ++i) X_prev[i] = X_[i];
    if (!hybrid_) {
      V dX[kStateDim], d[kChannelCount];
      disturbance(t_k, d);
      kernel::plant_rhs(body_, d, X_, U, dX, tx);  // the disturbance at t_k; (19)-(24)
      for (int i = 0; i < kStateDim; ++i) X_[i] = X_[i] + t_s_ * dX[i];
    } else if (any_delay_) {
      // The previous input for delay s, then the new one (h = 0 where a lane has no delay).
      const V t_mid = t_k + delay_;
      rk4(t_k, t_mid - t_k, u_held_, &tx);
      rk4(t_mid, t_k1 - t_mid, U, nullptr);
    } else {
      rk4(t_k, t_k1 - t_k, U, &tx);
    }
    for (int i = 0; i < kInputDim; ++i) u_held_[i] = U[i];
    // A lane that has stopped keeps its state: a finished run's final state, or whatever a
    // failed run ended with (never read again).
    for (int i = 0; i < kStateDim; ++i) X_[i] = lanes::select(active, X_[i], X_prev[i]);
    t_k = t_k1;
    for (int a = 0; a < 3; ++a) ref_pos[a] = ref1_pos[a], ref_vel[a] = ref1_vel[a];
  }
  // Final states, and the last non-finite check of simulate().
  double x[kStateDim][W], n_logged[W], n_dropped[W];
  for (int i = 0; i < kStateDim; ++i) lanes::store_lanes(X_[i], x[i]);
  lanes::store_lanes(logged, n_logged);
  lanes::store_lanes(dropped, n_dropped);
  for (std::size_t l = 0; l < count_; ++l) {
    LaneOutcome& o = out_[l];
    o.samples_logged = static_cast<long>(n_logged[l]);
    o.dropped = static_cast<long>(n_dropped[l]);
    const long steps_per = run_[l]->hybrid ? (run_[l]->delay > 0.0 ? 2 : 1) : 0;
    o.steps = o.samples_logged * steps_per;
    o.rhs_evals = 4 * o.steps;
    if (o.status != RunStatus::ok) continue;
    bool finite = true;
    for (int i = 0; i < kStateDim; ++i) {
      o.final_state[i] = x[i][l];
      finite = finite && std::isfinite(x[i][l]);
    }
    if (!finite) {
      o.status = RunStatus::nonfinite;
      o.fail_time = static_cast<double>(run_[l]->N) * run_[l]->t_s;
    }
  }
}

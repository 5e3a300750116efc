// Part of sim/lane_kernel.hpp: the paper's controller, Controller::step
// (model/controller.cpp) lane by lane, every reading of it (type, feed-forward, velocity
// error, desired rate, design model) a lane mask or a per-lane number.

// Saturation::apply's std::clamp as selects (the same NaN rule: a NaN passes through).
template <class V>
V lane_clamp(const V& u, const V& lo, const V& hi) {
  return lanes::select(u < lo, lo, lanes::select(hi < u, hi, u));
}

template <class V>
void LaneFlight<V>::control(const V* X, const Trig& tm, const V ref_pos[3], const V ref_vel[3],
                            const V ref1_pos[3], const V ref1_vel[3], LaneSample<V>& smp,
                            V sigma[kChannelCount]) {
  const V zero(0.0);
  // Controller::velocity_error: measured rate error, or the backward difference of e.
  auto velocity_error = [&](int slot, const V& e, const V& measured) {
    const V bd = first_ ? zero : (e - prev_e_[slot]) / t_s_;
    prev_e_[slot] = e;
    return lanes::select(vel_measured_, measured, bd);
  };
  // Outer loop (25), (26).
  const V e_x = X[kX] - ref_pos[0], e_y = X[kY] - ref_pos[1];
  const V e_x_dot = velocity_error(4, e_x, X[kXDot] - ref_vel[0]);
  const V e_y_dot = velocity_error(5, e_y, X[kYDot] - ref_vel[1]);
  const V phi_d = ly1_ * e_y + ly2_ * e_y_dot;        // (25)
  const V theta_d = -lx1_ * e_x - lx2_ * e_x_dot;     // (26)
  V phi_d_dot = zero, theta_d_dot = zero;             // errata E5
  if (!first_) {
    phi_d_dot = lanes::select(rate_backward_, (phi_d - prev_att_[0]) / t_s_, zero);
    theta_d_dot = lanes::select(rate_backward_, (theta_d - prev_att_[1]) / t_s_, zero);
  }
  prev_att_[0] = phi_d;
  prev_att_[1] = theta_d;
  smp.att_d[0] = phi_d;
  smp.att_d[1] = theta_d;
  smp.att_d[2] = zero;
  smp.att_d_dot[0] = phi_d_dot;
  smp.att_d_dot[1] = theta_d_dot;
  smp.att_d_dot[2] = zero;
  smp.att_pred[0] = smp.att_pred[1] = zero;

  V r_k[kChannelCount], r_dot_k[kChannelCount], r_k1[kChannelCount], r_dot_k1[kChannelCount];
  r_k[kChZ] = ref_pos[2];
  r_dot_k[kChZ] = ref_vel[2];
  r_k1[kChZ] = ref1_pos[2];
  r_dot_k1[kChZ] = ref1_vel[2];
  const V meas[kChannelCount] = {X[kZ], X[kPhi], X[kTheta], X[kPsi]};
  const V meas_dot[kChannelCount] = {X[kZDot], X[kPhiDot], X[kThetaDot], X[kPsiDot]};
  const V a0[kChannelCount] = {-cg_, cwphi_ * X[kThetaDot] * X[kPsiDot], cwtheta_ * X[kPhiDot] * X[kPsiDot],
                               cwpsi_ * X[kPhiDot] * X[kThetaDot]};
  // One sliding channel (30)/(48)-(50): S, and b_c u_c = -B_c / (t_s beta).
  auto channel_law = [&](int c) {
    const V e = meas[c] - r_k[c];  // (27)
    const V e_dot = velocity_error(c, e, meas_dot[c] - r_dot_k[c]);
    const V& lam = lam_[c];
    const V S = lam * e + e_dot;
    const V ff = lanes::select(ff_consistent_, lam * (r_k[c] + t_s_ * r_dot_k[c] - r_k1[c]) - (r_dot_k1[c] - r_dot_k[c]),
                               beta_[c] * (r_dot_k1[c] - r_dot_k[c]) / t_s_);
    const V sg = lanes::select(S > zero, V(1.0), lanes::select(S < zero, V(-1.0), zero));
    sigma[c] = lanes::select(tanh_, lanes::tanh(S), sg);
    const V B = lam * e + (t_s_ * lam + 1.0) * e_dot + ff + t_s_ * (beta_[c] * a0[c] - (k1_[c] / t_s_) * S + k2_[c] * sigma[c]);
    smp.S[c] = S;
    return -B / (t_s_ * beta_[c]);
  };
  // (33)/(35).
  const V &c_phi = tm.c[0], &c_theta = tm.c[1];
  smp.u_cmd[kUt] = cm_ * channel_law(kChZ) / (c_phi * c_theta);
  const V u_t = lane_clamp(smp.u_cmd[kUt], ut_min_, ut_max_);

  // Attitude references at k+1 (errata E5): as printed, or predicted (consistent).
  for (int c = kChPhi; c <= kChPsi; ++c) {
    r_k[c] = smp.att_d[c - 1];
    r_dot_k[c] = c == kChPsi ? zero : (c == kChPhi ? phi_d_dot : theta_d_dot);
    r_k1[c] = r_k[c] + t_s_ * r_dot_k[c];
    r_dot_k1[c] = r_dot_k[c];
  }
  if (lanes::any(ff_consistent_)) {
    // predict_attitude_reference (model/controller.cpp).
    const V &s_phi = tm.s[0], &s_theta = tm.s[1], &c_psi = tm.c[2], &s_psi = tm.s[2];
    const V x_dd = (c_phi * s_theta * c_psi + s_phi * s_psi) * u_t / cm_;  // (1)
    const V y_dd = (c_phi * s_theta * s_psi - s_phi * c_psi) * u_t / cm_;  // (2)
    const V x1 = X[kX] + t_s_ * X[kXDot] + h_pred_ * x_dd, y1 = X[kY] + t_s_ * X[kYDot] + h_pred_ * y_dd;
    const V xd1 = X[kXDot] + t_s_ * x_dd, yd1 = X[kYDot] + t_s_ * y_dd;
    const V ex1 = x1 - ref1_pos[0], ey1 = y1 - ref1_pos[1];
    const V ex1_dot = lanes::select(vel_measured_, xd1 - ref1_vel[0], (ex1 - e_x) / t_s_);
    const V ey1_dot = lanes::select(vel_measured_, yd1 - ref1_vel[1], (ey1 - e_y) / t_s_);
    const V next[2] = {ly1_ * ey1 + ly2_ * ey1_dot, -lx1_ * ex1 - lx2_ * ex1_dot};  // (25), (26) at k+1
    for (int c : {kChPhi, kChTheta}) {
      const V r1 = next[c - kChPhi];
      smp.att_pred[c - kChPhi] = lanes::select(ff_consistent_, r1, zero);
      const V rd1 = lanes::select(rate_backward_, (r1 - r_k[c]) / t_s_, zero);
      r_k1[c] = lanes::select(ff_consistent_, r1, r_k1[c]);
      r_dot_k1[c] = lanes::select(ff_consistent_, rd1, r_dot_k1[c]);
    }
  }
  // (57)-(59)/(63)-(65).
  smp.u_cmd[kTauPhi] = cIx_ * channel_law(kChPhi);
  smp.u_cmd[kTauTheta] = cIy_ * channel_law(kChTheta);
  smp.u_cmd[kTauPsi] = cIz_ * channel_law(kChPsi);
  first_ = false;
  smp.u_applied[kUt] = u_t;
  for (int i = kTauPhi; i <= kTauPsi; ++i) smp.u_applied[i] = lane_clamp(smp.u_cmd[i], -tau_max_, tau_max_);
}

#pragma once
// The flown arithmetic, written once over the value type V: the plant (1)-(6) and the
// paper's controller (25), (26), (33)/(35), (57)-(59)/(63)-(65) with every reading of
// controller.hpp (tanh or sgn, feed-forward as printed or consistent, measured or
// backward-difference velocity error, desired-rate rule, Euler or ZOH design model, errata
// E4-E6, E28) and saturation.
//
// V is double (simulate(): plant_rhs and Controller::step are adapters over this code) or
// a vector of lanes (sim/lane_kernel.hpp: one run per SIMD lane). M is V's mask: bool for
// double. A reading is a mask, so that lanes with different readings share a vector; for
// double the selects are the scalar branches. Every function performs the same IEEE
// operations in the same order for every V and calls only vtol::elem's elementary functions
// (elementary.hpp), so a lane's values are the scalar flight's bit for bit on every CPU.
// The derivations are in controller.hpp's header; units are SI (types.hpp).
#include "vtolverify/model/elementary.hpp"
#include "vtolverify/model/types.hpp"

namespace vtol::kernel {

using elem::select;  // for double; vectors' select is found by argument-dependent lookup

/// sin and cos of phi, theta, psi of one state (rad), from one range reduction each.
template <class V>
struct Trig {
  V s[3], c[3];
};

template <class V>
Trig<V> trig(const V* x) {
  Trig<V> t;
  for (int i = 0; i < 3; ++i) elem::sincos(x[kPhi + i], t.s[i], t.c[i]);
  return t;
}

/// The rigid-body constants of (1)-(6): kg, m/s^2, kg m^2; w_c = (I_b - I_c) / I_a etc.
template <class V>
struct Body {
  V m, g, I_x, I_y, I_z, w_phi, w_theta, w_psi;
};

/// (1)-(6): dx = f(x, u, delta) at the state x with the trigonometry tr of x.
template <class V>
void plant_rhs(const Body<V>& p, const V* dist, const V* x, const V* u, V* dx, const Trig<V>& tr) {
  const V &s_phi = tr.s[0], &c_phi = tr.c[0], &s_theta = tr.s[1], &c_theta = tr.c[1];
  const V &s_psi = tr.s[2], &c_psi = tr.c[2];
  const V tpm = u[kUt] / p.m;  // u_t / m (m/s^2)
  for (int i = 0; i < 6; ++i) dx[i] = x[i + 6];
  dx[kXDot] = (c_phi * s_theta * c_psi + s_phi * s_psi) * tpm;  // (1)
  dx[kYDot] = (c_phi * s_theta * s_psi - s_phi * c_psi) * tpm;  // (2)
  dx[kZDot] = -p.g + dist[kChZ] + (c_phi * c_theta) * tpm;      // (3)
  dx[kPhiDot] = p.w_phi * x[kThetaDot] * x[kPsiDot] + dist[kChPhi] + u[kTauPhi] / p.I_x;        // (4)
  dx[kThetaDot] = p.w_theta * x[kPhiDot] * x[kPsiDot] + dist[kChTheta] + u[kTauTheta] / p.I_y;  // (5)
  dx[kPsiDot] = p.w_psi * x[kPhiDot] * x[kThetaDot] + dist[kChPsi] + u[kTauPsi] / p.I_z;        // (6)
}

/// The law's parameters: gains, the controller's model of the body, the readings as masks.
template <class V, class M>
struct LawParams {
  V t_s;                                    // s
  V lx1, lx2, ly1, ly2;                     // outer gains (25), (26)
  V lam[kChannelCount], k1[kChannelCount], k2[kChannelCount];
  V beta[kChannelCount];                    // design_factor (1 on Euler, 1 + lambda t_s / 2 on ZOH)
  V h_pred;                                 // t_s^2 / 2 on ZOH, 0 on Euler (the prediction of E5)
  V ut_min, ut_max, tau_max;                // saturation (N, N m; +-inf when disabled)
  Body<V> model;                            // the controller's model (mass, g, inertias)
  M tanh, ff_consistent, vel_measured, rate_backward;
  bool any_consistent = true;               // some lane predicts (skips the prediction if none)
};

/// The law's memory between samples.
template <class V>
struct LawMemory {
  V prev_e[6], prev_att[2];
  bool first = true;
};

/// One sample's output. att_pred: the predicted phi_d(k+1), theta_d(k+1) (0 as printed).
template <class V>
struct LawOut {
  V S[kChannelCount], sigma[kChannelCount];
  V u_cmd[kInputDim], u_applied[kInputDim];
  V att_d[3], att_d_dot[3], att_pred[2];
};

/// std::clamp's rule as selects: a NaN passes through.
template <class V>
V saturate(const V& u, const V& lo, const V& hi) {
  return select(u < lo, lo, select(hi < u, hi, u));
}

namespace detail {

// Controller::velocity_error: the measured rate error, or the backward difference of e.
template <class V, class M>
V velocity_error(const LawParams<V, M>& P, LawMemory<V>& mem, int slot, const V& e, const V& measured) {
  const V bd = mem.first ? V(0.0) : (e - mem.prev_e[slot]) / P.t_s;
  mem.prev_e[slot] = e;
  return select(P.vel_measured, measured, bd);
}

// The references r(k), r_dot(k), r(k+1), r_dot(k+1) of the four channels.
template <class V>
struct ChannelRefs {
  V r_k[kChannelCount], r_dot_k[kChannelCount], r_k1[kChannelCount], r_dot_k1[kChannelCount];
};

// One sliding channel (30)/(48)-(50): S, sigma(S), and b_c u_c = -B_c / (t_s beta).
template <class V, class M>
V channel_law(const LawParams<V, M>& P, LawMemory<V>& mem, int c, const V& meas, const V& meas_dot,
              const V& a0, const ChannelRefs<V>& r, LawOut<V>& out) {
  const V e = meas - r.r_k[c];  // (27)
  const V e_dot = velocity_error(P, mem, c, e, meas_dot - r.r_dot_k[c]);
  const V& lam = P.lam[c];
  const V& t_s = P.t_s;
  const V S = lam * e + e_dot;
  const V ff = select(P.ff_consistent, lam * (r.r_k[c] + t_s * r.r_dot_k[c] - r.r_k1[c]) - (r.r_dot_k1[c] - r.r_dot_k[c]),
                      P.beta[c] * (r.r_dot_k1[c] - r.r_dot_k[c]) / t_s);  // errata E6
  const V zero(0.0);
  const V sg = select(S > zero, V(1.0), select(S < zero, V(-1.0), zero));
  out.sigma[c] = select(P.tanh, elem::tanh(S), sg);
  const V B = lam * e + (t_s * lam + 1.0) * e_dot + ff + t_s * (P.beta[c] * a0 - (P.k1[c] / t_s) * S + P.k2[c] * out.sigma[c]);
  out.S[c] = S;
  return -B / (t_s * P.beta[c]);
}

}  // namespace detail

/// The predicted phi_d(k+1), theta_d(k+1) (errata E5, consistent reading): the design model
/// (19), (20) advances x, y from X(k) with the thrust u_t just computed; then (25), (26).
template <class V, class M>
void predict_attitude_reference(const LawParams<V, M>& P, const V* X, const Trig<V>& tm, const V& u_t,
                                const V ref1_pos[3], const V ref1_vel[3], const V& e_x, const V& e_y, V next[2]) {
  const V &c_phi = tm.c[0], &s_phi = tm.s[0], &s_theta = tm.s[1], &c_psi = tm.c[2], &s_psi = tm.s[2];
  const V& t_s = P.t_s;
  const V x_dd = (c_phi * s_theta * c_psi + s_phi * s_psi) * u_t / P.model.m;  // (1)
  const V y_dd = (c_phi * s_theta * s_psi - s_phi * c_psi) * u_t / P.model.m;  // (2)
  const V x1 = X[kX] + t_s * X[kXDot] + P.h_pred * x_dd, y1 = X[kY] + t_s * X[kYDot] + P.h_pred * y_dd;  // (19), (20)
  const V xd1 = X[kXDot] + t_s * x_dd, yd1 = X[kYDot] + t_s * y_dd;
  const V ex1 = x1 - ref1_pos[0], ey1 = y1 - ref1_pos[1];
  const V ex1_dot = select(P.vel_measured, xd1 - ref1_vel[0], (ex1 - e_x) / t_s);
  const V ey1_dot = select(P.vel_measured, yd1 - ref1_vel[1], (ey1 - e_y) / t_s);
  next[0] = P.ly1 * ey1 + P.ly2 * ey1_dot;    // (25) at k+1
  next[1] = -P.lx1 * ex1 - P.lx2 * ex1_dot;   // (26) at k+1
}

/// One sample t_k of the law: X the measured state, tm its trigonometry, the reference
/// position and velocity at k (ref_pos, ref_vel) and at k+1 (ref1_pos, ref1_vel).
template <class V, class M>
void law_step(const LawParams<V, M>& P, LawMemory<V>& mem, const V* X, const Trig<V>& tm, const V ref_pos[3],
              const V ref_vel[3], const V ref1_pos[3], const V ref1_vel[3], LawOut<V>& out) {
  const V zero(0.0);
  const V& t_s = P.t_s;
  // Outer loop (25), (26).
  const V e_x = X[kX] - ref_pos[0], e_y = X[kY] - ref_pos[1];
  const V e_x_dot = detail::velocity_error(P, mem, 4, e_x, X[kXDot] - ref_vel[0]);
  const V e_y_dot = detail::velocity_error(P, mem, 5, e_y, X[kYDot] - ref_vel[1]);
  out.att_d[0] = P.ly1 * e_y + P.ly2 * e_y_dot;    // (25)
  out.att_d[1] = -P.lx1 * e_x - P.lx2 * e_x_dot;   // (26)
  out.att_d[2] = zero;
  out.att_d_dot[0] = out.att_d_dot[1] = out.att_d_dot[2] = zero;  // errata E5
  if (!mem.first) {
    for (int i = 0; i < 2; ++i) out.att_d_dot[i] = select(P.rate_backward, (out.att_d[i] - mem.prev_att[i]) / t_s, zero);
  }
  mem.prev_att[0] = out.att_d[0];
  mem.prev_att[1] = out.att_d[1];
  out.att_pred[0] = out.att_pred[1] = zero;

  detail::ChannelRefs<V> r;
  r.r_k[kChZ] = ref_pos[2];
  r.r_dot_k[kChZ] = ref_vel[2];
  r.r_k1[kChZ] = ref1_pos[2];
  r.r_dot_k1[kChZ] = ref1_vel[2];
  const V meas[kChannelCount] = {X[kZ], X[kPhi], X[kTheta], X[kPsi]};
  const V meas_dot[kChannelCount] = {X[kZDot], X[kPhiDot], X[kThetaDot], X[kPsiDot]};
  // The known drift: -g in (21); w f(k) in (22)-(24).
  const V a0[kChannelCount] = {-P.model.g, P.model.w_phi * X[kThetaDot] * X[kPsiDot],
                               P.model.w_theta * X[kPhiDot] * X[kPsiDot], P.model.w_psi * X[kPhiDot] * X[kThetaDot]};
  // (33)/(35): u_t = m b_z u_z / (cos phi cos theta).
  out.u_cmd[kUt] = P.model.m * detail::channel_law(P, mem, kChZ, meas[kChZ], meas_dot[kChZ], a0[kChZ], r, out) /
                   (tm.c[0] * tm.c[1]);
  const V u_t = kernel::saturate(out.u_cmd[kUt], P.ut_min, P.ut_max);

  // Attitude references at k+1 (errata E5): extrapolated at constant rate, or predicted.
  for (int c = kChPhi; c <= kChPsi; ++c) {
    r.r_k[c] = out.att_d[c - 1];
    r.r_dot_k[c] = out.att_d_dot[c - 1];
    r.r_k1[c] = r.r_k[c] + t_s * r.r_dot_k[c];
    r.r_dot_k1[c] = r.r_dot_k[c];
  }
  if (P.any_consistent) {
    V next[2];
    predict_attitude_reference(P, X, tm, u_t, ref1_pos, ref1_vel, e_x, e_y, next);
    for (int c : {kChPhi, kChTheta}) {
      const V& r1 = next[c - kChPhi];
      out.att_pred[c - kChPhi] = select(P.ff_consistent, r1, zero);
      const V rd1 = select(P.rate_backward, (r1 - r.r_k[c]) / t_s, zero);
      r.r_k1[c] = select(P.ff_consistent, r1, r.r_k1[c]);
      r.r_dot_k1[c] = select(P.ff_consistent, rd1, r.r_dot_k1[c]);
    }
  }
  // (57)-(59)/(63)-(65).
  const V* I[3] = {&P.model.I_x, &P.model.I_y, &P.model.I_z};
  for (int c = kChPhi; c <= kChPsi; ++c) {
    out.u_cmd[kTauPhi + c - kChPhi] = *I[c - kChPhi] * detail::channel_law(P, mem, c, meas[c], meas_dot[c], a0[c], r, out);
  }
  mem.first = false;
  out.u_applied[kUt] = u_t;
  for (int i = kTauPhi; i <= kTauPsi; ++i) out.u_applied[i] = kernel::saturate(out.u_cmd[i], -P.tau_max, P.tau_max);
}

}  // namespace vtol::kernel

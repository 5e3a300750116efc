#include "analysis/proofs/envelope.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vtolverify/analysis/proofs/rounded.hpp"

namespace vtol::envelope {

// The Euler plant's step rounding of S_c per sample: lambda rho_q + rho_q_dot (q channel c's coordinate).
double step_rounding_of_S(const LawRounding& r, int c, double lambda) {
  return (abs(Ball(lambda)) * Ball(r.step_err[static_cast<std::size_t>(kChannelCoordinate[c])]) +
          Ball(r.step_err[static_cast<std::size_t>(kChannelRate[c])]))
      .upper();
}

// The flight's sample instants t^_k = fl(k t_s) over the horizon T (s): |t^_(k+1) - t^_k - t_s|
// <= u (t^_(k+1) + t^_k) <= 2 u (T + t_s), each product rounded once.
double sample_spacing_error(double T, double t_s) {
  return (Ball(0x1p-53) * Ball(2.0) * (Ball(T) + Ball(t_s))).upper();
}

// past_w: the inputs' bounds proven for earlier phases; the sums read every past sample, so
// each channel's sum takes the larger of those and this step's.
Step envelope_step(const Env& X, const std::array<ChannelData, 4>& ch, const Scenario& s, bool sgn,
                   const std::array<bool, 4>& use, const std::array<std::array<double, 5>, 4>& past_w) {
  Step st;
  const Ball T(s.sim.t_s);
  std::array<Ball, 4> V, ang_k, rate_k, ang, n;
  for (int c = 0; c < 4; ++c) {
    const ChannelData& d = ch[c];
    const Ball bS(X.S[c]);
    const Ball k2 = abs(Ball(d.k2));  // |n| <= t_s |k2| (...): sound for either sign of k2
    n[c] = sgn ? T * k2 : T * k2 * (bS - tanh(bS));
    V[c] = d.gamma * (Ball(X.v[c]) + n[c] + Ball(d.ff)) / T;
    ang_k[c] = Ball(d.r) + Ball(X.e[c]);
    rate_k[c] = Ball(d.r_dot) + Ball(X.edot[c]);
    ang[c] = ang_k[c] + T * Ball(X.Om[c]);
  }
  for (int c = 0; c < 4; ++c) {
    st.V[c] = V[c].upper();
    st.ang_k[c] = ang_k[c].upper();
    st.ang[c] = ang[c].upper();
  }
  auto fail = [&](int c, std::string why) {
    st.why = std::move(why);
    st.culprit = c;
    return st;
  };
  const double lim = std::numbers::pi / 2.0 * (1.0 - 1e-15);  // strictly below pi/2
  for (int c = kChPhi; c <= kChTheta; ++c) {
    if (use[c] && !(ang[c].upper() < lim)) {
      return fail(c, std::string("|") + kChannelNames[c] + "| may reach pi/2 within the envelope");
    }
  }
  const PlantParams& p = s.plant;
  const Saturation& sat = s.controller.saturation;
  std::array<Ball, 4> J;
  if (use[kChZ]) {  // the thrust at the sample, and the change of cos(phi) cos(theta) within it
    const Ball cc = cos(ang_k[kChPhi]) * cos(ang_k[kChTheta]);
    const Ball g(p.g), m(p.m);
    if (!(V[kChZ].upper() < p.g)) return fail(kChZ, "the commanded vertical acceleration may reach -g");
    const Ball ut_max = m * (g + V[kChZ]) / cc + Ball(ch[kChZ].u_err), ut_min = m * (g - V[kChZ]) - Ball(ch[kChZ].u_err);
    if (sat.enabled && (ut_max.upper() > sat.u_t_max || ut_min.lower() < sat.u_t_min)) {
      st.saturation = true;
      return fail(kChZ, "the thrust may saturate (u_t up to " + value_unit(ut_max.upper(), "N") + ")");
    }
    J[kChZ] = ut_max / m * (sin(ang[kChPhi]) * Ball(X.Om[kChPhi]) + sin(ang[kChTheta]) * Ball(X.Om[kChTheta]));
    st.tau[kChZ] = ut_max.upper();
  }
  const int other[4][2] = {{0, 0}, {kChTheta, kChPsi}, {kChPhi, kChPsi}, {kChPhi, kChTheta}};
  for (int c = kChPhi; c <= kChPsi; ++c) {
    if (!use[c]) continue;
    const int i = other[c][0], j = other[c][1];
    const Ball w = abs(Ball(ch[c].w));
    // Da: w d/dt (rate_i rate_j); the torque at the sample: I (v - a0), a0 = w rate_i rate_j.
    if (ch[c].w != 0.0) J[c] = w * (Ball(X.alpha[i]) * Ball(X.Om[j]) + Ball(X.Om[i]) * Ball(X.alpha[j]));
    const Ball a0 = ch[c].w != 0.0 ? w * rate_k[i] * rate_k[j] : Ball();
    const Ball tau = Ball(ch[c].inertia) * (V[c] + a0) + Ball(ch[c].u_err);  // the flown command
    st.tau[c] = tau.upper();
    // Not modelled as sat(tau) = tau - dz(tau) with the dead zone a disturbance: the dead zone
    // grows with the torque, which grows with the band, at a gain of about
    // |kappa - 1 - lambda t_s| (t_s + lambda t_s^2 / 2) / t_s > 1, so no band would close (docs/certificates.md).
    if (sat.enabled && tau.upper() > sat.tau_max) {
      st.saturation = true;
      return fail(c, std::string("the torque of ") + kChannelNames[c] + " may saturate (up to " +
                         value_unit(tau.upper(), "N m") + ")");
    }
  }
  const bool hybrid = s.sim.plant == PlantKind::hybrid;
  for (int c = 0; c < 4; ++c) {
    if (!use[c]) continue;
    const ChannelData& d = ch[c];
    // The hybrid plant flows over [t^_k, t^_(k+1)], t_s + eta long, where the map assumes t_s:
    // against it e(k+1) moves by eta (|q_dot| + (t_s + eta / 2) alpha) and e_dot(k+1) by
    // eta alpha (alpha the within-sample acceleration), inputs in q_ref's and mu's directions.
    Ball mu_t, q_t;
    if (hybrid && d.eta > 0.0) {
      const Ball eta(d.eta), alpha_c = V[c] + J[c] * T + Ball(d.d) + Ball(d.eps);
      const Ball qdot = c == kChZ ? Ball(d.ref_speed) + Ball(X.edot[c]) : rate_k[c];
      q_t = eta * (qdot + (T + eta / Ball(2.0)) * alpha_c);
      mu_t = abs(Ball(d.lambda)) * q_t + eta * alpha_c;
    }
    st.w[c] = {(Ball(d.d) + Ball(d.eps)).upper(), J[c].upper(), n[c].upper(), (Ball(d.mu) + mu_t).upper(),
               (Ball(d.q) + q_t).upper()};
    for (double v : st.w[c]) {
      if (!std::isfinite(v)) return fail(c, std::string("a bound of ") + kChannelNames[c] + "'s inputs is not finite");
    }
    std::array<double, 5> w = st.w[c];
    for (int i = 0; i < 5; ++i) w[i] = std::max(w[i], past_w[c][i]);
    std::array<double, 4> b = channel_bound(d.sums, w);
    for (int l = 0; l < 4; ++l) {  // the initial state's response (a box; never on the Euler plant, whose sums are not formed)
      if (d.initial[l] > 0.0) b[l] = (Ball(b[l]) + Ball(d.initial[l])).upper();
    }
    st.next.S[c] = b[0];
    st.next.e[c] = b[1];
    st.next.v[c] = b[2];
    st.next.edot[c] = b[3];
    if (c == kChZ) continue;
    const Ball alpha = V[c] + J[c] * T + Ball(d.d) + Ball(d.eps);
    st.next.alpha[c] = alpha.upper();
    st.next.Om[c] = (rate_k[c] + T * alpha).upper();
  }
  return st;
}

// The reference bounds of every channel (header, "References").
// The feed-forward |FF| of z at a sample reads the reference there and at the next sample only,
// so it takes max |z_d_ddot| over the phase's window (A_ff); mu and q_ref enter the sums, which
// read every past sample, and take the whole mission's.
void reference_bounds(std::array<ChannelData, 4>& ch, const Scenario& s, const OuterEnvelope& H, double A_ff) {
  const Ball T(s.sim.t_s), two(2.0), one(1.0);
  const bool consistent = s.controller.feedforward == Feedforward::consistent;
  const bool zoh = s.controller.design_model == DesignModel::zoh;
  {
    ChannelData& z = ch[kChZ];
    const Ball A(mission_acc_bound(s.mission.axes[2])), L(z.lambda), Af(A_ff);
    const Ball rho = A * (T + L * T * T / two);
    const Ball rho_ff = Af * (T + L * T * T / two);
    if (zoh && consistent) {  // mu = 0; q_ref = int_0^t_s ((t_s gamma / 2)(1 + lambda s) - s) z_d_ddot
      z.ff = rho_ff.upper();
      z.mu = 0.0;
      z.q = (A * channel::abs_linear_integral(T * z.gamma / two, T * z.gamma * L / two - one, T)).upper();
    } else if (zoh) {  // FF = beta FF_printed: mu and q_ref as on Euler
      z.ff = ((one + L * T / two) * Af).upper();
      z.mu = (rho + (one + L * T / two) * A).upper();
      z.q = (A * (T * T + T) / two).upper();
    } else if (consistent) {
      z.ff = rho_ff.upper();
      z.mu = (L * T / two * rho).upper();
      z.q = (A * (T * T / Ball(4.0) + L * T * T * T / Ball(4.0))).upper();
    } else {
      z.ff = Af.upper();
      z.mu = (rho + (one + L * T / two) * A).upper();
      z.q = (A * (T * T + T) / two).upper();
    }
    // The references are read at t^_k, t_s + eta apart: the residues res_r = r + t_s r_dot - r1
    // and res_v = r_dot - r1_dot grow by dr = A (t_s eta + eta^2 / 2) + eta V and dv = A eta
    // (V the largest |z_d_dot|); mu and q_ref are linear in them, with the coefficients of the
    // design and feed-forward (header): consistent, Euler design mu = -(L t_s / 2)(L res_r +
    // res_v), q = (1 - L t_s / 2) res_r - (t_s / 2) res_v; zoh design mu = 0, q = (1 - gamma L
    // t_s / 2) res_r - (gamma t_s / 2) res_v; as printed (either design) mu = L res_r + (1 +
    // (1 + L t_s / 2) / t_s) res_v, q = res_r + res_v / 2.
    const Ball eta(z.eta), La = abs(L);
    const Ball dr = A * (T * eta + eta * eta / two) + eta * Ball(z.ref_speed), dv = A * eta;
    Ball mu_x, q_x;
    if (consistent && !zoh) {
      mu_x = La * T / two * (La * dr + dv);
      q_x = abs(one - L * T / two) * dr + T / two * dv;
    } else if (consistent) {
      q_x = abs(one - z.gamma * L * T / two) * dr + z.gamma * T / two * dv;
    } else {
      mu_x = La * dr + (one + (one + L * T / two) / T) * dv;
      q_x = dr + dv / two;
    }
    z.mu = (Ball(z.mu) + mu_x).upper();
    z.q = (Ball(z.q) + q_x).upper();
  }
  for (int i = 0; i < 2; ++i) {
    ChannelData& c = ch[kChPhi + i];
    const Ball L(c.lambda), D2(H.d2[i]), P(H.p[i]), D2p(H.d2p[i]);
    const Ball lt2 = L * T * T + T;
    c.r = H.r[i];
    c.r_dot = H.r_dot[i];
    if (zoh && consistent) {  // |FF| from the predicted D2p: known at the sample (outer_enclosure.hpp)
      c.ff = (lt2 * D2p).upper();
      c.mu = ((L + one / T) * P).upper();
      c.q = (T * T / (two + L * T) * D2 + (one + L * T) / (two + L * T) * P).upper();
    } else if (consistent) {
      c.ff = (lt2 * D2p).upper();
      c.mu = (L * T / two * lt2 * D2 + (one + L * T / two) * (L + one / T) * P).upper();
      c.q = (T * T / two * abs(one - L * T) * D2 + (one + L * T) / two * P).upper();
    } else {
      c.ff = 0.0;
      c.mu = (lt2 * D2).upper();
      c.q = (T * T * D2).upper();
    }
  }
}

}  // namespace vtol::envelope

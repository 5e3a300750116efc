#include "vtolverify/analysis/certificate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <nlohmann/json.hpp>

#include "vtolverify/analysis/interval.hpp"
#include "vtolverify/analysis/qsm.hpp"
#include "vtolverify/sim/simulator.hpp"

namespace vtol {

namespace {

std::string fmt(double v, const char* unit) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g %s", v, unit);
  return buf;
}

}  // namespace

ChannelSums channel_sums(double lambda, double k1, double k2, double t_s, bool sgn,
                         const CertifyOptions& o, DesignModel design) {
  const channel::Map<Ball> A = channel::map<Ball>(lambda, k1, k2, t_s, sgn, design);
  ChannelSums cs;
  auto mid = [](const Ball& v) { return v.upper() / 2 + v.lower() / 2; };
  cs.A = {mid(A.a11), mid(A.a12), mid(A.a21), mid(A.a22)};
  cs.spectral_radius = channel::spectral_radius(cs.A[0], cs.A[1], cs.A[2], cs.A[3]);
  if (cs.spectral_radius < 1.0) static_cast<channel::Sums&>(cs) = channel::sums(A, lambda, t_s, o.max_terms, o.tail_tolerance);
  return cs;
}

std::array<double, 4> channel_bound(const ChannelSums& cs, const std::array<double, 5>& w) {
  return channel::bound<Ball>(cs, w);
}

namespace {

// sup_{|S| <= b} |G(S)| + t_s d, rounded up (header of certificate.hpp: exact for k1 <= 0 <= k2).
double euler_image(double b, double k1, double k2, double t_s, double d, bool sgn) {
  const Ball B(b), sig = sgn ? Ball(1.0) : tanh(B);
  const Ball lin = abs(Ball(k1)) * B, sw = Ball(t_s) * abs(Ball(k2)) * sig;
  const Ball sup = (k1 > 0.0 && k2 >= 0.0) ? max(lin, sw) : lin + sw;
  return (sup + Ball(t_s) * Ball(d)).upper();
}

}  // namespace

std::optional<double> euler_certified_band(double k1, double k2, double t_s, double d, bool sgn) {
  if (!(std::abs(k1) < 1.0)) return std::nullopt;
  double b = t_s * (std::abs(k2) + d) / (1.0 - std::abs(k1));
  for (int i = 0; i < 100000; ++i) {
    const double next = euler_image(b, k1, k2, t_s, d, sgn);
    if (next >= b) break;
    b = next;
  }
  // A candidate just above the floating fixed point; the ball check is the proof.
  for (double eta = 1e-15; eta <= 1e-6; eta *= 10.0) {
    const double cand = b * (1.0 + eta);
    if (euler_image(cand, k1, k2, t_s, d, sgn) <= cand) return cand;
  }
  return std::nullopt;
}

double mission_acc_bound(const AxisPlan& axis) {
  Ball best;
  double from = axis.initial;
  const Ball peak = Ball(10.0) / sqrt(Ball(3.0));  // max |60 s (1 - s)(1 - 2 s)| on [0, 1]
  for (const Segment& seg : axis.segments) {
    const Ball D = Ball(seg.t_end) - Ball(seg.t_start);
    best = max(best, peak * abs(Ball(seg.to) - Ball(from)) / (D * D));
    from = seg.to;
  }
  return best.upper();
}

OuterEnvelope measure_outer_envelope(const Trajectory& traj, const Scenario& s) {
  OuterEnvelope m;
  const auto& smp = traj.samples;
  const double t_s = s.sim.t_s;
  const bool consistent = s.controller.feedforward == Feedforward::consistent;
  for (std::size_t k = 0; k < smp.size(); ++k) {
    for (int i = 0; i < 2; ++i) {
      m.r[i] = std::max(m.r[i], std::abs(smp[k].ctrl.att_d[i]));
      m.r_dot[i] = std::max(m.r_dot[i], std::abs(smp[k].ctrl.att_d_dot[i]));
    }
    if (k + 1 >= smp.size()) break;
    const Sample& a = smp[k];
    const Sample& b = smp[k + 1];
    std::array<double, 2> pred = {0.0, 0.0};
    if (consistent) {
      pred = predict_attitude_reference(s.controller.gains, s.model(), s.controller.velocity_error,
                                        s.controller.design_model, t_s, a.X,
                                        a.ctrl.u_applied[kUt], b.ref[0], b.ref[1],
                                        a.X[kX] - a.ref[0].pos, a.X[kY] - a.ref[1].pos);
    }
    for (int i = 0; i < 2; ++i) {
      m.d2[i] = std::max(m.d2[i], std::abs(b.ctrl.att_d_dot[i] - a.ctrl.att_d_dot[i]) / t_s);
      if (consistent) m.p[i] = std::max(m.p[i], std::abs(b.ctrl.att_d[i] - pred[i]));
    }
  }
  return m;
}

double outer_hypothesis_ratio(const OuterEnvelope& meas, const OuterEnvelope& hyp) {
  double worst = 0.0;
  auto one = [&](double v, double h) {
    if (v == 0.0) return;
    worst = std::max(worst, h > 0.0 ? v / h : std::numeric_limits<double>::infinity());
  };
  for (int i = 0; i < 2; ++i) {
    one(meas.r[i], hyp.r[i]);
    one(meas.r_dot[i], hyp.r_dot[i]);
    one(meas.d2[i], hyp.d2[i]);
    one(meas.p[i], hyp.p[i]);
  }
  return worst;
}

namespace {

// What the envelope of one channel depends on, fixed for the scenario.
struct ChannelData {
  double lambda = 0, k1 = 0, k2 = 0, d = 0;
  double w = 0;        // w_phi, w_theta, w_psi (0 for z)
  double inertia = 0;  // I_x, I_y, I_z (kg m^2); m for z
  double ff = 0, mu = 0, q = 0;  // bounds of |FF|, |mu|, |q_ref| (header)
  Ball gamma{1.0};               // t_s v = gamma (...): 1 / beta for the zoh design, 1 for Euler
  double r = 0, r_dot = 0;       // bounds of the reference's value and rate (attitude)
  ChannelSums sums;
};

// The envelope state: per channel the sample bounds |S|, |e|, |l_v x| (t_s v less n and FF)
// and |e_dot|; per attitude channel the rate and acceleration bounds within a sample.
struct Env {
  std::array<double, 4> S{}, e{}, v{}, edot{}, Om{}, alpha{};
  std::array<double, 4>* field(int i) {
    std::array<double, 4>* f[6] = {&S, &e, &v, &edot, &Om, &alpha};
    return f[i];
  }
  const std::array<double, 4>* field(int i) const { return const_cast<Env*>(this)->field(i); }
};

bool le(const Env& a, const Env& b) {
  for (int i = 0; i < 6; ++i) {
    for (int c = 0; c < 4; ++c) {
      if ((*a.field(i))[c] > (*b.field(i))[c]) return false;
    }
  }
  return true;
}

Env scaled(const Env& a, double f) {
  Env b = a;
  for (int i = 0; i < 6; ++i) {
    for (double& x : *b.field(i)) x *= f;
  }
  return b;
}

// One application of the envelope map (header): the inputs each channel's bound needs,
// from the envelope X, then the bounds. Channels not `use`d are skipped (their entries stay
// 0 and no channel in use reads them). `why` names the first violated condition.
struct Step {
  Env next;
  std::array<std::array<double, 5>, 4> w{};  // d, J, n, mu, q_ref per channel
  std::string why;                           // non-empty: a restriction fails at X
  int culprit = -1;                          // the channel it fails on
};

Step envelope_step(const Env& X, const std::array<ChannelData, 4>& ch, const Scenario& s, bool sgn,
                   const std::array<bool, 4>& use) {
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
    const Ball ut_max = m * (g + V[kChZ]) / cc, ut_min = m * (g - V[kChZ]);
    if (sat.enabled && (ut_max.upper() > sat.u_t_max || ut_min.lower() < sat.u_t_min)) {
      return fail(kChZ, "the thrust may saturate (u_t up to " + fmt(ut_max.upper(), "N") + ")");
    }
    J[kChZ] = ut_max / m * (sin(ang[kChPhi]) * Ball(X.Om[kChPhi]) + sin(ang[kChTheta]) * Ball(X.Om[kChTheta]));
  }
  const int other[4][2] = {{0, 0}, {kChTheta, kChPsi}, {kChPhi, kChPsi}, {kChPhi, kChTheta}};
  for (int c = kChPhi; c <= kChPsi; ++c) {
    if (!use[c]) continue;
    const int i = other[c][0], j = other[c][1];
    const Ball w = abs(Ball(ch[c].w));
    // Da: w d/dt (rate_i rate_j); the torque at the sample: I (v - a0), a0 = w rate_i rate_j.
    if (ch[c].w != 0.0) J[c] = w * (Ball(X.alpha[i]) * Ball(X.Om[j]) + Ball(X.Om[i]) * Ball(X.alpha[j]));
    const Ball a0 = ch[c].w != 0.0 ? w * rate_k[i] * rate_k[j] : Ball();
    const Ball tau = Ball(ch[c].inertia) * (V[c] + a0);
    if (sat.enabled && tau.upper() > sat.tau_max) {
      return fail(c, std::string("the torque of ") + kChannelNames[c] + " may saturate (up to " +
                         fmt(tau.upper(), "N m") + ")");
    }
  }
  for (int c = 0; c < 4; ++c) {
    if (!use[c]) continue;
    const ChannelData& d = ch[c];
    st.w[c] = {d.d, J[c].upper(), n[c].upper(), d.mu, d.q};
    for (double v : st.w[c]) {
      if (!std::isfinite(v)) return fail(c, std::string("a bound of ") + kChannelNames[c] + "'s inputs is not finite");
    }
    const std::array<double, 4> b = channel_bound(d.sums, st.w[c]);
    st.next.S[c] = b[0];
    st.next.e[c] = b[1];
    st.next.v[c] = b[2];
    st.next.edot[c] = b[3];
    if (c == kChZ) continue;
    const Ball alpha = V[c] + J[c] * T + Ball(d.d);
    st.next.alpha[c] = alpha.upper();
    st.next.Om[c] = (rate_k[c] + T * alpha).upper();
  }
  return st;
}

// The reference bounds of every channel (header, "References").
void reference_bounds(std::array<ChannelData, 4>& ch, const Scenario& s, const OuterEnvelope& H) {
  const Ball T(s.sim.t_s), two(2.0), one(1.0);
  const bool consistent = s.controller.feedforward == Feedforward::consistent;
  const bool zoh = s.controller.design_model == DesignModel::zoh;
  {
    ChannelData& z = ch[kChZ];
    const Ball A(mission_acc_bound(s.mission.axes[2])), L(z.lambda);
    const Ball rho = A * (T + L * T * T / two);
    if (zoh && consistent) {  // mu = 0; q_ref = int_0^t_s ((t_s gamma / 2)(1 + lambda s) - s) z_d_ddot
      z.ff = rho.upper();
      z.mu = 0.0;
      z.q = (A * channel::abs_linear_integral(T * z.gamma / two, T * z.gamma * L / two - one, T)).upper();
    } else if (zoh) {  // FF = beta FF_printed: mu and q_ref as on Euler
      z.ff = ((one + L * T / two) * A).upper();
      z.mu = (rho + (one + L * T / two) * A).upper();
      z.q = (A * (T * T + T) / two).upper();
    } else if (consistent) {
      z.ff = rho.upper();
      z.mu = (L * T / two * rho).upper();
      z.q = (A * (T * T / Ball(4.0) + L * T * T * T / Ball(4.0))).upper();
    } else {
      z.ff = A.upper();
      z.mu = (rho + (one + L * T / two) * A).upper();
      z.q = (A * (T * T + T) / two).upper();
    }
  }
  for (int i = 0; i < 2; ++i) {
    ChannelData& c = ch[kChPhi + i];
    const Ball L(c.lambda), D2(H.d2[i]), P(H.p[i]);
    const Ball lt2 = L * T * T + T;
    c.r = H.r[i];
    c.r_dot = H.r_dot[i];
    if (zoh && consistent) {
      c.ff = (lt2 * D2 + (L + one / T) * P).upper();
      c.mu = ((L + one / T) * P).upper();
      c.q = (T * T / (two + L * T) * D2 + (one + L * T) / (two + L * T) * P).upper();
    } else if (consistent) {
      c.ff = (lt2 * D2 + (L + one / T) * P).upper();
      c.mu = (L * T / two * lt2 * D2 + (one + L * T / two) * (L + one / T) * P).upper();
      c.q = (T * T / two * abs(one - L * T) * D2 + (one + L * T) / two * P).upper();
    } else {
      c.ff = 0.0;
      c.mu = (lt2 * D2).upper();
      c.q = (T * T * D2).upper();
    }
  }
}

}  // namespace

namespace {

// The scenario-level restrictions of the header; a violated one makes every channel undecided.
std::vector<Assumption> restrictions(const Scenario& s, std::string& violated) {
  std::vector<Assumption> out;
  auto add = [&](std::string name, std::string value, bool ok, std::string detail) {
    out.push_back({std::move(name), std::move(value), ok ? "checked" : "violated", std::move(detail)});
    if (!ok && violated.empty()) violated = out.back().name + ": " + out.back().detail;
  };
  add("plant", to_string(s.sim.plant), true, "the certificate is for this plant");
  add("timing effects", s.timing.any() ? "present" : "none", !s.timing.any(),
      "delay, jitter and drops are not covered");
  add("sensor effects", s.sensor.any() ? "present" : "none", !s.sensor.any(), "noise and quantisation are not covered");
  const PlantParams& a = s.plant;
  const PlantParams& b = s.model();
  const bool same = a.m == b.m && a.g == b.g && a.I_x == b.I_x && a.I_y == b.I_y && a.I_z == b.I_z;
  add("controller model", same ? "equal to the plant" : "differs from the plant", same,
      "the law cancels the drift and inverts b_c only with the true parameters");
  const bool measured = s.controller.velocity_error == VelocityError::measured;
  add("velocity error", to_string(s.controller.velocity_error), measured, "the derivation uses the measured rate");
  const bool bd = s.controller.desired_rate == DesiredRate::backward_difference;
  const bool zoh_on_euler = s.sim.plant == PlantKind::euler && s.controller.design_model == DesignModel::zoh;
  add("design model", to_string(s.controller.design_model), !zoh_on_euler,
      zoh_on_euler ? "the zoh design on the Euler plant: its band there is not derived"
                   : "the law's discrete model (controller.hpp); the derivation covers both on the hybrid plant");
  add("desired rate", to_string(s.controller.desired_rate), bd,
      "the attitude references' rates are backward differences in the derivation");
  // The initial state on the reference: S = e = 0 on every channel at k = 0.
  const std::array<AxisSample, 3> r0 = s.mission.at(0.0);
  const StateVec& X = s.initial_state;
  const Gains& G = s.controller.gains;
  const double ey = X[kY] - r0[1].pos, ex = X[kX] - r0[0].pos;
  const double phi_d = G.lambda_y1 * ey + G.lambda_y2 * (X[kYDot] - r0[1].vel);
  const double theta_d = -G.lambda_x1 * ex - G.lambda_x2 * (X[kXDot] - r0[0].vel);
  const bool on = X[kZ] == r0[2].pos && X[kZDot] == r0[2].vel && X[kPhi] == phi_d && X[kTheta] == theta_d &&
                  X[kPsi] == 0.0 && X[kPhiDot] == 0.0 && X[kThetaDot] == 0.0 && X[kPsiDot] == 0.0;
  add("initial state", on ? "on the reference" : "off the reference", on,
      "S(0) = e(0) = 0 on every channel: the reaching phase from an offset is not certified");
  out.push_back({"rounding", "not modelled", "stated",
                 "the controller's and the integrator's floating-point rounding (about 1e-16 relative per "
                 "operation) is outside the proof"});
  return out;
}

std::array<ChannelData, 4> channel_data(const Scenario& s) {
  std::array<ChannelData, 4> ch;
  const Gains& G = s.controller.gains;
  const PlantParams& p = s.plant;
  const std::array<double, 4> w = {0.0, p.w_phi(), p.w_theta(), p.w_psi()};
  const std::array<double, 4> inertia = {p.m, p.I_x, p.I_y, p.I_z};
  for (int c = 0; c < 4; ++c) {
    ChannelData& d = ch[c];
    d.lambda = G.lambda[c];
    d.k1 = G.k1[c];
    d.k2 = G.k2[c];
    d.d = s.disturbance.ch[c].bound();
    d.w = w[c];
    d.inertia = inertia[c];
    if (s.controller.design_model == DesignModel::zoh) {
      d.gamma = Ball(1.0) / (Ball(1.0) + Ball(d.lambda) * Ball(s.sim.t_s) / Ball(2.0));
    }
  }
  return ch;
}

// Whether channel c's bound reads channel j's envelope (the coupling of the header).
bool depends(const std::array<ChannelData, 4>& ch, int c, int j) {
  if (c == j) return false;
  if (c == kChZ) return j == kChPhi || j == kChTheta;
  if (j == kChZ) return false;
  return ch[c].w != 0.0;
}

// Marks undecided every channel whose bound reads an undecided one's.
void propagate_undecided(const std::array<ChannelData, 4>& ch, std::array<std::string, 4>& undecided) {
  for (int pass = 0; pass < 4; ++pass) {
    for (int c = 0; c < 4; ++c) {
      for (int j = 0; j < 4; ++j) {
        if (undecided[c].empty() && !undecided[j].empty() && depends(ch, c, j)) {
          undecided[c] = std::string("its bound needs ") + kChannelNames[j] + "'s, which is undecided";
        }
      }
    }
  }
}

// The Euler model's bands (header): S(k+1) = G(S) + t_s delta + (rho - FF), and
// e(k+1) = (1 - lambda t_s) e + t_s S + (r + t_s r_dot - r1).
void euler_bounds(const std::array<ChannelData, 4>& ch, const Scenario& s, const OuterEnvelope& H, bool sgn,
                  std::array<std::string, 4>& undecided, std::array<double, 4>& S, std::array<double, 4>& e) {
  const Ball T(s.sim.t_s), two(2.0);
  const Ball A(mission_acc_bound(s.mission.axes[2]));
  const bool consistent = s.controller.feedforward == Feedforward::consistent;
  for (int c = 0; c < 4; ++c) {
    if (!undecided[c].empty()) continue;
    const ChannelData& d = ch[c];
    const Ball L(d.lambda);
    Ball extra, qE;  // |rho - FF| and |r + t_s r_dot - r1|
    if (c == kChZ) {
      if (!consistent) extra = A * (T + L * T * T / two) + A;
      qE = A * T * T / two;
    } else if (c != kChPsi) {
      const Ball D2(H.d2[c - 1]);
      if (!consistent) extra = (L * T * T + T) * D2;
      qE = T * T * D2;
    }
    const std::optional<double> b = euler_certified_band(d.k1, d.k2, s.sim.t_s, (Ball(d.d) + extra / T).upper(), sgn);
    const Ball contraction = abs(Ball(1.0) - L * T);
    if (!b) {
      undecided[c] = "no invariant band of the reaching law (|k1| >= 1)";
    } else if (!(contraction.upper() < 1.0)) {
      undecided[c] = "|1 - lambda t_s| >= 1: e is unbounded";
    } else {
      S[c] = *b;
      e[c] = ((T * Ball(*b) + qE) / (Ball(1.0) - contraction)).upper();
    }
  }
}

// Why a channel whose bound reads the outer loop's outputs is not certified.
std::string outer_premise_reason(const CertifyOptions& o, double conditional_band, int c) {
  return "not proven: reads the outer loop's outputs (phi_d, theta_d and their differences), bounded only by " +
         fmt(o.outer_envelope_factor, "x") + " the scenario's own flight, which admissible disturbances exceed; "
         "conditional band " + fmt(conditional_band, c == kChZ ? "m/s" : "rad/s");
}

}  // namespace

Certificate certify(const Scenario& s, const std::vector<int>& channels, const CertifyOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  Certificate cert;
  std::string violated;
  cert.assumptions = restrictions(s, violated);
  const Trajectory traj = simulate(s);
  for (const Sample& smp : traj.samples) {
    for (int c = 0; c < 4; ++c) cert.nominal_max_abs_S[c] = std::max(cert.nominal_max_abs_S[c], std::abs(smp.ctrl.S[c]));
  }
  cert.nominal_outer = measure_outer_envelope(traj, s);
  OuterEnvelope& H = cert.outer_hypothesis;
  for (int i = 0; i < 2; ++i) {
    H.r[i] = o.outer_envelope_factor * cert.nominal_outer.r[i];
    H.r_dot[i] = o.outer_envelope_factor * cert.nominal_outer.r_dot[i];
    H.d2[i] = o.outer_envelope_factor * cert.nominal_outer.d2[i];
    H.p[i] = o.outer_envelope_factor * cert.nominal_outer.p[i];
  }
  const bool sgn = s.controller.type == ControllerType::dtsmc;
  const bool euler = s.sim.plant == PlantKind::euler;
  std::array<ChannelData, 4> ch = channel_data(s);
  reference_bounds(ch, s, H);
  for (int c = 0; c < 4; ++c) {
    cert.assumptions.push_back({std::string("d_") + kChannelNames[c], fmt(ch[c].d, c == 0 ? "m/s^2" : "rad/s^2"),
                                "checked", "the bound of Assumption 1, from the scenario's disturbance model"});
  }
  cert.assumptions.push_back({"max |z_d_ddot|", fmt(mission_acc_bound(s.mission.axes[2]), "m/s^2"), "proven",
                              "the exact maximum (10 / sqrt 3) |dz| / T^2 of each quintic segment, rounded up"});
  for (int i = 0; i < 2; ++i) {
    const char* nm = i == 0 ? "phi_d" : "theta_d";
    const std::string why = "a premise, " + fmt(o.outer_envelope_factor, "x") +
                            " the scenario's own flight: the channels whose bound reads it are undecided";
    cert.assumptions.push_back({std::string("|") + nm + "|", fmt(H.r[i], "rad"), "not proven", why});
    cert.assumptions.push_back({std::string("|") + nm + " rate|", fmt(H.r_dot[i], "rad/s"), "not proven", why});
    cert.assumptions.push_back({std::string("|") + nm + " second difference| / t_s^2", fmt(H.d2[i], "rad/s^2"),
                                "not proven", why});
    cert.assumptions.push_back({std::string("|") + nm + " prediction error|", fmt(H.p[i], "rad"), "not proven", why});
  }
  // Each channel's sums, and which channels can be bounded at all.
  std::array<std::string, 4> undecided;
  for (int c = 0; c < 4; ++c) {
    if (!violated.empty()) {
      undecided[c] = violated;
      continue;
    }
    if (euler) continue;
    ch[c].sums = channel_sums(ch[c].lambda, ch[c].k1, ch[c].k2, s.sim.t_s, sgn, o, s.controller.design_model);
    if (!ch[c].sums.converged) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "the sampled-data spectral radius is %.6g%s", ch[c].sums.spectral_radius,
                    ch[c].sums.spectral_radius >= 1.0 ? ": no band exists for the linear part"
                                                      : ": ||A^M|| did not fall below the tail tolerance");
      undecided[c] = buf;
    }
  }
  // Euler plant: the scalar band of each channel (header), with the reference's residue.
  std::array<double, 4> euler_S{}, euler_e{};
  if (euler) euler_bounds(ch, s, H, sgn, undecided, euler_S, euler_e);
  // The envelope's fixed point (header), over the channels that can be bounded; a channel
  // whose check fails is set aside with its dependents and the search restarted.
  Env X;
  Step st;
  bool closed = false;
  for (int restart = 0; restart < 5 && !closed; ++restart) {
    propagate_undecided(ch, undecided);
    std::array<bool, 4> use;
    for (int c = 0; c < 4; ++c) use[c] = undecided[c].empty();
    X = Env{};
    bool failed = false;
    for (int it = 0; it < o.max_iterations; ++it) {
      st = envelope_step(X, ch, s, sgn, use);
      ++cert.iterations;
      if (!st.why.empty()) {
        undecided[st.culprit] = st.why;
        failed = true;
        break;
      }
      if (euler) {
        for (int c = 0; c < 4; ++c) {
          const ChannelData& d = ch[c];
          st.next.S[c] = euler_S[c];
          st.next.e[c] = euler_e[c];
          const Ball kappa = sgn ? Ball(d.k1) : Ball(d.k1) - Ball(s.sim.t_s) * Ball(d.k2);
          st.next.v[c] = (abs(kappa - Ball(1.0) - Ball(d.lambda) * Ball(s.sim.t_s)) * Ball(euler_S[c]) +
                          Ball(d.lambda) * Ball(d.lambda) * Ball(s.sim.t_s) * Ball(euler_e[c])).upper();
          st.next.edot[c] = (Ball(euler_S[c]) + Ball(d.lambda) * Ball(euler_e[c])).upper();
        }
      }
      if (it > 0 && le(st.next, X)) {
        closed = true;
        break;
      }
      X = scaled(st.next, 1.0 + 1e-9 * std::pow(10.0, it / 10));  // the search's candidate
    }
    if (!failed && !closed) break;
  }
  for (int c : channels) {
    ChannelCertificate cc;
    cc.channel = c;
    cc.spectral_radius = ch[c].sums.spectral_radius;
    cc.terms = ch[c].sums.terms;
    cc.uses_outer_hypothesis = c != kChPsi || ch[c].w != 0.0;
    if (!undecided[c].empty()) {
      cc.status = "undecided";
      cc.reason = undecided[c];
    } else if (!closed) {
      cc.status = "undecided";
      cc.reason = "the envelope did not close after " + std::to_string(o.max_iterations) + " iterations";
    } else {
      cc.conditional_band = st.next.S[c];
      cc.conditional_e_bound = st.next.e[c];
      cc.inputs = st.w[c];
      if (!euler) {
        cc.disturbance_part = channel_bound(ch[c].sums, {ch[c].d, 0, 0, 0, 0})[0];
        cc.remainder_part = *cc.conditional_band - cc.disturbance_part;
      }
      if (cc.uses_outer_hypothesis) {  // a premise is not a proof: the channel is undecided
        cc.status = "undecided";
        cc.reason = outer_premise_reason(o, *cc.conditional_band, c);
      } else {
        cc.status = "certified";
        cc.band = cc.conditional_band;
        cc.e_bound = cc.conditional_e_bound;
      }
    }
    cert.channels.push_back(cc);
  }
  cert.horizon = "every sample k >= 0 of the flight (the flight starts on the surface: reaching step 0), for all "
                 "time; between samples no bound is given. A conditional band (undecided channels) holds only for "
                 "as long as the outer loop's outputs stay within the stated premise";
  cert.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return cert;
}

nlohmann::json to_json(const Certificate& c) {
  nlohmann::json j;
  auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  for (const ChannelCertificate& cc : c.channels) {
    j["channels"].push_back({{"channel", kChannelNames[cc.channel]},
                             {"status", cc.status},
                             {"certified_band", opt(cc.band)},
                             {"e_bound", opt(cc.e_bound)},
                             {"conditional_band", opt(cc.conditional_band)},
                             {"conditional_e_bound", opt(cc.conditional_e_bound)},
                             {"reason", cc.reason},
                             {"uses_outer_hypothesis", cc.uses_outer_hypothesis},
                             {"spectral_radius", cc.spectral_radius},
                             {"terms", cc.terms},
                             {"disturbance_part", cc.disturbance_part},
                             {"remainder_part", cc.remainder_part},
                             {"inputs", {{"d", cc.inputs[0]}, {"J", cc.inputs[1]}, {"n", cc.inputs[2]},
                                         {"mu", cc.inputs[3]}, {"q_ref", cc.inputs[4]}}},
                             {"nominal_max_abs_S", c.nominal_max_abs_S[cc.channel]}});
  }
  for (const Assumption& a : c.assumptions) {
    j["assumptions"].push_back({{"name", a.name}, {"value", a.value}, {"status", a.status}, {"detail", a.detail}});
  }
  auto env = [](const OuterEnvelope& e) {
    return nlohmann::json{{"phi_d", {{"r", e.r[0]}, {"r_dot", e.r_dot[0]}, {"d2", e.d2[0]}, {"p", e.p[0]}}},
                          {"theta_d", {{"r", e.r[1]}, {"r_dot", e.r_dot[1]}, {"d2", e.d2[1]}, {"p", e.p[1]}}}};
  };
  j["outer_loop"] = {{"nominal", env(c.nominal_outer)}, {"hypothesis", env(c.outer_hypothesis)}};
  j["iterations"] = c.iterations;
  j["horizon"] = c.horizon;
  j["seconds"] = c.seconds;
  return j;
}

}  // namespace vtol

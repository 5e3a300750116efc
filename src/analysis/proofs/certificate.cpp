#include "vtolverify/analysis/proofs/certificate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <utility>
#include <nlohmann/json.hpp>

#include "analysis/proofs/envelope.hpp"
#include "vtolverify/analysis/proofs/flown_rounding.hpp"
#include "vtolverify/analysis/proofs/interval.hpp"
#include "vtolverify/analysis/proofs/outer_enclosure.hpp"
#include "vtolverify/analysis/proofs/rounded.hpp"
#include "vtolverify/analysis/measures/qsm.hpp"
#include "vtolverify/sim/simulator.hpp"

namespace vtol {

namespace {

using namespace envelope;  // the one-sample map (envelope.hpp)

}  // namespace

namespace {

// The scenario-level restrictions of the header; a violated one makes every channel undecided.
std::vector<Assumption> restrictions(const Scenario& s, std::string& violated, const std::optional<InitialBox>& box) {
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
  const bool on = ex == 0.0 && ey == 0.0 && X[kXDot] == r0[0].vel && X[kYDot] == r0[1].vel &&  // xi(0) = 0
                  X[kZ] == r0[2].pos && X[kZDot] == r0[2].vel && X[kPhi] == phi_d && X[kTheta] == theta_d &&
                  X[kPsi] == 0.0 && X[kPhiDot] == 0.0 && X[kThetaDot] == 0.0 && X[kPsiDot] == 0.0;
  if (!box) {
    add("initial state", on ? "on the reference" : "off the reference", on,
        "S(0) = e(0) = 0 on every channel and x, y on their references (no initial box given)");
  } else {
    const std::array<double, 12> off = initial_offsets(s);
    bool inside = true;
    for (std::size_t i = 0; i < off.size(); ++i) inside = inside && std::abs(off[i]) <= (*box).*kInitialBoxFields[i].width;
    add("initial state", inside ? "within the initial box" : "outside the initial box", inside,
        inside ? "the certificate covers every start in the box about the reference, the reaching phase included"
               : "the scenario's initial state lies outside the initial box given");
  }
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

// Whether channel c's bound reads the outer loop's enclosure: all but psi with w_psi = 0.
bool reads_outer(const std::array<ChannelData, 4>& ch, int c) { return c != kChPsi || ch[c].w != 0.0; }

// Whether channel c's bound reads channel j's envelope: a channel reading the outer loop
// reads every other (the enclosure's inputs are z's commanded acceleration and every attitude
// channel's error, angle and rate), psi with w_psi = 0 none.
bool depends(const std::array<ChannelData, 4>& ch, int c, int j) { return c != j && reads_outer(ch, c); }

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
// e(k+1) = (1 - lambda t_s) e + t_s S + (r + t_s r_dot - r1); on the flown plant each also
// takes its step's rounding (rho_S, rho_e) and the held eps of the law's.
void euler_bounds(const std::array<ChannelData, 4>& ch, const Scenario& s, const OuterEnvelope& H, bool sgn,
                  std::array<std::string, 4>& undecided, std::array<double, 4>& S, std::array<double, 4>& e) {
  const Ball T(s.sim.t_s), two(2.0);
  const Ball A(mission_acc_bound(s.mission.axes[2]));
  const bool consistent = s.controller.feedforward == Feedforward::consistent;
  for (int c = 0; c < 4; ++c) {
    if (!undecided[c].empty()) continue;
    const ChannelData& d = ch[c];
    const Ball L(d.lambda);
    Ball extra(d.rho_S), qE(d.rho_e);  // |rho - FF| and |r + t_s r_dot - r1|, and the plant's rounding
    if (c == kChZ) {
      // As in reference_bounds, the residues over t^_k, t^_(k+1) (t_s + eta apart): res_r by dr,
      // res_v by dv; rho - FF = 0 (consistent) or L res_r + (1 + 1 / t_s) res_v (as printed).
      const Ball eta(d.eta), dr = A * (T * eta + eta * eta / two) + eta * Ball(d.ref_speed), dv = A * eta;
      if (!consistent) extra += A * (T + L * T * T / two) + A + abs(L) * dr + (Ball(1.0) + Ball(1.0) / T) * dv;
      qE += A * T * T / two + dr;
    } else if (c != kChPsi) {
      const Ball D2(H.d2[c - 1]);
      if (!consistent) extra += (L * T * T + T) * D2;
      // consistent: rho - FF = -(lambda + 1 / t_s) P, P = 0 but for the plant's rounding of x, y
      if (consistent) extra += (abs(L) + Ball(1.0) / T) * Ball(H.p[c - 1]);
      qE += T * T * D2;
    }
    const std::optional<double> b = euler_certified_band(d.k1, d.k2, s.sim.t_s, (Ball(d.d) + Ball(d.eps) + extra / T).upper(), sgn);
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

// The bound of |u| over a step and of the prediction error |P|, per attitude reference
// (0: phi_d and the y axis, 1: theta_d and x), from the envelope X and what envelope_step
// derived from it (outer_enclosure.hpp's header, "The bound of u").
struct OuterInputs {
  std::array<double, 2> U{}, P{};
  std::array<double, 2> R{};  // the rounding of e_y, e_x per step in the direction (1, 0) (m)
  std::array<double, 2> A{};  // |a_y|, |a_x| (m/s^2), hybrid plant
};

// Ez: the flown thrust's rounding as an acceleration, u_err / m (the law's, flown_rounding.hpp):
// the flown G_t lies within Ez of the exact law's, so within [g - V_z - Ez, Gmax + Ez], and the
// prediction (which reads the exact law's thrust in the exact program) misses a_x(0) by up to
// |f_x| Ez, |f_x| <= sin Theta + sin Phi sin Psi: P gains (|L_1| h + |L_2| t_s) |f_x| Ez.
OuterInputs outer_inputs(const Step& st, const Env& X, const Scenario& s, double Ez) {
  const bool euler_plant = s.sim.plant == PlantKind::euler;
  const bool zoh = s.controller.design_model == DesignModel::zoh;
  const Ball g(s.plant.g), T(s.sim.t_s), Vz(st.V[kChZ]), one(1.0), two(2.0);
  // Within the sample: the sample's values on the Euler plant, else st.ang (sample + t_s Om).
  auto within = [&](int c) { return Ball(euler_plant ? st.ang_k[c] : st.ang[c]); };
  const Ball Phi = within(kChPhi), Theta = within(kChTheta), Psi = within(kChPsi);
  const Ball sPhi = sin(Phi), sTheta = sin(Theta), sPsi = sin(Psi);
  const Ball Gmax = (g + Vz) / (cos(Ball(st.ang_k[kChPhi])) * cos(Ball(st.ang_k[kChTheta]))) + Ball(Ez);
  const Ball low = g - Vz - Ball(Ez);
  const Ball Dx = max(Gmax - g, g - low * cos(Phi) * cos(Psi)), Dy = max(Gmax - g, g - low * cos(Psi));
  auto drift = [&](int c) { return euler_plant ? Ball() : T * Ball(X.Om[c]); };
  OuterInputs in;
  in.U[1] = (g * (Ball(X.e[kChTheta]) + drift(kChTheta)) + Dx * sTheta + g * (Theta - sTheta) + Gmax * sPhi * sPsi).upper();
  in.U[0] = (g * (Ball(X.e[kChPhi]) + drift(kChPhi)) + Dy * sPhi + g * (Phi - sPhi) + Gmax * sTheta * sPsi).upper();
  const Gains& G = s.controller.gains;
  const Ball h = zoh ? T * T / two : Ball();
  auto thrust_P = [&](double l1, double l2, const Ball& f) { return (abs(Ball(l1)) * h + abs(Ball(l2)) * T) * f * Ball(Ez); };
  const Ball Px = thrust_P(G.lambda_x1, G.lambda_x2, sTheta + sPhi * sPsi), Py = thrust_P(G.lambda_y1, G.lambda_y2, sPhi + sTheta * sPsi);
  if (euler_plant) {  // the Euler design's prediction is the plant's step, but for the flown thrust
    in.P = {Py.upper(), Px.upper()};
    return in;
  }
  const Ball Om_phi(X.Om[kChPhi]), Om_theta(X.Om[kChTheta]), Om_psi(X.Om[kChPsi]);
  const Ball Ax = Gmax * (sTheta + sPhi * sPsi), Ay = Gmax * (sPhi + sTheta * sPsi);
  const Ball Jx = Gmax * (Om_theta + Om_phi * (sPhi * sTheta + sPsi) + Om_psi * (sTheta * sPsi + sPhi));
  const Ball Jy = Gmax * (Om_phi * (one + sPhi * sTheta * sPsi) + Om_theta * sPsi + Om_psi * (sTheta + sPhi * sPsi));
  auto P = [&](double l1, double l2, const Ball& A, const Ball& J, const Ball& thrust) {
    const Ball first = zoh ? J * T * T * T / Ball(6.0) : A * T * T / two;
    return (abs(Ball(l1)) * first + abs(Ball(l2)) * J * T * T / two + thrust).upper();
  };
  in.P[1] = P(G.lambda_x1, G.lambda_x2, Ax, Jx, Px);
  in.P[0] = P(G.lambda_y1, G.lambda_y2, Ay, Jy, Py);
  in.A = {Ay.upper(), Ax.upper()};
  return in;
}

// The phases closed in time order (certificate.hpp's header, "THE OUTER LOOP").
struct PhasedRun {
  Env bound;                  // every phase's proven inner bounds, the running maximum
  OuterEnvelope outer;        // the same for the outer loop
  std::array<double, 4> tau{};   // torque (thrust for z) upper bounds
  std::array<double, 2> ang{};   // max |phi|, |theta| within the flight
  std::array<std::array<double, 5>, 4> w{};  // the inputs d, J, n, mu, q_ref, their maxima
  LawRounding rounding;       // the flown law's, the maximum over the closed phases
  int closed = 0;             // phases closed
  std::string why;            // why the next did not close (empty: all closed)
  int culprit = -1;
  bool saturation = false;    // why is the culprit's actuator limit
};

struct PhaseContext {
  const Scenario& s;
  bool sgn = false, euler = false;
  std::array<bool, 4> use{};
  std::array<outer::AxisEnclosure, 2>* enc = nullptr;  // index 0: the x axis (theta_d); null: no channel reads it
  const CertifyOptions& o;
  LawEnvelope mission;  // the references' ranges and evaluation errors (mission_envelope)
  struct RoundingCache* rounding = nullptr;  // the law's rounding, last computed (law_rounding_at)
};

// The flown law's rounding over the envelope `env` (a bound there holds for any envelope inside it).
struct RoundingCache {
  bool valid = false;
  LawEnvelope env;
  LawRounding rounding;
};

// The mission's ranges over the flight, and the error of its flown evaluation over the horizon
// T (reference_rounding): the reference part of the law's rounding envelope. Each quintic is
// monotone between its ends, its speed at most 15/8 |dz| / D (the maximum of 30 tau^2 (1 -
// tau)^2), its acceleration mission_acc_bound.
LawEnvelope mission_envelope(const Scenario& s, double T) {
  LawEnvelope env;
  const ReferenceRounding err = reference_rounding(s.mission, s.sim.t_s, T);
  for (std::size_t a = 0; a < 3; ++a) {
    const AxisPlan& ax = s.mission.axes[a];
    double lo = ax.initial, hi = ax.initial, held = ax.initial;
    Ball v;
    for (const Segment& g : ax.segments) {
      lo = std::min(lo, g.to), hi = std::max(hi, g.to);
      v = max(v, abs(Ball(g.to) - Ball(held)) * Ball(1.875) / (Ball(g.t_end) - Ball(g.t_start)));
      held = g.to;
    }
    env.ref_pos[a] = {lo, hi};
    env.ref_vel[a] = {-v.upper(), v.upper()};
    env.ref_acc[a] = mission_acc_bound(ax);
    env.ref_pos_err[a] = err.pos[a];
    env.ref_vel_err[a] = err.vel[a];
  }
  env.eta = sample_spacing_error(T, s.sim.t_s);
  return env;
}

// The flown law's rounding over the candidate (X, O) (flown_rounding.hpp), into each
// channel's eps (the held acceleration u_err / m or u_err / I: cos phi cos theta <= 1 in z's)
// and u_err, which the envelope step reads. The x, y velocity errors from (25), (26):
// |e_dot| <= (|r| + |l1| |e|) / |l2|. False, with why, where the rounding is not bounded.
bool law_rounding_at(std::array<ChannelData, 4>& ch, const PhaseContext& cx, const Env& X, const OuterEnvelope& O,
                     LawRounding& r, std::string& why) {
  LawEnvelope env = cx.mission;
  for (std::size_t c = 0; c < 4; ++c) env.S[c] = X.S[c], env.e[c] = X.e[c];
  for (std::size_t a = 0; a < 2; ++a) {
    const std::size_t i = 1 - a;  // O's index: 0 is phi_d and y, 1 theta_d and x
    env.e_xy[a] = O.e[i];
    env.edot_xy[a] = O.edot[i];
    env.att_rate[a] = O.r_dot[a];
  }
  // A bound over a larger envelope holds over this one: reuse the last, computed over an
  // envelope widened by kWiden (1.5), while the candidates stay inside it (they grow slowly).
  constexpr double kWiden = 1.5;
  RoundingCache& cache = *cx.rounding;
  auto inside = [&](const LawEnvelope& a, const LawEnvelope& b) {
    for (std::size_t c = 0; c < 4; ++c) {
      if (a.S[c] > b.S[c] || a.e[c] > b.e[c]) return false;
    }
    for (std::size_t i = 0; i < 2; ++i) {
      if (a.e_xy[i] > b.e_xy[i] || a.edot_xy[i] > b.edot_xy[i] || a.att_rate[i] > b.att_rate[i]) return false;
    }
    return true;
  };
  if (!cache.valid || !inside(env, cache.env)) {
    LawEnvelope wide = env;
    for (std::size_t c = 0; c < 4; ++c) wide.S[c] *= kWiden, wide.e[c] *= kWiden;
    for (std::size_t i = 0; i < 2; ++i) wide.e_xy[i] *= kWiden, wide.edot_xy[i] *= kWiden, wide.att_rate[i] *= kWiden;
    try {
      cache.rounding = law_rounding(cx.s, wide);
      cache.env = wide;
    } catch (const std::domain_error&) {
      try {  // the widened envelope may leave a proven domain (tanh's, say) where this one does not
        cache.rounding = law_rounding(cx.s, env);
        cache.env = env;
      } catch (const std::domain_error& e) {
        why = std::string("the flown law's rounding is not bounded: ") + e.what();
        return false;
      }
    }
    cache.valid = true;
  }
  r = cache.rounding;
  for (int c = 0; c < 4; ++c) {
    const int u = c == kChZ ? kUt : kTauPhi + c - kChPhi;
    ch[c].u_err = r.u_err[static_cast<std::size_t>(u)];
    ch[c].eps = (Ball(ch[c].u_err) / Ball(ch[c].inertia)).upper();
    if (cx.euler) {
      ch[c].rho_e = r.step_err[static_cast<std::size_t>(kChannelCoordinate[c])];
      ch[c].rho_S = step_rounding_of_S(r, c, ch[c].lambda);
    }
  }
  return true;
}

// On the Euler plant the band of each channel is the scalar reaching law's (euler_bounds).
bool euler_override(Step& st, const std::array<ChannelData, 4>& ch, const PhaseContext& cx, const OuterEnvelope& H) {
  std::array<std::string, 4> und;
  for (int c = 0; c < 4; ++c) und[c] = cx.use[c] ? "" : "unused";
  std::array<double, 4> S{}, e{};
  euler_bounds(ch, cx.s, H, cx.sgn, und, S, e);
  for (int c = 0; c < 4; ++c) {
    if (!cx.use[c]) continue;
    if (!und[c].empty()) {
      st.why = und[c];
      st.culprit = c;
      return false;
    }
    const ChannelData& d = ch[c];
    const Ball T(cx.s.sim.t_s), L(d.lambda);
    const Ball kappa = cx.sgn ? Ball(d.k1) : Ball(d.k1) - T * Ball(d.k2);
    st.next.S[c] = S[c];
    st.next.e[c] = e[c];
    st.next.v[c] = (abs(kappa - Ball(1.0) - L * T) * Ball(S[c]) + L * L * T * Ball(e[c])).upper();
    st.next.edot[c] = (Ball(S[c]) + L * Ball(e[c])).upper();
  }
  return true;
}

// One phase's fixed point: the candidate (X, O) is enlarged in turn until its image lies
// inside it. Returns false with run.why set when it does not close.
bool close_phase(int p, std::array<ChannelData, 4>& ch, const PhaseContext& cx, PhasedRun& run, int& iterations) {
  Env X = run.bound;
  OuterEnvelope O = run.outer;
  const double inf = std::numeric_limits<double>::infinity(), t_s = cx.s.sim.t_s;
  const outer::AxisEnclosure* e0 = cx.enc ? &cx.enc->front() : nullptr;  // p = phases(): the tail, to all time
  const double A_ff = e0 ? mission_acc_bound(cx.s.mission.axes[2], static_cast<double>(e0->start(p)) * t_s,
                                             p < e0->phases() ? static_cast<double>(e0->start(p + 1) + 1) * t_s : inf)
                         : mission_acc_bound(cx.s.mission.axes[2], -inf, inf);
  Step st;
  OuterEnvelope On;
  OuterInputs in;
  LawRounding lr;
  for (int it = 0; it < cx.o.max_iterations; ++it) {
    const Env Xin = hull(run.bound, X);
    const OuterEnvelope Oin = hull(run.outer, O);
    reference_bounds(ch, cx.s, Oin, A_ff);
    std::string why;
    if (!law_rounding_at(ch, cx, Xin, Oin, lr, why)) {
      run.why = why;
      return false;
    }
    st = envelope_step(Xin, ch, cx.s, cx.sgn, cx.use, run.w);
    ++iterations;
    if (st.why.empty() && cx.enc && !(st.ang[kChPsi] < std::numbers::pi / 2.0 * (1.0 - 1e-15))) {
      st.why = "|psi| may reach pi/2 within the envelope (the outer loop's bound reads sin psi)";
      st.culprit = kChPsi;
    }
    if (st.why.empty() && cx.euler) euler_override(st, ch, cx, Oin);
    if (!st.why.empty()) {
      run.why = st.why;
      run.culprit = st.culprit;
      run.saturation = st.saturation;
      return false;
    }
    if (cx.enc) {
      in = outer_inputs(st, Xin, cx.s, ch[kChZ].eps);
      if (!cx.euler && cx.mission.eta > 0.0) {
        // The plant flows t_s + eta (eta: the instants' spacing error): xi(k+1) moves by
        // (eta |x_dot| + (t_s + eta / 2) eta |a_x|, eta |a_x|) against the map. (0, v) is
        // (t_s^2 / 2, t_s) v / t_s (as u) less (t_s v / 2, 0) (as R).
        const Ball eta(cx.mission.eta), Tb(t_s), two(2.0);
        for (int i = 0; i < 2; ++i) {
          const std::size_t axis = i == 0 ? 1 : 0;
          const Ball V(std::max(std::abs(cx.mission.ref_vel[axis].lo), std::abs(cx.mission.ref_vel[axis].hi)));
          const Ball a(in.A[i]), xdot = V + Ball(Oin.edot[i]);
          in.R[i] = (eta * (xdot + (Tb + eta / two) * a) + Tb * eta * a / two).upper();
          in.U[i] = (Ball(in.U[i]) + eta * a / Tb).upper();
        }
      }
      if (cx.euler) {  // the plant's rounding of the velocity acts as u does, the position's as R (outer_enclosure.hpp)
        for (int i = 0; i < 2; ++i) {
          const std::size_t pos = i == 0 ? kY : kX, vel = i == 0 ? kYDot : kXDot;
          in.U[i] = (Ball(in.U[i]) + Ball(lr.step_err[vel]) / Ball(t_s)).upper();
          in.R[i] = lr.step_err[pos];
          // The prediction is the exact step: the flown next reference differs by L rho.
          const Gains& G = cx.s.controller.gains;
          const double l1 = i == 0 ? G.lambda_y1 : G.lambda_x1, l2 = i == 0 ? G.lambda_y2 : G.lambda_x2;
          in.P[i] = (Ball(in.P[i]) + abs(Ball(l1)) * Ball(lr.step_err[pos]) + abs(Ball(l2)) * Ball(lr.step_err[vel])).upper();
        }
      }
      for (int i = 0; i < 2; ++i) {
        const std::array<double, outer::kQuantityCount> b = (*cx.enc)[1 - i].bounds(p, in.U[i], in.R[i]);
        const auto f = fields(On);  // e, r, r_dot, d2, d2p, edot: the enclosure's quantities in order; p local
        for (int q = 0; q < outer::kQuantityCount; ++q) (*f[q])[i] = b[q];
        On.p[i] = in.P[i];
      }
      for (const std::array<double, 2>* f : fields(std::as_const(On))) {
        if (!std::isfinite((*f)[0]) || !std::isfinite((*f)[1])) {
          run.why = "a bound of the outer loop is not finite";
          return false;
        }
      }
    }
    if (it > 0 && le(st.next, X) && le(On, O)) {
      if (cx.enc) {
        for (int i = 0; i < 2; ++i) (*cx.enc)[1 - i].fix(p, in.U[i], in.R[i]);
      }
      run.bound = hull(run.bound, st.next);
      run.outer = hull(run.outer, On);
      for (int c = 0; c < 4; ++c) {
        run.tau[c] = std::max(run.tau[c], st.tau[c]);
        for (int i = 0; i < 5; ++i) run.w[c][i] = std::max(run.w[c][i], st.w[c][i]);
      }
      for (int i = 0; i < 2; ++i) run.ang[i] = std::max(run.ang[i], st.ang[kChPhi + i]);
      LawRounding& R = run.rounding;
      for (std::size_t i = 0; i < 4; ++i) {
        R.u_err[i] = std::max(R.u_err[i], lr.u_err[i]), R.u_mag[i] = std::max(R.u_mag[i], lr.u_mag[i]);
        R.S_err[i] = std::max(R.S_err[i], lr.S_err[i]);
      }
      for (std::size_t i = 0; i < R.step_err.size(); ++i) R.step_err[i] = std::max(R.step_err[i], lr.step_err[i]);
      for (std::size_t i = 0; i < 2; ++i) {
        R.att_d_err[i] = std::max(R.att_d_err[i], lr.att_d_err[i]);
        R.att_pred_err[i] = std::max(R.att_pred_err[i], lr.att_pred_err[i]);
      }
      return true;
    }
    const double f = 1.0 + 1e-9 * std::pow(10.0, it / 10);  // the search's candidate
    X = scaled(st.next, f);
    O = scaled(On, f);
  }
  run.why = "the envelope did not close after " + std::to_string(cx.o.max_iterations) + " iterations";
  return false;
}

PhasedRun run_phases(std::array<ChannelData, 4> ch, const PhaseContext& cx, int phases, int& iterations) {
  PhasedRun run;
  for (int p = 0; p < phases; ++p) {
    if (!close_phase(p, ch, cx, run, iterations)) return run;
    run.closed = p + 1;
  }
  return run;
}

// The tail phase after the closed phases of `run` (certificate.hpp, "FOR ALL TIME"): the
// instants' and the references' rounding taken over the clock horizon. Returns why it did not
// close (empty: closed, and run's bounds are the hull with the tail's).
std::string close_tail(std::array<ChannelData, 4> ch, const PhaseContext& cx, PhasedRun& run, int& iterations,
                       double clock) {
  for (const outer::AxisEnclosure& a : *cx.enc) {
    if (!a.has_tail()) return a.tail_why();
  }
  PhaseContext tail = cx;
  tail.mission = mission_envelope(cx.s, clock);
  RoundingCache cache;
  tail.rounding = &cache;
  for (ChannelData& d : ch) d.eta = tail.mission.eta;
  ch[kChZ].ref_speed = tail.mission.ref_vel[2].hi;
  PhasedRun trial = run;
  if (!close_phase(cx.enc->front().phases(), ch, tail, trial, iterations)) {
    run.culprit = trial.culprit, run.saturation = trial.saturation;  // the bounds stay the horizon's
    return trial.why.empty() ? "the tail phase did not close" : "the tail phase: " + trial.why;
  }
  trial.closed = run.closed;
  run = trial;
  return {};
}

// sup over the initial box and over k >= 0 of |l A^k x(0)|, per direction of ChannelSums, with
// x(0) = (lambda e0 + e0_dot, e0), |e0| <= E, |e0_dot| <= Ed (header, "The initial set").
std::array<double, 4> initial_response(const ChannelData& d, double t_s, bool sgn, DesignModel design, double E,
                                       double Ed) {
  std::array<double, 4> best{};
  if (E == 0.0 && Ed == 0.0) return best;
  const channel::Map<Ball> A = channel::map<Ball>(d.lambda, d.k1, d.k2, t_s, sgn, design);
  const Ball L(d.lambda), Eb(E), Edb(Ed);
  std::array<std::array<Ball, 2>, 4> m = A.dir;  // l A^0
  double X = 0.0;                                // max over k < M of ||A^k x(0)||_inf over the box
  for (long k = 0; k < d.sums.terms; ++k) {
    for (int l = 0; l < 4; ++l) {
      const double v = (abs(L * m[l][0] + m[l][1]) * Eb + abs(m[l][0]) * Edb).upper();
      best[l] = std::max(best[l], v);
      if (l < 2) X = std::max(X, v);
      m[l] = {m[l][0] * A.a11 + m[l][1] * A.a21, m[l][0] * A.a12 + m[l][1] * A.a22};
    }
  }
  for (int l = 0; l < 4; ++l) best[l] = std::max(best[l], (Ball(d.sums.tail[l]) * Ball(X)).upper());  // k >= M
  return best;
}

// The initial box's (E, E_dot) of each channel (header, "The initial set").
std::array<std::array<double, 2>, 4> initial_errors(const InitialBox& b, const Gains& G) {
  auto up = [](double w, double l1, double a, double l2, double c) {
    return (Ball(w) + abs(Ball(l1)) * Ball(a) + abs(Ball(l2)) * Ball(c)).upper();
  };
  return {{{b.z, b.z_dot},
           {up(b.phi, G.lambda_y1, b.y, G.lambda_y2, b.y_dot), b.phi_dot},
           {up(b.theta, G.lambda_x1, b.x, G.lambda_x2, b.x_dot), b.theta_dot},
           {b.psi, b.psi_dot}}};
}

// The channels a certificate of `channels` needs: those, and every one their bounds read.
std::array<bool, 4> needed(const std::array<ChannelData, 4>& ch, const std::vector<int>& channels) {
  std::array<bool, 4> need{};
  for (int c : channels) need[c] = true;
  for (int pass = 0; pass < 4; ++pass) {
    for (int c = 0; c < 4; ++c) {
      for (int j = 0; j < 4; ++j) need[j] = need[j] || (need[c] && depends(ch, c, j));
    }
  }
  return need;
}

void outer_assumptions(Certificate& cert) {
  const std::string why = "the outer loop's enclosure (outer_enclosure.hpp) over the samples t_k < T_cert";
  for (int i = 0; i < 2; ++i) {
    const char* nm = i == 0 ? "phi_d" : "theta_d";
    const OuterEnvelope& B = cert.outer;
    cert.assumptions.push_back({std::string("|") + (i == 0 ? "e_y" : "e_x") + "|", value_unit(B.e[i], "m"), "proven", why});
    cert.assumptions.push_back({std::string("|") + (i == 0 ? "e_y_dot" : "e_x_dot") + "|", value_unit(B.edot[i], "m/s"), "proven", why});
    cert.assumptions.push_back({std::string("|") + nm + "|", value_unit(B.r[i], "rad"), "proven", why});
    cert.assumptions.push_back({std::string("|") + nm + " rate|", value_unit(B.r_dot[i], "rad/s"), "proven", why});
    cert.assumptions.push_back({std::string("|") + nm + " second difference| / t_s^2", value_unit(B.d2[i], "rad/s^2"),
                                "proven", why});
    cert.assumptions.push_back({std::string("|") + nm + " predicted second difference| / t_s^2",
                                value_unit(B.d2p[i], "rad/s^2"), "proven", why});
    cert.assumptions.push_back({std::string("|") + nm + " prediction error|", value_unit(B.p[i], "rad"), "proven", why});
  }
}

}  // namespace

std::optional<double> exact_replay_peak(const Scenario& s, int c, const DisturbanceTable& table, long samples) {
  const bool euler_plant = s.sim.plant == PlantKind::euler;
  std::string violated;
  (void)restrictions(s, violated, std::nullopt);
  if (c != kChPsi || s.plant.w_psi() != 0.0 || !violated.empty()) return std::nullopt;
  const Saturation& sat = s.controller.saturation;
  // The channel's exact map in (S, e) (header; channel_map.hpp), psi_d = 0 so mu = q_ref = 0
  // and w_psi = 0 so Da = 0; delta held over the sample: D = delta (t_s + lambda t_s^2 / 2),
  // E = delta t_s^2 / 2 (on the Euler plant S(k+1) = G(S) + t_s delta, e(k+1) = (1 - lambda t_s) e + t_s S).
  // In (S, e) the map contracts entrywise, so the balls stay narrow (in (psi, psi_dot) they
  // would double every sample by the dependency of psi_dot on itself).
  const Gains& G = s.controller.gains;
  const double lambda = G.lambda[c], t_s = s.sim.t_s;
  const bool sgn = s.controller.type == ControllerType::dtsmc;
  const channel::Map<Ball> A = channel::map<Ball>(lambda, G.k1[c], G.k2[c], t_s, sgn, s.controller.design_model);
  const Ball T(t_s), L(lambda), k1(G.k1[c]), k2(G.k2[c]), one(1.0), two(2.0);
  const Ball beta = s.controller.design_model == DesignModel::zoh ? one + L * T / two : one;  // design_factor
  Ball S, e;  // 0 at k = 0: on the reference (the restrictions)
  double peak = 0.0;
  for (long k = 0; k < samples; ++k) {
    peak = std::max(peak, abs(S).lower());
    Ball sigma;
    if (!sgn) {
      sigma = tanh(S);
    } else if (S.positive()) {
      sigma = one;
    } else if (S.negative()) {
      sigma = -one;
    } else if (!(S.lower() == 0.0 && S.upper() == 0.0)) {
      return std::nullopt;  // sgn of a ball that straddles 0: the replay cannot follow the flown branch
    }
    // The torque the law commands: I_z v, t_s beta v = G(S) - S - lambda t_s e_dot (FF = 0).
    const Ball G_S = k1 * S - T * k2 * sigma, e_dot = S - L * e;
    if (sat.enabled && !(abs(Ball(s.plant.I_z) * (G_S - S - L * T * e_dot) / (T * beta)).upper() <= sat.tau_max)) {
      return std::nullopt;  // the flown torque would saturate
    }
    const Ball d(table.at(k, c));
    if (euler_plant) {
      e = (one - L * T) * e + T * S;
      S = G_S + T * d;
      continue;
    }
    const Ball n = sgn ? -T * k2 * sigma : T * k2 * (S - sigma);  // G(S) = kappa S + n(S)
    const Ball S1 = A.a11 * S + A.a12 * e + A.gn1 * n + d * (T + L * T * T / two);
    e = A.a21 * S + A.a22 * e + A.gn2 * n + d * T * T / two;
    S = S1;
  }
  return peak;
}

namespace {

// Which channels can be bounded at all (the restrictions, each channel's sums, the Euler
// plant's scalar conditions), and the initial box's response of each: the reasons, empty
// where a channel can be bounded.
std::array<std::string, 4> channel_conditions(std::array<ChannelData, 4>& ch, const Scenario& s, const CertifyOptions& o,
                                              const std::string& violated) {
  const bool sgn = s.controller.type == ControllerType::dtsmc;
  const bool euler = s.sim.plant == PlantKind::euler;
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
  if (euler) {  // the scalar bands' own conditions, with the references at rest
    std::array<double, 4> S{}, e{};
    euler_bounds(ch, s, OuterEnvelope{}, sgn, undecided, S, e);
  }
  if (o.initial_box && o.initial_box->any()) {
    const std::array<std::array<double, 2>, 4> E = initial_errors(*o.initial_box, s.controller.gains);
    for (int c = 0; c < 4; ++c) {
      if (euler && undecided[c].empty()) undecided[c] = "an initial box on the Euler plant is not derived";
      if (!undecided[c].empty()) continue;
      ch[c].initial = initial_response(ch[c], s.sim.t_s, sgn, s.controller.design_model, E[c][0], E[c][1]);
    }
  }
  return undecided;
}

// The outer loop's enclosures over `steps` samples, where a channel needed reads them;
// none where no such channel can be bounded, or where the horizon is too long to store
// (those channels then undecided).
std::optional<std::array<outer::AxisEnclosure, 2>> outer_enclosures(const std::array<ChannelData, 4>& ch,
                                                                    const Scenario& s, const CertifyOptions& o,
                                                                    const std::array<bool, 4>& need, long steps,
                                                                    std::array<std::string, 4>& undecided) {
  bool any_outer = false;
  for (int c = 0; c < 4; ++c) any_outer = any_outer || (need[c] && reads_outer(ch, c) && undecided[c].empty());
  if (!any_outer) return std::nullopt;
  constexpr long kMaxSteps = 4000000;  // the enclosure stores 15 doubles a step and axis
  if (steps > kMaxSteps) {
    for (int c = 0; c < 4; ++c) {
      if (reads_outer(ch, c) && undecided[c].empty()) {
        undecided[c] = "the horizon has " + std::to_string(steps) + " samples, over the outer enclosure's " +
                       std::to_string(kMaxSteps);
      }
    }
    return std::nullopt;
  }
  const InitialBox b = o.initial_box ? *o.initial_box : InitialBox{};
  const bool tail = o.clock_horizon > 0.0;
  return std::array<outer::AxisEnclosure, 2>{outer::AxisEnclosure(s, 0, steps, o.phases, {b.x, b.x_dot}, tail),
                                             outer::AxisEnclosure(s, 1, steps, o.phases, {b.y, b.y_dot}, tail)};
}

// The bounds of what a flight logs (flown_rounding.hpp): each logged quantity is computed in
// binary64 from flown values whose errors the law's rounding bounds, so its bound is the exact
// one plus that computation's error, over Rounded forms of the same operations.
// e_c = q - r_flown: z's reference as evaluated; phi_d, theta_d as the law computed them.
double logged_e_bound(int c, double e, const LawRounding& R, const LawEnvelope& mission) {
  if (c == kChPsi) return e;  // psi - 0: exact
  const Affine r = c == kChZ ? Affine::symbol(mission.ref_pos[2].lo, mission.ref_pos[2].hi) : Affine::symbol(-1.0, 1.0);
  const double r_err = c == kChZ ? mission.ref_pos_err[2] : R.att_d_err[static_cast<std::size_t>(c - kChPhi)];
  const Rounded q(r + Affine::symbol(-e, e), 0.0), flown_r(r, r_err);
  return (Ball(e) + Ball((q - flown_r).err())).upper();
}

// The outer loop's quantities as measure_outer_envelope computes them from logged samples
// (index 0: phi_d and y, 1: theta_d and x): e = y - y_d; e_dot = y_dot - y_d_dot; r; r_dot = (r - r_prev) / t_s;
// d2 = |r_dot' - r_dot| / t_s; p = |r' - r_pred|; d2p = (r_pred - 2 r + r_prev) / t_s^2,
// each operand a form over the exact bounds (r_prev = r - t_s r_dot, ...) carrying its flown
// error (r, r_prev: att_d_err; r_pred: att_pred_err).
OuterEnvelope logged_outer(const OuterEnvelope& B, const LawRounding& R, const LawEnvelope& mission, double t_s) {
  OuterEnvelope L;
  const Rounded T(t_s);
  const Ball Tb(t_s);
  auto sym = [](double r) { return Affine::symbol(-r, r); };
  auto up = [](double exact, double err) { return (Ball(exact) + Ball(err)).upper(); };
  for (std::size_t i = 0; i < 2; ++i) {
    const std::size_t axis = 1 - i;
    const Affine ref = Affine::symbol(mission.ref_pos[axis].lo, mission.ref_pos[axis].hi);
    L.e[i] = up(B.e[i], (Rounded(ref + sym(B.e[i]), 0.0) - Rounded(ref, mission.ref_pos_err[axis])).err());
    const Affine vref = Affine::symbol(mission.ref_vel[axis].lo, mission.ref_vel[axis].hi);
    L.edot[i] = up(B.edot[i], (Rounded(vref + sym(B.edot[i]), 0.0) - Rounded(vref, mission.ref_vel_err[axis])).err());
    const double Er = R.att_d_err[i], Ep = R.att_pred_err[i];
    const Affine r = sym(B.r[i]), rate = sym(B.r_dot[i]);
    L.r[i] = up(B.r[i], Er);
    const Rounded r_dot = (Rounded(r, Er) - Rounded(r - rate.scale(Tb), Er)) / T;
    L.r_dot[i] = up(B.r_dot[i], r_dot.err());
    const Rounded r_dot1(rate + sym(B.d2[i]).scale(Tb), r_dot.err()), r_dot0(rate, r_dot.err());
    L.d2[i] = up(B.d2[i], ((r_dot1 - r_dot0) / T).err());
    L.p[i] = up(B.p[i], (Rounded(r, Er) - Rounded(r - sym(B.p[i]), Ep)).err());
    const Affine pred = r + rate.scale(Tb) + sym(B.d2p[i]).scale(Tb * Tb);
    const Rounded d2p = (Rounded(pred, Ep) - 2.0 * Rounded(r, Er) + Rounded(r - rate.scale(Tb), Er)) / (T * T);
    L.d2p[i] = up(B.d2p[i], d2p.err());
  }
  return L;
}

// The exact-arithmetic law's bands at the proven envelope: the inputs as proven, d without
// the rounding's eps. The envelope is invariant for that law too (the map is monotone in its
// inputs, and eps >= 0), so these are its certificate; on the Euler plant, the scalar bands
// with the outer loop's proven bounds.
std::array<double, 4> exact_bands(std::array<ChannelData, 4> ch, const PhaseContext& cx, const PhasedRun& run) {
  std::array<double, 4> b{};
  for (int c = 0; c < 4; ++c) {
    ch[c].eps = ch[c].rho_S = ch[c].rho_e = 0.0;
    if (cx.euler || !cx.use[c]) continue;
    std::array<double, 5> w = run.w[c];
    w[0] = ch[c].d;
    b[c] = channel_bound(ch[c].sums, w)[0];
    if (ch[c].initial[0] > 0.0) b[c] = (Ball(b[c]) + Ball(ch[c].initial[0])).upper();
  }
  if (cx.euler) {  // the exact map's prediction is its step: P = 0 (the flown one's P is the plant's rounding)
    std::array<std::string, 4> und;
    for (int c = 0; c < 4; ++c) und[c] = cx.use[c] ? "" : "unused";
    std::array<double, 4> e{};
    OuterEnvelope H = run.outer;
    H.p = {0.0, 0.0};
    euler_bounds(ch, cx.s, H, cx.sgn, und, b, e);
  }
  return b;
}

// Channel c's certificate from the phased run (header: certified, certified up to T_cert, or
// undecided with the reason).
ChannelCertificate channel_certificate(int c, const std::array<ChannelData, 4>& ch, const std::string& undecided,
                                       const PhasedRun& run, const Certificate& cert, bool euler,
                                       const LawEnvelope& mission, double exact_band) {
  ChannelCertificate cc;
  cc.channel = c;
  cc.spectral_radius = ch[c].sums.spectral_radius;
  cc.terms = ch[c].sums.terms;
  cc.reads_outer_loop = reads_outer(ch, c);
  if (!undecided.empty() || run.closed == 0) {
    cc.status = "undecided";
    cc.reason = !undecided.empty() ? undecided : run.why;
    return cc;
  }
  cc.band = run.bound.S[c];
  cc.exact_band = exact_band;
  cc.e_bound = run.bound.e[c];
  cc.rounding_S = run.rounding.S_err[static_cast<std::size_t>(c)];
  const int u = c == kChZ ? kUt : kTauPhi + c - kChPhi;
  cc.rounding_eps = (Ball(run.rounding.u_err[static_cast<std::size_t>(u)]) / Ball(ch[c].inertia)).upper();
  cc.logged_band = (Ball(*cc.band) + Ball(cc.rounding_S)).upper();
  if (euler) cc.rounding_step = step_rounding_of_S(run.rounding, c, ch[c].lambda);
  cc.logged_e_bound = logged_e_bound(c, *cc.e_bound, run.rounding, mission);
  cc.torque_bound = run.tau[c];
  cc.inputs = run.w[c];
  if (!euler) {
    cc.disturbance_part = channel_bound(ch[c].sums, {ch[c].d, 0, 0, 0, 0})[0];
    cc.remainder_part = *cc.band - cc.disturbance_part;  // with a box, the start's response among it
  }
  cc.status = "certified";
  cc.until = !cc.reads_outer_loop ? std::numeric_limits<double>::infinity() : cert.T_all > 0.0 ? cert.T_all : cert.T_cert;
  cc.all_time = !cc.reads_outer_loop || cert.T_all > 0.0;
  if (cc.reads_outer_loop && run.closed < cert.phases) {
    cc.status = "certified up to T_cert";
    cc.reason = "the proof ends at T_cert = " + value_unit(cert.T_cert, "s") + " of " + value_unit(cert.T, "s") + ": " + run.why;
  }
  return cc;
}

}  // namespace

Certificate certify(const Scenario& s, const std::vector<int>& channels, const CertifyOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  if (!(o.tail_tolerance > 0.0 && o.tail_tolerance < 1.0)) {  // the tails' geometric series needs ||A^M|| < 1
    throw std::invalid_argument("certify: the tail tolerance must lie in (0, 1)");
  }
  if (o.phases < 1) throw std::invalid_argument("certify: at least one phase");
  if (o.initial_box) validate(*o.initial_box);
  Certificate cert;
  std::string violated;
  cert.assumptions = restrictions(s, violated, o.initial_box);
  cert.initial_box = o.initial_box;
  const Trajectory traj = simulate(s);
  for (const Sample& smp : traj.samples) {
    for (int c = 0; c < 4; ++c) cert.nominal_max_abs_S[c] = std::max(cert.nominal_max_abs_S[c], std::abs(smp.ctrl.S[c]));
  }
  cert.nominal_outer = measure_outer_envelope(traj, s);
  cert.T = o.horizon > 0.0 ? o.horizon : s.sim.T;
  const bool sgn = s.controller.type == ControllerType::dtsmc;
  const bool euler = s.sim.plant == PlantKind::euler;
  std::array<ChannelData, 4> ch = channel_data(s);
  const LawEnvelope mission = mission_envelope(s, cert.T);
  for (ChannelData& d : ch) d.eta = mission.eta;
  ch[kChZ].ref_speed = mission.ref_vel[2].hi;
  for (int c = 0; c < 4; ++c) {
    cert.assumptions.push_back({std::string("d_") + kChannelNames[c], value_unit(ch[c].d, c == 0 ? "m/s^2" : "rad/s^2"),
                                "checked", "the bound of Assumption 1, from the scenario's disturbance model"});
  }
  cert.assumptions.push_back({"max |z_d_ddot|", value_unit(mission_acc_bound(s.mission.axes[2]), "m/s^2"), "proven",
                              "the exact maximum (10 / sqrt 3) |dz| / T^2 of each quintic segment, rounded up"});
  std::array<std::string, 4> undecided = channel_conditions(ch, s, o, violated);
  const bool box = o.initial_box && o.initial_box->any();
  const std::array<bool, 4> need = needed(ch, channels);
  const long steps = static_cast<long>(std::ceil(cert.T / s.sim.t_s)) + 1;  // the samples t_k <= T
  std::optional<std::array<outer::AxisEnclosure, 2>> enc = violated.empty()
      ? outer_enclosures(ch, s, o, need, steps, undecided) : std::nullopt;
  // The phases closed in order (header), over the channels that can be bounded; a channel
  // whose check fails in the first phase is set aside with its dependents, and the run restarted.
  PhasedRun run;
  RoundingCache rounding_cache;
  PhaseContext cx{s, sgn, euler, {}, nullptr, o, mission, &rounding_cache};
  for (int restart = 0; restart < 5; ++restart) {
    propagate_undecided(ch, undecided);
    bool outer_used = false;
    for (int c = 0; c < 4; ++c) {
      cx.use[c] = undecided[c].empty() && need[c];
      outer_used = outer_used || (cx.use[c] && reads_outer(ch, c));
    }
    if (enc) {
      for (outer::AxisEnclosure& a : *enc) a.reset();
    }
    cx.enc = outer_used && enc ? &*enc : nullptr;
    const int phases = cx.enc ? cx.enc->front().phases() : 1;
    run = run_phases(ch, cx, phases, cert.iterations);
    cert.phases = phases;
    if (run.saturation && run.culprit >= 0) cert.saturating.push_back(run.culprit);
    if (run.closed > 0 || run.culprit < 0) break;
    undecided[run.culprit] = run.why;  // the first phase failed on this channel's check
  }
  if (!cx.enc) {
    cert.all_time = "no channel reading the outer loop is bounded";
  } else if (run.closed < cert.phases) {
    cert.all_time = "the proof ends before T";
  } else if (!(o.clock_horizon > cert.T)) {
    cert.all_time = "not asked for (clock horizon " + value_unit(o.clock_horizon, "s") + ")";
  } else {
    cert.all_time = close_tail(ch, cx, run, cert.iterations, o.clock_horizon);
    if (cert.all_time.empty()) cert.T_all = o.clock_horizon;
    if (run.saturation && run.culprit >= 0) cert.saturating.push_back(run.culprit);
  }
  // How far the outer loop's enclosure, and with it every channel reading it, is proven: 0 when
  // it is not built (no channel reading it can be bounded, or none is asked for).
  cert.T_cert = !cx.enc ? 0.0
                : run.closed == cert.phases ? cert.T
                                            : static_cast<double>(cx.enc->front().start(run.closed)) * s.sim.t_s;
  cert.outer = run.outer;
  cert.max_angle = run.ang;
  if (cx.enc && run.closed > 0) outer_assumptions(cert);
  cert.outer_logged = logged_outer(run.outer, run.rounding, cx.mission, s.sim.t_s);
  const std::array<double, 4> exact = exact_bands(ch, cx, run);
  for (int c : channels) cert.channels.push_back(channel_certificate(c, ch, undecided[c], run, cert, euler, cx.mission, exact[c]));
  cert.horizon = "every sample t_k <= T = " + value_unit(cert.T, "s") + " of the flight (t_k < T_cert where the proof ends "
                 "earlier; " + (cert.T_all > 0.0 ? "t_k <= T_all = " + value_unit(cert.T_all, "s") + " after the mission, "
                 "the outer loop proven to decay; " : "") + "for all time for a channel that reads no other), the flight starting " +
                 std::string(box ? "anywhere in the initial box (the reaching phase included)"
                                 : "on the reference (on the surface: reaching step 0)") +
                 "; between samples no bound is given";
  cert.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return cert;
}

}  // namespace vtol

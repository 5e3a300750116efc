#include "vtolverify/analysis/proofs/flown_rounding.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "vtolverify/analysis/proofs/rounded.hpp"  // before kernel.hpp: its tanh, sin, cos over Rounded
#include "vtolverify/model/controller.hpp"
#include "vtolverify/model/kernel.hpp"
#include "vtolverify/model/plant.hpp"
#include "vtolverify/model/disturbance.hpp"

namespace vtol {

namespace {

// A fresh symbol over [lo, hi] (an exact input) and over [-r, r].
Affine sym(const Range& r) {
  if (!(std::isfinite(r.lo) && std::isfinite(r.hi) && r.lo <= r.hi)) throw std::domain_error("rounding: an input range that is not finite");
  return Affine::symbol(r.lo, r.hi);
}
Affine sym(double r) {
  if (!(std::isfinite(r) && r >= 0.0)) throw std::domain_error("rounding: an input bound that is not finite");
  return Affine::symbol(-r, r);
}

// The law's parameters over Rounded: each an exact double. Disabled saturation limits (inf)
// become +-1e300, which no value in a finite box reaches, so the clamps are decided.
kernel::LawParams<Rounded, bool> rounded_params(const kernel::LawParams<double, bool>& P) {
  auto f = [](double v) { return Rounded(std::isfinite(v) ? v : std::copysign(1e300, v)); };
  kernel::LawParams<Rounded, bool> R;
  R.t_s = f(P.t_s);
  R.lx1 = f(P.lx1), R.lx2 = f(P.lx2), R.ly1 = f(P.ly1), R.ly2 = f(P.ly2);
  for (int c = 0; c < kChannelCount; ++c) {
    R.lam[c] = f(P.lam[c]), R.k1[c] = f(P.k1[c]), R.k2[c] = f(P.k2[c]), R.beta[c] = f(P.beta[c]);
  }
  R.h_pred = f(P.h_pred);
  R.ut_min = f(P.ut_min), R.ut_max = f(P.ut_max), R.tau_max = f(P.tau_max);
  const kernel::Body<double>& b = P.model;
  R.model = {f(b.m), f(b.g), f(b.I_x), f(b.I_y), f(b.I_z), f(b.w_phi), f(b.w_theta), f(b.w_psi)};
  R.tanh = P.tanh, R.ff_consistent = P.ff_consistent, R.vel_measured = P.vel_measured;
  R.rate_backward = P.rate_backward, R.any_consistent = P.any_consistent;
  return R;
}

// The law's inputs rebuilt from the envelope (LawEnvelope's comment), as affine forms.
struct LawInputs {
  Rounded X[kStateDim], pos[3], vel[3], pos1[3], vel1[3], prev_att[2];
};

LawInputs law_inputs(const Scenario& s, const LawEnvelope& env, const std::array<double, 2>& prev_err) {
  const Gains& G = s.controller.gains;
  const Ball T(s.sim.t_s);
  LawInputs in;
  Affine e_xy[2], edot_xy[2];
  for (std::size_t a = 0; a < 3; ++a) {
    const Affine p = sym(env.ref_pos[a]), v = sym(env.ref_vel[a]);
    const double A = env.ref_acc[a];
    in.pos[a] = Rounded(p, env.ref_pos_err[a]);
    in.vel[a] = Rounded(v, env.ref_vel_err[a]);
    // r(k+1) = r + t_s r_dot + (the Taylor remainder over t_s + eta) + eta r_dot
    const Ball Te = T + Ball(env.eta), V(std::max(std::abs(env.ref_vel[a].lo), std::abs(env.ref_vel[a].hi)));
    in.pos1[a] = Rounded(p + v.scale(T) + sym((Ball(A) * Te * Te / Ball(2.0) + Ball(env.eta) * V).upper()), env.ref_pos_err[a]);
    in.vel1[a] = Rounded(v + sym((Ball(A) * Te).upper()), env.ref_vel_err[a]);
    if (a < 2) {
      e_xy[a] = sym(env.e_xy[a]), edot_xy[a] = sym(env.edot_xy[a]);
      in.X[kX + static_cast<int>(a)] = Rounded(p + e_xy[a], 0.0);
      in.X[kXDot + static_cast<int>(a)] = Rounded(v + edot_xy[a], 0.0);
    }
  }
  // (25), (26): the law's phi_d, theta_d of these errors, as exact forms.
  const Affine att_d[2] = {e_xy[1].scale(Ball(G.lambda_y1)) + edot_xy[1].scale(Ball(G.lambda_y2)),
                           -(e_xy[0].scale(Ball(G.lambda_x1)) + edot_xy[0].scale(Ball(G.lambda_x2)))};
  for (int c = 0; c < kChannelCount; ++c) {
    const Affine S = sym(env.S[static_cast<std::size_t>(c)]), e = sym(env.e[static_cast<std::size_t>(c)]);
    const Affine edot = S - e.scale(Ball(G.lambda[c]));
    Affine r, rd;  // the reference and its rate as the law forms them
    if (c == kChZ) {
      r = in.pos[2].form(), rd = in.vel[2].form();
    } else if (c != kChPsi) {
      const Affine rate = sym(env.att_rate[static_cast<std::size_t>(c - 1)]);
      r = att_d[c - 1], rd = rate;
      in.prev_att[c - 1] = Rounded(att_d[c - 1] - rate.scale(T), prev_err[static_cast<std::size_t>(c - 1)]);
    }
    in.X[kChannelCoordinate[c]] = Rounded(r + e, 0.0);
    in.X[kChannelRate[c]] = Rounded(rd + edot, 0.0);
  }
  return in;
}

// One evaluation of the law at the envelope, the previous phi_d, theta_d carrying prev_err.
struct Evaluation {
  LawInputs in;
  kernel::LawOut<Rounded> out;
};
Evaluation evaluate(const Scenario& s, const kernel::LawParams<Rounded, bool>& P, const LawEnvelope& env,
                    const std::array<double, 2>& prev_err) {
  Evaluation ev{law_inputs(s, env, prev_err), {}};
  kernel::LawMemory<Rounded> mem;
  mem.first = false;  // a sample after the first: the backward differences are formed
  for (std::size_t i = 0; i < 2; ++i) mem.prev_att[i] = ev.in.prev_att[i];
  kernel::law_step(P, mem, ev.in.X, kernel::trig(ev.in.X), ev.in.pos, ev.in.vel, ev.in.pos1, ev.in.vel1, ev.out);
  return ev;
}

// The Euler plant's step (19)-(24), X + t_s f(X, U, delta) (design_model.cpp: per component,
// the product then the sum), over Rounded at the flown state X and input U (exact inputs of
// the step: their own errors are the law's), each delta_c in [-d_c, d_c]: per component the
// step's rounding.
std::array<double, kStateDim> step_rounding(const Scenario& s, const Rounded* X, const Rounded* U) {
  const kernel::Body<double> b = kernel_body(s.plant);
  const kernel::Body<Rounded> body{b.m, b.g, b.I_x, b.I_y, b.I_z, b.w_phi, b.w_theta, b.w_psi};
  Rounded dist[kChannelCount], f[kStateDim];
  for (int c = 0; c < kChannelCount; ++c) {
    const double d = s.disturbance.ch[c].bound();
    dist[c] = Rounded::input(-d, d);
  }
  kernel::plant_rhs(body, dist, X, U, f, kernel::trig(X));
  const Rounded t_s(s.sim.t_s);
  std::array<double, kStateDim> rho{};
  for (int i = 0; i < kStateDim; ++i) rho[static_cast<std::size_t>(i)] = (X[i] + t_s * f[i]).err();
  return rho;
}

}  // namespace

LawRounding law_rounding(const Scenario& s, const LawEnvelope& env) {
  const kernel::LawParams<Rounded, bool> P = rounded_params(law_params(s.controller, s.model(), s.sim.t_s));
  // phi_d, theta_d read only the state (25), (26): their error is that of the first pass,
  // which the second reads as the previous sample's.
  const Evaluation first = evaluate(s, P, env, {0.0, 0.0});
  LawRounding r;
  r.att_d_err = {first.out.att_d[0].err(), first.out.att_d[1].err()};
  const Evaluation ev = evaluate(s, P, env, r.att_d_err);
  const kernel::LawOut<Rounded>& out = ev.out;
  for (int i = 0; i < kInputDim; ++i) {
    r.u_err[static_cast<std::size_t>(i)] = out.u_cmd[i].err();
    r.u_mag[static_cast<std::size_t>(i)] = out.u_cmd[i].mag();
  }
  for (int c = 0; c < kChannelCount; ++c) r.S_err[static_cast<std::size_t>(c)] = out.S[c].err();
  r.att_pred_err = {out.att_pred[0].err(), out.att_pred[1].err()};
  Rounded U[kInputDim];
  for (int i = 0; i < kInputDim; ++i) {  // the flown input: within its err of the exact law's, an exact input of the step
    const double e = out.u_applied[i].err();
    U[i] = Rounded(out.u_applied[i].form() + Affine::symbol(-e, e), 0.0);
  }
  r.step_err = step_rounding(s, ev.in.X, U);
  return r;
}

namespace {

// The exact r(t) of one axis at the flown instant t (a double), and the error of the flown
// evaluation at(t) against it, per position and velocity.
std::array<double, 2> point_error(const AxisPlan& axis, double t_flown) {
  const Ball t(t_flown);
  double held = axis.initial;
  Rounded p(held), v(0.0);
  for (const Segment& seg : axis.segments) {
    if (t.le(Ball(seg.t_start)) && !(Ball(seg.t_start).le(t))) break;  // t < t_start
    if (Ball(seg.t_end).le(t)) {  // t >= t_end
      held = seg.to;
      p = Rounded(held);
      continue;
    }
    if (!(Ball(seg.t_start).le(t) && t.le(Ball(seg.t_end)))) {
      throw std::domain_error("rounding: a sample time not placed against a segment end");
    }
    Rounded acc;
    quintic_sample(held, seg, Rounded(t, 0.0), p, v, acc);
    break;
  }
  const AxisSample f = axis.at(t_flown);
  return {(abs(Ball(f.pos) - p.x())).upper(), (abs(Ball(f.vel) - v.x())).upper()};
}

}  // namespace

ReferenceRounding reference_rounding(const Mission& m, double t_s, double t_max) {
  if (!(t_max >= 0.0) || !std::isfinite(t_max) || !(t_s > 0.0)) {
    throw std::domain_error("rounding: the horizon must be finite and >= 0, t_s > 0");
  }
  // The exact reference is r at the flown instant t^_k = fl(k t_s) (as the outer enclosure's
  // and the certificate's reference bounds take it), so both programs read the same double t
  // and pick the same branch. Away from the segments' ends (by kMargin, where the pieces'
  // balls are decided) the quintic over Rounded, on sub-pieces (the dependency widening
  // shrinks with their width); the few samples within kMargin of an end one by one, exactly.
  constexpr double kMargin = 1e-9;  // s
  constexpr int kPieces = 256;
  ReferenceRounding out;
  for (std::size_t a = 0; a < 3; ++a) {
    const AxisPlan& axis = m.axes[a];
    auto keep = [&](const std::array<double, 2>& e) {
      out.pos[a] = std::max(out.pos[a], e[0]);
      out.vel[a] = std::max(out.vel[a], e[1]);
    };
    double held = axis.initial;
    for (const Segment& seg : axis.segments) {
      const double lo = std::max(seg.t_start + kMargin, 0.0), hi = std::min(seg.t_end - kMargin, t_max + t_s);
      for (int i = 0; i < kPieces && lo < hi; ++i) {
        const double a0 = lo + (hi - lo) * i / kPieces, a1 = i + 1 == kPieces ? hi : lo + (hi - lo) * (i + 1) / kPieces;
        Rounded p, v, acc;
        quintic_sample(held, seg, Rounded::input(a0, std::max(a0, a1)), p, v, acc);
        keep({p.err(), v.err()});
      }
      for (const double end : {seg.t_start, seg.t_end}) {
        const double k0 = std::max(0.0, std::floor((end - kMargin) / t_s) - 1.0), k1 = std::ceil((end + kMargin) / t_s) + 1.0;
        for (double k = k0; k <= k1 && k * t_s <= t_max + t_s; k += 1.0) keep(point_error(axis, k * t_s));
      }
      held = seg.to;
    }
  }
  return out;
}

}  // namespace vtol

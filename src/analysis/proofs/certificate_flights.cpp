// The certificate's closed forms and what flights are measured against it
// (certificate.hpp): the initial box, one channel's sums and bounds, the Euler model's band,
// the outer loop's envelope of a flight and its ratio to the certified one, and the
// certificate as JSON. The proof itself is certificate.cpp.
#include "vtolverify/analysis/proofs/certificate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <nlohmann/json.hpp>

#include "analysis/proofs/envelope.hpp"
#include "vtolverify/analysis/linear/admissibility.hpp"
#include "vtolverify/analysis/proofs/interval.hpp"

namespace vtol {

using namespace envelope;  // value_unit and the envelopes field by field

bool InitialBox::any() const {
  for (const InitialBoxField& f : kInitialBoxFields) {
    if (this->*f.width != 0.0) return true;
  }
  return false;
}

std::array<double, 12> initial_offsets(const Scenario& s) {
  const std::array<AxisSample, 3> r0 = s.mission.at(0.0);
  const StateVec& X = s.initial_state;
  return {X[kX] - r0[0].pos,    X[kY] - r0[1].pos,    X[kZ] - r0[2].pos, X[kXDot] - r0[0].vel,
          X[kYDot] - r0[1].vel, X[kZDot] - r0[2].vel, X[kPhi],           X[kTheta],
          X[kPsi],              X[kPhiDot],           X[kThetaDot],      X[kPsiDot]};
}

void validate(const InitialBox& b) {
  for (const InitialBoxField& f : kInitialBoxFields) {
    const double v = b.*f.width;
    if (!(v >= 0.0) || !std::isfinite(v)) {
      char buf[48];
      std::snprintf(buf, sizeof buf, "%.6g", v);
      throw std::invalid_argument(std::string("the initial box's ") + f.name + " must be a finite half-width >= 0, got " + buf);
    }
  }
  for (std::size_t i : kInitialBoxAngles) {
    const InitialBoxField& f = kInitialBoxFields[i];
    if (!(b.*f.width < std::numbers::pi / 2.0)) {
      throw std::invalid_argument(std::string("the initial box's ") + f.name + " = " + value_unit(b.*f.width, "rad") +
                                  " reaches pi/2");
    }
  }
}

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

double mission_acc_bound(const AxisPlan& axis, double t0, double t1) {
  Ball best;
  double from = axis.initial;
  const Ball peak = Ball(10.0) / sqrt(Ball(3.0));  // max |60 s (1 - s)(1 - 2 s)| on [0, 1]
  for (const Segment& seg : axis.segments) {
    const Ball D = Ball(seg.t_end) - Ball(seg.t_start);
    if (seg.t_end >= t0 && seg.t_start <= t1) best = max(best, peak * abs(Ball(seg.to) - Ball(from)) / (D * D));
    from = seg.to;
  }
  return best.upper();
}

OuterEnvelope measure_outer_envelope(const Trajectory& traj, const Scenario& s, double t_max) {
  OuterEnvelope m;
  const auto& smp = traj.samples;
  const double t_s = s.sim.t_s;
  const bool consistent = s.controller.feedforward == Feedforward::consistent;
  for (std::size_t k = 0; k < smp.size() && smp[k].t <= t_max; ++k) {
    const Sample& a = smp[k];
    for (int i = 0; i < 2; ++i) {
      m.e[i] = std::max(m.e[i], std::abs(a.X[i == 0 ? kY : kX] - a.ref[i == 0 ? 1 : 0].pos));
      m.edot[i] = std::max(m.edot[i], std::abs(a.X[i == 0 ? kYDot : kXDot] - a.ref[i == 0 ? 1 : 0].vel));
      m.r[i] = std::max(m.r[i], std::abs(a.ctrl.att_d[i]));
      m.r_dot[i] = std::max(m.r_dot[i], std::abs(a.ctrl.att_d_dot[i]));
    }
    if (k + 1 >= smp.size()) break;
    const Sample& b = smp[k + 1];
    const Sample& prev = smp[k == 0 ? 0 : k - 1];
    std::array<double, 2> pred = {0.0, 0.0};
    if (consistent) {
      pred = predict_attitude_reference(s.controller.gains, s.model(), s.controller.velocity_error,
                                        s.controller.design_model, t_s, a.X,
                                        a.ctrl.u_applied[kUt], b.ref[0], b.ref[1],
                                        a.X[kX] - a.ref[0].pos, a.X[kY] - a.ref[1].pos);
    }
    for (int i = 0; i < 2; ++i) {
      m.d2[i] = std::max(m.d2[i], std::abs(b.ctrl.att_d_dot[i] - a.ctrl.att_d_dot[i]) / t_s);
      if (!consistent) continue;
      m.p[i] = std::max(m.p[i], std::abs(b.ctrl.att_d[i] - pred[i]));
      m.d2p[i] = std::max(m.d2p[i], std::abs(pred[i] - 2.0 * a.ctrl.att_d[i] + prev.ctrl.att_d[i]) / (t_s * t_s));
    }
  }
  return m;
}


double outer_ratio(const OuterEnvelope& meas, const OuterEnvelope& bound) {
  double worst = 0.0;
  const auto fm = fields(meas), fb = fields(bound);
  for (std::size_t f = 0; f < fm.size(); ++f) {
    for (int i = 0; i < 2; ++i) {
      const double v = (*fm[f])[i], h = (*fb[f])[i];
      if (v == 0.0) continue;
      worst = std::max(worst, h > 0.0 ? v / h : std::numeric_limits<double>::infinity());
    }
  }
  return worst;
}

double channel_tracking_error(const Sample& m, int c) {
  return c == kChZ ? m.X[kZ] - m.ref[2].pos : m.X[kPhi + c - kChPhi] - m.ctrl.att_d[static_cast<std::size_t>(c - kChPhi)];
}

FlightRatio flight_ratio(const Certificate& cert, const Trajectory& tr, const Scenario& s) {
  FlightRatio worst;
  // One bound against the flight's samples t_k <= until (t_k < until: strict).
  auto against = [&](const std::string& name, double bound, double until, bool strict, auto value) {
    const FlightPeak p = flight_peak(tr, until, strict, value);
    const double r = p.v == 0.0 ? 0.0 : bound > 0.0 ? p.v / bound : std::numeric_limits<double>::infinity();
    if (r > worst.ratio) worst = {r, name, p.t};
  };
  double outer_until = -1.0;
  bool outer_strict = false, ends = false;
  for (const ChannelCertificate& cc : cert.channels) {
    if (!cc.band) continue;
    const int c = cc.channel;
    const bool strict = cc.status != "certified";
    const std::string name = kChannelNames[c];
    if (cc.reads_outer_loop && cc.until >= outer_until) {
      outer_strict = cc.until == outer_until ? (outer_strict || strict) : strict;
      outer_until = cc.until;
    }
    against("|S_" + name + "|", cc.logged_band.value_or(*cc.band), cc.until, strict, [c](const Sample& m) { return m.ctrl.S[c]; });
    against("|e_" + name + "|", cc.logged_e_bound.value_or(*cc.e_bound), cc.until, strict, [c](const Sample& m) { return channel_tracking_error(m, c); });
    if (cc.torque_bound) {
      const int u = c == kChZ ? kUt : kTauPhi + c - kChPhi;
      against(c == kChZ ? std::string("|u_t|") : "|tau_" + name + "|", *cc.torque_bound, cc.until, strict,
              [u](const Sample& m) { return m.ctrl.u_cmd[u]; });
    }
    // A failure leaves the certificate when the first sample the flight did not reach is one
    // the bound covers: (k_last + 1) t_s, the formula T_cert is formed with. A solver's failure
    // is numerical, not the flight's: it says nothing about the certificate.
    const double next = tr.samples.empty() ? 0.0 : static_cast<double>(tr.samples.back().k + 1) * s.sim.t_s;
    const bool failed = tr.status == RunStatus::diverged || tr.status == RunStatus::attitude_singularity ||
                        tr.status == RunStatus::nonfinite;
    if (failed && (strict ? next < cc.until : next <= cc.until)) ends = true;
  }
  if (outer_until > 0.0 && cert.T_cert > 0.0) {
    const OuterEnvelope& logged = cert.logged_outer();
    against("|e_x|", logged.e[1], outer_until, outer_strict, [](const Sample& m) { return m.X[kX] - m.ref[0].pos; });
    against("|e_y|", logged.e[0], outer_until, outer_strict, [](const Sample& m) { return m.X[kY] - m.ref[1].pos; });
    against("|phi|", cert.max_angle[0], outer_until, outer_strict, [](const Sample& m) { return m.X[kPhi]; });
    against("|theta|", cert.max_angle[1], outer_until, outer_strict, [](const Sample& m) { return m.X[kTheta]; });
    const double until = outer_strict ? std::nextafter(outer_until, -std::numeric_limits<double>::infinity()) : outer_until;
    const double r = outer_ratio(measure_outer_envelope(tr, s, until), logged);
    if (r > worst.ratio) worst = {r, "the outer loop's enclosure", std::min(until, tr.samples.empty() ? 0.0 : tr.samples.back().t)};
  }
  if (ends) {
    worst.failed = true;
    worst.bound = std::string("the flight ends ") + to_string(tr.status) +
                  (worst.bound.empty() ? std::string() : " (largest ratio: " + worst.bound + ")");
    worst.t = tr.samples.empty() ? 0.0 : tr.samples.back().t;
  }
  return worst;
}

nlohmann::json to_json(const Certificate& c) {
  nlohmann::json j;
  auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  for (const ChannelCertificate& cc : c.channels) {
    const bool all_time = std::isinf(cc.until);
    j["channels"].push_back({{"channel", kChannelNames[cc.channel]},
                             {"status", cc.status},
                             {"certified_band", opt(cc.band)},
                             {"exact_band", opt(cc.exact_band)},
                             {"e_bound", opt(cc.e_bound)},
                             {"logged_band", opt(cc.logged_band)},
                             {"logged_e_bound", opt(cc.logged_e_bound)},
                             {"rounding", {{"held_acceleration", cc.rounding_eps}, {"logged_S", cc.rounding_S},
                                           {"plant_step_S", cc.rounding_step}}},
                             {"torque_bound", opt(cc.torque_bound)},
                             {"until", cc.band && !all_time ? nlohmann::json(cc.until) : nlohmann::json(nullptr)},
                             {"for_all_time", cc.band.has_value() && all_time},
                             {"after_the_mission", cc.band.has_value() && cc.all_time},
                             {"reason", cc.reason},
                             {"reads_outer_loop", cc.reads_outer_loop},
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
    nlohmann::json o;
    for (int i = 0; i < 2; ++i) {
      o[i == 0 ? "phi_d" : "theta_d"] = {{"e", e.e[i]}, {"r", e.r[i]}, {"r_dot", e.r_dot[i]}, {"d2", e.d2[i]},
                                          {"d2p", e.d2p[i]}, {"edot", e.edot[i]}, {"p", e.p[i]}};
    }
    return o;
  };
  j["outer_loop"] = {{"nominal", env(c.nominal_outer)}, {"certified", env(c.outer)}, {"logged", c.outer_logged ? env(*c.outer_logged) : nlohmann::json(nullptr)},
                     {"max_abs_phi", c.max_angle[0]}, {"max_abs_theta", c.max_angle[1]}};
  j["initial_box"] = nullptr;
  if (c.initial_box) {
    for (const InitialBoxField& f : kInitialBoxFields) j["initial_box"][f.name] = (*c.initial_box).*f.width;
  }
  j["T"] = c.T;
  j["T_cert"] = c.T_cert;
  j["T_all"] = c.T_all;
  j["all_time"] = c.T_all > 0.0 ? "proven" : c.all_time;
  j["phases"] = c.phases;
  j["iterations"] = c.iterations;
  nlohmann::json sat = nlohmann::json::array();
  for (int ch : c.saturating) sat.push_back(kChannelNames[ch]);
  j["saturating"] = sat;
  j["horizon"] = c.horizon;
  j["seconds"] = c.seconds;
  return j;
}

}  // namespace vtol

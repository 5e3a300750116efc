#include "vtolverify/studies/assess.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "vtolverify/output/format.hpp"
#include "vtolverify/io/files.hpp"
#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/analysis/linear/margins.hpp"
#include "vtolverify/sim/simulator.hpp"

namespace vtol {

namespace {


// A value as the report prints it (format.hpp), "none" where there is none.

AssessFlight fly(Scenario s, PlantKind plant) {
  s.sim.plant = plant;
  AssessFlight f;
  f.plant = plant;
  f.traj = simulate(s);
  std::array<std::optional<double>, kChannelCount> bands;
  for (int c = 0; c < kChannelCount; ++c) bands[c] = required_band(s, c);
  f.qsm = analyse_qsm(f.traj, bands);
  f.chatter = analyse_chattering(f.traj, s.sim.t_s);
  return f;
}

// Step 1 for channel c: the counted conditions on each model, their failures and radii.
void admissibility_of(ChannelAssessment& a, const std::vector<Condition>& conds, ControllerType law) {
  a.admissible_euler = a.admissible_zoh = true;
  for (const Condition& k : conds) {
    if (k.channel != kChannelNames[a.channel]) continue;
    if (k.id == "euler_spectral_radius") a.radius_euler = k.value;
    if (k.id == "zoh_spectral_radius") a.radius_zoh = k.value;
    const std::string name = k.id + " (" + k.reference + ")";
    if (!k.pass && decides_admissibility(k, law, LoopModel::euler)) {
      a.admissible_euler = false;
      a.failing_euler.push_back(name);
    }
    if (!k.pass && decides_admissibility(k, law, LoopModel::zoh)) {
      a.admissible_zoh = false;
      a.failing_zoh.push_back(name);
    }
  }
}

// Step 2: the end of the admissible interval from 10 us on the ZOH model, per channel
// (check-gains --max-ts's search, kMaxTsSearch).
void max_ts_of(std::vector<ChannelAssessment>& chans, const Scenario& s) {
  const TsSearch& g = kMaxTsSearch;
  for (const TsAdmissibility& t : admissible_ts(s, LoopModel::zoh, g.t_min, g.t_max, g.step, g.tol)) {
    const int c = channel_index(t.channel);
    if (c == kChannelCount) continue;  // "all"
    ChannelAssessment& a = chans[static_cast<std::size_t>(c)];
    if (!t.admissible.empty() && t.admissible.front().lo <= g.t_min) {
      a.max_ts = t.admissible.front().hi;
      a.max_ts_open = *a.max_ts >= g.t_max;
    }
    a.max_ts_limit = t.first_failing;
  }
}

// What keeps a channel's certificate from signing it off, the one rule of the verdict
// (certificate_caution) and of the certified-band column (certified_at): undecided, certified
// only in part, not after the mission, no band to hold it to, or a band beyond band_ratio.
enum class CertificateGap { none, undecided, partial, horizon_only, no_band, too_wide };
CertificateGap certificate_gap(const ChannelCertificate& cc, const std::optional<double>& band, double band_ratio) {
  if (cc.status == "undecided" || !cc.band) return CertificateGap::undecided;
  if (cc.status != "certified") return CertificateGap::partial;
  if (!cc.all_time) return CertificateGap::horizon_only;
  if (!band) return CertificateGap::no_band;
  return *cc.band > band_ratio * *band ? CertificateGap::too_wide : CertificateGap::none;
}

// The certificate's part of the sign-off at one t_s: "" when it holds, else why.
std::string certified_at(const ChannelCertificate& cc, const Scenario& s, double band_ratio) {
  const std::optional<double> band = required_band(s, cc.channel);
  switch (certificate_gap(cc, band, band_ratio)) {
    case CertificateGap::undecided: return "undecided: " + cc.reason;
    case CertificateGap::partial: return cc.status + ": " + cc.reason;
    case CertificateGap::horizon_only: return "not after the mission";
    case CertificateGap::no_band: return "no band exists";
    case CertificateGap::too_wide: return "certified band " + fmt(*cc.band / *band, "%.4g") + "x the band";
    case CertificateGap::none: break;
  }
  return "";
}

constexpr int kCertifiedTsPoints = 8;

// The certified-band column (assess.hpp, ChannelAssessment::certified_ts): the scenario's
// certificate at t_s, then one certificate per grid point while a channel still holds.
void certified_ts_of(Assessment& a, const Scenario& h) {
  std::array<bool, kChannelCount> open{};
  double end = h.sim.t_s;
  for (ChannelAssessment& c : a.channels) {
    if (!c.certificate) continue;
    const std::string why = certified_at(c.certificate->certificate, h, c.band_ratio);
    open[c.channel] = why.empty();
    if (why.empty()) {
      c.certified_ts = h.sim.t_s;
      if (c.max_ts) end = std::max(end, *c.max_ts);
    } else {
      c.certified_ts_limit = "at t_s = " + num(h.sim.t_s) + " s: " + why;
    }
  }
  for (int j = 1; j < kCertifiedTsPoints && end > h.sim.t_s && !stop_requested(); ++j) {
    if (std::none_of(open.begin(), open.end(), [](bool b) { return b; })) break;
    Scenario g = h;
    g.sim.t_s = h.sim.t_s * std::pow(end / h.sim.t_s, static_cast<double>(j) / (kCertifiedTsPoints - 1));
    const Certificate cert = certify(g, {kChZ, kChPhi, kChTheta, kChPsi});
    for (const ChannelCertificate& cc : cert.channels) {
      ChannelAssessment& c = a.channels[static_cast<std::size_t>(cc.channel)];
      if (!open[cc.channel]) continue;
      const std::string why = !c.max_ts || g.sim.t_s > *c.max_ts ? "beyond the admissible range"
                                                                 : certified_at(cc, g, c.band_ratio);
      if (why.empty()) {
        c.certified_ts = g.sim.t_s;
      } else {
        open[cc.channel] = false;
        c.certified_ts_limit = "at t_s = " + num(g.sim.t_s) + " s: " + why;
      }
    }
  }
}

// Step 5: the whole controller tuned for sign-off at the scenario's t_s (studies/tune.hpp): the
// law derived on the ZOH model, the consistent feed-forward where the scenario flies the
// printed one (errata E6: its prediction of the desired attitude is not the design model's),
// lambda searched, against the scenario's requirements, with the sign-off stage and the
// certificates (the repair must pass the same rules when assessed again).
TuneRun repair_of(const Scenario& s, const AssessOptions& o) {
  Scenario in = s;
  in.controller.design_model = DesignModel::zoh;
  in.controller.feedforward = Feedforward::consistent;
  TuneRunOptions to;
  to.search.objective = TuneObjective::band;
  to.search.budget = o.tune_budget;
  to.search.free_lambda = true;
  to.certify = true;
  to.figure_grid = 0;  // assess draws no admissible-region figure
  return run_tune(in, to);
}

// The channel's own loop against the requirements (margins.hpp): "" entries when met.
std::vector<std::string> loop_misses(const Scenario& s, int c) {
  std::vector<std::string> out;
  if (s.controller.type != ControllerType::dtqsmc) return out;  // no linearisation (margins.hpp)
  const double rho = perturbed_radius(s, c, {});
  if (rho > s.requirements.spectral_radius) {
    out.push_back("radius " + num(rho) + " > requirements.spectral_radius = " + num(s.requirements.spectral_radius));
  }
  const std::string m = margin_failure(s, c, s.requirements);
  if (!m.empty()) out.push_back(m + " (requirements.delay_margin " + num(s.requirements.delay_margin) + " t_s, gain_margin [" +
                                num(s.requirements.gain_margin_low) + ", " + num(s.requirements.gain_margin_high) + "])");
  return out;
}

std::string ratio_text(double v, double req) { return fmt(v / req, "%.4g") + "x the band " + num(req); }

}  // namespace

std::optional<double> required_band(const Scenario& s, int c) {
  if (s.requirements.band(c) > 0.0) return s.requirements.band(c);
  const Gains& G = s.controller.gains;
  const std::optional<double> b = qsm_band(s.controller.type, G.k1[c], G.k2[c], s.sim.t_s, s.disturbance.ch[c].bound());
  if (!b) return std::nullopt;
  return (1.0 + G.lambda[c] * s.sim.t_s / 2.0) * *b;
}

namespace {

// The certificate's part of the rule (header): "" when it signs the channel off.
std::string certificate_caution(const ChannelAssessment& c) {
  const ChannelVerdict& v = *c.certificate;
  const std::string ch = kChannelNames[c.channel], u = std::string(" ") + unit_of(c.channel);
  const ChannelCertificate& cc = v.certificate;
  switch (certificate_gap(cc, c.band, c.band_ratio)) {
    case CertificateGap::undecided: return "the certificate is undecided: " + cc.reason;
    case CertificateGap::partial: return "the certificate holds only " + cc.status + ": " + cc.reason;
    case CertificateGap::horizon_only: return "the certificate holds over the horizon, not after it: " + cc.reason;
    case CertificateGap::no_band:
    case CertificateGap::none: return "";
    case CertificateGap::too_wide: break;
  }
  // A witness is a lower bound of the supremum, which the certified band bounds from above (a
  // witness above it is a contradiction, judged before): it can exceed the band only when the
  // certified band does, and then it says how much of that is real.
  std::string why = "the certified band " + num(*cc.band) + u + " is " + ratio_text(*cc.band, *c.band) + " (> requirements.band_ratio)";
  if (v.falsifier) {
    why += "; an admissible disturbance reaches " + num(v.falsifier->witness_band) + u + ", " +
           ratio_text(v.falsifier->witness_band, *c.band) + " (witness_" + ch + ".csv replays it)";
  }
  return why;
}

}  // namespace

void judge_channel(ChannelAssessment& c, const AssessFlight& hybrid, bool certified) {
  const QsmResult& q = hybrid.qsm[c.channel];
  const std::string ch = kChannelNames[c.channel];
  const std::string which = c.band_from_requirement ? "the band required" : "the design band under the hold";
  if (!c.admissible_zoh) {
    c.verdict = "unsafe";
    c.reason = "the gains are not admissible on the ZOH model at this t_s: " + c.failing_zoh.front() +
               (c.failing_zoh.size() > 1 ? " and " + std::to_string(c.failing_zoh.size() - 1) + " more" : "");
  } else if (hybrid.traj.status != RunStatus::ok) {
    c.verdict = "unsafe";
    c.reason = std::string("the flight on the hybrid plant failed: ") + to_string(hybrid.traj.status) +
               (hybrid.traj.message.empty() ? "" : " (" + hybrid.traj.message + ")");
  } else if (c.certificate && c.certificate->contradiction) {
    // certify exits 1 on it: the proof or the flight is wrong, and nothing here can be signed off.
    c.verdict = "unsafe";
    c.reason = "CONTRADICTION: the witness's lower end " + num(c.certificate->falsifier->witness_band) +
               " exceeds the certified band " + num(c.certificate->certificate.band.value_or(0.0)) + " " +
               unit_of(c.channel) + ": the proof or the flight is wrong (certify.md)";
  } else if (q.verdict == "not reached") {
    c.verdict = "unsafe";
    c.reason = "S_" + ch + " never reached " + which + " " + num(c.band) + " " + unit_of(c.channel) + " on the hybrid plant";
  } else if (!c.band) {
    c.verdict = "caution";
    c.reason = "no band exists for these gains (|k1| >= 1 or the reaching law does not contract)";
  } else if (!c.misses.empty()) {
    c.verdict = "caution";
    c.reason = "its loop misses a requirement: " + join(c.misses);
  } else if (q.verdict == "fails" && q.max_abs_after_reaching > c.band_ratio * *c.band) {
    c.verdict = "caution";
    c.reason = "on the hybrid plant S_" + ch + " leaves " + which + " after reaching it: max|S| " +
               num(q.max_abs_after_reaching) + " " + unit_of(c.channel) + ", " + ratio_text(q.max_abs_after_reaching, *c.band);
  } else if (const std::string why = c.certificate ? certificate_caution(c) : ""; !why.empty()) {
    c.verdict = "caution";
    c.reason = "the flight stays in " + which + "; " + why;
  } else {
    c.verdict = certified ? "ok" : "ok (not certified)";
    c.reason = "admissible on the ZOH model (radius " + num(c.radius_zoh) + ") and within its margins; after reaching it "
               "the hybrid flight stays within " + fmt(std::max(q.max_abs_after_reaching, 0.0) / *c.band, "%.4g") + "x " +
               which + " " + num(c.band) + " " + unit_of(c.channel);
    if (certified && c.certificate && c.certificate->certificate.band) {
      c.reason += "; certified for all time, no actuator saturating, band " + num(*c.certificate->certificate.band) +
                  " (" + fmt(*c.certificate->certificate.band / *c.band, "%.4g") + "x)";
    }
  }
}

OuterAssessment judge_outer(const std::vector<Condition>& conditions, const std::string& axis, ControllerType law,
                            const Requirements& r, const std::string& margin_miss) {
  OuterAssessment o;
  o.axis = axis;
  const Condition *eu = nullptr, *zo = nullptr, *zeta = nullptr;
  for (const Condition& c : conditions) {
    if (c.channel != axis) continue;
    if (c.id == "cascade_euler_spectral_radius") eu = &c;
    if (c.id == "cascade_zoh_spectral_radius") zo = &c;
    if (c.id == "cascade_damping_ratio") zeta = &c;
  }
  if (eu) o.radius_euler = eu->value;
  if (zo) o.radius_zoh = zo->value;
  if (zeta && zeta->limit) o.damping = zeta->value;
  if (!zo || !bears_on(zo->laws, law)) {
    o.verdict = "caution";
    o.reason = "the " + axis + " cascade is analysed for the tanh law's linearisation only: not for this law";
  } else if (!zo->pass) {
    o.verdict = "unsafe";
    o.reason = "the " + axis + " cascade is unstable under the hold: radius " + fmt(o.radius_zoh, "%.10g") + " >= 1";
  } else {
    if (!zeta || !zeta->limit) o.damping = 1.0;  // no complex pair: no mode oscillates (header)
    const std::string stable = "the " + axis + " cascade is stable under the hold (radius " + fmt(o.radius_zoh, "%.10g") +
                               ", zeta " + num(o.damping) + ")";
    std::vector<std::string> miss;
    if (o.damping < r.damping_ratio) {
      miss.push_back("nearly undamped: zeta < requirements.damping_ratio = " + num(r.damping_ratio) + "; the outer gains decide it");
    }
    if (o.radius_zoh > r.spectral_radius) miss.push_back("radius > requirements.spectral_radius = " + num(r.spectral_radius));
    if (!margin_miss.empty()) miss.push_back(margin_miss);
    o.verdict = miss.empty() ? "ok" : "caution";
    o.reason = stable + (miss.empty() ? ", damped and within its margins" : " but " + join(miss));
  }
  return o;
}

void judge_region(OuterAssessment& o, const Certificate& region, double half_width) {
  for (const ChannelCertificate& cc : region.channels) {
    if (cc.status == "certified") continue;
    if (o.verdict == "ok") o.verdict = "caution";
    if (o.verdict == "caution") {
      o.reason += "; not certified from every start within +-" + num(half_width) + " m in x and y (requirements.region): " +
                  kChannelNames[cc.channel] + " " + cc.status + ", " + cc.reason;
    }
    return;
  }
  if (o.verdict == "ok") o.reason += "; certified from every start within +-" + num(half_width) + " m in x and y";
}

Assessment run_assessment(const Scenario& s, const AssessOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  Assessment a;
  a.scenario = s;
  a.options = o;
  a.conditions = check_gains(s);
  a.hybrid = fly(s, PlantKind::hybrid);
  a.euler = fly(s, PlantKind::euler);
  a.channels.resize(kChannelCount);
  for (int c = 0; c < kChannelCount; ++c) {
    ChannelAssessment& ch = a.channels[static_cast<std::size_t>(c)];
    ch.channel = c;
    ch.band = required_band(s, c);
    ch.band_from_requirement = s.requirements.band(c) > 0.0;
    ch.band_ratio = s.requirements.band_ratio;
    const Gains& G = s.controller.gains;
    ch.euler_band = qsm_band(s.controller.type, G.k1[c], G.k2[c], s.sim.t_s, s.disturbance.ch[c].bound());
    ch.misses = loop_misses(s, c);
    admissibility_of(ch, a.conditions, s.controller.type);
  }
  max_ts_of(a.channels, s);
  a.outer = {judge_outer(a.conditions, "x", s.controller.type, s.requirements, margin_failure(s, kLoopX, s.requirements)),
             judge_outer(a.conditions, "y", s.controller.type, s.requirements, margin_failure(s, kLoopY, s.requirements))};
  if (o.certify && !stop_requested()) {
    Scenario h = s;
    h.sim.plant = PlantKind::hybrid;
    CertifyRunOptions co;
    co.falsifier.trials = o.falsifier_trials;
    co.falsifier.budget = o.falsifier_budget;
    co.falsifier.threads = std::max(1, o.threads);
    a.certify = run_certify(h, co);
    for (const ChannelVerdict& v : a.certify->channels) {
      std::optional<ChannelVerdict>& slot = a.channels[static_cast<std::size_t>(v.channel)].certificate;
      slot = v;
      if (!v.certificate.all_time && v.certificate.reason.empty()) slot->certificate.reason = a.certify->certificate.all_time;
    }
    a.interrupted = a.certify->interrupted;
    if (s.requirements.region > 0.0 && !stop_requested()) {
      CertifyOptions box;
      box.initial_box = InitialBox{};
      box.initial_box->x = box.initial_box->y = s.requirements.region;
      a.region = certify(h, {kChZ, kChPhi, kChTheta, kChPsi}, box);
      for (OuterAssessment& axis : a.outer) judge_region(axis, *a.region, s.requirements.region);
    }
    if (!stop_requested()) certified_ts_of(a, h);
  }
  bool all_ok = true;
  for (ChannelAssessment& ch : a.channels) {
    judge_channel(ch, a.hybrid, o.certify);
    all_ok = all_ok && ch.verdict.rfind("ok", 0) == 0;
  }
  if (o.tune && !all_ok && !stop_requested()) {
    a.tune = repair_of(s, o);
    for (const ChannelTune& t : a.tune->result.channels) {
      ChannelAssessment& ch = a.channels[static_cast<std::size_t>(t.channel)];
      if (ch.verdict.rfind("ok", 0) != 0) ch.repair = t;
    }
  }
  a.interrupted = a.interrupted || stop_requested();
  a.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return a;
}

bool any_unsafe(const Assessment& a) {
  return std::any_of(a.channels.begin(), a.channels.end(), [](const ChannelAssessment& c) { return c.verdict == "unsafe"; }) ||
         std::any_of(a.outer.begin(), a.outer.end(), [](const OuterAssessment& o) { return o.verdict == "unsafe"; });
}

}  // namespace vtol

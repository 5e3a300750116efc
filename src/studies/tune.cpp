#include "vtolverify/studies/tune.hpp"

#include <algorithm>
#include <vector>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "vtolverify/analysis/measures/chattering.hpp"
#include "vtolverify/io/files.hpp"
#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/sim/simulator.hpp"

#include "vtolverify/output/format.hpp"

namespace vtol {

namespace {



bool sliding(const Condition& c) { return channel_index(c.channel) < kChannelCount; }

bool counted(const Condition& c, ControllerType law) {
  return sliding(c) && decides_admissibility(c, law, LoopModel::zoh);
}

TuneCompared make_set(const std::string& name, const Scenario& s) {
  TuneCompared set{name, s, check_gains(s), {}, std::nullopt};
  for (const Condition& c : set.conditions) {
    if (counted(c, s.controller.type)) set.counted.push_back(c);
  }
  return set;
}

Scenario with_preset(const Scenario& s, const std::string& preset) {
  Scenario p = s;
  apply_gain_preset(p, preset);
  return p;
}

// The tuned scenario's flight: max|S| per channel after the first second, saturation shares.
void fly(TuneRun& run) {
  const Scenario& s = run.sets[0].scenario;
  const Trajectory tr = simulate(s);
  run.flown = true;
  run.flight_status = to_string(tr.status);
  for (const Sample& smp : tr.samples) {
    if (smp.t < 1.0) continue;
    for (int c = 0; c < kChannelCount; ++c) run.flight_max_S[c] = std::max(run.flight_max_S[c], std::abs(smp.ctrl.S[c]));
  }
  const auto chat = analyse_chattering(tr, s.sim.t_s);
  for (int i = 0; i < kInputDim; ++i) run.saturation_fraction[i] = chat[i].saturation_fraction;
}

// tuned band / the better of (84)'s and (86)'s, where all are certified.
std::optional<double> factor(const TuneRun& run, int c) {
  const std::optional<double> t = run.sets[0].band(c), a = run.sets[1].band(c), b = run.sets[2].band(c);
  if (!t || (!a && !b)) return std::nullopt;
  const double best = a && b ? std::min(*a, *b) : (a ? *a : *b);
  return best > 0.0 ? std::optional<double>(*t / best) : std::nullopt;
}

}  // namespace

std::vector<RequirementCheck> signoff_requirements(const Scenario& s, const std::optional<Certificate>& cert,
                                                   const std::optional<Certificate>& region) {
  std::vector<RequirementCheck> out(4);
  out[0].key = "certificate";
  out[1].key = "saturation";
  out[2].key = "region";
  out[3].key = "all_time";
  if (!cert) {
    for (RequirementCheck& r : out) {
      r.evaluated = false;
      r.note = "not evaluated: no certificate computed";
    }
    return out;
  }
  // certificate: the least share of the horizon a channel's bounds reach (1: all of [0, T]).
  RequirementCheck& c = out[0];
  c.relation = ">=";
  c.required = 1.0;
  c.value = 1.0;
  for (const ChannelCertificate& cc : cert->channels) {
    const double reach = cc.status == "certified" ? 1.0 : (cc.status == "undecided" ? 0.0 : std::min(1.0, cc.until / cert->T));
    if (reach < c.value) {
      c.value = reach;
      c.loop = kChannelNames[cc.channel];
      c.note = cc.status + (cc.reason.empty() ? "" : ": " + cc.reason);
    }
  }
  c.met = c.value >= 1.0;
  c.slack = c.value - 1.0;
  if (c.met) c.note = "every channel certified over [0, " + fmt6(cert->T) + "] s";
  // all_time: the tail phase closed (certificate.hpp, "FOR ALL TIME"), where a channel reads the outer loop.
  RequirementCheck& a = out[3];
  a.relation = ">=";
  a.required = 1.0;
  bool reads = false;
  for (const ChannelCertificate& cc : cert->channels) reads = reads || cc.reads_outer_loop;
  if (!c.met) {
    a.evaluated = false;
    a.note = "not evaluated: a channel is not certified over the horizon (" + c.loop + ")";
  } else {
    a.met = !reads || cert->T_all > 0.0;
    a.value = a.met ? 1.0 : 0.0;
    a.slack = a.met ? 0.0 : -1.0;
    a.note = !reads ? "no channel reads the outer loop"
             : a.met ? "every channel certified for all time after the mission (t_k <= " + fmt6(cert->T_all) +
                           " s, the clock horizon): the outer loop decays"
                     : "not for all time: " + cert->all_time;
  }
  // saturation: the largest certified command over its limit.
  RequirementCheck& u = out[1];
  u.relation = "<=";
  u.required = 1.0;
  const Saturation& sat = s.controller.saturation;
  if (!c.met) {
    u.evaluated = false;
    u.note = "not evaluated: a channel is not certified (" + c.loop + ")";
  } else if (!sat.enabled) {
    u.met = true;
    u.note = "saturation disabled in the scenario";
  } else {
    for (const ChannelCertificate& cc : cert->channels) {
      const double limit = cc.channel == kChZ ? sat.u_t_max : sat.tau_max;
      const double ratio = cc.torque_bound ? *cc.torque_bound / limit : 0.0;
      if (ratio >= u.value) {
        u.value = ratio;
        u.loop = kChannelNames[cc.channel];
      }
    }
    u.met = u.value <= 1.0;
    u.slack = 1.0 - u.value;
    u.note = "the certified command over its limit (thrust: its upper end over u_t_max)";
  }
  // region: every channel certified from every start in the box.
  RequirementCheck& g = out[2];
  g.relation = ">=";
  g.required = s.requirements.region;
  if (g.required == 0.0) {
    g.met = true;
    g.note = "no region required";
    return out;
  }
  if (!region) {
    g.evaluated = false;
    g.note = "not evaluated: no region certificate computed";
    return out;
  }
  g.met = true;
  for (const ChannelCertificate& cc : region->channels) {
    if (cc.status == "certified") continue;
    g.met = false;
    g.loop = kChannelNames[cc.channel];
    g.note = cc.status + (cc.reason.empty() ? "" : ": " + cc.reason);
    break;
  }
  g.value = g.met ? s.requirements.region : 0.0;
  g.slack = g.met ? 0.0 : -1.0;
  if (g.met) g.note = "every channel certified from x, y within +-" + fmt6(s.requirements.region) + " m of the reference";
  return out;
}

namespace {

// The certificate as the judge of saturation (header of tune.hpp): the channel whose torque
// (thrust) the certificate finds may saturate, or -1.
int saturating_channel(const Certificate& c) { return c.saturating.empty() ? -1 : c.saturating.front(); }

// The certificate the sign-off reads: from the region's box when one is required (it holds for
// the start on the reference too), else on the reference.
Certificate signoff_certificate(const Scenario& s) {
  CertifyOptions co;
  if (s.requirements.region > 0.0) {
    co.initial_box = InitialBox{};
    co.initial_box->x = co.initial_box->y = s.requirements.region;
  }
  return certify(s, {kChZ, kChPhi, kChTheta, kChPsi}, co);
}

// Slows the reaching modes of the channels in `slow` together: c = k1 - t_s k2 of each moved
// from its searched value c0 towards kSlowestReaching with k2 held (below), f the least in
// [0, 1] found (a scan of kRepairSteps, then kRepairHalvings halvings) at which the
// certificate finds no torque or thrust that may saturate and each moved channel keeps its
// conditions and requirements (tune_point). Moving
// them together matters: slowing one grows its band and with it the coupling into the other's
// torque, so one at a time creeps. Returns nullopt when no f holds; `culprit` then
// names the channel that saturated last (-1: none, another condition failed).
constexpr double kSlowestReaching = 0.95;
constexpr int kRepairSteps = 16;
constexpr int kRepairHalvings = 4;

std::optional<Scenario> slow_reaching(const Scenario& base, const std::vector<int>& slow, TuneRun& run, int& culprit) {
  const double t_s = base.sim.t_s;
  auto at = [&](double f) {  // 1 - c = (1 - c0) ((1 - kSlowestReaching) / (1 - c0))^f
    Scenario t = base;
    Gains& g = t.controller.gains;
    for (int ch : slow) {
      const double c0 = g.k1[ch] - t_s * g.k2[ch];
      if (!(c0 < kSlowestReaching)) continue;
      const double c = 1.0 - (1.0 - c0) * std::pow((1.0 - kSlowestReaching) / (1.0 - c0), f);
      g.k1[ch] = c + t_s * g.k2[ch];
    }
    return t;
  };
  auto holds = [&](double f, int* who) {
    const Scenario t = at(f);
    const Gains& g = t.controller.gains;
    for (int ch : slow) {
      if (!tune_point(t, ch, g.lambda[ch], g.k1[ch], g.k2[ch], TuneObjective::band).feasible) return false;
    }
    ++run.signoff_certificates;
    const int ch = saturating_channel(signoff_certificate(t));
    if (who) *who = ch;
    return ch < 0;
  };
  // Too fast saturates a torque, too slow grows the bands until the angles (and the thrust)
  // do: scanned up from the searched gains in kRepairSteps geometric steps of 1 - c (the band's
  // factor 1 / (1 - c) grows evenly), the first that holds bisected against the one before.
  // When none holds, `culprit` is the channel that saturated at the first step.
  culprit = -1;
  double bad = 0.0, good = -1.0;
  for (int j = 1; j <= kRepairSteps && !stop_requested(); ++j) {
    const double f = static_cast<double>(j) / kRepairSteps;
    int who = -1;
    if (holds(f, &who)) {
      good = f;
      break;
    }
    bad = f;
    if (j == 1) culprit = who;
  }
  if (good < 0.0) return std::nullopt;
  for (int i = 0; i < kRepairHalvings && !stop_requested(); ++i) {
    const double mid = 0.5 * (bad + good);
    (holds(mid, nullptr) ? good : bad) = mid;
  }
  return at(good);
}

// Where the certificate finds a channel saturating, slow it, together with every channel
// found so far (slow_reaching); records what was moved in run.signoff_moves. nullopt: nothing
// moved (nothing saturates, or no slowing clears it).
std::optional<Scenario> repair_saturation(const Scenario& s, TuneRun& run) {
  if (s.controller.type != ControllerType::dtqsmc) return std::nullopt;
  ++run.signoff_certificates;
  int ch = saturating_channel(signoff_certificate(s));
  std::vector<int> slow;
  while (ch >= 0 && !stop_requested() && std::find(slow.begin(), slow.end(), ch) == slow.end()) {
    slow.push_back(ch);
    // phi and theta read each other through the outer loop (the attitude in the thrust's
    // direction, the coupling terms): slowed as a pair.
    const int twin = ch == kChPhi ? kChTheta : ch == kChTheta ? kChPhi : -1;
    if (twin >= 0 && std::find(slow.begin(), slow.end(), twin) == slow.end()) slow.push_back(twin);
    int culprit = -1;
    const std::optional<Scenario> t = slow_reaching(s, slow, run, culprit);
    if (!t) {
      ch = culprit;  // another channel saturates with these slowed: add it, or give up
      continue;
    }
    for (int c : slow) {
      const double before = s.controller.gains.k1[c] - s.sim.t_s * s.controller.gains.k2[c];
      const double after = t->controller.gains.k1[c] - s.sim.t_s * t->controller.gains.k2[c];
      run.signoff_moves.push_back(std::string(kChannelNames[c]) + ": c = k1 - t_s k2 from " + fmt6(before) + " to " +
                                  fmt6(after) + " (k1 " + fmt6(t->controller.gains.k1[c]) + ")");
    }
    return *t;
  }
  if (ch >= 0) {
    std::string names;
    for (int c : slow) names += std::string(names.empty() ? "" : ", ") + kChannelNames[c];
    run.signoff_moves.push_back("the certificate still finds " + std::string(kChannelNames[ch]) +
                                " saturating with the reaching modes of " + names + " slowed to c = " +
                                fmt6(kSlowestReaching) + ": the searched gains kept");
  }
  return std::nullopt;
}

}  // namespace

namespace {

AdmissibleMap admissible_map(const Scenario& s, int c, double lambda, double k2_max, int n) {
  AdmissibleMap m{n, lambda, std::log10(k2_max) - 7.0, std::log10(k2_max), {}};
  const double lo = m.log10_k2_lo, hi = m.log10_k2_hi;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double k1 = -1.0 + 2.0 * (i + 0.5) / n, lk2 = lo + (hi - lo) * j / (n - 1.0);
      const TunePoint p = tune_point(s, c, lambda, k1, std::pow(10.0, lk2), TuneObjective::margin);
      m.points.push_back({k1, lk2, p.feasible ? p.objective : std::numeric_limits<double>::quiet_NaN()});
    }
  }
  return m;
}

}  // namespace

TuneRun run_tune(const Scenario& s, const TuneRunOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  TuneRun run;
  run.input = s;
  run.options = o;
  run.result = tune(s, o.search);
  // The sign-off stage (header), then the outer gains again through the slowed inner loops,
  // twice at most (the outer change may move a torque again).
  for (int round = 0; round < 2 && o.certify && o.repair_saturation && !stop_requested(); ++round) {
    const std::optional<Scenario> moved = repair_saturation(run.result.tuned, run);
    if (!moved) break;
    const Scenario& repaired = *moved;
    for (int c = 0; c < kChannelCount; ++c) {
      run.result.channels[c].k1 = repaired.controller.gains.k1[c];
      run.result.channels[c].objective = tune_band(repaired.controller.gains.lambda[c], repaired.controller.gains.k1[c],
                                                   repaired.controller.gains.k2[c], s.sim.t_s, s.disturbance.bounds()[c],
                                                   s.controller.type == ControllerType::dtsmc, s.controller.design_model);
    }
    run.result.tuned = repaired;
    tune_outer(run.result, o.search);
  }
  run.sets = {make_set("tuned", run.result.tuned), make_set("paper84", with_preset(s, "paper84")),
              make_set("paper86", with_preset(s, "paper86"))};
  if (o.certify && !stop_requested()) {
    for (TuneCompared& set : run.sets) {
      if (!stop_requested()) set.certificate = certify(set.scenario, {kChZ, kChPhi, kChTheta, kChPsi}, CertifyOptions{});
    }
    if (!stop_requested() && s.requirements.region > 0.0) {
      CertifyOptions co;
      co.initial_box = InitialBox{};
      co.initial_box->x = co.initial_box->y = s.requirements.region;
      run.region_certificate = certify(run.sets[0].scenario, {kChZ, kChPhi, kChTheta, kChPsi}, co);
    }
    if (!stop_requested()) fly(run);
  }
  run.requirements = run.result.requirements;
  for (const RequirementCheck& r : signoff_requirements(run.sets[0].scenario, run.sets[0].certificate, run.region_certificate)) {
    run.requirements.push_back(r);
  }
  for (int c = 0; c < kChannelCount; ++c) {
    run.band_factor[static_cast<std::size_t>(c)] = factor(run, c);
    run.k2_max[static_cast<std::size_t>(c)] = tune_k2_max(run.input, c);
    if (o.figure_grid >= 2 && !stop_requested()) {  // an interrupted run draws no figure
      run.maps[static_cast<std::size_t>(c)] = admissible_map(run.input, c, run.result.tuned.controller.gains.lambda[c],
                                                             run.k2_max[static_cast<std::size_t>(c)], o.figure_grid);
    }
  }
  run.interrupted = stop_requested();
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}


}  // namespace vtol

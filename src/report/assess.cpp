#include "vtolverify/report/assess.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "report/format.hpp"
#include "vtolverify/io/files.hpp"
#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/sim/simulator.hpp"

namespace vtol {

namespace {

// --max-ts of check-gains: from 10 us to 100 ms, grid 0.1 ms, edges to 0.1 us.
constexpr double kTsMin = 1e-5, kTsMax = 0.1, kTsStep = 1e-4, kTsTol = 1e-7;

// A value as the report prints it (format.hpp), "none" where there is none.

AssessFlight fly(Scenario s, PlantKind plant) {
  s.sim.plant = plant;
  AssessFlight f;
  f.plant = plant;
  f.traj = simulate(s);
  const Gains& G = s.controller.gains;
  std::array<std::optional<double>, kChannelCount> bands;
  for (int c = 0; c < kChannelCount; ++c) {
    bands[c] = qsm_band(s.controller.type, G.k1[c], G.k2[c], s.sim.t_s, s.disturbance.ch[c].bound());
  }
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

// Step 2: the end of the admissible interval from kTsMin on the ZOH model, per channel.
void max_ts_of(std::vector<ChannelAssessment>& chans, const Scenario& s) {
  for (const TsAdmissibility& t : admissible_ts(s, LoopModel::zoh, kTsMin, kTsMax, kTsStep, kTsTol)) {
    const int c = channel_index(t.channel);
    if (c == kChannelCount) continue;  // "all"
    ChannelAssessment& a = chans[static_cast<std::size_t>(c)];
    if (!t.admissible.empty() && t.admissible.front().lo <= kTsMin) {
      a.max_ts = t.admissible.front().hi;
      a.max_ts_open = *a.max_ts >= kTsMax;
    }
    a.max_ts_limit = t.first_failing;
  }
}

// Step 5: the tuned gains on the ZOH-derived law at the scenario's t_s; the certificates of
// tune are the assessment's own business (step 4 judges the user's gains), so not asked.
TuneRun repair_of(const Scenario& s, const AssessOptions& o) {
  Scenario in = s;
  in.controller.design_model = DesignModel::zoh;
  TuneRunOptions to;
  to.search.objective = TuneObjective::band;
  to.search.budget = o.tune_budget;
  to.certify = false;
  return run_tune(in, to);
}

}  // namespace

void judge_channel(ChannelAssessment& c, const AssessFlight& hybrid, bool certified) {
  const QsmResult& q = hybrid.qsm[c.channel];
  const std::string ch = kChannelNames[c.channel];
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
    c.reason = "S_" + ch + " never reached the band " + num(c.band) + " " + unit_of(c.channel) + " on the hybrid plant";
  } else if (!c.band) {
    c.verdict = "caution";
    c.reason = "no band exists for these gains (|k1| >= 1 or the reaching law does not contract)";
  } else if (q.verdict == "fails") {
    c.verdict = "caution";
    c.reason = "on the hybrid plant S_" + ch + " leaves the band after reaching it: max|S| " +
               num(q.max_abs_after_reaching) + " > " + num(c.band) + " " + unit_of(c.channel);
  } else if (c.certificate && c.certificate->verdict == "fails (witness)") {
    c.verdict = "caution";
    c.reason = "the flight stays in the band, but an admissible disturbance drives |S_" + ch + "| to " +
               num(c.certificate->falsifier->witness_band) + " > " + num(c.band) + " " + unit_of(c.channel) +
               " (witness_" + ch + ".csv replays it)";
  } else if (c.certificate && c.certificate->verdict == "undecided") {
    c.verdict = "caution";
    c.reason = "the flight stays in the band; the certificate is undecided: " + c.certificate->certificate.reason;
  } else {
    c.verdict = certified ? "ok" : "ok (not certified)";
    c.reason = "admissible on the ZOH model (radius " + num(c.radius_zoh) + "), the hybrid flight stays within " +
               num(c.band) + " " + unit_of(c.channel) + " after reaching it" +
               (certified ? ", and the certified band is inside it" : "");
  }
}

OuterAssessment judge_outer(const std::vector<Condition>& conditions, const std::string& axis, ControllerType law) {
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
  } else if (!zeta || !zeta->limit) {
    o.verdict = zo->pass ? "caution" : "unsafe";
    o.reason = "the " + axis + " cascade has no complex outer pair under the hold (radius " + fmt(o.radius_zoh, "%.10g") +
               "): its damping is not defined";
  } else if (!zo->pass) {
    o.verdict = "unsafe";
    o.reason = "the " + axis + " cascade is unstable under the hold: radius " + fmt(o.radius_zoh, "%.10g") + " >= 1";
  } else if (o.damping < kOuterDampingMin) {
    o.verdict = "caution";
    o.reason = "the " + axis + " cascade is stable under the hold (radius " + fmt(o.radius_zoh, "%.10g") + ") but nearly undamped: " +
               "zeta = " + num(o.damping) + " < " + num(kOuterDampingMin) + "; the outer gains decide it";
  } else {
    o.verdict = "ok";
    o.reason = "the " + axis + " cascade is stable and damped under the hold: radius " + fmt(o.radius_zoh, "%.10g") + ", zeta = " +
               num(o.damping);
  }
  return o;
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
    ch.band = a.hybrid.qsm[c].band;
    admissibility_of(ch, a.conditions, s.controller.type);
  }
  max_ts_of(a.channels, s);
  a.outer = {judge_outer(a.conditions, "x", s.controller.type), judge_outer(a.conditions, "y", s.controller.type)};
  if (o.certify && !stop_requested()) {
    Scenario h = s;
    h.sim.plant = PlantKind::hybrid;
    CertifyRunOptions co;
    co.falsifier.trials = o.falsifier_trials;
    co.falsifier.budget = o.falsifier_budget;
    co.falsifier.threads = std::max(1, o.threads);
    a.certify = run_certify(h, co);
    for (const ChannelVerdict& v : a.certify->channels) a.channels[static_cast<std::size_t>(v.channel)].certificate = v;
    a.interrupted = a.certify->interrupted;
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

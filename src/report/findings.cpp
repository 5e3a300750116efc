#include "vtolverify/report/findings.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "report/format.hpp"
#include "vtolverify/report/paper_tables.hpp"
#include "vtolverify/report/robustness.hpp"

namespace vtol {

namespace {

using V = FindingVerdict;

// F1: the gain inequalities (34), (60)-(62).
V gain_inequalities(const ReportData& d) {
  std::vector<std::string> fails;
  int total = 0;
  for (const auto& [key, conds] : d.conditions) {
    for (const Condition& c : conds) {
      if (c.id != "k2_lower_bound" && c.id != "k2_ts_bound") continue;
      ++total;
      if (!c.pass) fails.push_back(key.gains + " t_s=" + ts_str(key.ts) + " " + c.channel + "." + c.id);
    }
  }
  if (fails.empty()) {
    return {"holds", "Both inequalities hold on every channel for (84) and (86) at t_s = 0.001, 0.005, 0.01 and 0.0125 s.", ""};
  }
  return {"fails", std::to_string(fails.size()) + " of " + std::to_string(total) + " inequalities fail.",
          "Failing: " + join(fails) + "."};
}

// F2: Theorem 1's hypothesis on k_z1, met by the paper's gains?
V theorem1_hypothesis(const ReportData& d) {
  std::vector<std::string> vals;
  bool all_met = true, proof_met = true;
  for (const auto& [key, conds] : d.conditions) {
    if (key.ts != kGridSampleTimes[0]) continue;  // k_z1 does not depend on t_s
    const Condition* c = find_condition(conds, "z", "k1_theorem");
    const Condition* q = find_condition(conds, "z", "k1_proof");
    all_met = all_met && c && c->pass;
    proof_met = proof_met && q && q->pass;
    vals.push_back("k_z1 = " + fmt(c ? c->value : NAN, "%g") + " (" + key.gains + ")");
  }
  return {all_met ? "holds" : "fails",
          "Theorem 1 asks for k_z1 < -1; the gains have " + join(vals, ", ") + ": " + (all_met ? "met" : "violated") +
              ", while the proof's k_z1 < 1 is " + (proof_met ? "met" : "violated") + ".",
          "Meeting k_z1 < -1 would make the reaching law unstable (|k_z1 - t_s k_z2| > 1): "
          "tests/test_admissibility.cpp, case 'Theorem 1 honoured' (errata E10)."};
}

// F3: convergence on S = 0 for any positive lambda: a counterexample at t_s = 2 / lambda_phi.
V convergence_any_lambda(const ReportData& d) {
  Scenario probe = cell_scenario(d.base, {"paper84", 2.0 / Gains::paper84().lambda[kChPhi]});
  const std::vector<Condition> probe_conds = check_gains(probe);  // held: find_condition points into it
  const Condition* general = find_condition(probe_conds, "phi", "lambda_convergence");
  return {general && !general->pass ? "fails" : "holds",
          "e(k+2) = (1 - t_s lambda) e(k+1) converges only for 0 < t_s lambda < 2 (errata E15): gains (84) at t_s = " +
              fmt(probe.sim.t_s, "%g") + " s give |1 - t_s lambda_phi| = " + fmt(general ? general->value : NAN, "%g") + ".",
          "The counterexample is check-gains condition phi.lambda_convergence at that t_s."};
}

// F4: convergence on S = 0 at the paper's gains and sample times.
V convergence_at_paper_settings(const ReportData& d) {
  std::vector<std::string> nonconv, alternating;
  for (const auto& [key, conds] : d.conditions) {
    for (const Condition& c : conds) {
      const std::string where = key.gains + " t_s=" + ts_str(key.ts) + " " + c.channel;
      if (c.id == "lambda_convergence" && !c.pass) nonconv.push_back(where);
      if (c.id == "lambda_monotone" && !c.pass) alternating.push_back(where + " (t_s lambda = " + fmt(c.value, "%g") + ")");
    }
  }
  return {nonconv.empty() ? "holds" : "fails",
          nonconv.empty() ? std::string("|1 - t_s lambda| < 1 on every channel, for both gain sets at all four t_s.")
                          : "Not convergent at " + std::to_string(nonconv.size()) + " channel-cells: " + join(nonconv) + ".",
          alternating.empty() ? std::string("No sign alternation anywhere.")
                              : "Convergent but alternating in sign (t_s lambda > 1): " + join(alternating) + "."};
}

// F5: stability of the Euler-designed loop on the true sampled-data plant (beyond the paper).
V zoh_stability(const ReportData& d) {
  std::vector<std::string> unstable;
  int cells = 0;
  double worst = 0.0, euler_worst = 0.0;
  std::string worst_where;
  for (const auto& [key, conds] : d.conditions) {
    for (const Condition& c : conds) {
      if (c.id == "euler_spectral_radius") euler_worst = std::max(euler_worst, c.value);
      if (c.id != "zoh_spectral_radius") continue;
      ++cells;
      if (c.value > worst) {
        worst = c.value;
        worst_where = key.gains + " t_s=" + ts_str(key.ts) + " " + c.channel;
      }
      if (c.pass) continue;
      const Condition* e = find_condition(conds, c.channel, "euler_spectral_radius");
      const int ch = channel_index(c.channel);
      const RunRecord* h = find_run(d, key.gains, key.ts, PlantKind::hybrid, ControllerType::dtqsmc, Feedforward::as_printed);
      std::string sat = h && ch < kChannelCount ? fmt(100 * h->chatter[ch].saturation_fraction, "%.0f") + " %" : "n/a";
      unstable.push_back(key.gains + " t_s=" + ts_str(key.ts) + " " + c.channel + ": " + fmt(c.value, "%.4f") +
                         (std::abs(c.value - 1.0) < 1e-9 ? " (marginal, eigenvalue on the unit circle)" : "") +
                         " vs Euler " + fmt(e ? e->value : NAN, "%.4f") + ", its input saturated " + sat +
                         " of the DTQSMC flight");
    }
  }
  if (unstable.empty()) {
    return {"holds", "Every channel has spectral radius < 1 for both gain sets at all four t_s (largest " + fmt(worst, "%.4f") + ").", ""};
  }
  return {"fails",
          std::to_string(unstable.size()) + " of " + std::to_string(cells) +
              " channel-cells are unstable under zero-order hold: spectral radius up to " + fmt(worst, "%.4f") + " (" +
              worst_where + "), against at most " + fmt(euler_worst, "%.4f") + " on the Euler model.",
          "Not < 1: " + join(unstable) + "."};
}

// F6-F11: the quasi-sliding band, per plant, feed-forward and controller. A run that
// stopped counts as a failure; a channel whose input was clamped on more than half of its
// samples is not a test of the reaching law (it is not in force), so it is counted apart.
V band_holds(const ReportData& d, PlantKind plant, Feedforward ff, ControllerType ctl) {
  int holds = 0, fails = 0, saturated = 0;
  std::vector<std::string> examples;
  for (const RunRecord& r : d.runs) {
    if (r.key.plant != plant || r.key.feedforward != ff || r.key.controller != ctl) continue;
    for (const QsmResult& q : r.qsm) {
      const std::string where = r.key.gains + " t_s=" + ts_str(r.key.ts) + " " + kChannelNames[q.channel];
      if (r.status != RunStatus::ok) {
        ++fails;
        if (examples.size() < 4) examples.push_back(where + ": run stopped (" + to_string(r.status) + ")");
      } else if (r.chatter[q.channel].saturation_fraction > 0.5) {
        ++saturated;
      } else if (q.verdict == "holds") {
        ++holds;
      } else {
        ++fails;
        if (examples.size() < 4) {
          examples.push_back(where + ": max|S| " + sig(q.max_abs_after_reaching, r.qsm_max_delta[q.channel]) +
                             " vs band " + (q.band ? fmt(*q.band, "%.3g") : "none"));
        }
      }
    }
  }
  return {fails > 0 ? "fails" : (holds > 0 ? "holds" : "not testable"),
          "Of the channel-runs, " + std::to_string(holds) + " hold, " + std::to_string(fails) + " fail and " +
              std::to_string(saturated) + " are not testable (input saturated on > 50 % of samples).",
          examples.empty() ? std::string() : "For example: " + join(examples) + "."};
}

// F12: the crossing property of the sgn law.
V sgn_crossing(const ReportData& d) {
  int crossing = 0, total = 0, saturated = 0;
  double lo = 1.0;
  std::string where;
  for (const RunRecord& r : d.runs) {
    if (r.key.controller != ControllerType::dtsmc || r.key.plant != PlantKind::euler ||
        r.key.feedforward != Feedforward::consistent || r.status != RunStatus::ok) {
      continue;
    }
    for (const QsmResult& q : r.qsm) {
      if (!q.reaching_step) continue;
      if (r.chatter[q.channel].saturation_fraction > 0.5) {
        ++saturated;
        continue;
      }
      ++total;
      crossing += q.sign_alternation_rate >= 0.99;
      if (q.sign_alternation_rate < lo) {
        lo = q.sign_alternation_rate;
        where = r.key.gains + " t_s=" + ts_str(r.key.ts) + " " + kChannelNames[q.channel];
      }
    }
  }
  return {total == 0 ? "not testable" : (crossing == total ? "holds" : "fails"),
          "The sign-alternation rate after reaching is >= 0.99 in " + std::to_string(crossing) + " of " +
              std::to_string(total) + " unsaturated channel-runs on the design model (consistent feed-forward).",
          "Lowest " + fmt(lo, "%.3f") + (where.empty() ? "" : " (" + where + ")") + "; " + std::to_string(saturated) +
              " channel-runs saturated (check-gains switching_authority: I k2 exceeds the torque limit)."};
}

// F13: tanh removes chattering. A torque chatters when its increments reverse on more than
// half of the samples and more than half of its power lies near the Nyquist frequency.
V tanh_removes_chattering(const ReportData& d) {
  auto chatters = [](const ChatterResult& c) { return c.increment_reversal_rate > 0.5 && c.nyquist_power_share > 0.5; };
  int sgn_chatter = 0, tanh_chatter = 0, pairs = 0, tv_lower = 0;
  std::vector<std::string> tanh_cells;
  for (const RunRecord& a : d.runs) {
    if (a.key.controller != ControllerType::dtqsmc || a.key.feedforward != Feedforward::as_printed) continue;
    const RunRecord* b = find_run(d, a.key.gains, a.key.ts, a.key.plant, ControllerType::dtsmc, a.key.feedforward);
    if (!b) continue;
    for (int i = kTauPhi; i <= kTauPsi; ++i) {
      ++pairs;
      sgn_chatter += chatters(b->chatter[i]);
      tv_lower += a.chatter[i].total_variation_per_s + a.tv_delta[i] < b->chatter[i].total_variation_per_s - b->tv_delta[i];
      if (chatters(a.chatter[i])) {
        ++tanh_chatter;
        tanh_cells.push_back(a.key.gains + " t_s=" + ts_str(a.key.ts) + " " + plant_name(a.key.plant) + " " + kInputNames[i] +
                             " (reversals " + fmt(a.chatter[i].increment_reversal_rate, "%.2f") + ", saturated " +
                             fmt(100 * a.chatter[i].saturation_fraction, "%.0f") + " %)");
      }
    }
  }
  return {tanh_chatter == 0 ? "holds" : "fails",
          "Of " + std::to_string(pairs) + " torque comparisons (law as printed, both plants), sgn chatters in " +
              std::to_string(sgn_chatter) + " and tanh in " + std::to_string(tanh_chatter) + ".",
          "tanh's total variation is lower beyond the repeats' resolution in " + std::to_string(tv_lower) + "." +
              (tanh_cells.empty() ? std::string() : " tanh chatters at: " + join(tanh_cells) + ".")};
}

// F14: tracking, cell by cell against the published values.
V tracking_as_published(const ReportData& d) {
  int cells = 0, at_least = 0, stopped = 0;
  double psi_rms = 0.0, psi_max = 0.0;
  std::string psi_where;
  std::vector<std::string> below;
  for (const RunRecord& r : d.runs) {
    if (r.key.controller != ControllerType::dtqsmc || r.key.feedforward != Feedforward::as_printed) continue;
    if (r.status != RunStatus::ok) ++stopped;
    for (int s : {kTrPhi, kTrTheta, kTrX, kTrY, kTrZ}) {
      const auto p = paper_fitness(r.key.gains, r.key.ts, kTrackedNames[s]);
      if (!p || !r.metrics.fitness[s]) continue;
      ++cells;
      const bool ok = *r.metrics.fitness[s] + r.fitness_delta[s] >= *p;
      at_least += ok;
      if (!ok && below.size() < 8) {
        below.push_back(r.key.gains + " t_s=" + ts_str(r.key.ts) + " " + plant_name(r.key.plant) + " " + kTrackedNames[s] +
                        " " + fixed(*r.metrics.fitness[s], std::min(3, r.fitness_decimals[s])) + " vs " + fixed(*p, 3));
      }
    }
    if (r.metrics.max_abs_error[kTrPsi] > psi_max) {
      psi_max = r.metrics.max_abs_error[kTrPsi];
      psi_rms = r.metrics.rms_error[kTrPsi];
      psi_where = r.key.gains + " t_s=" + ts_str(r.key.ts) + " " + plant_name(r.key.plant);
    }
  }
  return {stopped == 0 && at_least == cells ? "holds" : "fails",
          std::to_string(16 - stopped) + " of 16 flights complete (law as printed), and the suite's fitness is at least the "
          "published value of the same cell in " + std::to_string(at_least) + " of " + std::to_string(cells) +
              " (gains, t_s, plant, state) cells on the reconstructed mission (errata E17).",
          "psi (fitness undefined): largest max |psi| " + fmt(psi_max, "%.3g") + " rad, RMS " + fmt(psi_rms, "%.3g") + " rad (" +
              psi_where + ")." + (below.empty() ? std::string() : " Below the published value: " + join(below) + ".")};
}

// F15, F16: trends with t_s. A difference smaller than the two values' repeat changes is a
// tie: it cannot say which way the trend goes.
V fitness_trend(const ReportData& d, const std::string& state, bool decreasing) {
  std::vector<std::string> wrong, unresolved;
  for (const char* g : kGridGainSets) {
    for (PlantKind plant : {PlantKind::hybrid, PlantKind::euler}) {
      std::vector<std::pair<double, double>> v;  // value, delta
      for (double ts : kGridSampleTimes) {
        const RunRecord* r = find_run(d, g, ts, plant, ControllerType::dtqsmc, Feedforward::as_printed);
        if (!r) continue;
        const bool avg = state == "average";
        const int idx = state == "x" ? kTrX : kTrY;
        const std::optional<double> f = avg ? r->metrics.fitness_average : r->metrics.fitness[idx];
        v.push_back({f ? *f : NAN, avg ? r->average_delta : r->fitness_delta[idx]});
      }
      std::string vals;
      for (const auto& [x, dx] : v) vals += (vals.empty() ? "" : ", ") + sig(x, dx);
      bool bad = false, tie = false;
      for (std::size_t i = 1; i < v.size(); ++i) {
        const double step = v[i].first - v[i - 1].first;
        if (std::abs(step) <= v[i].second + v[i - 1].second) tie = true;
        else if (decreasing ? step > 0 : step < 0) bad = true;
      }
      const std::string label = std::string(g) + " " + plant_name(plant) + ": " + vals;
      if (bad) wrong.push_back(label);
      else if (tie) unresolved.push_back(label);
    }
  }
  const std::string verdict = !wrong.empty() ? "fails" : (!unresolved.empty() ? "not testable" : "holds");
  const std::string series = " of the 4 (gains, plant) series";
  const std::string headline =
      verdict == "holds" ? std::string("Monotone over t_s = 0.001 ... 0.0125 s for both gain sets on both plants.")
      : verdict == "fails" ? "Against the trend in " + std::to_string(wrong.size()) + series + "."
                           : "Steps within the repeats' resolution in " + std::to_string(unresolved.size()) + series + ".";
  return {verdict, headline,
          (wrong.empty() ? std::string() : "Against the trend: " + join(wrong) + ". ") +
              (unresolved.empty() ? std::string() : "Steps within the repeats' resolution: " + join(unresolved) + ".")};
}

// F17: the published digits.
V published_values(const ReportData& d) {
  double worst = 0.0;
  std::string where;
  for (const RunRecord& r : d.runs) {
    if (r.key.controller != ControllerType::dtqsmc || r.key.feedforward != Feedforward::as_printed) continue;
    for (int s : {kTrPhi, kTrTheta, kTrX, kTrY, kTrZ}) {
      const auto p = paper_fitness(r.key.gains, r.key.ts, kTrackedNames[s]);
      if (p && r.metrics.fitness[s] && std::abs(*r.metrics.fitness[s] - *p) > worst) {
        worst = std::abs(*r.metrics.fitness[s] - *p);
        where = r.key.gains + " t_s=" + ts_str(r.key.ts) + " " + plant_name(r.key.plant) + " " + kTrackedNames[s];
      }
    }
  }
  return {"not testable",
          "The mission is reconstructed from the text (errata E17), so the published digits cannot be reproduced; the "
          "largest difference is " + fmt(worst, "%.3f") + " percentage points (" + where + ").",
          "Section 2 shows every value beside the published one."};
}

// F18: robustness to halving the gains.
V halved_gains_track(const ReportData& d) {
  std::vector<std::string> bad;
  for (const RunRecord& r : d.runs) {
    if (r.key.gains == "paper86" && r.key.controller == ControllerType::dtqsmc && r.status != RunStatus::ok) {
      bad.push_back(ts_str(r.key.ts) + " " + plant_name(r.key.plant) + " " + to_string(r.key.feedforward));
    }
  }
  if (bad.empty()) {
    return {"holds", "Every DTQSMC flight with (86) completes (both plants, four t_s, both feed-forward forms).", ""};
  }
  return {"fails", std::to_string(bad.size()) + " DTQSMC flights with (86) do not complete.", "Failed runs: " + join(bad) + "."};
}

// The cells where the Euler model and the sampled-data plant disagree: in linearised
// stability, or in how the flight ends.
std::vector<std::string> euler_disagreements(const ReportData& d) {
  std::vector<std::string> disagree;
  for (const auto& [key, conds] : d.conditions) {
    for (const Condition& c : conds) {
      if (c.id != "zoh_spectral_radius") continue;
      const Condition* e = find_condition(conds, c.channel, "euler_spectral_radius");
      if (e && e->pass != c.pass) disagree.push_back(key.gains + " t_s=" + ts_str(key.ts) + " " + c.channel + " stability");
    }
  }
  for (const RunRecord& r : d.runs) {
    if (r.key.plant != PlantKind::hybrid) continue;
    const RunRecord* e = find_run(d, r.key.gains, r.key.ts, PlantKind::euler, r.key.controller, r.key.feedforward);
    if (e && (e->status == RunStatus::ok) != (r.status == RunStatus::ok)) {
      disagree.push_back(r.key.gains + " t_s=" + ts_str(r.key.ts) + " " + to_string(r.key.controller) + " " +
                         to_string(r.key.feedforward) + " outcome (hybrid " + to_string(r.status) + ", Euler " +
                         to_string(e->status) + ")");
    }
  }
  return disagree;
}

// F19: the design model as a stand-in for the sampled-data loop: qualitative agreement of
// the linearised stability, of the outcomes, and the size of the closed-loop mismatch.
V euler_adequate(const ReportData& d) {
  const std::vector<std::string> disagree = euler_disagreements(d);
  double x_worst = 0.0;
  for (const CellMismatch& m : d.mismatch) {
    if (m.key.controller == ControllerType::dtqsmc && m.key.feedforward == Feedforward::as_printed) {
      x_worst = std::max(x_worst, m.closed_loop.max_abs[kX]);
    }
  }
  return {disagree.empty() ? "holds" : "fails",
          disagree.empty() ? std::string("Linearised stability and flight outcomes agree on the two models everywhere.")
                           : "The two models disagree in " + std::to_string(disagree.size()) +
                                 " places (linearised stability per channel-cell, or how a flight ends).",
          (d.ladder ? "One-step defect of order " + fmt(d.ladder->group_order[0], "%.2f") + " (position) and " +
                          fmt(d.ladder->group_order[2], "%.2f") + " (velocity) in t_s; "
                    : std::string("One-step ladder not run; ")) +
              "largest |x_hybrid - x_Euler| of a DTQSMC flight " + fmt(x_worst, "%.3g") + " m" +
              (disagree.empty() ? std::string(".") : "; they disagree on: " + join(disagree) + ".")};
}

// The six band claims: per controller, the design model with the law as printed and with
// the consistent feed-forward, then the true plant.
std::vector<FindingRule> band_rules() {
  std::vector<FindingRule> out;
  const char* kRef = "(36)-(41), (66)-(83)";
  for (ControllerType ctl : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
    const std::string name = ctl == ControllerType::dtqsmc ? "DTQSMC (tanh)" : "DTSMC (sgn)";
    auto rule = [&](PlantKind plant, Feedforward ff, const std::string& claim) {
      out.push_back({"", claim, kRef, [=](const ReportData& d) { return band_holds(d, plant, ff, ctl); }});
    };
    rule(PlantKind::euler, Feedforward::as_printed,
         name + ": after reaching, S stays in the band of the reaching law on the design model, law as printed");
    rule(PlantKind::euler, Feedforward::consistent, name + ": the same with the consistent feed-forward (errata E6)");
    rule(PlantKind::hybrid, Feedforward::consistent,
         name + ": the same on the true sampled-data plant (consistent feed-forward, so only sampling differs)");
  }
  return out;
}

// Last entry: the whole closed loop, judged on the robustness searches (robustness.hpp) at
// the smallest searched t_s. "fails" when some gain set on some plant does not survive a
// physically small initial offset (small_disturbance: 0.1 m, 0.1 m/s, 0.05 rad): a search
// whose failed edge is at or below it, or whose whole bracket fails; "holds" when every
// search survives its threshold (monotone); "not testable" otherwise (a threshold inside a
// final bracket, or no searches).
V whole_loop_stability(const ReportData& d) {
  const RobustnessData& r = d.robustness;
  if (!r.options.enabled || r.options.ts.empty() || r.edges.empty()) {
    return {"not testable", "The robustness searches were not run.", ""};
  }
  const double ts = *std::min_element(r.options.ts.begin(), r.options.ts.end());
  int searches = 0, small_fail = 0, undecided = 0;
  std::vector<std::string> failing, region;
  for (RobustQuantity q : kRobustQuantities) {
    const RobustQuantityInfo& qi = info(q);
    double common = INFINITY;  // the edge every (gains, plant) survives: smallest offset, longest move
    if (q == RobustQuantity::x_move) common = 0.0;
    bool any = false;
    for (const RobustEdge& e : r.edges) {
      if (e.quantity != q || e.ts != ts) continue;
      const EdgeSearch& s = e.search;
      const double edge = s.outcome == EdgeOutcome::all_fail ? NAN : s.survived;
      any = true;
      common = q == RobustQuantity::x_move ? std::max(common, edge) : std::min(common, edge);
      if (q == RobustQuantity::x_move) continue;
      const double thr = small_disturbance(q);
      ++searches;
      const bool fails = s.outcome == EdgeOutcome::all_fail || (s.outcome == EdgeOutcome::bracketed && s.failed <= thr);
      const bool survives = (s.outcome == EdgeOutcome::all_survive && s.bad >= thr) ||
                            (s.outcome == EdgeOutcome::bracketed && s.survived >= thr && s.monotone);
      if (fails) {
        ++small_fail;
        failing.push_back(e.gains + " " + plant_name(e.plant) + " " + qi.name + " " + fmt(s.failed, "%.3g") + " " + qi.unit +
                          " (" + s.failed_status + ")");
      } else if (!survives) {
        ++undecided;
      }
    }
    if (any) {
      region.push_back(q == RobustQuantity::x_move ? "x moves of " + fmt(common, "%.3g") + " s or slower"
                                                   : std::string(qi.name) + "(0) up to " + fmt(common, "%.3g") + " " + qi.unit);
    }
  }
  std::string scope;
  for (const char* g : kGridGainSets) scope += " " + tracking_scope(d, g);
  const std::string verdict = small_fail > 0 ? "fails" : (undecided > 0 || searches == 0 ? "not testable" : "holds");
  return {verdict,
          "Of " + std::to_string(searches) + " initial-offset searches at t_s = " + ts_str(ts) + " s (gains x plant x " +
              "x, x_dot, theta, y, y_dot, phi), " + std::to_string(small_fail) + " fail at or below a physically small " +
              "offset (" + fmt(small_disturbance(RobustQuantity::x), "%g") + " m, " +
              fmt(small_disturbance(RobustQuantity::x_dot), "%g") + " m/s, " +
              fmt(small_disturbance(RobustQuantity::theta), "%g") + " rad). The region both gain sets survive on "
              "both plants: " + join(region, ", ") + "; the stability claimed holds only within it.",
          (failing.empty() ? std::string() : "Failing: " + join(failing) + ".") + scope};
}

std::vector<FindingRule> make_rules() {
  std::vector<FindingRule> r = {
      {"", "The gains satisfy the inequalities (34), (60)-(62) for the disturbance bounds d", "(34), (60)-(62)",
       gain_inequalities},
      {"", "The paper's gains meet Theorem 1's hypothesis k_z1 < -1", "Theorem 1", theorem1_hypothesis},
      {"", "On S = 0 the error converges exponentially for any positive lambda", "(31), (51)-(53)", convergence_any_lambda},
      {"", "At the paper's gains and sample times the error converges on S = 0", "(31), (51)-(53)",
       convergence_at_paper_settings},
      {"", "The Euler-designed sliding law is stable on the true plant under zero-order hold "
           "(linearised, spectral radius < 1)",
       "sampled-data (beyond the paper)", zoh_stability},
  };
  for (FindingRule& b : band_rules()) r.push_back(std::move(b));
  const std::vector<FindingRule> rest = {
      {"", "Conventional DTSMC (sgn): S(k) changes sign at every step in the band (crossing property)", "(39), (75)-(77)",
       sgn_crossing},
      {"", "Replacing sgn by tanh removes the chattering of the conventional DTSMC", "section III, (43)-(44)",
       tanh_removes_chattering},
      {"", "The DTQSMC drives every state to its desired trajectory, with fitness as good as published",
       "section IV, Tables 2-3", tracking_as_published},
      {"", "The average fitness decreases slightly as t_s grows", "section IV, Tables 2-3",
       [](const ReportData& d) { return fitness_trend(d, "average", true); }},
      {"", "The fitness of x increases slightly as t_s grows (as in Table 2)", "section IV, Tables 2-3",
       [](const ReportData& d) { return fitness_trend(d, "x", false); }},
      {"", "The fitness values of Tables 2 and 3", "Tables 2-3", published_values},
      {"", "With the gains halved (86) the controller still tracks", "section IV, eq. (86), Table 3", halved_gains_track},
      {"", "The forward-Euler model (19)-(24) is an adequate design model for the sampled-data loop", "section II",
       euler_adequate},
  };
  r.insert(r.end(), rest.begin(), rest.end());
  r.push_back({"", "The entire closed-loop system is stable, the outer position loop included", "Theorems 1-2, section III",
               whole_loop_stability});
  for (std::size_t i = 0; i < r.size(); ++i) r[i].id = "F" + std::to_string(i + 1);
  return r;
}

}  // namespace

const std::vector<FindingRule>& finding_rules() {
  static const std::vector<FindingRule> rules = make_rules();
  return rules;
}

std::vector<Finding> evaluate_findings(const ReportData& d) {
  std::vector<Finding> out;
  for (const FindingRule& rule : finding_rules()) {
    FindingVerdict v = rule.evaluate(d);
    out.push_back({rule.id, rule.claim, rule.reference, std::move(v.verdict), std::move(v.headline), std::move(v.details)});
  }
  return out;
}

}  // namespace vtol

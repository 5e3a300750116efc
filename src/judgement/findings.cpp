#include "vtolverify/judgement/findings.hpp"
#include "judgement/own_findings.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "vtolverify/output/format.hpp"
#include "vtolverify/judgement/robustness_text.hpp"
#include "vtolverify/judgement/paper_tables.hpp"
#include "vtolverify/studies/robustness.hpp"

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
  const std::string rule = "holds when the check-gains conditions k2_lower_bound and k2_ts_bound pass on every channel of every cell.";
  if (fails.empty()) {
    return {"holds", "Both inequalities hold on every channel for (84) and (86) at t_s = 0.001, 0.005, 0.01 and 0.0125 s.", "", rule};
  }
  return {"fails", std::to_string(fails.size()) + " of " + std::to_string(total) + " inequalities fail.",
          "Failing: " + join(fails) + ".", rule};
}

// F2: Theorem 1's hypothesis on k_z1, met by the paper's gains? The printed k_z1 < -1 is a
// slip (errata E10): the proof and Theorem 2 use k_z1 < 1, and k_z1 < -1 would make the
// reaching law unstable. Gains that violate the printed form but meet the proof's are an
// erratum, not a failed claim.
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
  const std::string verdict = all_met ? "holds" : (proof_met ? "erratum" : "fails");
  return {verdict,
          "Theorem 1 asks for k_z1 < -1; the gains have " + join(vals, ", ") + ": " + (all_met ? "met" : "violated") +
              ", while the proof's k_z1 < 1 is " + (proof_met ? "met" : "violated") + ".",
          "Meeting k_z1 < -1 would make the reaching law unstable (|k_z1 - t_s k_z2| > 1): "
          "tests/test_admissibility.cpp, case 'Theorem 1 honoured' (errata E10).",
          "erratum when the printed k_z1 < -1 is violated and the proof's k_z1 < 1 (check-gains k1_proof) is met, since "
          "the printed form contradicts the proof and Theorem 2 (errata E10); fails when k1_proof is violated; holds "
          "when the printed form is met."};
}

// F3: convergence on S = 0 for any positive lambda: a counterexample at t_s = 2 / lambda_phi.
V convergence_any_lambda(const ReportData& d) {
  Scenario probe = cell_scenario(d.base, {"paper84", 2.0 / Gains::paper84().lambda[kChPhi]});
  const std::vector<Condition> probe_conds = check_gains(probe);  // held: find_condition points into it
  const Condition* general = find_condition(probe_conds, "phi", "lambda_convergence");
  return {general && !general->pass ? "fails" : "holds",
          "e(k+2) = (1 - t_s lambda) e(k+1) converges only for 0 < t_s lambda < 2 (errata E15): gains (84) at t_s = " +
              fmt(probe.sim.t_s, "%g") + " s give |1 - t_s lambda_phi| = " + fmt(general ? general->value : NAN, "%g") + ".",
          "The counterexample is check-gains condition phi.lambda_convergence at that t_s.",
          "fails when one positive lambda with |1 - t_s lambda| >= 1 exists (a counterexample), holds otherwise."};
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
                              : "Convergent but alternating in sign (t_s lambda > 1): " + join(alternating) + ".",
          "holds when check-gains lambda_convergence (|1 - t_s lambda| < 1) passes on every channel of every cell; "
          "sign alternation (t_s lambda > 1) is reported, not counted."};
}

constexpr const char* kZohRule =
    "holds when check-gains zoh_spectral_radius < 1 on every channel of every cell (a radius of exactly 1 is marginal "
    "and fails).";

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
    return {"holds", "Every channel has spectral radius < 1 for both gain sets at all four t_s (largest " + fmt(worst, "%.4f") + ").", "",
            kZohRule};
  }
  return {"fails",
          std::to_string(unstable.size()) + " of " + std::to_string(cells) +
              " channel-cells are unstable under zero-order hold: spectral radius up to " + fmt(worst, "%.4f") + " (" +
              worst_where + "), against at most " + fmt(euler_worst, "%.4f") + " on the Euler model.",
          "Not < 1: " + join(unstable) + ".", kZohRule};
}

std::string where_of(const RunKey& k) { return k.gains + " t_s=" + ts_str(k.ts); }

// A threshold as the rules print it: "saturation_share = 0.5".
std::string th_str(const char* name, double v) { return std::string(name) + " = " + fmt(v, "%g"); }

int bin_index(const std::string& bin) {
  for (int i = 0; i < 5; ++i) {
    if (bin == kBandBins[i]) return i;
  }
  return 4;
}

// F6-F11: the quasi-sliding band, per plant, feed-forward and controller, binned
// (band_cases). The claim holds when every testable channel-run stays within the band of
// the reaching law; each channel is counted once, and a stopped run counts only the
// channels that left their band.
V band_holds(const ReportData& d, PlantKind plant, Feedforward ff, ControllerType ctl, const VerdictThresholds& th) {
  std::array<int, 5> n{};
  int saturated = 0, stopped_inside = 0;
  std::vector<std::string> examples, z_lines;
  for (const BandCase& c : band_cases(d, th, plant, ff, ctl)) {
    const int b = bin_index(c.bin);
    ++n[static_cast<std::size_t>(b)];
    const RunRecord& r = *c.run;
    const std::string where = where_of(r.key) + " " + kChannelNames[c.channel];
    if (b == 4) {
      saturated += r.chatter[c.channel].saturation_fraction > th.saturation_share;
      stopped_inside += r.chatter[c.channel].saturation_fraction <= th.saturation_share && c.band && r.status != RunStatus::ok;
      continue;
    }
    const std::string vs_euler = fmt(c.max_abs / *c.band, "%.3g") + " x Euler band " + fmt(*c.band, "%.3g");
    const std::string vs_sd = c.sampled_band ? ", " + fmt(c.max_abs / *c.sampled_band, "%.3g") + " x sampled-data band " +
                                                   fmt(*c.sampled_band, "%.3g")
                                             : std::string();
    const std::string line = where + ": max|S| " + sig(c.max_abs, r.qsm_max_delta[c.channel]) + " = " + vs_euler + vs_sd +
                             (r.status != RunStatus::ok ? " (run stopped: " + std::string(to_string(r.status)) + ")" : "") +
                             " [" + c.bin + "]";
    if (c.sampled_band) z_lines.push_back(line);
    else if (b > 0 && examples.size() < 4) examples.push_back(line);
  }
  const int out_of_band = n[1] + n[2] + n[3];
  const bool sd = plant == PlantKind::hybrid;
  const std::string total = std::to_string(n[0] + out_of_band + n[4]);
  const std::string ratio = fmt(th.bounded_ratio, "%g");
  std::string details = examples.empty() ? std::string() : "For example: " + join(examples) + ".";
  if (!z_lines.empty()) details += (details.empty() ? "" : " ") + std::string("z against both bands: ") + join(z_lines) + ".";
  return {out_of_band > 0 ? "fails" : (n[0] > 0 ? "holds" : "not testable"),
          "Of the " + total + " channel-runs, " + std::to_string(n[0]) + " stay within the Euler band, " +
              (sd ? std::to_string(n[1]) + " within the sampled-data band (z: the hold term, qsm.hpp), " : std::string()) +
              std::to_string(n[2]) + " go beyond but stay bounded (< " + ratio + " x band), " + std::to_string(n[3]) +
              " go far beyond or diverge (>= " + ratio + " x band, or leave it in a run that stopped), and " + std::to_string(n[4]) +
              " are not testable (" + std::to_string(saturated) + " input saturated on > " +
              fmt(100 * th.saturation_share, "%g") + " % of samples, " + std::to_string(stopped_inside) +
              " inside the band when their run stopped).",
          details,
          "holds when every testable channel-run stays within the band of the reaching law after reaching, fails when "
          "one leaves it; bins: within the Euler band, " +
              std::string(sd ? "within the sampled-data band (z only: the band with the hold term t_s^2/2 (lambda_z A + J)), " : "") +
              "beyond but bounded (max|S| < " + th_str("bounded_ratio", th.bounded_ratio) +
              " x the band that applies), far beyond or diverged; not testable: " + th_str("saturation_share", th.saturation_share) +
              " exceeded, no band, or inside the band when the run stopped. A stopped run counts only the channels that "
              "left their band."};
}

// F12: the crossing property of the sgn law.
V sgn_crossing(const ReportData& d, const VerdictThresholds& th) {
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
      if (r.chatter[q.channel].saturation_fraction > th.saturation_share) {
        ++saturated;
        continue;
      }
      ++total;
      crossing += q.sign_alternation_rate >= th.crossing_rate;
      if (q.sign_alternation_rate < lo) {
        lo = q.sign_alternation_rate;
        where = where_of(r.key) + " " + kChannelNames[q.channel];
      }
    }
  }
  return {total == 0 ? "not testable" : (crossing == total ? "holds" : "fails"),
          "The sign-alternation rate after reaching is >= " + fmt(th.crossing_rate, "%g") + " in " + std::to_string(crossing) +
              " of " + std::to_string(total) + " unsaturated channel-runs on the design model (consistent feed-forward).",
          "Lowest " + fmt(lo, "%.3f") + (where.empty() ? "" : " (" + where + ")") + "; " + std::to_string(saturated) +
              " channel-runs saturated (check-gains switching_authority: the switching step 2 I k2 exceeds the torque range 2 tau_max, errata E22).",
          "holds when every channel-run with its input clamped on at most " + th_str("saturation_share", th.saturation_share) +
              " of samples alternates in sign at a rate >= " + th_str("crossing_rate", th.crossing_rate) +
              "; not testable when none is unsaturated."};
}

bool zoh_unstable(const ReportData& d, const std::string& gains, double ts, int ch) {
  for (const auto& [key, conds] : d.conditions) {
    if (key.gains != gains || key.ts != ts) continue;
    const Condition* c = find_condition(conds, kChannelNames[ch], "zoh_spectral_radius");
    return c && !c->pass;
  }
  return false;
}

// F13: tanh reduces chattering (section III says "reduces"). A comparison shows a reduction
// when tanh's total variation per second is below sgn's beyond both repeats' changes.
// Comparisons on the true plant at channel-cells unstable under ZOH (F5's data) test that
// instability, not the switching function; they are identified, not counted against.
V tanh_reduces_chattering(const ReportData& d, const VerdictThresholds& th) {
  auto chatters = [&](const ChatterResult& c) {
    return c.increment_reversal_rate > th.chatter_reversal && c.nyquist_power_share > th.chatter_hf_power;
  };
  int sgn_chatter = 0, tanh_chatter = 0, pairs = 0, reduced = 0;
  std::vector<std::string> at_unstable, elsewhere;
  for (const RunRecord& a : d.runs) {
    if (a.key.controller != ControllerType::dtqsmc || a.key.feedforward != Feedforward::as_printed) continue;
    const RunRecord* b = find_run(d, a.key.gains, a.key.ts, a.key.plant, ControllerType::dtsmc, a.key.feedforward);
    if (!b) continue;
    for (int i = kTauPhi; i <= kTauPsi; ++i) {
      ++pairs;
      sgn_chatter += chatters(b->chatter[i]);
      tanh_chatter += chatters(a.chatter[i]);
      const bool lower = a.chatter[i].total_variation_per_s + a.tv_delta[i] < b->chatter[i].total_variation_per_s - b->tv_delta[i];
      reduced += lower;
      if (lower) continue;
      const std::string label = where_of(a.key) + " " + plant_name(a.key.plant) + " " + kInputNames[i] + " (TV/s tanh " +
                                sig(a.chatter[i].total_variation_per_s, a.tv_delta[i]) + " vs sgn " +
                                sig(b->chatter[i].total_variation_per_s, b->tv_delta[i]) + ")";
      const bool unstable = a.key.plant == PlantKind::hybrid && zoh_unstable(d, a.key.gains, a.key.ts, i);
      (unstable ? at_unstable : elsewhere).push_back(label);
    }
  }
  const std::string others = std::to_string(pairs - reduced);
  std::string headline = "tanh's total variation is below sgn's beyond the repeats' resolution in " + std::to_string(reduced) +
                         " of " + std::to_string(pairs) + " torque comparisons (law as printed, both plants); ";
  headline += elsewhere.empty() ? "the " + others + " others are all on the true plant at channel-cells unstable under "
                                  "zero-order hold (F5)."
                                : std::to_string(elsewhere.size()) + " of the " + others +
                                      " others are at channel-cells that F5 finds stable.";
  return {pairs == 0 ? "not testable" : (elsewhere.empty() ? "holds" : "fails"), headline,
          "sgn chatters in " + std::to_string(sgn_chatter) + " and tanh in " + std::to_string(tanh_chatter) +
              " (increments reverse on > " + fmt(100 * th.chatter_reversal, "%g") + " % of samples and > " +
              fmt(100 * th.chatter_hf_power, "%g") + " % of the power in [0.8, 1] f_Nyquist)." +
              (at_unstable.empty() ? std::string() : " Not reduced, at ZOH-unstable channel-cells: " + join(at_unstable) + ".") +
              (elsewhere.empty() ? std::string() : " Not reduced elsewhere: " + join(elsewhere) + "."),
          "holds when tanh's total variation per second is below sgn's beyond both repeats' changes in every comparison "
          "except those on the true plant at channel-cells where check-gains zoh_spectral_radius >= 1 (F5); fails when an "
          "exception lies elsewhere. The chattering counts use " +
              th_str("chatter_reversal", th.chatter_reversal) + " and " + th_str("chatter_hf_power", th.chatter_hf_power) +
              " and do not decide the verdict."};
}

// The tracking part of F14 and F18: "drives every state to its desired trajectory", on the
// DTQSMC flights with the law as printed (of gain set `gains`, or both when empty). Holds
// when every flight completes, every fitness (85) of phi, theta, x, y, z is at least
// 100 - tracking_error_share, and max |psi| <= psi_error_max.
V whole_loop(const ReportData& d, const std::string& gains, const VerdictThresholds& th);  // F20, below

// The tracking claims (F14, F18) are the paper's claims about its own mission: judged on the
// mission flown (every flight completes, every state tracks). What the loop does from nearby
// initial states is the whole loop's stability, F20 (whole_loop), which rests on the
// robustness searches; the tracking claims cite it, and do not rest on it.
V mission_tracking(const ReportData& d, const VerdictThresholds& th, const std::string& gains);

V tracking_part(const ReportData& d, const VerdictThresholds& th, const std::string& gains) {
  const V mission = mission_tracking(d, th, gains);
  return {mission.verdict,
          "On the mission: " + mission.verdict + ". " + mission.headline +
              " (From nearby initial states the whole loop's stability is F20's claim.)",
          mission.details, "the mission: " + mission.rule};
}

V mission_tracking(const ReportData& d, const VerdictThresholds& th, const std::string& gains) {
  int flights = 0, stopped = 0, states = 0, tracked = 0;
  double lowest = 101.0, psi_max = 0.0;
  std::string lowest_where, psi_where;
  std::vector<std::string> off;
  for (const RunRecord& r : d.runs) {
    if (r.key.controller != ControllerType::dtqsmc || r.key.feedforward != Feedforward::as_printed) continue;
    if (!gains.empty() && r.key.gains != gains) continue;
    ++flights;
    const std::string where = where_of(r.key) + " " + plant_name(r.key.plant);
    if (r.status != RunStatus::ok) {
      ++stopped;
      off.push_back(where + " stopped (" + to_string(r.status) + ")");
    }
    for (int s : {kTrPhi, kTrTheta, kTrX, kTrY, kTrZ}) {
      ++states;
      const std::optional<double>& f = r.metrics.fitness[s];
      const bool ok = f && *f >= 100.0 - th.tracking_error_share;
      tracked += ok;
      if (!ok) off.push_back(where + " " + kTrackedNames[s] + " fitness " + opt_fixed(f, 3));
      if (f && *f < lowest) {
        lowest = *f;
        lowest_where = where + " " + kTrackedNames[s];
      }
    }
    ++states;
    const bool psi_ok = r.metrics.max_abs_error[kTrPsi] <= th.psi_error_max;
    tracked += psi_ok;
    if (!psi_ok) off.push_back(where + " max |psi| " + fmt(r.metrics.max_abs_error[kTrPsi], "%.3g") + " rad");
    if (r.metrics.max_abs_error[kTrPsi] >= psi_max) {
      psi_max = r.metrics.max_abs_error[kTrPsi];
      psi_where = where;
    }
  }
  const bool ok = flights > 0 && stopped == 0 && tracked == states;
  return {flights == 0 ? "not testable" : (ok ? "holds" : "fails"),
          std::to_string(flights - stopped) + " of " + std::to_string(flights) + " flights complete and " +
              std::to_string(tracked) + " of " + std::to_string(states) + " (flight, state) pairs track (lowest fitness " +
              fmt(lowest, "%.2f") + " %, " + lowest_where + "; largest max |psi| " + fmt(psi_max, "%.3g") + " rad, " +
              psi_where + ").",
          off.empty() ? std::string() : "Not tracking: " + join(off) + ".",
          "a state tracks when its fitness (85) >= 100 - " + th_str("tracking_error_share", th.tracking_error_share) +
              " points, psi (psi_d = 0, fitness undefined) when max |psi| <= " + th_str("psi_error_max", th.psi_error_max) +
              " rad; the part holds when every flight completes and every state tracks."};
}

// F14: two parts. "Drives every state to its desired trajectory" is tested (tracking_part);
// "fitness as good as published" compares against digits of the paper's own mission, which
// the suite does not fly (errata E17): not testable, the computed numbers shown beside.
V tracking_as_published(const ReportData& d, const VerdictThresholds& th) {
  const V tracking = tracking_part(d, th, "");
  int cells = 0, at_least = 0;
  std::vector<std::string> below;
  for (const RunRecord& r : d.runs) {
    if (r.key.controller != ControllerType::dtqsmc || r.key.feedforward != Feedforward::as_printed) continue;
    for (int s : {kTrPhi, kTrTheta, kTrX, kTrY, kTrZ}) {
      const auto p = paper_fitness(r.key.gains, r.key.ts, kTrackedNames[s]);
      if (!p || !r.metrics.fitness[s]) continue;
      ++cells;
      const bool ok = *r.metrics.fitness[s] + r.fitness_delta[s] >= *p;
      at_least += ok;
      if (!ok && below.size() < 8) {
        below.push_back(where_of(r.key) + " " + plant_name(r.key.plant) + " " + kTrackedNames[s] + " " +
                        fixed(*r.metrics.fitness[s], std::min(3, r.fitness_decimals[s])) + " vs " + fixed(*p, 3));
      }
    }
  }
  return {tracking.verdict == "fails" ? "fails" : "not testable",
          "Tracking: " + tracking.verdict + ". " + tracking.headline +
              " As good as published: not testable (the mission is a reconstruction, errata E17); for the record the "
              "suite's fitness is at least the published value of the same cell in " + std::to_string(at_least) + " of " +
              std::to_string(cells) + " (gains, t_s, plant, state) cells.",
          tracking.details + (below.empty() ? std::string()
                                            : std::string(tracking.details.empty() ? "" : " ") + "Below the published value: " +
                                                  join(below) + "."),
          "two parts, combined (fails when a part fails, else not testable when a part is). Tracking: " + tracking.rule +
              " As published: a comparison with digits of a mission the suite does not fly is not testable."};
}

// F15, F16: trends with t_s. A step is a tie when it is no larger than the declared
// resolution trend_resolution (percentage points) or than the two values' repeat changes.
// A series goes against the trend when one step goes against it beyond a tie, with it when
// none does and one goes with it beyond a tie, and is a tie when every step is. The claim
// fails when a series goes against, holds when none does and one goes with it, and is not
// testable when every series is a tie.
V fitness_trend(const ReportData& d, const std::string& state, bool decreasing, const VerdictThresholds& th) {
  std::vector<std::string> against, with, ties;
  for (const char* g : kGridGainSets) {
    for (PlantKind plant : {PlantKind::hybrid, PlantKind::euler}) {
      std::vector<std::pair<double, double>> v;  // value, delta
      for (double ts : kGridSampleTimes) {
        const RunRecord* r = find_run(d, g, ts, plant, ControllerType::dtqsmc, Feedforward::as_printed);
        if (!r) continue;
        const bool avg = state == "average";
        const int idx = state == "x" ? kTrX : kTrY;
        const std::optional<double> f = avg ? r->metrics.fitness_average : r->metrics.fitness[idx];
        if (!f) continue;
        v.push_back({*f, avg ? r->average_delta : r->fitness_delta[idx]});
      }
      std::string vals, steps;
      for (const auto& [x, dx] : v) vals += (vals.empty() ? "" : ", ") + sig(x, dx);
      bool go_against = false, go_with = false;
      for (std::size_t i = 1; i < v.size(); ++i) {
        const double step = v[i].first - v[i - 1].first;
        steps += (steps.empty() ? "" : ", ") + fmt(step, "%+.2g");
        if (std::abs(step) <= std::max(th.trend_resolution, v[i].second + v[i - 1].second)) continue;
        ((decreasing ? step < 0 : step > 0) ? go_with : go_against) = true;
      }
      const std::string label = std::string(g) + " " + plant_name(plant) + ": " + vals + " (steps " + steps + " points)";
      (go_against ? against : (go_with ? with : ties)).push_back(label);
    }
  }
  const std::string verdict = !against.empty() ? "fails" : (!with.empty() ? "holds" : "not testable");
  const std::string res = fmt(th.trend_resolution, "%g");
  auto part = [](const std::string& name, const std::vector<std::string>& v) {
    return v.empty() ? std::string() : name + ": " + join(v) + ". ";
  };
  std::string details = part("Against the trend", against) + part("With it", with) + part("Ties", ties);
  if (!details.empty()) details.pop_back();
  return {verdict,
          "Of the 4 (gains, plant) series over t_s = 0.001 ... 0.0125 s, " + std::to_string(with.size()) + " go with the trend, " +
              std::to_string(against.size()) + " against it and " + std::to_string(ties.size()) + " are ties (every step <= " +
              res + " points or within the repeats' changes).",
          details,
          "a step no larger than " + th_str("trend_resolution", th.trend_resolution) +
              " percentage points, or than the repeats' changes, is a tie; a series goes against when one step goes against "
              "beyond a tie, with when none does and one goes with; the claim fails when a series goes against, holds when "
              "none does and one goes with, and is not testable when all are ties."};
}

// F16: the x trend "as in Table 2" is a feature of the published column of the paper's
// mission; the suite flies a reconstruction (errata E17). The trend rule's outcome on the
// reconstructed mission is shown beside.
V x_trend_as_published(const ReportData& d, const VerdictThresholds& th) {
  const V t = fitness_trend(d, "x", false, th);
  return {"not testable",
          "The claim is read off Table 2, i.e. the paper's own mission; the suite flies a reconstruction (errata E17). On "
          "it the trend rule gives '" + t.verdict + "': " + t.headline,
          t.details,
          "a trend stated 'as in' a published table compares against that table's mission: not testable. The trend rule "
          "applied for the record: " + t.rule};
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
        where = where_of(r.key) + " " + plant_name(r.key.plant) + " " + kTrackedNames[s];
      }
    }
  }
  return {"not testable",
          "The mission is reconstructed from the text (errata E17), so the published digits cannot be reproduced; the "
          "largest difference is " + fmt(worst, "%.3f") + " percentage points (" + where + ").",
          "Section 2 shows every value beside the published one.",
          "a comparison with digits of a mission the suite does not fly is not testable."};
}

// F18: robustness to halving the gains. Testable: the claim is about the controller with
// (86), not about the published digits.
V halved_gains_track(const ReportData& d, const VerdictThresholds& th) {
  std::vector<std::string> bad;
  for (const RunRecord& r : d.runs) {
    if (r.key.gains == "paper86" && r.key.controller == ControllerType::dtqsmc && r.status != RunStatus::ok) {
      bad.push_back(ts_str(r.key.ts) + " " + plant_name(r.key.plant) + " " + to_string(r.key.feedforward));
    }
  }
  const V t = tracking_part(d, th, "paper86");
  const bool ok = bad.empty() && t.verdict == "holds";
  return {ok ? "holds" : (t.verdict == "not testable" && bad.empty() ? "not testable" : "fails"),
          (bad.empty() ? std::string("Every DTQSMC flight with (86) completes (both plants, four t_s, both feed-forward forms). ")
                       : std::to_string(bad.size()) + " DTQSMC flights with (86) do not complete. ") +
              "Law as printed: " + t.headline,
          (bad.empty() ? std::string() : "Failed runs: " + join(bad) + ". ") + t.details,
          "holds when every DTQSMC flight with (86) completes and the law-as-printed flights track: " + t.rule};
}

// The cells where the Euler model and the sampled-data plant disagree: in linearised
// stability, or in how the flight ends.
std::vector<std::string> euler_disagreements(const ReportData& d) {
  std::vector<std::string> disagree;
  for (const auto& [key, conds] : d.conditions) {
    for (const Condition& c : conds) {
      if (c.id != "zoh_spectral_radius") continue;
      const Condition* e = find_condition(conds, c.channel, "euler_spectral_radius");
      if (e && e->pass != c.pass) disagree.push_back(where_of(key) + " " + c.channel + " stability");
    }
  }
  for (const RunRecord& r : d.runs) {
    if (r.key.plant != PlantKind::hybrid) continue;
    const RunRecord* e = find_run(d, r.key.gains, r.key.ts, PlantKind::euler, r.key.controller, r.key.feedforward);
    if (e && (e->status == RunStatus::ok) != (r.status == RunStatus::ok)) {
      disagree.push_back(where_of(r.key) + " " + to_string(r.key.controller) + " " + to_string(r.key.feedforward) +
                         " outcome (hybrid " + to_string(r.status) + ", Euler " + to_string(e->status) + ")");
    }
  }
  return disagree;
}

// F19: the design model is adequate at a cell when, from the same state and input, one step
// of it moves S_c(k+1) away from the true plant's by less than adequacy_ratio of the
// channel's band, on every channel (adequacy_cases). A fitted local order of 2 is what
// forward Euler always has and decides nothing; it is not used.
V euler_adequate(const ReportData& d, const VerdictThresholds& th) {
  std::vector<std::string> rows, adequate_at;
  int cases = 0, over = 0;
  double worst = 0.0;
  std::string worst_where;
  std::string cur;
  bool cell_ok = true;
  std::vector<std::string> cell_vals;
  const std::vector<AdequacyCase> all = adequacy_cases(d);
  for (std::size_t i = 0; i < all.size(); ++i) {
    const AdequacyCase& a = all[i];
    ++cases;
    const bool ok = a.ratio && *a.ratio < th.adequacy_ratio;
    over += !ok;
    cell_ok = cell_ok && ok;
    cell_vals.push_back(std::string(kChannelNames[a.channel]) + " " + (a.ratio ? fmt(*a.ratio, "%.3g") : "no band"));
    if (a.ratio && *a.ratio > worst) {
      worst = *a.ratio;
      worst_where = a.gains + " t_s=" + ts_str(a.ts) + " " + kChannelNames[a.channel];
    }
    const bool last = i + 1 == all.size() || all[i + 1].gains != a.gains || all[i + 1].ts != a.ts;
    if (!last) continue;
    rows.push_back(a.gains + " t_s=" + ts_str(a.ts) + ": " + join(cell_vals, ", "));
    if (cell_ok) adequate_at.push_back(a.gains + " t_s=" + ts_str(a.ts));
    cell_vals.clear();
    cell_ok = true;
  }
  const std::vector<std::string> disagree = euler_disagreements(d);
  return {cases == 0 ? "not testable" : (over == 0 ? "holds" : "fails"),
          "The one-step S(k+1) defect of the Euler model is >= " + fmt(th.adequacy_ratio, "%g") + " of the band in " +
              std::to_string(over) + " of " + std::to_string(cases) +
              " channel-cells (DTQSMC, consistent feed-forward; largest " + fmt(worst, "%.3g") + ", " + worst_where +
              "); adequate on every channel at " + (adequate_at.empty() ? std::string("no cell") : join(adequate_at, ", ")) + ".",
          "Defect / band per cell: " + join(rows) + "." +
              (disagree.empty() ? std::string(" Linearised stability and flight outcomes agree on the two models.")
                                : " The two models also disagree on: " + join(disagree) + "."),
          "adequate at a cell when max |S_true(k+1) - S_euler(k+1)| from the same state and input is below " +
              th_str("adequacy_ratio", th.adequacy_ratio) +
              " x the channel's band on every channel; holds when adequate at every cell of the grid."};
}

// The six band claims: per controller, the design model with the law as printed and with
// the consistent feed-forward, then the true plant.
std::vector<FindingRule> band_rules() {
  std::vector<FindingRule> out;
  const char* kRef = "(36)-(41), (66)-(83)";
  for (ControllerType ctl : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
    const std::string name = ctl == ControllerType::dtqsmc ? "DTQSMC (tanh)" : "DTSMC (sgn)";
    auto rule = [&](PlantKind plant, Feedforward ff, const std::string& claim) {
      out.push_back({"", claim, kRef, nullptr,
                     [=](const ReportData& d, const VerdictThresholds& th) { return band_holds(d, plant, ff, ctl, th); }});
    };
    rule(PlantKind::euler, Feedforward::as_printed,
         name + ": after reaching, S stays in the band of the reaching law on the design model, law as printed");
    rule(PlantKind::euler, Feedforward::consistent, name + ": the same with the consistent feed-forward (errata E6)");
    rule(PlantKind::hybrid, Feedforward::consistent,
         name + ": the same on the true sampled-data plant (consistent feed-forward, so only sampling differs)");
  }
  return out;
}

// Last entry: the whole closed loop, judged on flights at physically small initial offsets
// (small_disturbance: 0.1 m, 0.1 m/s, 0.05 rad, times small_offset_scale), flown at the
// smallest searched t_s (RobustnessData::small_offsets). A flight diverges when it fails or
// its second half's largest position error exceeds divergence_growth times its first half's,
// converges when it is at most convergence_share of it, and is bounded otherwise (an undamped
// oscillation). "fails" when some gain set on some plant diverges; "holds" when every flight
// converges; "not testable" otherwise: bounded flights neither show stability nor refute it
// (asymptotic stability with a decay time beyond the flight). The robustness searches give
// the region of non-divergence beside it.
std::string small_offsets(double scale) {
  return fmt(scale * small_disturbance(RobustQuantity::x), "%g") + " m, " +
         fmt(scale * small_disturbance(RobustQuantity::x_dot), "%g") + " m/s, " +
         fmt(scale * small_disturbance(RobustQuantity::theta), "%g") + " rad";
}

std::string whole_loop_rule(const VerdictThresholds& th) {
  return "one flight per gain set, plant and offset quantity at a physically small initial offset (" +
         small_offsets(th.small_offset_scale) + ": small_offset_scale " + fmt(th.small_offset_scale, "%g") +
         "); it diverges when it fails or its second half's largest position error exceeds " +
         th_str("divergence_growth", th.divergence_growth) + " times its first half's, converges when it is at most " +
         th_str("convergence_share", th.convergence_share) + " of it; fails when a flight diverges, holds when every "
         "flight converges, not testable otherwise (bounded: neither convergence nor divergence within the flight)";
}

// What the design model the paper proves on predicts for the outer loop: the x/y cascade's
// linearised radius on the Euler model and under ZOH (check-gains, outer_loop.hpp) over the
// grid's cells, "" when not computed.
std::string design_model_cascade(const ReportData& d, const std::string& gains) {
  int cells = 0, euler_unstable = 0, zoh_unstable = 0;
  double euler_max = 0.0;
  for (const auto& [key, conds] : d.conditions) {
    if (!gains.empty() && key.gains != gains) continue;
    const Condition* e = find_condition(conds, "x", "cascade_euler_spectral_radius");
    const Condition* z = find_condition(conds, "x", "cascade_zoh_spectral_radius");
    if (!e || !z) continue;
    ++cells;
    euler_unstable += !e->pass;
    zoh_unstable += !z->pass;
    euler_max = std::max(euler_max, e->value);
  }
  if (cells == 0) return "";
  return " Linearised on the Euler model (19)-(24) the proofs rest on, the x/y cascade is unstable in " +
         std::to_string(euler_unstable) + " of " + std::to_string(cells) + " (gains, t_s) cells (radius up to " +
         fmt(euler_max, "%.10g") + "), under zero-order hold in " + std::to_string(zoh_unstable) +
         (euler_unstable > 0 ? ": the design model does not predict a stable outer loop either." : ".");
}

// The region every (gains, plant) survives (does not diverge from) per quantity at t_s, from
// the robustness searches: "x(0) up to 0.0141 m", ...
std::vector<std::string> common_region(const RobustnessData& r, const std::string& gains, double ts) {
  std::vector<std::string> region;
  for (RobustQuantity q : kRobustQuantities) {
    const RobustQuantityInfo& qi = info(q);
    double common = q == RobustQuantity::x_move ? 0.0 : INFINITY;  // smallest offset, longest move
    bool any = false, none = false;  // none: some (gains, plant) survives no value of the bracket
    for (const RobustEdge& e : r.edges) {
      if (e.quantity != q || e.ts != ts || (!gains.empty() && e.gains != gains)) continue;
      any = true;
      if (e.search.outcome == EdgeOutcome::all_fail) {
        none = true;
      } else {
        common = q == RobustQuantity::x_move ? std::max(common, e.search.survived) : std::min(common, e.search.survived);
      }
    }
    if (any && none) {
      region.push_back(q == RobustQuantity::x_move ? std::string("no x move") : std::string("no ") + qi.name + "(0) offset");
    } else if (any) {
      region.push_back(q == RobustQuantity::x_move ? "x moves of " + fmt(common, "%.3g") + " s or slower"
                                                   : std::string(qi.name) + "(0) up to " + fmt(common, "%.3g") + " " + qi.unit);
    }
  }
  return region;
}

V whole_loop(const ReportData& d, const std::string& gains, const VerdictThresholds& th) {
  const RobustnessData& r = d.robustness;
  if (!r.options.enabled || r.options.ts.empty()) {
    return {"not testable", "The robustness flights were not run." + design_model_cascade(d, gains), "",
            whole_loop_rule(th)};
  }
  const double ts = *std::min_element(r.options.ts.begin(), r.options.ts.end());
  int flights = 0, diverged = 0, converged = 0;
  double worst_ratio = 0.0;  // the largest second half / first half of the bounded flights
  std::string worst_where;
  std::vector<std::string> diverging;
  for (const SmallOffsetFlight& f : r.small_offsets) {
    if (f.scale != th.small_offset_scale || (!gains.empty() && f.gains != gains)) continue;
    ++flights;
    const RobustQuantityInfo& qi = info(f.quantity);
    const std::string where = f.gains + " " + plant_name(f.plant) + " " + qi.name + "(0) = " + fmt(f.value, "%g") + " " + qi.unit;
    const double ratio = f.probe.last / f.probe.first;
    if (f.probe.status != "ok" && std::isnan(f.probe.first)) {  // the flight failed
      ++diverged;
      diverging.push_back(where + " (" + f.probe.status + ")");
    } else if (!(f.probe.last <= th.divergence_growth * f.probe.first)) {
      ++diverged;
      diverging.push_back(where + " (second half " + fmt(ratio, "%.3g") + "x the first)");
    } else if (f.probe.last <= th.convergence_share * f.probe.first) {
      ++converged;
    } else if (ratio >= worst_ratio) {
      worst_ratio = ratio;
      worst_where = where;
    }
  }
  const int bounded = flights - diverged - converged;
  const std::string verdict = flights == 0 ? "not testable" : diverged > 0 ? "fails" : converged == flights ? "holds" : "not testable";
  std::string headline = "Of " + std::to_string(flights) + " flights of " + fmt(r.options.flight_s, "%g") +
                         " s at a physically small initial offset (" + small_offsets(th.small_offset_scale) +
                         ") at t_s = " + ts_str(ts) + " s, " + std::to_string(diverged) + " diverge, " +
                         std::to_string(converged) + " converge and " + std::to_string(bounded) +
                         " stay bounded without converging";
  if (bounded > 0) headline += " (largest second-half / first-half error " + fmt(worst_ratio, "%.3g") + ", " + worst_where + ")";
  const std::vector<std::string> region = r.edges.empty() ? std::vector<std::string>{} : common_region(r, gains, ts);
  const std::string who = gains.empty() ? std::string("both gain sets") : gains;
  headline += "." + (region.empty() ? std::string() : " The flights of " + who + " do not diverge on both plants within: " +
                                                          join(region, ", ") + ".") +
              design_model_cascade(d, gains);
  std::string scope;
  for (const char* g : kGridGainSets) {
    if (gains.empty() || gains == g) scope += " " + tracking_scope(d, g);
  }
  return {verdict, headline, (diverging.empty() ? std::string() : "Diverging: " + join(diverging) + ".") + scope,
          whole_loop_rule(th)};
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
       nullptr, sgn_crossing},
      {"", "Replacing sgn by tanh reduces the chattering of the conventional DTSMC", "section III, (43)-(44)", nullptr,
       tanh_reduces_chattering},
      {"", "The DTQSMC drives every state to its desired trajectory, with fitness as good as published",
       "section IV, Tables 2-3", nullptr, tracking_as_published},
      {"", "The average fitness decreases slightly as t_s grows", "section IV, Tables 2-3", nullptr,
       [](const ReportData& d, const VerdictThresholds& th) { return fitness_trend(d, "average", true, th); }},
      {"", "The fitness of x increases slightly as t_s grows (as in Table 2)", "section IV, Tables 2-3", nullptr,
       x_trend_as_published},
      {"", "The fitness values of Tables 2 and 3", "Tables 2-3", published_values},
      {"", "With the gains halved (86) the controller still tracks", "section IV, eq. (86), Table 3", nullptr,
       halved_gains_track},
      {"", "The forward-Euler model (19)-(24) is an adequate design model for the sampled-data loop", "section II",
       nullptr, euler_adequate},
  };
  r.insert(r.end(), rest.begin(), rest.end());
  r.push_back({"", "The entire closed-loop system is stable, the outer position loop included", "Theorems 1-2, section III",
               nullptr, [](const ReportData& d, const VerdictThresholds& th) { return whole_loop(d, "", th); }});
  // The suite's own claims, tallied apart: a proof over every disturbance on the true plant,
  // and the extensions (the repair, the tuned gains).
  r.push_back({"", "The quasi-sliding band holds on the true plant for every disturbance of Assumption 1",
               "Theorems 1-2, (36), (66)-(68), Assumption 1", band_for_every_disturbance, nullptr, true});
  r.push_back({"", "Derived on the exact zero-order-hold model, the law with gains (84) flies t_s = 5-12.5 ms without "
                   "saturation or torque chatter, within the band the held disturbance allows",
               "extension beyond the paper (errata E28)", zoh_design_repairs_84, nullptr, true});
  r.push_back({"", "Gains tuned for each t_s are certified with a band no larger than the better of (84) and (86)",
               "extension beyond the paper (tune)", tuned_gains_beat_the_paper, nullptr, true});
  for (std::size_t i = 0; i < r.size(); ++i) r[i].id = "F" + std::to_string(i + 1);
  return r;
}

}  // namespace

const std::vector<FindingRule>& finding_rules() {
  static const std::vector<FindingRule> rules = make_rules();
  return rules;
}

std::vector<Finding> evaluate_findings(const ReportData& d, const VerdictThresholds& th) {
  std::vector<Finding> out;
  for (const FindingRule& rule : finding_rules()) {
    FindingVerdict v = rule.evaluate_with ? rule.evaluate_with(d, th) : rule.evaluate(d);
    out.push_back({rule.id, rule.claim, rule.reference, std::move(v.verdict), std::move(v.headline), std::move(v.details),
                   std::move(v.rule), rule.suite});
  }
  return out;
}

std::vector<Finding> evaluate_findings(const ReportData& d) { return evaluate_findings(d, VerdictThresholds{}); }

std::vector<Finding> report_findings(ReportData& d) {
  judge_variants(d);
  return d.complete() ? evaluate_findings(d) : std::vector<Finding>{};
}

void judge_variants(ReportData& d) {
  for (VariantResult& v : d.variants) {
    if (!v.data) continue;
    v.verdicts.clear();
    for (const Finding& f : evaluate_findings(*v.data)) v.verdicts.push_back({f.id, f.verdict, f.headline});
    v.data.reset();
  }
}

VerdictCounts count_verdicts(const std::vector<Finding>& fs, bool suite) {
  VerdictCounts c;
  for (const Finding& f : fs) {
    if (f.suite != suite) continue;
    c.holds += f.verdict == "holds";
    c.fails += f.verdict == "fails";
    c.not_testable += f.verdict == "not testable";
    c.errata += f.verdict == "erratum";
  }
  return c;
}

}  // namespace vtol

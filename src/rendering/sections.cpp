#include "rendering/sections.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "vtolverify/output/format.hpp"
#include "vtolverify/judgement/robustness_text.hpp"
#include "vtolverify/io/files.hpp"
#include "vtolverify/judgement/embedded.hpp"
#include "vtolverify/judgement/paper_tables.hpp"
#include "vtolverify/version.hpp"

namespace vtol {

namespace {

std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

void DocBuilder::add(Table t) {
  tables.push_back(t);
  if (t.rows.size() <= kOpenTableRows) {
    doc.table(std::move(t));
    return;
  }
  doc.details_begin(t.caption + " (" + std::to_string(t.rows.size()) + " rows)");
  doc.table(std::move(t));
  doc.details_end();
}

void DocBuilder::csv_only(Table t) { tables.push_back(std::move(t)); }

void DocBuilder::figures_of(const std::string& section) {
  for (const FigureResult& f : figs) {
    if (f.section != section) continue;
    doc.image(f, f.ok && f.embed ? base64(read_all(dir / "figures" / (f.name + ".png"))) : std::string());
  }
}

namespace {

// Title, the INCOMPLETE note, what was computed, and the table of contents.
void front_matter(DocBuilder& rb, const std::vector<Finding>& fs) {
  const ReportData& d = rb.d;
  Document& doc = rb.doc;
  const VerdictCounts n = count_verdicts(fs, false), own = count_verdicts(fs, true);  // an erratum is not a failed claim
  const std::size_t cells_done = d.cells_planned - d.not_run.size();
  doc.h(1, d.complete() ? "vtolverify verification report" : "vtolverify verification report (INCOMPLETE)");
  if (!d.complete()) {
    doc.p("INCOMPLETE: interrupted by signal " + std::to_string(d.interrupted_by) + " after " +
          std::to_string(cells_done) + " of " + std::to_string(d.cells_planned) +
          " cells. The tables hold the finished cells only (a cell not run shows as undefined or is absent); "
          "no finding is evaluated, since each needs the whole grid. The cells not run are listed in section 6. "
          "Run the report again for the complete one.");
  }
  doc.p("Paper: *Extended Discrete-Time Quasi-Sliding Mode Control for VTOL UAV in the Presence of Uncertain "
        "Disturbances*. Every number below is computed by vtolverify " + std::string(kVersion) +
        " (SUNDIALS " + d.sundials + "); the paper's published values appear only in columns labelled "
        "'paper'. The reference mission is a reconstruction from the paper's text (errata E17).");
  doc.p(std::to_string(d.runs.size()) + " flights (" + std::to_string(d.runs.size() / 2) +
        " cells x {hybrid, Euler}), each repeated for integrator independence and sensitivity; " +
        (d.complete() ? std::to_string(n.total()) + " claims of the paper: " + std::to_string(n.holds) + " hold, " +
                            std::to_string(n.fails) + " fail, " + std::to_string(n.not_testable) + " not testable, " +
                            std::to_string(n.errata) + " erratum (a slip of the paper, listed and not counted as failed); " +
                            std::to_string(own.total()) + " of the suite's own (a proof over every disturbance, the "
                            "repair, the tuned gains): " + std::to_string(own.holds) + " hold, " +
                            std::to_string(own.fails) + " fail, " + std::to_string(own.not_testable) +
                            " not testable (rules: [How verdicts are decided](#verdict-rules))"
                      : std::string("claims not evaluated")) +
        ". Wall time " + fmt(d.wall_s, "%.1f") + " s on " + std::to_string(d.jobs) + " threads.");
  doc.h(2, "Contents");
  doc.toc();
}

// "1.000-4.761" (ms) for the admissible intervals of one channel, "none" when there is none.
// Each end is printed inward to the microsecond (the lower one up, the upper one down), so
// every printed t_s is admissible: a marginal edge such as theta's 5 ms under ZOH with (84),
// where the radius is 1 and the condition fails, prints as 4.999. The 1e-6 us allowance only
// keeps an end that is a whole microsecond in binary rounding (0.001 s) from moving a step.
std::string intervals_ms(const TsAdmissibility& a) {
  if (a.admissible.empty()) return "none";
  std::vector<std::string> parts;
  for (const TsInterval& i : a.admissible) {
    const double lo_us = std::ceil(i.lo * 1e6 - 1e-6), hi_us = std::floor(i.hi * 1e6 + 1e-6);
    parts.push_back(fmt(lo_us / 1e3, "%.3f") + "\u2013" + fmt(hi_us / 1e3, "%.3f"));
  }
  return join(parts, ", ");
}

const TsAnswer* find_answer(const ReportData& d, const std::string& g, ControllerType c, LoopModel m) {
  for (const TsAnswer& a : d.admissible) {
    if (a.gains == g && a.controller == c && a.model == m) return &a;
  }
  return nullptr;
}

std::string model_name(LoopModel m) { return m == LoopModel::euler ? "Euler model" : "zero-order hold"; }

// The admissible t_s per gain set, law and model: one row each, a column per channel.
Table admissible_table(const ReportData& d, const std::vector<ControllerType>& laws, bool with_limit) {
  Table t{"admissible_ts", "Admissible t_s [ms] within [" + fmt(kAdmissibleTsMin * 1e3, "%g") + ", " +
                               fmt(kAdmissibleTsMax * 1e3, "%g") + "] ms: every condition that counts holds (ends printed inward to 1 us)",
          {"gains", "law", "model", "z", "phi", "theta", "psi", "all channels"}, {}};
  if (with_limit) t.header.push_back("first failing above");
  for (const char* g : kGridGainSets) {
    for (ControllerType c : laws) {
      for (LoopModel m : {LoopModel::euler, LoopModel::zoh}) {
        const TsAnswer* a = find_answer(d, g, c, m);
        if (!a) continue;
        std::vector<std::string> row = {std::string(g) == "paper84" ? "(84)" : "(86)",
                                        c == ControllerType::dtqsmc ? "tanh (DTQSMC)" : "sgn (DTSMC)", model_name(m)};
        for (const TsAdmissibility& ch : a->channels) row.push_back(intervals_ms(ch));
        if (with_limit) row.push_back(a->channels.back().first_failing.empty() ? "-" : a->channels.back().first_failing);
        t.rows.push_back(row);
      }
    }
  }
  return t;
}

// What the admissibility answer leaves out, computed: Theorem 1 as printed, sign alternation.
std::string not_counted_note(const ReportData& d) {
  std::vector<std::string> k1, mono;
  for (const auto& [key, conds] : d.conditions) {
    for (const Condition& c : conds) {
      if (c.channel == "z" && c.id == "k1_theorem" && key.ts == kGridSampleTimes[0]) {
        k1.push_back("k_z1 = " + fmt(c.value, "%g") + " for " + key.gains + (c.pass ? " (met)" : " (violated)"));
      }
      if (c.id == "lambda_monotone" && !c.pass) mono.push_back(key.gains + " t_s=" + ts_str(key.ts) + " " + c.channel);
    }
  }
  return "Not counted: Theorem 1's sign condition as printed, k_z1 < -1 (" + join(k1, ", ") +
         "): the proof uses k_z1 < 1, and k_z1 < -1 would make the reaching law unstable (errata E10), so the proof's "
         "condition counts. t_s lambda <= 1 (no sign alternation of a converging error) is not needed for stability" +
         (mono.empty() ? std::string(" and holds everywhere on the grid.")
                       : "; it fails at " + join(mono, ", ") + ".");
}

// The one screen at the top: every claim's verdict with a link to its evidence, and the
// admissibility answer.
void summary_section(DocBuilder& rb, const std::vector<Finding>& fs) {
  const ReportData& d = rb.d;
  Document& doc = rb.doc;
  doc.h(2, "Summary", "summary");
  if (fs.empty()) {
    doc.p("The claims are not evaluated: the grid is incomplete.");
  } else {
    Table t{"summary", "", {"finding", "verdict", "claim"}, {}};
    t.markdown_cells = true;
    for (const Finding& f : fs) t.rows.push_back({"[" + f.id + "](#" + f.id + ")", f.verdict, md_text(f.claim)});
    doc.table(t);
  }
  doc.h(3, "Are the gains admissible at my sample time?");
  doc.p("The DTQSMC (tanh) with the paper's gains is admissible for t_s in these ranges [ms]: on the Euler model "
        "the paper designs on, and under zero-order hold, the sampled-data loop a flight computer runs. Details, "
        "the sgn law and the limiting conditions: [section 1](#admissibility).");
  Table t = admissible_table(d, {ControllerType::dtqsmc}, false);
  t.name = "admissible_ts_summary";
  rb.add(t);
}

// How verdicts are decided: the vocabulary, the rules common to several findings, and
// every threshold with the verdicts that change when it moves by -20 % or +20 %.
void verdict_rules(DocBuilder& rb) {
  Document& doc = rb.doc;
  doc.h(3, "How verdicts are decided", "verdict-rules");
  const VerdictThresholds th;
  doc.p("Verdicts: **holds** (the numbers meet the claim under the finding's rule), **fails** (they contradict it), "
        "**not testable** (the grid cannot decide it anywhere: a comparison with digits of the paper's own mission, "
        "which the suite does not fly, errata E17; every cell outside the law's validity; or every step of a trend a "
        "tie), **erratum** (the claim as printed is a slip the paper's own proof contradicts; listed, not counted as "
        "failed). A claim of several parts fails when a part fails, else is not testable when a part is, else holds. "
        "Each finding states its rule after its evidence, with the thresholds it uses.");
  doc.p("Trends: a step of at most " + fmt(th.trend_resolution, "%g") + " percentage points (trend_resolution), or "
        "within the repeats' changes, is a tie; a claimed trend fails when a series steps against it beyond a tie, "
        "holds when none does and one steps with it, and is not testable when every step is a tie. The band claims bin "
        "each channel-run: within the Euler band; within the sampled-data band (z on the true plant: the band of the "
        "reaching law with the hold term t_s^2/2 (lambda_z A + J) added, derived in "
        "`include/vtolverify/analysis/measures/qsm.hpp`); beyond but bounded (max|S| < " + fmt(th.bounded_ratio, "%g") +
        " x the band that applies); far beyond or diverged; a stopped run counts only the channels that left their band. The design "
        "model is adequate where its one-step S(k+1) defect is below " + fmt(th.adequacy_ratio, "%g") +
        " of the channel's band.");
  Table t{"verdict_thresholds", "Thresholds of the rules, and the verdicts that change when one alone is scaled by 0.8 or 1.2",
          {"threshold", "value", "unit", "meaning", "verdicts that change at 0.8x", "verdicts that change at 1.2x"}, {}};
  for (const ThresholdSensitivity& s : threshold_sensitivity(rb.d, th)) {
    const ThresholdInfo* info = nullptr;
    for (const ThresholdInfo& i : threshold_list()) {
      if (s.name == i.name) info = &i;
    }
    const std::string high = s.change_high.empty() ? "none" : join(s.change_high, ", ");
    t.rows.push_back({s.name, fmt(s.value, "%g"), info ? info->unit : "", info ? info->meaning : "",
                      s.change_low.empty() ? "none" : join(s.change_low, ", "),
                      s.capped ? "(1.2x is " + fmt(1.2 * s.value, "%g") + ", capped at " + fmt(s.high, "%g") + ") " + high
                               : high});
  }
  rb.add(t);
}

// The findings: each with its verdict, reference and headline; the rest of the evidence
// collapsed. findings.csv is written even when nothing was evaluated (the header only).
void findings_section(DocBuilder& rb, const std::vector<Finding>& fs) {
  const ReportData& d = rb.d;
  Document& doc = rb.doc;
  doc.h(2, "Findings", "findings");
  Table ft{"findings", "", {"id", "claim", "reference", "verdict", "evidence", "rule"}, {}};
  for (const Finding& f : fs) ft.rows.push_back({f.id, f.claim, f.reference, f.verdict, f.evidence(), f.rule});
  rb.csv_only(ft);
  if (!d.complete()) {
    doc.p("Not evaluated: the grid is incomplete.");
    Table th{"verdict_thresholds", "", {"threshold", "value", "unit", "meaning", "verdicts that change at 0.8x",
                                        "verdicts that change at 1.2x"}, {}};
    rb.csv_only(th);
    return;
  }
  verdict_rules(rb);
  for (const Finding& f : fs) {
    doc.h(3, f.id + ". " + f.claim, f.id);
    doc.p("**" + f.verdict + "** (" + md_text(f.reference) + "). " + md_text(f.headline));
    if (!f.details.empty()) {
      doc.details_begin("The evidence in full");
      doc.p(md_text(f.details));
      doc.details_end();
    }
    if (!f.rule.empty()) doc.p("*Rule:* " + md_text(f.rule));
  }
}

// The findings again on each scenario variant (studies/variants.hpp): which verdicts change.
void variants_section(DocBuilder& rb, const std::vector<Finding>& fs) {
  const ReportData& d = rb.d;
  Document& doc = rb.doc;
  for (const VariantResult& v : d.variants) {
    doc.h(2, "Findings with plausible inertias", "variant-" + v.name);
    doc.p("The whole grid flown again with " + md_text(v.description) + ".");
    if (!v.skipped.empty()) {
      doc.p("Not run: " + md_text(v.skipped) + ".");
      continue;
    }
    Table t{"variant_" + v.name, "Each finding's verdict on Table 1's inertias and on the variant", {"finding", "verdict (Table 1)", "verdict (variant)", "changed", "headline (variant)"}, {}};
    t.markdown_cells = true;
    std::vector<std::string> changed;
    for (std::size_t i = 0; i < v.verdicts.size() && i < fs.size(); ++i) {
      const VariantVerdict& w = v.verdicts[i];
      const bool differs = w.verdict != fs[i].verdict;
      if (differs) changed.push_back("[" + w.id + "](#" + w.id + ") (" + fs[i].verdict + " -> " + w.verdict + ")");
      t.rows.push_back({"[" + w.id + "](#" + w.id + ")", fs[i].verdict, w.verdict, differs ? "yes" : "no", md_text(w.headline)});
    }
    doc.p(std::to_string(changed.size()) + " of " + std::to_string(v.verdicts.size()) + " verdicts change" +
          (changed.empty() ? std::string(".") : ": " + join(changed) + ".") + " The variant's grid took " +
          fmt(v.wall_s, "%.1f") + " s.");
    rb.add(t);
  }
}

// 1. Gain admissibility: the admissible t_s, and every check-gains condition at the grid t_s.
void admissibility_section(DocBuilder& rb) {
  const ReportData& d = rb.d;
  Document& doc = rb.doc;
  const DistVec db = d.base.disturbance.bounds();
  doc.h(2, "1. Gain admissibility (check-gains)", "admissibility");
  doc.p("Every condition of the stability argument, with d = (" + fmt(db[0], "%g") + ", " + fmt(db[1], "%g") + ", " +
        fmt(db[2], "%g") + ", " + fmt(db[3], "%g") + ") from the disturbance model. A gain set is admissible on a "
        "model when every condition that bears on its law holds (errata E24; check-gains prints each condition's "
        "laws). For both laws: k1 < 1 as in the proofs, k1 != 0, lambda > 0, 0 < t_s lambda < 2, the thrust and "
        "torque limits, the outer-loop gains positive. For the tanh law: the spectral radius < 1 of the sliding "
        "law linearised about S = 0 on that model (derivation in "
        "`include/vtolverify/analysis/linear/admissibility.hpp`). For the sgn law: (34), (60)-(62), the crossing "
        "condition k2 > d (errata E23) and its switching step 2 I k2 within the actuator range 2 tau_max "
        "(errata E22). The outer loop (25), (26) closed through the sliding loop (channels x and y in the "
        "tables, `include/vtolverify/analysis/linear/outer_loop.hpp`) is shown but not counted here: on the Euler model "
        "it grows at every t_s of the grid (finding F20 and section 5b measure what that means in flight). The ranges are found on a " + fmt(kAdmissibleTsStep * 1e6, "%g") +
        " us grid with each edge bisected to " + fmt(kAdmissibleTsTol * 1e9, "%g") +
        " ns; `vtolverify check-gains --sweep-ts MIN:MAX:COUNT` scans each condition alone on a grid.");
  rb.add(admissible_table(d, {ControllerType::dtqsmc, ControllerType::dtsmc}, true));
  doc.p(not_counted_note(d));
  Table gs{"conditions_summary", "At the grid's sample times: the conditions that count and fail (tanh law), and the spectral radii (Euler / ZOH) per channel",
           {"gains", "t_s [s]", "fail on the Euler model", "fail under ZOH", "z", "phi", "theta", "psi"}, {}};
  Table all{"conditions", "", {"gains", "t_s [s]", "channel", "id", "reference", "value", "relation", "limit", "margin", "result"}, {}};
  for (std::size_t i = 0; i < d.conditions.size(); ++i) {
    const auto& [key, conds] = d.conditions[i];
    const std::vector<std::string> none;
    const std::vector<std::string>& fail_euler = i < d.counted_failures.size() ? d.counted_failures[i][0] : none;
    const std::vector<std::string>& fail_zoh = i < d.counted_failures.size() ? d.counted_failures[i][1] : none;
    for (const Condition& c : conds) {
      all.rows.push_back({key.gains, ts_str(key.ts), c.channel, c.id, c.reference, fmt(c.value, "%.6g"), c.relation,
                          c.limit ? fmt(*c.limit, "%.6g") : "undefined", c.limit ? fmt(c.margin, "%.6g") : "",
                          c.pass ? "pass" : "FAIL"});
    }
    std::vector<std::string> row = {key.gains, ts_str(key.ts), fail_euler.empty() ? "none" : join(fail_euler, ", "),
                                    fail_zoh.empty() ? "none" : join(fail_zoh, ", ")};
    for (int c = 0; c < kChannelCount; ++c) {
      const Condition* e = find_condition(conds, kChannelNames[c], "euler_spectral_radius");
      const Condition* z = find_condition(conds, kChannelNames[c], "zoh_spectral_radius");
      row.push_back((e ? fmt(e->value, "%.3f") : "n/a") + " / " + (z ? fmt(z->value, "%.3f") : "n/a"));
    }
    gs.rows.push_back(row);
  }
  rb.add(gs);
  doc.p("All conditions with values, limits and margins, including those that do not count: `conditions.csv`.");
  rb.csv_only(all);
  rb.figures_of("admissibility");
}

// 2. Tables 2 and 3 beside the published values, and the paper's figures regenerated.
void tables_section(DocBuilder& rb) {
  const ReportData& d = rb.d;
  Document& doc = rb.doc;
  doc.h(2, "2. Tables 2 and 3 reproduced", "tables");
  doc.p("Fitness (85) of the DTQSMC with the law as printed, on the true sampled-data plant (hybrid) and on the "
        "Euler design model, beside the published values. Each computed value is printed only to the decimals "
        "that survive a 100x tighter integrator tolerance and a 1e-12 perturbation of the disturbance. The "
        "mission is a reconstruction (errata E17), so differences from the paper are expected.");
  Table fit_all{"fitness", "", {"gains", "t_s [s]", "plant", "controller", "feedforward", "state", "value [%]", "decimals", "paper [%]"}, {}};
  for (const char* g : kGridGainSets) {
    Table t{std::string("table_") + (std::string(g) == "paper84" ? "2" : "3"),
            std::string(std::string(g) == "paper84" ? "Table 2, gains (84)" : "Table 3, gains (86)") + ": fitness [%]",
            {"state", "t_s [s]", "hybrid", "Euler", "paper", "hybrid - paper", "Euler - paper"}, {}};
    for (const char* state : {"phi", "theta", "x", "y", "z", "average"}) {
      for (double ts : kGridSampleTimes) {
        const RunRecord* h = find_run(d, g, ts, PlantKind::hybrid, ControllerType::dtqsmc, Feedforward::as_printed);
        const RunRecord* e = find_run(d, g, ts, PlantKind::euler, ControllerType::dtqsmc, Feedforward::as_printed);
        auto value = [&](const RunRecord* r) -> std::pair<std::optional<double>, int> {
          if (!r) return {std::nullopt, 0};
          if (std::string(state) == "average") return {r->metrics.fitness_average, r->average_decimals};
          for (int s = 0; s < kTrackedCount; ++s) {
            if (kTrackedNames[s] == std::string(state)) return {r->metrics.fitness[s], r->fitness_decimals[s]};
          }
          return {std::nullopt, 0};
        };
        const auto [hv, hd] = value(h);
        const auto [ev, ed] = value(e);
        const auto p = paper_fitness(g, ts, state);
        auto diff = [&](const std::optional<double>& v, int dec) {
          return (v && p) ? fixed(*v - *p, std::min(dec, 3)) : std::string("n/a");
        };
        t.rows.push_back({state, ts_str(ts), h ? opt_fixed(hv, hd) : "not run", e ? opt_fixed(ev, ed) : "not run",
                          p ? fixed(*p, 3) : "n/a", diff(hv, hd), diff(ev, ed)});
      }
    }
    rb.add(t);
  }
  for (const RunRecord& r : d.runs) {
    for (int s = 0; s <= kTrackedCount; ++s) {
      const bool avg = s == kTrackedCount;
      if (!avg && s == kTrPsi) continue;
      const std::string state = avg ? "average" : kTrackedNames[s];
      const std::optional<double> v = avg ? r.metrics.fitness_average : r.metrics.fitness[s];
      const auto p = r.key.controller == ControllerType::dtqsmc ? paper_fitness(r.key.gains, r.key.ts, state) : std::nullopt;
      fit_all.rows.push_back({r.key.gains, ts_str(r.key.ts), plant_name(r.key.plant), to_string(r.key.controller),
                              to_string(r.key.feedforward), state,
                              v ? format_double(*v) : "", std::to_string(avg ? r.average_decimals : r.fitness_decimals[s]),
                              p ? fixed(*p, 3) : ""});
    }
  }
  rb.csv_only(fit_all);
  rb.figures_of("tables");
  doc.p("The paper's Figures 2-9 regenerated from the suite's flights (hybrid plant, DTQSMC, law as printed), the four "
        "sample times overlaid as in the paper.");
  rb.figures_of("paper");
}

// 3: z on the true plant against the Euler band and the sampled-data band (qsm.hpp).
void z_sampled_data_table(DocBuilder& rb) {
  const ReportData& d = rb.d;
  const VerdictThresholds th;
  rb.doc.p("On the true plant S_z also carries the hold term: one step of the plant moves S_z(k+1) from the Euler "
           "prediction by at most epsilon = t_s^2/2 (lambda_z A + J), A = max |z_d_ddot| over the mission, J = "
           "max |delta_z_dot| (the thrust is held over the step: the reference's jerk never acts within one; "
           "derivation in `include/vtolverify/analysis/measures/qsm.hpp`); the sampled-data "
           "band is the reaching law's band with d_z + epsilon / t_s in place of d_z. Bins as in the findings' rules.");
  Table t{"qsm_z_sampled_data", "z on the true plant: max|S_z| after reaching against the Euler and the sampled-data band",
          {"gains", "t_s [s]", "controller", "feedforward", "epsilon [m/s]", "Euler band", "sampled-data band",
           "max|S_z|", "/ Euler band", "/ sampled-data band", "bin"}, {}};
  for (ControllerType c : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
    for (Feedforward ff : {Feedforward::as_printed, Feedforward::consistent}) {
      for (const BandCase& b : band_cases(d, th, PlantKind::hybrid, ff, c)) {
        if (b.channel != kChZ) continue;
        const RunKey& k = b.run->key;
        auto ratio = [&](const std::optional<double>& v) { return v && *v > 0 ? fmt(b.max_abs / *v, "%.3g") : "n/a"; };
        t.rows.push_back({k.gains, ts_str(k.ts), to_string(c), to_string(ff), fmt(b.epsilon, "%.3g"),
                          b.band ? fmt(*b.band, "%.4g") : "none", b.sampled_band ? fmt(*b.sampled_band, "%.4g") : "none",
                          sig(b.max_abs, b.run->qsm_max_delta[kChZ]), ratio(b.band), ratio(b.sampled_band), b.bin});
      }
    }
  }
  rb.add(t);
}

// 3. The quasi-sliding band, measured.
void band_section(DocBuilder& rb) {
  const ReportData& d = rb.d;
  Document& doc = rb.doc;
  doc.h(2, "3. Quasi-sliding band, measured", "band");
  doc.p("For every run and sliding variable: the theoretical band (sgn: t_s (k2 + d) / (1 + min(k1, 0)); tanh: the "
        "ultimate bound of S -> k1 S - t_s k2 tanh S + t_s delta over |delta| <= d, computed numerically), the "
        "first sample inside it, the largest |S| afterwards, the share of samples inside and the sign-alternation "
        "rate. Verdict 'holds' when every sample after reaching is inside. The paper's flight starts at rest on the "
        "surface (S(0) = 0), so the reaching step is 0 and the reaching phase itself is exercised by the tests "
        "(tests/test_controller.cpp, from an offset). Values are printed to the digits that survive the repeats. "
        "Full table: qsm.csv.");
  Table qs{"qsm_summary", "Channel-runs that stay in the band after reaching, per plant, controller and feed-forward",
           {"plant", "controller", "feedforward", "holds", "fails", "not reached / no band", "largest max|S| / band"}, {}};
  Table qall{"qsm", "", {"gains", "t_s [s]", "plant", "controller", "feedforward", "channel", "band", "reaching_step",
                         "max_abs_after_reaching", "inside_fraction", "sign_alternation_rate", "verdict"}, {}};
  for (PlantKind plant : {PlantKind::euler, PlantKind::hybrid}) {
    for (ControllerType c : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
      for (Feedforward ff : {Feedforward::as_printed, Feedforward::consistent}) {
        int h = 0, f = 0, other = 0;
        double ratio = 0.0;
        for (const RunRecord& r : d.runs) {
          if (r.key.plant != plant || r.key.controller != c || r.key.feedforward != ff) continue;
          for (const QsmResult& q : r.qsm) {
            if (q.verdict == "holds") ++h; else if (q.verdict == "fails") ++f; else ++other;
            if (q.band && *q.band > 0) ratio = std::max(ratio, q.max_abs_after_reaching / *q.band);
          }
        }
        qs.rows.push_back({plant_name(plant), to_string(c), to_string(ff), std::to_string(h), std::to_string(f),
                           std::to_string(other), fmt(ratio, "%.3g")});
      }
    }
  }
  for (const RunRecord& r : d.runs) {
    for (const QsmResult& q : r.qsm) {
      qall.rows.push_back({r.key.gains, ts_str(r.key.ts), plant_name(r.key.plant), to_string(r.key.controller),
                           to_string(r.key.feedforward), kChannelNames[q.channel], q.band ? fmt(*q.band, "%.6g") : "",
                           q.reaching_step ? std::to_string(*q.reaching_step) : "", fmt(q.max_abs_after_reaching, "%.6g"),
                           fmt(q.inside_fraction, "%.4f"), fmt(q.sign_alternation_rate, "%.4f"), q.verdict});
    }
  }
  rb.add(qs);
  Table qd{"qsm_paper84", "Gains (84), law as printed: band and measured max|S| after reaching, per channel",
           {"t_s [s]", "plant", "controller", "channel", "band", "max|S| after reaching", "inside", "sign alternation", "verdict"}, {}};
  for (double ts : kGridSampleTimes) {
    for (PlantKind plant : {PlantKind::euler, PlantKind::hybrid}) {
      for (ControllerType c : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
        const RunRecord* r = find_run(d, "paper84", ts, plant, c, Feedforward::as_printed);
        if (!r) continue;
        for (const QsmResult& q : r->qsm) {
          qd.rows.push_back({ts_str(ts), plant_name(plant), to_string(c), kChannelNames[q.channel],
                             q.band ? fmt(*q.band, "%.3g") : "none", sig(q.max_abs_after_reaching, r->qsm_max_delta[q.channel]),
                             fmt(q.inside_fraction, "%.3f"), fmt(q.sign_alternation_rate, "%.3f"), q.verdict});
        }
      }
    }
  }
  rb.add(qd);
  rb.csv_only(qall);
  z_sampled_data_table(rb);
  rb.figures_of("qsm");
}

// 4. Chattering, measured.
void chattering_section(DocBuilder& rb) {
  const ReportData& d = rb.d;
  Document& doc = rb.doc;
  doc.h(2, "4. Chattering, measured", "chattering");
  doc.p("Fitness (85) cannot see chattering; these measures can. Per applied input: share of samples at "
        "saturation, sign flips of u between successive samples, reversals of its increments, total variation "
        "per second and the share of its power in the top fifth of the band below the Nyquist frequency. tanh "
        "(DTQSMC) beside sgn (DTSMC), law as printed; printed to the digits that survive the repeats. A torque is "
        "counted as chattering when its increments reverse on more than half of the samples and more than half of "
        "its power lies in that top band. Full table: chattering.csv.");
  Table ct{"chattering_paper", "Torques: tanh vs sgn (law as printed), per gain set, t_s and plant",
           {"gains", "t_s [s]", "plant", "input", "TV/s tanh", "TV/s sgn", "reversals tanh", "reversals sgn",
            "saturated tanh", "saturated sgn", "HF power tanh", "HF power sgn"}, {}};
  Table call{"chattering", "", {"gains", "t_s [s]", "plant", "controller", "feedforward", "input", "saturation_fraction",
                                "sign_flip_rate", "increment_reversal_rate", "total_variation_per_s", "nyquist_power_share"}, {}};
  for (const char* g : kGridGainSets) {
    for (double ts : kGridSampleTimes) {
      for (PlantKind plant : {PlantKind::hybrid, PlantKind::euler}) {
        const RunRecord* a = find_run(d, g, ts, plant, ControllerType::dtqsmc, Feedforward::as_printed);
        const RunRecord* b = find_run(d, g, ts, plant, ControllerType::dtsmc, Feedforward::as_printed);
        if (!a || !b) continue;
        for (int i = kTauPhi; i <= kTauPsi; ++i) {
          ct.rows.push_back({g, ts_str(ts), plant_name(plant), kInputNames[i], sig(a->chatter[i].total_variation_per_s, a->tv_delta[i]),
                             sig(b->chatter[i].total_variation_per_s, b->tv_delta[i]), sig(a->chatter[i].increment_reversal_rate, a->reversal_delta[i]),
                             sig(b->chatter[i].increment_reversal_rate, b->reversal_delta[i]), fmt(a->chatter[i].saturation_fraction, "%.3f"),
                             fmt(b->chatter[i].saturation_fraction, "%.3f"), fmt(a->chatter[i].nyquist_power_share, "%.3g"),
                             fmt(b->chatter[i].nyquist_power_share, "%.3g")});
        }
      }
    }
  }
  for (const RunRecord& r : d.runs) {
    for (const ChatterResult& c : r.chatter) {
      call.rows.push_back({r.key.gains, ts_str(r.key.ts), plant_name(r.key.plant), to_string(r.key.controller),
                           to_string(r.key.feedforward), kInputNames[c.input], fmt(c.saturation_fraction, "%.6g"),
                           fmt(c.sign_flip_rate, "%.6g"), fmt(c.increment_reversal_rate, "%.6g"),
                           fmt(c.total_variation_per_s, "%.6g"), fmt(c.nyquist_power_share, "%.6g")});
    }
  }
  rb.add(ct);
  rb.csv_only(call);
  rb.figures_of("chattering");
}

void one_step_tables(DocBuilder& rb);
void closed_loop_tables(DocBuilder& rb);

// 5: the design model's one-step S(k+1) defect over the band, per cell and channel (F19).
void adequacy_table(DocBuilder& rb) {
  const VerdictThresholds th;
  rb.doc.p("Design-model adequacy (F19): from each state of the true-plant flight (DTQSMC, consistent feed-forward) "
           "and its held input, the largest change of S(k+1) between the true plant and one Euler step, over the "
           "channel's band; adequate below " + fmt(th.adequacy_ratio, "%g") + " (adequacy_ratio).");
  Table t{"design_model_adequacy", "One-step S(k+1) defect of the Euler model over the band, DTQSMC, consistent feed-forward",
          {"gains", "t_s [s]", "channel", "defect", "band", "defect / band", "adequate"}, {}};
  for (const AdequacyCase& a : adequacy_cases(rb.d)) {
    t.rows.push_back({a.gains, ts_str(a.ts), kChannelNames[a.channel], fmt(a.defect, "%.3g"),
                      a.band ? fmt(*a.band, "%.3g") : "none", a.ratio ? fmt(*a.ratio, "%.3g") : "n/a",
                      a.ratio && *a.ratio < th.adequacy_ratio ? "yes" : "no"});
  }
  rb.add(t);
}

// 5. Discretisation mismatch: the ladder, one step, the closed loop.
void mismatch_section(DocBuilder& rb) {
  const ReportData& d = rb.d;
  Document& doc = rb.doc;
  doc.h(2, "5. Discretisation mismatch and sensitivity", "mismatch");
  doc.p("One step: from about 200 states along each hybrid run, the true flow over one sample (CVODE at rtol "
        "1e-13) minus one Euler step (19)-(24) under the same held input. Over a ladder of step sizes (states of "
        "the gains (84), t_s = 1 ms run) the fitted order of the defect is the slope on log-log axes; forward "
        "Euler's local error is of order 2.");
  Table ls{"one_step_ladder", "One-step defect max |D| per state group against the step h, and the fitted order",
           {"h [s]", "position [m]", "attitude [rad]", "velocity [m/s]", "rate [rad/s]"}, {}};
  if (d.ladder) {
    const OneStepMismatch& L = *d.ladder;
    for (std::size_t i = 0; i < L.h.size(); ++i) {
      std::vector<std::string> row = {fmt(L.h[i], "%g")};
      for (int g = 0; g < 4; ++g) {
        row.push_back(fmt(*std::max_element(L.max_abs[i].begin() + 3 * g, L.max_abs[i].begin() + 3 * g + 3), "%.3e"));
      }
      ls.rows.push_back(row);
    }
    ls.rows.push_back({"fitted order", fmt(L.group_order[0], "%.3f"), fmt(L.group_order[1], "%.3f"),
                       fmt(L.group_order[2], "%.3f"), fmt(L.group_order[3], "%.3f")});
    rb.add(ls);
  } else {
    doc.p("The ladder was not run: its cell (gains (84), t_s = 1 ms) did not finish.");
    rb.csv_only(ls);  // one_step_ladder.csv: the header only
  }
  one_step_tables(rb);
  closed_loop_tables(rb);
  adequacy_table(rb);
}

// 5: the one-step defect at h = t_s along each run.
void one_step_tables(DocBuilder& rb) {
  const ReportData& d = rb.d;
  Table os{"one_step", "One-step defect at h = t_s along each run (DTQSMC, law as printed): max and RMS per state",
           {"gains", "t_s [s]", "state", "max |D|", "RMS D"}, {}};
  Table osd{"one_step_summary", "One-step defect at h = t_s: max |D| per state group",
            {"gains", "t_s [s]", "position [m]", "attitude [rad]", "velocity [m/s]", "rate [rad/s]"}, {}};
  for (const CellMismatch& m : d.mismatch) {
    if (!m.one_step || m.one_step->max_abs.empty()) continue;
    const auto& mx = m.one_step->max_abs[0];
    const auto& rm = m.one_step->rms[0];
    std::vector<std::string> row = {m.key.gains, ts_str(m.key.ts)};
    for (int g = 0; g < 4; ++g) row.push_back(fmt(*std::max_element(mx.begin() + 3 * g, mx.begin() + 3 * g + 3), "%.3e"));
    osd.rows.push_back(row);
    for (int i = 0; i < kStateDim; ++i) os.rows.push_back({m.key.gains, ts_str(m.key.ts), kStateNames[i], fmt(mx[i], "%.6g"), fmt(rm[i], "%.6g")});
  }
  rb.add(osd);
  rb.csv_only(os);
}

// 5: the hybrid trajectory against the Euler one, and the induced S(k+1) mismatch.
void closed_loop_tables(DocBuilder& rb) {
  const ReportData& d = rb.d;
  Document& doc = rb.doc;
  doc.p("Closed loop: the hybrid trajectory minus the Euler trajectory of the same cell, and the mismatch the "
        "sampled-data plant induces in S(k+1) in one step (true X(k+1) against the Euler prediction from X(k) "
        "with the same held input). Full table: closed_loop.csv.");
  Table cl{"closed_loop_summary", "Hybrid - Euler, DTQSMC, law as printed: max |difference| and one-step S(k+1) mismatch",
           {"gains", "t_s [s]", "samples", "x [m]", "z [m]", "phi [rad]", "theta [rad]", "S_z", "S_phi", "S_theta", "S_psi"}, {}};
  Table clall{"closed_loop", "", {"gains", "t_s [s]", "controller", "feedforward", "quantity", "max_abs", "rms"}, {}};
  for (const CellMismatch& m : d.mismatch) {
    const ClosedLoopMismatch& c = m.closed_loop;
    for (int i = 0; i < kStateDim; ++i) {
      clall.rows.push_back({m.key.gains, ts_str(m.key.ts), to_string(m.key.controller), to_string(m.key.feedforward),
                            kStateNames[i], fmt(c.max_abs[i], "%.6g"), fmt(c.rms[i], "%.6g")});
    }
    for (int ch = 0; ch < kChannelCount; ++ch) {
      clall.rows.push_back({m.key.gains, ts_str(m.key.ts), to_string(m.key.controller), to_string(m.key.feedforward),
                            std::string("S_") + kChannelNames[ch] + "(k+1)", fmt(c.s_max[ch], "%.6g"), fmt(c.s_rms[ch], "%.6g")});
    }
    if (m.key.controller != ControllerType::dtqsmc || m.key.feedforward != Feedforward::as_printed) continue;
    cl.rows.push_back({m.key.gains, ts_str(m.key.ts), std::to_string(c.samples), fmt(c.max_abs[kX], "%.3g"),
                       fmt(c.max_abs[kZ], "%.3g"), fmt(c.max_abs[kPhi], "%.3g"), fmt(c.max_abs[kTheta], "%.3g"),
                       fmt(c.s_max[kChZ], "%.3g"), fmt(c.s_max[kChPhi], "%.3g"), fmt(c.s_max[kChTheta], "%.3g"),
                       fmt(c.s_max[kChPsi], "%.3g")});
  }
  rb.add(cl);
  rb.csv_only(clall);
  rb.figures_of("mismatch");
}

// 5 (continued). Integrator independence and sensitivity.
void sensitivity_section(DocBuilder& rb) {
  const ReportData& d = rb.d;
  Document& doc = rb.doc;
  doc.p("Integrator independence and sensitivity: every hybrid run repeated with tolerances 100x tighter, every "
        "run repeated with the disturbance scaled by (1 + 1e-12). A run is sensitive when that perturbation "
        "moves a position or angle by more than 1e-6 (amplification beyond 10^6) or changes how it ends; its "
        "fitness is then printed to fewer decimals. Full table: sensitivity.csv.");
  Table ss{"sensitivity_summary", "Runs flagged sensitive, and the largest changes, per controller and plant",
           {"controller", "plant", "runs", "sensitive", "largest change, tighter tolerance [m, rad]",
            "largest change, 1e-12 perturbation [m, rad]", "largest fitness change [points]"}, {}};
  Table sall{"sensitivity", "", {"gains", "t_s [s]", "plant", "controller", "feedforward", "status", "tight_state_change",
                                 "perturbed_state_change", "sensitive", "max_fitness_change", "average_decimals"}, {}};
  for (ControllerType c : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
    for (PlantKind plant : {PlantKind::hybrid, PlantKind::euler}) {
      int n = 0, sens = 0;
      double tight = 0, pert = 0, fdel = 0;
      for (const RunRecord& r : d.runs) {
        if (r.key.controller != c || r.key.plant != plant) continue;
        ++n;
        sens += r.sensitive;
        if (r.tight_state_change) tight = std::max(tight, *r.tight_state_change);
        pert = std::max(pert, r.perturbed_state_change);
        fdel = std::max(fdel, *std::max_element(r.fitness_delta.begin(), r.fitness_delta.end()));
      }
      ss.rows.push_back({to_string(c), plant_name(plant), std::to_string(n), std::to_string(sens),
                         plant == PlantKind::hybrid ? fmt(tight, "%.2e") : "n/a", fmt(pert, "%.2e"), fmt(fdel, "%.2e")});
    }
  }
  for (const RunRecord& r : d.runs) {
    sall.rows.push_back({r.key.gains, ts_str(r.key.ts), plant_name(r.key.plant), to_string(r.key.controller),
                         to_string(r.key.feedforward), to_string(r.status),
                         r.tight_state_change ? fmt(*r.tight_state_change, "%.3e") : "",
                         fmt(r.perturbed_state_change, "%.3e"), r.sensitive ? "yes" : "no",
                         fmt(*std::max_element(r.fitness_delta.begin(), r.fitness_delta.end()), "%.3e"),
                         std::to_string(r.average_decimals)});
  }
  rb.add(ss);
  rb.csv_only(sall);
}

// 5b. The region each gain set survives (robustness.hpp).
void robustness_section(DocBuilder& rb) {
  const ReportData& d = rb.d;
  const RobustnessData& r = d.robustness;
  Document& doc = rb.doc;
  doc.h(2, "5b. Robustness: the initial offsets and the x moves each gain set survives", "robustness");
  Table t{"robustness",
          "Per gain set, t_s, plant and quantity: the bisected edge of survival (for the x move, the duration of the move)",
          {"gains", "t_s [s]", "plant", "quantity", "unit", "outcome", "survived", "failed", "resolution [%]", "monotone",
           "how the failed flight ended", "flights"},
          {}};
  for (const RobustEdge& e : r.edges) {
    const EdgeSearch& s = e.search;
    t.rows.push_back({e.gains, ts_str(e.ts), plant_name(e.plant), info(e.quantity).name, info(e.quantity).unit,
                      to_string(s.outcome), fmt(s.survived, "%.4g"), fmt(s.failed, "%.4g"),
                      fmt(100.0 * s.resolution, "%g"), s.outcome != EdgeOutcome::bracketed ? "n/a" : (s.monotone ? "yes" : "no"),
                      s.failed_status, std::to_string(s.flights)});
  }
  if (!r.options.enabled) {
    doc.p("Not run (disabled).");
    rb.csv_only(t);
    return;
  }
  doc.p(md_text("Theorems 1-2 treat the sliding channels; the outer loop x -> theta_d (25) -> theta (and y -> phi_d "
                "(26) -> phi), with lambda_x2 = lambda_y2 = 1e-4, is a lightly damped oscillator of about "
                "sqrt(g lambda_x1) rad/s whose torque is limited to tau_max. This section measures, by flying, how far "
                "from the paper's gentle flight each gain set still reaches its trajectory. " +
                survival_definition(r.options) + " 'survived' is the largest offset (for x_move: the shortest move) "
                "flown that survived, 'failed' the nearest one that did not; 'all_survive' / 'all_fail' mean the "
                "whole bracket did, and no edge is claimed. Edges are known to the resolution only: near an edge "
                "survival may alternate at a finer scale."));
  for (const char* g : kGridGainSets) doc.p(md_text(tracking_scope(d, g)));
  doc.p(md_text(std::to_string(r.edges.size()) + " of " + std::to_string(r.planned) + " searches finished, " +
                fmt(r.wall_s, "%.1f") + " s wall time on the report's threads."));
  rb.add(t);
  // F20's flights at the small offsets: convergence apart from non-divergence (robustness.hpp).
  Table f{"small_offsets",
          "Per gain set, plant, quantity and scale of the physically small offset (CVODE on the true plant): the "
          "largest position error over each half of the flight, and their ratio (F20 judges it)",
          {"gains", "t_s [s]", "plant", "quantity", "scale", "offset", "unit", "first half [m]", "second half [m]",
           "second / first", "how the flight ended"},
          {}};
  for (const SmallOffsetFlight& s : r.small_offsets) {
    f.rows.push_back({s.gains, ts_str(s.ts), plant_name(s.plant), info(s.quantity).name, fmt(s.scale, "%g"),
                      fmt(s.value, "%g"), info(s.quantity).unit, fmt(s.probe.first, "%.4g"), fmt(s.probe.last, "%.4g"),
                      fmt(s.probe.last / s.probe.first, "%.4g"), s.probe.status});
  }
  rb.add(f);
}

// 5c. Certificates and witnesses of the band on the true plant (certificates.hpp).
void certificates_section(DocBuilder& rb) {
  const ReportData& d = rb.d;
  const CertificatesData& cd = d.certificates;
  Document& doc = rb.doc;
  doc.h(2, "5c. Certificates: the band proven and refuted for every admissible disturbance", "certificates");
  Table t{"certificates",
          "Per gain set, t_s and channel (DTQSMC, consistent feed-forward, true plant): the Euler band the paper's "
          "proof gives, the scenario's own max|S|, the falsifier's witness and the certified band (units of S)",
          {"gains", "t_s [s]", "channel", "Euler band", "nominal max|S|", "witness", "certified", "certified / witness",
           "verdict", "certificate", "why undecided", "falsified", "witness / certified"},
          {}};
  for (const CertificateCell& c : cd.cells) {
    for (const ChannelVerdict& v : c.run.channels) {
      const FalsifierResult* f = v.falsifier ? &*v.falsifier : nullptr;
      t.rows.push_back({c.gains, ts_str(c.ts), kChannelNames[v.channel], v.euler_band ? fmt(*v.euler_band, "%.4g") : "",
                        fmt(v.nominal_max, "%.4g"), f ? fmt(f->witness_band, "%.4g") : "",
                        v.certificate.band ? fmt(*v.certificate.band, "%.4g") : "",
                        v.tightness ? fmt(*v.tightness, "%.3f") : "", v.verdict, v.certificate.status, v.certificate.reason,
                        f ? fmt(f->falsification_rate, "%.2g") : "",
                        f && v.certificate.band ? fmt(f->witness_band / *v.certificate.band, "%.4f") : ""});
    }
  }
  if (!cd.options.enabled) {
    doc.p("Not run (disabled).");
    rb.csv_only(t);
    return;
  }
  int held = 0, failed = 0, undecided = 0, contradictions = 0;
  double worst_tight = 0.0;
  for (const CertificateCell& c : cd.cells) {
    for (const ChannelVerdict& v : c.run.channels) {
      if (v.verdict.rfind("holds", 0) == 0) ++held;
      else if (v.verdict.rfind("fails", 0) == 0) ++failed;
      else ++undecided;
      if (v.contradiction) ++contradictions;
      if (v.tightness) worst_tight = std::max(worst_tight, *v.tightness);
    }
  }
  doc.p(md_text(
      "For every disturbance with |delta_c(t)| <= d_c (any measurable signal, not only the paper's sinusoids), the "
      "certificate proves an upper bound on |S_c| at every sample of the true sampled-data loop, in outward-rounded "
      "ball arithmetic; the falsifier (CMA-ES over per-sample values on a window, " +
      std::to_string(cd.options.trials) + " seeded trial(s) of " + std::to_string(cd.options.budget) +
      " simulations per channel here) gives a lower bound, a replayable signal confirmed on CVODE. So witness <= "
      "sup max|S| <= certified. The paper's claim is that S stays in the Euler band: 'holds' when the certified "
      "band is within it, 'fails' when a witness leaves it. Of " + std::to_string(held + failed + undecided) +
      " channel-cells: " + std::to_string(held) + " hold, " + std::to_string(failed) + " fail, " +
      std::to_string(undecided) + " undecided; the largest certified / witness is " + fmt(worst_tight, "%.3f") +
      (contradictions ? "; " + std::to_string(contradictions) + " witnesses exceed their certificate (a CONTRADICTION)"
                      : "; no witness exceeds its certificate") + "."));
  doc.p(md_text("The outer loop (25), (26) is inside the proof: the desired attitude, its rate, second difference and "
                "one-step prediction error and the x, y tracking errors are enclosed over the flight's horizon, phase by "
                "phase, and a channel reading them is 'certified up to T_cert' where a phase does not close (the "
                "reason is in the table). psi with I_x = I_y reads none of it (its drift is zero, psi_d = 0) and is "
                "certified for all time; its witness is replayed on the exact map in ball arithmetic, a proven lower "
                "end. docs/certificates.md states every assumption."));
  rb.add(t);
  rb.figures_of("certificates");
  doc.p(md_text(std::to_string(cd.cells.size()) + " of " + std::to_string(cd.planned) + " cells, " +
                fmt(cd.wall_s, "%.1f") + " s wall time on the report's threads."));
}

// 6. Runs that did not complete, cells not run, figures not drawn.
void failed_runs_section(DocBuilder& rb) {
  const ReportData& d = rb.d;
  Document& doc = rb.doc;
  const std::vector<FigureResult>& figs = rb.figs;
  doc.h(2, "6. Runs that did not complete", "failed-runs");
  Table fr{"failed_runs", "Runs stopped by a failure (their metrics cover the samples before it)",
           {"gains", "t_s [s]", "plant", "controller", "feedforward", "status", "message"}, {}};
  for (const RunRecord& r : d.runs) {
    if (r.status == RunStatus::ok) continue;
    fr.rows.push_back({r.key.gains, ts_str(r.key.ts), plant_name(r.key.plant), to_string(r.key.controller),
                       to_string(r.key.feedforward), to_string(r.status), r.message});
  }
  // Every table's CSV is written on every run, empty ones as a header, so that no CSV of an
  // earlier report (an interrupted one, say) survives beside this one.
  if (fr.rows.empty()) {
    doc.p(d.complete() ? "Every run completed." : "Every finished run completed.");
    rb.csv_only(fr);
  } else {
    rb.add(fr);
  }
  Table nr{"not_run", "Cells not run (interrupted): both plants of each are missing from every table",
           {"gains", "t_s [s]", "controller", "feedforward"}, {}};
  for (const RunKey& k : d.not_run) {
    nr.rows.push_back({k.gains, ts_str(k.ts), to_string(k.controller), to_string(k.feedforward)});
  }
  if (d.complete()) rb.csv_only(nr);
  else rb.add(nr);

  std::vector<std::string> missing;
  for (const FigureResult& f : figs) {
    if (!f.ok) missing.push_back(f.name + " (" + f.error + ")");
  }
  if (!missing.empty()) {
    doc.h(2, "Figures not drawn", "figures-missing");
    doc.p(std::to_string(missing.size()) + " of " + std::to_string(figs.size()) + " figures are missing: " + join(missing) +
          ". Their data and scripts are in figures/; the tables above are complete.");
  }
}

// 7. The errata ledger, rendered from its Markdown.
void errata_section(DocBuilder& rb) {
  Document& doc = rb.doc;
  doc.h(2, "7. Errata ledger", "errata");
  doc.p("How the suite reads each slip of the paper (`verification/errata.md`, as compiled into this program):");
  doc.markdown(embedded_errata(), 2);
}

// 8. The configuration, program and versions; the scenario collapsed.
void configuration_section(DocBuilder& rb) {
  const ReportData& d = rb.d;
  Document& doc = rb.doc;
  doc.h(2, "8. Configuration", "configuration");
  doc.p("The base scenario (the grid varies its gains, t_s, plant, controller and feed-forward); program "
        "vtolverify " + std::string(kVersion) + ", SUNDIALS " + d.sundials + "; wall time " +
        fmt(d.wall_s, "%.2f") + " s on " + std::to_string(d.jobs) + " threads.");
  doc.details_begin("The base scenario as JSON");
  doc.pre(to_json(d.base).dump(2));
  doc.details_end();
}

}  // namespace

Document build_document(const ReportData& d, const std::vector<Finding>& fs, std::vector<Table>& tables_out,
                        const std::vector<FigureResult>& figs, const std::filesystem::path& dir) {
  DocBuilder rb{d, figs, dir, {}, {}};
  front_matter(rb, fs);
  summary_section(rb, fs);
  findings_section(rb, fs);
  variants_section(rb, fs);
  admissibility_section(rb);
  tables_section(rb);
  band_section(rb);
  chattering_section(rb);
  mismatch_section(rb);
  sensitivity_section(rb);
  robustness_section(rb);
  certificates_section(rb);
  repair_section(rb);
  failed_runs_section(rb);
  errata_section(rb);
  configuration_section(rb);
  tables_out = std::move(rb.tables);
  return std::move(rb.doc);
}

}  // namespace vtol

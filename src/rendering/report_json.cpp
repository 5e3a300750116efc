#include "rendering/report_json.hpp"
#include "vtolverify/rendering/certify_output.hpp"

#include <cmath>
#include <string>

#include "vtolverify/output/format.hpp"
#include "vtolverify/judgement/robustness_text.hpp"
#include "vtolverify/judgement/paper_tables.hpp"
#include "vtolverify/version.hpp"

namespace vtol {

namespace {

using nlohmann::json;

// Every check-gains condition, with the gain set and t_s it was evaluated at.
json conditions_json(const ReportData& d) {
  json conds = json::array();
  for (const auto& [key, cs] : d.conditions) {
    for (const Condition& c : cs) {
      json e = to_json(c);
      e["gains"] = key.gains;
      e["ts"] = key.ts;
      conds.push_back(e);
    }
  }
  return conds;
}

// The admissible t_s ranges (analysis/linear/admissibility.hpp: admissible_ts).
json admissible_json(const ReportData& d) {
  json adm = json::array();
  for (const TsAnswer& a : d.admissible) {
    for (const TsAdmissibility& ch : a.channels) {
      json iv = json::array();
      for (const TsInterval& i : ch.admissible) iv.push_back({i.lo, i.hi});
      adm.push_back({{"gains", a.gains}, {"controller", to_string(a.controller)},
                     {"model", a.model == LoopModel::euler ? "euler" : "zoh"}, {"channel", ch.channel},
                     {"intervals_s", iv}, {"first_failing", ch.first_failing.empty() ? json(nullptr) : json(ch.first_failing)}});
    }
  }
  return {{"ts_min", kAdmissibleTsMin}, {"ts_max", kAdmissibleTsMax}, {"grid_step", kAdmissibleTsStep},
                        {"edge_tolerance", kAdmissibleTsTol}, {"answers", adm}};
}

// Per flight: its status, the fitness (Tables 2-3 and every flight's), the band, chattering
// and sensitivity, each an array in the report's run order.
void runs_json(const ReportData& d, json& j) {
  json fit = json::array(), fit_all = json::array(), qsm = json::array(), chat = json::array(), sens = json::array(),
       runs = json::array();
  for (const RunRecord& r : d.runs) {
    json run = key_json(r.key);
    run["status"] = to_string(r.status);
    run["message"] = r.message;
    run["samples"] = r.samples;
    run["wall_s"] = r.wall_s;
    runs.push_back(run);
    for (int s = 0; s <= kTrackedCount; ++s) {
      const bool avg = s == kTrackedCount;
      if (!avg && s == kTrPsi) continue;
      const std::string state = avg ? "average" : kTrackedNames[s];
      json e = key_json(r.key);
      e["state"] = state;
      e["value"] = opt_json(avg ? r.metrics.fitness_average : r.metrics.fitness[s]);
      e["decimals"] = avg ? r.average_decimals : r.fitness_decimals[s];
      e["max_change_in_repeats"] = avg ? r.average_delta : r.fitness_delta[s];
      // `fitness` is Tables 2 and 3 reproduced: the paper's controller and law (DTQSMC, as
      // printed), one element per {gains, ts, plant, state}; `fitness_all` has every flight.
      const bool table = r.key.controller == ControllerType::dtqsmc && r.key.feedforward == Feedforward::as_printed;
      if (table) {
        json t = e;
        t["paper"] = opt_json(paper_fitness(r.key.gains, r.key.ts, state));
        fit.push_back(t);
      }
      fit_all.push_back(e);
    }
    for (const QsmResult& q : r.qsm) {
      json e = key_json(r.key);
      e["channel"] = kChannelNames[q.channel];
      e["band"] = opt_json(q.band);
      e["reaching_step"] = q.reaching_step ? json(*q.reaching_step) : json(nullptr);
      e["max_abs_after_reaching"] = q.max_abs_after_reaching;
      e["inside_fraction"] = q.inside_fraction;
      e["sign_alternation_rate"] = q.sign_alternation_rate;
      e["verdict"] = q.verdict;
      qsm.push_back(e);
    }
    for (const ChatterResult& c : r.chatter) {
      json e = key_json(r.key);
      e["input"] = kInputNames[c.input];
      e["saturation_fraction"] = c.saturation_fraction;
      e["sign_flip_rate"] = c.sign_flip_rate;
      e["increment_reversal_rate"] = c.increment_reversal_rate;
      e["total_variation_per_s"] = c.total_variation_per_s;
      e["nyquist_power_share"] = c.nyquist_power_share;
      chat.push_back(e);
    }
    json e = key_json(r.key);
    e["tight_state_change"] = opt_json(r.tight_state_change);
    e["perturbed_state_change"] = r.perturbed_state_change;
    e["sensitive"] = r.sensitive;
    sens.push_back(e);
  }
  j["runs"] = runs;
  j["fitness"] = fit;
  j["fitness_all"] = fit_all;
  j["qsm"] = qsm;
  j["chattering"] = chat;
  j["sensitivity"] = sens;
}

// The one-step defect per cell, the ladder over step sizes, the closed-loop difference.
json mismatch_json(const ReportData& d) {
  json one = json::array(), closed = json::array();
  for (const CellMismatch& m : d.mismatch) {
    if (m.one_step && !m.one_step->max_abs.empty()) {
      for (int i = 0; i < kStateDim; ++i) {
        json e = key_json(m.key, false);
        e["h"] = m.one_step->h[0];
        e["state"] = kStateNames[i];
        e["max_abs"] = m.one_step->max_abs[0][i];
        e["rms"] = m.one_step->rms[0][i];
        one.push_back(e);
      }
    }
    json e = key_json(m.key, false);
    e["samples"] = m.closed_loop.samples;
    for (int i = 0; i < kStateDim; ++i) {
      e["max_abs"][kStateNames[i]] = m.closed_loop.max_abs[i];
      e["rms"][kStateNames[i]] = m.closed_loop.rms[i];
    }
    for (int c = 0; c < kChannelCount; ++c) {
      e["s_next_max_abs"][kChannelNames[c]] = m.closed_loop.s_max[c];
      e["s_next_rms"][kChannelNames[c]] = m.closed_loop.s_rms[c];
    }
    closed.push_back(e);
  }
  json ladder = nullptr;  // null: its cell did not finish
  if (d.ladder) {
    const OneStepMismatch& L = *d.ladder;
    ladder = {{"h", L.h}, {"points", L.points}};
    for (int i = 0; i < kStateDim; ++i) {
      json col = json::array();
      for (const auto& row : L.max_abs) col.push_back(row[i]);
      ladder["max_abs"][kStateNames[i]] = col;
      ladder["order"][kStateNames[i]] = L.order[i];
    }
    for (int g = 0; g < 4; ++g) ladder["group_order"][kStateGroups[g]] = L.group_order[g];
  }
  return {{"one_step", one}, {"one_step_ladder", ladder}, {"closed_loop", closed}};
}

// The region-of-attraction searches (robustness.hpp); an unset edge is null.
// Section 5d (repair.hpp): every cell per channel, and the tuned gains per t_s.
json repair_json(const ReportData& d) {
  const RepairData& r = d.repair;
  json cells = json::array(), tuned = json::array();
  for (const RepairCell& c : r.cells) {
    json ch = json::array();
    for (int k = 0; k < 4; ++k) {
      const RepairChannel& x = c.ch[static_cast<std::size_t>(k)];
      ch.push_back({{"channel", kChannelNames[k]}, {"max_abs_S", x.max_abs_S}, {"max_abs_S_t", x.max_abs_S_t},
                    {"euler_band", opt_json(x.euler_band)},
                    {"saturation_share", x.saturation_share}, {"sign_flip_rate", x.sign_flip_rate},
                    {"certified_band", opt_json(x.certified)}, {"certificate", x.certificate_status},
                    {"reason", x.reason}});
    }
    cells.push_back({{"gains", c.gains}, {"t_s", c.ts}, {"design_model", to_string(c.design)}, {"flight", c.status},
                     {"channels", ch}});
  }
  for (std::size_t i = 0; i < r.tuned.size() && i < std::size(kGridSampleTimes); ++i) {
    for (const ChannelTune& t : r.tuned[i].channels) {
      tuned.push_back({{"t_s", kGridSampleTimes[i]}, {"channel", kChannelNames[t.channel]}, {"feasible", t.feasible},
                       {"lambda", t.lambda}, {"k1", t.k1}, {"k2", t.k2},
                       {"objective", t.feasible && std::isfinite(t.objective) ? json(t.objective) : json(nullptr)},
                       {"reason", t.reason}});
    }
  }
  return {{"enabled", r.options.enabled}, {"tune_budget", r.options.tune_budget}, {"wall_s", r.wall_s},
          {"cells", cells}, {"tuned", tuned}};
}

json robustness_json(const ReportData& d) {
  const RobustnessData& r = d.robustness;
  const RobustnessOptions& o = r.options;
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json edges = json::array();
  for (const RobustEdge& e : r.edges) {
    const EdgeSearch& s = e.search;
    json checks = json::array();
    for (const EdgeCheck& c : s.checks) {
      checks.push_back({{"value", c.value}, {"survived", c.probe.survived}, {"status", c.probe.status}});
    }
    edges.push_back({{"gains", e.gains}, {"ts", e.ts}, {"plant", to_string(e.plant)},
                     {"quantity", info(e.quantity).name}, {"unit", info(e.quantity).unit},
                     {"bracket", {s.good, s.bad}}, {"outcome", to_string(s.outcome)},
                     {"survived_edge", num(s.survived)}, {"failed_edge", num(s.failed)},
                     {"failed_status", s.failed_status}, {"resolution", s.resolution}, {"monotone", s.monotone},
                     {"checks", checks}, {"flights", s.flights}, {"confirmed_on_cvode", e.confirmed},
                     {"cvode_flights", e.cvode_flights}, {"wall_s", e.wall_s}});
  }
  json small = json::array();
  for (const SmallOffsetFlight& f : r.small_offsets) {
    small.push_back({{"gains", f.gains}, {"ts", f.ts}, {"plant", to_string(f.plant)}, {"quantity", info(f.quantity).name},
                     {"unit", info(f.quantity).unit}, {"scale", f.scale}, {"value", f.value}, {"status", f.probe.status},
                     {"first_half_m", num(f.probe.first)}, {"second_half_m", num(f.probe.last)}});
  }
  return {{"enabled", o.enabled}, {"ts", o.ts}, {"resolution", o.resolution}, {"flight_s", o.flight_s},
          {"settle_s", o.settle_s}, {"growth_limit", o.growth_limit}, {"tolerance_m", o.tolerance_m}, {"window_s", o.window_s},
          {"move_bad_s", o.move_bad_s}, {"survival", survival_definition(o)}, {"searches_planned", r.planned},
          {"interrupted", r.interrupted}, {"wall_s", r.wall_s}, {"edges", edges}, {"small_offsets", small}};
}

json findings_json(const std::vector<Finding>& fs) {
  json fj = json::array();
  for (const Finding& f : fs) {
    fj.push_back({{"id", f.id}, {"claim", f.claim}, {"reference", f.reference}, {"verdict", f.verdict}, {"headline", f.headline}, {"details", f.details}, {"rule", f.rule}, {"evidence", f.evidence()}, {"suite", f.suite}});
  }
  return fj;
}

json variants_json(const ReportData& d) {
  json vj = json::array();
  for (const VariantResult& v : d.variants) {
    json verdicts = json::array();
    for (const VariantVerdict& w : v.verdicts) verdicts.push_back({{"id", w.id}, {"verdict", w.verdict}, {"headline", w.headline}});
    vj.push_back({{"name", v.name}, {"description", v.description},
                  {"skipped", v.skipped.empty() ? json(nullptr) : json(v.skipped)}, {"wall_s", v.wall_s}, {"findings", verdicts}});
  }
  return vj;
}

// The rules' thresholds with the verdicts that move at 0.8x and 1.2x, the z band on the true
// plant against both bands, and the design model's one-step adequacy (findings.hpp).
json verdict_rules_json(const ReportData& d) {
  const VerdictThresholds th;
  json thr = json::array();
  for (const ThresholdSensitivity& s : threshold_sensitivity(d, th)) {
    thr.push_back({{"name", s.name}, {"value", s.value}, {"change_at_0.8", s.change_low}, {"change_at_1.2", s.change_high}});
  }
  json z = json::array();
  for (ControllerType c : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
    for (Feedforward ff : {Feedforward::as_printed, Feedforward::consistent}) {
      for (const BandCase& b : band_cases(d, th, PlantKind::hybrid, ff, c)) {
        if (b.channel != kChZ) continue;
        json e = key_json(b.run->key);
        e["epsilon"] = b.epsilon;
        e["band"] = opt_json(b.band);
        e["sampled_data_band"] = opt_json(b.sampled_band);
        e["max_abs_after_reaching"] = b.max_abs;
        e["bin"] = b.bin;
        z.push_back(e);
      }
    }
  }
  json adequacy = json::array();
  for (const AdequacyCase& a : adequacy_cases(d)) {
    adequacy.push_back({{"gains", a.gains}, {"ts", a.ts}, {"channel", kChannelNames[a.channel]}, {"defect", a.defect},
                        {"band", opt_json(a.band)}, {"ratio", opt_json(a.ratio)}});
  }
  return {{"thresholds", thr}, {"z_sampled_data_band", z}, {"design_model_adequacy", adequacy}};
}

}  // namespace

nlohmann::json report_json(const ReportData& d, const std::vector<Finding>& fs) {
  using nlohmann::json;
  json j;
  j["program"] = {{"name", "vtolverify"}, {"version", kVersion}, {"sundials", d.sundials}};
  j["wall_s"] = d.wall_s;
  j["jobs"] = d.jobs;
  j["complete"] = d.complete();
  j["cells_planned"] = d.cells_planned;
  j["cells_done"] = d.cells_planned - d.not_run.size();
  j["interrupted_by_signal"] = d.interrupted_by ? json(d.interrupted_by) : json(nullptr);
  json nr = json::array();
  for (const RunKey& k : d.not_run) nr.push_back(key_json(k, false));
  j["not_run"] = nr;
  j["config"] = to_json(d.base);
  j["mission_note"] = "the reference mission is a reconstruction from the paper's text (errata E17)";
  j["conditions"] = conditions_json(d);
  j["admissible_ts"] = admissible_json(d);
  runs_json(d, j);
  j["mismatch"] = mismatch_json(d);
  j["robustness"] = robustness_json(d);
  {
    json cells = json::array();
    for (const CertificateCell& c : d.certificates.cells) {
      json cell = to_json(c.run);
      cell["gains"] = c.gains;
      cell["t_s"] = c.ts;
      cells.push_back(std::move(cell));
    }
    j["certificates"] = {{"enabled", d.certificates.options.enabled},
                         {"falsifier_trials", d.certificates.options.trials},
                         {"falsifier_budget", d.certificates.options.budget},
                         {"wall_s", d.certificates.wall_s},
                         {"cells", cells}};
  }
  j["repair"] = repair_json(d);
  j["findings"] = findings_json(fs);
  j["variants"] = variants_json(d);
  if (!fs.empty()) j["verdict_rules"] = verdict_rules_json(d);
  return j;
}

}  // namespace vtol

// assessment.json, the one-page document and the S figures of `vtolverify assess`.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "vtolverify/output/format.hpp"
#include "vtolverify/io/files.hpp"
#include "vtolverify/rendering/assess_output.hpp"
#include "vtolverify/rendering/certify_output.hpp"
#include "vtolverify/rendering/tune_output.hpp"

namespace vtol {

namespace {

// A value as the report prints it (format.hpp), "none" where there is none.
std::string pct(double share) { return num(100.0 * share) + " %"; }
const char* plant_label(PlantKind p) { return p == PlantKind::hybrid ? "hybrid (CVODE + ZOH)" : "euler (design model)"; }

nlohmann::json flight_json(const AssessFlight& f, int c) {
  const QsmResult& q = f.qsm[c];
  return {{"status", to_string(f.traj.status)},
          {"band_verdict", q.verdict},
          {"max_abs_S_after_reaching", q.max_abs_after_reaching},
          {"inside_fraction", q.inside_fraction},
          {"sign_alternation_rate", q.sign_alternation_rate},
          {"input_saturation_fraction", f.chatter[c].saturation_fraction},
          {"input_sign_flip_rate", f.chatter[c].sign_flip_rate}};
}

nlohmann::json channel_json(const Assessment& a, const ChannelAssessment& c) {
  nlohmann::json j = {{"channel", kChannelNames[c.channel]},
                      {"verdict", c.verdict},
                      {"reason", c.reason},
                      {"band", opt_json(c.band)},
                      {"band_source", c.band_from_requirement ? "requirement" : "beta x the Euler band"},
                      {"euler_band", opt_json(c.euler_band)},
                      {"misses", c.misses},
                      {"admissible", {{"euler", c.admissible_euler}, {"zoh", c.admissible_zoh}}},
                      {"failing", {{"euler", c.failing_euler}, {"zoh", c.failing_zoh}}},
                      {"spectral_radius", {{"euler", c.radius_euler}, {"zoh", c.radius_zoh}}},
                      {"max_ts", {{"largest_ts", opt_json(c.max_ts)}, {"at_least_search_end", c.max_ts_open},
                                  {"first_failing", c.max_ts_limit}}},
                      {"certified_ts", {{"largest_grid_ts", opt_json(c.certified_ts)}, {"then", c.certified_ts_limit}}},
                      {"hybrid", flight_json(a.hybrid, c.channel)},
                      {"euler", flight_json(a.euler, c.channel)}};
  if (c.certificate) {
    const ChannelVerdict& v = *c.certificate;
    j["certificate"] = {{"verdict", v.verdict}, {"status", v.certificate.status}, {"certified_band", opt_json(v.certificate.band)},
                        {"witness_band", v.falsifier ? nlohmann::json(v.falsifier->witness_band) : nlohmann::json(nullptr)},
                        {"reason", v.certificate.reason}};
  }
  if (c.repair) {
    j["repair"] = {{"feasible", c.repair->feasible}, {"lambda", c.repair->lambda}, {"k1", c.repair->k1},
                   {"k2", c.repair->k2}, {"band", c.repair->feasible ? nlohmann::json(c.repair->objective) : nlohmann::json(nullptr)},
                   {"design_model", "zoh"}, {"feedforward", "consistent"}, {"reason", c.repair->reason}};
  }
  return j;
}

std::string scenario_line(const Scenario& s) {
  const PlantParams& p = s.plant;
  return "Vehicle m = " + num(p.m) + " kg, I = (" + num(p.I_x) + ", " + num(p.I_y) + ", " + num(p.I_z) +
         ") kg m²; t_s = " + num(s.sim.t_s) + " s; law " + to_string(s.controller.type) + ", gains " + s.gains_preset +
         ", design model " + to_string(s.controller.design_model) + ", feed-forward " + to_string(s.controller.feedforward) +
         "; disturbance bounds d = (" + num(s.disturbance.bounds()[0]) + ", " + num(s.disturbance.bounds()[1]) + ", " +
         num(s.disturbance.bounds()[2]) + ", " + num(s.disturbance.bounds()[3]) + "); flight time T = " + num(s.sim.T) +
         " s; integrator " + to_string(s.sim.integrator) + ".";
}

Table verdict_table(const Assessment& a) {
  Table t{"assessment_verdicts", "One verdict per channel (rule in docs/files.md, `assess`)", {"channel", "verdict", "why"}, {}};
  for (const ChannelAssessment& c : a.channels) t.rows.push_back({kChannelNames[c.channel], c.verdict, c.reason});
  for (const OuterAssessment& o : a.outer) t.rows.push_back({o.axis + " (outer loop)", o.verdict, o.reason});
  return t;
}

Table admissibility_table(const Assessment& a) {
  Table t{"assessment_admissibility",
          "The counted conditions on each linearised model (check-gains), the radii, the largest t_s "
          "up to which the gains stay admissible on the ZOH model (an admissibility limit: linear stability, "
          "not a band or saturation guarantee), and the largest t_s of an 8-point geometric grid from the "
          "scenario's t_s to that limit at which the certificate signs the channel off (for all time, no "
          "actuator saturating, within band_ratio of the band), every point below holding too: a grid point, "
          "not an edge",
          {"channel", "Euler model", "ZOH model", "radius Euler", "radius ZOH", "largest t_s [s]", "ends with",
           "certified up to t_s [s]", "then"}, {}};
  for (const ChannelAssessment& c : a.channels) {
    t.rows.push_back({kChannelNames[c.channel], c.admissible_euler ? "pass" : "FAIL: " + join(c.failing_euler),
                      c.admissible_zoh ? "pass" : "FAIL: " + join(c.failing_zoh), num(c.radius_euler), num(c.radius_zoh),
                      c.max_ts ? (c.max_ts_open ? ">= " : "") + num(*c.max_ts) : std::string("none (< 1e-05)"),
                      c.max_ts_limit.empty() ? "-" : c.max_ts_limit,
                      c.certified_ts ? num(*c.certified_ts) : std::string(c.certificate ? "none" : "-"),
                      c.certified_ts_limit.empty() ? "-" : c.certified_ts_limit});
  }
  return t;
}

Table flight_table(const Assessment& a) {
  Table t{"assessment_flights",
          "One flight per plant: S after reaching the band required (requirements.band_c, or beta x the Euler band: the "
          "design model's under the hold); the sign alternation is S's, the sign flips and "
          "the saturated share are the channel's input's (u_t for z, its torque otherwise): the chatter an actuator sees",
          {"channel", "plant", "band required", "max|S| after reaching", "inside", "S sign alternation", "input sign flips",
           "input saturated", "result"}, {}};
  for (const ChannelAssessment& c : a.channels) {
    for (const AssessFlight* f : {&a.hybrid, &a.euler}) {
      const QsmResult& q = f->qsm[c.channel];
      t.rows.push_back({kChannelNames[c.channel], plant_label(f->plant), num(c.band) + " " + unit_of(c.channel),
                        num(q.max_abs_after_reaching), pct(q.inside_fraction), pct(q.sign_alternation_rate),
                        pct(f->chatter[c.channel].sign_flip_rate), pct(f->chatter[c.channel].saturation_fraction),
                        q.verdict});
    }
  }
  return t;
}

Table certificate_table(const Assessment& a) {
  Table t{"assessment_certificates",
          "The band proved on the hybrid plant and the worst disturbance found (certify); the verdict column is certify's, "
          "against the paper's Euler band (36), which no law meets under the hold",
          {"channel", "Euler band (36)", "band required", "witness", "certified", "status", "certify's verdict", "why"}, {}};
  for (const ChannelAssessment& c : a.channels) {
    if (!c.certificate) continue;
    const ChannelVerdict& v = *c.certificate;
    t.rows.push_back({kChannelNames[c.channel], num(v.euler_band), num(c.band),
                      v.falsifier ? num(v.falsifier->witness_band) : std::string("-"), num(v.certificate.band),
                      v.certificate.status, v.verdict, v.certificate.reason.empty() ? std::string("-") : v.certificate.reason});
  }
  return t;
}

Table repair_table(const Assessment& a) {
  Table t{"assessment_repair",
          "Recommended gains: the whole controller tuned at this t_s against the requirements (tune), law derived on the "
          "ZOH model, the consistent feed-forward (errata E6)",
          {"channel", "lambda [1/s]", "k1", "k2", "proved linear-part band", "now (lambda, k1, k2)"}, {}};
  const Gains& G = a.scenario.controller.gains;
  for (const ChannelAssessment& c : a.channels) {
    if (!c.repair) continue;
    const ChannelTune& r = *c.repair;
    const std::string now = std::string("(").append(num(G.lambda[c.channel])) + ", " + num(G.k1[c.channel]) + ", " + num(G.k2[c.channel]) + ")";
    if (!r.feasible) {
      t.rows.push_back({kChannelNames[c.channel], "-", "-", "-", "none: " + r.reason, now});
    } else {
      t.rows.push_back({kChannelNames[c.channel], num(r.lambda), num(r.k1), num(r.k2),
                        num(r.objective) + " " + unit_of(c.channel), now});
    }
  }
  if (a.tune) {
    const Gains& T = a.tune->result.tuned.controller.gains;
    t.rows.push_back({"x (outer)", "-", "lambda_x1 " + num(T.lambda_x1), "lambda_x2 " + num(T.lambda_x2), "-",
                      "(" + num(G.lambda_x1) + ", " + num(G.lambda_x2) + ")"});
    t.rows.push_back({"y (outer)", "-", "lambda_y1 " + num(T.lambda_y1), "lambda_y2 " + num(T.lambda_y2), "-",
                      "(" + num(G.lambda_y1) + ", " + num(G.lambda_y2) + ")"});
  }
  return t;
}

Table repair_requirements_table(const TuneRun& run) {
  Table t{"assessment_repair_requirements", "The repair against the requirements (tune.md has the detail)",
          {"requirement", "loop", "value", "rel", "required", "met", "note"}, {}};
  for (const RequirementCheck& r : run.requirements) {
    t.rows.push_back({r.key, r.loop.empty() ? "-" : r.loop, r.evaluated ? num(r.value) : "-", r.relation, num(r.required),
                      !r.evaluated ? "not evaluated" : (r.met ? "yes" : "NO"), r.note.empty() ? "-" : r.note});
  }
  return t;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The samples of S_c, at most about 2 x 1000 of them: per bucket its least and its largest
// value in time order, so that no excursion is thinned away.
// value(sample) against t, at most two samples (the least and the largest) per bucket of
// about N / 1000 samples: the figure stays light and keeps every extreme.
template <class Value>
DataBlock bucket_block(const AssessFlight& f, const std::string& what, Value value) {
  DataBlock b{what, {}};
  const std::vector<Sample>& v = f.traj.samples;
  const std::size_t per = std::max<std::size_t>(1, v.size() / 1000);
  for (std::size_t i = 0; i < v.size(); i += per) {
    const std::size_t e = std::min(v.size(), i + per);
    std::size_t lo = i, hi = i;
    for (std::size_t k = i; k < e; ++k) {
      if (value(v[k]) < value(v[lo])) lo = k;
      if (value(v[k]) > value(v[hi])) hi = k;
    }
    for (std::size_t k : {std::min(lo, hi), std::max(lo, hi)}) b.rows.push_back({v[k].t, value(v[k])});
  }
  return b;
}

DataBlock s_block(const AssessFlight& f, int c) {
  return bucket_block(f, std::string("S_") + kChannelNames[c] + " on the " + plant_label(f.plant) + "; columns: t [s], S [" +
                             unit_of(c) + "]",
                      [c](const Sample& m) { return m.ctrl.S[c]; });
}

const char* kSymbol[kChannelCount] = {"S_z", "S_φ", "S_θ", "S_ψ"};

}  // namespace

nlohmann::json to_json(const Assessment& a) {
  nlohmann::json chans = nlohmann::json::array();
  for (const ChannelAssessment& c : a.channels) chans.push_back(channel_json(a, c));
  nlohmann::json j = {{"scenario", scenario_line(a.scenario)},
                      {"t_s", a.scenario.sim.t_s},
                      {"complete", !a.interrupted},
                      {"certified", a.options.certify},
                      {"any_unsafe", any_unsafe(a)},
                      {"hybrid_status", to_string(a.hybrid.traj.status)},
                      {"euler_status", to_string(a.euler.traj.status)},
                      {"channels", chans},
                      {"seconds", a.seconds}};
  for (const OuterAssessment& o : a.outer) {
    j["outer_loop"][o.axis] = {{"verdict", o.verdict},   {"reason", o.reason},   {"radius_euler", o.radius_euler},
                               {"radius_zoh", o.radius_zoh}, {"damping_ratio", o.damping}};
  }
  if (a.region) {
    bool all = true;
    for (const ChannelCertificate& cc : a.region->channels) all = all && cc.status == "certified";
    j["region"] = {{"half_width", a.scenario.requirements.region}, {"certified", all}};
  }
  j["requirements"] = to_json(a.scenario)["requirements"];
  if (a.tune) {
    nlohmann::json req = nlohmann::json::array();
    for (const RequirementCheck& r : a.tune->requirements) req.push_back(to_json(r));
    j["repair_requirements"] = req;
    j["repair_meets_requirements"] = requirements_met(a.tune->requirements);
  }
  if (a.tune && a.tune->result.feasible) j["tuned_scenario"] = "tuned.toml";
  return j;
}

std::vector<Figure> assessment_figures(const Assessment& a) {
  std::vector<Figure> out;
  for (const ChannelAssessment& c : a.channels) {
    const std::string ch = kChannelNames[c.channel];
    Figure f{"assessment", "S_" + ch,
             std::string(kSymbol[c.channel]) + " on both plants with the band required shaded (zoomed to the band: the "
             "reaching phase is clipped)", 1200, 600, "", {}};
    f.blocks = {s_block(a.hybrid, c.channel), s_block(a.euler, c.channel)};
    const double b = c.band.value_or(0.0);
    double peak = std::max(a.hybrid.qsm[c.channel].max_abs_after_reaching, a.euler.qsm[c.channel].max_abs_after_reaching);
    if (!std::isfinite(peak)) peak = 0.0;
    const double span = std::max({4.0 * b, 1.2 * peak, 1e-9});
    f.body = "set title '" + std::string(kSymbol[c.channel]) + ": " + c.verdict + "'\nset xlabel 't [s]'\nset ylabel '" +
             kSymbol[c.channel] + " [" + unit_of(c.channel) + "]'\nset yrange [" + num(-span) + ":" + num(span) +
             "]\nset key top right\nplot " +
             (c.band ? "data index 0 using 1:(-" + num(b) + "):(" + num(b) + ") with filledcurves ls 12 title 'band ±" +
                           num(b) + "', "
                     : std::string()) +
             "data index 0 using 1:2 with lines ls 18 title 'hybrid (CVODE + ZOH)', data index 1 using 1:2 with lines "
             "ls 19 title 'Euler model'" +
             // The band's edges again on top: a dense S fills the shaded region.
             (c.band ? ", data index 0 using 1:(" + num(b) + ") with lines ls 13 notitle, data index 0 using 1:(-" + num(b) +
                           ") with lines ls 13 notitle"
                     : std::string()) +
             "\n";
    out.push_back(std::move(f));
  }
  // The inputs the actuators see on the hybrid flight, against their limits: the torque's
  // chatter and saturation drawn, beside the flip rate and saturated share of the flight table.
  const Saturation& sat = a.scenario.controller.saturation;
  const char* const unit[kInputDim] = {"N", "N m", "N m", "N m"};
  for (int i = 0; i < kInputDim; ++i) {
    const std::string name = kInputNames[i];
    Figure f{"assessment", "input_" + name,
             name + " applied on the hybrid flight (CVODE + ZOH) against its limits", 1200, 500, "", {}};
    f.blocks = {bucket_block(a.hybrid, name + " applied; columns: t [s], " + name + " [" + unit[i] + "]",
                             [i](const Sample& m) { return m.ctrl.u_applied[i]; })};
    const double lo = i == 0 ? sat.u_t_min : -sat.tau_max, hi = i == 0 ? sat.u_t_max : sat.tau_max;
    f.body = "set title '" + name + ": sign flips " + num(100.0 * a.hybrid.chatter[i].sign_flip_rate) + " %, saturated " +
             num(100.0 * a.hybrid.chatter[i].saturation_fraction) + " % of the samples'\nset xlabel 't [s]'\nset ylabel '" + name +
             " [" + unit[i] + "]'\nset key top right\nplot data index 0 using 1:2 with lines ls 18 title 'applied'" +
             (sat.enabled ? ", " + num(hi) + " with lines ls 13 title 'limits', " + num(lo) + " with lines ls 13 notitle" : "") +
             "\n";
    out.push_back(std::move(f));
  }
  return out;
}

Document assessment_document(const Assessment& a, const std::vector<FigureResult>& figures,
                             const std::filesystem::path& figure_dir) {
  Document d;
  d.h(1, std::string("Assessment") + (a.interrupted ? " (INCOMPLETE: interrupted)" : ""));
  d.p(scenario_line(a.scenario));
  d.h(2, "Verdict", "verdict");
  d.table(verdict_table(a));
  d.p(any_unsafe(a) ? "**Not ready to fly**: at least one channel or outer axis is unsafe at this sample time (exit status 1)."
                    : "No channel or outer axis is unsafe at this sample time.");
  d.h(2, "Admissibility", "admissibility");
  d.table(admissibility_table(a));
  d.h(2, "Flights", "flights");
  d.p(std::string("Hybrid plant: ") + to_string(a.hybrid.traj.status) + (a.hybrid.traj.message.empty() ? "" : " (" + a.hybrid.traj.message + ")") +
      "; Euler model: " + to_string(a.euler.traj.status) + (a.euler.traj.message.empty() ? "" : " (" + a.euler.traj.message + ")") + ".");
  d.table(flight_table(a));
  if (a.options.certify) {
    d.h(2, "Certificates", "certificates");
    d.p("A quick falsifier search (" + std::to_string(a.options.falsifier_trials) + " trials x " +
        std::to_string(a.options.falsifier_budget) + " flights); certify.md gives the details, and each "
        "`witness_<channel>.csv` replays its disturbance with the command it names; `vtolverify certify` runs the full "
        "protocol (10 x 1500).");
    d.table(certificate_table(a));
  }
  if (a.tune) {
    d.h(2, "Repair", "repair");
    d.table(repair_table(a));
    d.table(repair_requirements_table(*a.tune));
    for (const std::string& m : a.tune->signoff_moves) d.p("Sign-off stage: " + m + ".");
    if (a.tune->result.feasible) {
      d.p(std::string(requirements_met(a.tune->requirements) ? "The repair meets every requirement. "
                                                             : "**The repair misses a requirement** (above). ") +
          "`tuned.toml` holds the whole scenario with these gains, `controller.design_model = \"zoh\"` and "
          "`controller.feedforward = \"consistent\"` (errata E6: the printed feed-forward extrapolates the desired "
          "attitude instead of predicting it on the design model); check it with "
          "`vtolverify assess --config tuned.toml --out DIR`.");
    }
  }
  d.h(2, "Figures", "figures");
  for (const FigureResult& f : figures) {
    d.image(f, f.ok && f.embed ? base64(slurp(figure_dir / (f.name + ".png"))) : std::string());
  }
  return d;
}

std::vector<FigureResult> write_assessment(const Assessment& a, const std::filesystem::path& dir, bool figures,
                                           const std::string& replay_prefix) {
  std::vector<FigureResult> figs;
  if (figures && !a.interrupted) {
    const std::filesystem::path fd = dir / "figures";
    std::filesystem::create_directories(fd);
    const std::string gnuplot = find_gnuplot();
    for (const Figure& f : assessment_figures(a)) figs.push_back(render_figure(f, fd, gnuplot));
  }
  const Document doc = assessment_document(a, figs, dir / "figures");
  // Every table the page cites as "(data: NAME.csv)", beside it.
  for (const Block& b : doc.blocks()) {
    if (b.kind == Block::table) write_file_atomic(dir / (b.tab.name + ".csv"), render_csv(b.tab));
  }
  write_file_atomic(dir / "assessment.json", to_json(a).dump(2) + "\n");
  write_file_atomic(dir / "assessment.md", render_md(doc));
  write_file_atomic(dir / "assessment.html", render_html(doc, "vtolverify assessment"));
  if (a.tune && a.tune->result.feasible) write_file_atomic(dir / "tuned.toml", scenario_toml(a.tune->result.tuned));
  if (a.certify) write_certify(*a.certify, dir, replay_prefix);
  return figs;
}

}  // namespace vtol

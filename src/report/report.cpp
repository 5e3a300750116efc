#include "vtolverify/report/report.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <iterator>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "vtolverify/sim/cvode_integrator.hpp"
#include "vtolverify/report/embedded.hpp"
#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/output/figures.hpp"
#include "vtolverify/io/files.hpp"
#include "vtolverify/sim/simulator.hpp"
#include "vtolverify/version.hpp"

namespace vtol {

namespace {

constexpr const char* kGainSets[2] = {"paper84", "paper86"};
constexpr double kSampleTimes[4] = {0.001, 0.005, 0.01, 0.0125};
constexpr double kSensitiveChange = 1e-6;  // m or rad, for a 1e-12 relative perturbation

// ---------------------------------------------------------------- the grid -------------

Scenario cell_scenario(const Scenario& base, const RunKey& k) {
  Scenario s = base;
  apply_gain_preset(s, k.gains);
  s.sim.t_s = k.ts;
  s.sim.plant = k.plant;
  s.controller.type = k.controller;
  s.controller.feedforward = k.feedforward;
  return s;
}

// Largest |change| of a position or angle over the common samples; a run that ended at a
// different sample counts as changed beyond any threshold (reported as +1e300, flagged).
double state_change(const Trajectory& a, const Trajectory& b) {
  double worst = 0.0;
  const std::size_t n = std::min(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < n; ++k) {
    for (int i = kX; i <= kPsi; ++i) worst = std::max(worst, std::abs(a.samples[k].X[i] - b.samples[k].X[i]));
  }
  return worst;
}

double fitness_change(const std::optional<double>& a, const std::optional<double>& b) {
  if (a.has_value() != b.has_value()) return 100.0;
  return a ? std::abs(*a - *b) : 0.0;
}

RunRecord analyse_run(const Scenario& s, const RunKey& key, const Trajectory& t) {
  RunRecord r;
  r.key = key;
  r.status = t.status;
  r.message = t.message;
  r.samples = static_cast<long>(t.samples.size());
  r.metrics = compute_metrics(t);
  const DistVec d = s.disturbance.bounds();
  const Gains& G = s.controller.gains;
  for (int c = 0; c < kChannelCount; ++c) {
    r.qsm[c] = analyse_qsm(t, c, qsm_band(s.controller.type, G.k1[c], G.k2[c], s.sim.t_s, d[c]));
  }
  r.chatter = analyse_chattering(t, s.sim.t_s);
  r.wall_s = t.wall_s;
  return r;
}

void record_repeat(RunRecord& r, const Scenario& s, const Trajectory& base, const Trajectory& other, bool tight) {
  const Metrics m = compute_metrics(other);
  const RunRecord o = analyse_run(s, r.key, other);
  for (int c = 0; c < kChannelCount; ++c) {
    r.qsm_max_delta[c] = std::max(r.qsm_max_delta[c], std::abs(r.qsm[c].max_abs_after_reaching - o.qsm[c].max_abs_after_reaching));
  }
  for (int i = 0; i < kInputDim; ++i) {
    r.tv_delta[i] = std::max(r.tv_delta[i], std::abs(r.chatter[i].total_variation_per_s - o.chatter[i].total_variation_per_s));
    r.reversal_delta[i] = std::max(r.reversal_delta[i], std::abs(r.chatter[i].increment_reversal_rate - o.chatter[i].increment_reversal_rate));
  }
  for (int i = 0; i < kTrackedCount; ++i) {
    r.fitness_delta[i] = std::max(r.fitness_delta[i], fitness_change(r.metrics.fitness[i], m.fitness[i]));
  }
  r.average_delta = std::max(r.average_delta, fitness_change(r.metrics.fitness_average, m.fitness_average));
  const bool same_length = base.samples.size() == other.samples.size() && base.status == other.status;
  const double change = state_change(base, other);
  if (tight) {
    r.tight_state_change = change;
  } else {
    r.perturbed_state_change = change;
    r.sensitive = r.sensitive || change > kSensitiveChange;
  }
  if (!same_length) r.sensitive = true;
}

RunSeries make_series(const Scenario& s, const RunKey& key, const Trajectory& t) {
  RunSeries r;
  r.key = key;
  const std::size_t n = t.samples.size();
  r.stride = std::max<long>(1, static_cast<long>(n / 2000));
  auto row = [](const Sample& m) {
    return std::array<double, 21>{m.t, m.X[kX], m.X[kY], m.X[kZ], m.ref[0].pos, m.ref[1].pos, m.ref[2].pos,
                                  m.X[kPhi], m.X[kTheta], m.X[kPsi], m.ctrl.att_d[0], m.ctrl.att_d[1],
                                  m.ctrl.u_applied[kUt], m.ctrl.u_applied[kTauPhi], m.ctrl.u_applied[kTauTheta],
                                  m.ctrl.u_applied[kTauPsi], m.ctrl.S[kChZ], m.ctrl.S[kChPhi], m.ctrl.S[kChTheta],
                                  m.ctrl.S[kChPsi], 0.0};
  };
  for (std::size_t k = 0; k < n; k += static_cast<std::size_t>(r.stride)) r.thinned.push_back(row(t.samples[k]));
  constexpr double kWindowStart = 20.0, kWindowLength = 0.25;  // s: hover-to-cruise, after reaching
  for (const Sample& m : t.samples) {
    if (m.t >= kWindowStart && m.t < kWindowStart + kWindowLength) r.window.push_back(row(m));
  }
  const DistVec d = s.disturbance.bounds();
  for (int c = 0; c < kChannelCount; ++c) {
    r.band[c] = qsm_band(s.controller.type, s.controller.gains.k1[c], s.controller.gains.k2[c], s.sim.t_s, d[c]);
  }
  return r;
}

struct CellResult {
  std::vector<RunRecord> runs;
  std::vector<RunSeries> series;
  CellMismatch mismatch;
  std::optional<OneStepMismatch> ladder;
};

struct Interrupted {};  // a flight of the cell stopped by SIGINT/SIGTERM

// simulate(), or Interrupted when the flight was stopped by a signal.
Trajectory fly(const Scenario& s) {
  Trajectory t = simulate(s);
  if (t.status == RunStatus::interrupted) throw Interrupted{};
  return t;
}

CellResult run_cell(const Scenario& base, const RunKey& cell) {
  CellResult out;
  Trajectory traj[2];
  Scenario scen[2];
  const PlantKind plants[2] = {PlantKind::hybrid, PlantKind::euler};
  for (int p = 0; p < 2; ++p) {
    RunKey key = cell;
    key.plant = plants[p];
    scen[p] = cell_scenario(base, key);
    traj[p] = fly(scen[p]);
    RunRecord rec = analyse_run(scen[p], key, traj[p]);
    out.series.push_back(make_series(scen[p], key, traj[p]));
    if (plants[p] == PlantKind::hybrid) {
      Scenario tight = scen[p];
      tight.solver.rtol /= 100.0;
      tight.solver.atol /= 100.0;
      record_repeat(rec, tight, traj[p], fly(tight), true);
    }
    Scenario pert = scen[p];
    for (auto& ch : pert.disturbance.ch) ch.amplitude *= 1.0 + 1e-12;
    record_repeat(rec, pert, traj[p], fly(pert), false);
    for (int i = 0; i < kTrackedCount; ++i) rec.fitness_decimals[i] = surviving_decimals(rec.fitness_delta[i]);
    rec.average_decimals = surviving_decimals(rec.average_delta);
    out.runs.push_back(std::move(rec));
  }
  out.mismatch.key = cell;
  out.mismatch.closed_loop = closed_loop_mismatch(scen[0], traj[0], traj[1]);
  if (cell.controller == ControllerType::dtqsmc && cell.feedforward == Feedforward::as_printed) {
    const int stride = std::max<int>(1, static_cast<int>(traj[0].samples.size() / 200));
    out.mismatch.one_step = one_step_mismatch(scen[0], traj[0], {cell.ts}, stride);
    if (cell.gains == "paper84" && cell.ts == 0.001) {
      out.ladder = one_step_mismatch(scen[0], traj[0],
                                     {1e-4, 2.5e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 1.25e-2, 2e-2}, stride);
    }
  }
  return out;
}

// ---------------------------------------------------------------- formatting -----------

std::string fmt(double v, const char* spec = "%.4g") {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, spec, v);
  return buf;
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string opt_fixed(const std::optional<double>& v, int decimals) { return v ? fixed(*v, decimals) : "undefined"; }

std::string ts_str(double ts) { return fmt(ts, "%g"); }

// v to the significant digits that survive a change of `delta` in the repeats (1 to 4).
std::string sig(double v, double delta) {
  int digits = 4;
  if (delta > 0.0 && v != 0.0) {
    digits = static_cast<int>(std::clamp(std::floor(std::log10(std::abs(v) / (2.0 * delta))) + 1.0, 1.0, 4.0));
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string plant_name(PlantKind p) { return to_string(p); }

nlohmann::json opt_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

nlohmann::json key_json(const RunKey& k, bool with_plant = true) {
  nlohmann::json j = {{"gains", k.gains}, {"ts", k.ts}, {"controller", to_string(k.controller)},
                      {"feedforward", to_string(k.feedforward)}};
  if (with_plant) j["plant"] = to_string(k.plant);
  return j;
}

// ---------------------------------------------------------------- document -------------

struct Table {
  std::string name;  // CSV file stem
  std::string caption;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

struct Block {
  enum Kind { heading, para, table, pre, image } kind = para;
  int level = 2;
  std::string text;
  Table tab;
  FigureResult fig{};
  std::string png_base64;  // for the self-contained HTML
};

class Document {
 public:
  void h(int level, std::string text) { add(Block::heading, level, std::move(text)); }
  void p(std::string text) { add(Block::para, 0, std::move(text)); }
  void pre(std::string text) { add(Block::pre, 0, std::move(text)); }
  void table(Table t) { add(Block::table, 0, {}).tab = std::move(t); }
  void image(const FigureResult& f, std::string b64) {
    Block& b = add(Block::image, 0, {});
    b.fig = f;
    b.png_base64 = std::move(b64);
  }
  const std::vector<Block>& blocks() const { return blocks_; }

 private:
  Block& add(Block::Kind kind, int level, std::string text) {
    Block& b = blocks_.emplace_back();
    b.kind = kind;
    b.level = level;
    b.text = std::move(text);
    return b;
  }
  std::vector<Block> blocks_;
};

std::string md_cell(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string render_md(const Document& doc) {
  std::string out;
  for (const Block& b : doc.blocks()) {
    switch (b.kind) {
      case Block::heading: out += std::string(static_cast<std::size_t>(b.level), '#') + " " + b.text + "\n\n"; break;
      case Block::para: out += b.text + "\n\n"; break;
      case Block::pre: out += "```text\n" + b.text + (b.text.ends_with("\n") ? "" : "\n") + "```\n\n"; break;
      case Block::image:
        if (b.fig.ok) {
          out += "![" + b.fig.caption + "](figures/" + b.fig.name + ".png)\n\n*Figure " + b.fig.name + ":* " + b.fig.caption +
                 " ([SVG](figures/" + b.fig.name + ".svg), [script](figures/" + b.fig.name + ".gp)";
          for (const std::string& dat : b.fig.data_files) out += ", [data](figures/" + dat + ")";
          out += ")\n\n";
        } else {
          out += "*Figure " + b.fig.name + " is missing:* " + b.fig.error + "\n\n";
        }
        break;
      case Block::table: {
        if (!b.tab.caption.empty()) out += "*" + b.tab.caption + "* (data: `" + b.tab.name + ".csv`)\n\n";
        out += "|";
        for (const auto& hd : b.tab.header) out.append(" ").append(md_cell(hd)).append(" |");
        out += "\n|";
        for (std::size_t i = 0; i < b.tab.header.size(); ++i) out += "---|";
        out += "\n";
        for (const auto& row : b.tab.rows) {
          out += "|";
          for (const auto& c : row) out.append(" ").append(md_cell(c)).append(" |");
          out += "\n";
        }
        out += "\n";
        break;
      }
    }
  }
  return out;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string verdict_class(const std::string& cell) {
  if (cell.rfind("holds", 0) == 0 || cell == "pass") return " class=\"ok\"";
  if (cell.rfind("fails", 0) == 0 || cell == "FAIL") return " class=\"bad\"";
  if (cell.rfind("not testable", 0) == 0) return " class=\"na\"";
  return "";
}

std::string render_html(const Document& doc, const std::string& title) {
  std::string out =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" + html_escape(title) +
      "</title>\n<style>\n"
      "body{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;"
      "line-height:1.45;color:#222}\n"
      "table{border-collapse:collapse;margin:0.5em 0 1.5em;font-size:0.85em}\n"
      "th,td{border:1px solid #bbb;padding:3px 7px;text-align:left;vertical-align:top}\n"
      "th{background:#eef}\ntd.ok{background:#e3f6e3}\ntd.bad{background:#fbe3e3}\ntd.na{background:#f3f3f3}\n"
      "pre{background:#f6f6f6;padding:1em;overflow-x:auto;font-size:0.85em;white-space:pre-wrap}\n"
      "caption{caption-side:top;text-align:left;font-style:italic;padding:4px 0}\n"
      "figure{margin:1em 0 2em}\nfigcaption{font-style:italic;font-size:0.9em}\np.missing{color:#a00}\n"
      "</style></head><body>\n";
  for (const Block& b : doc.blocks()) {
    switch (b.kind) {
      case Block::heading: {
        const std::string tag = "h" + std::to_string(std::clamp(b.level, 1, 6));
        out += "<" + tag + ">" + html_escape(b.text) + "</" + tag + ">\n";
        break;
      }
      case Block::para: out += "<p>" + html_escape(b.text) + "</p>\n"; break;
      case Block::pre: out += "<pre>" + html_escape(b.text) + "</pre>\n"; break;
      case Block::image:
        if (b.fig.ok) {
          out += "<figure><img alt=\"" + html_escape(b.fig.caption) + "\" style=\"max-width:100%\" src=\"data:image/png;base64," +
                 b.png_base64 + "\"><figcaption>Figure " + html_escape(b.fig.name) + ": " + html_escape(b.fig.caption) +
                 " (<a href=\"figures/" + html_escape(b.fig.name) + ".svg\">SVG</a>, <a href=\"figures/" + html_escape(b.fig.name) +
                 ".gp\">script</a>";
          for (const std::string& dat : b.fig.data_files) out += ", <a href=\"figures/" + html_escape(dat) + "\">data</a>";
          out += ")</figcaption></figure>\n";
        } else {
          out += "<p class=\"missing\">Figure " + html_escape(b.fig.name) + " is missing: " + html_escape(b.fig.error) + "</p>\n";
        }
        break;
      case Block::table: {
        out += "<table>";
        if (!b.tab.caption.empty()) {
          out += "<caption>" + html_escape(b.tab.caption) + " (data: " + html_escape(b.tab.name) + ".csv)</caption>";
        }
        out += "\n<tr>";
        for (const auto& hd : b.tab.header) out += "<th>" + html_escape(hd) + "</th>";
        out += "</tr>\n";
        for (const auto& row : b.tab.rows) {
          out += "<tr>";
          for (const auto& c : row) out += "<td" + verdict_class(c) + ">" + html_escape(c) + "</td>";
          out += "</tr>\n";
        }
        out += "</table>\n";
        break;
      }
    }
  }
  out += "</body></html>\n";
  return out;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string render_csv(const Table& t) {
  std::string out;
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict, PR 105329) on "," + string.
  for (std::size_t i = 0; i < t.header.size(); ++i) out.append(i ? "," : "").append(csv_field(t.header[i]));
  out += "\n";
  for (const auto& row : t.rows) {
    for (std::size_t i = 0; i < row.size(); ++i) out.append(i ? "," : "").append(csv_field(row[i]));
    out += "\n";
  }
  return out;
}

// ---------------------------------------------------------------- paper data -----------

// (gains, ts, state) -> published percent, from verification/paper_tables.csv.
std::map<std::tuple<std::string, double, std::string>, double> paper_values() {
  std::map<std::tuple<std::string, double, std::string>, double> out;
  std::istringstream in(embedded_paper_tables());
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) f.push_back(cell);
    if (f.size() == 4) out[{f[0], std::stod(f[1]), f[2]}] = std::stod(f[3]);
  }
  return out;
}

std::optional<double> paper_value(const std::map<std::tuple<std::string, double, std::string>, double>& pv,
                                  const std::string& gains, double ts, const std::string& state) {
  const auto it = pv.find({gains, ts, state});
  if (it == pv.end()) return std::nullopt;
  return it->second;
}

// ---------------------------------------------------------------- lookups --------------

const RunRecord* find_run(const ReportData& d, const std::string& gains, double ts, PlantKind plant,
                          ControllerType c, Feedforward ff) {
  for (const RunRecord& r : d.runs) {
    if (r.key.gains == gains && r.key.ts == ts && r.key.plant == plant && r.key.controller == c &&
        r.key.feedforward == ff) {
      return &r;
    }
  }
  return nullptr;
}

const Condition* find_condition(const std::vector<Condition>& cs, const std::string& ch, const std::string& id) {
  for (const Condition& c : cs) {
    if (c.channel == ch && c.id == id) return &c;
  }
  return nullptr;
}

std::string join(const std::vector<std::string>& v, const std::string& sep = "; ") {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

// ---------------------------------------------------------------- findings -------------

struct Finding {
  std::string claim, reference, verdict, evidence;
};

std::vector<Finding> findings(const ReportData& d) {
  std::vector<Finding> out;
  const auto pv = paper_values();

  // F1: the gain inequalities (34), (60)-(62).
  {
    std::vector<std::string> fails;
    for (const auto& [key, conds] : d.conditions) {
      for (const Condition& c : conds) {
        if ((c.id == "k2_lower_bound" || c.id == "k2_ts_bound") && !c.pass) {
          fails.push_back(key.gains + " t_s=" + ts_str(key.ts) + " " + c.channel + "." + c.id);
        }
      }
    }
    out.push_back({"The gains satisfy the inequalities (34), (60)-(62) for the disturbance bounds d",
                   "(34), (60)-(62)", fails.empty() ? "holds" : "fails",
                   fails.empty() ? "both inequalities hold on every channel for (84) and (86) at t_s = 0.001, 0.005, 0.01, 0.0125 s"
                                 : join(fails)});
  }
  // F2: Theorem 1's hypothesis on k_z1, met by the paper's gains?
  {
    std::vector<std::string> vals;
    bool all_met = true;
    for (const auto& [key, conds] : d.conditions) {
      if (key.ts != kSampleTimes[0]) continue;  // k_z1 does not depend on t_s
      const Condition* c = find_condition(conds, "z", "k1_theorem");
      const Condition* q = find_condition(conds, "z", "k1_proof");
      all_met = all_met && c && c->pass;
      vals.push_back(key.gains + ": k_z1 = " + fmt(c ? c->value : NAN, "%g") + " (Theorem 1 " +
                     (c && c->pass ? "met" : "violated") + ", proof's k_z1 < 1 " + (q && q->pass ? "met" : "violated") + ")");
    }
    out.push_back({"The paper's gains meet Theorem 1's hypothesis k_z1 < -1", "Theorem 1", all_met ? "holds" : "fails",
                   join(vals) + ". Meeting it would make the reaching law unstable (|k_z1 - t_s k_z2| > 1): "
                   "tests/test_admissibility.cpp, case 'Theorem 1 honoured' (errata E10)"});
  }
  // F3: convergence on the surface, in general and at the paper's settings.
  {
    Scenario probe = cell_scenario(d.base, {"paper84", 2.0 / Gains::paper84().lambda[kChPhi]});
    const std::vector<Condition> probe_conds = check_gains(probe);  // held: find_condition points into it
    const Condition* general = find_condition(probe_conds, "phi", "lambda_convergence");
    out.push_back({"On S = 0 the error converges exponentially for any positive lambda", "(31), (51)-(53)",
                   general && !general->pass ? "fails" : "holds",
                   "e(k+2) = (1 - t_s lambda) e(k+1) converges only for 0 < t_s lambda < 2 (errata E15); counterexample: "
                   "gains (84) at t_s = " + fmt(probe.sim.t_s, "%g") + " s give |1 - t_s lambda_phi| = " +
                   fmt(general ? general->value : NAN, "%g") + " (check-gains condition phi.lambda_convergence)"});
    std::vector<std::string> nonconv, alternating;
    for (const auto& [key, conds] : d.conditions) {
      for (const Condition& c : conds) {
        const std::string where = key.gains + " t_s=" + ts_str(key.ts) + " " + c.channel;
        if (c.id == "lambda_convergence" && !c.pass) nonconv.push_back(where);
        if (c.id == "lambda_monotone" && !c.pass) alternating.push_back(where + " (t_s lambda = " + fmt(c.value, "%g") + ")");
      }
    }
    out.push_back({"At the paper's gains and sample times the error converges on S = 0", "(31), (51)-(53)",
                   nonconv.empty() ? "holds" : "fails",
                   (nonconv.empty() ? std::string("|1 - t_s lambda| < 1 on every channel") : "not convergent: " + join(nonconv)) +
                       (alternating.empty() ? std::string("; without sign alternation everywhere")
                                            : "; alternating in sign: " + join(alternating))});
  }
  // F4: stability of the designed loop on the true sampled-data plant (beyond the paper).
  {
    std::vector<std::string> unstable;
    for (const auto& [key, conds] : d.conditions) {
      for (const Condition& c : conds) {
        if (c.id != "zoh_spectral_radius" || c.pass) continue;
        const Condition* e = find_condition(conds, c.channel, "euler_spectral_radius");
        int ch = 0;
        while (ch < kChannelCount && c.channel != kChannelNames[ch]) ++ch;
        const RunRecord* h = find_run(d, key.gains, key.ts, PlantKind::hybrid, ControllerType::dtqsmc, Feedforward::as_printed);
        std::string sat = h && ch < kChannelCount ? fmt(100 * h->chatter[ch].saturation_fraction, "%.0f") + " %" : "n/a";
        unstable.push_back(key.gains + " t_s=" + ts_str(key.ts) + " " + c.channel + ": " + fmt(c.value, "%.4f") +
                           (std::abs(c.value - 1.0) < 1e-9 ? " (marginal, eigenvalue on the unit circle)" : "") +
                           " vs Euler " + fmt(e ? e->value : NAN, "%.4f") + ", its input saturated " + sat +
                           " of the DTQSMC flight");
      }
    }
    out.push_back({"The Euler-designed sliding law is stable on the true plant under zero-order hold "
                   "(linearised, spectral radius < 1)",
                   "sampled-data (beyond the paper)", unstable.empty() ? "holds" : "fails",
                   unstable.empty() ? "every channel has spectral radius < 1 for both gain sets at all four t_s"
                                    : "not < 1: " + join(unstable)});
  }
  // F5-F7: the quasi-sliding band, per controller. A run that stopped counts as a failure;
  // a channel whose input was clamped on more than half of its samples is not a test of the
  // reaching law (it is not in force), so it is counted apart.
  auto qsm_claim = [&](PlantKind plant, Feedforward ff, ControllerType ctl, const std::string& claim) {
    int holds = 0, fails = 0, saturated = 0;
    std::vector<std::string> examples;
    for (const RunRecord& r : d.runs) {
      if (r.key.plant != plant || r.key.feedforward != ff || r.key.controller != ctl) continue;
      for (const QsmResult& q : r.qsm) {
        const double sat = r.chatter[q.channel].saturation_fraction;
        if (r.status != RunStatus::ok) {
          ++fails;
          if (examples.size() < 4) examples.push_back(r.key.gains + " t_s=" + ts_str(r.key.ts) + " " + kChannelNames[q.channel] + ": run stopped (" + to_string(r.status) + ")");
        } else if (sat > 0.5) {
          ++saturated;
        } else if (q.verdict == "holds") {
          ++holds;
        } else {
          ++fails;
          if (examples.size() < 4) {
            examples.push_back(r.key.gains + " t_s=" + ts_str(r.key.ts) + " " + kChannelNames[q.channel] + ": max|S| " +
                               sig(q.max_abs_after_reaching, r.qsm_max_delta[q.channel]) + " vs band " +
                               (q.band ? fmt(*q.band, "%.3g") : "none"));
          }
        }
      }
    }
    const std::string ev = std::to_string(holds) + " hold, " + std::to_string(fails) + " fail, " +
                           std::to_string(saturated) + " not testable (input saturated on > 50 % of samples)" +
                           (examples.empty() ? std::string() : "; e.g. " + join(examples));
    out.push_back({claim, "(36)-(41), (66)-(83)", fails > 0 ? "fails" : (holds > 0 ? "holds" : "not testable"), ev});
  };
  for (ControllerType ctl : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
    const std::string name = ctl == ControllerType::dtqsmc ? "DTQSMC (tanh)" : "DTSMC (sgn)";
    qsm_claim(PlantKind::euler, Feedforward::as_printed, ctl,
              name + ": after reaching, S stays in the band of the reaching law on the design model, law as printed");
    qsm_claim(PlantKind::euler, Feedforward::consistent, ctl,
              name + ": the same with the consistent feed-forward (errata E6)");
    qsm_claim(PlantKind::hybrid, Feedforward::consistent, ctl,
              name + ": the same on the true sampled-data plant (consistent feed-forward, so only sampling differs)");
  }
  // F8: crossing property for sgn.
  {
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
    out.push_back({"Conventional DTSMC (sgn): S(k) changes sign at every step in the band (crossing property)",
                   "(39), (75)-(77)", total == 0 ? "not testable" : (crossing == total ? "holds" : "fails"),
                   "sign-alternation rate >= 0.99 after reaching in " + std::to_string(crossing) + " of " +
                       std::to_string(total) + " unsaturated channel-runs on the design model (consistent feed-forward); lowest " +
                       fmt(lo, "%.3f") + (where.empty() ? "" : " (" + where + ")") + "; " + std::to_string(saturated) +
                       " channel-runs saturated (check-gains switching_authority: I k2 exceeds the torque limit)"});
  }
  // F9: tanh removes chattering. A torque chatters when its increments reverse on more than
  // half of the samples and more than half of its power lies near the Nyquist frequency.
  {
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
    out.push_back({"Replacing sgn by tanh removes the chattering of the conventional DTSMC", "section III, (43)-(44)",
                   tanh_chatter == 0 ? "holds" : "fails",
                   "of " + std::to_string(pairs) + " torque comparisons (law as printed, both plants): sgn chatters in " +
                       std::to_string(sgn_chatter) + ", tanh in " + std::to_string(tanh_chatter) +
                       "; tanh's total variation is lower beyond the repeats' resolution in " + std::to_string(tv_lower) +
                       (tanh_cells.empty() ? std::string() : ". tanh chatters at: " + join(tanh_cells))});
  }
  // F10: tracking, cell by cell against the published values.
  {
    int cells = 0, at_least = 0, stopped = 0;
    double psi_rms = 0.0, psi_max = 0.0;
    std::string psi_where;
    std::vector<std::string> below;
    for (const RunRecord& r : d.runs) {
      if (r.key.controller != ControllerType::dtqsmc || r.key.feedforward != Feedforward::as_printed) continue;
      if (r.status != RunStatus::ok) ++stopped;
      for (int s : {kTrPhi, kTrTheta, kTrX, kTrY, kTrZ}) {
        const auto p = paper_value(pv, r.key.gains, r.key.ts, kTrackedNames[s]);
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
    out.push_back({"The DTQSMC drives every state to its desired trajectory, with fitness as good as published",
                   "section IV, Tables 2-3", stopped == 0 && at_least == cells ? "holds" : "fails",
                   std::to_string(16 - stopped) + " of 16 flights complete (law as printed); the suite's fitness is >= the "
                   "published value of the same cell in " + std::to_string(at_least) + " of " + std::to_string(cells) +
                       " (gains, t_s, plant, state) cells on the reconstructed mission (errata E17); psi (fitness undefined): "
                       "largest max |psi| " + fmt(psi_max, "%.3g") + " rad, RMS " + fmt(psi_rms, "%.3g") + " rad (" + psi_where + ")" +
                       (below.empty() ? std::string() : "; below the published value: " + join(below))});
  }
  // F11, F12: trends with t_s. A difference smaller than the two values' repeat changes is a
  // tie: it cannot say which way the trend goes.
  auto trend = [&](const char* state, bool decreasing, const std::string& claim) {
    std::vector<std::string> wrong, unresolved;
    for (const char* g : kGainSets) {
      for (PlantKind plant : {PlantKind::hybrid, PlantKind::euler}) {
        std::vector<std::pair<double, double>> v;  // value, delta
        for (double ts : kSampleTimes) {
          const RunRecord* r = find_run(d, g, ts, plant, ControllerType::dtqsmc, Feedforward::as_printed);
          if (!r) continue;
          const bool avg = std::string(state) == "average";
          const int idx = std::string(state) == "x" ? kTrX : kTrY;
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
    out.push_back({claim, "section IV, Tables 2-3", verdict,
                   (wrong.empty() ? std::string() : "against the trend: " + join(wrong) + ". ") +
                       (unresolved.empty() ? std::string() : "steps within the repeats' resolution: " + join(unresolved) + ". ") +
                       (verdict == "holds" ? "monotone over t_s = 0.001 ... 0.0125 s for both gain sets on both plants" : "")});
  };
  trend("average", true, "The average fitness decreases slightly as t_s grows");
  trend("x", false, "The fitness of x increases slightly as t_s grows (as in Table 2)");
  // F13: the published values.
  {
    double worst = 0.0;
    std::string where;
    for (const RunRecord& r : d.runs) {
      if (r.key.controller != ControllerType::dtqsmc || r.key.feedforward != Feedforward::as_printed) continue;
      for (int s : {kTrPhi, kTrTheta, kTrX, kTrY, kTrZ}) {
        const auto p = paper_value(pv, r.key.gains, r.key.ts, kTrackedNames[s]);
        if (p && r.metrics.fitness[s] && std::abs(*r.metrics.fitness[s] - *p) > worst) {
          worst = std::abs(*r.metrics.fitness[s] - *p);
          where = r.key.gains + " t_s=" + ts_str(r.key.ts) + " " + plant_name(r.key.plant) + " " + kTrackedNames[s];
        }
      }
    }
    out.push_back({"The fitness values of Tables 2 and 3", "Tables 2-3", "not testable",
                   "the mission is reconstructed from the text (errata E17), so the published digits cannot be "
                   "reproduced; largest difference " + fmt(worst, "%.3f") + " percentage points (" + where +
                       "); see the Tables section"});
  }
  // F14: robustness to halving the gains.
  {
    std::vector<std::string> bad;
    for (const RunRecord& r : d.runs) {
      if (r.key.gains == "paper86" && r.key.controller == ControllerType::dtqsmc && r.status != RunStatus::ok) {
        bad.push_back(ts_str(r.key.ts) + " " + plant_name(r.key.plant) + " " + to_string(r.key.feedforward));
      }
    }
    out.push_back({"With the gains halved (86) the controller still tracks", "section IV, eq. (86), Table 3",
                   bad.empty() ? "holds" : "fails",
                   bad.empty() ? "every DTQSMC flight with (86) completes (both plants, four t_s, both feed-forward forms)"
                               : "failed runs: " + join(bad)});
  }
  // F15: the design model as a stand-in for the sampled-data loop: qualitative agreement of
  // the linearised stability, of the outcomes, and the size of the closed-loop mismatch.
  {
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
    double x_worst = 0.0;
    for (const CellMismatch& m : d.mismatch) {
      if (m.key.controller == ControllerType::dtqsmc && m.key.feedforward == Feedforward::as_printed) {
        x_worst = std::max(x_worst, m.closed_loop.max_abs[kX]);
      }
    }
    out.push_back({"The forward-Euler model (19)-(24) is an adequate design model for the sampled-data loop",
                   "section II", disagree.empty() ? "holds" : "fails",
                   (d.ladder ? "one-step defect of order " + fmt(d.ladder->group_order[0], "%.2f") + " (position) and " +
                                   fmt(d.ladder->group_order[2], "%.2f") + " (velocity) in t_s; "
                             : std::string("one-step ladder not run; ")) + "largest |x_hybrid - x_Euler| of a "
                       "DTQSMC flight " + fmt(x_worst, "%.3g") + " m; " +
                       (disagree.empty() ? std::string("stability and outcomes agree everywhere")
                                         : "they disagree on: " + join(disagree))});
  }
  return out;
}

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += t[v >> 18];
    out += t[(v >> 12) & 63];
    out += t[(v >> 6) & 63];
    out += t[v & 63];
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    out += t[v >> 18];
    out += t[(v >> 12) & 63];
    out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string read_all(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}


// ---------------------------------------------------------------- the document ---------

Document build_document(const ReportData& d, const std::vector<Finding>& fs, std::vector<Table>& tables_out,
                        const std::vector<FigureResult>& figs, const std::filesystem::path& dir) {
  Document doc;
  auto figures_of = [&](const std::string& section) {
    for (const FigureResult& f : figs) {
      if (f.section != section) continue;
      doc.image(f, f.ok ? base64(read_all(dir / "figures" / (f.name + ".png"))) : std::string());
    }
  };
  auto add = [&](Table t) {
    tables_out.push_back(t);
    doc.table(std::move(t));
  };
  const auto pv = paper_values();
  int n_hold = 0, n_fail = 0, n_na = 0;
  for (const Finding& f : fs) {
    n_hold += f.verdict == "holds";
    n_fail += f.verdict == "fails";
    n_na += f.verdict == "not testable";
  }

  const std::size_t cells_done = d.cells_planned - d.not_run.size();
  doc.h(1, d.complete() ? "vtolverify verification report" : "vtolverify verification report (INCOMPLETE)");
  if (!d.complete()) {
    doc.p("INCOMPLETE: interrupted by signal " + std::to_string(d.interrupted_by) + " after " +
          std::to_string(cells_done) + " of " + std::to_string(d.cells_planned) +
          " cells. The tables hold the finished cells only (a cell not run shows as undefined or is absent); "
          "no finding is evaluated, since each needs the whole grid. The cells not run are listed in section 6. "
          "Run the report again for the complete one.");
  }
  doc.p("Paper: Extended Discrete-Time Quasi-Sliding Mode Control for VTOL UAV in the Presence of Uncertain "
        "Disturbances. Every number below is computed by vtolverify " + std::string(kVersion) +
        " (SUNDIALS " + sundials_version() + "); the paper's published values appear only in columns labelled "
        "'paper'. The reference mission is a reconstruction from the paper's text (errata E17).");
  doc.p(std::to_string(d.runs.size()) + " flights (" + std::to_string(d.runs.size() / 2) +
        " cells x {hybrid, Euler}), each repeated for integrator independence and sensitivity; " +
        (d.complete() ? std::to_string(fs.size()) + " claims: " + std::to_string(n_hold) + " hold, " +
                            std::to_string(n_fail) + " fail, " + std::to_string(n_na) + " not testable"
                      : std::string("claims not evaluated")) +
        ". Wall time " + fmt(d.wall_s, "%.1f") + " s on " + std::to_string(d.jobs) + " threads.");

  doc.h(2, "Findings");
  Table ft{"findings", "Each claim of the paper with its verdict and the evidence", {"claim", "reference", "verdict", "evidence"}, {}};
  for (const Finding& f : fs) ft.rows.push_back({f.claim, f.reference, f.verdict, f.evidence});
  if (d.complete()) {
    add(ft);
  } else {
    doc.p("Not evaluated: the grid is incomplete.");
    tables_out.push_back(ft);  // findings.csv: the header only
  }

  // ---- 1. gain admissibility
  doc.h(2, "1. Gain admissibility (check-gains)");
  doc.p("Every condition of the stability argument, per gain set and sample time, with d = (" +
        fmt(d.base.disturbance.bounds()[0], "%g") + ", " + fmt(d.base.disturbance.bounds()[1], "%g") + ", " +
        fmt(d.base.disturbance.bounds()[2], "%g") + ", " + fmt(d.base.disturbance.bounds()[3], "%g") +
        ") computed from the disturbance model. The spectral radii are those of the sliding law linearised "
        "about S = 0 on the Euler model and on the double integrator under zero-order hold (derivation in "
        "include/vtolverify/admissibility.hpp); switching_authority concerns the sgn law (DTSMC) only. All "
        "conditions with values, limits and margins: conditions.csv.");
  Table gs{"conditions_summary", "Failing conditions and spectral radii (Euler / ZOH) per channel",
           {"gains", "t_s [s]", "failing conditions", "z", "phi", "theta", "psi"}, {}};
  Table all{"conditions", "", {"gains", "t_s [s]", "channel", "id", "reference", "value", "relation", "limit", "margin", "result"}, {}};
  for (const auto& [key, conds] : d.conditions) {
    std::vector<std::string> failing;
    for (const Condition& c : conds) {
      if (!c.pass) failing.push_back(c.channel + "." + c.id);
      all.rows.push_back({key.gains, ts_str(key.ts), c.channel, c.id, c.reference, fmt(c.value, "%.6g"), c.relation,
                          c.limit ? fmt(*c.limit, "%.6g") : "undefined", c.limit ? fmt(c.margin, "%.6g") : "",
                          c.pass ? "pass" : "FAIL"});
    }
    std::vector<std::string> row = {key.gains, ts_str(key.ts), failing.empty() ? "none" : join(failing, ", ")};
    for (int c = 0; c < kChannelCount; ++c) {
      const Condition* e = find_condition(conds, kChannelNames[c], "euler_spectral_radius");
      const Condition* z = find_condition(conds, kChannelNames[c], "zoh_spectral_radius");
      row.push_back(fmt(e->value, "%.3f") + " / " + fmt(z->value, "%.3f"));
    }
    gs.rows.push_back(row);
  }
  add(gs);
  tables_out.push_back(all);
  figures_of("admissibility");

  // ---- 2. Tables 2 and 3
  doc.h(2, "2. Tables 2 and 3 reproduced");
  doc.p("Fitness (85) of the DTQSMC with the law as printed, on the true sampled-data plant (hybrid) and on the "
        "Euler design model, beside the published values. Each computed value is printed only to the decimals "
        "that survive a 100x tighter integrator tolerance and a 1e-12 perturbation of the disturbance. The "
        "mission is a reconstruction (errata E17), so differences from the paper are expected.");
  Table fit_all{"fitness", "", {"gains", "t_s [s]", "plant", "controller", "feedforward", "state", "value [%]", "decimals", "paper [%]"}, {}};
  for (const char* g : kGainSets) {
    Table t{std::string("table_") + (std::string(g) == "paper84" ? "2" : "3"),
            std::string(std::string(g) == "paper84" ? "Table 2, gains (84)" : "Table 3, gains (86)") + ": fitness [%]",
            {"state", "t_s [s]", "hybrid", "Euler", "paper", "hybrid - paper", "Euler - paper"}, {}};
    for (const char* state : {"phi", "theta", "x", "y", "z", "average"}) {
      for (double ts : kSampleTimes) {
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
        const auto p = paper_value(pv, g, ts, state);
        auto diff = [&](const std::optional<double>& v, int dec) {
          return (v && p) ? fixed(*v - *p, std::min(dec, 3)) : std::string("n/a");
        };
        t.rows.push_back({state, ts_str(ts), h ? opt_fixed(hv, hd) : "not run", e ? opt_fixed(ev, ed) : "not run",
                          p ? fixed(*p, 3) : "n/a", diff(hv, hd), diff(ev, ed)});
      }
    }
    add(t);
  }
  for (const RunRecord& r : d.runs) {
    for (int s = 0; s <= kTrackedCount; ++s) {
      const bool avg = s == kTrackedCount;
      if (!avg && s == kTrPsi) continue;
      const std::string state = avg ? "average" : kTrackedNames[s];
      const std::optional<double> v = avg ? r.metrics.fitness_average : r.metrics.fitness[s];
      const auto p = r.key.controller == ControllerType::dtqsmc ? paper_value(pv, r.key.gains, r.key.ts, state) : std::nullopt;
      fit_all.rows.push_back({r.key.gains, ts_str(r.key.ts), plant_name(r.key.plant), to_string(r.key.controller),
                              to_string(r.key.feedforward), state,
                              v ? format_double(*v) : "", std::to_string(avg ? r.average_decimals : r.fitness_decimals[s]),
                              p ? fixed(*p, 3) : ""});
    }
  }
  tables_out.push_back(fit_all);
  figures_of("tables");
  doc.p("The paper's Figures 2-9 regenerated from the suite's flights (hybrid plant, DTQSMC, law as printed), the four "
        "sample times overlaid as in the paper.");
  figures_of("paper");

  // ---- 3. QSM band
  doc.h(2, "3. Quasi-sliding band, measured");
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
  add(qs);
  Table qd{"qsm_paper84", "Gains (84), law as printed: band and measured max|S| after reaching, per channel",
           {"t_s [s]", "plant", "controller", "channel", "band", "max|S| after reaching", "inside", "sign alternation", "verdict"}, {}};
  for (double ts : kSampleTimes) {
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
  add(qd);
  tables_out.push_back(qall);
  figures_of("qsm");

  // ---- 4. chattering
  doc.h(2, "4. Chattering, measured");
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
  for (const char* g : kGainSets) {
    for (double ts : kSampleTimes) {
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
  add(ct);
  tables_out.push_back(call);
  figures_of("chattering");

  // ---- 5. mismatch
  doc.h(2, "5. Discretisation mismatch");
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
    add(ls);
  } else {
    doc.p("The ladder was not run: its cell (gains (84), t_s = 1 ms) did not finish.");
    tables_out.push_back(ls);  // one_step_ladder.csv: the header only
  }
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
  add(osd);
  tables_out.push_back(os);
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
  add(cl);
  tables_out.push_back(clall);
  figures_of("mismatch");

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
  add(ss);
  tables_out.push_back(sall);

  // ---- runs that did not complete
  doc.h(2, "6. Runs that did not complete");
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
    tables_out.push_back(fr);
  } else {
    add(fr);
  }
  Table nr{"not_run", "Cells not run (interrupted): both plants of each are missing from every table",
           {"gains", "t_s [s]", "controller", "feedforward"}, {}};
  for (const RunKey& k : d.not_run) {
    nr.rows.push_back({k.gains, ts_str(k.ts), to_string(k.controller), to_string(k.feedforward)});
  }
  if (d.complete()) tables_out.push_back(nr);
  else add(nr);

  std::vector<std::string> missing;
  for (const FigureResult& f : figs) {
    if (!f.ok) missing.push_back(f.name + " (" + f.error + ")");
  }
  if (!missing.empty()) {
    doc.h(2, "Figures not drawn");
    doc.p(std::to_string(missing.size()) + " of " + std::to_string(figs.size()) + " figures are missing: " + join(missing) +
          ". Their data and scripts are in figures/; the tables above are complete.");
  }

  doc.h(2, "7. Errata ledger");
  doc.p("How the suite reads each slip of the paper (verification/errata.md, as compiled into this program):");
  doc.pre(embedded_errata());

  doc.h(2, "8. Configuration");
  doc.p("The base scenario (the grid varies its gains, t_s, plant, controller and feed-forward); program "
        "vtolverify " + std::string(kVersion) + ", SUNDIALS " + sundials_version() + "; wall time " +
        fmt(d.wall_s, "%.2f") + " s on " + std::to_string(d.jobs) + " threads.");
  doc.pre(to_json(d.base).dump(2));
  return doc;
}

nlohmann::json report_json(const ReportData& d, const std::vector<Finding>& fs) {
  using nlohmann::json;
  const auto pv = paper_values();
  json j;
  j["program"] = {{"name", "vtolverify"}, {"version", kVersion}, {"sundials", sundials_version()}};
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
  json conds = json::array();
  for (const auto& [key, cs] : d.conditions) {
    for (const Condition& c : cs) {
      json e = to_json(c);
      e["gains"] = key.gains;
      e["ts"] = key.ts;
      conds.push_back(e);
    }
  }
  j["conditions"] = conds;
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
        t["paper"] = opt_json(paper_value(pv, r.key.gains, r.key.ts, state));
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
  j["mismatch"] = {{"one_step", one}, {"one_step_ladder", ladder}, {"closed_loop", closed}};
  json fj = json::array();
  for (const Finding& f : fs) {
    fj.push_back({{"claim", f.claim}, {"reference", f.reference}, {"verdict", f.verdict}, {"evidence", f.evidence}});
  }
  j["findings"] = fj;
  return j;
}

}  // namespace

std::optional<double> paper_fitness(const std::string& gains, double ts, const std::string& state) {
  static const auto pv = paper_values();
  return paper_value(pv, gains, ts, state);
}

std::vector<FigureResult> render_report_figures(const ReportData& d, const std::filesystem::path& dir, int jobs) {
  const std::vector<Figure> figs = report_figures(d);
  const std::filesystem::path fdir = dir / "figures";
  std::filesystem::create_directories(fdir);
  const std::string gnuplot = find_gnuplot();
  std::vector<FigureResult> out(figs.size());
  std::atomic<std::size_t> next{0};
  std::mutex mu;
  std::string error;  // the first write failure (disk full, ...): rethrown after the join
  auto worker = [&] {
    for (std::size_t i = next++; i < figs.size(); i = next++) {
      const Figure& f = figs[i];
      if (stop_requested()) {
        out[i] = FigureResult{f.section, f.name, f.caption, false, "not drawn: interrupted", f.width, f.height, f.embed, {}};
        continue;
      }
      try {
        out[i] = render_figure(f, fdir, gnuplot);
      } catch (const std::exception& e) {
        const std::lock_guard<std::mutex> lock(mu);
        if (error.empty()) error = e.what();
        next.store(figs.size());
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, jobs); ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  if (!error.empty()) throw std::runtime_error(error);
  return out;
}

int surviving_decimals(double delta) {
  if (!(delta > 0.0)) return 4;
  const double p = std::floor(-std::log10(2.0 * delta));
  return static_cast<int>(std::clamp(p, 0.0, 4.0));
}

ReportData run_report(const Scenario& base, const ReportOptions& opts) {
  const auto start = std::chrono::steady_clock::now();
  ReportData d;
  d.base = base;
  for (const char* g : kGainSets) {
    for (double ts : kSampleTimes) {
      RunKey k{g, ts};
      std::vector<Condition> conds = check_gains(cell_scenario(base, k));
      // The sgn law's switching authority is a condition of the DTSMC only: add it.
      RunKey sk = k;
      sk.controller = ControllerType::dtsmc;
      for (const Condition& c : check_gains(cell_scenario(base, sk))) {
        if (c.id == "switching_authority") conds.push_back(c);
      }
      d.conditions.push_back({k, conds});
    }
  }
  std::vector<RunKey> cells;
  for (double ts : kSampleTimes) {  // smallest t_s (the longest runs) first, for load balance
    for (const char* g : kGainSets) {
      for (ControllerType c : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
        for (Feedforward ff : {Feedforward::as_printed, Feedforward::consistent}) {
          cells.push_back({g, ts, PlantKind::hybrid, c, ff});
        }
      }
    }
  }
  std::vector<CellResult> results(cells.size());
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::mutex print_mutex;
  unsigned hw = std::thread::hardware_concurrency();
  const int jobs = opts.jobs > 0 ? opts.jobs : static_cast<int>(hw ? hw : 1);
  d.jobs = jobs;
  std::vector<char> finished(cells.size(), 0);
  std::string error;
  auto worker = [&] {
    for (std::size_t i = next++; i < cells.size() && !stop_requested(); i = next++) {
      const auto t0 = std::chrono::steady_clock::now();
      try {
        results[i] = run_cell(base, cells[i]);
      } catch (const Interrupted&) {
        break;  // the cell is dropped whole; the others in flight stop at their next sample
      } catch (const std::exception& e) {  // e.g. SUNDIALS could not be set up: rethrown below
        const std::lock_guard<std::mutex> lock(print_mutex);
        if (error.empty()) error = e.what();
        next.store(cells.size());
        break;
      }
      finished[i] = 1;
      const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const std::size_t n = ++done;
      if (opts.progress) {
        std::lock_guard<std::mutex> lock(print_mutex);
        std::fprintf(stderr, "[%2zu/%zu] %s t_s=%g %s %s: 5 flights in %.1f s\n", n, cells.size(),
                     cells[i].gains.c_str(), cells[i].ts, to_string(cells[i].controller),
                     to_string(cells[i].feedforward), w);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < jobs; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  if (!error.empty()) throw std::runtime_error(error);
  d.cells_planned = cells.size();
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (!finished[i]) {
      d.not_run.push_back(cells[i]);
      continue;
    }
    CellResult& r = results[i];
    for (RunRecord& rec : r.runs) d.runs.push_back(std::move(rec));
    for (RunSeries& ser : r.series) d.series.push_back(std::move(ser));
    d.mismatch.push_back(std::move(r.mismatch));
    if (r.ladder) d.ladder = std::move(*r.ladder);
  }
  if (!d.complete()) d.interrupted_by = stop_signal();
  d.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return d;
}

void write_report(const ReportData& d, const std::filesystem::path& dir, const std::vector<FigureResult>& figs) {
  std::vector<Table> tables;
  // Once, for the document and the JSON; none on an incomplete grid (each needs all of it).
  const std::vector<Finding> fs = d.complete() ? findings(d) : std::vector<Finding>{};
  const Document doc = build_document(d, fs, tables, figs, dir);
  for (const Table& t : tables) write_file_atomic(dir / (t.name + ".csv"), render_csv(t));
  write_file_atomic(dir / "report.json", report_json(d, fs).dump(2) + "\n");
  write_file_atomic(dir / "report.md", render_md(doc));
  write_file_atomic(dir / "report.html", render_html(doc, "vtolverify verification report"));
}

}  // namespace vtol

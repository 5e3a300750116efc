#include "vtolverify/rendering/tune_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "vtolverify/io/files.hpp"
#include "vtolverify/model/settings.hpp"
#include "vtolverify/output/format.hpp"

namespace vtol {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* k2_unit(int c) { return c == kChZ ? "m/s^2" : "rad/s^2"; }

}  // namespace


namespace {

nlohmann::json gains_json(const Gains& g, int c) { return {{"lambda", g.lambda[c]}, {"k1", g.k1[c]}, {"k2", g.k2[c]}}; }

nlohmann::json channel_json(const TuneRun& run, int c) {
  const ChannelTune& t = run.result.channels[c];
  nlohmann::json conds = nlohmann::json::array();
  for (const Condition& k : run.sets[0].counted) {
    if (channel_index(k.channel) != c) continue;
    nlohmann::json j = to_json(k);
    for (std::size_t i = 1; i < 3; ++i) {
      const Condition* other = find_condition(run.sets[i].conditions, k.channel, k.id);
      j["pass_" + run.sets[i].name] = other ? nlohmann::json(other->pass) : nlohmann::json(nullptr);
    }
    conds.push_back(j);
  }
  nlohmann::json j = {{"channel", kChannelNames[c]}, {"feasible", t.feasible}, {"reason", t.reason},
                      {"searched", t.searched}, {"cut_short", t.cut_short},
                      {"tuned", gains_json(run.result.tuned.controller.gains, c)},
                      {"paper84", gains_json(Gains::paper84(), c)}, {"paper86", gains_json(Gains::paper86(), c)},
                      {"k2_max", run.k2_max[static_cast<std::size_t>(c)]}, {"conditions", conds},
                      {"factor_tuned_over_better_paper", opt_json(run.band_factor[static_cast<std::size_t>(c)])}};
  j["objective"] = t.feasible ? nlohmann::json(t.objective) : nlohmann::json(nullptr);
  j["flat"] = {{"flat", t.flat}, {"k2_min", t.flat_k2_min}, {"k2_max", t.flat_k2_max}};
  return j;
}

nlohmann::json axis_json(const TuneRun& run, int a) {
  const AxisTune& t = run.result.axes[a];
  const Gains& g = run.result.tuned.controller.gains;
  return {{"axis", a == 0 ? "x" : "y"}, {"searched", t.searched}, {"feasible", t.feasible}, {"reason", t.reason},
          {"cut_short", t.cut_short},
          {"tuned", {{"lambda_1", a == 0 ? g.lambda_x1 : g.lambda_y1}, {"lambda_2", a == 0 ? g.lambda_x2 : g.lambda_y2}}},
          {"damping_ratio", t.feasible ? nlohmann::json(t.damping) : nlohmann::json(nullptr)},
          {"spectral_radius", t.feasible ? nlohmann::json(t.radius) : nlohmann::json(nullptr)}};
}

}  // namespace

nlohmann::json to_json(const TuneRun& run) {
  const Scenario& s = run.input;
  nlohmann::json j = {{"ts", s.sim.t_s}, {"controller", to_string(s.controller.type)},
                      {"design_model", to_string(s.controller.design_model)},
                      {"objective", run.options.search.objective == TuneObjective::band ? "band" : "margin"},
                      {"free_lambda", run.options.search.free_lambda}, {"budget", run.options.search.budget},
                      {"seed", run.options.search.seed}, {"feasible", run.result.feasible},
                      {"interrupted", run.interrupted}, {"seconds", run.seconds}};
  j["channels"] = nlohmann::json::array();
  for (int c = 0; c < kChannelCount; ++c) j["channels"].push_back(channel_json(run, c));
  j["axes"] = {axis_json(run, 0), axis_json(run, 1)};
  j["requirements"] = nlohmann::json::array();
  for (const RequirementCheck& r : run.requirements) j["requirements"].push_back(to_json(r));
  const RequirementCheck* bind = binding_requirement(run.requirements);
  j["binding_requirement"] = bind ? nlohmann::json(bind->key) : nlohmann::json(nullptr);
  j["requirements_met"] = requirements_met(run.requirements);
  j["signoff"] = {{"moves", run.signoff_moves}, {"certificates", run.signoff_certificates}};
  j["sets"] = nlohmann::json::array();
  for (const TuneCompared& set : run.sets) {
    j["sets"].push_back({{"name", set.name}, {"admissible", set.admissible()},
                         {"certificate", set.certificate ? to_json(*set.certificate) : nlohmann::json(nullptr)}});
  }
  if (run.flown) {
    j["flight"] = {{"status", run.flight_status}, {"max_abs_S_after_1s", run.flight_max_S},
                   {"saturation_fraction", run.saturation_fraction}};
  }
  return j;
}

namespace {

std::string gains_cell(const Gains& g, int c) { return fmt6(g.lambda[c]) + ", " + fmt6(g.k1[c]) + ", " + fmt6(g.k2[c]); }

std::string channel_markdown(const TuneRun& run, int c) {
  const ChannelTune& t = run.result.channels[c];
  const bool band = run.options.search.objective == TuneObjective::band;
  std::string md = std::string("\n## ") + kChannelNames[c] + "\n\n";
  if (!t.searched) return md + "**Not searched** (interrupted). The scenario's own gains are kept.\n";
  if (!t.feasible) return md + "**No admissible gains**" + (t.cut_short ? " found before the interruption" : "") + ": " +
                          t.reason + ". The scenario's own gains are kept.\n";
  if (t.cut_short) md += "The search was cut short by the interruption: the best gains it had found.\n\n";
  if (t.flat) {
    md += "The band is flat: with tanh S ~ S near the band, the loop reads k1 and k2 only through k1 - t_s k2, so every k2 "
          "in [" + fmt6(t.flat_k2_min) + ", " + fmt6(t.flat_k2_max) + "] " + k2_unit(c) +
          " on that line gives the band to 0.1 %, with the same radius and margins. The choice on the line is the point "
          "nearest the scenario's own (k1, k2): the least change. Near the band the switching term acts as a linear gain; "
          "it has no authority of its own (errata E24).\n\n";
  }
  md += "| gains | (lambda [1/s], k1, k2 [" + std::string(k2_unit(c)) + "]) |\n|---|---|\n";
  md += "| tuned | " + gains_cell(run.result.tuned.controller.gains, c) + " |\n";
  md += "| (84) | " + gains_cell(Gains::paper84(), c) + " |\n| (86) | " + gains_cell(Gains::paper86(), c) + " |\n\n";
  md += "Search objective: " + (band ? "band " + fmt6(t.objective) + " " + unit_of(c) + " (linear part, d and n only)"
                                     : "1 - rho = " + fmt6(t.objective)) + "; k2 box ceiling " +
        fmt6(run.k2_max[static_cast<std::size_t>(c)]) + " " + k2_unit(c) + ".\n\n";
  md += "| condition | reference | value | rel | limit | margin | tuned | (84) | (86) |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const Condition& k : run.sets[0].counted) {
    if (channel_index(k.channel) != c) continue;
    auto pf = [&](std::size_t i) {
      const Condition* o = find_condition(run.sets[i].conditions, k.channel, k.id);
      return o ? (o->pass ? "pass" : "FAIL") : "-";
    };
    md += "| " + k.id + " | " + k.reference + " | " + fmt6(k.value) + " | " + k.relation + " | " +
          (k.limit ? fmt6(*k.limit) : std::string("undefined")) + " | " + (k.limit ? fmt6(k.margin) : "-") + " | " +
          pf(0) + " | " + pf(1) + " | " + pf(2) + " |\n";
  }
  return md;
}

std::string requirements_markdown(const TuneRun& run) {
  std::string md = "\n## Requirements\n\n";
  md += requirements_met(run.requirements) ? "Every requirement is met.\n\n" : "**Some requirement is not met** (below).\n\n";
  if (const RequirementCheck* b = binding_requirement(run.requirements)) {
    md += "Binding: `" + b->key + "`" + (b->loop.empty() ? "" : " (" + b->loop + ")") + ", relative slack " + fmt6(b->slack) + ".\n\n";
  }
  if (!run.signoff_moves.empty()) {
    md += "The sign-off stage, where the certificate found a torque or thrust that may saturate (" +
          std::to_string(run.signoff_certificates) + " certificates; the linear band grows as 1 / (1 - |c|)):\n\n";
    for (const std::string& m : run.signoff_moves) md += "- " + m + "\n";
    md += "\n";
  }
  md += "| requirement | loop | value | rel | required | slack | met | note |\n|---|---|---|---|---|---|---|---|\n";
  for (const RequirementCheck& r : run.requirements) {
    md += "| " + r.key + " | " + (r.loop.empty() ? "-" : r.loop) + " | " + (r.evaluated ? fmt6(r.value) : "-") + " | " + r.relation +
          " | " + fmt6(r.required) + " | " + (r.evaluated ? fmt6(r.slack) : "-") + " | " +
          (!r.evaluated ? "not evaluated" : (r.met ? "yes" : "**no**")) + " | " + r.note + " |\n";
  }
  return md;
}

std::string axes_markdown(const TuneRun& run) {
  std::string md = "\n## Outer loop (25), (26)\n\n";
  md += "The gentlest outer gains (least lambda_1, the attitude commanded per metre of error) that meet the "
        "requirements through the tuned inner loop (margins.hpp).\n\n"
        "| axis | lambda_1 [rad/m] | lambda_2 [rad s/m] | (84) | (86) | zeta (ZOH) | radius (ZOH) | note |\n|---|---|---|---|---|---|---|---|\n";
  const Gains& g = run.result.tuned.controller.gains;
  const Gains p84 = Gains::paper84(), p86 = Gains::paper86();
  for (int a = 0; a < 2; ++a) {
    const AxisTune& t = run.result.axes[a];
    const bool x = a == 0;
    md += std::string("| ") + (x ? "x" : "y") + " | " + fmt6(x ? g.lambda_x1 : g.lambda_y1) + " | " +
          fmt6(x ? g.lambda_x2 : g.lambda_y2) + " | " + fmt6(x ? p84.lambda_x1 : p84.lambda_y1) + ", " +
          fmt6(x ? p84.lambda_x2 : p84.lambda_y2) + " | " + fmt6(x ? p86.lambda_x1 : p86.lambda_y1) + ", " +
          fmt6(x ? p86.lambda_x2 : p86.lambda_y2) + " | " + (t.feasible ? fmt6(t.damping) : "-") + " | " +
          (t.feasible ? fmt6(t.radius) : "-") + " | " +
          (!t.searched ? t.reason : (!t.feasible ? "**no gains meet the requirements**: " + t.reason + "; the scenario's kept" : "")) +
          " |\n";
  }
  return md;
}

std::string certificates_markdown(const TuneRun& run) {
  std::string md = "\n## Certificates (all four channels, certificate.hpp) and the flight\n\n";
  if (!run.sets[0].certificate) return md + "Not computed (--no-certify" + (run.interrupted ? ", or interrupted" : "") + ").\n";
  md += "| channel | unit | tuned: status | tuned band | (84) band | (86) band | tuned / better |\n|---|---|---|---|---|---|---|\n";
  auto cell = [](const std::optional<double>& v) { return v ? fmt6(*v) : std::string("-"); };
  for (int c = 0; c < kChannelCount; ++c) {
    std::string status = "-";
    for (const ChannelCertificate& cc : run.sets[0].certificate->channels) {
      if (cc.channel == c) status = cc.status + (cc.reason.empty() ? "" : " (" + cc.reason + ")");
    }
    md += std::string("| ") + kChannelNames[c] + " | " + unit_of(c) + " | " + status + " | " + cell(run.sets[0].band(c)) +
          " | " + cell(run.sets[1].band(c)) + " | " + cell(run.sets[2].band(c)) + " | " + cell(run.band_factor[static_cast<std::size_t>(c)]) + " |\n";
  }
  if (!run.flown) return md;
  md += "\nHybrid flight of the tuned scenario (CVODE): status " + run.flight_status + "; max|S| after t = 1 s: ";
  for (int c = 0; c < kChannelCount; ++c) md += std::string(c ? ", " : "") + kChannelNames[c] + " " + fmt6(run.flight_max_S[c]);
  md += "; share of samples saturated: ";
  for (int i = 0; i < kInputDim; ++i) md += std::string(i ? ", " : "") + kInputNames[i] + " " + fmt6(run.saturation_fraction[i]);
  return md + ".\n";
}

}  // namespace

std::string tune_markdown(const TuneRun& run) {
  const Scenario& s = run.input;
  std::string md = run.interrupted ? "# Gain synthesis (INCOMPLETE: interrupted)\n\n" : "# Gain synthesis\n\n";
  md += "Scenario: t_s = " + fmt6(s.sim.t_s) + " s, " + to_string(s.controller.type) + ", design model " +
        to_string(s.controller.design_model) + "; objective " +
        (run.options.search.objective == TuneObjective::band ? "band" : "margin") +
        (run.options.search.free_lambda ? ", lambda searched" : ", lambda held") + "; CMA-ES, " +
        std::to_string(run.options.search.budget) + " evaluations per channel, seed " +
        std::to_string(run.options.search.seed) + ".\n\n";
  md += run.result.feasible ? "Every channel has admissible gains.\n"
                            : "**Some channel has no admissible gains** (below).\n";
  md += "Counted conditions: those deciding admissibility on the ZOH model (admissibility.hpp); (84), (86) are "
        "judged at the same t_s, law and design model: (84) " +
        std::string(run.sets[1].admissible() ? "admissible" : "NOT admissible") + ", (86) " +
        (run.sets[2].admissible() ? "admissible" : "NOT admissible") + ".\n";
  md += requirements_markdown(run);
  for (int c = 0; c < kChannelCount; ++c) md += channel_markdown(run, c);
  md += axes_markdown(run);
  md += certificates_markdown(run);
  return md + "\nComputed in " + fmt(run.seconds) + " s.\n";
}

namespace {

std::string gq(const std::string& s) {  // a gnuplot single-quoted string
  std::string out = "'";
  for (char ch : s) out += ch == '\'' ? std::string("''") : std::string(1, ch);
  return out + "'";
}

// The admissible region (studies/tune.hpp: AdmissibleMap), one grid row per k2.
DataBlock region_block(const AdmissibleMap& m, int c) {
  DataBlock b{std::string("columns: k1, log10 k2 [") + k2_unit(c) +
                  "], 1 - rho where admissible (undef: not); blank lines separate grid rows",
              {}};
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    b.rows.push_back({m.points[i][0], m.points[i][1], m.points[i][2]});
    if ((i + 1) % static_cast<std::size_t>(m.n) == 0) b.rows.push_back({});
  }
  return b;
}

DataBlock mark(const std::string& what, const Gains& g, int c) {
  return {"columns: k1, log10 k2 of " + what, {{g.k1[c], g.k2[c] > 0.0 ? std::log10(g.k2[c]) : kNaN}}};
}

}  // namespace

std::vector<Figure> admissible_figures(const TuneRun& run) {
  std::vector<Figure> out;
  for (int c = 0; c < kChannelCount; ++c) {
    const std::string ch = kChannelNames[c];
    const double lambda = run.result.tuned.controller.gains.lambda[c];
    Figure f{"tune", "admissible_" + ch, "Admissible (k1, k2) of the " + ch + " channel at lambda = " + fmt6(lambda) + " 1/s",
             1100, 850, "", {}};
    f.blocks = {region_block(run.maps[static_cast<std::size_t>(c)], c), mark("the tuned gains", run.result.tuned.controller.gains, c),
                mark("(84)", Gains::paper84(), c), mark("(86)", Gains::paper86(), c)};
    const std::string title = ch + " channel, t_s = " + fmt6(run.input.sim.t_s) + " s, lambda = " + fmt6(lambda) +
                              " 1/s (the tuned; (84) has " + fmt6(Gains::paper84().lambda[c]) + ", (86) " +
                              fmt6(Gains::paper86().lambda[c]) + "): coloured = admissible on the ZOH model";
    f.body = "set xlabel 'k1 (dimensionless)'\nset ylabel " + gq(std::string("log10 k2 [") + k2_unit(c) + "]") +
             "\nset cblabel '1 - rho (ZOH margin)'" + "\nset yrange [" + fmt6(std::log10(run.k2_max[static_cast<std::size_t>(c)]) - 7.0) +
             ":" + fmt6(std::log10(run.k2_max[static_cast<std::size_t>(c)])) + "]" +
             "\nset xrange [-1:1]\nunset grid\nset key outside bottom center horizontal\n"
             "set object 1 rectangle from graph 0, graph 0 to graph 1, graph 1 behind fillcolor rgb '#DDDDDD' fillstyle solid noborder\n"
             "set title " + gq(title) + " font ',10'\n"
             "plot data index 0 using 1:2:3 with points pt 5 ps 1.2 lc palette notitle, "
             "data index 1 using 1:2 with points pt 7 ps 2 lc rgb '#D55E00' title 'tuned', "
             "data index 2 using 1:2 with points pt 5 ps 1.5 lc rgb '#000000' title '(84), its own lambda', "
             "data index 3 using 1:2 with points pt 9 ps 1.8 lc rgb '#0072B2' title '(86), its own lambda'\n";
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<FigureResult> write_tune(const TuneRun& run, const std::filesystem::path& dir) {
  std::string incomplete;
  if (run.interrupted) {
    incomplete = "interrupted; ";
    std::string kept, cut;
    for (const ChannelTune& c : run.result.channels) {
      if (!c.searched || !c.feasible) kept += std::string(kept.empty() ? "" : ", ") + kChannelNames[c.channel];
      else if (c.cut_short) cut += std::string(cut.empty() ? "" : ", ") + kChannelNames[c.channel];
    }
    incomplete += kept.empty() ? "every channel was searched" : "the scenario's own gains kept on " + kept;
    if (!cut.empty()) incomplete += "; the search of " + cut + " was cut short";
    incomplete += " (tune.md)";
  }
  write_file_atomic(dir / "tuned.toml", scenario_toml(run.result.tuned, incomplete));
  write_file_atomic(dir / "tune.json", to_json(run).dump(2) + "\n");
  write_file_atomic(dir / "tune.md", tune_markdown(run));
  std::vector<FigureResult> figs;
  if (run.interrupted) return figs;
  const std::filesystem::path fd = dir / "figures";
  std::filesystem::create_directories(fd);
  const std::string gnuplot = find_gnuplot();
  for (const Figure& f : admissible_figures(run)) figs.push_back(render_figure(f, fd, gnuplot));
  return figs;
}

}  // namespace vtol

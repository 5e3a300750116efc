// Campaign aggregates and figures: cells.csv, cells.json, campaign.md, DIR/figures.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "vtolverify/campaign/campaign.hpp"
#include "vtolverify/campaign/statistics.hpp"
#include "vtolverify/output/figures.hpp"
#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/io/files.hpp"
#include "vtolverify/version.hpp"
#include "campaign/internal.hpp"

namespace vtol {

namespace fs = std::filesystem;

namespace {

using detail::csv_number;

nlohmann::json jnum(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json(nullptr);
}
std::string fmt(double v, const char* f) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
std::string fmt(const std::optional<double>& v, const char* f) { return v ? fmt(*v, f) : "–"; }

// The verdict columns of cells.csv: empty without a target.
std::string target_csv(const CellStats& c) {
  const CellVerdict& v = c.target;
  if (v.verdict == Verdict::none) return ",,,,,,";
  return std::string(to_string(v.verdict)) + "," + std::to_string(v.runs) + "," + std::to_string(v.failures) + "," +
         csv_number(v.upper) + "," + csv_number(v.lower) + "," + format_double(v.alpha) + "," + std::to_string(c.runs_saved);
}

std::string cells_csv(const std::vector<CellStats>& cells) {
  std::string s = "cell";
  for (const char* a : kCampaignAxes) s += std::string(",") + a;
  s += ",runs,completed,successes,success_rate,success_ci95_lo,success_ci95_hi,success_cp_lo,success_cp_hi,"
       "fitness_avg_p05_pct,fitness_avg_p50_pct,fitness_avg_p95_pct,max_position_error_p50_m,max_position_error_p95_m,"
       "max_position_error_max_m,worst_run,worst_seed,worst_status,band_hold_rate,S_over_band_p50,"
       "torque_nyquist_share_p50,reference_diff_max_m,gains_admissible,zoh_radius_max,"
       "verdict,verdict_runs,failures,failure_probability_upper,failure_probability_lower,bound_alpha,runs_saved\n";
  for (const CellStats& c : cells) {
    s += std::to_string(c.cell);
    for (const std::string& a : c.axis) s += "," + a;
    s += "," + std::to_string(c.runs) + "," + std::to_string(c.completed) + "," + std::to_string(c.successes);
    for (const auto& v : {c.success_rate, c.success_lo, c.success_hi, c.success_cp_lo, c.success_cp_hi, c.fitness_p05,
                          c.fitness_p50, c.fitness_p95, c.error_p50, c.error_p95, c.error_max}) {
      s += ',';
      s += csv_number(v);
    }
    s += "," + (c.worst_run >= 0 ? std::to_string(c.worst_run) : std::string()) + "," +
         (c.worst_run >= 0 ? std::to_string(c.worst_seed) : std::string()) + "," + c.worst_status;
    s += "," + csv_number(c.band_hold_rate) + "," + csv_number(c.s_over_band_p50) + "," + csv_number(c.nyquist_share_p50) + "," +
         csv_number(c.reference_diff_max_m) + "," + (c.gains_admissible ? "1" : "0") + "," + csv_number(c.zoh_radius_max);
    s += "," + target_csv(c) + "\n";
  }
  return s;
}

// A cell's verdict against the target (null without one).
nlohmann::json target_json(const CellStats& c) {
  const CellVerdict& v = c.target;
  if (v.verdict == Verdict::none) return nullptr;
  return {{"verdict", to_string(v.verdict)},
          {"runs", v.runs},
          {"failures", v.failures},
          {"failure_probability_upper", jnum(v.upper)},
          {"failure_probability_lower", jnum(v.lower)},
          {"bound_alpha", v.alpha},
          {"runs_saved", c.runs_saved},
          {"runs_ignored", c.runs_ignored}};
}

nlohmann::json cell_json(const CellStats& c) {
  nlohmann::json axes;
  for (int a = 0; a < kCampaignAxisCount; ++a) axes[kCampaignAxes[a]] = c.axis[a];
  return {{"cell", c.cell},
          {"axes", axes},
          {"runs", c.runs},
          {"completed", c.completed},
          {"successes", c.successes},
          {"success_rate", jnum(c.success_rate)},
          {"success_ci95", c.success_lo ? nlohmann::json{*c.success_lo, *c.success_hi} : nlohmann::json(nullptr)},
          {"success_cp", c.success_cp_lo ? nlohmann::json{*c.success_cp_lo, *c.success_cp_hi} : nlohmann::json(nullptr)},
          {"target", target_json(c)},
          {"fitness_average_pct", {{"p05", jnum(c.fitness_p05)}, {"p50", jnum(c.fitness_p50)}, {"p95", jnum(c.fitness_p95)}}},
          {"max_position_error_m", {{"p50", jnum(c.error_p50)}, {"p95", jnum(c.error_p95)}, {"max", jnum(c.error_max)}}},
          {"worst", c.worst_run >= 0 ? nlohmann::json{{"run", c.worst_run}, {"seed", c.worst_seed}, {"status", c.worst_status}}
                                     : nlohmann::json(nullptr)},
          {"band_hold_rate", jnum(c.band_hold_rate)},
          {"S_over_band_p50", jnum(c.s_over_band_p50)},
          {"torque_nyquist_share_p50", jnum(c.nyquist_share_p50)},
          {"reference_diff_max_m", jnum(c.reference_diff_max_m)},
          {"gains_admissible", c.gains_admissible},
          {"zoh_radius_max", jnum(c.zoh_radius_max)},
          {"zoh_radius_status", c.zoh_radius_status.empty() ? nlohmann::json(nullptr) : nlohmann::json(c.zoh_radius_status)}};
}

std::string gp_quote(const std::string& s) {
  std::string o = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') o += '\\';
    o += ch;
  }
  return o + "\"";
}

std::string tics(const char* which, const Axis& a) {
  std::string s = std::string("set ") + which + " (";
  for (std::size_t i = 0; i < a.size(); ++i) s += (i ? ", " : "") + gp_quote(a.labels[i]) + " " + std::to_string(i);
  return s + ")\n";
}

// One slice of the heat maps over two axes: the values of the other varying axes it holds
// (`fixed`, empty when their runs are pooled), named in its caption and file name.
struct Slice {
  bool sliced = false;  // one combination of the other axes' values (when they have at most four)
  std::map<int, std::size_t> fixed;
  std::string label, stem;
};

Slice slice_of(const Campaign& c, const std::vector<int>& others, long sl, bool sliced) {
  // Which values of the other axes this slice holds.
  Slice s;
  s.sliced = sliced;
  if (sliced) {
    long rem = sl;
    for (auto it = others.rbegin(); it != others.rend(); ++it) {
      const long n = static_cast<long>(c.axes[*it].size());
      s.fixed[*it] = static_cast<std::size_t>(rem % n);
      rem /= n;
    }
    for (int o : others) {
      s.label += (s.label.empty() ? "" : ", ") + std::string(kCampaignAxes[o]) + " = " + c.axes[o].labels[s.fixed[o]];
      s.stem += "_" + c.axes[o].labels[s.fixed[o]];
    }
  } else if (!others.empty()) {
    s.label = "pooled over the other axes";
  }
  for (char& ch : s.stem) {
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '-') ch = '_';
  }
  return s;
}

// What the heat maps of one slice over axes A (i) x B (j) show, pixel k = i * nb + j.
struct HeatGrid {
  std::size_t na = 0, nb = 0;
  std::vector<long> runs, succ;
  std::vector<std::vector<double>> fit;
  std::vector<int> inadmissible;
  std::vector<double> radius, chatter;
};

HeatGrid heat_grid(const Campaign& c, const std::vector<RunRow>& rows, const std::vector<CellStats>& cells, int A, int B,
                   const Slice& slice) {
  HeatGrid g;
  g.na = c.axes[A].size();
  g.nb = c.axes[B].size();
  const std::size_t na = g.na, nb = g.nb;
  g.runs.assign(na * nb, 0);
  g.succ.assign(na * nb, 0);
  g.fit.resize(na * nb);
  g.inadmissible.assign(na * nb, 0);
  g.radius.assign(na * nb, NAN);
  g.chatter.assign(na * nb, NAN);
  for (const RunRow& r : rows) {
    const auto ix = c.coords(r.cell);
    bool in = true;
    for (const auto& [o, v] : slice.fixed) in = in && ix[o] == v;
    if (!in) continue;
    const std::size_t k = ix[A] * nb + ix[B];
    ++g.runs[k];
    g.succ[k] += r.success;
    if (r.fitness[5]) g.fit[k].push_back(*r.fitness[5]);
  }
  if (slice.sliced) {
    for (const CellStats& cs : cells) {
      const auto ix = c.coords(cs.cell);
      bool in = true;
      for (const auto& [o, v] : slice.fixed) in = in && ix[o] == v;
      if (in && !cs.gains_admissible) g.inadmissible[ix[A] * nb + ix[B]] = 1;
      if (in && cs.zoh_radius_max) g.radius[ix[A] * nb + ix[B]] = *cs.zoh_radius_max;
      if (in && cs.nyquist_share_p50) g.chatter[ix[A] * nb + ix[B]] = *cs.nyquist_share_p50;
    }
  }
  return g;
}

// The heat maps' kinds: success, fitness, and (one cell per pixel only) the largest ZOH
// spectral radius and the torques' chattering.
constexpr const char* kHeatStem[4] = {"_success", "_fitness", "_zoh_radius", "_chatter"};
constexpr const char* kHeatWhat[4] = {"Success rate", "Median average fitness (85), %",
                                      "Largest ZOH spectral radius of the sliding loops (< 1: stable)",
                                      "Torque power share in [0.8, 1] f_Nyquist (median over runs)"};

// Pixel k of a heat map of `kind` (NAN: undefined).
double heat_value(const HeatGrid& g, std::size_t k, int kind) {
  double v = NAN;
  if (kind == 0 && g.runs[k] > 0) v = static_cast<double>(g.succ[k]) / static_cast<double>(g.runs[k]);
  if (kind == 2) v = g.radius[k];
  if (kind == 3) v = g.chatter[k];
  if (kind == 1 && !g.fit[k].empty()) {
    std::vector<double> x = g.fit[k];
    std::sort(x.begin(), x.end());
    const std::size_t m = x.size();
    v = m % 2 ? x[m / 2] : 0.5 * (x[m / 2 - 1] + x[m / 2]);
  }
  return v;
}

// The gnuplot script of a heat map of `kind` over A x B.
std::string heat_body(const Campaign& c, int A, int B, const Slice& slice, int kind) {
  const std::size_t na = c.axes[A].size(), nb = c.axes[B].size();
  std::string body;
  const std::string where = std::string(" over ") + kCampaignAxes[A] + " x " + kCampaignAxes[B];
  const std::string line1 = std::string(kHeatWhat[kind]) + where;
  const std::string line2 = (slice.label.empty() ? "" : slice.label + "; ") +
                            (slice.sliced ? std::string("x: gains fail check-gains (k_z1 as in the proof)") : std::string());
  body += "set title " + gp_quote(line1) + (line2.empty() ? "" : ".\"\\n\"." + gp_quote(line2)) + " noenhanced\n";
  body += "set xlabel " + gp_quote(kCampaignAxes[A]) + " noenhanced\nset ylabel " + gp_quote(kCampaignAxes[B]) + " noenhanced\n";
  body += tics("xtics", c.axes[A]) + tics("ytics", c.axes[B]);
  body += "set xtics rotate by 45 right noenhanced\nset ytics noenhanced\n";
  body += "set xrange [-0.5:" + std::to_string(na) + "-0.5]\nset yrange [-0.5:" + std::to_string(nb) + "-0.5]\n";
  if (kind == 0) {
    body += "set cbrange [0:1]\nset cblabel 'success rate'\nset palette defined (0 '#b2182b', 0.5 '#f7f7f7', 1 '#2166ac')\n";
  } else if (kind == 3) {
    body += "set cbrange [0:1]\nset cblabel 'share of torque power near Nyquist'\n"
            "set palette defined (0 '#f7fcf5', 0.5 '#74c476', 1 '#00441b')\n";
  } else if (kind == 2) {
    body += "set cbrange [0:2]\nset cblabel 'spectral radius (1 = stability limit)'\n"
            "set palette defined (0 '#2166ac', 1 '#f7f7f7', 2 '#b2182b')\n";
  } else {
    body += "set cblabel 'median average fitness [%]'\nset palette defined (0 '#fff5eb', 0.5 '#fd8d3c', 1 '#7f2704')\n";
  }
  body += "set key off\n";
  body += "plot data index 0 using 1:2:3 with image, "
          "data index 0 using 1:2:(($3==$3) ? sprintf('" + std::string(kind == 1 ? "%.1f" : "%.2f") +
          "', $3) : '') with labels font ',9' tc rgb '#777777', "
          "data index 1 using ($1+0.32):($2+0.3) with points pt 2 ps 1.2 lw 2 lc rgb 'black'\n";
  return body;
}

Figure heat_figure(const Campaign& c, int A, int B, const Slice& slice, const HeatGrid& g, int kind) {
  Figure f;
  f.section = "heat maps";
  f.name = std::string("heat_") + kCampaignAxes[A] + "_" + kCampaignAxes[B] + slice.stem + kHeatStem[kind];
  f.caption = std::string(kHeatWhat[kind]) + " over " + kCampaignAxes[A] +
              " x " + kCampaignAxes[B] + (slice.label.empty() ? "" : " (" + slice.label + ")") +
              (slice.sliced ? "; x: gains fail check-gains (k_z1 as in the proof)" : "");
  f.width = 1100;
  f.height = 800;
  DataBlock grid{"i_" + std::string(kCampaignAxes[A]) + " j_" + kCampaignAxes[B] + " value (undef: no runs)", {}};
  DataBlock marks{"i j of cells whose gains fail check-gains", {}};
  for (std::size_t i = 0; i < g.na; ++i) {
    for (std::size_t j = 0; j < g.nb; ++j) {
      const std::size_t k = i * g.nb + j;
      grid.rows.push_back({static_cast<double>(i), static_cast<double>(j), heat_value(g, k, kind)});
      if (g.inadmissible[k]) marks.rows.push_back({static_cast<double>(i), static_cast<double>(j)});
    }
  }
  if (marks.rows.empty()) marks.rows.push_back({NAN, NAN});
  f.blocks = {grid, marks};
  f.body = heat_body(c, A, B, slice, kind);
  return f;
}

// A heat map is drawn over at least this many cells: a 2 x 2 map says no more than the four
// rows of the cells table, and at a dozen axes of two values it would be one of hundreds.
constexpr std::size_t kHeatMinPixels = 6;

// Heat maps of success rate and median average fitness over each pair of varying axes whose
// map has at least kHeatMinPixels cells; the pairs left out are named in `skipped`, with
// the reason. Other varying axes: one figure per combination of their values when there
// are at most four combinations, otherwise the runs of all combinations are pooled.
std::vector<Figure> heat_maps(const Campaign& c, const std::vector<RunRow>& rows, const std::vector<CellStats>& cells,
                              std::vector<std::string>& skipped) {
  std::vector<Figure> figs;
  const std::vector<int> vary = c.varying_axes();
  for (std::size_t ia = 0; ia < vary.size(); ++ia) {
    for (std::size_t ib = ia + 1; ib < vary.size(); ++ib) {
      const int A = vary[ia], B = vary[ib];
      const std::size_t na = c.axes[A].size(), nb = c.axes[B].size();
      if (na * nb < kHeatMinPixels) {
        skipped.push_back(std::string(kCampaignAxes[A]) + " x " + kCampaignAxes[B] + " (" + std::to_string(na) + " x " +
                          std::to_string(nb) + " values)");
        continue;
      }
      std::vector<int> others;
      long combos = 1;
      for (int o : vary) {
        if (o != A && o != B) {
          others.push_back(o);
          combos *= static_cast<long>(c.axes[o].size());
        }
      }
      const bool sliced = combos <= 4;
      const long slices = sliced ? combos : 1;
      for (long sl = 0; sl < slices; ++sl) {
        const Slice slice = slice_of(c, others, sl, sliced);
        const HeatGrid g = heat_grid(c, rows, cells, A, B, slice);
        for (int kind = 0; kind < (sliced ? 4 : 2); ++kind) figs.push_back(heat_figure(c, A, B, slice, g, kind));
      }
    }
  }
  return figs;
}

// Distributions per cell (when cells hold more than one run): the maximum position error
// and the average fitness of every run, one column of points per cell.
std::vector<Figure> distributions(const Campaign& c, const std::vector<RunRow>& rows) {
  std::vector<Figure> figs;
  if (c.samples < 2 || c.cell_count() > 400) return figs;
  for (int kind = 0; kind < 2; ++kind) {
    Figure f;
    f.section = "distributions";
    f.name = kind == 0 ? "distribution_position_error" : "distribution_fitness";
    f.caption = kind == 0 ? "Maximum position error of every completed run, per cell (log scale)"
                          : "Average fitness (85) of every run, per cell";
    f.width = 1400;
    f.height = 700;
    DataBlock pts{"cell jittered_x value", {}};
    for (const RunRow& r : rows) {
      const double x = static_cast<double>(r.cell) +
                       0.3 * (static_cast<double>(r.sample % 7) / 6.0 - 0.5);  // deterministic spread
      if (kind == 0 && r.status == "ok" && r.max_position_error_m > 0) pts.rows.push_back({x, r.max_position_error_m});
      if (kind == 1 && r.fitness[5]) pts.rows.push_back({x, *r.fitness[5]});
    }
    if (pts.rows.empty()) pts.rows.push_back({NAN, NAN});
    f.blocks = {pts};
    f.body = "set title " + gp_quote(f.caption) + " noenhanced\nset xlabel 'cell (cells.csv)'\n" +
             std::string(kind == 0 ? "set logscale y\nset ylabel 'max position error [m]'\n" : "set ylabel 'average fitness [%]'\n") +
             "set key off\nset grid\nplot data index 0 using 1:2 with points pt 7 ps 0.6 lc rgb '#2166ac'\n";
    figs.push_back(std::move(f));
  }
  return figs;
}

// What campaign.md says of the rows as a whole.
struct RowSummary {
  long ok = 0, succ = 0;
  double ref_worst = -1;
  long ref_cell = -1, ref_count = 0;
  std::set<std::string> integrators;
};

RowSummary summarise_rows(const std::vector<RunRow>& rows) {
  RowSummary x;
  for (const RunRow& r : rows) {
    x.ok += r.status == "ok";
    x.succ += r.success;
    x.integrators.insert(r.integrator);
    if (r.reference_diff_m) {
      ++x.ref_count;
      if (*r.reference_diff_m > x.ref_worst) {
        x.ref_worst = *r.reference_diff_m;
        x.ref_cell = r.cell;
      }
    }
  }
  return x;
}

// What the cells' verdicts against the target add up to (cells.json, campaign.md).
struct TargetTotals {
  long meets = 0, violates = 0, undecided = 0;
  long runs_used = 0, runs_saved = 0, runs_ignored = 0;
};

TargetTotals target_totals(const std::vector<CellStats>& cells) {
  TargetTotals t;
  for (const CellStats& s : cells) {
    t.meets += s.target.verdict == Verdict::meets;
    t.violates += s.target.verdict == Verdict::violates;
    t.undecided += s.target.verdict == Verdict::undecided;
    t.runs_used += s.runs;
    t.runs_saved += s.runs_saved;
    t.runs_ignored += s.runs_ignored;
  }
  return t;
}

bool sequential(const Campaign& c) {
  return c.success.max_failure_probability && c.success.sequential != SequentialRule::off;
}

// The title, the completeness and the axes.
std::string md_head(const Campaign& c, std::size_t recorded, bool complete) {
  std::string m = "# Campaign `" + c.name + "`\n\n";
  m += complete ? "Complete: " : "**Incomplete**: ";
  m += std::to_string(recorded) + " of " + (sequential(c) ? "at most " : "") + std::to_string(c.run_count()) +
       " runs recorded (" + std::to_string(c.cell_count()) + " cells x " + std::to_string(c.samples) + " samples" +
       (sequential(c) ? std::string(", each cell stopped at its sequential rule's decision") : std::string()) +
       "), seed " + std::to_string(c.seed) + ". Written by vtolverify " + kVersion + ".\n\n";
  m += "## Axes\n\n| axis | values |\n|---|---|\n";
  for (const Axis& a : c.axes) {
    std::string v;
    for (const std::string& l : a.labels) v += (v.empty() ? "" : ", ") + l;
    m += "| " + a.name + " | " + v + " |\n";
  }
  return m;
}

// The integrators that produced the rows, and the CVODE reference runs.
std::string md_integrators(const Campaign& c, const RowSummary& x) {
  std::string m = "\n## Integrators\n\n";
  std::string ints;
  for (const std::string& i : x.integrators) ints += (ints.empty() ? "" : ", ") + i;
  m += "Rows were produced by: " + ints + " (column `integrator` of runs.csv). ";
  if (c.base.sim.integrator == IntegratorKind::arkode || c.integrator == IntegratorKind::arkode) {
    m += "ARKODE ERKStep: table " + c.base.arkode.table + ", " +
         (c.base.arkode.adaptive ? "adaptive" : std::to_string(c.base.arkode.steps) + " fixed step(s) per interval") + ". ";
  }
  if (x.ref_count > 0) {
    m += "The first run of each hybrid cell was re-run with CVODE (rtol " + format_double(c.base.solver.rtol) + ", atol " +
         format_double(c.base.solver.atol) + "): " + std::to_string(x.ref_count) +
         " reference runs; largest position difference " + fmt(x.ref_worst, "%.3g") + " m (cell " + std::to_string(x.ref_cell) +
         "; a large value in a cell whose loops are unstable under ZOH measures the flight's sensitivity, not the "
         "integrator's error).\n";
  } else {
    m += "No CVODE reference runs were made (reference_check off, CVODE itself, or Euler cells only).\n";
  }
  return m;
}

// The target on P(failure), its rule and what the verdicts add up to ("" without one).
std::string md_target(const Campaign& c, const std::vector<CellStats>& cells) {
  if (!c.success.max_failure_probability) return "";
  const TargetTotals t = target_totals(cells);
  const TargetTest test = target_test(c.success, c.samples);
  const double alpha = test.alpha;
  std::string m = "Target: P(failure) <= " + format_double(test.target) + " at confidence " +
                  format_double(c.success.confidence) + " (a failure: a run that did not succeed). ";
  if (test.rule == SequentialRule::off) {
    m += "Verdict on every recorded run: `meets` when the one-sided Clopper–Pearson upper bound at alpha = " +
         fmt(alpha, "%.4g") + " is <= the target, `violates` when the lower bound is above it. ";
  } else if (test.rule == SequentialRule::exact) {
    std::string looks;
    for (long n : test.looks) looks += (looks.empty() ? "" : ", ") + std::to_string(n);
    m += "Sequential rule `exact`: the Clopper–Pearson bounds at looks n = " + looks + " (in sample order), each at alpha / " +
         std::to_string(test.looks.size()) + " = " + fmt(test.look_alpha, "%.4g") +
         " (Bonferroni), the cell stopping at its first decision. ";
  } else {
    m += "Sequential rule `sprt`: Wald's test of p0 = " + format_double(test.p0) + " against p1 = " + format_double(test.p1) +
         " with alpha = beta = " + fmt(alpha, "%.4g") + " after every run in sample order (ln A = " +
         fmt(test.log_a, "%.4g") + ", ln B = " + fmt(test.log_b, "%.4g") + "), the cell stopping at its first decision. ";
  }
  m += "Cells: " + std::to_string(t.meets) + " meet, " + std::to_string(t.violates) + " violate, " +
       std::to_string(t.undecided) + " undecided; " + std::to_string(t.runs_used) + " runs used";
  if (test.rule != SequentialRule::off) {
    m += ", " + std::to_string(t.runs_saved) + " runs saved by stopping early";
    if (t.runs_ignored > 0) m += ", " + std::to_string(t.runs_ignored) + " recorded runs past a decision or a gap ignored";
  }
  return m + ".\n\n";
}

// A cell's verdict in the table: "meets at N runs".
std::string md_verdict(const CellVerdict& v) {
  std::string s = std::string(to_string(v.verdict)) + " at " + std::to_string(v.runs) + " runs";
  if (v.upper) s += " (" + fmt(*v.lower, "%.3g") + " <= p <= " + fmt(*v.upper, "%.3g") + ")";
  return s;
}

// The success criteria, the counts, and a table of the cells (the first 300).
std::string md_results(const Campaign& c, const RowSummary& x, const std::vector<CellStats>& cells) {
  std::string m = "\n## Results\n\nSuccess: the flight completes and its maximum position error is at most " +
                  format_double(c.success.max_position_error) + " m" +
                  (c.success.require_band ? " and every channel stays in its band" : "") +
                  (c.success.max_torque_nyquist_share < 1.0
                       ? ", and no torque has more than " + format_double(c.success.max_torque_nyquist_share) +
                             " of its power in [0.8, 1] f_Nyquist (chattering)"
                       : std::string()) +
                  ". " + std::to_string(x.ok) + " runs recorded completed, " + std::to_string(x.succ) + " succeeded.\n\n";
  m += md_target(c, cells);
  const bool target = c.success.max_failure_probability.has_value();
  m += "| cell |";
  const std::vector<int> vary = c.varying_axes();
  for (int a : vary) m += " " + std::string(kCampaignAxes[a]) + " |";
  m += " runs | success (95 % Wilson) | exact " + format_double(100.0 * c.success.confidence) + " % (Clopper–Pearson) |" +
       (target ? " P(failure) <= " + format_double(*c.success.max_failure_probability) + " |" : std::string()) +
       " fitness p50 [%] | max pos. error p95 [m] | worst run (seed) | band held | gains admissible | ZOH radius |\n|---|";
  for (std::size_t i = 0; i < vary.size(); ++i) m += "---|";
  m += std::string(target ? "---|" : "") + "---|---|---|---|---|---|---|---|---|\n";
  std::size_t shown = 0;
  for (const CellStats& s : cells) {
    if (++shown > 300) {
      m += "\n(" + std::to_string(cells.size() - 300) + " more cells in cells.csv)\n";
      break;
    }
    m += "| " + std::to_string(s.cell) + " |";
    for (int a : vary) m += " " + s.axis[a] + " |";
    m += " " + std::to_string(s.runs) + " | " + fmt(s.success_rate, "%.2f") + " (" + fmt(s.success_lo, "%.2f") + "–" +
         fmt(s.success_hi, "%.2f") + ") | " + fmt(s.success_cp_lo, "%.3f") + "–" + fmt(s.success_cp_hi, "%.3f") + " | " +
         (target ? md_verdict(s.target) + " | " : std::string()) + fmt(s.fitness_p50, "%.2f") + " | " +
         fmt(s.error_p95, "%.3g") + " | " +
         (s.worst_run >= 0 ? std::to_string(s.worst_run) + " " + s.worst_status + " (" + std::to_string(s.worst_seed) + ")"
                           : std::string("–")) +
         " | " + fmt(s.band_hold_rate, "%.2f") + " | " + (s.gains_admissible ? "yes" : "no") + " | " +
         (s.zoh_radius_status.empty() ? fmt(s.zoh_radius_max, "%.3f") : std::string("n/a")) + " |\n";
  }
  std::vector<std::string> reasons;  // why a cell's radius is n/a, each reason once
  for (const CellStats& s : cells) {
    if (!s.zoh_radius_status.empty() && std::find(reasons.begin(), reasons.end(), s.zoh_radius_status) == reasons.end()) {
      reasons.push_back(s.zoh_radius_status);
    }
  }
  for (const std::string& r : reasons) m += "\nZOH radius n/a: " + r + ".\n";
  m += "\nReplay any run exactly: `vtolverify simulate --replay DIR --run RUN --out OUT`.\n";
  return m;
}

// What was not drawn and why: the figures off (--no-figures), and the heat maps left out.
struct FiguresNotDrawn {
  std::string off;  // why no figure was drawn at all ("" when they were)
  std::vector<std::string> skipped_heat_maps;
};

// The figures drawn, those missing with the reason, and those not drawn.
std::string md_figures(const std::vector<FigureResult>& figs, const FiguresNotDrawn& not_drawn) {
  std::string m;
  if (!not_drawn.off.empty()) m += "\n## Figures\n\nNone drawn: " + not_drawn.off + ".\n";
  if (!not_drawn.skipped_heat_maps.empty()) {
    m += "\n## Heat maps not drawn\n\nA heat map needs at least " + std::to_string(kHeatMinPixels) +
         " cells (fewer say no more than the cells table above); not drawn over: ";
    for (std::size_t i = 0; i < not_drawn.skipped_heat_maps.size(); ++i) m += (i ? ", " : "") + not_drawn.skipped_heat_maps[i];
    m += ".\n";
  }
  if (!figs.empty()) {
    m += "\n## Figures\n\n";
    for (const FigureResult& f : figs) {
      if (f.ok) {
        m += "![" + f.caption + "](figures/" + f.name + ".png)\n\n" + f.caption + "\n\n";
      } else {
        m += "- **missing** `figures/" + f.name + ".png` (" + f.caption + "): " + f.error + "\n";
      }
    }
  }
  return m;
}

// `rows`: the runs the cells use; `recorded`: every row of runs.csv.
std::string campaign_md(const Campaign& c, const std::vector<RunRow>& rows, std::size_t recorded,
                        const std::vector<CellStats>& cells, bool complete, const std::vector<FigureResult>& figs,
                        const FiguresNotDrawn& not_drawn) {
  const RowSummary x = summarise_rows(rows);
  return md_head(c, recorded, complete) + md_integrators(c, x) + md_results(c, x, cells) + md_figures(figs, not_drawn);
}

// The rows of this campaign in run order, the first row of each run index.
std::vector<RunRow> recorded_rows(const Campaign& c, std::vector<RunRow> all) {
  std::map<long, RunRow> by_run;  // the first row of each run index counts
  for (RunRow& r : all) {
    if (r.run >= 0 && r.run < c.run_count()) by_run.emplace(r.run, std::move(r));
  }
  std::vector<RunRow> rows;
  rows.reserve(by_run.size());
  for (auto& [k, r] : by_run) rows.push_back(std::move(r));
  return rows;
}

// The target's rule and what its verdicts add up to (null without a target).
nlohmann::json target_summary_json(const Campaign& c, const std::vector<CellStats>& cells) {
  if (!c.success.max_failure_probability) return nullptr;
  const TargetTest t = target_test(c.success, c.samples);
  const TargetTotals n = target_totals(cells);
  nlohmann::json j = {{"max_failure_probability", t.target},
                      {"confidence", c.success.confidence},
                      {"alpha", t.alpha},
                      {"sequential", to_string(t.rule)},
                      {"verdicts", {{"meets", n.meets}, {"violates", n.violates}, {"undecided", n.undecided}}},
                      {"runs_used", n.runs_used},
                      {"runs_saved", n.runs_saved},
                      {"runs_ignored", n.runs_ignored}};
  if (t.rule == SequentialRule::exact) j["exact"] = {{"looks", t.looks}, {"look_alpha", t.look_alpha}};
  if (t.rule == SequentialRule::sprt) {
    j["sprt"] = {{"p0", t.p0}, {"p1", t.p1}, {"alpha", t.alpha}, {"beta", t.alpha}, {"log_A", t.log_a}, {"log_B", t.log_b}};
  }
  return j;
}

nlohmann::json cells_json(const Campaign& c, const std::vector<CellStats>& cells, bool complete, std::size_t recorded) {
  nlohmann::json j;
  j["campaign"] = c.name;
  j["complete"] = complete;
  j["runs_recorded"] = recorded;
  j["runs_total"] = c.run_count();
  j["seed"] = c.seed;
  j["samples_per_cell"] = c.samples;
  nlohmann::json axes;
  for (const Axis& a : c.axes) axes[a.name] = a.labels;
  j["axes"] = axes;
  j["integrator"] = to_string(c.integrator);
  j["arkode"] = {{"table", c.base.arkode.table}, {"steps", c.base.arkode.steps}, {"adaptive", c.base.arkode.adaptive}};
  j["reference_check"] = {{"enabled", c.reference_check}, {"integrator", "cvode"},
                          {"rtol", c.base.solver.rtol}, {"atol", c.base.solver.atol}};
  j["success_criteria"] = {{"max_position_error_m", c.success.max_position_error},
                           {"require_band", c.success.require_band},
                           {"max_torque_nyquist_share", c.success.max_torque_nyquist_share},
                           {"max_failure_probability", jnum(c.success.max_failure_probability)},
                           {"confidence", c.success.confidence},
                           {"sequential", to_string(c.success.sequential)}};
  j["target"] = target_summary_json(c, cells);
  j["cells"] = nlohmann::json::array();
  for (const CellStats& s : cells) j["cells"].push_back(cell_json(s));
  j["program"] = {{"name", "vtolverify"}, {"version", kVersion}};
  return j;
}

// Renders the heat maps and distributions into DIR/figures; a figure not drawn (gnuplot
// missing or failing, or an interruption) is named in `missing`.
std::vector<FigureResult> draw_figures(const Campaign& c, const fs::path& dir, const std::vector<RunRow>& rows,
                                       const std::vector<CellStats>& cells, std::vector<std::string>& missing,
                                       std::vector<std::string>& skipped) {
  std::vector<FigureResult> results;
  const fs::path fdir = dir / "figures";
  std::error_code ec;
  fs::create_directories(fdir, ec);
  const std::string gnuplot = find_gnuplot();
  std::vector<Figure> figs = heat_maps(c, rows, cells, skipped);
  for (Figure& f : distributions(c, rows)) figs.push_back(std::move(f));
  for (const Figure& f : figs) {
    if (stop_requested()) {  // interrupted while drawing: the rest are named as not drawn
      missing.push_back(f.name + ": not drawn: interrupted");
      results.push_back(FigureResult{f.section, f.name, f.caption, false, "not drawn: interrupted", f.width, f.height});
      continue;
    }
    FigureResult r = render_figure(f, fdir, gnuplot);
    if (!r.ok) missing.push_back(f.name + ": " + r.error);
    results.push_back(std::move(r));
  }
  return results;
}


// The rows the cells' statistics use: with a sequential rule, each cell's samples before
// its decision (or its first missing sample); otherwise all.
std::vector<RunRow> rows_used(const Campaign& c, const std::vector<RunRow>& rows, const std::vector<CellStats>& cells) {
  if (!sequential(c)) return rows;
  std::vector<RunRow> used;
  for (const RunRow& r : rows) {
    if (r.sample < cells[static_cast<std::size_t>(r.cell)].target.runs) used.push_back(r);
  }
  return used;
}

}  // namespace

CampaignOutcome finish_campaign(const Campaign& c, const fs::path& dir, bool figures) {
  const std::vector<RunRow> recorded = recorded_rows(c, read_runs(dir / "runs.csv"));
  const std::vector<CellStats> cells = aggregate(c, recorded);
  const std::vector<RunRow> rows = rows_used(c, recorded, cells);

  CampaignOutcome out;
  out.total = c.run_count();
  // Complete: every cell has all its samples, or (sequential) its decision.
  out.complete = std::all_of(cells.begin(), cells.end(), [](const CellStats& s) { return s.settled; });
  write_file_atomic(dir / "cells.csv", cells_csv(cells));
  write_file_atomic(dir / "cells.json", cells_json(c, cells, out.complete, recorded.size()).dump(2) + "\n");

  std::vector<FigureResult> results;
  FiguresNotDrawn not_drawn;
  if (!figures) {
    not_drawn.off = out.complete ? "the campaign ran with --no-figures" : "the campaign is incomplete";
  } else if (rows.empty()) {
    not_drawn.off = "no run is recorded";
  }
  if (figures && !rows.empty()) results = draw_figures(c, dir, rows, cells, out.missing_figures, not_drawn.skipped_heat_maps);
  out.figures = static_cast<long>(results.size());
  write_file_atomic(dir / "campaign.md", campaign_md(c, rows, recorded.size(), cells, out.complete, results, not_drawn));
  return out;
}

}  // namespace vtol

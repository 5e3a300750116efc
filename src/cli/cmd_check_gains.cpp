#include "cli/common.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

#include "vtolverify/analysis/linear/admissibility.hpp"
#include "vtolverify/io/files.hpp"

namespace vtol::cli {

namespace {

struct CheckGainsArgs {
  std::string json, sweep;
  std::string k1_sign = "proof";  // which reading of the k_z1 sign condition counts (errata E10)
  bool max_ts = false;
};

// What counts toward the exit status is counted_by_check_gains (analysis/linear/admissibility.hpp),
// the campaign's gains_admissible: the flown law's conditions on the ZOH model, whole loop.
struct Counting {
  ControllerType law;
  K1Reading k1;
  bool counts(const Condition& c) const { return counted_by_check_gains(c, law, k1); }
};

// The result column: counted (pass | FAIL); not bearing on the flown law (n/a); shown only
// (information, or another model's or reading's condition).
std::string status_of(const Condition& c, const Counting& k) {
  if (!bears_on(c.laws, k.law)) return "n/a (" + c.laws + " only)";
  if (k.counts(c)) return c.pass ? "pass" : "FAIL";
  return std::string(c.pass ? "pass" : "fail") + (c.informational ? " (info)" : " (not counted)");
}

// "all counted conditions hold", or "FAIL: " and the failing counted conditions.
std::string verdict_of(const std::vector<Condition>& conds, const Counting& k) {
  std::string failing;
  for (const Condition& c : conds) {
    if (k.counts(c) && !c.pass) failing += (failing.empty() ? "" : ", ") + c.channel + "." + c.id;
  }
  return failing.empty() ? "all counted conditions hold" : "FAIL: " + failing;
}

// A radius within 1e-5 of 1 needs ten digits to show on which side of 1 it lies.
std::string fmt_value(const Condition& c, double v) {
  if (c.id.find("spectral_radius") == std::string::npos || std::abs(c.value - 1.0) > 1e-5) return fmt_num(v);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// The table, then the notes that carry a number or a warning: the cascade's decay rates,
// radii equal to 1 within rounding, and every failing condition's meaning (of the law flown).
void print_conditions(const std::vector<Condition>& conds, const Counting& k) {
  std::printf("%-6s %-29s %-27s %5s %13s %3s %13s %13s  %-18s %s\n", "chan", "condition", "reference", "laws", "value",
              "", "limit", "margin", "result", "printed (erratum)");
  for (const Condition& c : conds) {
    const std::string printed = c.printed.empty() ? "" : "printed: " + c.printed + " (" + c.erratum + ")";
    char row[512];
    std::snprintf(row, sizeof row, "%-6s %-29s %-27s %5s %13s %3s %13s %13s  %-18s %s", c.channel.c_str(),
                  c.id.c_str(), c.reference.c_str(), c.laws.c_str(), fmt_value(c, c.value).c_str(), c.relation.c_str(),
                  c.limit ? fmt_num(*c.limit).c_str() : "undefined", c.limit ? fmt_num(c.margin).c_str() : "-",
                  status_of(c, k).c_str(), printed.c_str());
    const std::string line = row;
    std::printf("%s\n", line.substr(0, line.find_last_not_of(' ') + 1).c_str());
  }
  std::printf("\nlaws: the law a condition bears on (sgn: DTSMC (35), (63)-(65); tanh: DTQSMC (33), (57)-(59); "
              "errata E24); this scenario flies %s\n",
              k.law == ControllerType::dtsmc ? "sgn (dtsmc)" : "tanh (dtqsmc)");
  std::printf("counted: the conditions of the flown law on the zero-order-hold model, the ZOH cascade included, "
              "k_z1 %s (errata E10); the Euler model's radii, t_s lambda <= 1 and the other k_z1 reading are shown, "
              "not counted\n",
              k.k1 == K1Reading::proof ? "< 1 as in the proof of Theorem 1" : "< -1 as printed in Theorem 1");
  for (const Condition& c : conds) {
    const bool show = bears_on(c.laws, k.law) && (c.id.rfind("cascade_", 0) == 0 ||
                                                  c.note.find("marginal") != std::string::npos ||
                                                  (!c.pass && !c.note.empty()));
    if (show) std::printf("  %s.%s: %s\n", c.channel.c_str(), c.id.c_str(), c.note.c_str());
  }
}

nlohmann::json conditions_json(const std::vector<Condition>& conds, const Counting& k) {
  nlohmann::json arr = nlohmann::json::array();
  for (const Condition& c : conds) {
    nlohmann::json j = to_json(c);
    j["counts_for_exit_status"] = k.counts(c);
    j["applies"] = bears_on(c.laws, k.law);
    j["result"] = status_of(c, k);
    arr.push_back(j);
  }
  return arr;
}

nlohmann::json matrix_json(const Eigen::MatrixXd& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < M.cols(); ++j) row.push_back(M(i, j));
    rows.push_back(row);
  }
  return rows;
}

// Per sliding channel the linearised sampled-data loop (analysis/linear/admissibility.hpp): the
// open loop (A, B) discretised by ZOH and by Euler, the law's w = K x and the closed loops
// A + B K, for comparison with c2d (MATLAB) or control.c2d (python-control).
nlohmann::json sampled_data_json(const Scenario& s) {
  const double t_s = s.sim.t_s;
  const DesignModel dm = s.controller.design_model;
  const Gains& G = s.controller.gains;
  const DiscretePlant eu = discretise_double_integrator(t_s, LoopModel::euler);
  const DiscretePlant zo = discretise_double_integrator(t_s, LoopModel::zoh);
  nlohmann::json ch = nlohmann::json::object();
  for (int c = 0; c < kChannelCount; ++c) {
    const double k1 = G.k1[c], k2 = G.k2[c], lam = G.lambda[c];
    const bool z = c == kChZ;
    ch[kChannelNames[c]] = {
        {"state", z ? nlohmann::json{"e_z (m)", "e_z_dot (m/s)"} : nlohmann::json{"e (rad)", "e_dot (rad/s)"}},
        {"input", z ? "w: error acceleration (m/s^2), held over each sample" : "w: error acceleration (rad/s^2), held over each sample"},
        {"K", matrix_json(sliding_feedback(k1, k2, lam, t_s, dm))},
        {"euler", {{"A", matrix_json(eu.A)}, {"B", matrix_json(eu.B)},
                   {"closed_loop", matrix_json(euler_closed_loop(k1, k2, lam, t_s, dm))}}},
        {"zoh", {{"A", matrix_json(zo.A)}, {"B", matrix_json(zo.B)},
                 {"closed_loop", matrix_json(zoh_closed_loop(k1, k2, lam, t_s, dm))}}}};
  }
  return {{"ts", t_s}, {"design_model", to_string(dm)},
          {"plant", "double integrator x = (e, e_dot), x_dot = [[0, 1], [0, 0]] x + [0, 1]^T w"},
          {"model", "x(k+1) = A x(k) + B w(k), w(k) = K x(k), closed_loop = A + B K (linearised about S = 0, "
                    "tanh S ~ S, disturbance and drift cancelled; the measured-velocity law, delay 0)"},
          {"channels", ch}};
}

// --sweep-ts MIN:MAX:COUNT, COUNT >= 2 points evenly spaced.
std::vector<double> parse_sweep(const std::string& spec) {
  const auto a = spec.find(':'), b = spec.rfind(':');
  auto bad = [&] { return ScenarioError("--sweep-ts: expected MIN:MAX:COUNT with 0 < MIN < MAX and COUNT >= 2, got '" + spec + "'"); };
  if (a == std::string::npos || a == b) throw bad();
  double lo = 0, hi = 0;
  long n = 0;
  try {
    std::size_t u1 = 0, u2 = 0, u3 = 0;
    const std::string s1 = spec.substr(0, a), s2 = spec.substr(a + 1, b - a - 1), s3 = spec.substr(b + 1);
    lo = std::stod(s1, &u1);
    hi = std::stod(s2, &u2);
    n = std::stol(s3, &u3);
    if (u1 != s1.size() || u2 != s2.size() || u3 != s3.size()) throw bad();
  } catch (const std::logic_error&) {
    throw bad();
  }
  if (!(lo > 0 && hi > lo && n >= 2 && n <= 100000 && std::isfinite(hi))) throw bad();
  std::vector<double> grid(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) grid[static_cast<std::size_t>(i)] = lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n - 1);
  return grid;
}

// The end of the admissible interval that starts at kMaxTsSearch.t_min, per channel, for the law
// derived on `dm`, on the ZOH model; "none" when kMaxTsSearch.t_min is not admissible.
nlohmann::json max_ts_of(const Scenario& base, DesignModel dm) {
  Scenario s = base;
  s.controller.design_model = dm;
  nlohmann::json out = nlohmann::json::object();
  // Per sliding channel, and "all": every counted condition at once, the x/y cascade included.
  const TsSearch& g = kMaxTsSearch;
  for (const TsAdmissibility& a : admissible_ts(s, LoopModel::zoh, g.t_min, g.t_max, g.step, g.tol,
                                                AdmissibilityScope::whole_loop)) {
    const bool none = a.admissible.empty() || a.admissible.front().lo > g.t_min;
    const bool open_end = !none && a.admissible.front().hi >= g.t_max;
    out[a.channel] = {{"largest_ts", none ? nlohmann::json(nullptr) : nlohmann::json(a.admissible.front().hi)},
                      {"result", none ? "none" : (open_end ? "at_least_t_max" : "edge")},
                      {"first_failing", a.first_failing}};
  }
  return out;
}

nlohmann::json print_max_ts(const Scenario& s) {
  const nlohmann::json eu = max_ts_of(s, DesignModel::euler), zo = max_ts_of(s, DesignModel::zoh);
  std::printf("\nLargest t_s up to which the gains stay admissible on the ZOH model, from %g s, searched to %g s "
              "(grid %g s, edges to %g s):\n%-6s %-16s %-16s %s\n", kMaxTsSearch.t_min, kMaxTsSearch.t_max, kMaxTsSearch.step, kMaxTsSearch.tol, "chan",
              "euler design", "zoh design", "first failing (euler | zoh)");
  auto cell = [](const nlohmann::json& c) {
    const std::string r = c["result"];
    return r == "none" ? std::string("none") : r == "at_least_t_max" ? ">= " + fmt_num(kMaxTsSearch.t_max) : fmt_num(c["largest_ts"]);
  };
  for (const char* ch : {"z", "phi", "theta", "psi", "all"}) {
    std::printf("%-6s %-16s %-16s %s | %s\n", ch, cell(eu[ch]).c_str(), cell(zo[ch]).c_str(),
                eu[ch]["first_failing"].get<std::string>().c_str(), zo[ch]["first_failing"].get<std::string>().c_str());
  }
  std::printf("all: every counted condition at once, the outer x/y cascade included (whole loop). These are "
              "admissibility limits (linear stability and the gain conditions), not a band or saturation guarantee: "
              "`certify` proves those.\n");
  return {{"t_min", kMaxTsSearch.t_min}, {"t_max", kMaxTsSearch.t_max}, {"step", kMaxTsSearch.step}, {"tol", kMaxTsSearch.tol}, {"model", "zoh"},
          {"euler", eu}, {"zoh", zo}};
}

struct SweepResult {
  std::size_t all_hold_to = 0;  // the number of grid points from MIN at which every counted condition holds
  std::string verdict;
  nlohmann::json json;
};

// --sweep-ts: per condition the largest grid t_s up to which it holds from MIN, and the
// range from MIN over which every counted condition holds, with what fails just beyond.
SweepResult sweep_ts(const Scenario& s, const std::vector<Condition>& conds, const std::vector<double>& grid,
                     const Counting& k) {
  // The conditions at every grid point (check_gains lists them in the same order for any t_s).
  std::vector<std::vector<Condition>> at(grid.size());
  for (std::size_t g = 0; g < grid.size(); ++g) {
    Scenario st = s;
    st.sim.t_s = grid[g];
    at[g] = check_gains(st);
  }
  std::printf("\nLargest t_s in [%g, %g] (%zu points) up to which each condition holds, from MIN:\n", grid.front(),
              grid.back(), grid.size());
  SweepResult r;
  r.json = nlohmann::json::array();
  for (std::size_t i = 0; i < conds.size(); ++i) {
    std::size_t n = 0;  // grid points from MIN at which condition i holds
    while (n < grid.size() && at[n][i].pass) ++n;
    const std::string cell = n == 0 ? "none" : n == grid.size() ? ">= " + fmt_num(grid.back()) : fmt_num(grid[n - 1]);
    std::printf("%-6s %-29s %-16s %s\n", conds[i].channel.c_str(), conds[i].id.c_str(), cell.c_str(),
                !bears_on(conds[i].laws, k.law) ? status_of(conds[i], k).c_str()
                                                : k.counts(conds[i]) ? "counted" : "not counted");
    r.json.push_back({{"channel", conds[i].channel}, {"id", conds[i].id},
                      {"largest_ts", n == 0 ? nlohmann::json(nullptr) : nlohmann::json(grid[n - 1])},
                      {"holds_over_sweep", n == grid.size()}, {"counts_for_exit_status", k.counts(conds[i])}});
  }
  while (r.all_hold_to < grid.size() && verdict_of(at[r.all_hold_to], k).rfind("FAIL", 0) != 0) ++r.all_hold_to;
  const std::string range = "[" + fmt_num(grid.front()) + ", ";
  if (r.all_hold_to == grid.size()) {
    r.verdict = "all counted conditions hold for t_s in " + range + fmt_num(grid.back()) + "] (the whole sweep)";
  } else {
    const std::string failing = verdict_of(at[r.all_hold_to], k).substr(6);  // after "FAIL: "
    r.verdict = r.all_hold_to == 0
                    ? "FAIL at t_s = MIN = " + fmt_num(grid.front()) + ": " + failing
                    : "all counted conditions hold for t_s in " + range + fmt_num(grid[r.all_hold_to - 1]) +
                          "]; first failing beyond, at t_s = " + fmt_num(grid[r.all_hold_to]) + ": " + failing;
  }
  return r;
}

int cmd_check_gains(const ScenarioArgs& a, const CheckGainsArgs& cg, const CLI::App& cmd) {
  KeyOrigins origins;
  Scenario s;
  std::vector<double> grid;
  try {
    s = resolve(a, cmd, origins);
    if (!cg.sweep.empty()) grid = parse_sweep(cg.sweep);
    if (cg.k1_sign != "theorem" && cg.k1_sign != "proof") {
      throw ScenarioError("--k1-sign: '" + cg.k1_sign + "' is not one of: theorem, proof");
    }
  } catch (const ScenarioError& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  const std::vector<Condition> conds = check_gains(s);
  if (dry_run()) return kExitOk;  // the conditions are computed (cheap), not printed
  if (s.controller.velocity_error == VelocityError::backward_difference) {
    std::printf("note: velocity_error = backward-difference adds a state to each loop; the spectral radii below "
                "are those of the measured-velocity law\n");
  }
  std::printf("vtolverify check-gains: gains=%s t_s=%g s, d = (%g, %g, %g, %g) from the disturbance model\n",
              s.gains_preset.c_str(), s.sim.t_s, s.disturbance.bounds()[0], s.disturbance.bounds()[1],
              s.disturbance.bounds()[2], s.disturbance.bounds()[3]);
  const Counting k{s.controller.type, cg.k1_sign == "theorem" ? K1Reading::theorem : K1Reading::proof};
  print_conditions(conds, k);
  const std::string base_verdict = verdict_of(conds, k);
  bool ok = base_verdict.rfind("FAIL", 0) != 0;
  nlohmann::json j = {{"gains", s.gains_preset}, {"ts", s.sim.t_s}, {"k1_sign", cg.k1_sign},
                      {"controller", to_string(k.law)}, {"all_pass", ok}, {"verdict", base_verdict},
                      {"conditions", conditions_json(conds, k)}, {"sampled_data", sampled_data_json(s)}};
  std::string final_verdict = base_verdict;
  if (!grid.empty()) {
    const SweepResult sw = sweep_ts(s, conds, grid, k);
    ok = sw.all_hold_to == grid.size();
    final_verdict = sw.verdict;
    j["sweep_ts"] = sw.json;
    j["sweep_all_pass"] = ok;
    j["sweep_verdict"] = sw.verdict;
    std::printf("\nat the scenario's t_s = %g s: %s\n", s.sim.t_s, base_verdict.c_str());
  }
  if (cg.max_ts) j["max_ts"] = print_max_ts(s);
  if (!cg.json.empty()) {
    try {
      write_file_atomic(cg.json, j.dump(2) + "\n");
    } catch (const std::exception& e) {
      std::cerr << "vtolverify: error: " << e.what() << "\n";
      return kExitWriteFailed;
    }
  }
  std::printf("\n%s\n", final_verdict.c_str());
  return ok ? kExitOk : kExitRunFailed;
}

}  // namespace

Subcommand add_check_gains(CLI::App& app) {
  struct Args {
    ScenarioArgs scenario;
    CheckGainsArgs cg;
  };
  auto a = std::make_shared<Args>();
  CLI::App* chk = app.add_subcommand("check-gains", "Evaluate the paper's gain conditions and the sampled-data spectral radii");
  add_scenario_options(chk, a->scenario);
  chk->footer(
      "Counted for the exit status: the conditions of the flown law (errata E24) on the zero-order-hold model, the "
      "ZOH cascade included, with the proof's k_z1 < 1 (errata E10) unless --k1-sign theorem: what a campaign's "
      "gains_admissible counts. Exit status: 0 when every counted condition holds at the scenario's t_s, or with "
      "--sweep-ts at every point of the sweep; 1 otherwise (the last line names the failing ones); 2 bad input; "
      "3 the JSON file cannot be written.");
  chk->add_option("--json", a->cg.json,
                  "Also write the conditions and, per channel, the sampled-data matrices (Euler and ZOH) as JSON to FILE");
  chk->add_option("--k1-sign", a->cg.k1_sign,
                  "Which k_z1 sign condition counts for the exit status: proof (k_z1 < 1, default; a stable design "
                  "can meet it) | theorem (k_z1 < -1, as printed in Theorem 1; no stable design meets it); both "
                  "are always shown (errata E10)");
  chk->add_flag("--max-ts", a->cg.max_ts, "Per channel and design model (euler, zoh): the largest t_s up to which the gains "
                                          "stay admissible on the ZOH model, searched in [" + fmt_num(kMaxTsSearch.t_min) + ", " +
                                          fmt_num(kMaxTsSearch.t_max) + "] s to " + fmt_num(kMaxTsSearch.tol) + " s");
  chk->add_option("--sweep-ts", a->cg.sweep, "MIN:MAX:COUNT: per condition, the largest grid t_s up to which it holds from MIN, and the range "
                  "[MIN, X] over which every counted condition holds; the exit status is then the sweep's");
  return {chk, [a, chk] { return cmd_check_gains(a->scenario, a->cg, *chk); }};
}

}  // namespace vtol::cli

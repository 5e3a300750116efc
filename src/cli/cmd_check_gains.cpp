#include "cli/common.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

#include "vtolverify/analysis/admissibility.hpp"
#include "vtolverify/io/files.hpp"

namespace vtol::cli {

namespace {

struct CheckGainsArgs {
  std::string json, sweep;
  std::string k1_sign = "theorem";  // which reading of the k_z1 sign condition counts (errata E10)
  bool max_ts = false;
};

// Whether a condition counts toward the exit status: not if it is information or bears only
// on the other law (errata E24); of the two readings of the k_z1 sign condition only the
// selected one does; the rest is shown as information.
bool counts(const Condition& c, const std::string& k1_sign, ControllerType law) {
  if (c.informational || !bears_on(c.laws, law)) return false;
  if (c.channel != "z") return true;
  if (c.id == "k1_theorem") return k1_sign == "theorem";
  if (c.id == "k1_proof") return k1_sign == "proof";
  return true;
}


// A radius within 1e-5 of 1 needs ten digits to show on which side of 1 it lies.
std::string fmt_value(const Condition& c, double v) {
  if (c.id.find("spectral_radius") == std::string::npos || std::abs(c.value - 1.0) > 1e-5) return fmt_num(v);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// The table, then the notes that carry a number or a warning: the cascade's decay rates,
// radii equal to 1 within rounding, and every failing condition's meaning.
void print_conditions(const std::vector<Condition>& conds, const std::string& k1_sign, ControllerType law) {
  std::printf("%-6s %-29s %-27s %5s %13s %3s %13s %13s  %s\n", "chan", "condition", "reference", "laws", "value",
              "", "limit", "margin", "result");
  for (const Condition& c : conds) {
    std::printf("%-6s %-29s %-27s %5s %13s %3s %13s %13s  %s\n", c.channel.c_str(), c.id.c_str(),
                c.reference.c_str(), c.laws.c_str(), fmt_value(c, c.value).c_str(), c.relation.c_str(),
                c.limit ? fmt_num(*c.limit).c_str() : "undefined",
                c.limit ? fmt_num(c.margin).c_str() : "-",
                !counts(c, k1_sign, law) ? (c.pass ? "pass (info)" : "fail (info)") : (c.pass ? "pass" : "FAIL"));
  }
  std::printf("\nlaws: the law a condition bears on (sgn: DTSMC (35), (63)-(65); tanh: DTQSMC (33), (57)-(59); "
              "errata E24); this scenario flies %s\n",
              law == ControllerType::dtsmc ? "sgn (dtsmc)" : "tanh (dtqsmc)");
  for (const Condition& c : conds) {
    const bool show = c.id.rfind("cascade_", 0) == 0 || c.note.find("marginal") != std::string::npos ||
                      (!c.pass && !c.note.empty());
    if (show) std::printf("  %s.%s: %s\n", c.channel.c_str(), c.id.c_str(), c.note.c_str());
  }
}

nlohmann::json conditions_json(const std::vector<Condition>& conds) {
  nlohmann::json arr = nlohmann::json::array();
  for (const Condition& c : conds) arr.push_back(to_json(c));
  return arr;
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

// --max-ts: the range searched, the grid's spacing and the edges' tolerance (s). From 10 us
// (below every t_s a flight computer runs) to 100 ms (beyond every admissible t_s of (84),
// (86): t_s lambda < 2 ends them by 40 ms); a grid step of 0.1 ms, edges bisected to 0.1 us.
constexpr double kMaxTsMin = 1e-5, kMaxTsMax = 0.1, kMaxTsStep = 1e-4, kMaxTsTol = 1e-7;

// The end of the admissible interval that starts at kMaxTsMin, per channel, for the law
// derived on `dm`, on the ZOH model; "none" when kMaxTsMin is not admissible.
nlohmann::json max_ts_of(const Scenario& base, DesignModel dm) {
  Scenario s = base;
  s.controller.design_model = dm;
  nlohmann::json out = nlohmann::json::object();
  for (const TsAdmissibility& a : admissible_ts(s, LoopModel::zoh, kMaxTsMin, kMaxTsMax, kMaxTsStep, kMaxTsTol)) {
    if (a.channel == "all") continue;
    const bool none = a.admissible.empty() || a.admissible.front().lo > kMaxTsMin;
    const bool open_end = !none && a.admissible.front().hi >= kMaxTsMax;
    out[a.channel] = {{"largest_ts", none ? nlohmann::json(nullptr) : nlohmann::json(a.admissible.front().hi)},
                      {"result", none ? "none" : (open_end ? "at_least_t_max" : "edge")},
                      {"first_failing", a.first_failing}};
  }
  return out;
}

nlohmann::json print_max_ts(const Scenario& s) {
  const nlohmann::json eu = max_ts_of(s, DesignModel::euler), zo = max_ts_of(s, DesignModel::zoh);
  std::printf("\nLargest t_s up to which the gains stay admissible on the ZOH model, from %g s, searched to %g s "
              "(grid %g s, edges to %g s):\n%-6s %-16s %-16s %s\n", kMaxTsMin, kMaxTsMax, kMaxTsStep, kMaxTsTol, "chan",
              "euler design", "zoh design", "first failing (euler | zoh)");
  auto cell = [](const nlohmann::json& c) {
    const std::string r = c["result"];
    return r == "none" ? std::string("none") : r == "at_least_t_max" ? ">= " + fmt_num(kMaxTsMax) : fmt_num(c["largest_ts"]);
  };
  for (const char* ch : kChannelNames) {
    std::printf("%-6s %-16s %-16s %s | %s\n", ch, cell(eu[ch]).c_str(), cell(zo[ch]).c_str(),
                eu[ch]["first_failing"].get<std::string>().c_str(), zo[ch]["first_failing"].get<std::string>().c_str());
  }
  return {{"t_min", kMaxTsMin}, {"t_max", kMaxTsMax}, {"step", kMaxTsStep}, {"tol", kMaxTsTol}, {"model", "zoh"},
          {"euler", eu}, {"zoh", zo}};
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
  const ControllerType law = s.controller.type;
  print_conditions(conds, cg.k1_sign, law);
  bool all = true;
  for (const Condition& c : conds) all = all && (c.pass || !counts(c, cg.k1_sign, law));
  nlohmann::json arr = conditions_json(conds);
  for (std::size_t i = 0; i < conds.size(); ++i) arr[i]["counts_for_exit_status"] = counts(conds[i], cg.k1_sign, law);
  nlohmann::json j = {{"gains", s.gains_preset}, {"ts", s.sim.t_s}, {"k1_sign", cg.k1_sign}, {"controller", to_string(law)},
                      {"all_pass", all}, {"conditions", arr}};
  if (!grid.empty()) {
    std::printf("\nLargest t_s in [%g, %g] (%zu points) up to which each condition holds:\n", grid.front(),
                grid.back(), grid.size());
    nlohmann::json sweep = nlohmann::json::array();
    for (std::size_t i = 0; i < conds.size(); ++i) {
      // Scanning up from MIN: the last t_s before the condition first fails.
      std::optional<double> best;
      for (double t : grid) {
        Scenario st = s;
        st.sim.t_s = t;
        if (!check_gains(st)[i].pass) break;
        best = t;
      }
      std::printf("%-6s %-29s %s\n", conds[i].channel.c_str(), conds[i].id.c_str(),
                  best ? fmt_num(*best).c_str() : "none");
      sweep.push_back({{"channel", conds[i].channel}, {"id", conds[i].id},
                       {"largest_ts", best ? nlohmann::json(*best) : nlohmann::json(nullptr)}});
    }
    j["sweep_ts"] = sweep;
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
  std::printf("\n%s\n", all ? "all conditions hold" : "some conditions FAIL");
  return all ? kExitOk : kExitRunFailed;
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
  chk->add_option("--json", a->cg.json, "Also write the conditions as JSON to FILE");
  chk->add_option("--k1-sign", a->cg.k1_sign,
                  "Which k_z1 sign condition counts for the exit status: theorem (k_z1 < -1, as printed) | "
                  "proof (k_z1 < 1); both are always shown (errata E10)");
  chk->add_flag("--max-ts", a->cg.max_ts, "Per channel and design model (euler, zoh): the largest t_s up to which the gains "
                                          "stay admissible on the ZOH model, searched in [1e-5, 0.1] s to 1e-7 s");
  chk->add_option("--sweep-ts", a->cg.sweep, "MIN:MAX:COUNT: per condition, the largest grid t_s up to which it holds from MIN");
  return {chk, [a, chk] { return cmd_check_gains(a->scenario, a->cg, *chk); }};
}

}  // namespace vtol::cli

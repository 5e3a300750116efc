#include "cli/common.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/studies/tune.hpp"
#include "vtolverify/rendering/tune_output.hpp"

namespace vtol::cli {

namespace {

struct TuneArgs {
  std::string out, objective = "band";
  bool free_lambda = false, no_certify = false, no_repair = false;
  int budget = 2000, figure_grid = 81;
  unsigned seed = 1;
};

// The search's options from the flags; throws ScenarioError on bad ones.
TuneRunOptions tune_options(const TuneArgs& ta) {
  TuneRunOptions o;
  o.search.objective = parse_choice<TuneObjective>("--objective", ta.objective,
                                                   {{"band", TuneObjective::band}, {"margin", TuneObjective::margin}});
  if (ta.budget < 1) throw ScenarioError("--budget: must be >= 1 evaluation per channel, got " + std::to_string(ta.budget));
  o.search.budget = ta.budget;
  if (ta.figure_grid < 2) throw ScenarioError("--figure-grid: must be >= 2 points per axis, got " + std::to_string(ta.figure_grid));
  o.figure_grid = ta.figure_grid;
  o.search.seed = ta.seed;
  o.search.free_lambda = ta.free_lambda;
  o.certify = !ta.no_certify;
  o.repair_saturation = !ta.no_repair;
  return o;
}

void print_tune(const TuneRun& run) {
  std::printf("%-6s %-9s %13s %13s %13s %13s\n", "chan", "feasible", "lambda", "k1", "k2", "objective");
  for (const ChannelTune& c : run.result.channels) {
    const Gains& g = run.result.tuned.controller.gains;
    const char* state = !c.searched ? "not run" : c.cut_short ? (c.feasible ? "yes (cut)" : "NO (cut)") : c.feasible ? "yes" : "NO";
    std::printf("%-6s %-9s %13s %13s %13s %13s\n", kChannelNames[c.channel], state,
                fmt_num(g.lambda[c.channel]).c_str(), fmt_num(g.k1[c.channel]).c_str(), fmt_num(g.k2[c.channel]).c_str(),
                c.feasible ? fmt_num(c.objective).c_str() : "-");
  }
  const Gains& g = run.result.tuned.controller.gains;
  for (const AxisTune& t : run.result.axes) {
    const bool x = t.axis == 0;
    const char* state = !t.searched ? "kept" : t.cut_short ? (t.feasible ? "yes (cut)" : "NO (cut)") : t.feasible ? "yes" : "NO";
    std::printf("%-6s %-9s %13s %13s %13s %13s\n", x ? "x" : "y", state, "-",
                fmt_num(x ? g.lambda_x1 : g.lambda_y1).c_str(), fmt_num(x ? g.lambda_x2 : g.lambda_y2).c_str(),
                t.feasible ? ("zeta " + fmt_num(t.damping)).c_str() : "-");
  }
  std::printf("requirements:");
  for (const RequirementCheck& r : run.requirements) {
    std::printf(" %s %s;", r.key.c_str(), !r.evaluated ? "not evaluated" : (r.met ? "met" : "NOT met"));
  }
  if (const RequirementCheck* b = binding_requirement(run.requirements)) {
    std::printf(" binding: %s%s%s", b->key.c_str(), b->loop.empty() ? "" : " ", b->loop.c_str());
  }
  std::printf("\n");
}

int cmd_tune(const ScenarioArgs& a, const TuneArgs& ta, const CLI::App& cmd) {
  KeyOrigins origins;
  Scenario s;
  TuneRunOptions o;
  TuneRun run;
  std::vector<FigureResult> figs;
  auto prepare = [&] {
    s = resolve(a, cmd, origins);
    o = tune_options(ta);
    return !dry_run();
  };
  if (const int rc = study_command(ta.out, kReportBytes, "tune", "the tuning", prepare, [&] { run = run_tune(s, o); },
                                   [&] { figs = write_tune(run, ta.out); });
      rc != kExitOk || dry_run()) {
    return rc;
  }
  print_tune(run);
  for (const FigureResult& f : figs) {
    if (!f.ok) std::fprintf(stderr, "vtolverify: figure %s is missing: %s\n", f.name.c_str(), f.error.c_str());
  }
  std::printf("wrote %s/tuned.toml, tune.md, tune.json and figures/ in %.1f s\n", ta.out.c_str(), run.seconds);
  for (const std::string& m : run.signoff_moves) std::printf("sign-off: %s\n", m.c_str());
  if (run.interrupted) {
    std::printf("interrupted: the search or the certificates were cut short (tune.md says INCOMPLETE)\n");
    return interrupted_exit_status(stop_signal());
  }
  for (const ChannelTune& c : run.result.channels) {
    if (!c.feasible) std::fprintf(stderr, "tune: no admissible gains for %s: %s\n", kChannelNames[c.channel], c.reason.c_str());
  }
  for (const AxisTune& t : run.result.axes) {
    if (t.searched && !t.feasible) {
      std::fprintf(stderr, "tune: no outer gains for %s meet the requirements: %s\n", t.axis == 0 ? "x" : "y", t.reason.c_str());
    }
  }
  return run.result.feasible ? kExitOk : kExitRunFailed;
}

}  // namespace

Subcommand add_tune(CLI::App& app) {
  struct Args {
    ScenarioArgs scenario;
    TuneArgs tune;
  };
  auto a = std::make_shared<Args>();
  CLI::App* tun = app.add_subcommand("tune", "Search per channel the gains (k1, k2[, lambda]) admissible on the ZOH model "
                                             "with the smallest certified linear-part band or the largest stability margin");
  add_scenario_options(tun, a->scenario);
  TuneArgs& tn = a->tune;
  tun->add_option("--out", tn.out, "Output directory")->required();
  tun->add_option("--objective", tn.objective, "band (smallest band on |S|, default) | margin (largest 1 - rho)");
  tun->add_flag("--free-lambda", tn.free_lambda, "Search lambda too, in [lambda / 2, min(2 lambda, 1.99 / t_s)]");
  tun->add_option("--budget", tn.budget, "Objective evaluations per channel (default 2000)");
  tun->add_option("--seed", tn.seed, "Seed of the search (default 1)");
  tun->add_flag("--no-certify", tn.no_certify, "Skip the certificates and the flight of the result");
  tun->add_flag("--no-repair", tn.no_repair,
                "Keep the searched gains where the certificate finds a torque or thrust that may saturate (default: slow that channel's reaching mode until it does not)");
  tun->add_option("--figure-grid", tn.figure_grid, "Points per axis of the admissible-region figures (default 81)");
  return {tun, [a, tun] { return cmd_tune(a->scenario, a->tune, *tun); }};
}

}  // namespace vtol::cli

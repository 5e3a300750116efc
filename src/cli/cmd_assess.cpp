#include "cli/common.hpp"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <thread>

#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/studies/assess.hpp"
#include "vtolverify/rendering/assess_output.hpp"

namespace vtol::cli {

namespace {

struct AssessArgs {
  std::string out;
  int jobs = 0, trials = 3, budget = 400, tune_budget = 1500;
  bool no_certify = false, no_tune = false, no_figures = false;
};

AssessOptions assess_options(const AssessArgs& aa) {
  if (aa.jobs < 0) throw ScenarioError("--jobs: must be >= 0 (0: all cores), got " + std::to_string(aa.jobs));
  if (aa.trials < 1 || aa.budget < 2) throw ScenarioError("--trials >= 1 and --budget >= 2 are needed");
  if (aa.tune_budget < 1) throw ScenarioError("--tune-budget: must be >= 1, got " + std::to_string(aa.tune_budget));
  AssessOptions o;
  o.certify = !aa.no_certify;
  o.falsifier_trials = aa.trials;
  o.falsifier_budget = aa.budget;
  o.threads = aa.jobs > 0 ? aa.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  o.tune = !aa.no_tune;
  o.tune_budget = aa.tune_budget;
  return o;
}

int cmd_assess(const ScenarioArgs& a, const AssessArgs& aa, const CLI::App& cmd) {
  KeyOrigins origins;
  Scenario s;
  AssessOptions o;
  Assessment as;
  std::vector<FigureResult> figs;
  auto prepare = [&] {
    s = resolve(a, cmd, origins);
    o = assess_options(aa);
    return !dry_run();
  };
  if (const int rc = study_command(aa.out, kReportBytes, "assess", "the assessment", prepare,
                                   [&] { as = run_assessment(s, o); },
                                   [&] { figs = write_assessment(as, aa.out, !aa.no_figures, replay_prefix(a, aa.out)); });
      rc != kExitOk || dry_run()) {
    return rc;
  }
  std::printf("vtolverify assess: t_s=%g s, hybrid flight %s, euler flight %s\n", s.sim.t_s,
              to_string(as.hybrid.traj.status), to_string(as.euler.traj.status));
  for (const ChannelAssessment& c : as.channels) {
    std::printf("%-6s %-19s %s\n", kChannelNames[c.channel], c.verdict.c_str(), c.reason.c_str());
  }
  for (const OuterAssessment& ax : as.outer) {
    std::printf("%-6s %-19s %s\n", (ax.axis + " (outer)").c_str(), ax.verdict.c_str(), ax.reason.c_str());
  }
  int missing = 0;
  for (const FigureResult& f : figs) {
    if (f.ok) continue;
    ++missing;
    std::fprintf(stderr, "vtolverify: figure %s is missing: %s\n", f.name.c_str(), f.error.c_str());
  }
  std::printf("wrote %s/assessment.md, assessment.html, assessment.json%s%s in %.1f s\n", aa.out.c_str(),
              as.tune && as.tune->result.feasible ? ", tuned.toml" : "",
              figs.empty() ? "" : " and figures/", as.seconds);
  if (as.interrupted) {
    std::printf("interrupted: the assessment is INCOMPLETE (assessment.md says so); run it again\n");
    return interrupted_exit_status(stop_signal());
  }
  if (any_unsafe(as)) return kExitRunFailed;
  return missing ? kExitFiguresMissing : kExitOk;
}

}  // namespace

Subcommand add_assess(CLI::App& app) {
  struct Args {
    ScenarioArgs scenario;
    AssessArgs assess;
  };
  auto a = std::make_shared<Args>();
  CLI::App* as = app.add_subcommand("assess", "One page for your own vehicle and gains: admissibility on each model, the "
                                              "largest t_s, a flight on each plant against the band, the certified band, "
                                              "a recommended repair, and a verdict per channel");
  add_scenario_options(as, a->scenario);
  AssessArgs& o = a->assess;
  as->add_option("--out", o.out, "Output directory")->required();
  as->add_option("--jobs", o.jobs, "Threads for the falsifier's trials (default 0: all cores)");
  as->add_option("--trials", o.trials, "Falsifier trials (default 3; certify's protocol: 10)");
  as->add_option("--budget", o.budget, "Simulations per falsifier trial (default 400; certify's protocol: 1500)");
  as->add_option("--tune-budget", o.tune_budget, "Objective evaluations per channel of the repair's search (default 1500)");
  as->add_flag("--no-certify", o.no_certify, "Skip the certificates and the falsifier");
  as->add_flag("--no-tune", o.no_tune, "Skip the repair's gain search");
  as->add_flag("--no-figures", o.no_figures, "Skip the figures");
  return {as, [a, as] { return cmd_assess(a->scenario, a->assess, *as); }};
}

}  // namespace vtol::cli

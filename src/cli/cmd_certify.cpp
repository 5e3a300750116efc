#include "cli/common.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include "vtolverify/io/files.hpp"
#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/analysis/proofs/certificate.hpp"
#include "vtolverify/studies/certify.hpp"
#include "vtolverify/rendering/certify_output.hpp"

namespace vtol::cli {

namespace {

struct CertifyArgs {
  std::string out, channels = "z,phi,theta,psi";
  int jobs = 0, trials = 10, budget = 1500, window = 48;
  int phases = 200;
  std::string initial_box;  // "x=0.01,theta=0.02": half-widths in SI units
  bool no_falsify = false;
  int horizon_budget = 0;   // the horizon falsifier's simulations per trial (0: not run)
  std::string horizon_objective = "certificate";
};

// "x=0.01,theta=0.02" (m, m/s, rad, rad/s) as an InitialBox; ScenarioError naming the item.
InitialBox parse_initial_box(const std::string& text) {
  InitialBox b;
  std::stringstream list(text);
  for (std::string item; std::getline(list, item, ',');) {
    const std::size_t eq = item.find('=');
    const std::string key = item.substr(0, eq);
    const auto* k = std::find_if(kInitialBoxFields.begin(), kInitialBoxFields.end(),
                                 [&](const InitialBoxField& f) { return key == f.name; });
    if (eq == std::string::npos || k == kInitialBoxFields.end()) {
      throw ScenarioError("--initial-box: '" + item + "' is not KEY=HALF_WIDTH with KEY one of x, y, z, x_dot, y_dot, "
                          "z_dot, phi, theta, psi, phi_dot, theta_dot, psi_dot");
    }
    const std::string value = item.substr(eq + 1);
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0') throw ScenarioError("--initial-box: '" + value + "' for " + key + " is not a number");
    b.*(k->width) = v;
  }
  try {
    validate(b);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(std::string("--initial-box: ") + e.what());
  }
  return b;
}

int cmd_certify(const ScenarioArgs& a, const CertifyArgs& ca, const CLI::App& cmd) {
  KeyOrigins origins;
  Scenario s;
  CertifyRunOptions o;
  CertifyRun run;
  auto prepare = [&] {
    s = resolve(a, cmd, origins);
    if (ca.jobs < 0) throw ScenarioError("--jobs: must be >= 0 (0: all cores), got " + std::to_string(ca.jobs));
    o.channels.clear();
    std::stringstream list(ca.channels);
    for (std::string name; std::getline(list, name, ',');) {
      const int c = channel_index(name);
      if (c == kChannelCount) throw ScenarioError("--channels: '" + name + "' is not one of z, phi, theta, psi");
      o.channels.push_back(c);
    }
    if (o.channels.empty()) throw ScenarioError("--channels: no channel given");
    if (ca.trials < 1 || ca.budget < 2 || ca.window < 1) {
      throw ScenarioError("--trials >= 1, --budget >= 2 and --window >= 1 are needed");
    }
    if (ca.phases < 1) throw ScenarioError("--phases: must be >= 1, got " + std::to_string(ca.phases));
    if (ca.horizon_budget > 0 && ca.no_falsify) {
      throw ScenarioError("--horizon-budget: the horizon falsifier is a falsifier; not with --no-falsify");
    }
    if (ca.horizon_budget < 0) {
      throw ScenarioError("--horizon-budget: must be >= 0 (0: no horizon search), got " + std::to_string(ca.horizon_budget));
    }
    if (ca.horizon_objective != "certificate" && ca.horizon_objective != "outer") {
      throw ScenarioError("--horizon-objective: '" + ca.horizon_objective + "' is not one of certificate, outer");
    }
    o.horizon.objective =
        ca.horizon_objective == "outer" ? HorizonObjective::outer_excursion : HorizonObjective::certificate;
    o.horizon.budget = ca.horizon_budget;
    o.horizon.trials = ca.trials;
    o.horizon.threads = ca.jobs > 0 ? ca.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    if (const int pop = horizon_population(s, o.horizon); ca.horizon_budget > 0 && ca.horizon_budget < pop) {
      throw ScenarioError("--horizon-budget: at least " + std::to_string(pop) + " (one CMA-ES population), got " +
                          std::to_string(ca.horizon_budget));
    }
    if (!ca.initial_box.empty()) o.certificate.initial_box = parse_initial_box(ca.initial_box);
    if (!(s.sim.T > 0.0) || !std::isfinite(s.sim.T)) {
      throw ScenarioError("--T: the certificate's horizon must be a finite time > 0 s");
    }
    o.certificate.horizon = s.sim.T;  // the flight time: --T, or the scenario's
    o.certificate.phases = ca.phases;
    o.falsify = !ca.no_falsify;
    o.falsifier.trials = ca.trials;
    o.falsifier.budget = ca.budget;
    o.falsifier.window = ca.window;
    o.falsifier.threads = o.horizon.threads;
    return !dry_run();
  };
  if (const int rc = study_command(ca.out, kReportBytes, "certify", "the certificate", prepare,
                                   [&] { run = run_certify(s, o); },
                                   [&] { write_certify(run, ca.out, replay_prefix(a, ca.out)); });
      rc != kExitOk || dry_run()) {
    return rc;
  }
  std::printf("%-6s %-11s %-11s %-11s %-11s %-8s %s\n", "chan", "Euler band", "nominal", "witness", "certified",
              "cert/wit", "verdict");
  for (const ChannelVerdict& v : run.channels) {
    auto num = [](const std::optional<double>& x) { return x ? fmt_num(*x) : std::string("-"); };
    std::printf("%-6s %-11s %-11s %-11s %-11s %-8s %s\n", kChannelNames[v.channel], num(v.euler_band).c_str(),
                fmt_num(v.nominal_max).c_str(),
                num(v.falsifier ? std::optional<double>(v.falsifier->witness_band) : std::nullopt).c_str(),
                num(v.certificate.band).c_str(), num(v.tightness).c_str(), v.verdict.c_str());
    if (!v.certificate.band) std::printf("       undecided: %s\n", v.certificate.reason.c_str());
  }
  if (!run.horizon_skipped.empty()) std::printf("horizon falsifier not run: %s\n", run.horizon_skipped.c_str());
  if (run.horizon) {
    std::printf("horizon falsifier (%s): best %s of %s on CVODE (lower end %s), outer loop %s x nominal\n",
                to_string(run.horizon->objective), fmt_num(run.horizon->witness.ratio).c_str(),
                run.horizon->witness.bound.c_str(), fmt_num(run.horizon->witness_low).c_str(),
                fmt_num(run.horizon->outer_to_nominal).c_str());
  }
  std::printf("wrote %s/certify.md, certify.json and the witnesses in %.1f s\n", ca.out.c_str(), run.seconds);
  if (run.interrupted) {
    std::printf("interrupted: the falsifier's trials were cut short (certify.md says INCOMPLETE); run it again\n");
    return interrupted_exit_status(stop_signal());
  }
  if (run.contradiction()) {
    std::fprintf(stderr, "vtolverify: a witness leaves its certificate: the proof or the flight is wrong (see certify.md)\n");
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace

Subcommand add_certify(CLI::App& app) {
  struct Args {
    ScenarioArgs scenario;
    CertifyArgs cert;
  };
  auto a = std::make_shared<Args>();
  CLI::App* crt = app.add_subcommand("certify", "Prove a band on |S| for every admissible disturbance on the scenario's plant, "
                                                "search the worst disturbance, and judge the paper's band");
  add_scenario_options(crt, a->scenario);
  CertifyArgs& cert = a->cert;
  crt->add_option("--out", cert.out, "Output directory")->required();
  crt->add_option("--channels", cert.channels, "Comma-separated sliding channels (default z,phi,theta,psi)");
  crt->add_option("--jobs", cert.jobs, "Threads for the falsifier's trials (default 0: all cores)");
  crt->add_option("--trials", cert.trials, "Falsifier trials (ARCH-COMP: 10)");
  crt->add_option("--budget", cert.budget, "Simulations per trial (ARCH-COMP: 1500)");
  crt->add_option("--window", cert.window, "Samples of the searched signal before the target sample (default 48)");
  crt->add_option("--initial-box", cert.initial_box,
                  "Certify every start in this box about the reference: KEY=HALF_WIDTH,... with KEY among x, y, z "
                  "(m), x_dot, y_dot, z_dot (m/s), phi, theta, psi (rad), phi_dot, theta_dot, psi_dot (rad/s)");
  crt->add_option("--phases", cert.phases,
                  "Phases of the horizon --T for the outer loop's enclosure (default 200; more: tighter, slower)");
  crt->add_flag("--no-falsify", cert.no_falsify, "Certificates only");
  crt->add_option("--horizon-budget", cert.horizon_budget,
                  "Simulations per trial of the horizon falsifier (every channel at once over the horizon, "
                  "--trials trials; default 0: not run)");
  crt->add_option("--horizon-objective", cert.horizon_objective,
                  "certificate (the largest ratio to any certified bound) | outer (the outer loop over the nominal flight's)");
  return {crt, [a, crt] { return cmd_certify(a->scenario, a->cert, *crt); }};
}

}  // namespace vtol::cli

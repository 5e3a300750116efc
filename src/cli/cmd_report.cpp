#include "cli/common.hpp"

#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/output/figures.hpp"
#include "vtolverify/judgement/findings.hpp"
#include "vtolverify/rendering/report.hpp"

namespace vtol::cli {

namespace {

// The keys the report's grid varies. A flag setting one is refused (ScenarioError); a file
// setting them (a tuned.toml, say) keeps its vehicle for the grid, and its own case is
// returned, to be flown as given in section 5d; `s` gets the defaults of those keys.
// `first` receives the first such key with where it was set.
std::optional<Scenario> split_own_case(Scenario& s, const KeyOrigins& origins, std::string& first) {
  for (const auto& [key, from] : origins) {
    if (key.rfind("gains.", 0) != 0 && key != "simulation.t_s" && key != "simulation.plant" &&
        key != "controller.type" && key != "controller.feedforward" && key != "controller.design_model") {
      continue;
    }
    if (from.rfind("--", 0) == 0) {
      throw ScenarioError("'" + key + "' (set at " + from + ") is varied by the report's grid "
                          "(gain sets, t_s, plant, controller, feed-forward, design model in the Repair section); "
                          "use simulate or check-gains for it, or set it in a --config file to have that case "
                          "flown in section 5d");
    }
    if (first.empty()) first = key + " (" + from + ")";
  }
  if (first.empty()) return std::nullopt;
  const Scenario own = s, d;  // the grid's cells start from the defaults of what they vary
  s.controller.gains = d.controller.gains;
  s.gains_preset = d.gains_preset;
  s.sim.t_s = d.sim.t_s;
  s.sim.plant = d.sim.plant;
  s.controller.type = d.controller.type;
  s.controller.feedforward = d.controller.feedforward;
  s.controller.design_model = d.controller.design_model;
  return own;
}

// report's own flags (the scenario flags aside).
struct ReportArgs {
  std::string out;
  int jobs = 0;
  bool no_robustness = false, no_variants = false, no_figures = false, quiet = false;
};

int cmd_report(const ScenarioArgs& a, const ReportArgs& ra, const CLI::App& cmd) {
  const std::string& out_dir = ra.out;
  const int jobs = ra.jobs;
  KeyOrigins origins;
  Scenario s;
  std::optional<Scenario> own;  // a file's own case, flown in section 5d
  std::string from_file;        // the first key of the grid's the file sets, with its place
  ReportData data;
  std::vector<Finding> findings;
  std::vector<FigureResult> figures;
  auto prepare = [&] {
    s = resolve(a, cmd, origins);
    own = split_own_case(s, origins, from_file);
    if (jobs < 0) throw ScenarioError("--jobs: must be >= 0 (0: all cores), got " + std::to_string(jobs));
    return !dry_run();
  };
  auto run = [&] {
    if (own && !ra.quiet) {
      std::fprintf(stderr, "vtolverify report: the file sets what the grid varies (%s, ...): the grid flies the "
                           "paper's gain sets on its vehicle, and its own case is flown as given in section 5d "
                           "(cell 'scenario')\n", from_file.c_str());
    }
    ReportOptions ro{jobs, !ra.quiet};
    ro.robustness.enabled = !ra.no_robustness;
    ro.variants = !ra.no_variants;
    ro.repair.own = own;
    data = run_report(s, ro);
    findings = report_findings(data);
  };
  auto write = [&] {
    // An interrupted grid gets no figures: gnuplot would take longer than a second. After
    // a signal, render_report_figures only names each figure as not drawn.
    if (data.complete() && !ra.no_figures) {
      if (!stop_requested() && !ra.quiet) std::fprintf(stderr, "drawing the figures with gnuplot...\n");
      figures = render_report_figures(data, out_dir, data.jobs);
    }
    write_report(data, findings, out_dir, figures);
  };
  if (const int rc = study_command(out_dir, kReportBytes, "report", "the report", prepare, run, write);
      rc != kExitOk || dry_run()) {
    return rc;
  }
  if (!data.complete()) {
    std::fprintf(stderr,
                 "vtolverify report: interrupted after %zu of %zu cells; wrote an INCOMPLETE report of the finished "
                 "cells to %s (report.html, report.md, report.json); no findings, no figures. Run it again for the "
                 "complete report.\n",
                 data.cells_planned - data.not_run.size(), data.cells_planned, out_dir.c_str());
    return interrupted_exit_status(data.interrupted_by);
  }
  int missing = 0;
  for (const FigureResult& f : figures) {
    if (!f.ok) {
      ++missing;
      std::fprintf(stderr, "vtolverify: figure %s is missing: %s\n", f.name.c_str(), f.error.c_str());
    }
  }
  if (!ra.quiet) {
    std::printf("vtolverify report: %zu flights in %.1f s on %d threads\n", data.runs.size(), data.wall_s, data.jobs);
    for (const Finding& f : findings) std::printf("  %-13s %s\n", f.verdict.c_str(), f.claim.c_str());
    if (ra.no_figures) {
      std::printf("wrote %s/report.html, report.md, report.json and the CSV of every table (no figures: --no-figures)\n",
                  out_dir.c_str());
    } else {
      std::printf("wrote %s/report.html, report.md, report.json, the CSV of every table and %zu figures in figures/\n",
                  out_dir.c_str(), figures.size() - static_cast<std::size_t>(missing));
    }
  }
  if (stop_requested()) {  // the grid finished, the figures were cut short
    std::printf("interrupted while drawing: the report is complete, %d figures are missing\n", missing);
    return interrupted_exit_status(stop_signal());
  }
  if (missing) {
    std::printf("%d of %zu figures are missing (reasons above and in the report); exit status 4\n", missing, figures.size());
    return kExitFiguresMissing;
  }
  return kExitOk;
}

}  // namespace

Subcommand add_report(CLI::App& app) {
  struct Args {
    ScenarioArgs scenario;
    ReportArgs report;
  };
  auto a = std::make_shared<Args>();
  CLI::App* rep = app.add_subcommand("report", "Run every analysis on the paper's grid and write the verification report");
  add_scenario_options(rep, a->scenario);
  rep->add_option("--out", a->report.out, "Output directory")->required();
  rep->add_option("--jobs", a->report.jobs, "Threads (default 0: all cores)");
  rep->add_flag("--no-figures", a->report.no_figures, "Skip the figures (the report's tables and findings are whole)");
  rep->add_flag("--quiet", a->report.quiet, "No progress bar and no summary: only errors and warnings");
  rep->add_flag("--no-robustness", a->report.no_robustness,
                "Skip the robustness searches (section 5b; about 350 flights, the offsets and x moves survived)");
  rep->add_flag("--no-variants", a->report.no_variants,
                "Skip the findings on the scenario variants (the plausible-inertia vehicle; its grid of 64 flights)");
  return {rep, [a, rep] { return cmd_report(a->scenario, a->report, *rep); }};
}

}  // namespace vtol::cli

#include "cli/common.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <new>
#include <optional>

#include "vtolverify/analysis/searches/falsifier.hpp"
#include "vtolverify/analysis/measures/metrics.hpp"
#include "vtolverify/campaign/campaign.hpp"
#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/output/figures.hpp"
#include "vtolverify/output/run_output.hpp"
#include "vtolverify/studies/certify.hpp"
#include "vtolverify/rendering/report.hpp"
#include "vtolverify/sim/simulator.hpp"
#include "vtolverify/judgement/certificate_check.hpp"

namespace vtol::cli {

namespace {

void print_summary(const Scenario& s, const Trajectory& traj, const Metrics& m, const nlohmann::json& summary,
                   const std::string& out) {
  std::printf("vtolverify simulate: plant=%s integrator=%s controller=%s gains=%s t_s=%g s feedforward=%s design-model=%s\n",
              to_string(s.sim.plant), summary.value("integrator", "").c_str(), to_string(s.controller.type),
              s.gains_preset.c_str(), s.sim.t_s, to_string(s.controller.feedforward),
              to_string(s.controller.design_model));
  std::printf("status: %s%s%s\n", to_string(traj.status), traj.message.empty() ? "" : " -- ",
              traj.message.c_str());
  std::printf("%-8s %14s %14s %14s\n", "state", "fitness [%]", "rms error", "max |error|");
  for (int i = 0; i < kTrackedCount; ++i) {
    char fit[32] = "undefined";
    if (m.fitness[i]) std::snprintf(fit, sizeof fit, "%.3f", *m.fitness[i]);
    std::printf("%-8s %14s %14.6g %14.6g\n", kTrackedNames[i], fit, m.rms_error[i], m.max_abs_error[i]);
  }
  if (m.fitness_average) std::printf("%-8s %14.3f\n", "average", *m.fitness_average);
  std::printf("%-8s %14s %14s %14s\n", "channel", "band", "max|S| after", "inside [%]");
  for (int c = 0; c < kChannelCount; ++c) {
    const nlohmann::json& b = summary["sliding_bands"][kChannelNames[c]];
    auto cell = [](const nlohmann::json& v, double scale) {
      return v.is_number() ? fmt_num(scale * v.get<double>()) : std::string("-");
    };
    std::printf("S_%-6s %14s %14s %14s  %s\n", kChannelNames[c], cell(b["band"], 1.0).c_str(),
                cell(b["max_abs_S_after_reaching"], 1.0).c_str(), cell(b["inside_fraction_after_reaching"], 100.0).c_str(),
                b["band_verdict"].get<std::string>().c_str());
  }
  std::printf("verdict: %s\n", summary["verdict"].get<std::string>().c_str());
  for (const nlohmann::json& w : summary["warnings"]) {
    std::printf("  %s: %s\n", w["code"].get<std::string>().c_str(), w["message"].get<std::string>().c_str());
  }
  std::printf("samples %ld/%ld, rhs evals %ld, wall %.3f s; wrote %s/trajectory.csv, %s/summary.json\n",
              static_cast<long>(traj.samples.size()), traj.planned, traj.solver.rhs_evals,
              traj.wall_s, out.c_str(), out.c_str());
}

// write_run, then simulate's manifest: trajectory.csv and summary.json; the figures plot drew
// for an earlier trajectory (plot's manifest) no longer match and are removed.
int write_run_outputs(const std::string& out_dir, const Trajectory& traj, const nlohmann::json& summary) {
  begin_outputs();
  if (const int rc = write_run(out_dir, traj, summary); rc != kExitOk) return rc;
  return finish_outputs(out_dir, "simulate", {}, {"plot"});
}

struct ReplayArgs {
  std::string dir;
  long run = -1;
};

// A row's fields that a replay must reproduce: all but the wall time and the checksum.
std::string comparable(const RunRow& r) {
  RunRow x = r;
  x.wall_s = 0.0;
  const std::string line = format_run_row(x);
  return line.substr(0, line.rfind(','));
}

// simulate --replay DIR --run ID: the run's exact scenario from the campaign recorded in
// DIR, its trajectory and summary written to --out, and its row compared with runs.csv.
int cmd_replay(const ReplayArgs& rp, const std::string& out_dir, const CLI::App& cmd) {
  Campaign c;
  Scenario s;
  try {
    for (const CLI::Option* o : cmd.get_options()) {
      const std::string n = o->get_name();
      if (o->count() > 0 && n != "--replay" && n != "--run" && n != "--out") {
        throw ScenarioError(n + " cannot be combined with --replay: the run's scenario comes from the campaign");
      }
    }
    if (rp.run < 0) throw ScenarioError("--replay needs --run ID (a run index of DIR/runs.csv)");
    c = load_campaign_dir(rp.dir);
    if (rp.run >= c.run_count()) {
      throw ScenarioError("--run " + std::to_string(rp.run) + ": the campaign in '" + rp.dir + "' has runs 0.." +
                          std::to_string(c.run_count() - 1));
    }
    s = run_scenario(c, rp.run);
    if (dry_run()) return kExitOk;
    prepare_run_dir(out_dir, s);
  } catch (const ScenarioError& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  Trajectory traj;
  try {
    traj = simulate(s);
  } catch (const std::exception& e) {
    std::cerr << "vtolverify: error: the simulation could not start: " << e.what() << "\n";
    return kExitRunFailed;
  }
  const Metrics m = compute_metrics(traj);
  if (traj.status == RunStatus::interrupted) {  // nothing to compare: write what was flown
    nlohmann::json summary = summary_json(s, traj, m);
    summary["campaign"] = {{"dir", rp.dir}, {"run", rp.run}, {"matches_recorded_row", nullptr}};
    if (const int rc = write_run_outputs(out_dir, traj, summary); rc != kExitOk) return rc;
    print_summary(s, traj, m, summary, out_dir);
    return interrupted_exit_status(stop_signal());
  }
  const RunRow row = execute_run(c, rp.run);
  std::optional<RunRow> recorded;
  for (const RunRow& r : read_runs(std::filesystem::path(rp.dir) / "runs.csv")) {
    if (r.run == rp.run) {
      recorded = r;
      break;
    }
  }
  nlohmann::json summary = summary_json(s, traj, m);
  summary["campaign"] = {{"dir", rp.dir}, {"run", rp.run}, {"cell", row.cell}, {"sample", row.sample},
                         {"seed", row.seed}, {"recorded", recorded.has_value()},
                         {"matches_recorded_row", recorded ? nlohmann::json(comparable(*recorded) == comparable(row))
                                                           : nlohmann::json(nullptr)}};
  if (const int rc = write_run_outputs(out_dir, traj, summary); rc != kExitOk) return rc;
  print_summary(s, traj, m, summary, out_dir);
  if (!recorded) {
    std::printf("run %ld (seed %llu) is not recorded in %s/runs.csv yet; nothing to compare\n", rp.run,
                static_cast<unsigned long long>(row.seed), rp.dir.c_str());
  } else if (comparable(*recorded) == comparable(row)) {
    std::printf("replay of run %ld (seed %llu) reproduces its runs.csv row exactly (wall time aside)\n", rp.run,
                static_cast<unsigned long long>(row.seed));
  } else {
    std::printf("replay of run %ld DIFFERS from its runs.csv row:\n  recorded: %s\n  replayed: %s\n", rp.run,
                comparable(*recorded).c_str(), comparable(row).c_str());
    return kExitRunFailed;
  }
  return traj.status == RunStatus::ok ? kExitOk : kExitRunFailed;
}

// The certify.json of --check-certificate, checked against the scenario s flies; throws
// ScenarioError naming the file and the problem.
nlohmann::json load_certificate(const std::string& path, const Scenario& s) {
  if (!std::ifstream(path)) throw ScenarioError("--check-certificate: cannot read '" + path + "'");
  try {
    const nlohmann::json j = nlohmann::json::parse(slurp_file(path));
    check_certificate_scenario(j, s);
    return j;
  } catch (const std::exception& e) {  // not JSON, or not about this scenario
    throw ScenarioError("--check-certificate '" + path + "': " + e.what());
  }
}

// The flight against the certificate: a line per channel; kExitRunFailed at a violation.
int report_certificate_check(const nlohmann::json& cert, const Scenario& s, const Trajectory& traj) {
  const CertificateCheck c = check_flight(cert, traj, simulate(ladder_rung(s)), s);
  for (const std::string& line : c.lines) std::printf("certificate %s\n", line.c_str());
  if (!c.violation) return kExitOk;
  std::printf("certificate violated: %s\n", c.violation->c_str());
  return kExitRunFailed;
}

int cmd_simulate(const ScenarioArgs& a, const std::string& out_dir, const CLI::App& cmd, const std::string& check) {
  KeyOrigins origins;
  Scenario s;
  nlohmann::json cert;
  try {
    s = resolve(a, cmd, origins);
    if (!check.empty()) {
      if (s.sim.plant == PlantKind::hybrid && s.sim.integrator != IntegratorKind::cvode) {
        throw ScenarioError("--check-certificate needs --integrator cvode: the check flies a tolerance ladder to "
                            "estimate the integration error");
      }
      cert = load_certificate(check, s);
    }
    if (dry_run()) return kExitOk;
    prepare_run_dir(out_dir, s);
  } catch (const ScenarioError& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  Trajectory traj;
  try {
    traj = simulate(s);
  } catch (const std::bad_alloc&) {
    std::cerr << "vtolverify: error: out of memory while simulating " << s.sample_count() << " samples\n";
    return kExitRunFailed;
  } catch (const std::exception& e) {  // SUNDIALS could not be set up
    std::cerr << "vtolverify: error: the simulation could not start: " << e.what() << "\n";
    return kExitRunFailed;
  }
  const Metrics m = compute_metrics(traj);
  const nlohmann::json summary = summary_json(s, traj, m);
  if (const int rc = write_run_outputs(out_dir, traj, summary); rc != kExitOk) return rc;
  print_summary(s, traj, m, summary, out_dir);
  if (traj.status == RunStatus::interrupted) return interrupted_exit_status(stop_signal());
  const int checked = check.empty() ? kExitOk : report_certificate_check(cert, s, traj);
  // Exit status (cli.hpp): 1 when the verdict is failed (a status other than ok, a tracking
  // error beyond run_output.hpp's rule, or a counted gain condition failing) or a certified
  // bound is exceeded; a warning alone exits 0.
  return summary["verdict"] == "failed" || checked != kExitOk ? kExitRunFailed : kExitOk;
}

int cmd_plot(const std::string& run_dir) {
  namespace fs = std::filesystem;
  std::string error;
  if (!fs::is_directory(run_dir)) {
    std::cerr << "vtolverify: error: run directory '" << run_dir << "' does not exist\n";
    return kExitBadInput;
  }
  if (dry_run()) return kExitOk;
  const std::vector<Figure> figs = run_figures(fs::path(run_dir) / "trajectory.csv", error);
  if (figs.empty()) {
    std::cerr << "vtolverify: error: " << error << "\n";
    return kExitBadInput;
  }
  const fs::path dir = fs::path(run_dir) / "figures";
  std::error_code ec;
  fs::create_directories(dir, ec);
  const std::string gnuplot = find_gnuplot();
  int missing = 0;
  begin_outputs();
  for (const Figure& f : figs) {
    FigureResult r;
    try {
      r = render_figure(f, dir, gnuplot);
    } catch (const std::exception& e) {
      std::cerr << "vtolverify: error: " << e.what() << "\n";
      return kExitWriteFailed;
    }
    if (r.ok) {
      std::string data;
      for (const std::string& d : r.data_files) data += ", " + d;
      std::printf("wrote %s/%s.png (.svg, .gp%s)\n", dir.c_str(), f.name.c_str(), data.c_str());
    } else {
      ++missing;
      std::fprintf(stderr, "vtolverify: figure %s is missing: %s\n", f.name.c_str(), r.error.c_str());
    }
  }
  if (const int rc = finish_outputs(run_dir, "plot"); rc != kExitOk) return rc;
  return missing ? kExitFiguresMissing : kExitOk;
}

}  // namespace

Subcommand add_simulate(CLI::App& app) {
  struct Args {
    ScenarioArgs scenario;
    std::string out;
    ReplayArgs replay;
    std::string check;
  };
  auto a = std::make_shared<Args>();
  CLI::App* sim = app.add_subcommand("simulate", "Run one flight and write trajectory.csv and summary.json");
  add_scenario_options(sim, a->scenario);
  sim->add_option("--disturbance-table", a->scenario.disturbance_table,
                  "CSV of per-sample disturbance values (k,t,delta_z,delta_phi,delta_theta,delta_psi; "
                  "docs/files.md): every channel of kind table, bounded by its amplitude");
  sim->add_option("--out", a->out, "Output directory")->required();
  sim->add_option("--replay", a->replay.dir, "Re-run one run of the campaign in DIR exactly (with --run)");
  sim->add_option("--run", a->replay.run, "Run index for --replay (column `run` of DIR/runs.csv)");
  sim->add_option("--check-certificate", a->check,
                  "certify.json of this scenario: check the flight against every certified bound (exit 1 at the "
                  "first one exceeded; the disturbance may differ within the certificate's bounds)");
  return {sim, [a, sim] {
            if (!a->replay.dir.empty()) return cmd_replay(a->replay, a->out, *sim);
            if (a->replay.run >= 0) {
              std::cerr << "vtolverify: error: --run needs --replay DIR\n";
              return kExitBadInput;
            }
            return cmd_simulate(a->scenario, a->out, *sim, a->check);
          }};
}

Subcommand add_plot(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  CLI::App* plt = app.add_subcommand("plot", "Draw the figures of one simulate run from RUN_DIR/trajectory.csv into RUN_DIR/figures");
  plt->add_option("RUN_DIR", *dir, "Output directory of a simulate run")->required();
  return {plt, [dir] { return cmd_plot(*dir); }};
}

}  // namespace vtol::cli

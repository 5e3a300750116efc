#include "cli/common.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

#include "vtolverify/campaign/campaign.hpp"
#include "vtolverify/io/interrupt.hpp"

namespace vtol::cli {

namespace {

struct CampaignArgs {
  std::string config, out;
  int jobs = 0;
  bool no_figures = false, quiet = false, mpi = false;
};

int cmd_campaign(const CampaignArgs& a) {
  Campaign c;
  try {
    if (a.jobs < 0) throw ScenarioError("--jobs: must be >= 0 (0: all cores), got " + std::to_string(a.jobs));
    c = load_campaign(a.config);
  } catch (const ScenarioError& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  if (a.mpi && !campaign_mpi_available()) {
    std::cerr << "vtolverify: error: --mpi: this vtolverify was built without MPI; configure with -DVTOLVERIFY_MPI=ON\n";
    return kExitBadInput;
  }
  if (dry_run()) return kExitOk;
  if (!a.mpi && !a.quiet) {
    std::fprintf(stderr, "campaign %s: %ld cells x %ld samples = %ld runs\n", c.name.c_str(), c.cell_count(), c.samples,
                 c.run_count());
  }
  CampaignOutcome o;
  begin_outputs();
  try {
    CampaignOptions opts;
    opts.jobs = a.jobs;
    opts.progress = !a.quiet;
    opts.figures = !a.no_figures;
    if (a.mpi) {
      bool root = true;
      o = run_campaign_mpi(c, a.out, opts, root);
      if (!root) return kExitOk;  // rank 0 reports (and keeps the manifest)
    } else {
      o = run_campaign(c, a.out, opts);
    }
  } catch (const ScenarioError& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitWriteFailed;
  }
  // runs.csv is appended row by row and the copies of the inputs are written once: a resumed
  // campaign keeps them without rewriting them.
  if (const int rc = finish_outputs(a.out, "campaign", {"runs.csv", "campaign.toml", "scenario.toml"}); rc != kExitOk) {
    return rc;
  }
  if (!a.quiet) {
    std::printf("vtolverify campaign: %ld runs (%ld already recorded, %ld run now, %ld of them failed flights) in %.1f s",
                o.total, o.skipped, o.ran, o.failed_runs, o.wall_s);
    if (o.ran > 0 && o.wall_s > 0) std::printf("; %.3g simulated samples/s", static_cast<double>(o.samples_simulated) / o.wall_s);
    std::printf("\n");
  }
  if (o.interrupted_by) {  // said even with --quiet: the exit status alone does not say how to resume
    std::printf("interrupted: %ld of %ld runs are recorded in %s/runs.csv; cells.csv, cells.json and campaign.md "
                "summarise them, marked incomplete (no figures). Run the same command again to resume.\n",
                o.skipped + o.ran, o.total, a.out.c_str());
    return interrupted_exit_status(o.interrupted_by);
  }
  if (!a.quiet) {
    std::printf("wrote %s/runs.csv, cells.csv, cells.json and campaign.md", a.out.c_str());
    if (o.figures > 0) {
      std::printf(", and %ld figures in figures/\n", o.figures - static_cast<long>(o.missing_figures.size()));
    } else {
      std::printf(" (no figures%s)\n", a.no_figures ? ": --no-figures" : "");
    }
  }
  for (const std::string& m : o.missing_figures) std::fprintf(stderr, "vtolverify: figure missing: %s\n", m.c_str());
  return o.missing_figures.empty() ? kExitOk : kExitFiguresMissing;
}

}  // namespace

Subcommand add_campaign(CLI::App& app) {
  auto a = std::make_shared<CampaignArgs>();
  CLI::App* cmp = app.add_subcommand("campaign", "Run a campaign: every cell of a grid of axes, each run `samples` times");
  cmp->add_option("--config", a->config, "Campaign TOML file (verification/campaigns/)")->required();
  cmp->add_option("--out", a->out, "Output directory; an existing one of the same campaign is resumed")->required();
  cmp->add_option("--jobs", a->jobs, "Threads (default 0: all cores)");
  cmp->add_flag("--no-figures", a->no_figures, "Skip the heat maps and distributions");
  cmp->add_flag("--quiet", a->quiet, "No progress bar and no summary: only errors (and a resumption hint if interrupted)");
  cmp->add_flag("--mpi", a->mpi, "Distribute the runs over MPI ranks (under mpirun; needs -DVTOLVERIFY_MPI=ON); "
                                 "--jobs is then threads per rank, default 1");
  return {cmp, [a] { return cmd_campaign(*a); }};
}

}  // namespace vtol::cli

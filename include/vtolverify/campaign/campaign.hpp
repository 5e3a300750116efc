#pragma once
// Campaigns: many flights over a grid of axes, each cell repeated `samples` times with
// seeded randomness.
//
// A campaign file (TOML; verification/campaigns/ has examples, README documents every key)
// names axes and their values. Every combination of axis values is a cell; cell c's runs
// have indices r = c * samples + i, i = 0 .. samples-1, cells in row-major order of the
// axes as listed in kCampaignAxes (the last axis varies fastest). Run r's seed is
// run_seed(campaign seed, r) (rng.hpp), and every random draw of the run -- disturbance
// components, constant-offset signs, model-mismatch factors, sensor noise, jitter, dropped
// samples -- is a function of that seed alone. So a run's result depends only on the
// campaign file and its index, never on the number of threads or processes or the order
// in which runs finish (tests/test_campaign.cpp checks 1 against 2 threads, and CI checks
// 2 MPI processes against threads).
//
// Axes (each a list, or {from, to, count[, log]} for a numeric range):
//   t_s          sample time (s)
//   gains        gain set: paper84 | paper86
//   gain_scale   every gain of the set multiplied by this (as (86) is (84) x 1/2)
//   controller   dtqsmc | dtsmc
//   plant        hybrid | euler
//   feedforward  as-printed | consistent
//   disturbance  paper | random | worst | constant | none, for all four channels, or per
//                channel "z=worst;phi=paper;theta=none;psi=random" (missing channels: paper)
//                with the bounds d of [disturbance] bound (disturbance.hpp for the models;
//                "paper" is the paper's sin/sin/cos/cos shape with amplitude d)
//   mismatch     model mismatch p (fraction): the true m, I_x, I_y, I_z are the nominal
//                ones times (1 + e_i), |e_i| <= p, e_i uniform (mode "random") or +-p at
//                corner (sample mod 16) (mode "corners"); the controller keeps the nominal
//   delay, jitter, drop_probability   timing effects (scenario.hpp TimingEffects)
//   noise_scale  multiplies the [sensor] noise standard deviations
//   design_model euler | zoh: the discrete model the law is derived on (controller.hpp;
//                errata E28, an extension beyond the paper)
//   m_scale, I_x_scale, I_y_scale, I_z_scale   the true plant's mass and inertias, each a
//                factor (> 0) on the base scenario's [plant] value (after any mismatch
//                draw); the controller's model stays at the nominal values (the base
//                scenario's controller_model, or its plant) -- a factor is a mismatch the
//                controller does not know of
//   bound_scale  every channel's disturbance bound d (and so its amplitude) times this
//                (>= 0); the QSM bands are computed with the scaled d
// Axes not given hold one value: the base scenario's (embedded defaults, or `scenario`).
//
// Outputs in DIR: runs.csv (one row per finished run, appended as it finishes; the last
// column is a checksum of the row, so a row cut short by a kill is never read back),
// cells.csv and cells.json (aggregates), campaign.toml (the file as given, the basis of
// resumption and --replay; its base scenario is copied beside it as scenario.toml),
// campaign.md, and heat maps and distributions in DIR/figures.
//
// A target on P(failure) ([success] max_failure_probability, confidence, sequential;
// statistics.hpp) adds each cell's verdict and exact bounds; with a sequential rule a cell
// counts its samples 0 .. N-1 up to its decision, and the threads skip a decided cell's
// remaining runs.
//
// Resumption: started again with the same DIR, a campaign reads runs.csv, keeps every
// complete row, drops a torn last line, and runs only the missing indices. A DIR holding a
// different campaign (another file, or another base scenario) is refused.
//
// The layer in parts: description.hpp (the campaign file, its axes and cells), run.hpp (a
// run's scenario and result), rows.hpp (runs.csv) and aggregate.hpp (the cells'
// statistics); this header adds the drivers (threads and MPI) and the final outputs.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "vtolverify/campaign/aggregate.hpp"
#include "vtolverify/campaign/description.hpp"
#include "vtolverify/campaign/rows.hpp"
#include "vtolverify/campaign/run.hpp"
#include "vtolverify/model/scenario.hpp"

namespace vtol {

struct CampaignOptions {
  int jobs = 0;           // threads; 0: all cores
  bool progress = true;   // progress bar on stderr
  bool figures = true;
  long stop_after = -1;   // testing: stop (as if killed) after this many new runs; -1: never
};

struct CampaignOutcome {
  long total = 0, skipped = 0, ran = 0, failed_runs = 0;
  long not_needed = 0;  // pending runs not run: their cell was decided (success.sequential)
  double wall_s = 0.0;
  long samples_simulated = 0;
  bool complete = false;
  int interrupted_by = 0;  // the signal (SIGINT/SIGTERM) that stopped the campaign, 0 if none
  std::vector<std::string> missing_figures;
  long figures = 0;  // figures attempted (drawn or missing); 0 with figures off
};

/// Prepares DIR (creating it, or checking it holds this campaign), reads the finished
/// rows, runs the rest on `jobs` threads appending to runs.csv, then writes the
/// aggregates, campaign.md and figures. Throws CampaignError for a DIR holding another
/// campaign, std::runtime_error naming the path when DIR cannot be written.
CampaignOutcome run_campaign(const Campaign& c, const std::filesystem::path& dir,
                             const CampaignOptions& opts);

/// Whether this build has MPI (CMake option VTOLVERIFY_MPI).
bool campaign_mpi_available();

/// The campaign distributed over MPI ranks (`mpirun -np N vtolverify campaign --mpi ...`).
/// Rank 0 prepares DIR exactly as run_campaign does and sends the pending run indices to
/// every rank; rank k runs pending[i] for i mod N == k on opts.jobs threads (default 1 per
/// rank); each finished row goes to rank 0 at once, which appends it to runs.csv, so
/// resumption works as with threads. Rank 0 then writes the aggregates. Calls MPI_Init and
/// MPI_Finalize. `is_root` tells the caller whether the outcome is rank 0's.
/// Throws CampaignError when the build has no MPI.
CampaignOutcome run_campaign_mpi(const Campaign& c, const std::filesystem::path& dir, const CampaignOptions& opts,
                                 bool& is_root);

/// Writes cells.csv, cells.json, campaign.md and the figures from the rows in runs.csv.
CampaignOutcome finish_campaign(const Campaign& c, const std::filesystem::path& dir, bool figures);

}  // namespace vtol

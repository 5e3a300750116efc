#pragma once
// Campaigns: many flights over a grid of axes, each cell repeated `samples` times with
// seeded randomness (issue 5).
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
// Axes not given hold one value: the base scenario's (embedded defaults, or `scenario`).
//
// Outputs in DIR: runs.csv (one row per finished run, appended as it finishes; the last
// column is a checksum of the row, so a row cut short by a kill is never read back),
// cells.csv and cells.json (aggregates), campaign.toml (the file as given, the basis of
// resumption and --replay; its base scenario is copied beside it as scenario.toml),
// campaign.md, and heat maps and distributions in DIR/figures.
//
// Resumption: started again with the same DIR, a campaign reads runs.csv, keeps every
// complete row, drops a torn last line, and runs only the missing indices. A DIR holding a
// different campaign (another file, or another base scenario) is refused.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "vtolverify/model/scenario.hpp"

namespace vtol {

/// Bad campaign input (exit status 2): the message names the key and where it was set.
class CampaignError : public ScenarioError {
 public:
  using ScenarioError::ScenarioError;
};

inline constexpr int kCampaignAxisCount = 12;
inline constexpr const char* kCampaignAxes[kCampaignAxisCount] = {
    "t_s",        "gains",   "gain_scale", "controller", "plant",            "feedforward",
    "disturbance", "mismatch", "delay",     "jitter",     "drop_probability", "noise_scale"};

struct Axis {
  std::string name;
  bool numeric = true;
  std::vector<double> values;        // numeric axes
  std::vector<std::string> labels;   // the text of every value (numeric: shortest round trip)
  std::size_t size() const { return labels.size(); }
};

enum class MismatchMode { random, corners };

struct SuccessCriteria {
  double max_position_error = 0.5;  // m: a run succeeds when it completes and max|x,y,z error| <= this
  bool require_band = false;        // and, when true, every channel stays in its QSM band
  double max_torque_nyquist_share = 1.0;  // and no torque chatters more than this (1: no limit)
};

struct Campaign {
  std::string name = "campaign";
  std::uint64_t seed = 1;
  long samples = 1;                 // runs per cell
  IntegratorKind integrator = IntegratorKind::arkode;  // for hybrid-plant cells
  bool reference_check = true;      // re-run the first run of each hybrid cell with CVODE
  Scenario base;                    // embedded defaults, or the `scenario` file
  std::array<double, 4> bound{0.1, 0.1, 0.12, 0.06};  // d (m/s^2, rad/s^2), default the paper's
  double bandwidth = 5.0;           // rad/s, random model
  MismatchMode mismatch_mode = MismatchMode::random;
  SensorEffects sensor;             // noise at noise_scale = 1; quantisation always
  SuccessCriteria success;
  std::array<Axis, kCampaignAxisCount> axes;
  std::string source_text;          // the campaign file as read
  std::string scenario_text;        // the base scenario file as read ("" for the defaults)
  std::uint64_t fingerprint = 0;    // of both texts: identifies the campaign in DIR

  long cell_count() const;
  long run_count() const { return cell_count() * samples; }
  /// Index of each axis's value in cell c.
  std::array<std::size_t, kCampaignAxisCount> coords(long cell) const;
  /// Axes with more than one value.
  std::vector<int> varying_axes() const;
};

/// Reads and validates a campaign file; every cell's scenario is built and validated here,
/// so a bad combination fails before anything runs. `scenario_path` (optional) replaces
/// the file's `scenario` key (used when re-reading a campaign from its output directory).
Campaign load_campaign(const std::string& path, const std::string& scenario_path = "");

/// The fully resolved scenario of run r (seed included).
Scenario run_scenario(const Campaign& c, long run);

// One run's result: a row of runs.csv.
struct RunRow {
  long run = 0, cell = 0, sample = 0;
  std::uint64_t seed = 0;
  std::array<std::string, kCampaignAxisCount> axis;  // the cell's axis values
  std::string status;
  double fail_time_s = 0.0;
  long samples_planned = 0, samples_logged = 0, dropped = 0;
  std::array<std::optional<double>, 6> fitness{};  // phi, theta, x, y, z, average (%)
  std::array<double, 6> max_abs_error{};           // phi, theta, psi (rad), x, y, z (m)
  double max_position_error_m = 0.0;               // max over x, y, z
  std::array<std::optional<double>, 4> band{};     // theoretical QSM band per channel
  std::array<double, 4> max_abs_S{};               // after reaching (units of S)
  std::array<double, 4> inside_fraction{};
  bool band_holds = false;                         // every channel: verdict "holds"
  double torque_nyquist_share = 0.0;               // max over the three torques
  double torque_variation = 0.0;                   // N*m/s, max over the three torques
  double saturation_fraction = 0.0;                // max over the four inputs
  long rhs_evals = 0, steps = 0;
  std::string integrator;                          // which integrator produced this row
  std::optional<double> reference_diff_m;          // max position difference to CVODE (first run of a cell)
  std::string reference_status;                    // CVODE's status on that run
  bool success = false;                            // SuccessCriteria
  double wall_s = 0.0;
};

/// Runs run r of the campaign: the flight, its analyses and (for the first run of a
/// hybrid cell) the CVODE reference. Never throws for a failing flight: a failure is a
/// recorded status.
RunRow execute_run(const Campaign& c, long run);

/// runs.csv header and rows (the last column `check` is the FNV-1a hash of the rest).
std::string runs_csv_header();
std::string format_run_row(const RunRow& r);
/// Parses one line (without its newline); nullopt for a torn, corrupt or foreign line.
std::optional<RunRow> parse_run_row(const std::string& line);

struct CellStats {
  long cell = 0;
  std::array<std::string, kCampaignAxisCount> axis;
  long runs = 0, completed = 0, successes = 0;
  // Undefined (empty, null) for a cell with no recorded run (an interrupted campaign).
  std::optional<double> success_rate, success_lo, success_hi;  // Wilson 95 % interval
  std::optional<double> fitness_p05, fitness_p50, fitness_p95;   // average fitness (%)
  std::optional<double> error_p50, error_p95, error_max;          // max position error (m), completed runs
  long worst_run = -1;
  std::uint64_t worst_seed = 0;
  std::string worst_status;
  std::optional<double> band_hold_rate;
  std::optional<double> s_over_band_p50;     // median over runs of max_c max|S_c| / band_c
  std::optional<double> nyquist_share_p50;
  std::optional<double> reference_diff_max_m;
  bool gains_admissible = false;             // check-gains, k_z1 as in the proof (errata E10)
  std::optional<double> zoh_radius_max;      // largest ZOH spectral radius of the four loops (undefined if not finite)
};

/// Aggregates the rows of each cell (rows of other campaigns must not be passed).
std::vector<CellStats> aggregate(const Campaign& c, const std::vector<RunRow>& rows);

/// Wilson score interval for k successes in n trials, z = 1.96.
std::pair<double, double> wilson_interval(long k, long n);

struct CampaignOptions {
  int jobs = 0;           // threads; 0: all cores
  bool progress = true;   // progress bar on stderr
  bool figures = true;
  long stop_after = -1;   // testing: stop (as if killed) after this many new runs; -1: never
};

struct CampaignOutcome {
  long total = 0, skipped = 0, ran = 0, failed_runs = 0;
  double wall_s = 0.0;
  long samples_simulated = 0;
  bool complete = false;
  int interrupted_by = 0;  // the signal (SIGINT/SIGTERM) that stopped the campaign, 0 if none
  std::vector<std::string> missing_figures;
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

/// Reads the complete rows of DIR/runs.csv (empty when absent).
std::vector<RunRow> read_runs(const std::filesystem::path& runs_csv);

/// Writes cells.csv, cells.json, campaign.md and the figures from the rows in runs.csv.
CampaignOutcome finish_campaign(const Campaign& c, const std::filesystem::path& dir, bool figures);

/// Loads the campaign recorded in DIR (campaign.toml, and scenario.toml when present).
Campaign load_campaign_dir(const std::filesystem::path& dir);

}  // namespace vtol

#pragma once
// The statistics of each cell over its recorded runs (cells.csv, cells.json).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "vtolverify/campaign/description.hpp"
#include "vtolverify/campaign/run.hpp"
#include "vtolverify/campaign/statistics.hpp"

namespace vtol {

struct CellStats {
  long cell = 0;
  std::array<std::string, kCampaignAxisCount> axis;
  long runs = 0, completed = 0, successes = 0;
  // Undefined (empty, null) for a cell with no recorded run (an interrupted campaign).
  std::optional<double> success_rate, success_lo, success_hi;  // Wilson 95 % interval
  std::optional<double> success_cp_lo, success_cp_hi;  // Clopper–Pearson, two-sided at success.confidence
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
  // Largest ZOH spectral radius of the four sliding loops as the cell flies them (a delay
  // and a backward-difference velocity error included, admissibility.hpp:
  // zoh_closed_loop_flown); undefined if not finite or not applicable.
  std::optional<double> zoh_radius_max;
  std::string zoh_radius_status;             // "" when computed, else "not applicable: <reason>"
  // With a target on P(failure) (statistics.hpp): the verdict over the runs used (`runs`:
  // every recorded run, or with a sequential rule the samples 0 .. N-1 up to its decision),
  // the failures among them and the one-sided bounds on P(failure) at `target.alpha`.
  CellVerdict target;
  long runs_saved = 0;    // samples - N when a sequential rule decided before `samples`
  long runs_ignored = 0;  // recorded runs not used: past the decision, or after a missing sample
  bool settled = false;   // every run the cell needs is recorded (all samples, or a decision)
};

/// Aggregates the rows of each cell (rows of other campaigns must not be passed); with a
/// sequential rule only the runs up to each cell's decision count.
std::vector<CellStats> aggregate(const Campaign& c, const std::vector<RunRow>& rows);

/// Wilson score interval for k successes in n trials, z = 1.96.
std::pair<double, double> wilson_interval(long k, long n);

}  // namespace vtol

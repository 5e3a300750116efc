#pragma once
// One run of a campaign: its scenario, and its result (a row of runs.csv).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vtolverify/campaign/description.hpp"
#include "vtolverify/model/scenario.hpp"

namespace vtol {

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
/// recorded status. The same as execute_runs(c, {run}).front().
RunRow execute_run(const Campaign& c, long run);

/// Whether the lane simulator flies s (one RK4 step per interval on the true plant, or the
/// Euler model): integrator rk4, or the Euler plant.
bool flies_in_lanes(const Scenario& s);

/// Runs `runs`, each as execute_run does: those that fly in lanes c.lanes to a SIMD vector
/// (0: the widest this CPU runs), analysed as they fly; the others one by one. A run's row
/// does not depend on the runs it shares a vector with (docs/lanes.md). Throws
/// CampaignError if this CPU does not run c.lanes lanes.
std::vector<RunRow> execute_runs(const Campaign& c, const std::vector<long>& runs);

}  // namespace vtol

#pragma once
// One run of a campaign: its scenario, and its result (a row of runs.csv).
#include <array>
#include <cstdint>
#include <optional>
#include <string>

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
/// recorded status.
RunRow execute_run(const Campaign& c, long run);

}  // namespace vtol

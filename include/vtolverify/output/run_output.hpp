#pragma once
// A run's results as text: trajectory.csv and summary.json (written with io/files.hpp's
// write_file_atomic). Numbers are in shortest round-trip form; a non-finite value is never
// written (the simulator stops before one is logged; JSON writes null for undefined values).
#include <filesystem>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "vtolverify/analysis/metrics.hpp"
#include "vtolverify/io/files.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/sim/trajectory.hpp"

namespace vtol {

/// The CSV text of a trajectory: one header row with units, then one row per sample.
std::string trajectory_csv(const Trajectory& traj);

/// summary.json: status, metrics, solver statistics, wall time, resolved configuration,
/// program and SUNDIALS versions.
nlohmann::json summary_json(const Scenario& s, const Trajectory& traj, const Metrics& m);

}  // namespace vtol

#pragma once
// Writing a run's results: trajectory.csv and summary.json. Every file is written to a
// temporary name in the same directory and renamed into place, so a reader never sees half
// a file. Numbers are written in shortest round-trip form; a non-finite value is never
// written (the simulator stops before one is logged; JSON writes null for undefined values).
#include <filesystem>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "vtolverify/metrics.hpp"
#include "vtolverify/scenario.hpp"
#include "vtolverify/trajectory.hpp"

namespace vtol {

/// Writes `content` to `path` atomically: a temporary file beside it, written whole and
/// fsync'ed, then renamed onto `path`. A reader, or a later run after a kill, sees the old
/// file or the new one, never part of one. Throws std::runtime_error naming the path and the
/// system's reason (disk full, file size limit, permission) on failure, leaving no temporary.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

/// Checks, before a long computation, that `dir` can take about `bytes` more: throws
/// std::runtime_error naming the directory, the free space and the estimate when the
/// filesystem has less (statvfs; a quota or file size limit is met at the write instead).
void check_free_space(const std::filesystem::path& dir, double bytes, const std::string& what);

/// The CSV text of a trajectory: one header row with units, then one row per sample.
std::string trajectory_csv(const Trajectory& traj);

/// summary.json: status, metrics, solver statistics, wall time, resolved configuration,
/// program and SUNDIALS versions.
nlohmann::json summary_json(const Scenario& s, const Trajectory& traj, const Metrics& m);

/// Shortest decimal text that reads back as exactly `v` (std::to_chars).
std::string format_double(double v);

}  // namespace vtol

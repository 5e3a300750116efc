#pragma once
// runs.csv: one row per finished run, each line checked by its last column.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "vtolverify/campaign/run.hpp"

namespace vtol {

/// runs.csv header and rows (the last column `check` is the FNV-1a hash of the rest).
std::string runs_csv_header();
std::string format_run_row(const RunRow& r);
/// Parses one line (without its newline); nullopt for a torn, corrupt or foreign line.
std::optional<RunRow> parse_run_row(const std::string& line);

/// Reads the complete rows of DIR/runs.csv (empty when absent).
std::vector<RunRow> read_runs(const std::filesystem::path& runs_csv);

}  // namespace vtol

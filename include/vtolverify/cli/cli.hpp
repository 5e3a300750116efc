#pragma once
// The command line of vtolverify. Exit status: 0 success, 1 the simulation failed
// (for simulate: verdict "failed" in summary.json, i.e. a status other than ok or a
// tracking error beyond output/run_output.hpp's rule; a verdict "warning" -- inadmissible
// gains, a coarse sample time, a band left -- exits 0; docs/files.md "Exit status"),
// 2 bad input (flags, scenario file, output directory),
// 3 a result could not be written, 4 the report was written but some figures are missing,
// 128 + signal (130 SIGINT, 143 SIGTERM) interrupted: what finished is written, marked
// incomplete (interrupt.hpp).
namespace vtol {

inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitWriteFailed = 3;
inline constexpr int kExitFiguresMissing = 4;  // report written, some figures could not be drawn

/// Parses argv and runs the subcommand; returns the exit status.
int run_cli(int argc, const char* const* argv);

/// Parses argv and validates it as run_cli does (flags, scenario and campaign files, their
/// keys and ranges) but runs nothing and writes nothing: 0 when run_cli would start the
/// work, else the exit status it would give (2 for bad input). The fuzz target's entry.
int check_cli(int argc, const char* const* argv);

}  // namespace vtol

#pragma once
// What every subcommand of the command line shares (src/cli only): the scenario flags and
// their resolution, the output directory's checks, the formatting of numbers, and the
// registration of a subcommand (each lives in its own cmd_<name>.cpp).
#include <filesystem>
#include <iostream>
#include <functional>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "vtolverify/cli/cli.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/sim/trajectory.hpp"

namespace vtol::cli {

/// check_cli: every subcommand returns once its input is validated, before any work or
/// output (set only for the duration of a check_cli call; the fuzz target is single-threaded).
bool dry_run();
void set_dry_run(bool on);

/// A registered subcommand: its CLI11 app and what runs it once argv is parsed.
struct Subcommand {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

// The scenario flags every subcommand accepts (defaults, then --config, then these).
struct ScenarioArgs {
  std::string config, plant, integrator, controller, gains, feedforward, design_model;
  double ts = 0.0, flight_time = 0.0, rtol = 0.0, atol = 0.0;
  std::vector<std::string> gain_overrides;  // NAME=VALUE
  std::vector<std::string> settings;        // --set KEY=VALUE, any scenario key, in order
  std::vector<std::string> requirements;    // --require KEY=VALUE: --set requirements.KEY=VALUE, after --set
  std::string disturbance_table;            // simulate only: --disturbance-table FILE
};

void add_scenario_options(CLI::App* cmd, ScenarioArgs& a);

/// A check of a numeric flag's text before CLI11 converts it: anything but a plain number
/// ("4ms", "10s", "1e-6x") is refused naming the quantity `what`, its unit `unit` ("" for
/// none) and, when the suffix is a known multiple of that unit, the number to write:
/// "'4ms' is not a number; t_s is in seconds: write 0.004" (CLI11 prefixes the flag).
CLI::Validator plain_number(const std::string& what, const std::string& unit);

template <class E>
E parse_choice(const std::string& flag, const std::string& v,
               std::initializer_list<std::pair<const char*, E>> opts) {
  std::string allowed;
  for (const auto& [name, value] : opts) {
    if (v == name) return value;
    allowed += (allowed.empty() ? "" : ", ") + std::string(name);
  }
  throw ScenarioError(flag + ": '" + v + "' is not one of: " + allowed);
}

/// Resolves the scenario: embedded defaults, then the file, then the flags.
Scenario resolve(const ScenarioArgs& a, const CLI::App& cmd, KeyOrigins& origins);

// Bytes of trajectory.csv per sample (measured: 740 on the paper's flight) with a margin.
constexpr double kCsvBytesPerSample = 800.0;
// The report's output (measured on the paper's grid: about 40 MiB) with a margin.
constexpr double kReportBytes = 64.0 * 1048576.0;

/// Creates the output directory and checks, before any work, that it can be written and
/// has room for about `bytes` of output (`what` names the output in the message).
void prepare_out_dir(const std::filesystem::path& dir, double bytes, const std::string& what);
/// prepare_out_dir for one run's trajectory.csv and summary.json.
void prepare_run_dir(const std::filesystem::path& dir, const Scenario& s);
/// Writes one run's trajectory.csv and summary.json into `dir`: kExitOk, or kExitWriteFailed
/// with the reason on stderr.
int write_run(const std::filesystem::path& dir, const Trajectory& traj, const nlohmann::json& summary);

/// The `vtolverify simulate` command line that rebuilds the scenario of `a` (for a replay).
std::string replay_prefix(const ScenarioArgs& a, const std::filesystem::path& out);
/// Starts recording the files this command writes (io/files.hpp, manifests).
void begin_outputs();
/// After a successful write step: writes OUT/.vtolverify-<command>.files and removes the files
/// the previous run of `command` (and of each of `supersedes`) wrote there and this one did not
/// (io/files.hpp commit_manifest; `extra`: files kept without being rewritten). kExitOk, or
/// kExitWriteFailed with the reason on stderr.
int finish_outputs(const std::filesystem::path& out, const std::string& command,
                   const std::vector<std::string>& extra = {}, const std::vector<std::string>& supersedes = {});

// The steps every study command takes (certify, tune, assess, report), with their exit
// statuses, so that each command writes only what is its own:
//   prepare: resolve the scenario and check the flags; false for a dry run (--dry-run: exit
//            0 before any work); a ScenarioError is bad input (exit 2);
//   the output folder made and checked for `bytes` of room for `what` (exit 2 when it cannot be);
//   run:     the study; an exception is its failure (exit 1, "<what> could not be computed");
//   write:   its files, recorded by the manifest; an exception is a write failure (exit 3);
//   the manifest committed (finish_outputs).
// Returns kExitOk after all of them, else the failing step's status; no later step runs.
template <class Prepare, class Run, class Write>
int study_command(const std::filesystem::path& out, double bytes, const std::string& command, const std::string& what,
                  Prepare prepare, Run run, Write write) {
  try {
    if (!prepare()) return kExitOk;
    prepare_out_dir(out, bytes, what);
  } catch (const ScenarioError& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  try {
    run();
  } catch (const std::exception& e) {
    std::cerr << "vtolverify: error: " << what << " could not be computed: " << e.what() << "\n";
    return kExitRunFailed;
  }
  begin_outputs();
  try {
    write();
  } catch (const std::exception& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitWriteFailed;
  }
  return finish_outputs(out, command);
}

std::string fmt_num(double v);  // %.6g
std::string slurp_file(const std::filesystem::path& p);

Subcommand add_simulate(CLI::App& app);
Subcommand add_plot(CLI::App& app);
Subcommand add_campaign(CLI::App& app);
Subcommand add_report(CLI::App& app);
Subcommand add_check_gains(CLI::App& app);
Subcommand add_certify(CLI::App& app);
Subcommand add_tune(CLI::App& app);
Subcommand add_assess(CLI::App& app);

}  // namespace vtol::cli

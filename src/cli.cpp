#include "vtolverify/cli.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "vtolverify/metrics.hpp"
#include "vtolverify/output.hpp"
#include "vtolverify/scenario.hpp"
#include "vtolverify/simulator.hpp"
#include "vtolverify/version.hpp"

namespace vtol {

namespace {

struct SimulateArgs {
  std::string config, plant, integrator, controller, gains, feedforward, out;
  double ts = 0.0, flight_time = 0.0, rtol = 0.0, atol = 0.0;
  std::vector<std::string> gain_overrides;  // NAME=VALUE
};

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

// Resolves the scenario: embedded defaults, then the file, then the flags.
Scenario resolve(const SimulateArgs& a, const CLI::App& cmd, KeyOrigins& origins) {
  Scenario s;
  if (!a.config.empty()) s = load_scenario(a.config, s, origins);
  auto given = [&cmd](const char* name) { return cmd.get_option(name)->count() > 0; };
  if (given("--plant")) {
    s.sim.plant = parse_choice<PlantKind>("--plant", a.plant, {{"hybrid", PlantKind::hybrid}, {"euler", PlantKind::euler}});
    origins["simulation.plant"] = "--plant";
  }
  if (given("--integrator")) {
    s.sim.integrator = parse_choice<IntegratorKind>("--integrator", a.integrator,
                                    {{"cvode", IntegratorKind::cvode}, {"rk4", IntegratorKind::rk4}});
    origins["simulation.integrator"] = "--integrator";
  }
  if (given("--controller")) {
    s.controller.type = parse_choice<ControllerType>("--controller", a.controller,
                                     {{"dtqsmc", ControllerType::dtqsmc}, {"dtsmc", ControllerType::dtsmc}});
    origins["controller.type"] = "--controller";
  }
  if (given("--feedforward")) {
    s.controller.feedforward = parse_choice<Feedforward>(
        "--feedforward", a.feedforward,
        {{"as-printed", Feedforward::as_printed}, {"consistent", Feedforward::consistent}});
    origins["controller.feedforward"] = "--feedforward";
  }
  if (given("--gains")) {
    try {
      apply_gain_preset(s, a.gains);
    } catch (const ScenarioError& e) {
      throw ScenarioError(std::string("--gains: ") + e.what());
    }
  }
  for (const std::string& kv : a.gain_overrides) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) throw ScenarioError("--gain: expected NAME=VALUE, got '" + kv + "'");
    const std::string name = kv.substr(0, eq), value = kv.substr(eq + 1);
    double v = 0.0;
    std::size_t used = 0;
    try {
      v = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != value.size()) {
      throw ScenarioError("--gain " + name + ": '" + value + "' is not a number");
    }
    try {
      set_gain(s, name, v);
    } catch (const ScenarioError& e) {
      throw ScenarioError(std::string("--gain: ") + e.what());
    }
    origins["gains." + name] = "--gain";
  }
  if (given("--ts")) {
    s.sim.t_s = a.ts;
    origins["simulation.t_s"] = "--ts";
  }
  if (given("--T")) {
    s.sim.T = a.flight_time;
    origins["simulation.T"] = "--T";
  }
  if (given("--rtol")) {
    s.solver.rtol = a.rtol;
    origins["solver.rtol"] = "--rtol";
  }
  if (given("--atol")) {
    s.solver.atol = a.atol;
    origins["solver.atol"] = "--atol";
  }
  validate(s, origins);
  return s;
}

// Creates the output directory and checks that it can be written, before any work.
void prepare_out_dir(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw ScenarioError("--out: cannot create directory '" + dir.string() + "'" +
                        (ec ? ": " + ec.message() : std::string(": a file of that name exists")));
  }
  const fs::path probe = dir / ".vtolverify-write-test";
  try {
    write_file_atomic(probe, "ok\n");
  } catch (const std::exception&) {
    throw ScenarioError("--out: directory '" + dir.string() + "' is not writable");
  }
  fs::remove(probe, ec);
}

void print_summary(const Scenario& s, const Trajectory& traj, const Metrics& m,
                   const std::string& out) {
  std::printf("vtolverify simulate: plant=%s controller=%s gains=%s t_s=%g s feedforward=%s\n",
              to_string(s.sim.plant), to_string(s.controller.type), s.gains_preset.c_str(),
              s.sim.t_s, to_string(s.controller.feedforward));
  std::printf("status: %s%s%s\n", to_string(traj.status), traj.message.empty() ? "" : " -- ",
              traj.message.c_str());
  std::printf("%-8s %14s %14s %14s\n", "state", "fitness [%]", "rms error", "max |error|");
  for (int i = 0; i < kTrackedCount; ++i) {
    char fit[32] = "undefined";
    if (m.fitness[i]) std::snprintf(fit, sizeof fit, "%.3f", *m.fitness[i]);
    std::printf("%-8s %14s %14.6g %14.6g\n", kTrackedNames[i], fit, m.rms_error[i], m.max_abs_error[i]);
  }
  if (m.fitness_average) std::printf("%-8s %14.3f\n", "average", *m.fitness_average);
  std::printf("samples %ld/%ld, rhs evals %ld, wall %.3f s; wrote %s/trajectory.csv, %s/summary.json\n",
              static_cast<long>(traj.samples.size()), traj.planned, traj.solver.rhs_evals,
              traj.wall_s, out.c_str(), out.c_str());
}

int cmd_simulate(const SimulateArgs& a, const CLI::App& cmd) {
  KeyOrigins origins;
  Scenario s;
  try {
    s = resolve(a, cmd, origins);
    prepare_out_dir(a.out);
  } catch (const ScenarioError& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  Trajectory traj;
  try {
    traj = simulate(s);
  } catch (const std::exception& e) {  // e.g. SUNDIALS rejected the tolerances
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  const Metrics m = compute_metrics(traj);
  const std::filesystem::path out(a.out);
  try {
    write_file_atomic(out / "trajectory.csv", trajectory_csv(traj));
    write_file_atomic(out / "summary.json", summary_json(s, traj, m).dump(2) + "\n");
  } catch (const std::exception& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitWriteFailed;
  }
  print_summary(s, traj, m, a.out);
  return traj.status == RunStatus::ok ? kExitOk : kExitRunFailed;
}

}  // namespace

int run_cli(int argc, const char* const* argv) {
  CLI::App app{"vtolverify: sampled-data verification of the DTQSMC VTOL controller"};
  app.set_version_flag("--version", std::string("vtolverify ") + kVersion);
  app.require_subcommand(1);

  SimulateArgs sa;
  CLI::App* sim = app.add_subcommand("simulate", "Run one flight and write trajectory.csv and summary.json");
  sim->add_option("--config", sa.config, "Scenario TOML file (default: the paper's case, embedded)");
  sim->add_option("--plant", sa.plant, "hybrid (CVODE + zero-order hold) | euler (design model (19)-(24))");
  sim->add_option("--integrator", sa.integrator, "Hybrid plant integrator: cvode | rk4 (one step per sample)");
  sim->add_option("--controller", sa.controller, "dtqsmc (tanh, (33),(57)-(59)) | dtsmc (sgn, (35),(63)-(65))");
  sim->add_option("--gains", sa.gains, "Gain set: paper84 | paper86");
  sim->add_option("--gain", sa.gain_overrides, "Override one gain, NAME=VALUE (e.g. k_z2=2); repeatable");
  sim->add_option("--ts", sa.ts, "Sample time t_s (s)");
  sim->add_option("--T", sa.flight_time, "Flight time T (s)");
  sim->add_option("--feedforward", sa.feedforward, "as-printed | consistent (errata E6)");
  sim->add_option("--rtol", sa.rtol, "CVODE relative tolerance");
  sim->add_option("--atol", sa.atol, "CVODE absolute tolerance (state units)");
  sim->add_option("--out", sa.out, "Output directory")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    std::cerr << "Run 'vtolverify --help' or 'vtolverify simulate --help' for usage.\n";
    return kExitBadInput;
  }
  if (sim->parsed()) return cmd_simulate(sa, *sim);
  return kExitBadInput;
}

}  // namespace vtol

#include "vtolverify/cli/cli.hpp"

#include <cmath>
#include <cstdio>
#include <iterator>
#include <memory>
#include <new>
#include <optional>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "vtolverify/analysis/admissibility.hpp"
#include "vtolverify/campaign/campaign.hpp"
#include "vtolverify/io/files.hpp"
#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/output/figures.hpp"
#include "vtolverify/analysis/metrics.hpp"
#include "vtolverify/output/run_output.hpp"
#include "vtolverify/report/certify.hpp"
#include "vtolverify/report/report.hpp"
#include "vtolverify/report/tune.hpp"
#include "vtolverify/model/disturbance_table.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/sim/simulator.hpp"
#include "vtolverify/version.hpp"

namespace vtol {

namespace {

// check_cli: every subcommand returns once its input is validated, before any work or
// output (set only for the duration of a check_cli call; the fuzz target is single-threaded).
bool g_dry_run = false;

// The scenario flags every subcommand accepts (defaults, then --config, then these).
struct ScenarioArgs {
  std::string config, plant, integrator, controller, gains, feedforward, design_model;
  double ts = 0.0, flight_time = 0.0, rtol = 0.0, atol = 0.0;
  std::vector<std::string> gain_overrides;  // NAME=VALUE
  std::string disturbance_table;            // simulate only: --disturbance-table FILE
};

void add_scenario_options(CLI::App* cmd, ScenarioArgs& a) {
  cmd->add_option("--config", a.config, "Scenario TOML file (default: the paper's case, embedded)");
  cmd->add_option("--plant", a.plant, "hybrid (CVODE + zero-order hold) | euler (design model (19)-(24))");
  cmd->add_option("--integrator", a.integrator, "Hybrid plant integrator: cvode | arkode (ERKStep) | rk4 (one step per sample)");
  cmd->add_option("--controller", a.controller, "dtqsmc (tanh, (33),(57)-(59)) | dtsmc (sgn, (35),(63)-(65))");
  cmd->add_option("--gains", a.gains, "Gain set: paper84 | paper86");
  cmd->add_option("--gain", a.gain_overrides, "Override one gain, NAME=VALUE (e.g. k_z2=2); repeatable");
  cmd->add_option("--ts", a.ts, "Sample time t_s (s)");
  cmd->add_option("--T", a.flight_time, "Flight time T (s)");
  cmd->add_option("--feedforward", a.feedforward, "as-printed | consistent (errata E6)");
  cmd->add_option("--design-model", a.design_model,
                  "euler (the paper's law) | zoh (derived on the exact zero-order-hold model; errata E28)");
  cmd->add_option("--rtol", a.rtol, "CVODE relative tolerance");
  cmd->add_option("--atol", a.atol, "CVODE absolute tolerance (state units)");
}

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

// --disturbance-table FILE: every channel of kind table, its values read from FILE
// (relative to the working directory) for the final t_s, each bounded by its channel's
// |amplitude|. With a t_s that is not > 0 nothing is read: validate() names t_s.
void apply_disturbance_table_flag(const std::string& file, Scenario& s, KeyOrigins& origins) {
  for (int c = 0; c < kChannelCount; ++c) {
    s.disturbance.ch[c].kind = DistKind::table;
    origins[std::string("disturbance.") + kChannelNames[c] + ".kind"] = "--disturbance-table";
  }
  origins["disturbance.table"] = "--disturbance-table";
  s.disturbance.table.reset();
  if (!(std::isfinite(s.sim.t_s) && s.sim.t_s > 0.0)) return;
  try {
    s.disturbance.table = std::make_shared<const DisturbanceTable>(read_disturbance_table(file, s.sim.t_s, s.disturbance));
  } catch (const ScenarioError& e) {
    throw ScenarioError(std::string("--disturbance-table: ") + e.what());
  }
}

// Resolves the scenario: embedded defaults, then the file, then the flags.
Scenario resolve(const ScenarioArgs& a, const CLI::App& cmd, KeyOrigins& origins) {
  Scenario s;
  if (!a.config.empty()) s = load_scenario(a.config, s, origins);
  auto given = [&cmd](const char* name) { return cmd.get_option(name)->count() > 0; };
  if (given("--plant")) {
    s.sim.plant = parse_choice<PlantKind>("--plant", a.plant, {{"hybrid", PlantKind::hybrid}, {"euler", PlantKind::euler}});
    origins["simulation.plant"] = "--plant";
  }
  if (given("--integrator")) {
    s.sim.integrator = parse_choice<IntegratorKind>("--integrator", a.integrator,
                                    {{"cvode", IntegratorKind::cvode}, {"arkode", IntegratorKind::arkode},
                                     {"rk4", IntegratorKind::rk4}});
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
  if (given("--design-model")) {
    s.controller.design_model = parse_choice<DesignModel>(
        "--design-model", a.design_model, {{"euler", DesignModel::euler}, {"zoh", DesignModel::zoh}});
    origins["controller.design_model"] = "--design-model";
  }
  if (given("--gains")) {
    // A preset replaces every gain, including those the file set one by one; --gain
    // flags are applied after it (README).
    try {
      apply_gain_preset(s, a.gains);
    } catch (const ScenarioError& e) {
      throw ScenarioError(std::string("--gains: ") + e.what());
    }
    for (auto it = origins.begin(); it != origins.end();) {
      it = it->first.rfind("gains.", 0) == 0 ? origins.erase(it) : std::next(it);
    }
    origins["gains.preset"] = "--gains";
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
  // Numeric flags: the flag, its value, the scenario field it sets and that field's key.
  const struct {
    const char* flag;
    double value;
    double* field;
    const char* key;
  } numeric[] = {{"--ts", a.ts, &s.sim.t_s, "simulation.t_s"},
                 {"--T", a.flight_time, &s.sim.T, "simulation.T"},
                 {"--rtol", a.rtol, &s.solver.rtol, "solver.rtol"},
                 {"--atol", a.atol, &s.solver.atol, "solver.atol"}};
  for (const auto& n : numeric) {
    if (!given(n.flag)) continue;
    if (!std::isfinite(n.value)) {  // "1e400", "inf", "nan": CLI11 converts them without a word
      const auto& raw = cmd.get_option(n.flag)->results();
      throw ScenarioError(std::string(n.flag) + ": '" + (raw.empty() ? std::string("?") : raw.back()) +
                          "' is not a finite number within the range of a double");
    }
    *n.field = n.value;
    origins[n.key] = n.flag;
  }
  if (const CLI::Option* o = cmd.get_option_no_throw("--disturbance-table"); o && o->count() > 0) {
    apply_disturbance_table_flag(a.disturbance_table, s, origins);
  }
  validate(s, origins);
  return s;
}

// Bytes of trajectory.csv per sample (measured: 740 on the paper's flight) with a margin.
constexpr double kCsvBytesPerSample = 800.0;
// The report's output (measured on the paper's grid: about 40 MiB) with a margin.
constexpr double kReportBytes = 64.0 * 1048576.0;

// Creates the output directory and checks, before any work, that it can be written and
// has room for about `bytes` of output (`what` names the output in the message).
void prepare_out_dir(const std::filesystem::path& dir, double bytes, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    const bool file = fs::exists(dir) && !fs::is_directory(dir);
    throw ScenarioError("--out: cannot create directory '" + dir.string() + "': " +
                        (file ? std::string("a file of that name exists") : ec.message()));
  }
  const fs::path probe = dir / ".vtolverify-write-test";
  try {
    write_file_atomic(probe, "ok\n");
  } catch (const std::exception& e) {
    throw ScenarioError("--out: directory '" + dir.string() + "' is not writable: " + e.what());
  }
  fs::remove(probe, ec);
  try {
    check_free_space(dir, bytes, what);
  } catch (const std::exception& e) {
    throw ScenarioError(std::string("--out: ") + e.what());
  }
}

// prepare_out_dir for one run's trajectory.csv and summary.json.
void prepare_run_dir(const std::filesystem::path& dir, const Scenario& s) {
  prepare_out_dir(dir, kCsvBytesPerSample * static_cast<double>(s.sample_count()) + 65536.0, "trajectory.csv");
}

// Writes one run's trajectory.csv and summary.json into `dir`: kExitOk, or kExitWriteFailed
// with the reason on stderr.
int write_run(const std::filesystem::path& dir, const Trajectory& traj, const nlohmann::json& summary) {
  try {
    write_file_atomic(dir / "trajectory.csv", trajectory_csv(traj));
    write_file_atomic(dir / "summary.json", summary.dump(2) + "\n");
  } catch (const std::exception& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitWriteFailed;
  }
  return kExitOk;
}

void print_summary(const Scenario& s, const Trajectory& traj, const Metrics& m,
                   const std::string& out) {
  std::printf("vtolverify simulate: plant=%s controller=%s gains=%s t_s=%g s feedforward=%s design-model=%s\n",
              to_string(s.sim.plant), to_string(s.controller.type), s.gains_preset.c_str(),
              s.sim.t_s, to_string(s.controller.feedforward), to_string(s.controller.design_model));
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

struct ReplayArgs {
  std::string dir;
  long run = -1;
};

// A row's fields that a replay must reproduce: all but the wall time and the checksum.
std::string comparable(const RunRow& r) {
  RunRow x = r;
  x.wall_s = 0.0;
  const std::string line = format_run_row(x);
  return line.substr(0, line.rfind(','));
}

// simulate --replay DIR --run ID: the run's exact scenario from the campaign recorded in
// DIR, its trajectory and summary written to --out, and its row compared with runs.csv.
int cmd_replay(const ReplayArgs& rp, const std::string& out_dir, const CLI::App& cmd) {
  Campaign c;
  Scenario s;
  try {
    for (const CLI::Option* o : cmd.get_options()) {
      const std::string n = o->get_name();
      if (o->count() > 0 && n != "--replay" && n != "--run" && n != "--out") {
        throw ScenarioError(n + " cannot be combined with --replay: the run's scenario comes from the campaign");
      }
    }
    if (rp.run < 0) throw ScenarioError("--replay needs --run ID (a run index of DIR/runs.csv)");
    c = load_campaign_dir(rp.dir);
    if (rp.run >= c.run_count()) {
      throw ScenarioError("--run " + std::to_string(rp.run) + ": the campaign in '" + rp.dir + "' has runs 0.." +
                          std::to_string(c.run_count() - 1));
    }
    s = run_scenario(c, rp.run);
    if (g_dry_run) return kExitOk;
    prepare_run_dir(out_dir, s);
  } catch (const ScenarioError& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  Trajectory traj;
  try {
    traj = simulate(s);
  } catch (const std::exception& e) {
    std::cerr << "vtolverify: error: the simulation could not start: " << e.what() << "\n";
    return kExitRunFailed;
  }
  const Metrics m = compute_metrics(traj);
  if (traj.status == RunStatus::interrupted) {  // nothing to compare: write what was flown
    nlohmann::json summary = summary_json(s, traj, m);
    summary["campaign"] = {{"dir", rp.dir}, {"run", rp.run}, {"matches_recorded_row", nullptr}};
    if (const int rc = write_run(out_dir, traj, summary); rc != kExitOk) return rc;
    print_summary(s, traj, m, out_dir);
    return interrupted_exit_status(stop_signal());
  }
  const RunRow row = execute_run(c, rp.run);
  std::optional<RunRow> recorded;
  for (const RunRow& r : read_runs(std::filesystem::path(rp.dir) / "runs.csv")) {
    if (r.run == rp.run) {
      recorded = r;
      break;
    }
  }
  nlohmann::json summary = summary_json(s, traj, m);
  summary["campaign"] = {{"dir", rp.dir}, {"run", rp.run}, {"cell", row.cell}, {"sample", row.sample},
                         {"seed", row.seed}, {"recorded", recorded.has_value()},
                         {"matches_recorded_row", recorded ? nlohmann::json(comparable(*recorded) == comparable(row))
                                                           : nlohmann::json(nullptr)}};
  if (const int rc = write_run(out_dir, traj, summary); rc != kExitOk) return rc;
  print_summary(s, traj, m, out_dir);
  if (!recorded) {
    std::printf("run %ld (seed %llu) is not recorded in %s/runs.csv yet; nothing to compare\n", rp.run,
                static_cast<unsigned long long>(row.seed), rp.dir.c_str());
  } else if (comparable(*recorded) == comparable(row)) {
    std::printf("replay of run %ld (seed %llu) reproduces its runs.csv row exactly (wall time aside)\n", rp.run,
                static_cast<unsigned long long>(row.seed));
  } else {
    std::printf("replay of run %ld DIFFERS from its runs.csv row:\n  recorded: %s\n  replayed: %s\n", rp.run,
                comparable(*recorded).c_str(), comparable(row).c_str());
    return kExitRunFailed;
  }
  return traj.status == RunStatus::ok ? kExitOk : kExitRunFailed;
}

struct CampaignArgs {
  std::string config, out;
  int jobs = 0;
  bool no_figures = false, quiet = false, mpi = false;
};

int cmd_campaign(const CampaignArgs& a) {
  Campaign c;
  try {
    if (a.jobs < 0) throw ScenarioError("--jobs: must be >= 0 (0: all cores), got " + std::to_string(a.jobs));
    c = load_campaign(a.config);
  } catch (const ScenarioError& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  if (a.mpi && !campaign_mpi_available()) {
    std::cerr << "vtolverify: error: --mpi: this vtolverify was built without MPI; configure with -DVTOLVERIFY_MPI=ON\n";
    return kExitBadInput;
  }
  if (g_dry_run) return kExitOk;
  if (!a.mpi) {
    std::fprintf(stderr, "campaign %s: %ld cells x %ld samples = %ld runs\n", c.name.c_str(), c.cell_count(), c.samples,
                 c.run_count());
  }
  CampaignOutcome o;
  try {
    CampaignOptions opts;
    opts.jobs = a.jobs;
    opts.progress = !a.quiet;
    opts.figures = !a.no_figures;
    if (a.mpi) {
      bool root = true;
      o = run_campaign_mpi(c, a.out, opts, root);
      if (!root) return kExitOk;  // rank 0 reports
    } else {
      o = run_campaign(c, a.out, opts);
    }
  } catch (const ScenarioError& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitWriteFailed;
  }
  std::printf("vtolverify campaign: %ld runs (%ld already recorded, %ld run now, %ld of them failed flights) in %.1f s",
              o.total, o.skipped, o.ran, o.failed_runs, o.wall_s);
  if (o.ran > 0 && o.wall_s > 0) std::printf("; %.3g simulated samples/s", static_cast<double>(o.samples_simulated) / o.wall_s);
  if (o.interrupted_by) {
    std::printf("\ninterrupted: %ld of %ld runs are recorded in %s/runs.csv; cells.csv, cells.json and campaign.md "
                "summarise them, marked incomplete (no figures). Run the same command again to resume.\n",
                o.skipped + o.ran, o.total, a.out.c_str());
    return interrupted_exit_status(o.interrupted_by);
  }
  std::printf("\nwrote %s/runs.csv, cells.csv, cells.json, campaign.md and figures/\n", a.out.c_str());
  for (const std::string& m : o.missing_figures) std::fprintf(stderr, "vtolverify: figure missing: %s\n", m.c_str());
  return o.missing_figures.empty() ? kExitOk : kExitFiguresMissing;
}

int cmd_simulate(const ScenarioArgs& a, const std::string& out_dir, const CLI::App& cmd) {
  KeyOrigins origins;
  Scenario s;
  try {
    s = resolve(a, cmd, origins);
    if (g_dry_run) return kExitOk;
    prepare_run_dir(out_dir, s);
  } catch (const ScenarioError& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  Trajectory traj;
  try {
    traj = simulate(s);
  } catch (const std::bad_alloc&) {
    std::cerr << "vtolverify: error: out of memory while simulating " << s.sample_count() << " samples\n";
    return kExitRunFailed;
  } catch (const std::exception& e) {  // SUNDIALS could not be set up
    std::cerr << "vtolverify: error: the simulation could not start: " << e.what() << "\n";
    return kExitRunFailed;
  }
  const Metrics m = compute_metrics(traj);
  if (const int rc = write_run(out_dir, traj, summary_json(s, traj, m)); rc != kExitOk) return rc;
  print_summary(s, traj, m, out_dir);
  if (traj.status == RunStatus::interrupted) return interrupted_exit_status(stop_signal());
  return traj.status == RunStatus::ok ? kExitOk : kExitRunFailed;
}

std::string slurp_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct CheckGainsArgs {
  std::string json, sweep;
  std::string k1_sign = "theorem";  // which reading of the k_z1 sign condition counts (errata E10)
  bool max_ts = false;
};

// Whether a condition counts toward the exit status: not if it is information or bears only
// on the other law (errata E24); of the two readings of the k_z1 sign condition only the
// selected one does; the rest is shown as information.
bool counts(const Condition& c, const std::string& k1_sign, ControllerType law) {
  if (c.informational || !bears_on(c.laws, law)) return false;
  if (c.channel != "z") return true;
  if (c.id == "k1_theorem") return k1_sign == "theorem";
  if (c.id == "k1_proof") return k1_sign == "proof";
  return true;
}

std::string fmt_num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// A radius within 1e-5 of 1 needs ten digits to show on which side of 1 it lies.
std::string fmt_value(const Condition& c, double v) {
  if (c.id.find("spectral_radius") == std::string::npos || std::abs(c.value - 1.0) > 1e-5) return fmt_num(v);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// The table, then the notes that carry a number or a warning: the cascade's decay rates,
// radii equal to 1 within rounding, and every failing condition's meaning.
void print_conditions(const std::vector<Condition>& conds, const std::string& k1_sign, ControllerType law) {
  std::printf("%-6s %-29s %-27s %5s %13s %3s %13s %13s  %s\n", "chan", "condition", "reference", "laws", "value",
              "", "limit", "margin", "result");
  for (const Condition& c : conds) {
    std::printf("%-6s %-29s %-27s %5s %13s %3s %13s %13s  %s\n", c.channel.c_str(), c.id.c_str(),
                c.reference.c_str(), c.laws.c_str(), fmt_value(c, c.value).c_str(), c.relation.c_str(),
                c.limit ? fmt_num(*c.limit).c_str() : "undefined",
                c.limit ? fmt_num(c.margin).c_str() : "-",
                !counts(c, k1_sign, law) ? (c.pass ? "pass (info)" : "fail (info)") : (c.pass ? "pass" : "FAIL"));
  }
  std::printf("\nlaws: the law a condition bears on (sgn: DTSMC (35), (63)-(65); tanh: DTQSMC (33), (57)-(59); "
              "errata E24); this scenario flies %s\n",
              law == ControllerType::dtsmc ? "sgn (dtsmc)" : "tanh (dtqsmc)");
  for (const Condition& c : conds) {
    const bool show = c.id.rfind("cascade_", 0) == 0 || c.note.find("marginal") != std::string::npos ||
                      (!c.pass && !c.note.empty());
    if (show) std::printf("  %s.%s: %s\n", c.channel.c_str(), c.id.c_str(), c.note.c_str());
  }
}

nlohmann::json conditions_json(const std::vector<Condition>& conds) {
  nlohmann::json arr = nlohmann::json::array();
  for (const Condition& c : conds) arr.push_back(to_json(c));
  return arr;
}

// --sweep-ts MIN:MAX:COUNT, COUNT >= 2 points evenly spaced.
std::vector<double> parse_sweep(const std::string& spec) {
  const auto a = spec.find(':'), b = spec.rfind(':');
  auto bad = [&] { return ScenarioError("--sweep-ts: expected MIN:MAX:COUNT with 0 < MIN < MAX and COUNT >= 2, got '" + spec + "'"); };
  if (a == std::string::npos || a == b) throw bad();
  double lo = 0, hi = 0;
  long n = 0;
  try {
    std::size_t u1 = 0, u2 = 0, u3 = 0;
    const std::string s1 = spec.substr(0, a), s2 = spec.substr(a + 1, b - a - 1), s3 = spec.substr(b + 1);
    lo = std::stod(s1, &u1);
    hi = std::stod(s2, &u2);
    n = std::stol(s3, &u3);
    if (u1 != s1.size() || u2 != s2.size() || u3 != s3.size()) throw bad();
  } catch (const std::logic_error&) {
    throw bad();
  }
  if (!(lo > 0 && hi > lo && n >= 2 && n <= 100000 && std::isfinite(hi))) throw bad();
  std::vector<double> grid(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) grid[static_cast<std::size_t>(i)] = lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n - 1);
  return grid;
}

// --max-ts: the range searched, the grid's spacing and the edges' tolerance (s). From 10 us
// (below every t_s a flight computer runs) to 100 ms (beyond every admissible t_s of (84),
// (86): t_s lambda < 2 ends them by 40 ms); a grid step of 0.1 ms, edges bisected to 0.1 us.
constexpr double kMaxTsMin = 1e-5, kMaxTsMax = 0.1, kMaxTsStep = 1e-4, kMaxTsTol = 1e-7;

// The end of the admissible interval that starts at kMaxTsMin, per channel, for the law
// derived on `dm`, on the ZOH model; "none" when kMaxTsMin is not admissible.
nlohmann::json max_ts_of(const Scenario& base, DesignModel dm) {
  Scenario s = base;
  s.controller.design_model = dm;
  nlohmann::json out = nlohmann::json::object();
  for (const TsAdmissibility& a : admissible_ts(s, LoopModel::zoh, kMaxTsMin, kMaxTsMax, kMaxTsStep, kMaxTsTol)) {
    if (a.channel == "all") continue;
    const bool none = a.admissible.empty() || a.admissible.front().lo > kMaxTsMin;
    const bool open_end = !none && a.admissible.front().hi >= kMaxTsMax;
    out[a.channel] = {{"largest_ts", none ? nlohmann::json(nullptr) : nlohmann::json(a.admissible.front().hi)},
                      {"result", none ? "none" : (open_end ? "at_least_t_max" : "edge")},
                      {"first_failing", a.first_failing}};
  }
  return out;
}

nlohmann::json print_max_ts(const Scenario& s) {
  const nlohmann::json eu = max_ts_of(s, DesignModel::euler), zo = max_ts_of(s, DesignModel::zoh);
  std::printf("\nLargest t_s up to which the gains stay admissible on the ZOH model, from %g s, searched to %g s "
              "(grid %g s, edges to %g s):\n%-6s %-16s %-16s %s\n", kMaxTsMin, kMaxTsMax, kMaxTsStep, kMaxTsTol, "chan",
              "euler design", "zoh design", "first failing (euler | zoh)");
  auto cell = [](const nlohmann::json& c) {
    const std::string r = c["result"];
    return r == "none" ? std::string("none") : r == "at_least_t_max" ? ">= " + fmt_num(kMaxTsMax) : fmt_num(c["largest_ts"]);
  };
  for (const char* ch : kChannelNames) {
    std::printf("%-6s %-16s %-16s %s | %s\n", ch, cell(eu[ch]).c_str(), cell(zo[ch]).c_str(),
                eu[ch]["first_failing"].get<std::string>().c_str(), zo[ch]["first_failing"].get<std::string>().c_str());
  }
  return {{"t_min", kMaxTsMin}, {"t_max", kMaxTsMax}, {"step", kMaxTsStep}, {"tol", kMaxTsTol}, {"model", "zoh"},
          {"euler", eu}, {"zoh", zo}};
}

int cmd_check_gains(const ScenarioArgs& a, const CheckGainsArgs& cg, const CLI::App& cmd) {
  KeyOrigins origins;
  Scenario s;
  std::vector<double> grid;
  try {
    s = resolve(a, cmd, origins);
    if (!cg.sweep.empty()) grid = parse_sweep(cg.sweep);
    if (cg.k1_sign != "theorem" && cg.k1_sign != "proof") {
      throw ScenarioError("--k1-sign: '" + cg.k1_sign + "' is not one of: theorem, proof");
    }
  } catch (const ScenarioError& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  const std::vector<Condition> conds = check_gains(s);
  if (g_dry_run) return kExitOk;  // the conditions are computed (cheap), not printed
  if (s.controller.velocity_error == VelocityError::backward_difference) {
    std::printf("note: velocity_error = backward-difference adds a state to each loop; the spectral radii below "
                "are those of the measured-velocity law\n");
  }
  std::printf("vtolverify check-gains: gains=%s t_s=%g s, d = (%g, %g, %g, %g) from the disturbance model\n",
              s.gains_preset.c_str(), s.sim.t_s, s.disturbance.bounds()[0], s.disturbance.bounds()[1],
              s.disturbance.bounds()[2], s.disturbance.bounds()[3]);
  const ControllerType law = s.controller.type;
  print_conditions(conds, cg.k1_sign, law);
  bool all = true;
  for (const Condition& c : conds) all = all && (c.pass || !counts(c, cg.k1_sign, law));
  nlohmann::json arr = conditions_json(conds);
  for (std::size_t i = 0; i < conds.size(); ++i) arr[i]["counts_for_exit_status"] = counts(conds[i], cg.k1_sign, law);
  nlohmann::json j = {{"gains", s.gains_preset}, {"ts", s.sim.t_s}, {"k1_sign", cg.k1_sign}, {"controller", to_string(law)},
                      {"all_pass", all}, {"conditions", arr}};
  if (!grid.empty()) {
    std::printf("\nLargest t_s in [%g, %g] (%zu points) up to which each condition holds:\n", grid.front(),
                grid.back(), grid.size());
    nlohmann::json sweep = nlohmann::json::array();
    for (std::size_t i = 0; i < conds.size(); ++i) {
      // Scanning up from MIN: the last t_s before the condition first fails.
      std::optional<double> best;
      for (double t : grid) {
        Scenario st = s;
        st.sim.t_s = t;
        if (!check_gains(st)[i].pass) break;
        best = t;
      }
      std::printf("%-6s %-29s %s\n", conds[i].channel.c_str(), conds[i].id.c_str(),
                  best ? fmt_num(*best).c_str() : "none");
      sweep.push_back({{"channel", conds[i].channel}, {"id", conds[i].id},
                       {"largest_ts", best ? nlohmann::json(*best) : nlohmann::json(nullptr)}});
    }
    j["sweep_ts"] = sweep;
  }
  if (cg.max_ts) j["max_ts"] = print_max_ts(s);
  if (!cg.json.empty()) {
    try {
      write_file_atomic(cg.json, j.dump(2) + "\n");
    } catch (const std::exception& e) {
      std::cerr << "vtolverify: error: " << e.what() << "\n";
      return kExitWriteFailed;
    }
  }
  std::printf("\n%s\n", all ? "all conditions hold" : "some conditions FAIL");
  return all ? kExitOk : kExitRunFailed;
}

// The keys the report's grid varies. A flag setting one is refused (ScenarioError); a file
// setting them (a tuned.toml, say) keeps its vehicle for the grid, and its own case is
// returned, to be flown as given in section 5d; `s` gets the defaults of those keys.
// `first` receives the first such key with where it was set.
std::optional<Scenario> split_own_case(Scenario& s, const KeyOrigins& origins, std::string& first) {
  for (const auto& [key, from] : origins) {
    if (key.rfind("gains.", 0) != 0 && key != "simulation.t_s" && key != "simulation.plant" &&
        key != "controller.type" && key != "controller.feedforward" && key != "controller.design_model") {
      continue;
    }
    if (from.rfind("--", 0) == 0) {
      throw ScenarioError("'" + key + "' (set at " + from + ") is varied by the report's grid "
                          "(gain sets, t_s, plant, controller, feed-forward, design model in the Repair section); "
                          "use simulate or check-gains for it, or set it in a --config file to have that case "
                          "flown in section 5d");
    }
    if (first.empty()) first = key + " (" + from + ")";
  }
  if (first.empty()) return std::nullopt;
  const Scenario own = s, d;  // the grid's cells start from the defaults of what they vary
  s.controller.gains = d.controller.gains;
  s.gains_preset = d.gains_preset;
  s.sim.t_s = d.sim.t_s;
  s.sim.plant = d.sim.plant;
  s.controller.type = d.controller.type;
  s.controller.feedforward = d.controller.feedforward;
  s.controller.design_model = d.controller.design_model;
  return own;
}

int cmd_report(const ScenarioArgs& a, const std::string& out_dir, int jobs, bool no_robustness, const CLI::App& cmd) {
  KeyOrigins origins;
  Scenario s;
  std::optional<Scenario> own;  // a file's own case, flown in section 5d
  std::string from_file;        // the first key of the grid's the file sets, with its place
  try {
    s = resolve(a, cmd, origins);
    own = split_own_case(s, origins, from_file);
    if (jobs < 0) throw ScenarioError("--jobs: must be >= 0 (0: all cores), got " + std::to_string(jobs));
    if (g_dry_run) return kExitOk;
    prepare_out_dir(out_dir, kReportBytes, "the report");
    if (own) {
      std::fprintf(stderr, "vtolverify report: the file sets what the grid varies (%s, ...): the grid flies the "
                           "paper's gain sets on its vehicle, and its own case is flown as given in section 5d "
                           "(cell 'scenario')\n", from_file.c_str());
    }
  } catch (const ScenarioError& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  ReportData data;
  try {
    ReportOptions ro{jobs, true};
    ro.robustness.enabled = !no_robustness;
    ro.repair.own = own;
    data = run_report(s, ro);
  } catch (const std::exception& e) {
    std::cerr << "vtolverify: error: the report could not be computed: " << e.what() << "\n";
    return kExitRunFailed;
  }
  std::vector<FigureResult> figures;
  try {
    // An interrupted grid gets no figures: gnuplot would take longer than a second. After
    // a signal, render_report_figures only names each figure as not drawn.
    if (data.complete()) {
      if (!stop_requested()) std::fprintf(stderr, "drawing the figures with gnuplot...\n");
      figures = render_report_figures(data, out_dir, data.jobs);
    }
    write_report(data, out_dir, figures);
  } catch (const std::exception& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitWriteFailed;
  }
  if (!data.complete()) {
    std::fprintf(stderr,
                 "vtolverify report: interrupted after %zu of %zu cells; wrote an INCOMPLETE report of the finished "
                 "cells to %s (report.html, report.md, report.json); no findings, no figures. Run it again for the "
                 "complete report.\n",
                 data.cells_planned - data.not_run.size(), data.cells_planned, out_dir.c_str());
    return interrupted_exit_status(data.interrupted_by);
  }
  int missing = 0;
  for (const FigureResult& f : figures) {
    if (!f.ok) {
      ++missing;
      std::fprintf(stderr, "vtolverify: figure %s is missing: %s\n", f.name.c_str(), f.error.c_str());
    }
  }
  const nlohmann::json findings = nlohmann::json::parse(slurp_file(std::filesystem::path(out_dir) / "report.json"))["findings"];
  std::printf("vtolverify report: %zu flights in %.1f s on %d threads\n", data.runs.size(), data.wall_s, data.jobs);
  for (const auto& f : findings) {
    std::printf("  %-13s %s\n", f["verdict"].get<std::string>().c_str(), f["claim"].get<std::string>().c_str());
  }
  std::printf("wrote %s/report.html, report.md, report.json, the CSV of every table and %zu figures in figures/\n",
              out_dir.c_str(), figures.size() - static_cast<std::size_t>(missing));
  if (stop_requested()) {  // the grid finished, the figures were cut short
    std::printf("interrupted while drawing: the report is complete, %d figures are missing\n", missing);
    return interrupted_exit_status(stop_signal());
  }
  if (missing) {
    std::printf("%d of %zu figures are missing (reasons above and in the report); exit status 4\n", missing, figures.size());
    return kExitFiguresMissing;
  }
  return kExitOk;
}

int cmd_plot(const std::string& run_dir) {
  namespace fs = std::filesystem;
  std::string error;
  if (!fs::is_directory(run_dir)) {
    std::cerr << "vtolverify: error: run directory '" << run_dir << "' does not exist\n";
    return kExitBadInput;
  }
  if (g_dry_run) return kExitOk;
  const std::vector<Figure> figs = run_figures(fs::path(run_dir) / "trajectory.csv", error);
  if (figs.empty()) {
    std::cerr << "vtolverify: error: " << error << "\n";
    return kExitBadInput;
  }
  const fs::path dir = fs::path(run_dir) / "figures";
  std::error_code ec;
  fs::create_directories(dir, ec);
  const std::string gnuplot = find_gnuplot();
  int missing = 0;
  for (const Figure& f : figs) {
    FigureResult r;
    try {
      r = render_figure(f, dir, gnuplot);
    } catch (const std::exception& e) {
      std::cerr << "vtolverify: error: " << e.what() << "\n";
      return kExitWriteFailed;
    }
    if (r.ok) {
      std::string data;
      for (const std::string& d : r.data_files) data += ", " + d;
      std::printf("wrote %s/%s.png (.svg, .gp%s)\n", dir.c_str(), f.name.c_str(), data.c_str());
    } else {
      ++missing;
      std::fprintf(stderr, "vtolverify: figure %s is missing: %s\n", f.name.c_str(), r.error.c_str());
    }
  }
  return missing ? kExitFiguresMissing : kExitOk;
}

struct CertifyArgs {
  std::string out, channels = "z,phi,theta,psi";
  int jobs = 0, trials = 10, budget = 1500, window = 48;
  double outer_factor = 1.1;
  bool no_falsify = false;
};

// The `vtolverify simulate` command line that rebuilds the scenario of `a` (for the replay).
std::string replay_prefix(const ScenarioArgs& a) {
  std::string cmd = "vtolverify simulate";
  auto opt = [&](const char* flag, const std::string& v) {
    if (!v.empty()) cmd += std::string(" ") + flag + " " + v;
  };
  if (!a.config.empty()) opt("--config", std::filesystem::absolute(a.config).string());
  opt("--plant", a.plant);
  opt("--controller", a.controller);
  opt("--gains", a.gains);
  for (const std::string& g : a.gain_overrides) opt("--gain", g);
  if (a.ts > 0) opt("--ts", format_double(a.ts));
  opt("--feedforward", a.feedforward);
  opt("--design-model", a.design_model);
  if (a.rtol > 0) opt("--rtol", format_double(a.rtol));
  if (a.atol > 0) opt("--atol", format_double(a.atol));
  return cmd;
}

int cmd_certify(const ScenarioArgs& a, const CertifyArgs& ca, const CLI::App& cmd) {
  KeyOrigins origins;
  Scenario s;
  CertifyRunOptions o;
  try {
    s = resolve(a, cmd, origins);
    o.channels.clear();
    std::stringstream list(ca.channels);
    for (std::string name; std::getline(list, name, ',');) {
      const int c = channel_index(name);
      if (c == kChannelCount) throw ScenarioError("--channels: '" + name + "' is not one of z, phi, theta, psi");
      o.channels.push_back(c);
    }
    if (o.channels.empty()) throw ScenarioError("--channels: no channel given");
    if (ca.trials < 1 || ca.budget < 2 || ca.window < 1) {
      throw ScenarioError("--trials >= 1, --budget >= 2 and --window >= 1 are needed");
    }
    if (!(ca.outer_factor >= 1.0) || !std::isfinite(ca.outer_factor)) {
      throw ScenarioError("--outer-factor must be a finite number >= 1 (the hypothesis covers the nominal flight)");
    }
    if (g_dry_run) return kExitOk;
    prepare_out_dir(ca.out, kReportBytes, "certify");
  } catch (const ScenarioError& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  o.certificate.outer_envelope_factor = ca.outer_factor;
  o.falsify = !ca.no_falsify;
  o.falsifier.trials = ca.trials;
  o.falsifier.budget = ca.budget;
  o.falsifier.window = ca.window;
  o.falsifier.threads = ca.jobs > 0 ? ca.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  CertifyRun run;
  try {
    run = run_certify(s, o);
  } catch (const std::exception& e) {
    std::cerr << "vtolverify: error: the certificate could not be computed: " << e.what() << "\n";
    return kExitRunFailed;
  }
  try {
    write_certify(run, ca.out, replay_prefix(a));
  } catch (const std::exception& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitWriteFailed;
  }
  std::printf("%-6s %-11s %-11s %-11s %-11s %-8s %s\n", "chan", "Euler band", "nominal", "witness", "certified",
              "cert/wit", "verdict");
  bool contradiction = false;
  for (const ChannelVerdict& v : run.channels) {
    auto num = [](const std::optional<double>& x) { return x ? fmt_num(*x) : std::string("-"); };
    std::printf("%-6s %-11s %-11s %-11s %-11s %-8s %s\n", kChannelNames[v.channel], num(v.euler_band).c_str(),
                fmt_num(v.nominal_max).c_str(),
                num(v.falsifier ? std::optional<double>(v.falsifier->witness_band) : std::nullopt).c_str(),
                num(v.certificate.band).c_str(), num(v.tightness).c_str(), v.verdict.c_str());
    if (!v.certificate.band) std::printf("       undecided: %s\n", v.certificate.reason.c_str());
    contradiction = contradiction || v.contradiction;
  }
  std::printf("wrote %s/certify.md, certify.json and the witnesses in %.1f s\n", ca.out.c_str(), run.seconds);
  if (run.interrupted) {
    std::printf("interrupted: the falsifier's trials were cut short (certify.md says INCOMPLETE); run it again\n");
    return interrupted_exit_status(stop_signal());
  }
  if (contradiction) {
    std::fprintf(stderr, "vtolverify: a witness exceeds its certified band: the proof or the flight is wrong (see certify.md)\n");
    return kExitRunFailed;
  }
  return kExitOk;
}

struct TuneArgs {
  std::string out, objective = "band";
  bool free_lambda = false, no_certify = false;
  int budget = 2000;
  unsigned seed = 1;
};

// The search's options from the flags; throws ScenarioError on bad ones.
TuneRunOptions tune_options(const TuneArgs& ta) {
  TuneRunOptions o;
  o.search.objective = parse_choice<TuneObjective>("--objective", ta.objective,
                                                   {{"band", TuneObjective::band}, {"margin", TuneObjective::margin}});
  if (ta.budget < 1) throw ScenarioError("--budget: must be >= 1 evaluation per channel, got " + std::to_string(ta.budget));
  o.search.budget = ta.budget;
  o.search.seed = ta.seed;
  o.search.free_lambda = ta.free_lambda;
  o.certify = !ta.no_certify;
  return o;
}

void print_tune(const TuneRun& run) {
  std::printf("%-6s %-9s %13s %13s %13s %13s\n", "chan", "feasible", "lambda", "k1", "k2", "objective");
  for (const ChannelTune& c : run.result.channels) {
    const Gains& g = run.result.tuned.controller.gains;
    std::printf("%-6s %-9s %13s %13s %13s %13s\n", kChannelNames[c.channel], c.feasible ? "yes" : "NO",
                fmt_num(g.lambda[c.channel]).c_str(), fmt_num(g.k1[c.channel]).c_str(), fmt_num(g.k2[c.channel]).c_str(),
                c.feasible ? fmt_num(c.objective).c_str() : "-");
  }
}

int cmd_tune(const ScenarioArgs& a, const TuneArgs& ta, const CLI::App& cmd) {
  KeyOrigins origins;
  Scenario s;
  TuneRunOptions o;
  try {
    s = resolve(a, cmd, origins);
    o = tune_options(ta);
    if (g_dry_run) return kExitOk;
    prepare_out_dir(ta.out, kReportBytes, "tune");
  } catch (const ScenarioError& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  TuneRun run;
  std::vector<FigureResult> figs;
  try {
    run = run_tune(s, o);
  } catch (const std::exception& e) {
    std::cerr << "vtolverify: error: the tuning could not be computed: " << e.what() << "\n";
    return kExitRunFailed;
  }
  try {
    figs = write_tune(run, ta.out);
  } catch (const std::exception& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitWriteFailed;
  }
  print_tune(run);
  for (const FigureResult& f : figs) {
    if (!f.ok) std::fprintf(stderr, "vtolverify: figure %s is missing: %s\n", f.name.c_str(), f.error.c_str());
  }
  std::printf("wrote %s/tuned.toml, tune.md, tune.json and figures/ in %.1f s\n", ta.out.c_str(), run.seconds);
  if (run.interrupted) {
    std::printf("interrupted: the search or the certificates were cut short (tune.md says INCOMPLETE)\n");
    return interrupted_exit_status(stop_signal());
  }
  for (const ChannelTune& c : run.result.channels) {
    if (!c.feasible) std::fprintf(stderr, "tune: no admissible gains for %s: %s\n", kChannelNames[c.channel], c.reason.c_str());
  }
  return run.result.feasible ? kExitOk : kExitRunFailed;
}

}  // namespace

int run_cli(int argc, const char* const* argv) {
  CLI::App app{"vtolverify: sampled-data verification of the DTQSMC VTOL controller"};
  app.set_version_flag("--version", std::string("vtolverify ") + kVersion);
  app.require_subcommand(1);

  ScenarioArgs sim_args;
  std::string sim_out;
  CLI::App* sim = app.add_subcommand("simulate", "Run one flight and write trajectory.csv and summary.json");
  add_scenario_options(sim, sim_args);
  sim->add_option("--disturbance-table", sim_args.disturbance_table,
                  "CSV of per-sample disturbance values (k,t,delta_z,delta_phi,delta_theta,delta_psi; "
                  "docs/files.md): every channel of kind table, bounded by its amplitude");
  sim->add_option("--out", sim_out, "Output directory")->required();
  ReplayArgs replay;
  sim->add_option("--replay", replay.dir, "Re-run one run of the campaign in DIR exactly (with --run)");
  sim->add_option("--run", replay.run, "Run index for --replay (column `run` of DIR/runs.csv)");

  CampaignArgs camp;
  CLI::App* cmp = app.add_subcommand("campaign", "Run a campaign: every cell of a grid of axes, each run `samples` times");
  cmp->add_option("--config", camp.config, "Campaign TOML file (verification/campaigns/)")->required();
  cmp->add_option("--out", camp.out, "Output directory; an existing one of the same campaign is resumed")->required();
  cmp->add_option("--jobs", camp.jobs, "Threads (default 0: all cores)");
  cmp->add_flag("--no-figures", camp.no_figures, "Skip the heat maps and distributions");
  cmp->add_flag("--quiet", camp.quiet, "No progress bar");
  cmp->add_flag("--mpi", camp.mpi, "Distribute the runs over MPI ranks (under mpirun; needs -DVTOLVERIFY_MPI=ON); "
                                   "--jobs is then threads per rank, default 1");

  ScenarioArgs rep_args;
  std::string rep_out;
  int rep_jobs = 0;
  CLI::App* rep = app.add_subcommand("report", "Run every analysis on the paper's grid and write the verification report");
  add_scenario_options(rep, rep_args);
  rep->add_option("--out", rep_out, "Output directory")->required();
  rep->add_option("--jobs", rep_jobs, "Threads (default 0: all cores)");
  bool rep_no_robustness = false;
  rep->add_flag("--no-robustness", rep_no_robustness,
                "Skip the robustness searches (section 5b; about 350 flights, the offsets and x moves survived)");

  std::string plot_dir;
  CLI::App* plt = app.add_subcommand("plot", "Draw the figures of one simulate run from RUN_DIR/trajectory.csv into RUN_DIR/figures");
  plt->add_option("RUN_DIR", plot_dir, "Output directory of a simulate run")->required();

  ScenarioArgs cg_args;
  CheckGainsArgs cg;
  CLI::App* chk = app.add_subcommand("check-gains", "Evaluate the paper's gain conditions and the sampled-data spectral radii");
  add_scenario_options(chk, cg_args);
  chk->add_option("--json", cg.json, "Also write the conditions as JSON to FILE");
  chk->add_option("--k1-sign", cg.k1_sign,
                  "Which k_z1 sign condition counts for the exit status: theorem (k_z1 < -1, as printed) | "
                  "proof (k_z1 < 1); both are always shown (errata E10)");
  chk->add_flag("--max-ts", cg.max_ts, "Per channel and design model (euler, zoh): the largest t_s up to which the gains "
                                      "stay admissible on the ZOH model, searched in [1e-5, 0.1] s to 1e-7 s");
  chk->add_option("--sweep-ts", cg.sweep, "MIN:MAX:COUNT: per condition, the largest grid t_s up to which it holds from MIN");

  ScenarioArgs cert_args;
  CertifyArgs cert;
  CLI::App* crt = app.add_subcommand("certify", "Prove a band on |S| for every admissible disturbance on the scenario's plant, "
                                                "search the worst disturbance, and judge the paper's band");
  add_scenario_options(crt, cert_args);
  crt->add_option("--out", cert.out, "Output directory")->required();
  crt->add_option("--channels", cert.channels, "Comma-separated sliding channels (default z,phi,theta,psi)");
  crt->add_option("--jobs", cert.jobs, "Threads for the falsifier's trials (default 0: all cores)");
  crt->add_option("--trials", cert.trials, "Falsifier trials (ARCH-COMP: 10)");
  crt->add_option("--budget", cert.budget, "Simulations per trial (ARCH-COMP: 1500)");
  crt->add_option("--window", cert.window, "Samples of the searched signal before the target sample (default 48)");
  crt->add_option("--outer-factor", cert.outer_factor,
                  "The outer-loop hypothesis: this times the nominal flight's maxima (default 1.1)");
  crt->add_flag("--no-falsify", cert.no_falsify, "Certificates only");

  ScenarioArgs tune_args;
  TuneArgs tn;
  CLI::App* tun = app.add_subcommand("tune", "Search per channel the gains (k1, k2[, lambda]) admissible on the ZOH model "
                                             "with the smallest certified linear-part band or the largest stability margin");
  add_scenario_options(tun, tune_args);
  tun->add_option("--out", tn.out, "Output directory")->required();
  tun->add_option("--objective", tn.objective, "band (smallest band on |S|, default) | margin (largest 1 - rho)");
  tun->add_flag("--free-lambda", tn.free_lambda, "Search lambda too, in [lambda / 2, min(2 lambda, 1.99 / t_s)]");
  tun->add_option("--budget", tn.budget, "Objective evaluations per channel (default 2000)");
  tun->add_option("--seed", tn.seed, "Seed of the search (default 1)");
  tun->add_flag("--no-certify", tn.no_certify, "Skip the certificates and the flight of the result");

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
    std::cerr << "Run 'vtolverify --help' or 'vtolverify SUBCOMMAND --help' for usage.\n";
    return kExitBadInput;
  }
  if (sim->parsed() && !replay.dir.empty()) return cmd_replay(replay, sim_out, *sim);
  if (sim->parsed() && replay.run >= 0) {
    std::cerr << "vtolverify: error: --run needs --replay DIR\n";
    return kExitBadInput;
  }
  if (sim->parsed()) return cmd_simulate(sim_args, sim_out, *sim);
  if (cmp->parsed()) return cmd_campaign(camp);
  if (rep->parsed()) return cmd_report(rep_args, rep_out, rep_jobs, rep_no_robustness, *rep);
  if (plt->parsed()) return cmd_plot(plot_dir);
  if (chk->parsed()) return cmd_check_gains(cg_args, cg, *chk);
  if (crt->parsed()) return cmd_certify(cert_args, cert, *crt);
  if (tun->parsed()) return cmd_tune(tune_args, tn, *tun);
  return kExitBadInput;
}

int check_cli(int argc, const char* const* argv) {
  g_dry_run = true;
  int rc = kExitBadInput;
  try {
    rc = run_cli(argc, argv);
  } catch (...) {
    g_dry_run = false;
    throw;
  }
  g_dry_run = false;
  return rc;
}

}  // namespace vtol

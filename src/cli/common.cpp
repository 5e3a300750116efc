#include "cli/common.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>

#include "vtolverify/io/files.hpp"
#include "vtolverify/model/disturbance_table.hpp"
#include "vtolverify/output/run_output.hpp"

namespace vtol::cli {

namespace {
bool g_dry_run = false;
}  // namespace

bool dry_run() { return g_dry_run; }
void set_dry_run(bool on) { g_dry_run = on; }

void add_scenario_options(CLI::App* cmd, ScenarioArgs& a) {
  cmd->add_option("--config", a.config, "Scenario TOML file (default: the paper's case, embedded)");
  cmd->add_option("--plant", a.plant, "hybrid (CVODE + zero-order hold) | euler (design model (19)-(24))");
  cmd->add_option("--integrator", a.integrator, "Hybrid plant integrator: cvode | arkode (ERKStep) | rk4 (one step per sample)");
  cmd->add_option("--controller", a.controller, "dtqsmc (tanh, (33),(57)-(59)) | dtsmc (sgn, (35),(63)-(65))");
  cmd->add_option("--gains", a.gains, "Gain set: paper84 | paper86");
  cmd->add_option("--gain", a.gain_overrides, "Override one gain, NAME=VALUE (e.g. k_z2=2); repeatable");
  cmd->add_option("--set", a.settings,
                  "Set any scenario key as a TOML file would, KEY=VALUE (e.g. plant.m=2.5, "
                  "disturbance.z.amplitude=0.2, controller.type=dtsmc; docs/files.md); repeatable, "
                  "applied in order over --config and under the dedicated flags");
  cmd->add_option("--require", a.requirements,
                  "Require of the controller, KEY=VALUE, a key of [requirements] (damping_ratio, spectral_radius, "
                  "delay_margin, gain_margin_low, gain_margin_high, region; docs/files.md); repeatable, after --set");
  cmd->add_option("--ts", a.ts, "Sample time t_s (s)")->check(plain_number("t_s", "seconds"));
  cmd->add_option("--T", a.flight_time, "Flight time T (s)")->check(plain_number("T", "seconds"));
  cmd->add_option("--feedforward", a.feedforward, "as-printed | consistent (errata E6)");
  cmd->add_option("--design-model", a.design_model,
                  "euler (the paper's law) | zoh (derived on the exact zero-order-hold model; errata E28)");
  cmd->add_option("--rtol", a.rtol, "CVODE relative tolerance")->check(plain_number("the relative tolerance rtol", ""));
  cmd->add_option("--atol", a.atol, "CVODE absolute tolerance (state units)")
      ->check(plain_number("atol", "the state's units (m, rad, m/s, rad/s)"));
}

namespace {

// A unit suffix and its factor to the flag's unit, for the units flags have.
struct UnitSuffix {
  const char* unit;    // the flag's unit as plain_number names it
  const char* suffix;  // as a user writes it after the number
  double factor;
};
constexpr UnitSuffix kSuffixes[] = {
    {"seconds", "s", 1.0},     {"seconds", "sec", 1.0},  {"seconds", "ms", 1e-3}, {"seconds", "us", 1e-6},
    {"seconds", "\u00b5s", 1e-6}, {"seconds", "min", 60.0}, {"seconds", "h", 3600.0}, {"", "%", 0.01}};

}  // namespace

CLI::Validator plain_number(const std::string& what, const std::string& unit) {
  auto check = [what, unit](std::string& text) -> std::string {
    const char* begin = text.c_str();
    char* end = nullptr;
    const double v = std::strtod(begin, &end);
    if (end != begin && *end == '\0') return "";  // a plain number (range: checked in resolve)
    std::string msg = "'" + text + "' is not a number; " + what +
                      (unit.empty() ? std::string(" has no unit") : " is in " + unit) + ": write ";
    std::string suffix = end != begin ? std::string(end) : std::string();
    while (!suffix.empty() && suffix.front() == ' ') suffix.erase(0, 1);
    for (const UnitSuffix& u : kSuffixes) {
      if (end != begin && unit == u.unit && suffix == u.suffix) return msg + fmt_num(v * u.factor);
    }
    return msg + "a plain number";
  };
  return CLI::Validator(check, "");
}

namespace {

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

}  // namespace

// Resolves the scenario: embedded defaults, then the file, then the flags.
Scenario resolve(const ScenarioArgs& a, const CLI::App& cmd, KeyOrigins& origins) {
  Scenario s;
  if (!a.config.empty()) s = load_scenario(a.config, s, origins);
  for (const std::string& kv : a.settings) s = apply_scenario_setting(kv, s, origins);
  for (const std::string& kv : a.requirements) s = apply_scenario_setting("requirements." + kv, s, origins);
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
  // Sample times are in seconds: a t_s of a second or more is most likely milliseconds typed
  // as seconds (--ts 7 for 7 ms). A note, not an error: such a loop can be meant.
  if (s.sim.t_s >= 1.0) {
    const auto o = origins.find("simulation.t_s");
    std::fprintf(stderr, "vtolverify: note: t_s = %g s (%s): sample times are in seconds; %g ms would be --ts %g\n",
                 s.sim.t_s, o != origins.end() ? o->second.c_str() : "the scenario", s.sim.t_s, s.sim.t_s / 1000.0);
  }
  return s;
}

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

void begin_outputs() { start_output_record(); }

int finish_outputs(const std::filesystem::path& out, const std::string& command, const std::vector<std::string>& extra,
                   const std::vector<std::string>& supersedes) {
  try {
    for (const std::string& r : commit_manifest(out, command, extra, supersedes)) {
      std::fprintf(stderr, "vtolverify %s: removed %s, written by an earlier run and not by this one\n", command.c_str(),
                   (out / r).c_str());
    }
  } catch (const std::exception& e) {
    std::cerr << "vtolverify: error: " << e.what() << "\n";
    return kExitWriteFailed;
  }
  return kExitOk;
}

std::string fmt_num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string slurp_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The `vtolverify simulate` command line that rebuilds the scenario of `a` (for the replay),
// to be run from the output folder `out`: a scenario file is named relative to it, as the
// witness files beside it are, so that the folder replays wherever it is moved with its file.
std::string replay_prefix(const ScenarioArgs& a, const std::filesystem::path& out) {
  std::string cmd = "vtolverify simulate";
  auto opt = [&](const char* flag, const std::string& v) {
    if (!v.empty()) cmd += std::string(" ") + flag + " " + v;
  };
  if (!a.config.empty()) {
    const std::filesystem::path rel = std::filesystem::absolute(a.config).lexically_relative(std::filesystem::absolute(out));
    opt("--config", rel.empty() ? std::filesystem::absolute(a.config).string() : rel.string());
  }
  opt("--plant", a.plant);
  opt("--controller", a.controller);
  opt("--gains", a.gains);
  for (const std::string& g : a.gain_overrides) opt("--gain", g);
  for (const std::string& kv : a.settings) opt("--set", "'" + kv + "'");
  for (const std::string& kv : a.requirements) opt("--require", "'" + kv + "'");
  if (a.ts > 0) opt("--ts", format_double(a.ts));
  opt("--feedforward", a.feedforward);
  opt("--design-model", a.design_model);
  if (a.rtol > 0) opt("--rtol", format_double(a.rtol));
  if (a.atol > 0) opt("--atol", format_double(a.atol));
  return cmd;
}

}  // namespace vtol::cli

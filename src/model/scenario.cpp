#include "vtolverify/model/scenario.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <map>
#include <memory>
#include <numbers>
#include <set>
#include <sstream>
#include <utility>

#include <nlohmann/json.hpp>
#include <toml.hpp>

#include "model/toml_reader.hpp"
#include "vtolverify/model/disturbance_table.hpp"


namespace vtol {

long Scenario::sample_count() const { return std::lround(sim.T / sim.t_s); }

namespace {
using detail::TableReader;
using detail::type_name;
using detail::where;

const char* const kStateKeys[kStateDim] = {"x",     "y",     "z",         "phi",
                                           "theta", "psi",   "x_dot",     "y_dot",
                                           "z_dot", "phi_dot", "theta_dot", "psi_dot"};

// Gain names as the paper writes them; the pointer selects the field.
struct GainField {
  const char* name;
  double Gains::*scalar;
  std::array<double, kChannelCount> Gains::*array;
  int index;
};

const std::array<GainField, 16>& gain_fields() {
  static const std::array<GainField, 16> fields = {{
      {"lambda_x1", &Gains::lambda_x1, nullptr, 0},
      {"lambda_x2", &Gains::lambda_x2, nullptr, 0},
      {"lambda_y1", &Gains::lambda_y1, nullptr, 0},
      {"lambda_y2", &Gains::lambda_y2, nullptr, 0},
      {"lambda_z", nullptr, &Gains::lambda, kChZ},
      {"k_z1", nullptr, &Gains::k1, kChZ},
      {"k_z2", nullptr, &Gains::k2, kChZ},
      {"lambda_phi", nullptr, &Gains::lambda, kChPhi},
      {"k_phi1", nullptr, &Gains::k1, kChPhi},
      {"k_phi2", nullptr, &Gains::k2, kChPhi},
      {"lambda_theta", nullptr, &Gains::lambda, kChTheta},
      {"k_theta1", nullptr, &Gains::k1, kChTheta},
      {"k_theta2", nullptr, &Gains::k2, kChTheta},
      {"lambda_psi", nullptr, &Gains::lambda, kChPsi},
      {"k_psi1", nullptr, &Gains::k1, kChPsi},
      {"k_psi2", nullptr, &Gains::k2, kChPsi},
  }};
  return fields;
}

double& gain_ref(Gains& g, const GainField& f) {
  return f.scalar ? g.*(f.scalar) : (g.*(f.array))[f.index];
}
double gain_value(const Gains& g, const GainField& f) {
  return f.scalar ? g.*(f.scalar) : (g.*(f.array))[f.index];
}

void read_segments(const toml::value& arr, const std::string& key, AxisPlan& plan,
                   KeyOrigins& origins) {
  if (!arr.is_array()) {
    throw ScenarioError(where(arr) + ": key '" + key +
                        "' must be an array of tables [[" + key + "]], got " + type_name(arr));
  }
  plan.segments.clear();
  int i = 0;
  for (const toml::value& item : arr.as_array()) {
    TableReader r(item, key + "[" + std::to_string(i) + "]", origins);
    Segment seg;
    seg.t_start = std::nan("");
    seg.t_end = std::nan("");
    seg.to = std::nan("");
    r.number("t_start", seg.t_start);
    r.number("t_end", seg.t_end);
    r.number("to", seg.to);
    for (const char* k : {"t_start", "t_end", "to"}) {
      if (!r.find(k)) {
        throw ScenarioError(where(item) + ": key '" + r.full(k) + "' is required");
      }
    }
    r.finish();
    plan.segments.push_back(seg);
    ++i;
  }
}

// After [disturbance] is read (the channels' kinds and amplitudes known): the file of
// `disturbance.table` (value `key`, nullptr when absent), relative to the scenario file's
// directory, read into s.disturbance.table; a table without a channel of kind table, or a
// channel of kind table without a table, is refused naming the key.
void read_table_key(const std::string& scenario_path, const toml::value* key, const std::string& file,
                    Scenario& s, const KeyOrigins& origins) {
  if (key) {
    if (!s.disturbance.has(DistKind::table)) {
      throw ScenarioError(where(*key) + ": key 'disturbance.table' names a file, but no channel has "
                          "kind = \"table\" to take its values");
    }
    const std::filesystem::path p(file);
    const std::string resolved = (p.is_absolute() ? p : std::filesystem::path(scenario_path).parent_path() / p).string();
    try {
      s.disturbance.table = std::make_shared<const DisturbanceTable>(read_disturbance_table(resolved, s.sim.t_s, s.disturbance));
    } catch (const ScenarioError& e) {
      throw ScenarioError(where(*key) + ": key 'disturbance.table': " + e.what());
    }
    return;
  }
  if (s.disturbance.table) return;  // from the base scenario
  for (int c = 0; c < kChannelCount; ++c) {
    if (s.disturbance.ch[c].kind != DistKind::table) continue;
    const std::string kind_key = std::string("disturbance.") + kChannelNames[c] + ".kind";
    const auto it = origins.find(kind_key);
    throw ScenarioError((it == origins.end() ? scenario_path : it->second) + ": key '" + kind_key +
                        "' is \"table\", but [disturbance] has no key 'table' naming the file of its values");
  }
}

}  // namespace

void apply_gain_preset(Scenario& s, const std::string& name) {
  if (name == "paper84") {
    s.controller.gains = Gains::paper84();
  } else if (name == "paper86") {
    s.controller.gains = Gains::paper86();
  } else {
    throw ScenarioError("unknown gain set '" + name + "'; expected one of: paper84, paper86");
  }
  s.gains_preset = name;
}

void set_gain(Scenario& s, const std::string& name, double value) {
  for (const GainField& f : gain_fields()) {
    if (name == f.name) {
      gain_ref(s.controller.gains, f) = value;
      return;
    }
  }
  std::string allowed;
  for (const GainField& f : gain_fields()) allowed += (allowed.empty() ? "" : ", ") + std::string(f.name);
  throw ScenarioError("unknown gain '" + name + "'; expected one of: " + allowed);
}

namespace {

// The keys of TOML document `root` (read from `path`, whose directory a relative
// disturbance.table is taken from) over `base`: load_scenario's reading, shared with --set.
Scenario read_scenario_root(const toml::value& root, const std::string& path, const Scenario& base, KeyOrigins& origins) {
  Scenario s = base;
  TableReader top(root, "", origins);

  if (const toml::value* t = top.table("simulation")) {
    TableReader r(*t, "simulation", origins);
    r.number("t_s", s.sim.t_s);
    r.number("T", s.sim.T);
    r.number("divergence_limit", s.sim.divergence_limit);
    r.choice("plant", s.sim.plant, {{"hybrid", PlantKind::hybrid}, {"euler", PlantKind::euler}});
    r.choice("integrator", s.sim.integrator,
             {{"cvode", IntegratorKind::cvode}, {"arkode", IntegratorKind::arkode},
              {"rk4", IntegratorKind::rk4}});
    long seed = 0;
    if (const toml::value* v = r.find("seed")) {
      r.integer("seed", seed);
      if (seed < 0) throw ScenarioError(where(*v) + ": key 'simulation.seed' must be >= 0, got " + std::to_string(seed));
      s.seed = static_cast<std::uint64_t>(seed);
    }
    r.finish();
  }
  if (const toml::value* t = top.table("arkode")) {
    TableReader r(*t, "arkode", origins);
    std::string table;
    if (r.string("table", table)) {
      if (!arkode_table_known(table)) {
        throw ScenarioError(where(*r.find("table")) + ": key 'arkode.table' has value '" + table +
                            "'; expected one of: rk4, zonneveld, dormand-prince, verner");
      }
      s.arkode.table = table;
    }
    long steps = s.arkode.steps;
    r.integer("steps", steps);
    if (steps < 1 || steps > 1000000) {
      throw ScenarioError(where(*r.find("steps")) + ": key 'arkode.steps' must be in [1, 1000000], got " + std::to_string(steps));
    }
    s.arkode.steps = static_cast<int>(steps);
    r.boolean("adaptive", s.arkode.adaptive);
    r.number("rtol", s.arkode.rtol);
    r.number("atol", s.arkode.atol);
    r.integer("max_steps", s.arkode.max_steps);
    r.finish();
  }
  if (const toml::value* t = top.table("timing")) {
    TableReader r(*t, "timing", origins);
    r.number("delay", s.timing.delay);
    r.number("jitter", s.timing.jitter);
    r.number("drop_probability", s.timing.drop_probability);
    r.finish();
  }
  if (const toml::value* t = top.table("sensor")) {
    TableReader r(*t, "sensor", origins);
    for (int g = 0; g < 4; ++g) {
      r.number((std::string("noise_") + kSensorGroups[g]).c_str(), s.sensor.noise_std[g]);
      r.number((std::string("quantum_") + kSensorGroups[g]).c_str(), s.sensor.quantum[g]);
    }
    r.finish();
  }
  if (const toml::value* t = top.table("controller_model")) {
    TableReader r(*t, "controller_model", origins);
    PlantParams m = s.model();
    r.number("m", m.m);
    r.number("g", m.g);
    r.number("I_x", m.I_x);
    r.number("I_y", m.I_y);
    r.number("I_z", m.I_z);
    r.finish();
    s.controller_model = m;
  }
  if (const toml::value* t = top.table("solver")) {
    TableReader r(*t, "solver", origins);
    r.number("rtol", s.solver.rtol);
    r.number("atol", s.solver.atol);
    r.integer("max_steps", s.solver.max_steps);
    r.finish();
  }
  if (const toml::value* t = top.table("plant")) {
    TableReader r(*t, "plant", origins);
    r.number("m", s.plant.m);
    r.number("g", s.plant.g);
    r.number("I_x", s.plant.I_x);
    r.number("I_y", s.plant.I_y);
    r.number("I_z", s.plant.I_z);
    r.finish();
  }
  if (const toml::value* t = top.table("controller")) {
    TableReader r(*t, "controller", origins);
    ControllerConfig& c = s.controller;
    r.choice("type", c.type,
             {{"dtqsmc", ControllerType::dtqsmc}, {"dtsmc", ControllerType::dtsmc}});
    r.choice("feedforward", c.feedforward,
             {{"as-printed", Feedforward::as_printed}, {"consistent", Feedforward::consistent}});
    r.choice("velocity_error", c.velocity_error,
             {{"measured", VelocityError::measured},
              {"backward-difference", VelocityError::backward_difference}});
    r.choice("desired_rate", c.desired_rate,
             {{"backward-difference", DesiredRate::backward_difference},
              {"zero", DesiredRate::zero}});
    r.choice("design_model", c.design_model, {{"euler", DesignModel::euler}, {"zoh", DesignModel::zoh}});
    r.finish();
  }
  if (const toml::value* t = top.table("gains")) {
    TableReader r(*t, "gains", origins);
    std::string preset;
    if (r.string("preset", preset)) {
      try {
        apply_gain_preset(s, preset);
      } catch (const ScenarioError& e) {
        throw ScenarioError(where(*r.find("preset")) + ": key 'gains.preset': " + e.what());
      }
    }
    for (const GainField& f : gain_fields()) {
      r.number(f.name, gain_ref(s.controller.gains, f));
    }
    r.finish();
  }
  if (const toml::value* t = top.table("saturation")) {
    TableReader r(*t, "saturation", origins);
    Saturation& sat = s.controller.saturation;
    r.boolean("enabled", sat.enabled);
    r.number("u_t_min", sat.u_t_min);
    r.number("u_t_max", sat.u_t_max);
    r.number("tau_max", sat.tau_max);
    r.finish();
  }
  if (const toml::value* t = top.table("disturbance")) {
    TableReader r(*t, "disturbance", origins);
    std::string table_file;
    const bool has_table_file = r.string("table", table_file);
    for (int c = 0; c < kChannelCount; ++c) {
      const toml::value* ct = r.table(kChannelNames[c]);
      if (!ct) continue;
      TableReader rc(*ct, std::string("disturbance.") + kChannelNames[c], origins);
      ChannelDisturbance& d = s.disturbance.ch[c];
      rc.choice("kind", d.kind,
                {{"none", DistKind::none}, {"sin", DistKind::sine},
                 {"cos", DistKind::cosine}, {"constant", DistKind::constant},
                 {"random", DistKind::random}, {"worst", DistKind::worst},
                 {"table", DistKind::table}});
      rc.number("amplitude", d.amplitude);
      rc.number("omega", d.omega);
      rc.finish();
    }
    r.finish();
    read_table_key(path, has_table_file ? r.find("table") : nullptr, table_file, s, origins);
  }
  if (const toml::value* t = top.table("initial_state")) {
    TableReader r(*t, "initial_state", origins);
    for (int i = 0; i < kStateDim; ++i) r.number(kStateKeys[i], s.initial_state[i]);
    r.finish();
  }
  if (const toml::value* t = top.table("mission")) {
    TableReader r(*t, "mission", origins);
    if (const toml::value* init = r.table("initial")) {
      TableReader ri(*init, "mission.initial", origins);
      for (int a = 0; a < 3; ++a) ri.number(kAxisNames[a], s.mission.axes[a].initial);
      ri.finish();
    }
    for (int a = 0; a < 3; ++a) {
      if (const toml::value* arr = r.find(kAxisNames[a])) {
        read_segments(*arr, std::string("mission.") + kAxisNames[a], s.mission.axes[a], origins);
      }
    }
    r.finish();
  }
  if (const toml::value* t = top.table("requirements")) {
    TableReader r(*t, "requirements", origins);
    for (const RequirementField& f : kRequirementFields) r.number(f.key, s.requirements.*f.member);
    r.finish();
  }
  top.finish();
  return s;
}

// The text of a TOML document setting `key` to `value`: the value as TOML writes it when
// it is one (a number, a boolean, a quoted string), otherwise as a string.
std::string setting_document(const std::string& key, const std::string& value) {
  std::string text = key + " = " + value + "\n";
  try {
    std::istringstream in(text);
    (void)toml::parse(in, "--set");
    return text;
  } catch (const std::exception&) {
  }
  std::string quoted = "\"";
  for (char ch : value) {
    if (ch == '"' || ch == '\\') quoted += '\\';
    quoted += ch;
  }
  return key + " = " + quoted + "\"\n";
}

}  // namespace

Scenario load_scenario(const std::string& path, const Scenario& base, KeyOrigins& origins) {
  const toml::value root = detail::parse_toml_text(detail::read_input_text(path, "scenario file"), path, "scenario file");
  return read_scenario_root(root, path, base, origins);
}

const char* scenario_key_unit(const std::string& key) {
  auto ends = [&key](const char* tail) {
    const std::string t(tail);
    return key.size() >= t.size() && key.compare(key.size() - t.size(), t.size(), t) == 0;
  };
  static const std::map<std::string, const char*> kUnits = {
      {"simulation.t_s", "s"}, {"simulation.T", "s"}, {"simulation.divergence_limit", "m"},
      {"plant.m", "kg"}, {"plant.g", "m/s^2"}, {"controller_model.m", "kg"}, {"controller_model.g", "m/s^2"},
      {"saturation.u_t_min", "N"}, {"saturation.u_t_max", "N"}, {"saturation.tau_max", "N*m"},
      {"disturbance.z.amplitude", "m/s^2"}, {"disturbance.phi.amplitude", "rad/s^2"},
      {"disturbance.theta.amplitude", "rad/s^2"}, {"disturbance.psi.amplitude", "rad/s^2"}};
  if (const auto it = kUnits.find(key); it != kUnits.end()) return it->second;
  if (ends(".I_x") || ends(".I_y") || ends(".I_z")) return "kg*m^2";
  if (ends(".omega")) return "rad/s";
  if (ends(".t_start") || ends(".t_end")) return "s";
  if (key.rfind("timing.", 0) == 0) return "fractions of t_s";
  for (const RequirementField& f : kRequirementFields) {
    if (key == std::string("requirements.") + f.key) return f.unit;
  }
  return "";
}

Scenario apply_scenario_setting(const std::string& setting, const Scenario& base, KeyOrigins& origins) {
  const auto eq = setting.find('=');
  std::string key = eq == std::string::npos ? setting : setting.substr(0, eq);
  while (!key.empty() && key.back() == ' ') key.pop_back();
  if (eq == std::string::npos || key.empty()) {
    throw ScenarioError("--set: expected KEY=VALUE (a scenario key as in a TOML file, e.g. plant.m=2.5), got '" +
                        setting + "'");
  }
  std::string value = setting.substr(eq + 1);
  while (!value.empty() && value.front() == ' ') value.erase(0, 1);
  // The reader's messages begin with "--set:1"; one line per document, so "--set" says it.
  auto rename = [](std::string m) {
    for (std::size_t at = m.find("--set:1"); at != std::string::npos; at = m.find("--set:1", at)) m.erase(at + 5, 2);
    return m;
  };
  toml::value root;
  try {
    std::istringstream in(setting_document(key, value));
    root = toml::parse(in, "--set");
  } catch (const std::exception& e) {
    throw ScenarioError("--set " + setting + ": '" + key + "' is not a scenario key (sections and names joined by "
                        "dots, e.g. plant.m, disturbance.z.amplitude): " + e.what());
  }
  const std::string unit = scenario_key_unit(key);
  KeyOrigins read;
  Scenario s;
  try {
    s = read_scenario_root(root, "--set", base, read);
  } catch (const ScenarioError& e) {
    std::string m = rename(e.what());
    if (!unit.empty() && m.find("must be a number") != std::string::npos) {
      m += "; " + key + " is in " + unit + ": write a plain number";
    }
    throw ScenarioError(m);
  }
  for (auto& [k, from] : read) origins[k] = rename(from);
  return s;
}

namespace {

// The table disturbance of the resolved scenario: every channel of kind table has a table,
// whose rows are spaced by simulation.t_s (within 1e-9 relative: flags may have changed t_s
// since the file was read) and whose values lie within the channels' final bounds d.
template <class Fail, class Num>
void validate_table(const Scenario& s, const KeyOrigins& origins, const Fail& fail, const Num& num) {
  const std::shared_ptr<const DisturbanceTable>& table = s.disturbance.table;
  for (int c = 0; c < kChannelCount; ++c) {
    if (s.disturbance.ch[c].kind == DistKind::table && !table) {
      fail(std::string("disturbance.") + kChannelNames[c] + ".kind",
           "kind \"table\" needs the key 'disturbance.table' naming the file of its values");
    }
  }
  if (!table || !s.disturbance.has(DistKind::table)) return;
  if (!(std::abs(table->t_s - s.sim.t_s) <= 1e-9 * s.sim.t_s)) {
    const auto it = origins.find("simulation.t_s");
    fail("disturbance.table", "the rows of '" + table->source + "' are spaced by t_s = " + num(table->t_s) +
                                  " s, but simulation.t_s = " + num(s.sim.t_s) + " s (set at " +
                                  (it == origins.end() ? std::string("default") : it->second) + ")");
  }
  for (int c = 0; c < kChannelCount; ++c) {
    const ChannelDisturbance& ch = s.disturbance.ch[c];
    if (ch.kind != DistKind::table) continue;
    for (std::size_t k = 0; k < table->rows.size(); ++k) {
      if (!(std::abs(table->rows[k][c]) <= std::abs(ch.amplitude))) {  // Assumption 1
        fail("disturbance.table", "'" + table->source + "' line " + std::to_string(k + 2) + ": delta_" +
                                      kChannelNames[c] + " = " + num(table->rows[k][c]) + " is beyond the bound d = " +
                                      num(std::abs(ch.amplitude)) + " (|disturbance." + kChannelNames[c] + ".amplitude|)");
      }
    }
  }
}

}  // namespace

void validate(const Scenario& s, const KeyOrigins& origins) {
  auto fail = [&](const std::string& key, const std::string& what) {
    const auto it = origins.find(key);
    const std::string from = it == origins.end() ? "default" : it->second;
    throw ScenarioError("invalid value for '" + key + "' (set at " + from + "): " + what);
  };
  auto num = [](double v) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
  };
  auto positive = [&](const std::string& key, double v, const char* unit) {
    if (!(std::isfinite(v) && v > 0.0)) fail(key, "must be > 0 " + std::string(unit) + ", got " + num(v));
  };
  auto finite = [&](const std::string& key, double v) {
    if (!std::isfinite(v)) fail(key, "must be finite, got " + num(v));
  };

  positive("simulation.T", s.sim.T, "s");
  positive("simulation.t_s", s.sim.t_s, "s");
  positive("simulation.divergence_limit", s.sim.divergence_limit, "m");
  if (s.sim.t_s >= s.sim.T) {
    fail("simulation.t_s", "must be < simulation.T = " + num(s.sim.T) + " s, got " + num(s.sim.t_s));
  }
  // The trajectory is held in memory, and so is its CSV text while it is written (at most
  // 900 B per sample, the size output.cpp reserves): refuse a run whose two would exceed
  // 4 GiB. Computed in double before any rounding, so a huge T / t_s cannot overflow.
  const double samples = std::round(s.sim.T / s.sim.t_s);
  const double bytes = samples * (static_cast<double>(kSampleBytes) + 900.0);
  constexpr double kMaxBytes = 4.0 * 1024 * 1024 * 1024;
  if (!(bytes <= kMaxBytes)) {
    const std::string key = origins.count("simulation.T") && !origins.count("simulation.t_s") ? "simulation.T" : "simulation.t_s";
    char msg[160];
    std::snprintf(msg, sizeof msg, "T / t_s = %.3g samples would need about %.3g MiB of memory for the trajectory and its CSV (limit 4096 MiB)",
                  samples, bytes / 1048576.0);
    fail(key, msg);
  }
  positive("solver.rtol", s.solver.rtol, "");
  if (!(s.solver.rtol < 1.0)) fail("solver.rtol", "must be < 1 (a relative tolerance of 100 % is none), got " + num(s.solver.rtol));
  positive("solver.atol", s.solver.atol, "");
  if (s.solver.max_steps < 1) fail("solver.max_steps", "must be >= 1, got " + std::to_string(s.solver.max_steps));

  if (s.sim.integrator == IntegratorKind::arkode) {
    if (s.arkode.adaptive) {
      positive("arkode.rtol", s.arkode.rtol, "");
      if (!(s.arkode.rtol < 1.0)) fail("arkode.rtol", "must be < 1, got " + num(s.arkode.rtol));
      positive("arkode.atol", s.arkode.atol, "");
      if (!arkode_table_embedded(s.arkode.table)) {
        fail("arkode.table", "adaptive mode needs a table with an embedded error estimate; '" + s.arkode.table +
                                 "' has none (zonneveld, dormand-prince, verner)");
      }
    }
    if (s.arkode.max_steps < 1) fail("arkode.max_steps", "must be >= 1, got " + std::to_string(s.arkode.max_steps));
  }
  const TimingEffects& tm = s.timing;
  auto fraction = [&](const std::string& key, double v, double hi) {
    if (!(std::isfinite(v) && v >= 0.0 && v < hi)) fail(key, "must be in [0, " + num(hi) + "), got " + num(v));
  };
  fraction("timing.delay", tm.delay, 1.0);
  fraction("timing.jitter", tm.jitter, 0.5);
  fraction("timing.drop_probability", tm.drop_probability, 1.0);
  if (!(tm.delay + 2.0 * tm.jitter < 1.0)) {
    fail("timing.jitter", "delay + 2 jitter must be < 1 so that each input is applied before the next "
                          "sample is taken; got delay " + num(tm.delay) + " and jitter " + num(tm.jitter));
  }
  if (s.sim.plant == PlantKind::euler && (tm.delay > 0.0 || tm.jitter > 0.0)) {
    fail(tm.delay > 0.0 ? "timing.delay" : "timing.jitter",
         "computation delay and sampling jitter need the hybrid plant (the Euler design model has no "
         "time between samples)");
  }
  for (int g = 0; g < 4; ++g) {
    const std::string n = std::string("sensor.noise_") + kSensorGroups[g];
    const std::string q = std::string("sensor.quantum_") + kSensorGroups[g];
    if (!(std::isfinite(s.sensor.noise_std[g]) && s.sensor.noise_std[g] >= 0.0)) fail(n, "must be >= 0, got " + num(s.sensor.noise_std[g]));
    if (!(std::isfinite(s.sensor.quantum[g]) && s.sensor.quantum[g] >= 0.0)) fail(q, "must be >= 0, got " + num(s.sensor.quantum[g]));
  }
  if (s.controller_model) {
    positive("controller_model.m", s.controller_model->m, "kg");
    positive("controller_model.I_x", s.controller_model->I_x, "kg*m^2");
    positive("controller_model.I_y", s.controller_model->I_y, "kg*m^2");
    positive("controller_model.I_z", s.controller_model->I_z, "kg*m^2");
    if (!(std::isfinite(s.controller_model->g) && s.controller_model->g >= 0.0)) {
      fail("controller_model.g", "must be >= 0 m/s^2, got " + num(s.controller_model->g));
    }
  }

  positive("plant.m", s.plant.m, "kg");
  positive("plant.I_x", s.plant.I_x, "kg*m^2");
  positive("plant.I_y", s.plant.I_y, "kg*m^2");
  positive("plant.I_z", s.plant.I_z, "kg*m^2");
  if (!(std::isfinite(s.plant.g) && s.plant.g >= 0.0)) fail("plant.g", "must be >= 0 m/s^2, got " + num(s.plant.g));

  for (const GainField& f : gain_fields()) {
    finite(std::string("gains.") + f.name, gain_value(s.controller.gains, f));
  }
  const Saturation& sat = s.controller.saturation;
  positive("saturation.u_t_max", sat.u_t_max, "N");
  positive("saturation.tau_max", sat.tau_max, "N*m");
  finite("saturation.u_t_min", sat.u_t_min);
  if (!(sat.u_t_min < sat.u_t_max)) {
    fail("saturation.u_t_min", "must be < saturation.u_t_max = " + num(sat.u_t_max) + " N, got " + num(sat.u_t_min));
  }
  for (int c = 0; c < kChannelCount; ++c) {
    const std::string key = std::string("disturbance.") + kChannelNames[c];
    finite(key + ".amplitude", s.disturbance.ch[c].amplitude);
    if (!(std::isfinite(s.disturbance.ch[c].omega) && s.disturbance.ch[c].omega >= 0.0)) {
      fail(key + ".omega", "must be >= 0 rad/s, got " + num(s.disturbance.ch[c].omega));
    }
  }
  validate_table(s, origins, fail, num);
  for (const RequirementField& f : kRequirementFields) {
    const double v = s.requirements.*f.member;
    const bool above = f.open_min ? v > f.min : v >= f.min, below = f.open_max ? v < f.max : v <= f.max;
    if (!(std::isfinite(v) && above && below)) {
      fail(std::string("requirements.") + f.key, std::string("must be in ") + (f.open_min ? "(" : "[") + num(f.min) + ", " +
                                                      num(f.max) + (f.open_max ? ")" : "]") + ", got " + num(v));
    }
  }
  if (!(s.requirements.gain_margin_low < s.requirements.gain_margin_high)) {
    fail("requirements.gain_margin_low", "must be < requirements.gain_margin_high = " + num(s.requirements.gain_margin_high) +
                                             ", got " + num(s.requirements.gain_margin_low));
  }
  for (int i = 0; i < kStateDim; ++i) finite(std::string("initial_state.") + kStateKeys[i], s.initial_state[i]);
  for (int i : {kPhi, kTheta}) {
    if (std::abs(s.initial_state[i]) >= std::numbers::pi / 2.0) {
      fail(std::string("initial_state.") + kStateKeys[i], "|angle| must be < pi/2 rad, got " + num(s.initial_state[i]));
    }
  }
  for (int a = 0; a < 3; ++a) {
    const AxisPlan& plan = s.mission.axes[a];
    const std::string axis = std::string("mission.") + kAxisNames[a];
    finite(std::string("mission.initial.") + kAxisNames[a], plan.initial);
    double prev_end = -INFINITY;
    for (std::size_t i = 0; i < plan.segments.size(); ++i) {
      const Segment& seg = plan.segments[i];
      const std::string key = axis + "[" + std::to_string(i) + "]";
      finite(key + ".t_start", seg.t_start);
      finite(key + ".t_end", seg.t_end);
      finite(key + ".to", seg.to);
      if (!(seg.t_end > seg.t_start)) {
        fail(key + ".t_end", "must be > t_start = " + num(seg.t_start) + " s, got " + num(seg.t_end));
      }
      if (seg.t_start < prev_end) {
        fail(key + ".t_start", "segments of an axis must not overlap: starts at " + num(seg.t_start) +
                                   " s before the previous one ends at " + num(prev_end) + " s");
      }
      prev_end = seg.t_end;
    }
  }
}

nlohmann::json to_json(const Scenario& s) {
  using nlohmann::json;
  json j;
  j["simulation"] = {{"t_s", s.sim.t_s}, {"T", s.sim.T}, {"samples", s.sample_count()},
                     {"divergence_limit", s.sim.divergence_limit},
                     {"plant", to_string(s.sim.plant)}, {"integrator", to_string(s.sim.integrator)},
                     {"seed", s.seed}};
  std::string method;
  if (s.sim.plant == PlantKind::euler) {
    method = "none (Euler design model (19)-(24))";
  } else if (s.sim.integrator == IntegratorKind::rk4) {
    method = "classical RK4, one step per sample";
  } else if (s.sim.integrator == IntegratorKind::arkode) {
    method = "ARKODE ERKStep, table " + s.arkode.table;
    method.append(s.arkode.adaptive ? ", adaptive" : ", fixed steps");
  } else {
    method = "CVODE Adams-Moulton, fixed-point iteration";
  }
  j["solver"] = {{"method", method},
                 {"rtol", s.solver.rtol}, {"atol", s.solver.atol}, {"max_steps", s.solver.max_steps}};
  j["arkode"] = {{"table", s.arkode.table}, {"steps", s.arkode.steps}, {"adaptive", s.arkode.adaptive},
                 {"rtol", s.arkode.rtol}, {"atol", s.arkode.atol}, {"max_steps", s.arkode.max_steps}};
  j["timing"] = {{"delay", s.timing.delay}, {"jitter", s.timing.jitter},
                 {"drop_probability", s.timing.drop_probability}};
  json sensor;
  for (int g = 0; g < 4; ++g) {
    sensor[std::string("noise_") + kSensorGroups[g]] = s.sensor.noise_std[g];
    sensor[std::string("quantum_") + kSensorGroups[g]] = s.sensor.quantum[g];
  }
  j["sensor"] = sensor;
  auto params = [](const PlantParams& p) {
    return json{{"m", p.m}, {"g", p.g}, {"I_x", p.I_x}, {"I_y", p.I_y}, {"I_z", p.I_z}};
  };
  j["plant"] = params(s.plant);
  j["controller_model"] = params(s.model());
  const ControllerConfig& c = s.controller;
  j["controller"] = {{"type", to_string(c.type)}, {"feedforward", to_string(c.feedforward)},
                     {"velocity_error", to_string(c.velocity_error)},
                     {"desired_rate", to_string(c.desired_rate)},
                     {"design_model", to_string(c.design_model)}};
  json g = {{"preset", s.gains_preset}};
  for (const GainField& f : gain_fields()) g[f.name] = gain_value(c.gains, f);
  j["gains"] = g;
  j["saturation"] = {{"enabled", c.saturation.enabled}, {"u_t_min", c.saturation.u_t_min},
                     {"u_t_max", c.saturation.u_t_max}, {"tau_max", c.saturation.tau_max}};
  json d;
  const DistVec bounds = s.disturbance.bounds();
  for (int ch = 0; ch < kChannelCount; ++ch) {
    const ChannelDisturbance& cd = s.disturbance.ch[ch];
    d[kChannelNames[ch]] = {{"kind", to_string(cd.kind)}, {"amplitude", cd.amplitude},
                            {"omega", cd.omega}, {"bound", bounds[ch]}};
  }
  if (const auto& table = s.disturbance.table) {  // the file and its length, not its rows
    d["table"] = {{"source", table->source}, {"rows", table->rows.size()}, {"t_s", table->t_s}};
  }
  j["disturbance"] = d;
  json init;
  for (int i = 0; i < kStateDim; ++i) init[kStateKeys[i]] = s.initial_state[i];
  j["initial_state"] = init;
  json m;
  json initial;
  for (int a = 0; a < 3; ++a) {
    initial[kAxisNames[a]] = s.mission.axes[a].initial;
    json segs = json::array();
    for (const Segment& seg : s.mission.axes[a].segments) {
      segs.push_back({{"t_start", seg.t_start}, {"t_end", seg.t_end}, {"to", seg.to}});
    }
    m[kAxisNames[a]] = segs;
  }
  m["initial"] = initial;
  j["mission"] = m;
  json req;
  for (const RequirementField& f : kRequirementFields) req[f.key] = s.requirements.*f.member;
  j["requirements"] = req;
  return j;
}

const char* to_string(PlantKind p) { return p == PlantKind::hybrid ? "hybrid" : "euler"; }
const char* to_string(IntegratorKind i) {
  switch (i) {
    case IntegratorKind::cvode: return "cvode";
    case IntegratorKind::arkode: return "arkode";
    case IntegratorKind::rk4: return "rk4";
  }
  return "?";
}

}  // namespace vtol

// The scenario's keys (settings.hpp): one entry per key. Equation numbers are the paper's.
#include "vtolverify/model/settings.hpp"

#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <utility>

#include "vtolverify/io/files.hpp"
#include "vtolverify/model/disturbance_table.hpp"

namespace vtol {

namespace {

constexpr SettingRange kFinite{};
constexpr SettingRange kPositive{0.0, INFINITY, true, true};
constexpr SettingRange kNonNegative{0.0, INFINITY, false, true};
constexpr SettingRange kAtLeastOne{1.0, INFINITY, false, true};
constexpr SettingRange in(double lo, double hi, bool open_lo, bool open_hi) { return {lo, hi, open_lo, open_hi}; }

using NumberRef = std::function<double&(Scenario&)>;

Setting number(std::string key, std::string unit, SettingRange range, std::string help, NumberRef ref) {
  Setting s;
  s.key = std::move(key);
  s.unit = std::move(unit);
  s.range = range;
  s.help = std::move(help);
  // A reference accessor only reads when it is called for its value: the const_cast writes nothing.
  s.get_number = [ref](const Scenario& sc) { return ref(const_cast<Scenario&>(sc)); };
  s.number = std::move(ref);
  return s;
}

template <class I>
Setting integer(std::string key, SettingRange range, std::string help, std::function<I&(Scenario&)> ref) {
  Setting s;
  s.key = std::move(key);
  s.type = SettingType::integer;
  s.range = range;
  s.help = std::move(help);
  s.get_integer = [ref](const Scenario& sc) { return static_cast<std::int64_t>(ref(const_cast<Scenario&>(sc))); };
  s.set_integer = [ref](Scenario& sc, std::int64_t v) { ref(sc) = static_cast<I>(v); };
  return s;
}

Setting flag(std::string key, std::string help, std::function<bool&(Scenario&)> ref) {
  Setting s;
  s.key = std::move(key);
  s.type = SettingType::boolean;
  s.help = std::move(help);
  s.get_flag = [ref](const Scenario& sc) { return ref(const_cast<Scenario&>(sc)); };
  s.flag = std::move(ref);
  return s;
}

// A choice among the names of enum E; to_string(E) writes the name the reader accepts.
template <class E>
Setting choice(std::string key, std::string help, std::vector<std::pair<const char*, E>> names, std::function<E&(Scenario&)> ref) {
  Setting s;
  s.key = std::move(key);
  s.type = SettingType::choice;
  s.help = std::move(help);
  for (const auto& n : names) s.choices.emplace_back(n.first);
  s.get_text = [ref](const Scenario& sc) { return std::string(to_string(ref(const_cast<Scenario&>(sc)))); };
  s.set_text = [ref, names](Scenario& sc, const std::string& v) {
    for (const auto& [name, e] : names) {
      if (v == name) ref(sc) = e;
    }
  };
  return s;
}

// The [plant] and [controller_model] keys of one PlantParams; `model`: the controller's,
// whose keys exist (and are checked and written) only when the scenario sets one.
void plant_keys(std::vector<Setting>& out, const std::string& table, bool model) {
  auto params = [model](Scenario& s) -> PlantParams& {
    if (!model) return s.plant;
    if (!s.controller_model) s.controller_model = s.plant;  // a key not given is the true plant's
    return *s.controller_model;
  };
  const std::string whose = model ? "the controller's model: " : "the true plant (1)-(6): ";
  const std::pair<const char*, double PlantParams::*> kPlant[] = {
      {"m", &PlantParams::m}, {"g", &PlantParams::g}, {"I_x", &PlantParams::I_x}, {"I_y", &PlantParams::I_y},
      {"I_z", &PlantParams::I_z}};
  for (const auto& [name, member] : kPlant) {
    const bool g = std::string(name) == "g", mass = std::string(name) == "m";
    Setting s = number(table + "." + name, g ? "m/s^2" : mass ? "kg" : "kg*m^2", g ? kNonNegative : kPositive,
                       whose + (g ? "gravity" : mass ? "mass" : "moment of inertia about " + std::string(name).substr(2)),
                       [params, member = member](Scenario& sc) -> double& { return params(sc).*member; });
    if (model) {
      s.get_number = [member = member](const Scenario& sc) { return sc.model().*member; };  // the plant while none is set
      s.checked = s.written = [](const Scenario& sc) { return sc.controller_model.has_value(); };
    }
    out.push_back(std::move(s));
  }
}

void simulation_keys(std::vector<Setting>& out) {
  out.push_back(number("simulation.t_s", "s", kPositive, "sample time of the zero-order hold",
                       [](Scenario& s) -> double& { return s.sim.t_s; }));
  out.push_back(number("simulation.T", "s", kPositive, "flight time; N = round(T / t_s) samples",
                       [](Scenario& s) -> double& { return s.sim.T; }));
  out.push_back(choice<PlantKind>("simulation.plant", "the true dynamics under ZOH, or the Euler design model (19)-(24)",
                                  {{"hybrid", PlantKind::hybrid}, {"euler", PlantKind::euler}},
                                  [](Scenario& s) -> PlantKind& { return s.sim.plant; }));
  out.push_back(choice<IntegratorKind>(
      "simulation.integrator", "the hybrid plant's integrator",
      {{"cvode", IntegratorKind::cvode}, {"arkode", IntegratorKind::arkode}, {"rk4", IntegratorKind::rk4}},
      [](Scenario& s) -> IntegratorKind& { return s.sim.integrator; }));
  Setting seed = integer<std::uint64_t>("simulation.seed", kNonNegative, "every random draw of the run (rng.hpp)",
                                        [](Scenario& s) -> std::uint64_t& { return s.seed; });
  seed.unsigned_integer = true;
  out.push_back(std::move(seed));
  out.push_back(number("simulation.divergence_limit", "m", kPositive, "the run stops as diverged beyond this position error",
                       [](Scenario& s) -> double& { return s.sim.divergence_limit; }));
  out.push_back(number("simulation.divergence_rate", "m/s or rad/s", kPositive, "the run stops as diverged beyond this speed or rate",
                       [](Scenario& s) -> double& { return s.sim.divergence_rate; }));
}

void solver_keys(std::vector<Setting>& out) {
  out.push_back(number("solver.rtol", "", in(0.0, 1.0, true, true), "CVODE's relative tolerance",
                       [](Scenario& s) -> double& { return s.solver.rtol; }));
  out.push_back(number("solver.atol", "", kPositive, "CVODE's absolute tolerance (state units)",
                       [](Scenario& s) -> double& { return s.solver.atol; }));
  out.push_back(integer<long>("solver.max_steps", kAtLeastOne, "CVODE's internal steps allowed per sample interval",
                              [](Scenario& s) -> long& { return s.solver.max_steps; }));
  auto arkode = [](const Scenario& s) { return s.sim.integrator == IntegratorKind::arkode; };
  auto adaptive = [](const Scenario& s) { return s.sim.integrator == IntegratorKind::arkode && s.arkode.adaptive; };
  Setting table;
  table.key = "arkode.table";
  table.type = SettingType::choice;
  table.help = "ERKStep's Butcher table";
  table.choices = arkode_table_names();
  table.get_text = [](const Scenario& s) { return s.arkode.table; };
  table.set_text = [](Scenario& s, const std::string& v) { s.arkode.table = v; };
  out.push_back(std::move(table));
  Setting steps = integer<int>("arkode.steps", in(1.0, 1e6, false, false), "fixed mode: equal steps per sample interval",
                               [](Scenario& s) -> int& { return s.arkode.steps; });
  out.push_back(std::move(steps));
  out.push_back(flag("arkode.adaptive", "ERKStep's adaptive step control (a table with an embedded error estimate)",
                     [](Scenario& s) -> bool& { return s.arkode.adaptive; }));
  Setting rtol = number("arkode.rtol", "", in(0.0, 1.0, true, true), "adaptive mode: relative tolerance",
                        [](Scenario& s) -> double& { return s.arkode.rtol; });
  Setting atol = number("arkode.atol", "", kPositive, "adaptive mode: absolute tolerance",
                        [](Scenario& s) -> double& { return s.arkode.atol; });
  rtol.checked = atol.checked = adaptive;
  out.push_back(std::move(rtol));
  out.push_back(std::move(atol));
  Setting max_steps = integer<long>("arkode.max_steps", kAtLeastOne, "adaptive mode: internal steps allowed per interval",
                                    [](Scenario& s) -> long& { return s.arkode.max_steps; });
  max_steps.checked = arkode;
  out.push_back(std::move(max_steps));
}

void effects_keys(std::vector<Setting>& out) {
  out.push_back(number("timing.delay", "fractions of t_s", in(0.0, 1.0, false, true),
                       "the input computed at t_k is applied at t_k + delay t_s",
                       [](Scenario& s) -> double& { return s.timing.delay; }));
  out.push_back(number("timing.jitter", "fractions of t_s", in(0.0, 0.5, false, true),
                       "each sample is taken within +-jitter t_s of k t_s",
                       [](Scenario& s) -> double& { return s.timing.jitter; }));
  out.push_back(number("timing.drop_probability", "fractions of t_s", in(0.0, 1.0, false, true),
                       "probability that a sample's input is lost (the last one is held)",
                       [](Scenario& s) -> double& { return s.timing.drop_probability; }));
  const char* const kGroupUnits[4] = {"m", "rad", "m/s", "rad/s"};
  for (std::size_t g = 0; g < 4; ++g) {
    const std::string group = kSensorGroups[g];
    out.push_back(number("sensor.noise_" + group, kGroupUnits[g], kNonNegative,
                         "standard deviation of the white Gaussian noise on the measured " + group,
                         [g](Scenario& s) -> double& { return s.sensor.noise_std[g]; }));
    out.push_back(number("sensor.quantum_" + group, kGroupUnits[g], kNonNegative,
                         "quantisation step of the measured " + group + " (0: none)",
                         [g](Scenario& s) -> double& { return s.sensor.quantum[g]; }));
  }
}

void controller_keys(std::vector<Setting>& out) {
  out.push_back(choice<ControllerType>("controller.type", "the tanh law (DTQSMC) or the sgn law (DTSMC)",
                                       {{"dtqsmc", ControllerType::dtqsmc}, {"dtsmc", ControllerType::dtsmc}},
                                       [](Scenario& s) -> ControllerType& { return s.controller.type; }));
  out.push_back(choice<Feedforward>("controller.feedforward", "the feed-forward as printed or consistent (errata)",
                                    {{"as-printed", Feedforward::as_printed}, {"consistent", Feedforward::consistent}},
                                    [](Scenario& s) -> Feedforward& { return s.controller.feedforward; }));
  out.push_back(choice<VelocityError>(
      "controller.velocity_error", "the velocity error measured or a backward difference",
      {{"measured", VelocityError::measured}, {"backward-difference", VelocityError::backward_difference}},
      [](Scenario& s) -> VelocityError& { return s.controller.velocity_error; }));
  out.push_back(choice<DesiredRate>("controller.desired_rate", "phi_d_dot, theta_d_dot by a backward difference or zero",
                                    {{"backward-difference", DesiredRate::backward_difference}, {"zero", DesiredRate::zero}},
                                    [](Scenario& s) -> DesiredRate& { return s.controller.desired_rate; }));
  out.push_back(choice<DesignModel>("controller.design_model", "the law derived on the Euler model or on the exact ZOH model (errata E28)",
                                    {{"euler", DesignModel::euler}, {"zoh", DesignModel::zoh}},
                                    [](Scenario& s) -> DesignModel& { return s.controller.design_model; }));
  for (const GainField& f : gain_fields()) {
    const std::string name = f.name;
    const bool k1 = name.rfind("k_", 0) == 0 && name.back() == '1', k2 = name.rfind("k_", 0) == 0 && name.back() == '2';
    const std::string unit = k1 ? "" : k2 ? (name == "k_z2" ? "m/s^2" : "rad/s^2") : f.scalar ? "" : "1/s";
    out.push_back(number("gains." + name, unit, kFinite, "gain " + name + " of (25)-(65)",
                         [f](Scenario& s) -> double& { return gain_ref(s.controller.gains, f); }));
  }
  out.push_back(flag("saturation.enabled", "the actuators' limits applied to every command",
                     [](Scenario& s) -> bool& { return s.controller.saturation.enabled; }));
  out.push_back(number("saturation.u_t_min", "N", kFinite, "least thrust",
                       [](Scenario& s) -> double& { return s.controller.saturation.u_t_min; }));
  out.push_back(number("saturation.u_t_max", "N", kPositive, "largest thrust",
                       [](Scenario& s) -> double& { return s.controller.saturation.u_t_max; }));
  out.push_back(number("saturation.tau_max", "N*m", kPositive, "largest |torque| of each of the three",
                       [](Scenario& s) -> double& { return s.controller.saturation.tau_max; }));
}

void world_keys(std::vector<Setting>& out) {
  for (std::size_t c = 0; c < static_cast<std::size_t>(kChannelCount); ++c) {
    const std::string ch = std::string("disturbance.") + kChannelNames[c];
    out.push_back(choice<DistKind>(ch + ".kind", "the disturbance model of the channel (Assumption 1: |delta| <= d)",
                                   {{"none", DistKind::none}, {"sin", DistKind::sine}, {"cos", DistKind::cosine},
                                    {"constant", DistKind::constant}, {"random", DistKind::random},
                                    {"worst", DistKind::worst}, {"table", DistKind::table}},
                                   [c](Scenario& s) -> DistKind& { return s.disturbance.ch[c].kind; }));
    out.push_back(number(ch + ".amplitude", c == static_cast<std::size_t>(kChZ) ? "m/s^2" : "rad/s^2", kFinite,
                         "the bound d of the channel's disturbance", [c](Scenario& s) -> double& { return s.disturbance.ch[c].amplitude; }));
    out.push_back(number(ch + ".omega", "rad/s", kNonNegative, "angular frequency; the random model's bandwidth",
                         [c](Scenario& s) -> double& { return s.disturbance.ch[c].omega; }));
  }
  const char* const kStateUnits[4] = {"m", "rad", "m/s", "rad/s"};
  for (std::size_t i = 0; i < static_cast<std::size_t>(kStateDim); ++i) {
    out.push_back(number(std::string("initial_state.") + kStateKeys[i], kStateUnits[i / 3], kFinite,
                         "the state at t = 0", [i](Scenario& s) -> double& { return s.initial_state[static_cast<Eigen::Index>(i)]; }));
  }
  for (const RequirementField& f : kRequirementFields) {
    out.push_back(number(std::string("requirements.") + f.key, f.unit, in(f.min, f.max, f.open_min, f.open_max), f.help,
                         [member = f.member](Scenario& s) -> double& { return s.requirements.*member; }));
  }
}

std::vector<Setting> make_settings() {
  std::vector<Setting> out;
  simulation_keys(out);
  solver_keys(out);
  effects_keys(out);
  plant_keys(out, "plant", false);
  plant_keys(out, "controller_model", true);
  controller_keys(out);
  world_keys(out);
  return out;
}

}  // namespace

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

const std::vector<Setting>& scenario_settings() {
  static const std::vector<Setting> settings = make_settings();
  return settings;
}

const Setting* find_setting(const std::string& key) {
  static const std::map<std::string, const Setting*> index = [] {
    std::map<std::string, const Setting*> m;
    for (const Setting& s : scenario_settings()) m[s.key] = &s;
    return m;
  }();
  const auto it = index.find(key);
  return it == index.end() ? nullptr : it->second;
}

std::string setting_toml_value(const Setting& f, const Scenario& s) {
  switch (f.type) {
    case SettingType::number: return format_double(f.get_number(s));
    case SettingType::integer: {
      const std::int64_t v = f.get_integer(s);
      return f.unsigned_integer ? std::to_string(static_cast<std::uint64_t>(v)) : std::to_string(v);
    }
    case SettingType::boolean: return f.get_flag(s) ? "true" : "false";
    case SettingType::choice:
    case SettingType::text: return "\"" + f.get_text(s) + "\"";
  }
  return "";
}

std::string scenario_toml(const Scenario& s, const std::string& incomplete) {
  std::ostringstream t;
  if (!incomplete.empty()) t << "# INCOMPLETE: " << incomplete << "\n";
  t << "# Written by `vtolverify tune`: the resolved scenario with the tuned gains (units SI).\n";
  std::string table;
  for (const Setting& f : scenario_settings()) {
    if (f.written && !f.written(s)) continue;
    if (f.table() != table) {
      const bool channel = f.table().rfind("disturbance.", 0) == 0;
      if (channel && table.rfind("disturbance.", 0) != 0) {  // [disturbance]: a table's file by its absolute path
        t << "\n[disturbance]\n";
        if (s.disturbance.table) t << "table = \"" << std::filesystem::absolute(s.disturbance.table->source).string() << "\"\n";
      } else if (!channel) {
        t << "\n";
      }
      table = f.table();
      t << "[" << table << "]\n";
    }
    t << f.leaf() << " = " << setting_toml_value(f, s) << "\n";
  }
  t << "\n[mission]\ninitial = { x = " << format_double(s.mission.axes[0].initial) << ", y = "
    << format_double(s.mission.axes[1].initial) << ", z = " << format_double(s.mission.axes[2].initial) << " }\n";
  for (int a = 0; a < 3; ++a) {
    for (const Segment& seg : s.mission.axes[a].segments) {
      t << "\n[[mission." << kAxisNames[a] << "]]\nt_start = " << format_double(seg.t_start) << "\nt_end = "
        << format_double(seg.t_end) << "\nto = " << format_double(seg.to) << "\n";
    }
  }
  return t.str();
}

}  // namespace vtol

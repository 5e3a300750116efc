#include "vtolverify/campaign/campaign.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <toml.hpp>

#include "model/toml_reader.hpp"
#include "vtolverify/analysis/admissibility.hpp"
#include "vtolverify/analysis/chattering.hpp"
#include "vtolverify/analysis/metrics.hpp"
#include "vtolverify/io/files.hpp"
#include "vtolverify/analysis/qsm.hpp"
#include "vtolverify/model/rng.hpp"
#include "vtolverify/sim/simulator.hpp"

namespace vtol {

namespace fs = std::filesystem;
using detail::TableReader;
using detail::type_name;
using detail::where;

namespace {

// A campaign larger than this is surely a typo; validating every cell of one this size takes
// a few seconds.
constexpr long kMaxRuns = 1'000'000;

std::uint64_t fnv1a(const std::string& s, std::uint64_t h = 0xcbf29ce484222325ULL) {
  for (unsigned char ch : s) {
    h ^= ch;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string hex16(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

// An input file's checked text (toml_reader.hpp), the error as a CampaignError.
std::string read_text(const fs::path& p, const std::string& what) {
  try {
    return detail::read_input_text(p.string(), what);
  } catch (const CampaignError&) {
    throw;
  } catch (const ScenarioError& e) {
    throw CampaignError(e.what());
  }
}

// The per-channel models of a disturbance axis value: "paper", "worst", ... for all four
// channels, or "z=worst;phi=random" (channels not named: paper). "scenario" keeps the base
// scenario's models.
std::array<std::string, kChannelCount> disturbance_models(const std::string& spec) {
  static const std::set<std::string> kModels = {"paper", "random", "worst", "constant", "none"};
  std::array<std::string, kChannelCount> out;
  out.fill("paper");
  if (spec.find('=') == std::string::npos) {
    if (!kModels.count(spec)) {
      throw CampaignError("disturbance model '" + spec +
                          "' is not one of: paper, random, worst, constant, none (or z=...;phi=...;theta=...;psi=...)");
    }
    out.fill(spec);
    return out;
  }
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ';')) {
    const auto eq = item.find('=');
    const std::string ch = item.substr(0, eq), model = eq == std::string::npos ? "" : item.substr(eq + 1);
    int idx = -1;
    for (int c = 0; c < kChannelCount; ++c) {
      if (ch == kChannelNames[c]) idx = c;
    }
    if (idx < 0) throw CampaignError("disturbance spec '" + spec + "': '" + ch + "' is not a channel (z, phi, theta, psi)");
    if (!kModels.count(model)) {
      throw CampaignError("disturbance spec '" + spec + "': model '" + model +
                          "' is not one of: paper, random, worst, constant, none");
    }
    out[idx] = model;
  }
  return out;
}

double read_number(const toml::value& v, const std::string& key) {
  try {
    return detail::number_of(v, key);
  } catch (const ScenarioError& e) {
    throw CampaignError(e.what());
  }
}

// An axis: a list of values, or {from, to, count[, log]} for a numeric range.
void read_axis(const toml::value& v, Axis& axis, const std::set<std::string>* allowed) {
  const std::string key = "axes." + axis.name;
  axis.values.clear();
  axis.labels.clear();
  if (axis.numeric && v.is_table()) {
    KeyOrigins unused;
    TableReader r(v, key, unused);
    double from = NAN, to = NAN;
    long count = 0;
    bool log = false;
    r.number("from", from);
    r.number("to", to);
    r.integer("count", count);
    r.boolean("log", log);
    r.finish();
    for (const char* k : {"from", "to", "count"}) {
      if (!r.find(k)) throw CampaignError(where(v) + ": key '" + key + "." + k + "' is required for a range");
    }
    if (count < 1 || count > 100000) {
      throw CampaignError(where(v) + ": key '" + key + ".count' must be in [1, 100000], got " + std::to_string(count));
    }
    if (log && !(from > 0 && to > 0)) throw CampaignError(where(v) + ": key '" + key + "': a log range needs from, to > 0");
    for (long i = 0; i < count; ++i) {
      const double f = count == 1 ? 0.0 : static_cast<double>(i) / static_cast<double>(count - 1);
      axis.values.push_back(log ? from * std::pow(to / from, f) : from + (to - from) * f);
    }
  } else if (v.is_array()) {
    if (v.as_array().empty()) throw CampaignError(where(v) + ": key '" + key + "' must not be empty");
    if (v.as_array().size() > 100000) throw CampaignError(where(v) + ": key '" + key + "' has more than 100000 values");
    for (const toml::value& e : v.as_array()) {
      if (axis.numeric) {
        axis.values.push_back(read_number(e, key));
      } else {
        if (!e.is_string()) throw CampaignError(where(e) + ": key '" + key + "' must hold strings, got " + type_name(e));
        const std::string s = e.as_string().str;
        if (s.empty() || s.find_first_of(",\"\n\r") != std::string::npos) {
          throw CampaignError(where(e) + ": key '" + key + "': value '" + s + "' must be non-empty without commas, quotes or newlines");
        }
        if (allowed && !allowed->count(s)) {
          std::string list;
          for (const std::string& a : *allowed) list += (list.empty() ? "" : ", ") + a;
          throw CampaignError(where(e) + ": key '" + key + "' has value '" + s + "'; expected one of: " + list);
        }
        if (axis.name == "disturbance") {
          try {
            disturbance_models(s);
          } catch (const CampaignError& err) {
            throw CampaignError(where(e) + ": key '" + key + "': " + err.what());
          }
        }
        axis.labels.push_back(s);
      }
    }
  } else {
    throw CampaignError(where(v) + ": key '" + key + "' must be " +
                        (axis.numeric ? "an array of numbers or a table {from, to, count}" : "an array of strings") +
                        ", got " + type_name(v));
  }
  if (axis.numeric) {
    for (double x : axis.values) axis.labels.push_back(format_double(x));
  }
  const std::set<std::string> unique(axis.labels.begin(), axis.labels.end());
  if (unique.size() != axis.labels.size()) throw CampaignError(where(v) + ": key '" + key + "' repeats a value");
}

void single(Axis& a, double v) {
  a.values = {v};
  a.labels = {format_double(v)};
}
void single(Axis& a, const std::string& label) {
  a.values.clear();
  a.labels = {label};
}

}  // namespace

long Campaign::cell_count() const {
  long n = 1;
  for (const Axis& a : axes) n *= static_cast<long>(a.size());
  return n;
}

std::array<std::size_t, kCampaignAxisCount> Campaign::coords(long cell) const {
  std::array<std::size_t, kCampaignAxisCount> ix{};
  for (int a = kCampaignAxisCount - 1; a >= 0; --a) {
    const long n = static_cast<long>(axes[a].size());
    ix[a] = static_cast<std::size_t>(cell % n);
    cell /= n;
  }
  return ix;
}

std::vector<int> Campaign::varying_axes() const {
  std::vector<int> out;
  for (int a = 0; a < kCampaignAxisCount; ++a) {
    if (axes[a].size() > 1) out.push_back(a);
  }
  return out;
}

namespace {
Campaign load_campaign_impl(const std::string& path, const std::string& scenario_path);
}  // namespace

Campaign load_campaign(const std::string& path, const std::string& scenario_path) {
  try {
    return load_campaign_impl(path, scenario_path);
  } catch (const CampaignError&) {
    throw;
  } catch (const ScenarioError& e) {  // from the shared TOML reader
    throw CampaignError(e.what());
  }
}

namespace {

Campaign load_campaign_impl(const std::string& path, const std::string& scenario_path) {
  Campaign c;
  c.source_text = read_text(path, "campaign file");
  toml::value root;
  try {
    root = detail::parse_toml_text(c.source_text, path, "campaign file");
  } catch (const ScenarioError& e) {
    throw CampaignError(e.what());
  }
  KeyOrigins origins;
  TableReader top(root, "", origins);

  std::string scenario_key;
  if (const toml::value* t = top.table("campaign")) {
    TableReader r(*t, "campaign", origins);
    r.string("name", c.name);
    if (c.name.empty() || c.name.find_first_of("\n\r") != std::string::npos) {
      throw CampaignError(where(*t) + ": key 'campaign.name' must be a non-empty single line");
    }
    long seed = 1, samples = 1;
    r.integer("seed", seed);
    if (seed < 0) throw CampaignError(where(*r.find("seed")) + ": key 'campaign.seed' must be >= 0, got " + std::to_string(seed));
    c.seed = static_cast<std::uint64_t>(seed);
    r.integer("samples", samples);
    if (samples < 1 || samples > kMaxRuns) {
      throw CampaignError(where(*r.find("samples")) + ": key 'campaign.samples' must be in [1, " +
                          std::to_string(kMaxRuns) + "], got " + std::to_string(samples));
    }
    c.samples = samples;
    r.choice("integrator", c.integrator,
             {{"arkode", IntegratorKind::arkode}, {"cvode", IntegratorKind::cvode}, {"rk4", IntegratorKind::rk4}});
    r.boolean("reference_check", c.reference_check);
    r.string("scenario", scenario_key);
    r.finish();
  }
  // The base scenario: `scenario` relative to the campaign file, or the override.
  std::string base_path = scenario_path;
  if (base_path.empty() && !scenario_key.empty()) {
    const fs::path p(scenario_key);
    base_path = (p.is_absolute() ? p : fs::path(path).parent_path() / p).string();
  }
  if (!base_path.empty()) {
    c.scenario_text = read_text(base_path, "base scenario");
    KeyOrigins so;
    try {
      c.base = load_scenario(base_path, Scenario{}, so);
    } catch (const ScenarioError& e) {
      throw CampaignError(std::string("campaign.scenario: ") + e.what());
    }
  }
  const DistVec base_bounds = c.base.disturbance.bounds();
  for (int ch = 0; ch < kChannelCount; ++ch) c.bound[ch] = base_bounds[ch];
  c.sensor = c.base.sensor;

  if (const toml::value* t = top.table("disturbance")) {
    TableReader r(*t, "disturbance", origins);
    if (const toml::value* b = r.find("bound")) {
      if (!b->is_array() || b->as_array().size() != kChannelCount) {
        throw CampaignError(where(*b) + ": key 'disturbance.bound' must be an array of 4 numbers (z, phi, theta, psi)");
      }
      for (int ch = 0; ch < kChannelCount; ++ch) {
        c.bound[ch] = read_number(b->as_array()[ch], "disturbance.bound");
        if (c.bound[ch] < 0) throw CampaignError(where(*b) + ": key 'disturbance.bound' must be >= 0");
      }
    }
    r.number("bandwidth", c.bandwidth);
    if (!(c.bandwidth > 0)) throw CampaignError(where(*t) + ": key 'disturbance.bandwidth' must be > 0 rad/s");
    r.finish();
  }
  if (const toml::value* t = top.table("mismatch")) {
    TableReader r(*t, "mismatch", origins);
    r.choice("mode", c.mismatch_mode, {{"random", MismatchMode::random}, {"corners", MismatchMode::corners}});
    r.finish();
  }
  if (const toml::value* t = top.table("sensor")) {
    TableReader r(*t, "sensor", origins);
    for (int g = 0; g < 4; ++g) {
      r.number((std::string("noise_") + kSensorGroups[g]).c_str(), c.sensor.noise_std[g]);
      r.number((std::string("quantum_") + kSensorGroups[g]).c_str(), c.sensor.quantum[g]);
    }
    r.finish();
  }
  if (const toml::value* t = top.table("success")) {
    TableReader r(*t, "success", origins);
    r.number("max_position_error", c.success.max_position_error);
    if (!(c.success.max_position_error > 0)) throw CampaignError(where(*t) + ": key 'success.max_position_error' must be > 0 m");
    r.boolean("require_band", c.success.require_band);
    r.number("max_torque_nyquist_share", c.success.max_torque_nyquist_share);
    if (!(c.success.max_torque_nyquist_share >= 0 && c.success.max_torque_nyquist_share <= 1)) {
      throw CampaignError(where(*t) + ": key 'success.max_torque_nyquist_share' must be in [0, 1]");
    }
    r.finish();
  }

  // Axes: defaults from the base scenario, then the file's.
  const std::set<std::string> gains_ok = {"paper84", "paper86"}, controller_ok = {"dtqsmc", "dtsmc"},
                              plant_ok = {"hybrid", "euler"}, ff_ok = {"as-printed", "consistent"};
  const std::array<const std::set<std::string>*, kCampaignAxisCount> allowed = {
      nullptr, &gains_ok, nullptr, &controller_ok, &plant_ok, &ff_ok, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr};
  for (int a = 0; a < kCampaignAxisCount; ++a) {
    c.axes[a].name = kCampaignAxes[a];
    c.axes[a].numeric = allowed[a] == nullptr && a != 6;
  }
  const Scenario& b = c.base;
  single(c.axes[0], b.sim.t_s);
  single(c.axes[1], "scenario");  // the base scenario's gains, as they are
  single(c.axes[2], 1.0);
  single(c.axes[3], to_string(b.controller.type));
  single(c.axes[4], to_string(b.sim.plant));
  single(c.axes[5], to_string(b.controller.feedforward));
  single(c.axes[6], "scenario");  // the base scenario's disturbance models
  single(c.axes[7], 0.0);
  single(c.axes[8], b.timing.delay);
  single(c.axes[9], b.timing.jitter);
  single(c.axes[10], b.timing.drop_probability);
  single(c.axes[11], 1.0);
  if (const toml::value* t = top.table("axes")) {
    TableReader r(*t, "axes", origins);
    for (int a = 0; a < kCampaignAxisCount; ++a) {
      if (const toml::value* v = r.find(kCampaignAxes[a])) read_axis(*v, c.axes[a], allowed[a]);
    }
    r.finish();
  }
  top.finish();
  for (double p : c.axes[7].values) {
    if (!(p >= 0.0 && p < 1.0)) {
      throw CampaignError("campaign file '" + path + "': key 'axes.mismatch' must hold fractions in [0, 1) (" +
                          (origins.count("axes.mismatch") ? origins.at("axes.mismatch") : std::string("default")) +
                          "), got " + format_double(p) + ": the true mass and inertias would reach zero or below");
    }
  }

  double runs = static_cast<double>(c.samples);
  for (const Axis& a : c.axes) runs *= static_cast<double>(a.size());
  if (runs > static_cast<double>(kMaxRuns)) {
    char msg[200];
    std::snprintf(msg, sizeof msg, "campaign file '%s': %.3g runs (cells x samples) exceed the limit of %ld",
                  path.c_str(), runs, kMaxRuns);
    throw CampaignError(msg);
  }
  c.fingerprint = fnv1a(c.scenario_text, fnv1a(c.source_text));

  // Every cell's scenario must be valid before anything runs.
  KeyOrigins cell_origins;
  for (int a = 0; a < kCampaignAxisCount; ++a) {
    const auto it = origins.find(std::string("axes.") + kCampaignAxes[a]);
    if (it == origins.end()) continue;
    static const std::map<std::string, std::string> kScenarioKey = {
        {"t_s", "simulation.t_s"}, {"delay", "timing.delay"}, {"jitter", "timing.jitter"},
        {"drop_probability", "timing.drop_probability"}};
    const auto k = kScenarioKey.find(kCampaignAxes[a]);
    if (k != kScenarioKey.end()) cell_origins[k->second] = "campaign axes." + std::string(kCampaignAxes[a]) + " (" + it->second + ")";
  }
  for (long cell = 0; cell < c.cell_count(); ++cell) {
    try {
      validate(run_scenario(c, cell * c.samples), cell_origins);
    } catch (const ScenarioError& e) {
      std::string at;
      const auto ix = c.coords(cell);
      for (int a : c.varying_axes()) at += std::string(at.empty() ? "" : ", ") + kCampaignAxes[a] + "=" + c.axes[a].labels[ix[a]];
      throw CampaignError("campaign file '" + path + "', cell " + std::to_string(cell) + (at.empty() ? "" : " (" + at + ")") +
                          ": " + e.what());
    }
  }
  return c;
}

}  // namespace

Scenario run_scenario(const Campaign& c, long run) {
  const long cell = run / c.samples, sample = run % c.samples;
  const auto ix = c.coords(cell);
  auto num = [&](int a) { return c.axes[a].values[ix[a]]; };
  auto label = [&](int a) -> const std::string& { return c.axes[a].labels[ix[a]]; };

  Scenario s = c.base;
  s.seed = run_seed(c.seed, static_cast<std::uint64_t>(run));
  s.sim.integrator = c.integrator;
  s.sim.t_s = num(0);
  if (label(1) != "scenario") apply_gain_preset(s, label(1));
  s.controller.gains = s.controller.gains.scaled(num(2));
  s.controller.type = label(3) == "dtsmc" ? ControllerType::dtsmc : ControllerType::dtqsmc;
  s.sim.plant = label(4) == "euler" ? PlantKind::euler : PlantKind::hybrid;
  s.controller.feedforward = label(5) == "consistent" ? Feedforward::consistent : Feedforward::as_printed;

  const CounterRng rng(s.seed);
  if (label(6) != "scenario") {
    const auto models = disturbance_models(label(6));
    const Disturbance paper = Disturbance::paper();
    for (int ch = 0; ch < kChannelCount; ++ch) {
      ChannelDisturbance& d = s.disturbance.ch[ch];
      const double bound = c.bound[ch];
      d = ChannelDisturbance{};
      if (models[ch] == "paper") {
        d.kind = paper.ch[ch].kind;
        d.amplitude = bound;
        d.omega = paper.ch[ch].omega;
      } else if (models[ch] == "random") {
        d.kind = DistKind::random;
        d.amplitude = bound;
        d.omega = c.bandwidth;
      } else if (models[ch] == "worst") {
        d.kind = DistKind::worst;
        d.amplitude = bound;
      } else if (models[ch] == "constant") {
        // A constant offset of +d or -d, the sign drawn per run and channel.
        d.kind = DistKind::constant;
        const bool negative = rng.uniform(Stream::disturbance, 10000 + static_cast<std::uint64_t>(ch)) < 0.5;
        d.amplitude = negative ? -bound : bound;
      } else {
        d.kind = DistKind::none;
      }
    }
  }
  const double p = num(7);
  if (p > 0.0) {
    const PlantParams nominal = c.base.plant;
    s.controller_model = c.base.model();
    double* params[4] = {&s.plant.m, &s.plant.I_x, &s.plant.I_y, &s.plant.I_z};
    const double nominal_values[4] = {nominal.m, nominal.I_x, nominal.I_y, nominal.I_z};
    for (int i = 0; i < 4; ++i) {
      const double e = c.mismatch_mode == MismatchMode::corners
                           ? ((sample % 16) >> i & 1 ? p : -p)
                           : p * (2.0 * rng.uniform(Stream::mismatch, static_cast<std::uint64_t>(i)) - 1.0);
      *params[i] = nominal_values[i] * (1.0 + e);
    }
  }
  s.timing.delay = num(8);
  s.timing.jitter = num(9);
  s.timing.drop_probability = num(10);
  for (int g = 0; g < 4; ++g) s.sensor.noise_std[g] = c.sensor.noise_std[g] * num(11);
  s.sensor.quantum = c.sensor.quantum;
  return s;
}

namespace {

// The identity of run `run`: indices and axis values, every result empty.
RunRow row_identity(const Campaign& c, long run) {
  RunRow r;
  r.run = run;
  r.cell = run / c.samples;
  r.sample = run % c.samples;
  const auto ix = c.coords(r.cell);
  for (int a = 0; a < kCampaignAxisCount; ++a) r.axis[a] = c.axes[a].labels[ix[a]];
  r.seed = run_seed(c.seed, static_cast<std::uint64_t>(run));
  return r;
}

RunRow execute_run_unguarded(const Campaign& c, long run) {
  const auto wall0 = std::chrono::steady_clock::now();
  RunRow r = row_identity(c, run);
  const Scenario s = run_scenario(c, run);
  r.seed = s.seed;
  const bool hybrid = s.sim.plant == PlantKind::hybrid;
  r.integrator = hybrid ? to_string(s.sim.integrator) : "none (euler)";

  Trajectory t;
  try {
    t = simulate(s);
    r.status = to_string(t.status);
    r.fail_time_s = t.status == RunStatus::ok ? 0.0 : t.fail_time;
  } catch (const std::bad_alloc&) {
    throw;  // recorded as out_of_memory by execute_run
  } catch (const std::exception& e) {  // e.g. a solver that rejects its settings
    r.status = "solver_failure";
  }
  r.samples_planned = s.sample_count();
  if (t.status == RunStatus::interrupted) return r;  // not a result: no analyses, no reference
  r.samples_logged = static_cast<long>(t.samples.size());
  r.dropped = t.dropped;
  r.rhs_evals = t.solver.rhs_evals;
  r.steps = t.solver.steps;
  if (!t.samples.empty()) {
    const Metrics m = compute_metrics(t);
    const int order[6] = {kTrPhi, kTrTheta, kTrX, kTrY, kTrZ, -1};
    for (int i = 0; i < 5; ++i) r.fitness[i] = m.fitness[order[i]];
    r.fitness[5] = m.fitness_average;
    for (int i = 0; i < kTrackedCount; ++i) r.max_abs_error[i] = m.max_abs_error[i];
    r.max_position_error_m = std::max({m.max_abs_error[kTrX], m.max_abs_error[kTrY], m.max_abs_error[kTrZ]});
    const DistVec d = s.disturbance.bounds();
    r.band_holds = true;
    for (int ch = 0; ch < kChannelCount; ++ch) {
      r.band[ch] = qsm_band(s.controller.type, s.controller.gains.k1[ch], s.controller.gains.k2[ch], s.sim.t_s, d[ch]);
      const QsmResult q = analyse_qsm(t, ch, r.band[ch]);
      r.max_abs_S[ch] = q.max_abs_after_reaching;
      r.inside_fraction[ch] = q.inside_fraction;
      r.band_holds = r.band_holds && q.verdict == "holds";
    }
    if (t.samples.size() >= 2) {
      const auto ch = analyse_chattering(t, s.sim.t_s);
      for (int i = 0; i < kInputDim; ++i) {
        r.saturation_fraction = std::max(r.saturation_fraction, ch[i].saturation_fraction);
        if (i == kUt) continue;
        r.torque_nyquist_share = std::max(r.torque_nyquist_share, ch[i].nyquist_power_share);
        r.torque_variation = std::max(r.torque_variation, ch[i].total_variation_per_s);
      }
    }
  }
  if (r.status != "ok") r.band_holds = false;
  r.success = r.status == "ok" && r.max_position_error_m <= c.success.max_position_error &&
              (!c.success.require_band || r.band_holds) &&
              r.torque_nyquist_share <= c.success.max_torque_nyquist_share;

  // The CVODE reference for the first run of each hybrid cell.
  if (r.sample == 0 && c.reference_check && hybrid && s.sim.integrator != IntegratorKind::cvode) {
    Scenario ref = s;
    ref.sim.integrator = IntegratorKind::cvode;
    try {
      const Trajectory tr = simulate(ref);
      r.reference_status = to_string(tr.status);
      r.reference_diff_m = max_position_difference(tr, t);
    } catch (const std::exception&) {
      r.reference_status = "solver_failure";
    }
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

}  // namespace

RunRow execute_run(const Campaign& c, long run) {
  // Whatever goes wrong in one run is that run's recorded failure, never the campaign's:
  // out_of_memory, or error (an exception from the analyses; a bug, reported in the row).
  try {
    return execute_run_unguarded(c, run);
  } catch (const std::bad_alloc&) {
    RunRow r = row_identity(c, run);
    r.status = "out_of_memory";
    r.samples_planned = run_scenario(c, run).sample_count();
    return r;
  } catch (const std::exception&) {
    RunRow r = row_identity(c, run);
    r.status = "error";
    r.samples_planned = run_scenario(c, run).sample_count();
    return r;
  }
}

// ---- runs.csv ------------------------------------------------------------------------

namespace {

std::vector<std::string> run_columns() {
  std::vector<std::string> cols = {"run", "cell", "sample", "seed"};
  for (const char* a : kCampaignAxes) cols.emplace_back(a);
  for (const char* x : {"status", "fail_time_s", "samples_planned", "samples_logged", "dropped"}) cols.emplace_back(x);
  for (const char* x : {"phi", "theta", "x", "y", "z", "average"}) cols.push_back(std::string("fitness_") + x + "_pct");
  for (int i = 0; i < kTrackedCount; ++i) {
    cols.push_back(std::string("max_err_") + kTrackedNames[i] + (i < 3 ? "_rad" : "_m"));
  }
  cols.emplace_back("max_position_error_m");
  for (const char* ch : kChannelNames) cols.push_back(std::string("band_") + ch);
  for (const char* ch : kChannelNames) cols.push_back(std::string("max_abs_S_") + ch);
  for (const char* ch : kChannelNames) cols.push_back(std::string("inside_") + ch);
  for (const char* x : {"band_holds", "torque_nyquist_share", "torque_variation_Nm_per_s", "saturation_fraction",
                        "rhs_evals", "steps", "integrator", "reference_diff_m", "reference_status", "success",
                        "wall_s", "check"}) {
    cols.emplace_back(x);
  }
  return cols;
}

std::string num(double v) { return std::isfinite(v) ? format_double(v) : ""; }
std::string num(const std::optional<double>& v) { return v ? num(*v) : ""; }

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string::size_type start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    out.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

bool parse_long(const std::string& s, long& v) {
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}
bool parse_u64(const std::string& s, std::uint64_t& v) {
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}
bool parse_double(const std::string& s, double& v) {
  if (s.empty()) {
    v = NAN;
    return true;
  }
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size() && std::isfinite(v);
}
bool parse_opt(const std::string& s, std::optional<double>& v) {
  double x = 0;
  if (!parse_double(s, x)) return false;
  v = s.empty() ? std::nullopt : std::optional<double>(x);
  return true;
}
bool parse_bool(const std::string& s, bool& v) {
  if (s != "0" && s != "1") return false;
  v = s == "1";
  return true;
}

}  // namespace

std::string runs_csv_header() {
  std::string h;
  for (const std::string& c : run_columns()) h += (h.empty() ? "" : ",") + c;
  return h;
}

std::string format_run_row(const RunRow& r) {
  std::string s = std::to_string(r.run) + "," + std::to_string(r.cell) + "," + std::to_string(r.sample) + "," +
                  std::to_string(r.seed);
  auto add = [&](const std::string& v) {
    s += ',';
    s += v;
  };
  for (const std::string& a : r.axis) add(a);
  add(r.status);
  add(num(r.fail_time_s));
  add(std::to_string(r.samples_planned));
  add(std::to_string(r.samples_logged));
  add(std::to_string(r.dropped));
  // Measured over the logged samples: empty when there are none (nothing was measured).
  auto measured = [&](double v) { return r.samples_logged > 0 ? num(v) : std::string(); };
  for (const auto& f : r.fitness) add(num(f));
  for (double e : r.max_abs_error) add(measured(e));
  add(measured(r.max_position_error_m));
  for (const auto& b : r.band) add(num(b));
  for (double v : r.max_abs_S) add(measured(v));
  for (double v : r.inside_fraction) add(measured(v));
  add(r.band_holds ? "1" : "0");
  add(measured(r.torque_nyquist_share));
  add(measured(r.torque_variation));
  add(measured(r.saturation_fraction));
  add(std::to_string(r.rhs_evals));
  add(std::to_string(r.steps));
  add(r.integrator);
  add(num(r.reference_diff_m));
  add(r.reference_status);
  add(r.success ? "1" : "0");
  add(num(r.wall_s));
  add(hex16(fnv1a(s)));
  return s;
}

std::optional<RunRow> parse_run_row(const std::string& line) {
  static const std::size_t kColumns = run_columns().size();
  const auto last = line.rfind(',');
  if (last == std::string::npos || line.substr(last + 1) != hex16(fnv1a(line.substr(0, last)))) return std::nullopt;
  const std::vector<std::string> f = split(line);
  if (f.size() != kColumns) return std::nullopt;
  RunRow r;
  std::size_t i = 0;
  bool ok = parse_long(f[i++], r.run) && parse_long(f[i++], r.cell) && parse_long(f[i++], r.sample) &&
            parse_u64(f[i++], r.seed);
  for (std::string& a : r.axis) a = f[i++];
  r.status = f[i++];
  ok = ok && parse_double(f[i++], r.fail_time_s) && parse_long(f[i++], r.samples_planned) &&
       parse_long(f[i++], r.samples_logged) && parse_long(f[i++], r.dropped);
  // A measured field is empty exactly when no sample was logged (format_run_row).
  auto measured = [&](const std::string& s, double& v) {
    if (r.samples_logged == 0) {
      v = 0.0;
      return s.empty();
    }
    return parse_double(s, v);
  };
  for (auto& v : r.fitness) ok = ok && parse_opt(f[i++], v);
  for (double& v : r.max_abs_error) ok = ok && measured(f[i++], v);
  ok = ok && measured(f[i++], r.max_position_error_m);
  for (auto& v : r.band) ok = ok && parse_opt(f[i++], v);
  for (double& v : r.max_abs_S) ok = ok && measured(f[i++], v);
  for (double& v : r.inside_fraction) ok = ok && measured(f[i++], v);
  ok = ok && parse_bool(f[i++], r.band_holds) && measured(f[i++], r.torque_nyquist_share) &&
       measured(f[i++], r.torque_variation) && measured(f[i++], r.saturation_fraction) &&
       parse_long(f[i++], r.rhs_evals) && parse_long(f[i++], r.steps);
  r.integrator = f[i++];
  ok = ok && parse_opt(f[i++], r.reference_diff_m);
  r.reference_status = f[i++];
  ok = ok && parse_bool(f[i++], r.success) && parse_double(f[i++], r.wall_s);
  if (!ok || r.status.empty()) return std::nullopt;
  return r;
}

std::vector<RunRow> read_runs(const fs::path& runs_csv) {
  std::vector<RunRow> rows;
  std::ifstream in(runs_csv, std::ios::binary);
  if (!in) return rows;
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (in.eof()) break;  // no newline after it: a row cut short, never a result
    if (first) {
      first = false;
      if (line == runs_csv_header()) continue;
    }
    if (auto r = parse_run_row(line)) rows.push_back(std::move(*r));
  }
  return rows;
}

// ---- aggregation -----------------------------------------------------------------------

std::pair<double, double> wilson_interval(long k, long n) {
  if (n <= 0) return {0.0, 1.0};
  const double z = 1.959963984540054;
  const double nn = static_cast<double>(n), p = static_cast<double>(k) / nn;
  const double denom = 1.0 + z * z / nn;
  const double centre = (p + z * z / (2.0 * nn)) / denom;
  const double half = z * std::sqrt(p * (1.0 - p) / nn + z * z / (4.0 * nn * nn)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

namespace {

// Linear-interpolation percentile (the "type 7" estimator) of finite values; nullopt if none.
std::optional<double> percentile(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
}

}  // namespace

std::vector<CellStats> aggregate(const Campaign& c, const std::vector<RunRow>& rows) {
  std::vector<std::vector<const RunRow*>> by_cell(static_cast<std::size_t>(c.cell_count()));
  for (const RunRow& r : rows) {
    if (r.cell >= 0 && r.cell < c.cell_count()) by_cell[static_cast<std::size_t>(r.cell)].push_back(&r);
  }
  std::vector<CellStats> out;
  for (long cell = 0; cell < c.cell_count(); ++cell) {
    CellStats st;
    st.cell = cell;
    const auto ix = c.coords(cell);
    for (int a = 0; a < kCampaignAxisCount; ++a) st.axis[a] = c.axes[a].labels[ix[a]];
    const auto& rs = by_cell[static_cast<std::size_t>(cell)];
    st.runs = static_cast<long>(rs.size());
    std::vector<double> fit, err, ratio, nyq;
    long holds = 0;
    const RunRow* worst = nullptr;
    for (const RunRow* r : rs) {
      const bool ok = r->status == "ok";
      st.completed += ok;
      st.successes += r->success;
      holds += r->band_holds;
      if (r->fitness[5]) fit.push_back(*r->fitness[5]);
      if (ok) err.push_back(r->max_position_error_m);
      double worst_ratio = 0.0;
      bool have_ratio = false;
      for (int ch = 0; ch < kChannelCount; ++ch) {
        if (r->band[ch] && *r->band[ch] > 0) {
          worst_ratio = std::max(worst_ratio, r->max_abs_S[ch] / *r->band[ch]);
          have_ratio = true;
        }
      }
      if (have_ratio && ok) ratio.push_back(worst_ratio);
      if (ok) nyq.push_back(r->torque_nyquist_share);
      if (r->reference_diff_m) st.reference_diff_max_m = std::max(st.reference_diff_max_m.value_or(0.0), *r->reference_diff_m);
      // Worst: a failed run before any completed one, then the largest position error.
      auto badness = [](const RunRow* x) { return std::make_pair(x->status != "ok", x->max_position_error_m); };
      if (!worst || badness(r) > badness(worst)) worst = r;
    }
    if (st.runs > 0) {
      st.success_rate = static_cast<double>(st.successes) / static_cast<double>(st.runs);
      st.band_hold_rate = static_cast<double>(holds) / static_cast<double>(st.runs);
      std::tie(st.success_lo, st.success_hi) = wilson_interval(st.successes, st.runs);
    }
    st.fitness_p05 = percentile(fit, 0.05);
    st.fitness_p50 = percentile(fit, 0.50);
    st.fitness_p95 = percentile(fit, 0.95);
    st.error_p50 = percentile(err, 0.50);
    st.error_p95 = percentile(err, 0.95);
    st.error_max = percentile(err, 1.0);
    st.s_over_band_p50 = percentile(ratio, 0.5);
    st.nyquist_share_p50 = percentile(nyq, 0.5);
    if (worst) {
      st.worst_run = worst->run;
      st.worst_seed = worst->seed;
      st.worst_status = worst->status;
    }
    // Admissibility of the cell's gains for the nominal plant (the one the controller
    // believes), not for one run's randomly perturbed plant.
    Scenario nominal = run_scenario(c, cell * c.samples);
    nominal.plant = nominal.model();
    const std::vector<Condition> conds = check_gains(nominal);
    st.gains_admissible = true;
    double radius = 0.0;
    bool radius_defined = true;
    for (const Condition& cd : conds) {
      if (cd.channel == "z" && cd.id == "k1_theorem") continue;  // errata E10: the proof's reading counts
      st.gains_admissible = st.gains_admissible && cd.pass;
      if (cd.id == "zoh_spectral_radius") {
        if (std::isfinite(cd.value)) {
          radius = std::max(radius, cd.value);
        } else {
          radius_defined = false;
          st.gains_admissible = false;
        }
      }
    }
    if (radius_defined) st.zoh_radius_max = radius;
    out.push_back(std::move(st));
  }
  return out;
}

}  // namespace vtol

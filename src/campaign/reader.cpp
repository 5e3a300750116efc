// Reading a campaign file: its tables, its axes (lists or ranges), and the check that every
// cell's scenario is valid before anything runs.
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>

#include <toml.hpp>

#include "campaign/internal.hpp"
#include "model/toml_reader.hpp"
#include "vtolverify/model/settings.hpp"
#include "vtolverify/campaign/description.hpp"
#include "vtolverify/campaign/run.hpp"
#include "vtolverify/io/files.hpp"

namespace vtol {

namespace fs = std::filesystem;
using detail::disturbance_models;
using detail::fnv1a;
using detail::TableReader;
using detail::type_name;
using detail::where;

namespace detail {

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
    const int idx = channel_index(ch);
    if (idx == kChannelCount) throw CampaignError("disturbance spec '" + spec + "': '" + ch + "' is not a channel (z, phi, theta, psi)");
    if (!kModels.count(model)) {
      throw CampaignError("disturbance spec '" + spec + "': model '" + model +
                          "' is not one of: paper, random, worst, constant, none");
    }
    out[idx] = model;
  }
  return out;
}

}  // namespace detail

namespace {

// A campaign larger than this is surely a typo; validating every cell of one this size takes
// a few seconds.
constexpr long kMaxRuns = 1'000'000;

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

double read_number(const toml::value& v, const std::string& key) {
  try {
    return detail::number_of(v, key);
  } catch (const ScenarioError& e) {
    throw CampaignError(e.what());
  }
}

// A numeric range {from, to, count[, log]}: `count` values from `from` to `to`, evenly
// spaced (on a log scale when `log`).
void read_range(const toml::value& v, const std::string& key, Axis& axis) {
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
}

// One value of a string axis: a non-empty field of runs.csv (no comma, quote or newline),
// one of `allowed` when given, and on the disturbance axis a valid spec.
void read_label(const toml::value& e, const std::string& key, Axis& axis, const std::set<std::string>* allowed) {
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

// An axis: a list of values, or {from, to, count[, log]} for a numeric range.
void read_axis(const toml::value& v, Axis& axis, const std::set<std::string>* allowed) {
  const std::string key = "axes." + axis.name;
  axis.values.clear();
  axis.labels.clear();
  if (axis.numeric && v.is_table()) {
    read_range(v, key, axis);
  } else if (v.is_array()) {
    if (v.as_array().empty()) throw CampaignError(where(v) + ": key '" + key + "' must not be empty");
    if (v.as_array().size() > 100000) throw CampaignError(where(v) + ": key '" + key + "' has more than 100000 values");
    for (const toml::value& e : v.as_array()) {
      if (axis.numeric) {
        axis.values.push_back(read_number(e, key));
      } else {
        read_label(e, key, axis, allowed);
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

// [campaign]: name, seed, samples, integrator, reference_check; returns its `scenario` key.
std::string read_campaign_table(TableReader& top, KeyOrigins& origins, Campaign& c) {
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
    if (const toml::value* v = r.find("lanes")) {
      long lanes = -1;
      if (v->is_string() && v->as_string().str == "auto") {
        lanes = 0;
      } else if (v->is_integer()) {
        lanes = static_cast<long>(v->as_integer());
      }
      if (lanes != 0 && lanes != 1 && lanes != 4 && lanes != 8) {
        throw CampaignError(where(*v) + ": key 'campaign.lanes' must be \"auto\", 1, 4 or 8");
      }
      c.lanes = static_cast<int>(lanes);
    }
    r.string("scenario", scenario_key);
    r.finish();
  }
  return scenario_key;
}

// The base scenario (the embedded defaults when neither is given), and the disturbance
// bounds and sensor, which default to its own.
void read_base_scenario(Campaign& c, const std::string& path, const std::string& scenario_path,
                        const std::string& scenario_key) {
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
}

// [disturbance]: the bound d of each channel, and the random model's bandwidth.
void read_disturbance_table(TableReader& top, KeyOrigins& origins, Campaign& c) {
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
}

// [mismatch] (the mode) and [sensor] (noise and quantum of each group).
void read_mismatch_and_sensor_tables(TableReader& top, KeyOrigins& origins, Campaign& c) {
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
}

// A probability key of [success] strictly inside (0, 1), when given.
std::optional<double> read_open_fraction(TableReader& r, const char* key) {
  const toml::value* v = r.find(key);
  if (!v) return std::nullopt;
  const std::string full = std::string("success.") + key;
  const double p = read_number(*v, full);
  if (!(p > 0.0 && p < 1.0)) {
    throw CampaignError(where(*v) + ": key '" + full + "' must be in (0, 1) (exclusive), got " + format_double(p));
  }
  return p;
}

// [success]'s target on P(failure) (statistics.hpp): max_failure_probability, confidence,
// and the sequential rule, which needs the target it decides on.
void read_target(TableReader& r, SuccessCriteria& s) {
  s.max_failure_probability = read_open_fraction(r, "max_failure_probability");
  if (const auto conf = read_open_fraction(r, "confidence")) s.confidence = *conf;
  r.choice("sequential", s.sequential,
           {{"off", SequentialRule::off}, {"exact", SequentialRule::exact}, {"sprt", SequentialRule::sprt}});
  if (s.sequential != SequentialRule::off && !s.max_failure_probability) {
    throw CampaignError(where(*r.find("sequential")) + ": key 'success.sequential' is '" + to_string(s.sequential) +
                        "', which needs the target it decides on: set 'success.max_failure_probability' in (0, 1)");
  }
}

// [success]: the criteria of a successful run.
void read_success_table(TableReader& top, KeyOrigins& origins, Campaign& c) {
  if (const toml::value* t = top.table("success")) {
    TableReader r(*t, "success", origins);
    r.number("max_position_error", c.success.max_position_error);
    if (!(c.success.max_position_error > 0)) throw CampaignError(where(*t) + ": key 'success.max_position_error' must be > 0 m");
    r.boolean("require_band", c.success.require_band);
    r.number("max_torque_nyquist_share", c.success.max_torque_nyquist_share);
    if (!(c.success.max_torque_nyquist_share >= 0 && c.success.max_torque_nyquist_share <= 1)) {
      throw CampaignError(where(*t) + ": key 'success.max_torque_nyquist_share' must be in [0, 1]");
    }
    read_target(r, c.success);
    r.finish();
  }
}

// Axes: defaults from the base scenario, then the file's. An axis that sets a scenario key
// takes its names (a choice) and its default from the key's setting.
void read_axes(TableReader& top, KeyOrigins& origins, Campaign& c) {
  const std::set<std::string> gains_ok = {"paper84", "paper86"};
  std::array<std::set<std::string>, kCampaignAxisCount> names;
  std::array<const std::set<std::string>*, kCampaignAxisCount> allowed{};
  allowed[1] = &gains_ok;
  const Scenario& b = c.base;
  for (int a = 0; a < kCampaignAxisCount; ++a) {
    c.axes[a].name = kCampaignAxes[a];
    const Setting* key = *kCampaignAxisKeys[a] ? find_setting(kCampaignAxisKeys[a]) : nullptr;
    if (key && key->type == SettingType::choice) {
      names[a] = std::set<std::string>(key->choices.begin(), key->choices.end());
      allowed[a] = &names[a];
      single(c.axes[a], key->get_text(b));
    } else if (key) {
      single(c.axes[a], key->get_number(b));
    }
    c.axes[a].numeric = allowed[a] == nullptr && a != 6;
  }
  single(c.axes[1], "scenario");  // the base scenario's gains, as they are
  single(c.axes[2], 1.0);
  single(c.axes[6], "scenario");  // the base scenario's disturbance models
  single(c.axes[7], 0.0);
  single(c.axes[11], 1.0);
  for (int a = kAxisMScale; a <= kAxisBoundScale; ++a) single(c.axes[a], 1.0);
  if (const toml::value* t = top.table("axes")) {
    TableReader r(*t, "axes", origins);
    for (int a = 0; a < kCampaignAxisCount; ++a) {
      if (const toml::value* v = r.find(kCampaignAxes[a])) read_axis(*v, c.axes[a], allowed[a]);
    }
    r.finish();
  }
}

// The mismatch fractions in [0, 1), and at most kMaxRuns runs.
void check_mismatch_and_size(const Campaign& c, const std::string& path, const KeyOrigins& origins) {
  for (double p : c.axes[7].values) {
    if (!(p >= 0.0 && p < 1.0)) {
      throw CampaignError("campaign file '" + path + "': key 'axes.mismatch' must hold fractions in [0, 1) (" +
                          (origins.count("axes.mismatch") ? origins.at("axes.mismatch") : std::string("default")) +
                          "), got " + format_double(p) + ": the true mass and inertias would reach zero or below");
    }
  }

  // The physical factors: a mass or inertia must stay > 0, a bound >= 0.
  for (int a = kAxisMScale; a <= kAxisBoundScale; ++a) {
    const bool bound = a == kAxisBoundScale;
    for (double f : c.axes[a].values) {
      if (bound ? f >= 0.0 : f > 0.0) continue;
      const std::string key = std::string("axes.") + kCampaignAxes[a];
      throw CampaignError("campaign file '" + path + "': key '" + key + "' must hold factors " +
                          (bound ? ">= 0" : "> 0") + " (" + (origins.count(key) ? origins.at(key) : std::string("default")) +
                          "), got " + format_double(f) + (bound ? ": a bound d is a magnitude" : ": a mass or inertia must stay > 0"));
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
}

// Every cell's scenario must be valid before anything runs; an error names the cell, its
// values on the varying axes, and (for an axis that sets a scenario key) where it was set.
void validate_cells(const Campaign& c, const std::string& path, const KeyOrigins& origins) {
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
}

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
  const std::string scenario_key = read_campaign_table(top, origins, c);
  read_base_scenario(c, path, scenario_path, scenario_key);
  read_disturbance_table(top, origins, c);
  read_mismatch_and_sensor_tables(top, origins, c);
  read_success_table(top, origins, c);
  read_axes(top, origins, c);
  top.finish();
  check_mismatch_and_size(c, path, origins);
  c.fingerprint = fnv1a(c.scenario_text, fnv1a(c.source_text));
  validate_cells(c, path, origins);
  return c;
}

}  // namespace

const char* to_string(SequentialRule r) {
  switch (r) {
    case SequentialRule::exact: return "exact";
    case SequentialRule::sprt: return "sprt";
    case SequentialRule::off: break;
  }
  return "off";
}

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

Campaign load_campaign(const std::string& path, const std::string& scenario_path) {
  try {
    return load_campaign_impl(path, scenario_path);
  } catch (const CampaignError&) {
    throw;
  } catch (const ScenarioError& e) {  // from the shared TOML reader
    throw CampaignError(e.what());
  }
}

Campaign load_campaign_dir(const fs::path& dir) {
  const fs::path file = dir / "campaign.toml";
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) {
    throw CampaignError("'" + dir.string() + "' holds no campaign (no campaign.toml); give the --out directory of a campaign");
  }
  const fs::path scen = dir / "scenario.toml";
  return load_campaign(file.string(), fs::is_regular_file(scen, ec) ? scen.string() : "");
}

}  // namespace vtol

#include "vtolverify/model/scenario.hpp"

#include <algorithm>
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
#include "vtolverify/model/settings.hpp"


namespace vtol {

long Scenario::sample_count() const { return std::lround(sim.T / sim.t_s); }

namespace {
using detail::TableReader;
using detail::type_name;
using detail::where;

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

// One key of `f`'s table, when the file has it: its type and, for an integer or a choice,
// its range or names checked where it was written (file:line).
void read_setting(TableReader& r, const Setting& f, Scenario& s) {
  const std::string leaf = f.leaf(), key = r.full(leaf);
  const toml::value* v = r.find(leaf.c_str());
  if (!v) return;
  switch (f.type) {
    case SettingType::number: f.number(s) = detail::number_of(*v, key); return;
    case SettingType::integer: {
      const long n = detail::integer_of(*v, key);
      const SettingRange& g = f.range;
      if (static_cast<double>(n) < g.lo || static_cast<double>(n) > g.hi) {
        throw ScenarioError(where(*v) + ": key '" + key + "' must be " +
                            (std::isinf(g.hi) ? ">= " + std::to_string(std::lround(g.lo))
                                              : "in [" + std::to_string(std::lround(g.lo)) + ", " + std::to_string(std::lround(g.hi)) + "]") +
                            ", got " + std::to_string(n));
      }
      f.set_integer(s, n);
      return;
    }
    case SettingType::boolean: r.boolean(leaf.c_str(), f.flag(s)); return;
    case SettingType::choice:
    case SettingType::text: {
      std::string text;
      r.string(leaf.c_str(), text);
      if (f.type == SettingType::choice && std::find(f.choices.begin(), f.choices.end(), text) == f.choices.end()) {
        std::string allowed;
        for (const std::string& c : f.choices) allowed += (allowed.empty() ? "" : ", ") + c;
        throw ScenarioError(where(*v) + ": key '" + key + "' has value '" + text + "'; expected one of: " + allowed);
      }
      f.set_text(s, text);
      return;
    }
  }
}

// The table `path` of the file (its reader `r`): every setting of that table, then its
// sub-tables ([disturbance.z] under [disturbance]), each refused on an unknown key.
void read_table(TableReader& r, const std::string& path, Scenario& s, KeyOrigins& origins) {
  std::vector<std::string> children;
  for (const Setting& f : scenario_settings()) {
    const std::string table = f.table();
    if (table == path) {
      read_setting(r, f, s);
    } else if (table.rfind(path + ".", 0) == 0 && std::find(children.begin(), children.end(), table) == children.end()) {
      children.push_back(table);
    }
  }
  for (const std::string& child : children) {
    if (const toml::value* t = r.table(child.substr(path.size() + 1).c_str())) {
      TableReader rc(*t, child, origins);
      read_table(rc, child, s, origins);
      rc.finish();
    }
  }
}

// The top-level tables, in the order of a scenario file (the settings' order, then [mission]).
std::vector<std::string> top_tables() {
  std::vector<std::string> out;
  for (const Setting& f : scenario_settings()) {
    const std::string top = f.key.substr(0, f.key.find('.'));
    if (std::find(out.begin(), out.end(), top) == out.end()) out.push_back(top);
  }
  out.push_back("mission");
  return out;
}

void read_mission(TableReader& r, Scenario& s, KeyOrigins& origins) {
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
}

// The keys of TOML document `root` (read from `path`, whose directory a relative
// disturbance.table is taken from) over `base`: load_scenario's reading, shared with --set.
// The settings' table (settings.hpp) gives every key; the four parts it does not hold are
// read here: gains.preset before the gains, a [controller_model] present makes one (its
// keys not given are the true plant's, [plant] being read before it), disturbance.table after
// the channels, and [mission].
Scenario read_scenario_root(const toml::value& root, const std::string& path, const Scenario& base, KeyOrigins& origins) {
  Scenario s = base;
  TableReader top(root, "", origins);
  for (const std::string& name : top_tables()) {
    const toml::value* t = top.table(name.c_str());
    if (!t) continue;
    TableReader r(*t, name, origins);
    std::string preset, table_file;
    if (name == "gains" && r.string("preset", preset)) {
      try {
        apply_gain_preset(s, preset);
      } catch (const ScenarioError& e) {
        throw ScenarioError(where(*r.find("preset")) + ": key 'gains.preset': " + e.what());
      }
    }
    if (name == "controller_model" && !s.controller_model) s.controller_model = s.plant;
    const bool has_table_file = name == "disturbance" && r.string("table", table_file);
    if (name == "mission") read_mission(r, s, origins);
    read_table(r, name, s, origins);
    if (name == "disturbance") read_table_key(path, has_table_file ? r.find("table") : nullptr, table_file, s, origins);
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
  if (const Setting* f = find_setting(key)) return f->unit.c_str();
  const auto dot = key.rfind('.');
  const std::string leaf = dot == std::string::npos ? key : key.substr(dot + 1);
  if (key.rfind("mission.", 0) == 0) return leaf == "t_start" || leaf == "t_end" ? "s" : "m";  // a segment's times, or a position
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


// The range of every setting the scenario uses (settings.hpp), as "invalid value for KEY".
template <class Fail, class Num>
void validate_settings(const Scenario& s, const Fail& fail, const Num& num) {
  for (const Setting& f : scenario_settings()) {
    if (f.checked && !f.checked(s)) continue;
    if (f.type != SettingType::number && (f.type != SettingType::integer || f.unsigned_integer)) continue;
    const double v = f.type == SettingType::number ? f.get_number(s) : static_cast<double>(f.get_integer(s));
    const SettingRange& g = f.range;
    const bool above = g.open_lo ? v > g.lo : v >= g.lo, below = g.open_hi ? v < g.hi : v <= g.hi;
    if (std::isfinite(v) && above && below) continue;
    const std::string unit = f.unit.empty() || f.unit == "fractions of t_s" ? "" : " " + f.unit;
    if (std::isinf(g.lo) && std::isinf(g.hi)) fail(f.key, "must be finite, got " + num(v));
    if (std::isinf(g.hi)) fail(f.key, std::string("must be ") + (g.open_lo ? "> " : ">= ") + num(g.lo) + unit + ", got " + num(v));
    fail(f.key, std::string("must be in ") + (g.open_lo ? "(" : "[") + num(g.lo) + ", " + num(g.hi) + (g.open_hi ? ")" : "]") +
                    ", got " + num(v));
  }
}

// The relations between keys that no single key's range states.
template <class Fail, class Num>
void validate_relations(const Scenario& s, const KeyOrigins& origins, const Fail& fail, const Num& num) {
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
  if (s.sim.integrator == IntegratorKind::arkode && s.arkode.adaptive && !arkode_table_embedded(s.arkode.table)) {
    fail("arkode.table", "adaptive mode needs a table with an embedded error estimate; '" + s.arkode.table +
                             "' has none (zonneveld, dormand-prince, verner)");
  }
  const TimingEffects& tm = s.timing;
  if (!(tm.delay + 2.0 * tm.jitter < 1.0)) {
    fail("timing.jitter", "delay + 2 jitter must be < 1 so that each input is applied before the next "
                          "sample is taken; got delay " + num(tm.delay) + " and jitter " + num(tm.jitter));
  }
  if (s.sim.plant == PlantKind::euler && (tm.delay > 0.0 || tm.jitter > 0.0)) {
    fail(tm.delay > 0.0 ? "timing.delay" : "timing.jitter",
         "computation delay and sampling jitter need the hybrid plant (the Euler design model has no "
         "time between samples)");
  }
  const Saturation& sat = s.controller.saturation;
  if (!(sat.u_t_min < sat.u_t_max)) {
    fail("saturation.u_t_min", "must be < saturation.u_t_max = " + num(sat.u_t_max) + " N, got " + num(sat.u_t_min));
  }
  if (!(s.requirements.gain_margin_low < s.requirements.gain_margin_high)) {
    fail("requirements.gain_margin_low", "must be < requirements.gain_margin_high = " + num(s.requirements.gain_margin_high) +
                                             ", got " + num(s.requirements.gain_margin_low));
  }
  for (int i : {kPhi, kTheta}) {
    if (std::abs(s.initial_state[i]) >= std::numbers::pi / 2.0) {
      fail(std::string("initial_state.") + kStateKeys[i], "|angle| must be < pi/2 rad, got " + num(s.initial_state[i]));
    }
  }
}

// [mission]: every value finite, and each axis' segments in order without overlap.
template <class Fail, class Num>
void validate_mission(const Scenario& s, const Fail& fail, const Num& num) {
  auto finite = [&](const std::string& key, double v) {
    if (!std::isfinite(v)) fail(key, "must be finite, got " + num(v));
  };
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
  validate_settings(s, fail, num);
  validate_relations(s, origins, fail, num);
  validate_table(s, origins, fail, num);
  validate_mission(s, fail, num);
}

namespace {

// The value of setting `f` as JSON: a number, an integer (unsigned for the seed), a flag or a name.
nlohmann::json setting_json(const Setting& f, const Scenario& s) {
  switch (f.type) {
    case SettingType::number: return f.get_number(s);
    case SettingType::integer:
      return f.unsigned_integer ? nlohmann::json(static_cast<std::uint64_t>(f.get_integer(s))) : nlohmann::json(f.get_integer(s));
    case SettingType::boolean: return f.get_flag(s);
    case SettingType::choice:
    case SettingType::text: return f.get_text(s);
  }
  return nullptr;
}

std::string solver_method(const Scenario& s) {
  if (s.sim.plant == PlantKind::euler) return "none (Euler design model (19)-(24))";
  if (s.sim.integrator == IntegratorKind::rk4) return "classical RK4, one step per sample";
  if (s.sim.integrator == IntegratorKind::arkode) {
    return "ARKODE ERKStep, table " + s.arkode.table + (s.arkode.adaptive ? ", adaptive" : ", fixed steps");
  }
  return "CVODE Adams-Moulton, fixed-point iteration";
}

}  // namespace

nlohmann::json to_json(const Scenario& s) {
  using nlohmann::json;
  json j;  // [controller_model] is shown always: the true plant's values while none is set
  for (const Setting& f : scenario_settings()) {
    std::string pointer = "/" + f.key;
    std::replace(pointer.begin(), pointer.end(), '.', '/');
    j[json::json_pointer(pointer)] = setting_json(f, s);
  }
  j["simulation"]["samples"] = s.sample_count();
  j["solver"]["method"] = solver_method(s);
  j["gains"]["preset"] = s.gains_preset;
  const DistVec bounds = s.disturbance.bounds();
  for (int ch = 0; ch < kChannelCount; ++ch) j["disturbance"][kChannelNames[ch]]["bound"] = bounds[ch];
  if (const auto& table = s.disturbance.table) {  // the file and its length, not its rows
    j["disturbance"]["table"] = {{"source", table->source}, {"rows", table->rows.size()}, {"t_s", table->t_s}};
  }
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

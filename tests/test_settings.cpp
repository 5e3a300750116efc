// The scenario's field table (model/settings.hpp) through every path that derives from it:
// each key set by --set, written by scenario_toml and read back, shown by to_json with its
// unit, and refused by validate() just beyond its range. The expected values are the test's
// own choices, so a key missing from any one path fails here.
#define BOOST_TEST_MODULE settings
#include <boost/test/unit_test.hpp>

#include "test_util.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "vtolverify/io/files.hpp"
#include "vtolverify/model/settings.hpp"

using namespace vtol;
namespace fs = std::filesystem;

namespace {

// The scenario in which setting f is checked (arkode keys need the ARKODE integrator, and
// its tolerances adaptive mode with an embedded table; controller_model keys a model).
Scenario checking(const Setting& f) {
  Scenario s;
  s.sim.integrator = IntegratorKind::arkode;
  s.arkode.adaptive = true;
  s.arkode.table = "dormand-prince";
  s.controller_model = s.plant;
  BOOST_TEST_REQUIRE((!f.checked || f.checked(s)), f.key);
  return s;
}

// A value of f other than its default, inside its range, as a --set text.
std::string other_value(const Setting& f, const Scenario& s) {
  switch (f.type) {
    case SettingType::number: {
      const double v = f.get_number(s);
      const SettingRange& g = f.range;
      const double lo = std::max(g.lo, 0.0);
      double w = v + 0.375;                                     // no bound
      if (!std::isinf(g.lo)) w = std::max(v, lo) * 1.5 + 0.25;  // a least value
      if (!std::isinf(g.hi)) w = lo + 0.375 * (g.hi - lo);      // an interval
      if (w == v) w = lo + 0.625 * (g.hi - lo);
      return format_double(w);
    }
    case SettingType::integer: return std::to_string(f.get_integer(s) + 1);
    case SettingType::boolean: return f.get_flag(s) ? "false" : "true";
    case SettingType::choice: {
      const std::string now = f.get_text(s);
      for (const std::string& c : f.choices) {
        if (c != now) return "\"" + c + "\"";
      }
      return "";
    }
    case SettingType::text: return "\"other\"";
  }
  return "";
}

nlohmann::json at(const nlohmann::json& j, const std::string& key) {
  std::string pointer = "/" + key;
  std::replace(pointer.begin(), pointer.end(), '.', '/');
  return j.at(nlohmann::json::json_pointer(pointer));
}

}  // namespace

BOOST_AUTO_TEST_CASE(every_key_is_set_written_read_and_shown) {
  const fs::path dir = vtol::test::scratch_dir("settings", "round_trip", true);
  for (const Setting& f : scenario_settings()) {
    if (f.key.find(".kind") != std::string::npos) continue;  // "table" needs a file: below
    const Scenario base = checking(f);
    const std::string value = other_value(f, base);
    BOOST_TEST_REQUIRE(!value.empty(), f.key);
    KeyOrigins origins;
    const Scenario set = apply_scenario_setting(f.key + "=" + value, base, origins);
    BOOST_TEST(origins.count(f.key) == 1u, f.key);
    const std::string shown = setting_toml_value(f, set);
    BOOST_TEST(shown == value, f.key << ": --set " << value << " reads as " << shown);
    BOOST_TEST(shown != setting_toml_value(f, base), f.key);
    const fs::path file = dir / "scenario.toml";
    { std::ofstream(file) << scenario_toml(set); }
    KeyOrigins read;
    const Scenario back = load_scenario(file.string(), Scenario{}, read);
    BOOST_TEST(setting_toml_value(f, back) == value, f.key << " through scenario_toml");
    BOOST_TEST(at(to_json(set), f.key).dump() == at(to_json(back), f.key).dump(), f.key << " in to_json");
    BOOST_TEST(std::string(scenario_key_unit(f.key)) == f.unit, f.key);
  }
}

// The disturbance kinds other than "table" (which needs a file of values, test_table).
BOOST_AUTO_TEST_CASE(every_disturbance_kind_is_read) {
  for (const Setting& f : scenario_settings()) {
    if (f.key.find(".kind") == std::string::npos) continue;
    for (const std::string& kind : f.choices) {
      if (kind == "table") continue;
      KeyOrigins origins;
      const Scenario s = apply_scenario_setting(f.key + "=\"" + kind + "\"", Scenario{}, origins);
      BOOST_TEST(f.get_text(s) == kind, f.key);
    }
  }
}

// Each finite end of a number's range: the value at an open end, or just beyond a closed
// one, is refused naming the key; the other value of the first test case passes.
BOOST_AUTO_TEST_CASE(every_range_refuses_the_values_beyond_it) {
  int refused = 0;
  for (const Setting& f : scenario_settings()) {
    if (f.type != SettingType::number) continue;
    for (const bool low : {true, false}) {
      const double end = low ? f.range.lo : f.range.hi;
      if (std::isinf(end)) continue;
      const bool open = low ? f.range.open_lo : f.range.open_hi;
      const double beyond = open ? end : end + (low ? -1.0 : 1.0) * std::max(1.0, std::abs(end)) * 1e-9;
      Scenario s = checking(f);
      f.number(s) = beyond;
      KeyOrigins none;
      try {
        validate(s, none);
        BOOST_ERROR(f.key << " = " << beyond << " accepted");
      } catch (const ScenarioError& e) {
        BOOST_TEST(std::string(e.what()).find("'" + f.key + "'") != std::string::npos, e.what());
        ++refused;
      }
    }
  }
  BOOST_TEST(refused >= 20);  // t_s, T, the tolerances, the plants, timing, requirements, ...
}

// A [controller_model] names only what differs: its other keys are the true plant's, that
// of the same file ([plant] is read first).
BOOST_AUTO_TEST_CASE(a_controller_model_takes_its_files_plant) {
  const fs::path file = vtol::test::scratch_dir("settings", "model", true) / "s.toml";
  { std::ofstream(file) << "[controller_model]\nI_x = 0.05\n\n[plant]\nm = 2.0\n"; }
  KeyOrigins origins;
  const Scenario s = load_scenario(file.string(), Scenario{}, origins);
  BOOST_TEST_REQUIRE(s.controller_model.has_value());
  BOOST_TEST(s.controller_model->m == 2.0);
  BOOST_TEST(s.controller_model->I_x == 0.05);
  BOOST_TEST(s.controller_model->I_y == s.plant.I_y);
}

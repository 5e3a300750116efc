// Scenario files: the shipped paper.toml equals the embedded defaults; bad files are
// rejected with a message that names the key and the line.
#define BOOST_TEST_MODULE scenario
#include <boost/test/unit_test.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "vtolverify/model/scenario.hpp"

using namespace vtol;
namespace fs = std::filesystem;

namespace {

fs::path write_temp(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "vtolverify_test_scenario";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// Loads `text` and returns the error message (empty when it loaded and validated).
std::string error_of(const std::string& text) {
  const fs::path p = write_temp("bad.toml", text);
  try {
    KeyOrigins o;
    const Scenario s = load_scenario(p.string(), Scenario{}, o);
    validate(s, o);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& hay, const std::string& needle) {
  return hay.find(needle) != std::string::npos;
}

}  // namespace

BOOST_AUTO_TEST_CASE(paper_toml_equals_embedded_defaults) {
  KeyOrigins o;
  const Scenario file = load_scenario(VTOLVERIFY_SOURCE_DIR "/verification/scenarios/paper.toml", Scenario{}, o);
  validate(file, o);
  BOOST_TEST(to_json(file).dump() == to_json(Scenario{}).dump());
  // And it is not vacuous: a changed file gives a changed scenario.
  const Scenario other = load_scenario(write_temp("m.toml", "[plant]\nm = 2.5\n").string(), Scenario{}, o);
  BOOST_TEST(to_json(other).dump() != to_json(Scenario{}).dump());
  BOOST_TEST(other.plant.m == 2.5);
}

BOOST_AUTO_TEST_CASE(gain_preset_then_override) {
  KeyOrigins o;
  const Scenario s = load_scenario(
      write_temp("g.toml", "[gains]\npreset = \"paper86\"\nk_z2 = 0.75\n").string(), Scenario{}, o);
  BOOST_TEST(s.controller.gains.k2[kChZ] == 0.75);
  BOOST_TEST(s.controller.gains.lambda[kChPhi] == 50.0);  // from (86)
  BOOST_TEST(s.gains_preset == "paper86");
}

BOOST_AUTO_TEST_CASE(mission_segments_replace_an_axis) {
  KeyOrigins o;
  const Scenario s = load_scenario(
      write_temp("mi.toml", "[[mission.x]]\nt_start = 1\nt_end = 2\nto = -3\n").string(), Scenario{}, o);
  BOOST_TEST(s.mission.axes[0].segments.size() == 1u);
  BOOST_TEST(s.mission.at(5.0)[0].pos == -3.0);
  BOOST_TEST(s.mission.axes[2].segments.size() == 2u);  // z untouched
}

BOOST_AUTO_TEST_CASE(unknown_key_names_key_and_line) {
  const std::string e = error_of("[plant]\nm = 3.0\nmass = 2.0\n");
  BOOST_TEST(contains(e, "unknown key 'plant.mass'"), e);
  BOOST_TEST(contains(e, ":3"), e);
}

BOOST_AUTO_TEST_CASE(unknown_table_is_rejected) {
  const std::string e = error_of("[plantt]\nm = 3.0\n");
  BOOST_TEST(contains(e, "unknown key 'plantt'"), e);
}

BOOST_AUTO_TEST_CASE(wrong_type_names_key) {
  const std::string e = error_of("[simulation]\nt_s = \"fast\"\n");
  BOOST_TEST(contains(e, "'simulation.t_s' must be a number"), e);
  BOOST_TEST(contains(e, ":2"), e);
}

BOOST_AUTO_TEST_CASE(bad_choice_lists_alternatives) {
  const std::string e = error_of("[controller]\ntype = \"pid\"\n");
  BOOST_TEST(contains(e, "controller.type"), e);
  BOOST_TEST(contains(e, "dtqsmc, dtsmc"), e);
}

BOOST_AUTO_TEST_CASE(out_of_range_values_name_key_and_line) {
  struct Case { const char* text; const char* key; };
  const Case cases[] = {
      {"[simulation]\nt_s = 0.0\n", "simulation.t_s"},
      {"[simulation]\nt_s = -0.001\n", "simulation.t_s"},
      {"[simulation]\nt_s = 60.0\n", "simulation.t_s"},  // >= T
      {"[plant]\nm = -3\n", "plant.m"},
      {"[plant]\nI_y = 0\n", "plant.I_y"},
      {"[saturation]\ntau_max = 0\n", "saturation.tau_max"},
      {"[saturation]\nu_t_max = -1\n", "saturation.u_t_max"},
      {"[[mission.z]]\nt_start = 5\nt_end = 5\nto = 1\n", "mission.z[0].t_end"},
      {"[solver]\nrtol = -1e-6\n", "solver.rtol"},
      {"[simulation]\nt_s = 1e-9\n", "simulation.t_s"},  // 5e10 samples: does not fit in memory
  };
  for (const Case& c : cases) {
    const std::string e = error_of(c.text);
    BOOST_TEST(contains(e, std::string("'") + c.key + "'"), c.text << " -> " << e);
    BOOST_TEST(contains(e, "bad.toml:"), c.text << " -> " << e);
  }
}

BOOST_AUTO_TEST_CASE(malformed_and_duplicate_toml) {
  std::string e = error_of("[plant\nm = 3\n");
  BOOST_TEST(contains(e, "not valid TOML"), e);
  e = error_of("[plant]\nm = 3\nm = 4\n");
  BOOST_TEST(!e.empty());
  BOOST_TEST(contains(e, "not valid TOML"), e);
  e = error_of("[simulation]\nT = nan\n");
  BOOST_TEST(contains(e, "simulation.T"), e);
}

BOOST_AUTO_TEST_CASE(missing_file) {
  KeyOrigins o;
  BOOST_CHECK_THROW(load_scenario("/nonexistent/x.toml", Scenario{}, o), ScenarioError);
}

// --set KEY=VALUE: the same keys as a file gives the same scenario (a second reading of the
// same text, through load_scenario), for a number, a string, a boolean and a nested key;
// the origins say "--set"; a later pair wins.
BOOST_AUTO_TEST_CASE(set_pairs_read_as_a_file_reads_them) {
  const fs::path p = write_temp("set.toml",
                                "[plant]\nm = 1.25\n[controller]\ntype = \"dtsmc\"\n[saturation]\nenabled = false\n"
                                "[disturbance.z]\namplitude = 0.2\n");
  KeyOrigins from_file;
  const Scenario f = load_scenario(p.string(), Scenario{}, from_file);
  KeyOrigins o;
  Scenario s;
  for (const char* kv : {"plant.m=3", "plant.m=1.25", "controller.type=dtsmc", "saturation.enabled=false",
                         "disturbance.z.amplitude = 0.2"}) {
    s = apply_scenario_setting(kv, s, o);
  }
  BOOST_TEST(to_json(s).dump() == to_json(f).dump());
  BOOST_TEST(s.plant.m == 1.25);  // the later pair
  BOOST_TEST(!s.controller.saturation.enabled);
  BOOST_TEST((s.controller.type == ControllerType::dtsmc));
  BOOST_TEST(o.at("plant.m") == "--set");
  BOOST_TEST(o.at("disturbance.z.amplitude") == "--set");
  // A quoted string is the same as a bare word.
  KeyOrigins o2;
  BOOST_TEST((apply_scenario_setting("controller.type=\"dtsmc\"", Scenario{}, o2).controller.type == ControllerType::dtsmc));
}

// Its messages are the reader's, with the key, the unit and the valid keys, word for word.
BOOST_AUTO_TEST_CASE(set_errors_are_the_readers) {
  auto error = [](const std::string& kv) {
    try {
      KeyOrigins o;
      validate(apply_scenario_setting(kv, Scenario{}, o), o);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  BOOST_TEST(error("plant.m=4kg") == "--set: key 'plant.m' must be a number, got string; plant.m is in kg: write a plain number");
  BOOST_TEST(error("simulation.t_s=4ms") ==
             "--set: key 'simulation.t_s' must be a number, got string; simulation.t_s is in s: write a plain number");
  BOOST_TEST(error("plant.mass=2") == "--set: unknown key 'plant.mass'; valid keys of [plant]: I_x, I_y, I_z, g, m");
  BOOST_TEST(error("plant.m=-1") == "invalid value for 'plant.m' (set at --set): must be > 0 kg, got -1");
  BOOST_TEST(error("controller.type=pid") ==
             "--set: key 'controller.type' has value 'pid'; expected one of: dtqsmc, dtsmc");
  BOOST_TEST(error("saturation.enabled=yes") == "--set: key 'saturation.enabled' must be true or false, got string");
  BOOST_TEST(error("plant.m") ==
             "--set: expected KEY=VALUE (a scenario key as in a TOML file, e.g. plant.m=2.5), got 'plant.m'");
  BOOST_TEST(error("plant.m=1.5").empty());
}

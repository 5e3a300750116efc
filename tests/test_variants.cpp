// The scenario variants of the report: the plausible-inertia scenario file, when a variant
// runs and when it is skipped, and the report's list of the verdicts that change.
#define BOOST_TEST_MODULE variants
#include <boost/test/unit_test.hpp>

#include "test_util.hpp"

#include <filesystem>
#include <regex>
#include <nlohmann/json.hpp>

#include "vtolverify/judgement/findings.hpp"
#include "vtolverify/rendering/report.hpp"
#include "vtolverify/studies/variants.hpp"

namespace utf = boost::unit_test;  // end_to_end: a flight-heavy case, run in the Release suite only

using namespace vtol;
namespace fs = std::filesystem;

BOOST_AUTO_TEST_CASE(plausible_inertia_file_matches_the_variant_and_its_derivation) {
  KeyOrigins origins;
  const Scenario file = load_scenario(std::string(VTOLVERIFY_SOURCE_DIR) + "/verification/scenarios/plausible_inertia.toml",
                                      Scenario{}, origins);
  const Scenario v = plausible_inertia(Scenario{});
  // The variant's inertias are the file's, exactly (both are decimal literals of the same text).
  BOOST_TEST(v.plant.I_x == file.plant.I_x);
  BOOST_TEST(v.plant.I_y == file.plant.I_y);
  BOOST_TEST(v.plant.I_z == file.plant.I_z);
  // The file's derivation by hand: four 0.25-kg motors at 0.25 m (X frame) and a 2-kg sphere of
  // radius 0.1 m give I_x = 0.0390625, I_z = 0.0705 kg*m^2; the file rounds each to 0.01.
  BOOST_TEST(std::abs(file.plant.I_x - (4 * 0.25 * 0.0625 / 2 + 0.4 * 2 * 0.01)) < 0.005);
  BOOST_TEST(std::abs(file.plant.I_z - (4 * 0.25 * 0.0625 + 0.4 * 2 * 0.01)) < 0.005);
  BOOST_TEST(file.plant.I_z <= file.plant.I_x + file.plant.I_y);  // any rigid body
  // Nothing else changes.
  BOOST_TEST(to_json(file).dump() != to_json(Scenario{}).dump());
  Scenario back = v;
  back.plant = PlantParams{};
  BOOST_TEST(to_json(back).dump() == to_json(Scenario{}).dump());
}

BOOST_AUTO_TEST_CASE(controller_model_gets_the_same_inertias) {
  Scenario s;
  s.controller_model = PlantParams{};
  s.controller_model->m = 3.3;
  const Scenario v = plausible_inertia(s);
  BOOST_TEST(v.controller_model->I_x == kPlausibleIxy);
  BOOST_TEST(v.controller_model->I_z == kPlausibleIz);
  BOOST_TEST(v.controller_model->m == 3.3);
}

BOOST_AUTO_TEST_CASE(a_vehicle_of_its_own_is_not_replaced) {
  Scenario s;
  s.plant.I_y = 0.05;  // a user's vehicle: the variant would answer no question
  const std::vector<VariantResult> r = run_variants(s, ReportOptions{1, false});
  BOOST_TEST_REQUIRE(r.size() == 1u);
  BOOST_TEST(!r[0].skipped.empty());
  BOOST_TEST(r[0].verdicts.empty());
}

// A short grid (3-s flights) with its variant: every finding is evaluated on the variant, and the
// report states as many changed verdicts as the two lists differ in, naming each.
BOOST_AUTO_TEST_CASE(report_lists_exactly_the_changed_verdicts, *utf::label("end_to_end")) {
  Scenario s;
  s.sim.T = 3.0;
  ReportOptions o{0, false, true};
  // The searches, the certificates and the repair are test_robustness's, test_certify's and
  // test_assess's; here only the variant matters (their findings are not testable on both).
  o.robustness.enabled = false;
  o.certificates.enabled = false;
  o.repair.enabled = false;
  ReportData d = run_report(s, o);
  const std::vector<Finding> fs_base = report_findings(d);
  BOOST_TEST_REQUIRE(d.variants.size() == 1u);
  const VariantResult& v = d.variants[0];
  BOOST_TEST_REQUIRE(v.skipped.empty());
  BOOST_TEST(!v.data);  // judged, then released
  BOOST_TEST_REQUIRE(v.verdicts.size() == fs_base.size());
  std::size_t changed = 0;
  for (std::size_t i = 0; i < fs_base.size(); ++i) changed += v.verdicts[i].verdict != fs_base[i].verdict;
  const fs::path dir = fs::temp_directory_path() / "vtolverify_test_variants";
  fs::remove_all(dir);
  fs::create_directories(dir);
  write_report(d, fs_base, dir, {});
  const std::string md = vtol::test::slurp(dir / "report.md");
  std::smatch m;
  BOOST_TEST_REQUIRE(std::regex_search(md, m, std::regex("([0-9]+) of ([0-9]+) verdicts change")));
  BOOST_TEST(std::stoul(m[1].str()) == changed);
  BOOST_TEST(std::stoul(m[2].str()) == fs_base.size());
  const nlohmann::json j = nlohmann::json::parse(vtol::test::slurp(dir / "report.json"));
  BOOST_TEST(j["variants"][0]["findings"].size() == fs_base.size());
  fs::remove_all(dir);
  // The variant's verdicts are its own grid's: the same grid flown and judged apart.
  ReportOptions alone = o;
  alone.variants = false;
  const std::vector<Finding> fs_variant = evaluate_findings(run_report(plausible_inertia(s), alone));
  BOOST_TEST_REQUIRE(fs_variant.size() == v.verdicts.size());
  for (std::size_t i = 0; i < fs_variant.size(); ++i) {
    BOOST_TEST(v.verdicts[i].verdict == fs_variant[i].verdict, fs_variant[i].id);
    BOOST_TEST(v.verdicts[i].headline == fs_variant[i].headline, fs_variant[i].id);
  }
}

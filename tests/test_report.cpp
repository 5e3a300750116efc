// The full verification report on the paper's case: every section of report.json, the
// names scripts rely on, the files behind the tables, and verdicts backed by computation.
#define BOOST_TEST_MODULE report
#include <boost/test/unit_test.hpp>

#include "test_util.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <nlohmann/json.hpp>

#include "vtolverify/output/figures.hpp"
#include "vtolverify/judgement/findings.hpp"
#include "vtolverify/rendering/report.hpp"

using namespace vtol;
namespace fs = std::filesystem;

namespace {

using vtol::test::slurp;

std::string join_for_test(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : "; ") + s;
  return out;
}

// A case of its own: (86) with the zoh design at 4 ms, sgn law, consistent feed-forward.
Scenario own_case() {
  Scenario s;
  apply_gain_preset(s, "paper86");
  s.sim.t_s = 0.004;
  s.controller.design_model = DesignModel::zoh;
  s.controller.feedforward = Feedforward::consistent;
  return s;
}

// The report is computed once (about 15 s on 2 cores) and shared by every test case.
struct Report {
  fs::path dir = fs::temp_directory_path() / "vtolverify_test_report";
  nlohmann::json j;
  std::vector<FigureResult> figures;
  Report() {
    fs::remove_all(dir);
    fs::create_directories(dir);
    ReportOptions o{0, false, false};  // variants: test_variants
    o.repair.own = own_case();         // a file's own case, as `report --config tuned.toml`
    ReportData d = run_report(Scenario{}, o);
    const std::vector<Finding> fs = report_findings(d);
    figures = render_report_figures(d, dir, 2);
    write_report(d, fs, dir, figures);
    j = nlohmann::json::parse(slurp(dir / "report.json"));
  }
};
const Report& shared_report() {
  static const Report r;
  return r;
}
struct Fixture {
  const fs::path& dir = shared_report().dir;
  const nlohmann::json& j = shared_report().j;
  const std::vector<FigureResult>& figures = shared_report().figures;
};

const std::set<std::string> kGains = {"paper84", "paper86"};
const std::set<std::string> kPlants = {"hybrid", "euler"};
const std::set<std::string> kControllers = {"dtqsmc", "dtsmc"};
const std::set<std::string> kChannels = {"z", "phi", "theta", "psi"};
const std::set<std::string> kInputs = {"u_t", "tau_phi", "tau_theta", "tau_psi"};
const char* const kInputs_ordered[4] = {"u_t", "tau_phi", "tau_theta", "tau_psi"};
const std::set<double> kTs = {0.001, 0.005, 0.01, 0.0125};

void check_key(const nlohmann::json& e, bool plant = true) {
  BOOST_TEST(kGains.count(e["gains"].get<std::string>()) == 1u);
  BOOST_TEST(kTs.count(e["ts"].get<double>()) == 1u);
  if (plant) BOOST_TEST(kPlants.count(e["plant"].get<std::string>()) == 1u);
  if (e.contains("controller")) BOOST_TEST(kControllers.count(e["controller"].get<std::string>()) == 1u);
}

}  // namespace

BOOST_FIXTURE_TEST_SUITE(full_report, Fixture)

BOOST_AUTO_TEST_CASE(report_json_carries_every_section) {
  for (const char* k : {"conditions", "fitness", "qsm", "chattering", "mismatch", "findings", "sensitivity", "config", "program"}) {
    BOOST_TEST(j.contains(k), k);
  }
  // 2 gain sets x 4 t_s x 2 controllers x 2 feed-forward x 2 plants = 64 flights.
  BOOST_TEST(j["runs"].size() == 64u);
  // Conditions for every gain set and t_s.
  std::set<std::pair<std::string, double>> seen;
  for (const auto& c : j["conditions"]) {
    check_key(c, false);
    for (const char* k : {"channel", "id", "reference", "value", "limit", "pass"}) BOOST_TEST(c.contains(k), k);
    seen.insert({c["gains"].get<std::string>(), c["ts"].get<double>()});
  }
  BOOST_TEST(seen.size() == 8u);
  for (const auto& e : j["fitness"]) {
    check_key(e);
    for (const char* k : {"state", "value", "paper"}) BOOST_TEST(e.contains(k), k);
  }
  // `fitness` is Tables 2-3 reproduced: DTQSMC, law as printed, one element per
  // {gains, ts, plant, state}; every flight is in `fitness_all`.
  BOOST_TEST(j["fitness"].size() == 2u * 4u * 2u * 6u);
  std::set<std::string> keys;
  for (const auto& e : j["fitness"]) {
    keys.insert(e["gains"].get<std::string>() + e["plant"].get<std::string>() + e["state"].get<std::string>() +
                std::to_string(e["ts"].get<double>()));
  }
  BOOST_TEST(keys.size() == j["fitness"].size());
  BOOST_TEST(j["fitness_all"].size() == 64u * 6u);
  for (const auto& e : j["qsm"]) {
    check_key(e);
    BOOST_TEST(kChannels.count(e["channel"].get<std::string>()) == 1u);
    for (const char* k : {"band", "max_abs_after_reaching", "inside_fraction", "sign_alternation_rate", "verdict"}) {
      BOOST_TEST(e.contains(k), k);
    }
  }
  BOOST_TEST(j["qsm"].size() == 64u * 4u);
  for (const auto& e : j["chattering"]) {
    check_key(e);
    BOOST_TEST(kInputs.count(e["input"].get<std::string>()) == 1u);
    for (const char* k : {"saturation_fraction", "sign_flip_rate", "total_variation_per_s"}) BOOST_TEST(e[k].is_number(), k);
  }
  BOOST_TEST(j["mismatch"]["one_step"].size() > 0u);
  for (const auto& e : j["mismatch"]["one_step"]) {
    for (const char* k : {"gains", "ts", "h", "state", "max_abs", "rms"}) BOOST_TEST(e.contains(k), k);
    BOOST_TEST(e["h"].get<double>() == e["ts"].get<double>());
  }
  BOOST_TEST(j["mismatch"]["closed_loop"].size() == 32u);
  for (const auto& e : j["mismatch"]["closed_loop"]) {
    for (const char* s : {"x", "z", "phi", "psi_dot"}) BOOST_TEST(e["max_abs"][s].is_number(), s);
    for (const char* c : {"z", "phi", "theta", "psi"}) BOOST_TEST(e["s_next_max_abs"][c].is_number(), c);
  }
  BOOST_TEST(j["mismatch"]["one_step_ladder"]["h"].size() >= 5u);
}

BOOST_AUTO_TEST_CASE(paper_values_only_in_the_paper_column) {
  int with_paper = 0;
  for (const auto& e : j["fitness"]) {
    if (e["paper"].is_null()) continue;
    ++with_paper;
    // The computed value is never the published one (the mission differs, errata E17);
    // equality would mean a published number leaked into a result.
    BOOST_TEST(e["value"].get<double>() != e["paper"].get<double>());
  }
  BOOST_TEST(with_paper == 2 * 4 * 2 * 6);  // one per {gains, ts, plant, state}
}

// Verdicts that follow from results established independently in the unit tests.
BOOST_AUTO_TEST_CASE(pinned_verdicts) {
  // The finding whose claim starts with `start` (a null JSON if there is none).
  auto finding = [&](const std::string& start) -> nlohmann::json {
    for (const auto& f : j["findings"]) {
      if (f["claim"].get<std::string>().rfind(start, 0) == 0) return f;
    }
    return {{"verdict", "missing"}, {"evidence", ""}};
  };
  auto verdict = [&](const std::string& start) { return finding(start)["verdict"].get<std::string>(); };
  auto evidence = [&](const std::string& start) { return finding(start)["evidence"].get<std::string>(); };
  // test_admissibility: hand values of (34), (60)-(62) for (84), (86).
  BOOST_TEST(verdict("The gains satisfy the inequalities") == "holds");
  // k_z1 = -1e-5 and -5e-6 are not < -1 as printed, but < 1 as the proof needs: an erratum (E10).
  BOOST_TEST(verdict("The paper's gains meet Theorem 1") == "erratum");
  // |1 - t_s lambda| < 1 everywhere on the grid (largest t_s lambda 1.25).
  BOOST_TEST(verdict("At the paper's gains and sample times the error converges") == "holds");
  BOOST_TEST(verdict("On S = 0 the error converges exponentially for any positive lambda") == "fails");
  // ZOH radius of phi at 12.5 ms is 2.17 (identified from CVODE runs in test_admissibility).
  BOOST_TEST(verdict("The Euler-designed sliding law is stable") == "fails");
  BOOST_TEST(evidence("The Euler-designed sliding law is stable").find("paper84 t_s=0.0125 phi: 2.17") != std::string::npos);
  BOOST_TEST(evidence("The Euler-designed sliding law is stable").find("paper86") == std::string::npos);
  // The reaching-law identity (test_controller) plus the band (test_analyses).
  BOOST_TEST(verdict("DTQSMC (tanh): the same with the consistent feed-forward") == "holds");
  // As printed, S_z ~ -z_dd_d ~ 0.58 >> band 1e-4 (test_controller, as-printed residual).
  BOOST_TEST(verdict("DTQSMC (tanh): after reaching") == "fails");
  BOOST_TEST(verdict("The fitness values of Tables 2 and 3") == "not testable");
  // Claims on the published mission are not testable on its reconstruction (errata E17),
  // whatever the numbers; F14's tracking part is reported beside.
  BOOST_TEST(verdict("The fitness of x increases slightly") == "not testable");
  // The tracking claims are judged on the mission (it tracks; the published part is not
  // testable on its reconstruction); the searches find (84) failing from a centimetre-sized
  // offset (test_robustness flies the edges again), which is the whole loop's claim, F20.
  BOOST_TEST(verdict("The DTQSMC drives every state") == "not testable");
  BOOST_TEST(evidence("The DTQSMC drives every state").find("Tracking: holds. On the mission: holds.") == 0u);
  BOOST_TEST(verdict("The entire closed-loop system is stable") == "fails");
}

// The hold term explains z on the true plant (test_analyses: the closed form by hand, and a
// disturbance-free flight reaching 0.97 of it): with the consistent feed-forward the DTQSMC's
// max|S_z| lies beyond the Euler band and within the sampled-data band at every cell.
BOOST_AUTO_TEST_CASE(z_on_the_true_plant_within_the_sampled_data_band) {
  BOOST_TEST_REQUIRE(j.contains("verdict_rules"));
  int cells = 0;
  for (const auto& e : j["verdict_rules"]["z_sampled_data_band"]) {
    if (e["controller"] != "dtqsmc" || e["feedforward"] != "consistent") continue;
    ++cells;
    const double m = e["max_abs_after_reaching"].get<double>();
    BOOST_TEST(m > e["band"].get<double>(), e.dump());
    BOOST_TEST(m <= e["sampled_data_band"].get<double>(), e.dump());
    BOOST_TEST(e["bin"] == "within the sampled-data band");
  }
  BOOST_TEST(cells == 8);
  BOOST_TEST(j["verdict_rules"]["thresholds"].size() == threshold_list().size());
  BOOST_TEST(j["verdict_rules"]["design_model_adequacy"].size() == 32u);  // 8 cells x 4 channels
}

// Section 5d (repair.hpp) against values computed elsewhere:
//  - (84) with the Euler design is exactly the grid's DTQSMC / consistent / hybrid run, so its
//    saturation shares are that run's (two code paths, one flight);
//  - every certified band is >= the flight's own max|S| (soundness on the nominal flight) and
//    >= d t_s (1 + lambda t_s / 2), the supremum of one sample's disturbance term D alone
//    (certificate.hpp: the j = 0 term of the sum, for the zoh design's S(k+1) = G + D + ...);
//  - F22's verdict is what its rule gives on the cells as written to the JSON.
BOOST_AUTO_TEST_CASE(repair_section_agrees_with_the_grid_and_the_certificate) {
  BOOST_TEST_REQUIRE(j.contains("repair"));
  const auto& r = j["repair"];
  BOOST_TEST(r["cells"].size() == 17u);  // 16 and the own case, last
  BOOST_TEST(r["tuned"].size() == 16u);
  const std::array<double, 4> d = {0.1, 0.1, 0.12, 0.06};
  const Gains g84 = Gains::paper84(), g86 = Gains::paper86();
  bool f22 = true;
  int compared = 0;
  for (const auto& c : r["cells"]) {
    const double ts = c["t_s"].get<double>();
    const std::string gains = c["gains"].get<std::string>();
    const bool zoh = c["design_model"] == "zoh";
    for (int ch = 0; ch < 4; ++ch) {
      const auto& x = c["channels"][static_cast<std::size_t>(ch)];
      // The sample that sets max|S|: an instant of the flight, on the grid of t_s, and never
      // t = 0 where S is above 0 somewhere: every flight starts on the reference, S(0) = 0.
      const double at = x["max_abs_S_t"].get<double>();
      BOOST_TEST((at >= 0.0 && std::abs(at / ts - std::round(at / ts)) < 1e-6), c.dump());
      if (x["max_abs_S"].get<double>() > 0.0) BOOST_TEST(at > 0.0, c.dump());
      if (!x["certified_band"].is_null()) {
        BOOST_TEST(x["certified_band"].get<double>() >= x["max_abs_S"].get<double>(), c.dump());
        const double lam = gains == "paper86" ? g86.lambda[ch] : gains == "paper84" ? g84.lambda[ch] : 0.0;
        if (zoh && lam > 0.0) {
          BOOST_TEST(x["certified_band"].get<double>() >= d[ch] * ts * (1.0 + lam * ts / 2.0) * (1.0 - 1e-12));
        }
      }
      if (gains == "paper84" && !zoh) {
        for (const auto& e : j["chattering"]) {
          if (e["gains"] == "paper84" && e["ts"] == ts && e["plant"] == "hybrid" && e["controller"] == "dtqsmc" &&
              e["feedforward"] == "consistent" && e["input"] == kInputs_ordered[ch]) {
            BOOST_TEST(e["saturation_fraction"].get<double>() == x["saturation_share"].get<double>());
            ++compared;
          }
        }
      }
      if (gains == "paper84" && zoh && ts >= 0.005) {  // F22: against the held disturbance's beta x the Euler band
        const double beta = 1.0 + g84.lambda[ch] * ts / 2.0;
        const bool ok = x["saturation_share"].get<double>() == 0.0 &&
                        (ch == 0 || x["sign_flip_rate"].get<double>() <= 0.05) && !x["euler_band"].is_null() &&
                        x["max_abs_S"].get<double>() <= beta * x["euler_band"].get<double>();
        f22 = f22 && ok;
      }
    }
  }
  BOOST_TEST(compared == 16);  // 4 t_s x 4 inputs
  // The own case is flown as given: its t_s and design, and its certificate bounds its flight.
  const auto& own = r["cells"].back();
  BOOST_TEST(own["gains"] == "scenario");
  BOOST_TEST(own["t_s"].get<double>() == 0.004);
  BOOST_TEST(own["design_model"] == "zoh");
  for (const auto& f : j["findings"]) {
    if (f["claim"].get<std::string>().rfind("Derived on the exact zero-order-hold model", 0) != 0) continue;
    BOOST_TEST(f["verdict"] == (f22 ? "holds" : "fails"));
  }
}

BOOST_AUTO_TEST_CASE(findings_have_verdicts_and_evidence) {
  const std::set<std::string> verdicts = {"holds", "fails", "not testable", "erratum"};
  BOOST_TEST(j["findings"].size() >= 10u);
  for (const auto& f : j["findings"]) {
    BOOST_TEST(verdicts.count(f["verdict"].get<std::string>()) == 1u);
    BOOST_TEST(!f["evidence"].get<std::string>().empty());
  }
}

// Spot checks of computed results against independent knowledge:
//  - the ZOH loop of phi at 12.5 ms with (84) is unstable (radius 2.17, see test_admissibility);
//  - with the consistent feed-forward the DTQSMC stays in its band on the design model
//    (the reaching-law identity of test_controller, plus the band of test_analyses);
//  - the one-step defect of forward Euler is second order.
BOOST_AUTO_TEST_CASE(results_agree_with_the_unit_level_checks) {
  bool found = false;
  for (const auto& c : j["conditions"]) {
    if (c["gains"] == "paper84" && c["ts"] == 0.0125 && c["channel"] == "phi" && c["id"] == "zoh_spectral_radius") {
      found = true;
      BOOST_TEST(c["pass"] == false);
      BOOST_TEST(std::abs(c["value"].get<double>() - 2.17) < 0.01);
    }
  }
  BOOST_TEST(found);
  for (const auto& q : j["qsm"]) {
    if (q["plant"] == "euler" && q["controller"] == "dtqsmc" && q["feedforward"] == "consistent") {
      BOOST_TEST(q["verdict"] == "holds", q.dump());
    }
  }
  // Position and velocity defects are O(h^2) (attitude is driven through the torque only).
  BOOST_TEST(std::abs(j["mismatch"]["one_step_ladder"]["group_order"]["position"].get<double>() - 2.0) < 0.1);
  BOOST_TEST(std::abs(j["mismatch"]["one_step_ladder"]["group_order"]["velocity"].get<double>() - 2.0) < 0.1);
}

BOOST_AUTO_TEST_CASE(every_table_has_its_csv_and_the_html_is_self_contained) {
  const std::string md = slurp(dir / "report.md"), html = slurp(dir / "report.html");
  std::size_t tables = 0;
  for (std::size_t pos = md.find("(data: `"); pos != std::string::npos; pos = md.find("(data: `", pos + 1)) {
    const std::size_t end = md.find('`', pos + 8);
    const std::string name = md.substr(pos + 8, end - pos - 8);
    BOOST_TEST(fs::exists(dir / name), name);
    BOOST_TEST(slurp(dir / name).find('\n') != std::string::npos, name);
    ++tables;
  }
  BOOST_TEST(tables >= 10u);
  BOOST_TEST(html.find("<table>") != std::string::npos);
  BOOST_TEST(html.find("src=\"http") == std::string::npos);   // nothing fetched from the network
  BOOST_TEST(html.find("Errata ledger") != std::string::npos);
  BOOST_TEST(md.find("reconstruction") != std::string::npos);  // the mission caveat is stated
  BOOST_TEST(md.find("nan") == std::string::npos);
}

// Every figure the report lists exists, is a PNG of the stated size that is not blank, and
// the data files its script reads hold the rows it draws; report.html shows each one.
BOOST_AUTO_TEST_CASE(every_figure_exists_is_sized_and_not_blank) {
  BOOST_TEST(figures.size() >= 20u);
  const std::string html = slurp(dir / "report.html"), md = slurp(dir / "report.md");
  for (const FigureResult& f : figures) {
    BOOST_TEST(f.ok, f.name << ": " << f.error);
    int w = 0, h = 0;
    long colours = 0;
    BOOST_TEST_REQUIRE(png_info(dir / "figures" / (f.name + ".png"), w, h, colours), f.name);
    BOOST_TEST(w == f.width, f.name);
    BOOST_TEST(h == f.height, f.name);
    BOOST_TEST(colours > 16, f.name << ": only " << colours << " colours");
    for (const char* ext : {".svg", ".gp"}) BOOST_TEST(fs::exists(dir / "figures" / (f.name + ext)), f.name << ext);
    BOOST_TEST(!f.data_files.empty(), f.name);
    long rows = 0;
    for (const std::string& dat : f.data_files) {
      std::ifstream in(dir / "figures" / dat);
      BOOST_TEST(in.good(), f.name << ": " << dat);
      std::string line;
      while (std::getline(in, line)) rows += !line.empty() && line[0] != '#';
      BOOST_TEST(md.find("figures/" + dat) != std::string::npos, f.name << ": " << dat);
    }
    BOOST_TEST(rows > 3, f.name << " has " << rows << " data rows");
    BOOST_TEST(md.find("figures/" + f.name + ".png") != std::string::npos, f.name);
    BOOST_TEST(html.find("Figure " + f.name + ":") != std::string::npos, f.name);
  }
  BOOST_TEST(html.find("data:image/png;base64,") != std::string::npos);
}

// The paper's figures: four sample times in each, as the paper overlays them.
BOOST_AUTO_TEST_CASE(paper_figures_overlay_four_sample_times) {
  for (const char* name : {"attitude_paper84", "position_paper86", "inputs_paper84", "path3d_paper86"}) {
    const std::string gp = slurp(dir / "figures" / (std::string(name) + ".gp"));
    const std::string dat = slurp(dir / "figures" / (std::string(name).ends_with("86") ? "flights_paper86.dat" : "flights_paper84.dat"));
    for (const char* ts : {"t_s = 1 ms", "t_s = 5 ms", "t_s = 10 ms", "t_s = 12.5 ms"}) {
      BOOST_TEST(dat.find(ts) != std::string::npos, name << "'s data lack " << ts);
      BOOST_TEST(gp.find(std::string("title '") + ts + "'") != std::string::npos, name << "'s key lacks " << ts);
    }
    for (int i = 0; i < 4; ++i) BOOST_TEST(gp.find("flights index " + std::to_string(i) + " ") != std::string::npos, name << " " << i);
  }
}

namespace {

std::vector<fs::path> files_in(const fs::path& d, const std::string& ext) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(d)) {
    if (e.is_regular_file() && e.path().extension() == ext) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The strings of `title '...'` in a gnuplot script (legend entries and panel titles).
std::vector<std::string> titles_of(const std::string& script) {
  std::vector<std::string> out;
  for (std::size_t p = script.find("title '"); p != std::string::npos; p = script.find("title '", p + 1)) {
    std::string t;
    std::size_t i = p + 7;
    for (; i < script.size(); ++i) {  // '' is a quote inside the string
      if (script[i] == '\'' && i + 1 < script.size() && script[i + 1] == '\'') {
        t += '\'';
        ++i;
      } else if (script[i] == '\'') {
        break;
      } else {
        t += script[i];
      }
    }
    out.push_back(t);
  }
  return out;
}

// Significant digits of each number in `text` (digits of the mantissa without leading
// zeros; trailing zeros after a decimal point count, as printed).
std::vector<std::pair<std::string, int>> numbers_in(const std::string& text) {
  std::vector<std::pair<std::string, int>> out;
  for (std::size_t i = 0; i < text.size();) {
    if (!std::isdigit(static_cast<unsigned char>(text[i])) || (i > 0 && (std::isalpha(static_cast<unsigned char>(text[i - 1])) ||
                                                                         text[i - 1] == '_'))) {
      ++i;
      continue;
    }
    std::size_t j = i;
    std::string mant;
    while (j < text.size() && (std::isdigit(static_cast<unsigned char>(text[j])) || text[j] == '.')) mant += text[j++];
    std::size_t k = j;
    if (k + 1 < text.size() && (text[k] == 'e' || text[k] == 'E') &&
        (std::isdigit(static_cast<unsigned char>(text[k + 1])) || text[k + 1] == '-' || text[k + 1] == '+')) {
      ++k;
      if (text[k] == '-' || text[k] == '+') ++k;
      while (k < text.size() && std::isdigit(static_cast<unsigned char>(text[k]))) ++k;
      j = k;
    }
    std::string digits;
    for (char c : mant) {
      if (c != '.') digits += c;
    }
    const std::size_t first = digits.find_first_not_of('0');
    out.push_back({text.substr(i, j - i), first == std::string::npos ? 1 : static_cast<int>(digits.size() - first)});
    i = j;
  }
  return out;
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_title_parser_counts_significant_digits) {
  BOOST_TEST((titles_of("plot x title 'band 1.01e-3', y title 'it''s 0.0125'") ==
              std::vector<std::string>{"band 1.01e-3", "it's 0.0125"}));
  auto digits = [](const std::string& t) {
    std::vector<int> d;
    for (const auto& n : numbers_in(t)) d.push_back(n.second);
    return d;
  };
  BOOST_TEST((digits("band 0.00101011") == std::vector<int>{6}));
  BOOST_TEST((digits("band 1.01e-3, t_s = 12.5 ms, gains (84), S_phi") == std::vector<int>{3, 3, 2}));
  BOOST_TEST((digits("slope 2.00, 1e-4") == std::vector<int>{3, 1}));
}

// Every script draws with the shared style, and every number a reader sees in a title or
// a key has at most three significant digits.
BOOST_AUTO_TEST_CASE(every_script_loads_the_style_and_rounds_its_titles) {
  const fs::path fdir = dir / "figures";
  BOOST_TEST(slurp(fdir / "style.gp") == std::string(figure_style()));
  const auto scripts = files_in(fdir, ".gp");
  BOOST_TEST(scripts.size() == figures.size() + 1);  // and style.gp
  for (const fs::path& p : scripts) {
    if (p.filename() == "style.gp") continue;
    const std::string s = slurp(p);
    std::stringstream ss(s);
    std::string line;
    while (std::getline(ss, line) && !line.empty() && line[0] == '#') {
    }
    BOOST_TEST(line == "load 'style.gp'", p.filename().string());
    BOOST_TEST(s.find("font 'DejaVu") == std::string::npos, p.filename().string());  // fonts are the style's
    std::size_t titles = 0;
    for (const std::string& t : titles_of(s)) {
      ++titles;
      for (const auto& [number, digits] : numbers_in(t)) {
        BOOST_TEST(digits <= 3, p.filename().string() << ": '" << t << "' prints " << number);
      }
    }
    BOOST_TEST(titles > 0u, p.filename().string());
    // At most two columns and four rows of panels.
    for (std::size_t at = s.find("layout "); at != std::string::npos; at = s.find("layout ", at + 1)) {
      int rows = 0, cols = 0;
      BOOST_TEST_REQUIRE(std::sscanf(s.c_str() + at, "layout %d,%d", &rows, &cols) == 2);
      BOOST_TEST(rows <= 4, p.filename().string());
      BOOST_TEST(cols <= 2, p.filename().string());
    }
  }
}

// The report as a document: every internal link lands on an anchor, the summary lists
// every finding with a link, and Markdown reaches the page rendered, not as raw text.
BOOST_AUTO_TEST_CASE(report_html_navigates) {
  const std::string html = slurp(dir / "report.html"), md = slurp(dir / "report.md");
  std::set<std::string> ids;
  for (std::size_t p = html.find("id=\""); p != std::string::npos; p = html.find("id=\"", p + 1)) {
    ids.insert(html.substr(p + 4, html.find('"', p + 4) - p - 4));
  }
  std::size_t links = 0;
  for (std::size_t p = html.find("href=\"#"); p != std::string::npos; p = html.find("href=\"#", p + 1)) {
    const std::string target = html.substr(p + 7, html.find('"', p + 7) - p - 7);
    BOOST_TEST(ids.count(target) == 1u, "link to #" << target << " has no anchor");
    ++links;
  }
  BOOST_TEST(links >= j["findings"].size() + 8);  // the summary's findings and the contents
  for (const auto& f : j["findings"]) {
    const std::string id = f["id"].get<std::string>();
    BOOST_TEST(html.find("<a href=\"#" + id + "\">" + id + "</a>") != std::string::npos, id);
    BOOST_TEST(html.find("<h3 id=\"" + id + "\">") != std::string::npos, id);
    BOOST_TEST(f["evidence"].get<std::string>().rfind(f["headline"].get<std::string>(), 0) == 0u, id);
  }
  BOOST_TEST(html.find("<nav class=\"toc\">") != std::string::npos);
  BOOST_TEST(html.find("| E10 |") == std::string::npos);  // the errata's table is rendered
  BOOST_TEST(html.find("**Printed:**") == std::string::npos);
  BOOST_TEST(html.find("<strong>Printed:</strong>") != std::string::npos);
  BOOST_TEST(html.find("<details><summary>The base scenario as JSON</summary>") != std::string::npos);
  BOOST_TEST(md.find("<a id=\"F1\"></a>") != std::string::npos);
}

// The admissibility answer: "all channels" is the intersection of the channels' ranges (x
// and y hold for the paper's gains), the tanh law is never failed by switching_authority or
// by Theorem 1's condition as printed, and the sgn law's lack of switching authority shows.
BOOST_AUTO_TEST_CASE(admissible_ts_is_consistent) {
  const auto& answers = j["admissible_ts"]["answers"];
  BOOST_REQUIRE_EQUAL(answers.size(), 2u * 2u * 2u * 5u);  // gains x law x model x (4 channels + all)
  for (const char* g : {"paper84", "paper86"}) {
    for (const char* law : {"dtqsmc", "dtsmc"}) {
      for (const char* model : {"euler", "zoh"}) {
        double min_hi = 1.0;
        bool any_empty = false;
        nlohmann::json all;
        for (const auto& a : answers) {
          if (a["gains"] != g || a["controller"] != law || a["model"] != model) continue;
          if (a["channel"] == "all") {
            all = a;
            continue;
          }
          if (a["intervals_s"].empty()) any_empty = true;
          else min_hi = std::min(min_hi, a["intervals_s"][0][1].get<double>());
        }
        BOOST_TEST_CONTEXT(g << " " << law << " " << model) {
          if (any_empty) {
            BOOST_TEST(all["intervals_s"].empty());
          } else {
            BOOST_REQUIRE(!all["intervals_s"].empty());
            BOOST_TEST(all["intervals_s"][0][1].get<double>() == min_hi);
          }
          if (std::string(law) == "dtqsmc" && !all["first_failing"].is_null()) {
            const std::string ff = all["first_failing"];
            BOOST_TEST(ff.find("switching_authority") == std::string::npos);
            BOOST_TEST(ff.find("k1_theorem") == std::string::npos);
          }
          if (std::string(law) == "dtsmc") BOOST_TEST(all["first_failing"] == "phi.switching_authority");
        }
      }
    }
  }
  // The printed ranges lie inside the computed ones, within a microsecond of their ends: the
  // (84) ZOH row of admissible_ts_summary.csv against the JSON's phi and theta intervals.
  auto hi_of = [&](const char* ch) {
    for (const auto& a : answers) {
      if (a["gains"] == "paper84" && a["controller"] == "dtqsmc" && a["model"] == "zoh" && a["channel"] == ch) {
        return a["intervals_s"][0][1].get<double>() * 1e3;
      }
    }
    return -1.0;
  };
  std::istringstream csv(slurp(dir / "admissible_ts_summary.csv"));
  std::string line;
  bool seen = false;
  while (std::getline(csv, line)) {
    if (line.rfind("(84),tanh (DTQSMC),zero-order hold,", 0) != 0) continue;
    seen = true;
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) f.push_back(cell);
    BOOST_REQUIRE_GE(f.size(), 8u);
    for (int c : {4, 5}) {  // phi, theta
      const std::string cell = f[static_cast<std::size_t>(c)];
      const double printed = std::stod(cell.substr(cell.rfind("\xe2\x80\x93") + 3));  // after the en dash
      const double computed = hi_of(c == 4 ? "phi" : "theta");
      BOOST_TEST(printed <= computed, cell << " vs " << computed);
      BOOST_TEST(printed > computed - 1e-3, cell << " vs " << computed);
    }
  }
  BOOST_TEST(seen);
  const std::string summary = slurp(dir / "conditions_summary.csv");
  BOOST_TEST(summary.find("switching_authority") == std::string::npos);
  BOOST_TEST(summary.find("k1_theorem") == std::string::npos);
  BOOST_TEST(summary.find("phi.zoh_spectral_radius") != std::string::npos);  // (84) at 5 ms and above
  // Each model's column against conditions.csv: a failing zoh_spectral_radius of a sliding
  // channel is listed under ZOH and not on the Euler model (the Euler radius, not counted
  // there for the ZOH-designed reading, never under ZOH).
  auto fields = [](const std::string& text) {  // a CSV line, quoted cells unquoted
    std::vector<std::string> f(1);
    bool quoted = false;
    for (char ch : text) {
      if (ch == '"') quoted = !quoted;
      else if (ch == ',' && !quoted) f.emplace_back();
      else f.back() += ch;
    }
    return f;
  };
  std::map<std::pair<std::string, std::string>, std::array<std::string, 2>> columns;  // (gains, t_s) -> Euler, ZOH
  {
    std::stringstream in(summary);
    std::string row;
    std::getline(in, row);
    while (std::getline(in, row)) {
      const auto f = fields(row);
      BOOST_REQUIRE_GE(f.size(), 4u);
      columns[{f[0], f[1]}] = {f[2], f[3]};
    }
  }
  int zoh_failures = 0;
  std::stringstream conds(slurp(dir / "conditions.csv"));
  for (std::string row; std::getline(conds, row);) {
    const auto f = fields(row);
    if (f.size() < 10 || f[9] != "FAIL" || f[3] != "zoh_spectral_radius") continue;
    const std::string name = f[2] + ".zoh_spectral_radius";
    BOOST_TEST_REQUIRE(columns.count({f[0], f[1]}) == 1u);
    const auto& [euler, zoh] = columns.at({f[0], f[1]});
    BOOST_TEST(zoh.find(name) != std::string::npos, f[0] << " " << f[1] << ": " << zoh);
    BOOST_TEST(euler.find(name) == std::string::npos, f[0] << " " << f[1] << ": " << euler);
    ++zoh_failures;
  }
  BOOST_TEST(zoh_failures >= 9);  // phi, theta, psi of (84) at 5, 10 and 12.5 ms
}

// Series that several figures draw are stored once: no data block is in two files, each
// shared file is named by the scripts that read it, and nothing non-finite is written.
BOOST_AUTO_TEST_CASE(shared_data_files_are_written_once_and_read_by_their_scripts) {
  const fs::path fdir = dir / "figures";
  std::map<std::string, std::vector<std::string>> readers;  // data file -> figures
  for (const FigureResult& f : figures) {
    for (const std::string& dat : f.data_files) readers[dat].push_back(f.name);
  }
  BOOST_TEST_REQUIRE(readers.count("flights_paper84.dat") == 1u);
  BOOST_TEST(readers.at("flights_paper84.dat").size() >= 4u);  // position, attitude, inputs, path3d, ...
  BOOST_TEST_REQUIRE(readers.count("windows_paper86.dat") == 1u);
  BOOST_TEST(readers.at("windows_paper86.dat").size() >= 2u);
  for (const auto& [dat, names] : readers) {
    if (names.size() < 2) continue;
    for (const std::string& n : names) {
      const std::string gp = slurp(fdir / (n + ".gp"));
      BOOST_TEST(gp.find("= '" + dat + "'") != std::string::npos, n << " does not name " << dat);
      BOOST_TEST((!fs::exists(fdir / (n + ".dat")) || gp.find("data = '" + n + ".dat'") != std::string::npos), n);
    }
  }
  // Each data block (its comment and rows) once in all of figures/.
  std::map<std::string, std::string> seen;  // block text -> file
  for (const fs::path& p : files_in(fdir, ".dat")) {
    BOOST_TEST(readers.count(p.filename().string()) == 1u, p.filename().string() << " is read by no figure");
    const std::string text = slurp(p);
    std::stringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
      if (line.empty() || line[0] == '#') continue;
      std::stringstream words(line);
      for (std::string w; words >> w;) {
        BOOST_TEST((w.find("nan") == std::string::npos && w.find("inf") == std::string::npos), p.filename().string() << ": " << w);
      }
    }
    std::size_t at = text.find("# index ");
    while (at != std::string::npos) {
      const std::size_t next = text.find("\n# index ", at + 1);
      std::string block = text.substr(at, next == std::string::npos ? std::string::npos : next - at);
      block = block.substr(block.find(':'));  // the same block under another index is the same block
      while (!block.empty() && block.back() == '\n') block.pop_back();
      const bool has_rows = block.find('\n') != std::string::npos;
      if (has_rows) {
        const auto [it, fresh] = seen.emplace(block, p.filename().string());
        BOOST_TEST(fresh, "a block of " << p.filename().string() << " is also in " << it->second);
      }
      at = next == std::string::npos ? next : next + 1;
    }
  }
}

// Size budgets of the default report, as regression bounds: all of figures/ at most 20 MB,
// the PNGs the report embeds at most 2.8 MB (report.html then stays under 4 MB in base64).
BOOST_AUTO_TEST_CASE(figures_stay_within_their_size_budgets) {
  std::uintmax_t all = 0, embedded = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir / "figures")) {
    if (e.is_regular_file()) all += e.file_size();
  }
  std::size_t linked = 0;
  for (const FigureResult& f : figures) {
    if (f.embed) {
      embedded += fs::file_size(dir / "figures" / (f.name + ".png"));
    } else {
      ++linked;
    }
  }
  BOOST_TEST(all <= 20'000'000u, "figures/ holds " << all << " bytes");
  BOOST_TEST(embedded <= 2'800'000u, "the embedded PNGs are " << embedded << " bytes");
  BOOST_TEST(linked > 0u);
  BOOST_TEST(linked < figures.size() / 2);
  // report.html embeds exactly the figures marked to embed, and stays within its 4 MB goal.
  const std::string html = slurp(dir / "report.html");
  std::size_t images = 0;
  for (std::size_t p = html.find("data:image/png;base64,"); p != std::string::npos; p = html.find("data:image/png;base64,", p + 1)) ++images;
  BOOST_TEST(images == figures.size() - linked);
  BOOST_TEST(html.size() <= 4'000'000u, "report.html is " << html.size() << " bytes");
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_CASE(surviving_decimals_by_hand) {
  BOOST_TEST(surviving_decimals(0.0) == 4);
  BOOST_TEST(surviving_decimals(3e-6) == 4);   // capped
  BOOST_TEST(surviving_decimals(0.004) == 2);  // 2 * 0.004 = 0.008: hundredths survive
  BOOST_TEST(surviving_decimals(0.04) == 1);
  BOOST_TEST(surviving_decimals(0.006) == 1);  // 2 * 0.006 = 0.012 > 0.01: hundredths do not survive
  BOOST_TEST(surviving_decimals(0.6) == 0);
  BOOST_TEST(surviving_decimals(30.0) == 0);
}

namespace {

// The finding whose claim starts with `start`; fails the test when there is none.
Finding finding_of(const std::vector<Finding>& fs, const std::string& start) {
  for (const Finding& f : fs) {
    if (f.claim.rfind(start, 0) == 0) return f;
  }
  BOOST_FAIL("no finding starts with: " + start);
  return {};
}

RunRecord constructed_run(const std::string& gains, double ts, PlantKind plant, ControllerType c, Feedforward ff) {
  RunRecord r;
  r.key = {gains, ts, plant, c, ff};
  for (int ch = 0; ch < kChannelCount; ++ch) {
    r.qsm[ch].channel = ch;
    r.qsm[ch].verdict = "holds";
    r.qsm[ch].band = 1e-3;
    r.qsm[ch].max_abs_after_reaching = 5e-4;
    r.qsm[ch].reaching_step = 0;
  }
  return r;
}

// DTQSMC flights, law as printed, on both gain sets and plants, with the fitness of every
// tracked state `base` and the average `avg(i)` at the i-th grid t_s.
ReportData trend_grid(const std::function<double(int)>& avg) {
  ReportData d;
  for (const char* g : kGridGainSets) {
    for (PlantKind p : {PlantKind::hybrid, PlantKind::euler}) {
      for (int i = 0; i < 4; ++i) {
        RunRecord r = constructed_run(g, kGridSampleTimes[i], p, ControllerType::dtqsmc, Feedforward::as_printed);
        for (int s : {kTrPhi, kTrTheta, kTrX, kTrY, kTrZ}) r.metrics.fitness[s] = 99.9;
        r.metrics.fitness[kTrX] = avg(i);
        r.metrics.fitness_average = avg(i);
        d.runs.push_back(r);
      }
    }
  }
  return d;
}

}  // namespace

// The band findings on a constructed grid: one channel-run outside its band fails the claim
// (a ratio of 2 is "beyond, bounded"), a channel saturated on more than half of its samples
// is not a test of it.
BOOST_AUTO_TEST_CASE(band_finding_on_a_constructed_grid) {
  ReportData d;
  RunRecord r = constructed_run("paper84", 0.001, PlantKind::euler, ControllerType::dtqsmc, Feedforward::as_printed);
  r.qsm[kChPhi].verdict = "fails";
  r.qsm[kChPhi].max_abs_after_reaching = 2e-3;
  r.chatter[kChPsi].saturation_fraction = 0.75;  // psi's torque clamped: not testable
  d.runs.push_back(r);
  const Finding f = finding_of(evaluate_findings(d), "DTQSMC (tanh): after reaching, S stays in the band");
  BOOST_TEST(f.verdict == "fails");
  BOOST_TEST(f.headline.find("Of the 4 channel-runs, 2 stay within the Euler band, 1 go beyond but stay bounded") == 0u, f.headline);
  BOOST_TEST(f.headline.find("0 go far beyond") != std::string::npos, f.headline);
  BOOST_TEST(f.headline.find("1 are not testable (1 input saturated on > 50 % of samples") != std::string::npos, f.headline);
  BOOST_TEST(f.details.find("phi: max|S| 0.002 = 2 x Euler band 0.001 [beyond, bounded]") != std::string::npos, f.details);
  BOOST_TEST(f.rule.find("bounded_ratio = 10") != std::string::npos, f.rule);
}

// Each channel counted once: a run that stopped with only z out of its band counts one
// failure; the three channels inside their band when it stopped are not testable.
BOOST_AUTO_TEST_CASE(a_stopped_run_counts_only_the_channels_out_of_band) {
  ReportData d;
  RunRecord r = constructed_run("paper84", 0.0125, PlantKind::euler, ControllerType::dtsmc, Feedforward::consistent);
  r.status = RunStatus::attitude_singularity;
  r.qsm[kChZ].verdict = "fails";
  r.qsm[kChZ].max_abs_after_reaching = 1.5e-3;
  d.runs.push_back(r);
  const Finding f = finding_of(evaluate_findings(d), "DTSMC (sgn): the same with the consistent feed-forward");
  BOOST_TEST(f.verdict == "fails");
  BOOST_TEST(f.headline.find("Of the 4 channel-runs, 0 stay within the Euler band, 0 go beyond but stay bounded") == 0u, f.headline);
  BOOST_TEST(f.headline.find("1 go far beyond or diverge") != std::string::npos, f.headline);
  BOOST_TEST(f.headline.find("3 are not testable (0 input saturated on > 50 % of samples, 3 inside the band when their run stopped)") !=
                 std::string::npos, f.headline);
}

// z on the true plant: gains (84), t_s = 5 ms, the reconstructed mission. By hand (qsm.hpp,
// tests/test_analyses.cpp): Euler band 5.0e-4, epsilon = 3.6209e-4 (A = 0.57735 m/s^2,
// J = 0.1 m/s^3, the disturbance's rate), sampled-data band
// (5e-4 + 3.6209e-4) / (1 - 1e-5 - 0.005) = 8.6643e-4 m/s. 8.5e-4 lies between the two;
// 9.0e-4 beyond the second.
BOOST_AUTO_TEST_CASE(z_on_the_true_plant_is_binned_against_the_sampled_data_band) {
  for (const double max_s : {8.5e-4, 9.0e-4}) {
    ReportData d;
    RunRecord r = constructed_run("paper84", 0.005, PlantKind::hybrid, ControllerType::dtqsmc, Feedforward::consistent);
    r.qsm[kChZ].band = 5.02518e-4;
    r.qsm[kChZ].verdict = "fails";
    r.qsm[kChZ].max_abs_after_reaching = max_s;
    d.runs.push_back(r);
    const std::vector<BandCase> cs = band_cases(d, VerdictThresholds{}, PlantKind::hybrid, Feedforward::consistent, ControllerType::dtqsmc);
    BOOST_TEST_REQUIRE(cs.size() == 4u);
    BOOST_TEST_REQUIRE(cs[0].sampled_band.has_value());
    // The hand value uses tanh S ~ S and k1 = -1e-5 (relative error < 1e-5).
    BOOST_TEST(std::abs(*cs[0].sampled_band - 8.6643e-4) <= 1e-4 * 8.6643e-4, *cs[0].sampled_band);
    BOOST_TEST(std::abs(cs[0].epsilon - 3.6209e-4) <= 1e-4 * 3.6209e-4, cs[0].epsilon);
    BOOST_TEST(cs[0].bin == (max_s < 8.66e-4 ? "within the sampled-data band" : "beyond, bounded"));
    BOOST_TEST(!cs[1].sampled_band.has_value());  // phi: no hold-term band
    BOOST_TEST(cs[1].bin == "within the Euler band");
  }
}

// Trends: steps of 1e-5 points are ties (below trend_resolution = 0.01), so a trend made
// only of them is not testable; one step of -0.02 makes "decreases" hold, one of +0.02 fail.
BOOST_AUTO_TEST_CASE(a_trend_of_tiny_steps_is_a_tie) {
  const std::string claim = "The average fitness decreases slightly";
  const Finding ties = finding_of(evaluate_findings(trend_grid([](int i) { return 99.93 + 1e-5 * i; })), claim);
  BOOST_TEST(ties.verdict == "not testable");
  BOOST_TEST(ties.headline.find("0 go with the trend, 0 against it and 4 are ties") != std::string::npos, ties.headline);
  BOOST_TEST(ties.rule.find("trend_resolution = 0.01") != std::string::npos, ties.rule);
  const Finding down = finding_of(evaluate_findings(trend_grid([](int i) { return i == 2 ? 99.91 : (i < 2 ? 99.93 : 99.91); })), claim);
  BOOST_TEST(down.verdict == "holds", down.headline);
  const Finding up = finding_of(evaluate_findings(trend_grid([](int i) { return i < 2 ? 99.93 : 99.95; })), claim);
  BOOST_TEST(up.verdict == "fails", up.headline);
}

// A claim read off a published table of the paper's own mission is not testable, whatever
// the reconstructed mission's numbers say; they are still shown.
BOOST_AUTO_TEST_CASE(a_reconstructed_mission_claim_is_not_testable) {
  const ReportData d = trend_grid([](int i) { return 99.0 + 0.5 * i; });  // x clearly increasing
  const std::vector<Finding> fs = evaluate_findings(d);
  const Finding x = finding_of(fs, "The fitness of x increases slightly");
  BOOST_TEST(x.verdict == "not testable");
  BOOST_TEST(x.headline.find("the trend rule gives 'holds'") != std::string::npos, x.headline);
  BOOST_TEST(x.details.find("99, 99.5, 100, 100.5") != std::string::npos, x.details);
  BOOST_TEST(finding_of(fs, "The fitness values of Tables 2 and 3").verdict == "not testable");
  // F14: tracking holds on these flights (every fitness >= 95 %, psi 0), the published part
  // is not testable: not testable. A stopped flight makes the tracking part, and so the
  // claim, fail.
  const Finding track = finding_of(fs, "The DTQSMC drives every state");
  BOOST_TEST(track.verdict == "not testable");
  BOOST_TEST(track.headline.find("On the mission: holds. 16 of 16 flights complete") != std::string::npos, track.headline);
  ReportData stopped = d;
  stopped.runs[3].status = RunStatus::diverged;
  BOOST_TEST(finding_of(evaluate_findings(stopped), "The DTQSMC drives every state").verdict == "fails");
}

// F21 graded: witnesses at 1.064, 3 and 890 times the Euler band and one certified cell: the
// headline leads with the range and bins each refuted channel-cell by its ratio.
BOOST_AUTO_TEST_CASE(the_band_for_every_disturbance_is_graded_by_its_ratio) {
  ReportData d;
  d.certificates.options.enabled = true;
  const double ratios[] = {1.064, 3.0, 890.0};
  for (int i = 0; i < 4; ++i) {
    CertificateCell cell{"paper84", 0.001 * (i + 1), {}};
    ChannelVerdict v;
    v.channel = kChPhi;
    v.euler_band = 1e-4;
    if (i < 3) {
      v.verdict = "fails (witness)";
      v.falsifier = FalsifierResult{};
      v.falsifier->witness_band = ratios[i] * 1e-4;
    } else {
      v.verdict = "holds (certified)";
    }
    cell.run.channels.push_back(v);
    d.certificates.cells.push_back(cell);
  }
  const Finding f = finding_of(evaluate_findings(d), "The quasi-sliding band holds on the true plant");
  BOOST_TEST(f.verdict == "fails");
  BOOST_TEST(f.headline.rfind("Witnesses reach 1.06 (paper84 t_s = 0.001 s phi) to 890 (paper84 t_s = 0.003 s phi) "
                              "times the Euler band: 1 channel-cells by less than 1.5 x, 1 by 1.5-10 x, 1 by more than "
                              "10 x.", 0) == 0, f.headline);
  BOOST_TEST(f.headline.find("Of 4 channel-cells, 1 certified within the Euler band, 3 refuted") != std::string::npos, f.headline);
}

// Theorem 1's k_z1 < -1 violated while the proof's k_z1 < 1 holds: an erratum, listed and
// not counted as a failed claim.
BOOST_AUTO_TEST_CASE(an_erratum_is_not_counted_as_failed) {
  ReportData d;
  Condition printed{"z", "k1_theorem", "Theorem 1", "<", -1e-5, -1.0, -1.0 + 1e-5, false, ""};
  Condition proof{"z", "k1_proof", "proof of Theorem 1", "<", -1e-5, 1.0, 1.0 + 1e-5, true, ""};
  d.conditions.push_back({RunKey{"paper84", kGridSampleTimes[0]}, {printed, proof}});
  const std::vector<Finding> fs = evaluate_findings(d);
  BOOST_TEST(finding_of(fs, "The paper's gains meet Theorem 1").verdict == "erratum");
  const VerdictCounts n = count_verdicts(fs, false), own = count_verdicts(fs, true);
  BOOST_TEST(n.errata == 1);
  int fails = 0, suite = 0;
  for (const Finding& f : fs) {
    fails += f.verdict == "fails" && !f.suite;
    suite += f.suite;
  }
  BOOST_TEST(n.fails == fails);  // the erratum is not among them
  BOOST_TEST(n.total() + own.total() == static_cast<int>(fs.size()));
  // The suite's own claims are the band for every disturbance, the repair and the tuned gains
  // (the last three rules), tallied apart from the paper's.
  BOOST_TEST(suite == 3);
  BOOST_TEST(own.total() == 3);
  for (std::size_t i = 0; i < fs.size(); ++i) BOOST_TEST(fs[i].suite == (i + 3 >= fs.size()), fs[i].id);
  proof.pass = false;  // the proof's own condition violated: a failed claim
  d.conditions[0].second = {printed, proof};
  BOOST_TEST(finding_of(evaluate_findings(d), "The paper's gains meet Theorem 1").verdict == "fails");
}

// The +-20 % table: a sign-alternation rate of 0.85 lies between 0.8 x 0.99 = 0.792 and 0.99,
// so the crossing property fails at the default and holds at 0.8x; 1.2x would be 1.188, which
// no rate can meet, so the table tries 1 (capped) and says so: it still fails. No other
// threshold moves any verdict of this grid.
BOOST_AUTO_TEST_CASE(threshold_table_lists_a_verdict_that_flips) {
  ReportData d;
  RunRecord r = constructed_run("paper84", 0.001, PlantKind::euler, ControllerType::dtsmc, Feedforward::consistent);
  for (QsmResult& q : r.qsm) q.sign_alternation_rate = 0.85;
  d.runs.push_back(r);
  BOOST_TEST(finding_of(evaluate_findings(d), "Conventional DTSMC (sgn): S(k) changes sign").verdict == "fails");
  int rows = 0;
  for (const ThresholdSensitivity& s : threshold_sensitivity(d)) {
    ++rows;
    if (s.name == "crossing_rate") {
      BOOST_TEST(s.value == 0.99);
      BOOST_TEST(s.change_low == std::vector<std::string>{"F12 (fails -> holds)"}, join_for_test(s.change_low));
      BOOST_TEST(s.change_high.empty(), join_for_test(s.change_high));
      BOOST_TEST(s.capped);
      BOOST_TEST(s.high == 1.0);
    } else {
      BOOST_TEST(s.change_low.empty(), s.name + ": " + join_for_test(s.change_low));
      BOOST_TEST(s.change_high.empty(), s.name + ": " + join_for_test(s.change_high));
    }
  }
  BOOST_TEST(rows == static_cast<int>(threshold_list().size()));
}

// tanh "reduces" chattering: a comparison where tanh's total variation is not lower is
// excused only on the true plant at a channel-cell F5 finds unstable under ZOH.
BOOST_AUTO_TEST_CASE(tanh_reduces_chattering_except_at_zoh_unstable_cells) {
  for (const bool unstable : {true, false}) {
    ReportData d;
    RunRecord a = constructed_run("paper84", 0.01, PlantKind::hybrid, ControllerType::dtqsmc, Feedforward::as_printed);
    RunRecord b = constructed_run("paper84", 0.01, PlantKind::hybrid, ControllerType::dtsmc, Feedforward::as_printed);
    for (int i = kTauPhi; i <= kTauPsi; ++i) {
      a.chatter[i].total_variation_per_s = 10.0;
      b.chatter[i].total_variation_per_s = 100.0;
    }
    a.chatter[kTauTheta].total_variation_per_s = 300.0;  // not reduced on theta
    d.runs = {a, b};
    Condition zoh{"theta", "zoh_spectral_radius", "sampled-data", "<", unstable ? 1.68 : 0.6, 1.0, 0.0, !unstable, ""};
    d.conditions.push_back({RunKey{"paper84", 0.01}, {zoh}});
    const Finding f = finding_of(evaluate_findings(d), "Replacing sgn by tanh reduces");
    BOOST_TEST(f.verdict == (unstable ? "holds" : "fails"), f.headline);
    BOOST_TEST(f.headline.find("in 2 of 3 torque comparisons") != std::string::npos, f.headline);
    if (unstable) BOOST_TEST(f.details.find("at ZOH-unstable channel-cells: paper84 t_s=0.01 hybrid tau_theta") != std::string::npos, f.details);
  }
}

// Design-model adequacy: the one-step S(k+1) defect over the band, against 0.1.
BOOST_AUTO_TEST_CASE(design_model_adequacy_by_the_defect_over_the_band) {
  for (const double defect : {5e-5, 2e-4}) {  // 0.05 and 0.2 of the band 1e-3
    ReportData d;
    d.runs.push_back(constructed_run("paper84", 0.001, PlantKind::hybrid, ControllerType::dtqsmc, Feedforward::consistent));
    CellMismatch m;
    m.key = {"paper84", 0.001, PlantKind::hybrid, ControllerType::dtqsmc, Feedforward::consistent};
    m.closed_loop.s_max = {defect, 1e-5, 1e-5, 1e-5};
    d.mismatch.push_back(m);
    const std::vector<AdequacyCase> cs = adequacy_cases(d);
    BOOST_TEST_REQUIRE(cs.size() == 4u);
    BOOST_TEST(std::abs(*cs[0].ratio - defect / 1e-3) <= 1e-15);
    const Finding f = finding_of(evaluate_findings(d), "The forward-Euler model (19)-(24) is an adequate");
    BOOST_TEST(f.verdict == (defect < 1e-4 ? "holds" : "fails"), f.headline);
  }
}

// `vtolverify certify` (studies/certify.hpp): the sandwich witness <= certified on the true
// plant, the verdict rule, the witness's replay through `simulate`, and bad input.
#define BOOST_TEST_MODULE certify
#include <boost/test/unit_test.hpp>

#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "test_util.hpp"
#include "vtolverify/analysis/proofs/certificate.hpp"
#include "vtolverify/analysis/searches/falsifier.hpp"
#include "vtolverify/analysis/measures/qsm.hpp"
#include "vtolverify/studies/certificates.hpp"
#include "vtolverify/studies/certify.hpp"
#include "vtolverify/rendering/certify_output.hpp"
#include "vtolverify/judgement/certificate_check.hpp"

namespace utf = boost::unit_test;  // end_to_end: a flight-heavy case, run in the Release suite only

using namespace vtol;
namespace fs = std::filesystem;

namespace {

int run(const std::string& args, std::string* out = nullptr) {
  const vtol::test::ShellResult r = vtol::test::run_shell(std::string(VTOLVERIFY_EXE) + " " + args + " 2>&1");
  if (out) *out = r.output;
  return r.status;
}

fs::path fresh(const std::string& name) { return vtol::test::scratch_dir("certify", name, false); }

// The largest |S| of one channel in a simulate run's trajectory.csv (column by header).
double max_abs_S(const fs::path& csv, const std::string& channel) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  int col = -1, i = 0;
  for (std::string h; std::getline(hs, h, ','); ++i) {
    if (h.rfind("S_" + channel + " ", 0) == 0) col = i;
  }
  BOOST_TEST_REQUIRE(col >= 0);
  double m = 0;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string v;
    for (int j = 0; j <= col; ++j) std::getline(ls, v, ',');
    m = std::max(m, std::abs(std::stod(v)));
  }
  return m;
}

}  // namespace

BOOST_AUTO_TEST_CASE(verdict_rule) {
  ChannelCertificate c;
  c.band = 1.0;
  BOOST_TEST(certify_verdict(1.0, c, 0.5) == "holds (certified)");
  BOOST_TEST(certify_verdict(1.5, c, 0.5) == "holds (certified)");
  BOOST_TEST(certify_verdict(0.9, c, 0.95) == "fails (witness)");
  BOOST_TEST(certify_verdict(0.9, c, 0.85) == "undecided");
  c.band.reset();
  BOOST_TEST(certify_verdict(0.9, c, std::nullopt) == "undecided");
  BOOST_TEST(certify_verdict(std::nullopt, c, 5.0) == "undecided");
}

// Gains (86) at 1 ms over 20 s: every channel certified, the outer loop inside the proof.
// Every witness stays inside its band and its flight's outer loop inside the certified
// enclosure (a wrong proof that claims the Euler band on the true plant is caught here: the
// witnesses exceed the Euler band, by 6.4 % to 9.8 %), and certified / witness within the
// measured tightness.
BOOST_AUTO_TEST_CASE(sandwich_on_the_true_plant, *utf::label("end_to_end")) {
  CertifyRunOptions o;
#ifndef VTOLVERIFY_SANITIZED
  o.falsifier.trials = 2;
  o.falsifier.budget = 60;
#else  // the Release pass searches more; the seeds alone break the Euler band
  o.falsifier.trials = 1;
  o.falsifier.budget = 20;
#endif
  Scenario s = certificate_scenario(Scenario{}, "paper86", 0.001);
  s.sim.T = 20.0;  // the worst samples (z 7.9 s, phi and theta 18.0 s) lie within it
  const CertifyRun run = run_certify(s, o);
  BOOST_REQUIRE(run.channels.size() == 4u);
  for (const ChannelVerdict& v : run.channels) {
    BOOST_TEST_CONTEXT(kChannelNames[v.channel]) {
      BOOST_REQUIRE(v.certificate.band.has_value());
      BOOST_REQUIRE(v.falsifier.has_value());
      BOOST_TEST(v.certificate.status == "certified");
      BOOST_TEST(*v.witness_outer_ratio <= 1.0);
      BOOST_TEST(v.falsifier->witness_band <= *v.certificate.band);
      BOOST_TEST(!v.contradiction);
      BOOST_TEST(v.falsifier->witness_band > *v.euler_band);  // the paper's band fails on the true plant
      BOOST_TEST(v.verdict == "fails (witness)");
      BOOST_REQUIRE(v.tightness.has_value());
      BOOST_TEST_MESSAGE(kChannelNames[v.channel] << ": certified / witness " << *v.tightness);
      BOOST_TEST(*v.tightness <= 1.2);  // measured (Release) 1.002 (z), 1.06 (phi), 1.05 (theta) over 20 s
    }
  }
}

// A right proof is not a contradiction: psi's certificate is the exact supremum, and CVODE
// at 1e-12 flies a 1.5-s witness about 1e-11 above it (measured 8e-12 with the seeds;
// its error, about 5e-11, is larger). The witness's lower end (flown less the tolerance
// ladder's error bar) is what is compared, and it stays below.
BOOST_AUTO_TEST_CASE(the_witness_lower_end_decides_a_contradiction) {
  CertifyRunOptions o;
  o.channels = {kChPsi};
  o.falsifier.window = 1500;
  o.falsifier.trials = 1;
  o.falsifier.population = 6;  // the seeds and no CMA-ES generation: its 1500 x 1500
  o.falsifier.budget = 6;      // covariance costs seconds, and psi's supremum is a seed
  const CertifyRun run = run_certify(certificate_scenario(Scenario{}, "paper86", 0.001), o);
  const ChannelVerdict& v = run.channels.at(0);
  BOOST_REQUIRE(v.certificate.band.has_value());
  BOOST_REQUIRE(v.falsifier.has_value());
  BOOST_TEST(v.falsifier->witness_flown > *v.certificate.band);  // the flown value alone would contradict
  BOOST_TEST(v.falsifier->witness_band <= *v.certificate.band);
  BOOST_TEST(!v.contradiction);
}

// Gains (84) at 5 ms: phi and psi under ZOH have a spectral radius above 1 (theta exactly 1):
// undecided, and the falsifier breaks the Euler band in every trial at once (seeded).
BOOST_AUTO_TEST_CASE(refuted_where_the_zoh_loop_is_unstable) {
  CertifyRunOptions o;
  o.channels = {kChPhi, kChTheta, kChPsi};
  o.falsifier.trials = 3;
  o.falsifier.budget = 100;
  const CertifyRun run = run_certify(certificate_scenario(Scenario{}, "paper84", 0.005), o);
  for (const ChannelVerdict& v : run.channels) {
    BOOST_TEST_CONTEXT(kChannelNames[v.channel]) {
      BOOST_TEST(v.certificate.status == "undecided");
      BOOST_TEST(v.verdict == "fails (witness)");
      BOOST_TEST(v.falsifier->falsification_rate == 1.0);
      BOOST_TEST(*v.falsifier->median_simulations_to_falsify <= 10.0);
    }
  }
}

// Through the executable: the witness file replays with `simulate --disturbance-table` to
// the witness band, 1e-9 relative (the same computation: measured equal to the last bit).
BOOST_AUTO_TEST_CASE(witness_replays_through_simulate) {
  const fs::path d = fresh("psi");
  std::string out;
  const int rc = run("certify --gains paper86 --feedforward consistent --T 10 --channels psi,z --trials 1 --budget 20 --out " +
                         d.string(), &out);
  BOOST_TEST_REQUIRE(rc == 0, out);
  const nlohmann::json j = nlohmann::json::parse(vtol::test::slurp(d / "certify.json"));
  for (const auto& v : j["verdicts"]) {
    const std::string ch = v["channel"];
    const fs::path replay = d / ("replay_" + ch);
    const std::string args = "simulate --gains paper86 --feedforward consistent --disturbance-table " +
                             (d / v["witness_file"].get<std::string>()).string() + " --T " +
                             std::to_string(v["witness_flight_time_s"].get<double>()) +
                             " --integrator cvode --out " + replay.string();
    BOOST_TEST_REQUIRE(run(args, &out) == 0, out);
    const double w = v["witness_flown"];
    BOOST_TEST(std::abs(max_abs_S(replay / "trajectory.csv", ch) - w) <= 1e-9 * w);
    BOOST_TEST(v["witness_band"].get<double>() == w - v["witness_error"].get<double>());  // the lower end
    BOOST_TEST(v["certified_band"].get<double>() >= w);
  }
  const std::string md = vtol::test::slurp(d / "certify.md");
  BOOST_TEST(md.find("--disturbance-table witness_psi.csv") != std::string::npos);
  // The page says how far the proof reaches: (86)'s nearly undamped outer loop has no tail.
  BOOST_TEST(md.find("not after T (the outer loop decays too slowly") != std::string::npos);
  BOOST_TEST(j["all_time"].get<std::string>().find("decays too slowly") != std::string::npos);
  BOOST_TEST(j["T_all"].get<double>() == 0.0);
}

// The replay command certify.md prints runs from the certify folder, its scenario file named
// relative to that folder (no absolute path): run there, it reproduces the witness to 1e-9
// relative (the CSV holds 17 digits; measured equal).
BOOST_AUTO_TEST_CASE(the_replay_command_runs_from_the_output_folder) {
  const fs::path d = fresh("relative");
  fs::create_directories(d);
  std::ofstream(d / "scenario.toml") << "[simulation]\nT = 3.0\n\n[controller]\nfeedforward = \"consistent\"\n";
  std::string out;
  BOOST_TEST_REQUIRE(run("certify --config " + (d / "scenario.toml").string() + " --gains paper86 --channels psi --trials 1 "
                         "--budget 20 --out " + (d / "cert").string(), &out) == 0, out);
  const std::string md = vtol::test::slurp(d / "cert" / "certify.md");
  const std::size_t at = md.find("Replay, from this folder: `vtolverify simulate ");
  BOOST_TEST_REQUIRE(at != std::string::npos, md);
  const std::size_t start = md.find('`', at) + 1, end = md.find('`', start);
  std::string cmd = md.substr(start, end - start);
  BOOST_TEST(cmd.find("--config ../scenario.toml ") != std::string::npos, cmd);
  cmd.replace(0, std::string("vtolverify").size(), VTOLVERIFY_EXE);
  const vtol::test::ShellResult r = vtol::test::run_shell("cd " + (d / "cert").string() + " && " + cmd + " 2>&1");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  const nlohmann::json j = nlohmann::json::parse(vtol::test::slurp(d / "cert" / "certify.json"));
  const double w = j.at("verdicts").at(0).at("witness_flown").get<double>();
  BOOST_TEST(std::abs(max_abs_S(d / "cert" / "replay_psi" / "trajectory.csv", "psi") - w) <= 1e-9 * w);
}

// On the Euler plant the certificate is the band itself (the consistent feed-forward's
// prediction is the plant's step there): every channel holds, certified (no witness is searched).
BOOST_AUTO_TEST_CASE(euler_plant_holds_certified) {
  Scenario s = certificate_scenario(Scenario{}, "paper86", 0.005);
  s.sim.plant = PlantKind::euler;
  s.sim.T = 5.0;
  const CertifyRun run = run_certify(s, CertifyRunOptions{});
  for (const ChannelVerdict& v : run.channels) {
    BOOST_TEST(!v.falsifier.has_value());  // the falsifier searches the true plant only
    BOOST_TEST(v.verdict == "holds (certified)", kChannelNames[v.channel] << ": " << v.verdict);
  }
}

// simulate --check-certificate: a worst-case psi flight within the certificate passes (exit
// 0, psi and z checked, with z's thrust and the outer loop); the same flight against a band cut to 0.99 of its value
// (its witness reaches 0.9997 of it) exits 1 naming S_psi; another scenario, a disturbance
// above the certificate's d, or a flight not on CVODE (no tolerance ladder) exits 2.
BOOST_AUTO_TEST_CASE(a_flight_checked_against_its_certificate, *utf::label("end_to_end")) {
  const fs::path d = fresh("check");
  std::string out;
  BOOST_TEST_REQUIRE(run("certify --gains paper86 --feedforward consistent --T 10 --channels z,psi --trials 1 "
                         "--budget 20 --out " + d.string(), &out) == 0, out);
  const fs::path cert = d / "certify.json";
  const std::string flight = "simulate --gains paper86 --feedforward consistent --T 10 --set disturbance.psi.kind=worst ";
  BOOST_TEST(run(flight + "--check-certificate " + cert.string() + " --out " + (d / "ok").string(), &out) == 0, out);
  BOOST_TEST(out.find("max|S_psi|") != std::string::npos, out);
  BOOST_TEST(out.find("max|u_t|") != std::string::npos, out);
  BOOST_TEST(out.find("max|e_x|") != std::string::npos, out);
  nlohmann::json j = nlohmann::json::parse(vtol::test::slurp(cert));
  for (auto& c : j["channels"]) {
    if (c["channel"] == "psi") c["certified_band"] = c["logged_band"] = 0.99 * c["certified_band"].get<double>();
  }
  const fs::path cut = d / "cut.json";
  std::ofstream(cut) << j.dump();
  BOOST_TEST(run(flight + "--check-certificate " + cut.string() + " --out " + (d / "cut").string(), &out) == 1, out);
  BOOST_TEST(out.find("certificate violated: |S_psi|") != std::string::npos, out);
  BOOST_TEST(run("simulate --gains paper84 --feedforward consistent --T 10 --check-certificate " + cert.string() +
                 " --out " + (d / "other").string(), &out) == 2, out);
  BOOST_TEST(out.find("it certifies another scenario: 'gains.") != std::string::npos, out);
  BOOST_TEST(run(flight + "--set disturbance.psi.amplitude=0.2 --check-certificate " + cert.string() + " --out " +
                 (d / "big").string(), &out) == 2, out);
  BOOST_TEST(out.find("disturbance bound on psi is 0.2, above the certificate's d") != std::string::npos, out);
  BOOST_TEST(run(flight + "--integrator rk4 --check-certificate " + cert.string() + " --out " + (d / "rk4").string(),
                 &out) == 2, out);
  BOOST_TEST(out.find("needs --integrator cvode") != std::string::npos, out);
}

// The horizon falsifier through the executable: its witness (every channel, the whole
// horizon) is written, replays with `simulate --disturbance-table`, and that flight passes
// `--check-certificate` against the same certify.json (an independent check of every bound,
// from the JSON, with the tolerance ladder).
BOOST_AUTO_TEST_CASE(the_horizon_witness_is_checked_against_its_certificate, *utf::label("end_to_end")) {
  const fs::path d = fresh("horizon");
  std::string out;
  BOOST_TEST_REQUIRE(run("certify --gains paper86 --feedforward consistent --T 3 --channels z,phi,theta,psi --trials 1 "
                         "--budget 20 --horizon-budget 30 --out " + d.string(), &out) == 0, out);
  BOOST_TEST(out.find("horizon falsifier (certificate)") != std::string::npos, out);
  const nlohmann::json j = nlohmann::json::parse(vtol::test::slurp(d / "certify.json"));
  const nlohmann::json& h = j.at("horizon_falsifier");
  BOOST_TEST_REQUIRE(h.is_object());
  BOOST_TEST(h.at("trials").at(0).at("simulations").get<int>() == 30);
  BOOST_TEST(h.at("contradiction") == false);
  BOOST_TEST(h.at("witness_ratio").get<double>() <= 1.0);
  BOOST_TEST(fs::exists(d / "witness_horizon.csv"));
  BOOST_TEST(vtol::test::slurp(d / "certify.md").find("--disturbance-table witness_horizon.csv") != std::string::npos);
  BOOST_TEST(run("simulate --gains paper86 --feedforward consistent --T " +
                     std::to_string(h.at("witness_flight_time_s").get<double>()) +
                     " --integrator cvode --disturbance-table " + (d / "witness_horizon.csv").string() +
                     " --check-certificate " + (d / "certify.json").string() + " --out " + (d / "replay").string(),
                 &out) == 0, out);
  // The outer objective, and the Euler plant, where nothing is searched and certify says why.
  BOOST_TEST_REQUIRE(run("certify --gains paper86 --feedforward consistent --T 3 --channels z,psi --trials 1 --budget 20 "
                         "--horizon-budget 20 --horizon-objective outer --out " + (d / "outer").string(), &out) == 0, out);
  const nlohmann::json o = nlohmann::json::parse(vtol::test::slurp(d / "outer" / "certify.json")).at("horizon_falsifier");
  BOOST_TEST(o.at("objective") == "outer excursion");
  BOOST_TEST(o.at("outer_to_nominal").get<double>() > 0.0);
  BOOST_TEST_REQUIRE(run("certify --plant euler --gains paper86 --feedforward consistent --T 3 --channels psi "
                         "--horizon-budget 20 --out " + (d / "euler").string(), &out) == 0, out);
  BOOST_TEST(out.find("horizon falsifier not run: the horizon falsifier searches the true plant only") != std::string::npos, out);
}

BOOST_AUTO_TEST_CASE(bad_input_exits_2) {
  const fs::path d = fresh("bad");
  std::string out;
  BOOST_TEST(run("certify --channels z,foo --out " + d.string(), &out) == 2);
  BOOST_TEST(out.find("'foo' is not one of") != std::string::npos, out);
  BOOST_TEST(run("certify --T 0 --out " + d.string(), &out) == 2);  // the horizon: a finite time > 0
  BOOST_TEST(out.find("simulation.T' (set at --T): must be > 0 s") != std::string::npos, out);
  BOOST_TEST(run("certify --T inf --out " + d.string(), &out) == 2);
  BOOST_TEST(out.find("--T: 'inf' is not a finite number") != std::string::npos, out);
  BOOST_TEST(run("certify --phases 0 --out " + d.string(), &out) == 2);
  BOOST_TEST(out.find("--phases: must be >= 1") != std::string::npos, out);
  BOOST_TEST(run("certify --initial-box x=0.01,theta=-1e-3 --out " + d.string(), &out) == 2);  // a negative width
  BOOST_TEST(out.find("theta must be a finite half-width >= 0, got -0.001") != std::string::npos, out);
  BOOST_TEST(run("certify --initial-box phi=1.6 --out " + d.string(), &out) == 2);  // reaching pi/2
  BOOST_TEST(out.find("phi = 1.6 rad reaches pi/2") != std::string::npos, out);
  BOOST_TEST(run("certify --initial-box roll=0.1 --out " + d.string(), &out) == 2);
  BOOST_TEST(out.find("'roll=0.1' is not KEY=HALF_WIDTH") != std::string::npos, out);
  BOOST_TEST(run("certify --budget 1 --out " + d.string(), &out) == 2);
  BOOST_TEST(run("certify --horizon-budget -1 --out " + d.string(), &out) == 2);
  BOOST_TEST(out.find("--horizon-budget: must be >= 0") != std::string::npos, out);
  BOOST_TEST(run("certify --horizon-budget 3 --out " + d.string(), &out) == 2);  // below one population (18)
  BOOST_TEST(out.find("--horizon-budget: at least 18 (one CMA-ES population), got 3") != std::string::npos, out);
  BOOST_TEST(run("certify --horizon-budget 20 --no-falsify --out " + d.string(), &out) == 2);
  BOOST_TEST(out.find("not with --no-falsify") != std::string::npos, out);
  BOOST_TEST(run("certify --horizon-objective band --out " + d.string(), &out) == 2);
  BOOST_TEST(out.find("'band' is not one of certificate, outer") != std::string::npos, out);
  BOOST_TEST(run("certify --ts -1 --out " + d.string(), &out) == 2);
  BOOST_TEST(!fs::exists(d / "certify.json"));
}

// Where the map is exact (psi with w_psi = 0) the witness is replayed through it in Arb: a
// proven lower end of the supremum. It lies within CVODE's error of the flown value (9.4e-11 in
// S measured at the scenario's tolerances, as an earlier review found: bound 2e-10) and below
// the certificate, and the case an
// earlier review reported as a false CONTRADICTION (the flown witness above the exact
// certificate by 1.5e-10) exits 0.
BOOST_AUTO_TEST_CASE(the_psi_witness_replayed_on_the_exact_map) {
  const Scenario s = certificate_scenario(Scenario{}, "paper86", 0.001);
  FalsifierOptions fo;
  fo.trials = 1;
  fo.budget = 30;
  fo.window = 200;
  const FalsifierResult f = falsify(s, kChPsi, fo);
  const long n = static_cast<long>(f.replay.sim.T / s.sim.t_s + 0.5);
  const std::optional<double> exact = exact_replay_peak(f.replay, kChPsi, f.witness, n);
  BOOST_TEST_REQUIRE(exact.has_value());
  BOOST_TEST(std::abs(*exact - f.witness_flown) <= 2e-10);
  const Certificate c = certify(s, {kChPsi});
  BOOST_TEST(*exact <= *c.channels[0].band);
  BOOST_TEST(!exact_replay_peak(f.replay, kChTheta, f.witness, n).has_value());  // theta's map reads the rest
#ifndef VTOLVERIFY_SANITIZED  // 30 flights of 1.5 s: the Release pass runs the reported command
  const fs::path d = fresh("exact");
  std::string out;
  BOOST_TEST(run("certify --gains paper86 --ts 0.001 --feedforward consistent --channels psi --window 1500 --trials 1 "
                 "--budget 30 --out " + d.string(), &out) == 0, out);
  const nlohmann::json j = nlohmann::json::parse(vtol::test::slurp(d / "certify.json"));
  BOOST_TEST(j["verdicts"][0]["witness_proven"].get<bool>());
  BOOST_TEST(!j["verdicts"][0]["contradiction"].get<bool>());
#endif
}

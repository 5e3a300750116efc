// `vtolverify assess` (studies/assess.hpp): the verdict rule, the admissibility and largest
// t_s against a hand derivation of the linearised ZOH loop, the band against its closed
// form, the flights against simulate, the files, and the command's exit status.
#define BOOST_TEST_MODULE assess
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "test_util.hpp"
#include "vtolverify/analysis/proofs/certificate.hpp"
#include "vtolverify/analysis/measures/qsm.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/studies/assess.hpp"
#include "vtolverify/sim/simulator.hpp"
#include "vtolverify/rendering/assess_output.hpp"
#include "vtolverify/rendering/certify_output.hpp"
#include "vtolverify/rendering/tune_output.hpp"

namespace utf = boost::unit_test;  // end_to_end: a flight-heavy case, run in the Release suite only

using namespace vtol;
namespace fs = std::filesystem;

namespace {

// The Euler-derived law on the double integrator, linearised (tanh S ~ S, so the reaching
// law is S' = c S with c = k1 - t k2), flown under a zero-order hold. By hand: the law makes
// the Euler prediction lambda (e + t e') + e' + t w equal c (lambda e + e'), so
//   t w = (c - 1) lambda e + (c - 1 - lambda t) e';
// the held acceleration moves e by t e' + t^2 w / 2 and e' by t w:
//   A = [[1 + t (c - 1) lambda / 2, t + t (c - 1 - lambda t) / 2], [(c - 1) lambda, c - lambda t]].
// Its radius from the characteristic polynomial z^2 - tr z + det.
double hand_zoh_radius(double k1, double k2, double lambda, double t) {
  const double c = k1 - t * k2;
  const double a11 = 1 + t * (c - 1) * lambda / 2, a12 = t + t * (c - 1 - lambda * t) / 2;
  const double a21 = (c - 1) * lambda, a22 = c - lambda * t;
  const double tr = a11 + a22, det = a11 * a22 - a12 * a21;
  const std::complex<double> root = std::sqrt(std::complex<double>(tr * tr / 4 - det));
  return std::max(std::abs(tr / 2 + root), std::abs(tr / 2 - root));
}

Scenario at(double ts) {
  Scenario s;
  s.sim.t_s = ts;
  return s;
}

AssessOptions quick() {
  AssessOptions o;
  o.certify = false;
  o.tune = false;
  return o;
}

fs::path scratch(const std::string& name) { return vtol::test::scratch_dir("assess", name, false); }

// A channel that passes every step, to be broken one field at a time.
ChannelAssessment good_channel(AssessFlight& f) {
  ChannelAssessment c;
  c.channel = kChPhi;
  c.band = 1e-3;
  c.admissible_zoh = c.admissible_euler = true;
  f.traj.status = RunStatus::ok;
  f.qsm[kChPhi].verdict = "holds";
  return c;
}

}  // namespace

BOOST_AUTO_TEST_CASE(verdict_rule_of_the_header) {
  AssessFlight f;
  ChannelAssessment c = good_channel(f);
  judge_channel(c, f, false);
  BOOST_TEST(c.verdict == "ok (not certified)");
  c.certificate = ChannelVerdict{};
  c.certificate->verdict = "holds (certified)";
  c.certificate->certificate.status = "certified";
  c.certificate->certificate.band = 1.05e-3;  // within band_ratio 1.1 of the band 1e-3
  c.certificate->certificate.reason = "the outer loop decays too slowly for a bound for all time";
  judge_channel(c, f, true);  // over [0, T] only: no sign-off
  BOOST_TEST(c.verdict == "caution");
  BOOST_TEST(c.reason.find("not after it: the outer loop decays too slowly") != std::string::npos, c.reason);
  c.certificate->certificate.all_time = true;
  c.certificate->certificate.reason.clear();
  judge_channel(c, f, true);
  BOOST_TEST(c.verdict == "ok");
  BOOST_TEST(c.reason.find("(1.05x)") != std::string::npos, c.reason);
  BOOST_TEST(c.reason.find("certified for all time") != std::string::npos, c.reason);
  c.certificate->certificate.band = 1.2e-3;  // beyond it: graded by the ratio
  judge_channel(c, f, true);
  BOOST_TEST(c.verdict == "caution");
  BOOST_TEST(c.reason.find("1.2x the band") != std::string::npos, c.reason);
  c.certificate->certificate.band = 0.9e-3;
  c.certificate->certificate.status = "certified up to T_cert";
  c.certificate->certificate.reason = "the proof ends at T_cert = 14.75 s of 50 s";
  judge_channel(c, f, true);
  BOOST_TEST(c.verdict == "caution");
  BOOST_TEST(c.reason.find("holds only certified up to T_cert") != std::string::npos, c.reason);
  c.certificate->certificate.status = "certified";
  c.misses = {"phi: unstable at delay (t_s) 0.375"};  // a margin missed: no sign-off
  judge_channel(c, f, true);
  BOOST_TEST(c.verdict == "caution");
  BOOST_TEST(c.reason.find("misses a requirement: phi: unstable at delay") != std::string::npos, c.reason);
  c.misses.clear();
  f.qsm[kChPhi].verdict = "fails";  // the flight leaves the band, but within the ratio: ok
  f.qsm[kChPhi].max_abs_after_reaching = 1.04e-3;
  judge_channel(c, f, true);
  BOOST_TEST(c.verdict == "ok");
  f.qsm[kChPhi].max_abs_after_reaching = 1.3e-3;
  judge_channel(c, f, true);
  BOOST_TEST(c.verdict == "caution");
  BOOST_TEST(c.reason.find("1.3x the band") != std::string::npos, c.reason);
  f.qsm[kChPhi].verdict = "holds";
  c.certificate->certificate.status = "undecided";
  c.certificate->certificate.band.reset();
  c.certificate->certificate.reason = "the torque of phi may saturate (up to 2.4 N m)";
  judge_channel(c, f, true);
  BOOST_TEST(c.verdict == "caution");
  BOOST_TEST(c.reason.find("the certificate is undecided: the torque of phi may saturate") != std::string::npos, c.reason);
  c.certificate->certificate.status = "certified";
  c.certificate->certificate.band = 0.9e-3;
  // A contradiction (certify exits 1): nothing can be signed off, even on a flight in its band.
  c.certificate->verdict = "holds (certified)";
  c.certificate->contradiction = true;
  c.certificate->falsifier = FalsifierResult{};
  c.certificate->falsifier->witness_band = 3e-3;
  c.certificate->certificate.band = 2e-3;
  judge_channel(c, f, true);
  BOOST_TEST(c.verdict == "unsafe");
  BOOST_TEST(c.reason.find("CONTRADICTION") == 0u, c.reason);
  c.certificate->contradiction = false;
  c.certificate->verdict = "fails (witness)";
  c.certificate->falsifier = FalsifierResult{};
  c.certificate->falsifier->witness_band = 2e-3;
  judge_channel(c, f, true);
  BOOST_TEST(c.verdict == "caution");
  BOOST_TEST(c.reason.find("witness_phi.csv") != std::string::npos);
  f.qsm[kChPhi].verdict = "fails";
  judge_channel(c, f, true);
  BOOST_TEST(c.verdict == "caution");
  c.band.reset();
  judge_channel(c, f, true);
  BOOST_TEST(c.verdict == "caution");
  f.qsm[kChPhi].verdict = "not reached";
  judge_channel(c, f, true);
  BOOST_TEST(c.verdict == "unsafe");
  f.qsm[kChPhi].verdict = "holds";
  f.traj.status = RunStatus::attitude_singularity;
  judge_channel(c, f, true);
  BOOST_TEST(c.verdict == "unsafe");
  BOOST_TEST(c.reason.find("attitude_singularity") != std::string::npos);
  f.traj.status = RunStatus::ok;
  c.admissible_zoh = false;
  c.failing_zoh = {"zoh_spectral_radius (sampled-data)", "torque_authority (section IV)"};
  judge_channel(c, f, true);
  BOOST_TEST(c.verdict == "unsafe");
  BOOST_TEST(c.reason == "the gains are not admissible on the ZOH model at this t_s: zoh_spectral_radius (sampled-data) "
                         "and 1 more");
}

// The outer loop per axis. With an ideal inner loop theta ~ theta_d, x obeys
// e_x'' = -g (lambda_x1 e_x + lambda_x2 e_x'), so omega^2 = g lambda_x1 and
// zeta = g lambda_x2 / (2 sqrt(g lambda_x1)): for (84) 9.81e-4 / (2 sqrt 9.81) = 1.566e-4, for
// lambda_x1 = 0.5, lambda_x2 = 0.3 0.6644. The cascade adds the inner loop's lag and the hold,
// which the closed form leaves out: 3 % covers them (measured 1.5 % at (84), where the
// damping is so small that the lag is a large share of it; 1e-4 at 0.66). (84): stable but
// nearly undamped, a caution; the damped gains: ok; lambda_x1 = 40 (the outer loop faster than
// the inner one): unsafe, and assess exits 1.
BOOST_AUTO_TEST_CASE(the_outer_loop_per_axis, *utf::label("end_to_end")) {
  const double g = 9.81;
  Scenario s = at(0.001);
  OuterAssessment x = judge_outer(check_gains(s), "x", ControllerType::dtqsmc);
  BOOST_TEST(x.verdict == "caution");
  BOOST_TEST(std::abs(x.damping - g * 1e-4 / (2.0 * std::sqrt(g * 1.0))) <= 0.03 * x.damping);
  BOOST_TEST(x.radius_zoh < 1.0);
  BOOST_TEST(judge_outer(check_gains(s), "x", ControllerType::dtsmc).verdict == "caution");  // not analysed for sgn
  // The damping alone decides it where the radius asks nothing (requirement 1).
  Requirements any_radius;
  any_radius.spectral_radius = 1.0;
  const OuterAssessment undamped = judge_outer(check_gains(s), "x", ControllerType::dtqsmc, any_radius);
  BOOST_TEST(undamped.verdict == "caution");
  BOOST_TEST(undamped.reason.find("nearly undamped") != std::string::npos, undamped.reason);
  for (const char* k : {"lambda_x1=0.5", "lambda_y1=0.5", "lambda_x2=0.3", "lambda_y2=0.3"}) {
    const std::string kv = k;
    set_gain(s, kv.substr(0, kv.find('=')), std::stod(kv.substr(kv.find('=') + 1)));
  }
  // Damped, but at 1 ms its radius exp(-g lambda_x2 t_s / 2) = 0.99853 is above the default
  // requirement 0.99 (a decay of 10 per second); ok against 0.999.
  Requirements lax;
  lax.spectral_radius = 0.999;
  for (const char* axis : {"x", "y"}) {
    const OuterAssessment strict = judge_outer(check_gains(s), axis, ControllerType::dtqsmc, Requirements{});
    BOOST_TEST(strict.verdict == "caution");
    BOOST_TEST(strict.reason.find("radius > requirements.spectral_radius = 0.99") != std::string::npos, strict.reason);
    const OuterAssessment o = judge_outer(check_gains(s), axis, ControllerType::dtqsmc, lax);
    BOOST_TEST(o.verdict == "ok", axis << ": " << o.reason);
    BOOST_TEST(std::abs(o.damping - g * 0.3 / (2.0 * std::sqrt(g * 0.5))) <= 0.03 * o.damping);
    BOOST_TEST(judge_outer(check_gains(s), axis, ControllerType::dtqsmc, lax, "x: unstable at delay (t_s) 0.5").verdict ==
               "caution");
  }
  const fs::path d = scratch("outer");
  const auto r = test::run_shell(std::string(VTOLVERIFY_EXE) + " assess --gain lambda_x1=40 --no-certify --no-tune "
                                 "--no-figures --out " + d.string() + " 2>&1");
  BOOST_TEST(r.status == 1, r.output);
  BOOST_TEST(r.output.find("x (outer) unsafe") != std::string::npos, r.output);
  const nlohmann::json j = nlohmann::json::parse(test::slurp(d / "assessment.json"));
  BOOST_TEST(j["outer_loop"]["x"]["verdict"] == "unsafe");
  BOOST_TEST(j["outer_loop"]["y"]["verdict"] == "caution");
}

// (84) at 10 ms: the attitude loops grow under ZOH (the report's finding), z does not.
BOOST_AUTO_TEST_CASE(paper84_at_10_ms_against_the_hand_radius) {
  const Scenario s = at(0.01);
  const Assessment a = run_assessment(s, quick());
  const Gains& G = s.controller.gains;
  BOOST_TEST(any_unsafe(a));
  for (const ChannelAssessment& c : a.channels) {
    const double rho = hand_zoh_radius(G.k1[c.channel], G.k2[c.channel], G.lambda[c.channel], s.sim.t_s);
    // Two evaluations of the same 2x2 eigenvalue problem: rounding only.
    BOOST_TEST(c.radius_zoh == rho, boost::test_tools::tolerance(1e-12));
    BOOST_TEST(c.admissible_zoh == (rho < 1.0), kChannelNames[c.channel]);
    if (c.channel == kChZ) continue;
    BOOST_TEST(c.verdict == "unsafe");
    BOOST_TEST(std::count(c.failing_zoh.begin(), c.failing_zoh.end(), "zoh_spectral_radius (sampled-data)") == 1);
    BOOST_TEST(c.admissible_euler);  // the Euler model hides it
  }
  BOOST_TEST(a.channels[kChZ].verdict != "unsafe");
}

// The largest t_s of each attitude channel at (84) is where the hand radius crosses 1.
BOOST_AUTO_TEST_CASE(largest_ts_is_the_hand_radius_edge) {
  const Scenario s = at(0.001);
  const Assessment a = run_assessment(s, quick());
  const Gains& G = s.controller.gains;
  for (int c : {kChPhi, kChTheta, kChPsi}) {
    const ChannelAssessment& ch = a.channels[static_cast<std::size_t>(c)];
    BOOST_REQUIRE(ch.max_ts.has_value());
    BOOST_TEST(ch.max_ts_limit == std::string(kChannelNames[c]) + ".zoh_spectral_radius");
    // The edge is bisected to 1e-7 s; the grid of the search is 1e-4 s.
    BOOST_TEST(hand_zoh_radius(G.k1[c], G.k2[c], G.lambda[c], *ch.max_ts - 1e-7) < 1.0);
    BOOST_TEST(hand_zoh_radius(G.k1[c], G.k2[c], G.lambda[c], *ch.max_ts + 2e-7) >= 1.0 - 1e-12);
  }
}

// The band of the tanh law for small S is t_s d / (1 - |k1| - t_s k2) (qsm.hpp, k1 <= 0):
// tanh S = S (1 - S^2 / 3 + ...), so for |S| ~ 1e-3 the two differ by about 1e-7 relative.
BOOST_AUTO_TEST_CASE(band_and_flights) {
  const Scenario s = at(0.004);
  const Assessment a = run_assessment(s, quick());
  const Gains& G = s.controller.gains;
  for (const ChannelAssessment& c : a.channels) {
    const double d = s.disturbance.ch[c.channel].bound();
    const double b = s.sim.t_s * d / (1 - std::abs(G.k1[c.channel]) - s.sim.t_s * G.k2[c.channel]);
    const double beta = 1.0 + G.lambda[c.channel] * s.sim.t_s / 2.0;  // the held disturbance's (assess.hpp)
    BOOST_REQUIRE(c.band.has_value());
    BOOST_REQUIRE(c.euler_band.has_value());
    BOOST_TEST(*c.euler_band == b, boost::test_tools::tolerance(1e-5));
    BOOST_TEST(*c.band == beta * b, boost::test_tools::tolerance(1e-5));
  }
  // Each flight is the scenario flown on its plant: the same as simulate, bit for bit.
  for (const AssessFlight* f : {&a.hybrid, &a.euler}) {
    Scenario p = s;
    p.sim.plant = f->plant;
    const Trajectory t = simulate(p);
    BOOST_REQUIRE(t.samples.size() == f->traj.samples.size());
    BOOST_TEST((t.samples.back().X - f->traj.samples.back().X).norm() == 0.0);
  }
  BOOST_TEST((a.hybrid.traj.samples.back().X - a.euler.traj.samples.back().X).norm() > 0.0);  // two plants
  BOOST_TEST(!any_unsafe(a));
}

BOOST_AUTO_TEST_CASE(files_and_figures) {
  const Assessment a = run_assessment(at(0.01), quick());
  const fs::path dir = scratch("files");
  fs::create_directories(dir);
  write_assessment(a, dir, true, "vtolverify simulate --ts 0.01");
  const nlohmann::json j = nlohmann::json::parse(test::slurp(dir / "assessment.json"));
  BOOST_TEST(j["any_unsafe"].get<bool>());
  // The torque's own sign flips beside S's alternation: the flight's, as chattering.hpp counts them.
  for (const ChannelAssessment& c : a.channels) {
    BOOST_TEST(j["channels"][c.channel]["hybrid"]["input_sign_flip_rate"].get<double>() ==
               analyse_chattering(a.hybrid.traj, 0.01)[c.channel].sign_flip_rate);
  }
  for (const ChannelAssessment& c : a.channels) {
    BOOST_TEST(j["channels"][c.channel]["verdict"].get<std::string>() == c.verdict);
  }
  const std::string md = test::slurp(dir / "assessment.md");
  BOOST_TEST(md.find("| phi | unsafe |") != std::string::npos);
  BOOST_TEST(md.find("**Not ready to fly**") != std::string::npos);
  for (const char* f : {"assessment.json", "assessment.md"}) {
    const std::string text = test::slurp(dir / f);
    BOOST_TEST(text.find("nan") == std::string::npos, f);
    BOOST_TEST(text.find("inf ") == std::string::npos, f);
  }
  BOOST_TEST(fs::exists(dir / "assessment.html"));
  // Every table the page cites as "(data: NAME.csv)" is written beside it; no raw '<' of the
  // text (a placeholder such as <channel>) reaches the HTML as a tag.
  const std::string html = test::slurp(dir / "assessment.html");
  int cited = 0;
  for (std::size_t at = html.find("(data: "); at != std::string::npos; at = html.find("(data: ", at + 1)) {
    const std::size_t end = html.find(".csv)", at);
    BOOST_TEST_REQUIRE(end != std::string::npos);
    const std::string name = html.substr(at + 7, end + 4 - (at + 7));
    BOOST_TEST(fs::exists(dir / name), name);
    ++cited;
  }
  BOOST_TEST(cited >= 3);
  const std::string gp = test::slurp(dir / "figures" / "S_phi.gp");
  char band[32];
  std::snprintf(band, sizeof band, "%.4g", *a.channels[kChPhi].band);
  BOOST_TEST(gp.find("filledcurves ls 12 title 'band ±" + std::string(band) + "'") != std::string::npos);
  BOOST_TEST(gp.find("S_φ [rad/s]") != std::string::npos);
  // At most two samples per bucket of about N / 1000 samples: the figure stays light.
  const std::string dat = test::slurp(dir / "figures" / "S_phi.dat");
  BOOST_TEST(std::count(dat.begin(), dat.end(), '\n') < 4200);
  BOOST_TEST(!fs::exists(dir / "tuned.toml"));  // no repair was asked for
}

// The command: exit 1 when a channel is unsafe, 0 otherwise, 2 on bad input; with the
// certificates, the witnesses sit beside the page and never exceed a certified band.
BOOST_AUTO_TEST_CASE(command_exit_status_and_certificates, *utf::label("end_to_end")) {
  const std::string exe = VTOLVERIFY_EXE;
  const fs::path d1 = scratch("cli10"), d2 = scratch("cli4");
  auto r = test::run_shell(exe + " assess --ts 0.01 --no-certify --no-tune --no-figures --out " + d1.string() + " 2>&1");
  BOOST_TEST(r.status == 1);
  BOOST_TEST(r.output.find("phi    unsafe              the gains are not admissible on the ZOH model at this t_s: "
                           "zoh_spectral_radius (sampled-data)\n") != std::string::npos, r.output);
  BOOST_TEST(!fs::exists(d1 / "figures"));
  r = test::run_shell(exe + " assess --ts 0.004 --trials 1 --budget 40 --no-tune --jobs 1 --out " + d2.string() + " 2>&1");
  BOOST_TEST(r.status == 0, r.output);
  const nlohmann::json j = nlohmann::json::parse(test::slurp(d2 / "assessment.json"));
  for (const auto& c : j["channels"]) {
    const auto& cert = c["certificate"];
    if (!cert["witness_band"].is_null()) {
      BOOST_TEST(fs::exists(d2 / ("witness_" + c["channel"].get<std::string>() + ".csv")));
      if (!cert["certified_band"].is_null()) {
        BOOST_TEST(cert["witness_band"].get<double>() <= cert["certified_band"].get<double>());
      }
    }
  }
  BOOST_TEST(fs::exists(d2 / "certify.md"));
  // With the certificates the page names the witness files: as text, never as an HTML tag.
  const std::string html = test::slurp(d2 / "assessment.html");
  BOOST_TEST(html.find("witness_&lt;channel&gt;.csv") != std::string::npos);
  BOOST_TEST(html.find("<channel>") == std::string::npos);
  BOOST_TEST(fs::exists(d2 / "assessment_certificates.csv"));
  r = test::run_shell(exe + " assess --trials 0 --out " + d1.string() + " 2>&1");
  BOOST_TEST(r.status == 2);
  BOOST_TEST(r.output == "vtolverify: error: --trials >= 1 and --budget >= 2 are needed\n");
}

// The region requirement on an outer axis: every channel of the box's certificate certified,
// or a caution naming the first that is not; never an unsafe turned ok.
BOOST_AUTO_TEST_CASE(region_requirement_on_the_outer_axes) {
  Certificate region;
  region.channels.resize(4);
  for (int c = 0; c < 4; ++c) {
    region.channels[static_cast<std::size_t>(c)].channel = c;
    region.channels[static_cast<std::size_t>(c)].status = "certified";
  }
  OuterAssessment o;
  o.verdict = "ok";
  judge_region(o, region, 0.1);
  BOOST_TEST(o.verdict == "ok");
  BOOST_TEST(o.reason.find("certified from every start within +-0.1 m") != std::string::npos, o.reason);
  region.channels[kChTheta].status = "undecided";
  region.channels[kChTheta].reason = "the torque of theta may saturate (up to 5.4 N m)";
  judge_region(o, region, 0.1);
  BOOST_TEST(o.verdict == "caution");
  BOOST_TEST(o.reason.find("theta undecided, the torque of theta may saturate") != std::string::npos, o.reason);
  o.verdict = "unsafe";
  judge_region(o, region, 0.1);
  BOOST_TEST(o.verdict == "unsafe");
}

// Sign-off end to end, the paper's case at 10 ms (T = 10 s, the radius relaxed to 0.998, a 5 cm
// region): (84) is rejected (phi, theta, psi unstable under the hold), the repair is the
// zoh-derived law with the consistent feed-forward (errata E6), meets every requirement, and
// assessed again it is ok on every channel and outer axis.
// The certified-band column: a damped loop at 10 ms (the gains `tune` gives for a radius of
// 0.998, as test_certificate's all-time case) holds at its own t_s; each channel's largest
// grid point is certified there when flown again by hand (certify at that t_s, the band
// against beta x the Euler band at that t_s), and the next grid point, which the column names,
// is not, or lies beyond the admissible range; the grid is geometric from t_s to max_ts.
BOOST_AUTO_TEST_CASE(the_certified_band_column, *utf::label("end_to_end")) {
  Scenario s = at(0.01);
  s.controller.design_model = DesignModel::zoh;
  s.controller.feedforward = Feedforward::consistent;
  Gains& G = s.controller.gains;
  G.lambda_x1 = G.lambda_y1 = 0.004086, G.lambda_x2 = G.lambda_y2 = 0.04082;
  G.lambda = {25, 50, 45, 47.5};
  G.k1 = {0.009876, 0.7968, 0.8068, 0.02704};
  G.k2 = {0.9876, 2.302, 3.308, 2.704};
  AssessOptions o;
  o.tune = false;
  o.falsifier_trials = 1, o.falsifier_budget = 20;
  const Assessment a = run_assessment(s, o);
  double end = s.sim.t_s;
  for (const ChannelAssessment& c : a.channels) {
    if (c.certified_ts && c.max_ts) end = std::max(end, *c.max_ts);
  }
  int moved = 0;
  for (const ChannelAssessment& c : a.channels) {
    BOOST_TEST_CONTEXT(kChannelNames[c.channel]) {
      BOOST_TEST_REQUIRE(c.certified_ts.has_value(), c.certified_ts_limit);
      const double t = *c.certified_ts;
      const double j = std::round(7.0 * std::log(t / s.sim.t_s) / std::log(end / s.sim.t_s));  // the grid index: 8 points
      BOOST_TEST(std::abs(t - s.sim.t_s * std::pow(end / s.sim.t_s, j / 7.0)) <= 1e-12 * t);
      Scenario g = s;
      g.sim.t_s = t;
      const Certificate cert = certify(g, {c.channel});
      BOOST_TEST(cert.channels[0].status == "certified");
      BOOST_TEST(cert.channels[0].all_time);
      const double band = (1 + G.lambda[c.channel] * t / 2) * *qsm_band(ControllerType::dtqsmc, G.k1[c.channel], G.k2[c.channel], t,
                                                                         s.disturbance.ch[c.channel].bound());
      BOOST_TEST(*cert.channels[0].band <= 1.1 * band);
      if (j < 7) {  // the next point fails, and the column says where (to its 4 printed digits)
        ++moved;
        const double next = s.sim.t_s * std::pow(end / s.sim.t_s, (j + 1) / 7.0);
        BOOST_TEST_REQUIRE(c.certified_ts_limit.rfind("at t_s = ", 0) == 0u, c.certified_ts_limit);
        BOOST_TEST(std::abs(std::stod(c.certified_ts_limit.substr(9)) / next - 1) <= 1e-3, c.certified_ts_limit);
        g.sim.t_s = next;
        const Certificate after = certify(g, {kChZ, kChPhi, kChTheta, kChPsi});
        const ChannelCertificate& cc = after.channels[static_cast<std::size_t>(c.channel)];
        const double b2 = (1 + G.lambda[c.channel] * next / 2) * *qsm_band(ControllerType::dtqsmc, G.k1[c.channel], G.k2[c.channel],
                                                                            next, s.disturbance.ch[c.channel].bound());
        BOOST_TEST(!(cc.status == "certified" && cc.all_time && *cc.band <= 1.1 * b2));
      }
    }
  }
  BOOST_TEST(moved > 0);  // some channel's column ends inside the grid: the check has teeth
}

BOOST_AUTO_TEST_CASE(the_repair_signs_off, *utf::label("end_to_end")) {
  Scenario s = at(0.01);
  s.sim.T = 10.0;
  s.requirements.spectral_radius = 0.998;
  s.requirements.region = 0.05;
  AssessOptions o;
  o.falsifier_trials = 1;
  o.falsifier_budget = 30;
  o.tune_budget = 600;
  const Assessment a = run_assessment(s, o);
  BOOST_TEST(any_unsafe(a));
  BOOST_REQUIRE(a.tune.has_value());
  const Scenario& r = a.tune->result.tuned;
  BOOST_TEST((r.controller.feedforward == Feedforward::consistent));
  BOOST_TEST((r.controller.design_model == DesignModel::zoh));
  BOOST_TEST(requirements_met(a.tune->requirements));
  const Assessment b = run_assessment(r, o);
  for (const ChannelAssessment& c : b.channels) BOOST_TEST(c.verdict == "ok", kChannelNames[c.channel] << ": " << c.reason);
  for (const OuterAssessment& x : b.outer) BOOST_TEST(x.verdict == "ok", x.axis << ": " << x.reason);
}

// Gain synthesis (analysis/searches/tuning.hpp) and `vtolverify tune`, `check-gains --max-ts`.
#define BOOST_TEST_MODULE tuning
#include <boost/test/unit_test.hpp>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "test_util.hpp"
#include "vtolverify/analysis/linear/admissibility.hpp"
#include "vtolverify/analysis/proofs/certificate.hpp"
#include "vtolverify/analysis/linear/margins.hpp"
#include "vtolverify/analysis/linear/outer_loop.hpp"
#include "vtolverify/analysis/searches/tuning.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/studies/tune.hpp"
#include "vtolverify/sim/simulator.hpp"
#include "vtolverify/rendering/tune_output.hpp"

namespace utf = boost::unit_test;  // end_to_end: a flight-heavy case, run in the Release suite only

using namespace vtol;
namespace fs = std::filesystem;

namespace {

// (86) at 5 ms, tanh, the law derived on the ZOH model: every channel admissible.
Scenario paper86_zoh() {
  Scenario s;
  apply_gain_preset(s, "paper86");
  s.sim.t_s = 0.005;
  s.controller.design_model = DesignModel::zoh;
  return s;
}

// Every condition that counts for channel c holds in `conds`.
void check_counted(const std::vector<Condition>& conds, ControllerType law, int c) {
  int counted = 0;
  for (const Condition& k : conds) {
    if (k.channel != kChannelNames[c] || !decides_admissibility(k, law, LoopModel::zoh)) continue;
    ++counted;
    BOOST_TEST(k.pass, k.channel << "." << k.id << " = " << k.value);
  }
  BOOST_TEST(counted >= 5);  // k1, k1 != 0, lambda > 0, t_s lambda, the radius or k2 bounds, limits
}

// The requirements that accept every stable loop: radius 1, no delay, the actuator gain 1.
Scenario no_requirements(Scenario s) {
  s.requirements.spectral_radius = 1.0;
  s.requirements.delay_margin = 0.0;
  s.requirements.gain_margin_low = s.requirements.gain_margin_high = 1.0;
  return s;
}

const TuneResult& band86() {
  static const TuneResult r = tune(paper86_zoh(), TuneOptions{TuneObjective::band, false, 300, 3});
  return r;
}

}  // namespace

// The sign-off's all_time requirement (tune.hpp), on certificates made by hand: met when the
// tail phase closed (T_all > 0) or no channel reads the outer loop; not met, with the
// certificate's reason, when it did not; not evaluated when the horizon is not certified.
BOOST_AUTO_TEST_CASE(all_time_requirement_reads_the_tail) {
  Scenario s;
  s.requirements.region = 0.0;
  Certificate c;
  c.T = 50.0;
  ChannelCertificate phi;
  phi.channel = kChPhi, phi.status = "certified", phi.reads_outer_loop = true, phi.band = 1e-3;
  c.channels = {phi};
  c.all_time = "the outer loop decays too slowly for a bound for all time";
  auto all_time = [&](const Certificate& cert) {
    for (const RequirementCheck& r : signoff_requirements(s, cert, std::nullopt)) {
      if (r.key == "all_time") return r;
    }
    BOOST_FAIL("no all_time requirement");
    return RequirementCheck{};
  };
  RequirementCheck r = all_time(c);
  BOOST_TEST(r.evaluated);
  BOOST_TEST(!r.met);
  BOOST_TEST(r.note.find("decays too slowly") != std::string::npos, r.note);
  c.T_all = 1e5;
  BOOST_TEST(all_time(c).met);
  c.T_all = 0.0;
  c.channels[0].reads_outer_loop = false;  // psi with w_psi = 0: all time by itself
  BOOST_TEST(all_time(c).met);
  c.channels[0].status = "undecided";
  BOOST_TEST(!all_time(c).evaluated);
}

BOOST_AUTO_TEST_CASE(tuned_gains_pass_every_counted_condition, *utf::label("end_to_end")) {
  const TuneResult& r = band86();
  BOOST_TEST(r.feasible);
  const std::vector<Condition> again = check_gains(r.tuned);  // recomputed, not r.conditions
  for (int c = 0; c < kChannelCount; ++c) {
    const ChannelTune& t = r.channels[c];
    BOOST_TEST(t.feasible);
    BOOST_TEST(r.tuned.controller.gains.k1[c] == t.k1);
    BOOST_TEST(r.tuned.controller.gains.k2[c] == t.k2);
    BOOST_TEST(r.tuned.controller.gains.lambda[c] == paper86_zoh().controller.gains.lambda[c]);  // held
    check_counted(again, ControllerType::dtqsmc, c);
  }
}

BOOST_AUTO_TEST_CASE(band_optimum_no_worse_than_the_scenario_gains, *utf::label("end_to_end")) {
  const Scenario s = paper86_zoh();
  const Gains& g = s.controller.gains;
  for (int c = 0; c < kChannelCount; ++c) {
    // The seed's own value, through channel_bound directly (tanh: the fixed point in b by
    // hand, n(b) = t_s k2 (b - tanh b)).
    const double d = s.disturbance.bounds()[c], t_s = s.sim.t_s;
    const ChannelSums cs = channel_sums(g.lambda[c], g.k1[c], g.k2[c], t_s, false, CertifyOptions{}, DesignModel::zoh);
    double b = 0.0;
    for (int i = 0; i < 50; ++i) b = channel_bound(cs, {d, 0.0, t_s * g.k2[c] * (b - std::tanh(b)), 0.0, 0.0})[0];
    BOOST_TEST(band86().channels[c].objective <= b);
  }
}

// For the zoh design A = [[kappa, 0], [., .]]: S(k+1) = kappa S(k) + D + n, so with kappa = 0
// and only delta acting |S| <= sup |D| = d int_0^t_s (1 + lambda s) ds = d t_s (1 + lambda t_s / 2),
// attained by delta = d. channel_bound computes it from the sums and their tail in ball
// arithmetic: equal to rounding (1e-12 relative: a few hundred operations of 1e-16 each).
BOOST_AUTO_TEST_CASE(kappa_zero_band_is_one_sample_of_disturbance) {
  const double t_s = 0.005, lambda = 50.0, d = 0.1, k1 = 0.3, k2 = k1 / t_s;  // kappa = k1 - t_s k2 = 0
  const ChannelSums cs = channel_sums(lambda, k1, k2, t_s, false, CertifyOptions{}, DesignModel::zoh);
  const double closed = d * t_s * (1.0 + lambda * t_s / 2.0);
  BOOST_TEST(channel_bound(cs, {d, 0.0, 0.0, 0.0, 0.0})[0] == closed, boost::test_tools::tolerance(1e-12));
  // The search's band is that of some (k1, k2): d t_s (1 + lambda t_s / 2) / (1 - |kappa|) plus
  // the tanh term, so never below the closed form; with kappa = 0 admissible it comes within 1 %.
  const Scenario s = paper86_zoh();
  const TuneResult& r = band86();
  for (int c = 0; c < kChannelCount; ++c) {
    const double lam = s.controller.gains.lambda[c], dc = s.disturbance.bounds()[c];
    const double floor = dc * t_s * (1.0 + lam * t_s / 2.0);
    BOOST_TEST(r.channels[c].objective >= floor * (1.0 - 1e-12));
    BOOST_TEST(r.channels[c].objective <= 1.01 * floor);
  }
}

// The search's floating-point band (tune_point) against the ball-arithmetic one (tune_band)
// over points of both designs and both laws: the same sums, the tail (||A^M|| <= 1e-12 of a
// reachable state) and the rounding apart, so within 1e-9 relative.
BOOST_AUTO_TEST_CASE(search_estimate_agrees_with_the_ball_band) {
  int compared = 0;
  for (DesignModel dm : {DesignModel::euler, DesignModel::zoh}) {
    for (ControllerType law : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
      Scenario s = no_requirements(paper86_zoh());
      s.controller.design_model = dm;
      s.controller.type = law;
      for (const std::array<double, 3>& g : {std::array<double, 3>{50.0, -0.25, 0.3}, {45.0, 0.4, 0.2},
                                               {47.5, -0.6, 0.15}, {25.0, 0.1, 0.12}}) {
        const int c = g[0] == 25.0 ? kChZ : g[0] == 50.0 ? kChPhi : g[0] == 45.0 ? kChTheta : kChPsi;
        const TunePoint p = tune_point(s, c, g[0], g[1], g[2], TuneObjective::band);
        if (!p.feasible) continue;
        const double ball = tune_band(g[0], g[1], g[2], s.sim.t_s, s.disturbance.bounds()[c],
                                      law == ControllerType::dtsmc, dm);
        BOOST_TEST(p.objective == ball, boost::test_tools::tolerance(1e-9));
        ++compared;
      }
    }
  }
  BOOST_TEST(compared >= 10);  // of 16: the tanh points all, the sgn ones where k2 > d allows
}

BOOST_AUTO_TEST_CASE(sgn_tuned_gains_admissible_and_linear_part_stable) {
  Scenario s = paper86_zoh();
  s.controller.type = ControllerType::dtsmc;
  const TuneResult r = tune(s, TuneOptions{TuneObjective::band, false, 200, 5});
  BOOST_TEST(r.feasible);
  for (int c = 0; c < kChannelCount; ++c) {
    const ChannelTune& t = r.channels[c];
    check_counted(check_gains(r.tuned), ControllerType::dtsmc, c);
    // The switching authority by hand: 2 I k2 <= 2 tau_max (z: 2 m k2 within the thrust range).
    const double I[4] = {s.plant.m, s.plant.I_x, s.plant.I_y, s.plant.I_z};
    const double range = c == kChZ ? std::min(60.0 - 3.0 * 9.81, 3.0 * 9.81 + 60.0) : 2.0;
    BOOST_TEST(I[c] * t.k2 <= range);
    // The linear part with kappa = k1 for the zoh design: eigenvalues k1 and (2 - u) / (2 + u).
    const double u = t.lambda * s.sim.t_s;
    BOOST_TEST(std::max(std::abs(t.k1), (2.0 - u) / (2.0 + u)) < 1.0);
  }
}

BOOST_AUTO_TEST_CASE(margin_objective_is_one_minus_the_zoh_radius) {
  const Scenario s = paper86_zoh();
  const TuneResult r = tune(s, TuneOptions{TuneObjective::margin, false, 150, 2});
  for (int c = 0; c < kChannelCount; ++c) {
    const ChannelTune& t = r.channels[c];
    BOOST_TEST(t.feasible);
    // For the zoh design the radius is max(|k1 - t_s k2|, (2 - u) / (2 + u)) (admissibility.hpp),
    // so 1 - rho can never exceed 1 - (2 - u) / (2 + u) = 2 u / (2 + u) at the held lambda.
    const double u = t.lambda * s.sim.t_s, kappa = t.k1 - s.sim.t_s * t.k2;
    BOOST_TEST(t.objective == 1.0 - std::max(std::abs(kappa), (2.0 - u) / (2.0 + u)), boost::test_tools::tolerance(1e-9));
    BOOST_TEST(t.objective <= 2.0 * u / (2.0 + u) * (1.0 + 1e-12));
  }
}

BOOST_AUTO_TEST_CASE(torque_authority_makes_a_channel_infeasible) {
  Scenario s = paper86_zoh();
  s.controller.saturation.tau_max = 0.1;  // I_x d_phi = 3.0671 * 0.1 = 0.30671 N m > 0.1
  const TuneResult r = tune(s, TuneOptions{TuneObjective::band, false, 50, 1});
  BOOST_TEST(!r.feasible);
  BOOST_TEST(!r.channels[kChPhi].feasible);
  BOOST_TEST(r.channels[kChPhi].reason.find("torque_authority") != std::string::npos, r.channels[kChPhi].reason);
}

BOOST_AUTO_TEST_CASE(search_is_deterministic_for_a_seed, *utf::label("end_to_end")) {
  const TuneOptions o{TuneObjective::band, true, 120, 9};
  const TuneResult a = tune(paper86_zoh(), o), b = tune(paper86_zoh(), o);
  for (int ax = 0; ax < 2; ++ax) {
    BOOST_TEST(a.axes[ax].l1 == b.axes[ax].l1);
    BOOST_TEST(a.axes[ax].l2 == b.axes[ax].l2);
  }
  for (int c = 0; c < kChannelCount; ++c) {
    BOOST_TEST(a.channels[c].k1 == b.channels[c].k1);
    BOOST_TEST(a.channels[c].k2 == b.channels[c].k2);
    BOOST_TEST(a.channels[c].lambda == b.channels[c].lambda);
    const double lam0 = paper86_zoh().controller.gains.lambda[c];
    BOOST_TEST(a.channels[c].lambda >= lam0 / 2.0);  // the free lambda's box (header)
    BOOST_TEST(a.channels[c].lambda <= std::min(2.0 * lam0, 1.99 / 0.005));
  }
}

// The writer against the reader: every resolved key of a scenario far from the defaults
// survives scenario_toml -> load_scenario (compared through to_json, the full resolved
// scenario; the preset's name is not a key the file can carry for tuned gains).
BOOST_AUTO_TEST_CASE(scenario_toml_round_trips_through_the_reader) {
  Scenario s = paper86_zoh();
  s.controller.type = ControllerType::dtsmc;
  s.controller.feedforward = Feedforward::consistent;
  s.controller.velocity_error = VelocityError::backward_difference;
  s.controller.gains.k2[kChPhi] = 0.1 + 1.0 / 3.0;  // not a short decimal
  s.controller_model = s.plant;
  s.controller_model->m = 3.3;
  s.timing.delay = 0.25;
  s.sensor.noise_std[2] = 1e-3;
  s.controller.saturation.tau_max = 1.5;
  s.disturbance.ch[kChPsi].kind = DistKind::constant;
  s.initial_state[kZ] = 0.5;
  s.seed = 7;
  s.sim.integrator = IntegratorKind::rk4;
  const fs::path d = fs::temp_directory_path() / "vtolverify_tuning_roundtrip.toml";
  { std::ofstream(d) << scenario_toml(s); }
  KeyOrigins origins;
  Scenario back = load_scenario(d.string(), Scenario{}, origins);
  validate(back, origins);
  back.gains_preset = s.gains_preset;
  BOOST_TEST(to_json(back).dump() == to_json(s).dump());
}

// ---- The command line -----------------------------------------------------------------

namespace {

const std::string kExe = VTOLVERIFY_EXE;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("vtolverify_tuning_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace

BOOST_AUTO_TEST_CASE(cli_tune_writes_a_scenario_the_reader_accepts, *utf::label("end_to_end")) {
  const fs::path d = fresh_dir("cli");
  const std::string flags = " --gains paper86 --ts 0.005 --design-model zoh --T 3";
  const auto r = test::run_shell(kExe + " tune" + flags + " --objective band --budget 60 --seed 4 --figure-grid 9 --out " +
                                 (d / "out").string() + " 2>&1");
  BOOST_TEST_REQUIRE(r.status == 0, r.output);
  // Read back through the scenario reader: the gains are the search's (deterministic for a seed).
  Scenario base;
  KeyOrigins origins;
  const Scenario back = load_scenario((d / "out" / "tuned.toml").string(), base, origins);
  validate(back, origins);
  Scenario s = paper86_zoh();
  s.sim.T = 3.0;
  const TuneResult direct = tune(s, TuneOptions{TuneObjective::band, false, 60, 4});
  for (int c = 0; c < kChannelCount; ++c) {
    BOOST_TEST(back.controller.gains.k1[c] == direct.channels[c].k1);
    BOOST_TEST(back.controller.gains.k2[c] == direct.channels[c].k2);
    BOOST_TEST(back.controller.gains.lambda[c] == direct.channels[c].lambda);
    check_counted(check_gains(back), ControllerType::dtqsmc, c);  // counted conditions, recomputed from the file
  }
  BOOST_TEST(back.sim.t_s == 0.005);
  BOOST_TEST(back.sim.T == 3.0);
  BOOST_TEST((back.controller.design_model == DesignModel::zoh));
  BOOST_TEST(back.disturbance.bounds()[kChTheta] == 0.12);
  const nlohmann::json j = nlohmann::json::parse(test::slurp(d / "out" / "tune.json"));
  BOOST_TEST(j["feasible"].get<bool>());
  for (const auto& set : j["sets"]) BOOST_TEST(!set["certificate"].is_null());
  BOOST_TEST(j["flight"]["status"].get<std::string>() == "ok");
  BOOST_TEST(fs::exists(d / "out" / "tune.md"));
  BOOST_TEST(fs::exists(d / "out" / "figures" / "admissible_phi.gp"));
  {  // --figure-grid 9: the region's data block holds 9 x 9 points of three columns
    std::ifstream f(d / "out" / "figures" / "admissible_phi.dat");
    int points = 0;
    for (std::string line; std::getline(f, line);) {
      std::istringstream in(line);
      std::string a, b, c, extra;
      if (line.empty() || line[0] == '#') continue;
      if ((in >> a >> b >> c) && !(in >> extra)) ++points;
    }
    BOOST_TEST(points == 81);
  }
  // The file flies and is checked as any scenario file.
  const auto sim = test::run_shell(kExe + " simulate --config " + (d / "out" / "tuned.toml").string() + " --out " +
                                   (d / "sim").string() + " 2>&1");
  BOOST_TEST(sim.status == 0, sim.output);
  const auto chk = test::run_shell(kExe + " check-gains --k1-sign proof --config " + (d / "out" / "tuned.toml").string() +
                                   " 2>&1");
  BOOST_TEST((chk.status == 0 || chk.status == 1), chk.output);  // 1 when an Euler-model radius fails: not counted here
}

// The outer search through the tuned inner loops at 10 ms: each axis meets the requirements,
// checked on the cascade directly (outer_loop.hpp; its perturbed map is checked against the
// flown loop's Jacobian in test_outer_loop), and lands where the continuous-time limit puts the
// gentlest loop: the radius asks every mode to decay at sigma = -ln(0.99) / t_s, the pair
// s^2 + g l2 s + g l1 decays at g l2 / 2 while underdamped and its slow real root decays
// slower when overdamped, so the least l1 is the critically damped pair, l2 = 2 sigma / g,
// l1 = g l2^2 / 4 (0.1030, 0.2049). The inner loop's lag and the hold move it: measured
// 0.05 %, so 1 %.
BOOST_AUTO_TEST_CASE(outer_gains_meet_the_requirements_at_the_gentlest_point, *utf::label("end_to_end")) {
  for (Feedforward ff : {Feedforward::as_printed, Feedforward::consistent}) {
  Scenario s;
  s.sim.t_s = 0.01;
  s.controller.feedforward = ff;
  const TuneResult r = tune(s, TuneOptions{TuneObjective::band, false, 1500, 2});
  BOOST_TEST_CONTEXT("feed-forward " << to_string(ff)) {
  BOOST_REQUIRE(r.feasible);
  const double sigma = -std::log(0.99) / 0.01, g = s.plant.g, l2 = 2.0 * sigma / g, l1 = g * l2 * l2 / 4.0;
  for (CascadeAxis ax : {CascadeAxis::x, CascadeAxis::y}) {
    const AxisTune& a = r.axes[ax == CascadeAxis::x ? 0 : 1];
    BOOST_TEST_CONTEXT((ax == CascadeAxis::x ? "x" : "y")) {
      BOOST_REQUIRE(a.feasible);
      const CascadeModes m = cascade_modes(cascade_map(r.tuned, ax, LoopModel::zoh).A, 0.01);
      BOOST_TEST(m.spectral_radius <= 0.99);
      BOOST_TEST((!m.outer_found || m.damping_ratio >= 0.5));
      BOOST_TEST(spectral_radius(cascade_map(r.tuned, ax, LoopModel::zoh, {1.0, 0.005}).A) < 1.0);  // 0.5 t_s
      BOOST_TEST(spectral_radius(cascade_map(r.tuned, ax, LoopModel::zoh, {1.4, 0.0}).A) < 1.0);
      BOOST_TEST(spectral_radius(cascade_map(r.tuned, ax, LoopModel::zoh, {0.7, 0.0}).A) < 1.0);
      BOOST_TEST(a.l1 == l1, boost::test_tools::tolerance(0.01));
      BOOST_TEST(a.l2 == l2, boost::test_tools::tolerance(0.01));
    }
  }
  // The result's requirements say the same; the optimum lies on the boundary, so the binding
  // one has (almost) no slack: the inner search drives the band down until a margin binds.
  for (const RequirementCheck& k : r.requirements) BOOST_TEST(k.met, k.key << " " << k.value);
  BOOST_REQUIRE(binding_requirement(r.requirements));
  BOOST_TEST(binding_requirement(r.requirements)->slack < 1e-3);
  BOOST_TEST(r.axes[0].radius == 0.99, boost::test_tools::tolerance(1e-3));  // the outer radius binds
  }
  }
}

// With the outer gains kept (the report's band comparison, section 5d) the phi and theta
// searches hold the cascade they close stable at the scenario's own outer gains: at 10 ms with
// the Euler design the unheld search returned inner gains under which the outer loop grows
// (radius 1 + 7e-8). Checked on the cascade map directly.
BOOST_AUTO_TEST_CASE(kept_outer_gains_stay_stable) {
  Scenario s;
  s.sim.t_s = 0.01;
  s.requirements = stability_only();
  const TuneResult r = tune(s, TuneOptions{TuneObjective::band, false, 400, 2, false});
  BOOST_TEST(r.tuned.controller.gains.lambda_x1 == s.controller.gains.lambda_x1);  // kept
  for (CascadeAxis ax : {CascadeAxis::x, CascadeAxis::y}) {
    BOOST_TEST(spectral_radius(cascade_map(r.tuned, ax, LoopModel::zoh).A) < 1.0);
  }
}

// A radius requirement the band optimum does not meet binds the inner search: at 10 ms (the
// Euler design) the default search gives z a ZOH radius of 0.660 (zoh_closed_loop, the
// admissibility module's own derivation); asked for 0.65 it moves k_z1 until the radius is
// within it.
BOOST_AUTO_TEST_CASE(inner_radius_requirement_binds, *utf::label("end_to_end")) {
  Scenario s;
  s.sim.t_s = 0.01;
  auto z_radius = [](const TuneResult& r) {
    const ChannelTune& t = r.channels[kChZ];
    return spectral_radius(zoh_closed_loop(t.k1, t.k2, t.lambda, 0.01, DesignModel::euler));
  };
  const TuneResult free = tune(s, TuneOptions{TuneObjective::band, false, 400, 2, false});
  BOOST_REQUIRE(free.channels[kChZ].feasible);
  BOOST_TEST(z_radius(free) > 0.65);
  s.requirements.spectral_radius = 0.65;
  const TuneResult r = tune(s, TuneOptions{TuneObjective::band, false, 400, 2, false});
  BOOST_REQUIRE(r.channels[kChZ].feasible);
  BOOST_TEST(z_radius(r) <= 0.65 * (1.0 + 1e-12));
}

// Along the flat line the band is the same at both ends of the k2 range reported (to the
// 0.1 % that defines it, recomputed here in balls), and the choice lies on that line.
BOOST_AUTO_TEST_CASE(flat_line_is_reported_and_flat) {
  const Scenario s = paper86_zoh();
  const TuneResult& r = band86();
  int flat = 0;
  for (int c = 0; c < kChannelCount; ++c) {
    const ChannelTune& t = r.channels[c];
    if (!t.flat) continue;
    ++flat;
    const double cc = t.k1 - 0.005 * t.k2, d = s.disturbance.bounds()[c];
    BOOST_TEST(t.flat_k2_min < t.flat_k2_max);
    BOOST_TEST(t.k2 >= t.flat_k2_min);
    BOOST_TEST(t.k2 <= t.flat_k2_max);
    // The choice is the line's point nearest the scenario's gains (box coordinates: k1 / 2,
    // log10 k2 / 7): no nearer than either end of the range, both of which are on the line.
    const Gains& g0 = s.controller.gains;
    auto distance = [&](double k1, double k2) {
      return std::hypot((k1 - g0.k1[c]) / 2.0, (std::log10(k2) - std::log10(g0.k2[c])) / 7.0);
    };
    for (double k2 : {t.flat_k2_min, t.flat_k2_max}) {
      const double b = tune_band(t.lambda, cc + 0.005 * k2, k2, 0.005, d, false, DesignModel::zoh);
      BOOST_TEST(b <= t.objective * (1.0 + 1.1e-3));
      BOOST_TEST(distance(t.k1, t.k2) <= distance(cc + 0.005 * k2, k2) * (1.0 + 1e-12));
    }
  }
  BOOST_TEST(flat == kChannelCount);  // tanh: every channel's band reads c alone
}

// The certificate names the channel whose actuator limit ended the proof: (86) at 10 ms with
// the consistent feed-forward, where phi's torque may reach 2.42 N m > tau_max; none as
// printed, where the proof ends on z's commanded acceleration reaching -g (no actuator's
// limit), nor at 1 ms (certified).
BOOST_AUTO_TEST_CASE(certificate_names_the_saturating_channel) {
  Scenario s;
  apply_gain_preset(s, "paper86");
  s.sim.t_s = 0.01;
  s.sim.T = 10.0;
  BOOST_TEST(certify(s, {kChZ, kChPhi, kChTheta, kChPsi}).saturating.empty());
  s.controller.feedforward = Feedforward::consistent;
  const Certificate c = certify(s, {kChZ, kChPhi, kChTheta, kChPsi});
  BOOST_REQUIRE(!c.saturating.empty());
  BOOST_TEST(c.saturating.front() == kChPhi);
  s.sim.t_s = 0.001;
  BOOST_TEST(certify(s, {kChZ, kChPhi, kChTheta, kChPsi}).saturating.empty());
}

// The sign-off stage on the paper's case at 10 ms (T = 10 s, a 5 cm region, the radius
// relaxed to 0.998): the searched gains saturate phi's or theta's torque from the box, the
// stage slows them, and then every requirement holds. Soundness, by another method: flights
// from the box's corners under the paper's and the largest constant disturbances stay inside
// the region's certificate (flight_ratio <= 1).
BOOST_AUTO_TEST_CASE(signoff_stage_slows_the_saturating_channels_until_every_requirement_holds, *utf::label("end_to_end")) {
  Scenario s;
  s.sim.t_s = 0.01;
  s.sim.T = 10.0;
  s.controller.feedforward = Feedforward::consistent;
  s.requirements.spectral_radius = 0.998;
  s.requirements.region = 0.05;
  TuneRunOptions o;
  o.search = TuneOptions{TuneObjective::band, true, 600, 1};
  const TuneRun run = run_tune(s, o);
  BOOST_TEST(!run.signoff_moves.empty());
  for (const RequirementCheck& k : run.requirements) BOOST_TEST((k.evaluated && k.met), k.key << ": " << k.note);
  const TuneResult searched = tune(s, o.search);  // the same search, without the stage
  CertifyOptions box;
  box.initial_box = InitialBox{};
  box.initial_box->x = box.initial_box->y = 0.05;
  const int before = [&] {
    const Certificate c = certify(searched.tuned, {kChZ, kChPhi, kChTheta, kChPsi}, box);
    return c.saturating.empty() ? -1 : c.saturating.front();
  }();
  BOOST_TEST((before == kChPhi || before == kChTheta));
  for (int c : {kChPhi, kChTheta}) {
    const Gains &a = searched.tuned.controller.gains, &b = run.result.tuned.controller.gains;
    BOOST_TEST(b.k1[c] - 0.01 * b.k2[c] > a.k1[c] - 0.01 * a.k2[c]);  // slowed: c grew
  }
  BOOST_REQUIRE(run.region_certificate);
  for (double x0 : {-0.05, 0.05}) {
    for (double y0 : {-0.05, 0.05}) {
      for (bool worst : {false, true}) {
        Scenario f = run.result.tuned;
        f.initial_state[kX] = x0;
        f.initial_state[kY] = y0;
        if (worst) {
          for (ChannelDisturbance& d : f.disturbance.ch) {
            const double bound = d.bound();
            d = ChannelDisturbance{};
            d.kind = DistKind::constant;
            d.amplitude = bound;
          }
        }
        const FlightRatio r = flight_ratio(*run.region_certificate, simulate(f), f);
        BOOST_TEST(!r.leaves(), "x0 " << x0 << " y0 " << y0 << " worst " << worst << ": " << r.ratio << " of " << r.bound);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(cli_tune_infeasible_and_bad_input, *utf::label("end_to_end")) {
  const fs::path d = fresh_dir("infeasible");
  {
    std::ofstream f(d / "weak.toml");
    f << "[saturation]\ntau_max = 0.1\n[disturbance.phi]\nkind = \"sin\"\namplitude = 0.1\n[plant]\nI_x = 3.0671\n";
  }
  const auto r = test::run_shell(kExe + " tune --config " + (d / "weak.toml").string() +
                                 " --budget 20 --no-certify --T 2 --figure-grid 9 --out " + (d / "out").string() + " 2>&1");
  BOOST_TEST(r.status == 1, r.output);
  BOOST_TEST(r.output.find("tune: no admissible gains for phi") != std::string::npos, r.output);
  BOOST_TEST(r.output.find("torque_authority") != std::string::npos, r.output);
  BOOST_TEST(test::slurp(d / "out" / "tune.md").find("No admissible gains") != std::string::npos);
  for (const std::string bad : {" --ts 0", " --ts -0.001", " --objective fastest", " --budget 0", " --figure-grid 1",
                                " --require spectral_radius=1.5", " --require gain_margin_low=0", " --require region=-1",
                                " --require gain_margin_low=1 --require gain_margin_high=1"}) {
    const auto b = test::run_shell(kExe + " tune" + bad + " --out " + (d / "bad").string() + " 2>&1");
    BOOST_TEST(b.status == 2, bad << ": " << b.output);
    if (bad.find("require") != std::string::npos) BOOST_TEST(b.output.find("requirements.") != std::string::npos, b.output);
  }
  const auto typo = test::run_shell(kExe + " tune --require dela_margin=0.5 --out " + (d / "bad").string() + " 2>&1");
  BOOST_TEST(typo.status == 2, typo.output);
  BOOST_TEST(typo.output.find("did you mean 'requirements.delay_margin'") != std::string::npos, typo.output);
  // A requirement no design meets: damping above 1 (a loop with no oscillating mode counts
  // zeta = 1, margins.hpp); exit 1 naming it.
  const auto hard = test::run_shell(kExe + " tune --require damping_ratio=2 --budget 400 --no-certify --figure-grid 3 --out " +
                                    (d / "hard").string() + " 2>&1");
  BOOST_TEST(hard.status == 1, hard.output);
  const std::size_t line = hard.output.find("no outer gains for x meet the requirements:");
  BOOST_TEST(line != std::string::npos, hard.output);
  BOOST_TEST(hard.output.find("requirements.damping_ratio held at none", line) != std::string::npos, hard.output);
}

// --max-ts against a bisection of the ZOH radius done here: the counted conditions of a
// tanh channel that depend on t_s are the radius of the design's ZOH loop and, for the
// Euler design, 0 < t_s lambda < 2 (the zoh design's surface mode is stable for every
// t_s lambda > 0, errata E28: not counted), so the answer is min(2 / lambda, the first t_s
// with rho >= 1) for the Euler design and that first t_s for the zoh design (z's beyond the
// 0.1 s searched), scanned on a 1e-6 s grid and bisected to 1e-10 s. Tolerance: the CLI's
// edges are within its documented 1e-7 s of the true edge (the JSON holds the double), the
// test's within 1e-10 s: 2e-7 s. The row "all" (the whole loop, the x/y cascade counted) ends
// at or before every channel's edge.
BOOST_AUTO_TEST_CASE(cli_max_ts_matches_a_radius_bisection) {
  const fs::path d = fresh_dir("maxts");
  const auto r = test::run_shell(kExe + " check-gains --gains paper84 --max-ts --json " + (d / "g.json").string() + " 2>&1");
  BOOST_TEST_REQUIRE((r.status == 0 || r.status == 1), r.output);
  const nlohmann::json j = nlohmann::json::parse(test::slurp(d / "g.json"))["max_ts"];
  const Gains g = Gains::paper84();
  for (const DesignModel dm : {DesignModel::euler, DesignModel::zoh}) {
    for (int c = 0; c < kChannelCount; ++c) {
      auto unstable = [&](double t) { return !(spectral_radius(zoh_closed_loop(g.k1[c], g.k2[c], g.lambda[c], t, dm)) < 1.0); };
      const double t_max = 0.1;  // the CLI's search range
      // (scanned a little beyond t_max: phi's zoh edge |k1 - t_s k2| = 1 is at t_max itself)
      double edge = dm == DesignModel::euler ? 2.0 / g.lambda[c] : t_max + 1e-5;
      for (double t = 1e-5; t < edge; t += 1e-6) {
        if (!unstable(t)) continue;
        double lo = t - 1e-6, hi = t;
        while (hi - lo > 1e-10) (unstable(0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
        edge = std::min(edge, lo);
        break;
      }
      const nlohmann::json& e = j[dm == DesignModel::euler ? "euler" : "zoh"][kChannelNames[c]];
      if (edge >= t_max) {
        BOOST_TEST(e["result"].get<std::string>() == "at_least_t_max", kChannelNames[c]);
        continue;
      }
      BOOST_TEST_REQUIRE(e["result"].get<std::string>() == "edge", kChannelNames[c]);
      BOOST_TEST(std::abs(e["largest_ts"].get<double>() - edge) <= 2e-7,
                 kChannelNames[c] << " " << e["largest_ts"].get<double>() << " vs " << edge);
    }
    const nlohmann::json& m = j[dm == DesignModel::euler ? "euler" : "zoh"];
    for (const char* ch : kChannelNames) {
      if (m[ch]["result"] == "edge") BOOST_TEST(m["all"]["largest_ts"].get<double>() <= m[ch]["largest_ts"].get<double>());
    }
  }
  // The zoh design's whole loop ends at the x/y cascade (19.5 ms), before its sliding loops.
  BOOST_TEST(j["zoh"]["all"]["first_failing"].get<std::string>().find("cascade_zoh_spectral_radius") != std::string::npos);
  BOOST_TEST(r.output.find("not a band or saturation guarantee") != std::string::npos, r.output);
}

// The tuned phi and theta loops keep the outer cascade stable under ZOH (outer_loop.hpp,
// errata E27): at 10 ms with the Euler design the search's band optimum without this
// condition made the x and y cascades grow (radius 1 + 7e-8); recomputed by check_gains.
BOOST_AUTO_TEST_CASE(tuned_inner_loops_keep_the_cascade_stable, *utf::label("end_to_end")) {
  Scenario s;
  s.sim.t_s = 0.01;
  const TuneResult r = tune(s, TuneOptions{TuneObjective::band, false, 400, 1});
  BOOST_TEST_REQUIRE(r.feasible);
  int seen = 0;
  for (const Condition& c : check_gains(r.tuned)) {
    if (c.id != "cascade_zoh_spectral_radius") continue;
    ++seen;
    BOOST_TEST(c.pass, c.channel << ": " << c.value);
  }
  BOOST_TEST(seen == 2);
}

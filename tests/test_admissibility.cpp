// check-gains against values computed by hand, crafted violations, and the spectral radii
// against a direct simulation of the closed loop.
#define BOOST_TEST_MODULE admissibility
#include <boost/test/unit_test.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <set>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

#include "vtolverify/analysis/linear/admissibility.hpp"
#include "vtolverify/analysis/linear/margins.hpp"
#include "vtolverify/analysis/measures/qsm.hpp"
#include "vtolverify/sim/simulator.hpp"

using namespace vtol;

namespace {

const Condition& find(const std::vector<Condition>& cs, const std::string& ch, const std::string& id) {
  for (const Condition& c : cs) {
    if (c.channel == ch && c.id == id) return c;
  }
  BOOST_FAIL("no condition " << ch << "." << id);
  return cs.front();
}

std::set<std::string> failing(const Scenario& s) {
  std::set<std::string> out;
  for (const Condition& c : check_gains(s)) {
    if (!c.pass) out.insert(c.channel + "." + c.id);
  }
  return out;
}

// What fails for the paper's gains at any of its sample times: Theorem 1's k_z1 < -1 as
// printed, and the cascade on the Euler model, which grows at every t_s above
// lambda_x2 / lambda_x1 = 0.1 ms (test_outer_loop.cpp).
const std::set<std::string> kBaseline = {"z.k1_theorem", "x.cascade_euler_spectral_radius",
                                         "y.cascade_euler_spectral_radius"};

std::set<std::string> with_baseline(std::set<std::string> extra) {
  extra.insert(kBaseline.begin(), kBaseline.end());
  return extra;
}

Scenario with_gains(const std::string& preset, double t_s) {
  Scenario s;
  apply_gain_preset(s, preset);
  s.sim.t_s = t_s;
  return s;
}

}  // namespace

// Hand values for gains (84), d = (0.1, 0.1, 0.12, 0.06):
//   z:   k2_ts_bound = (t_s * 1 + 1e-5) / t_s = 1 + 1e-5 / t_s; |1 - 50 t_s|; 50 t_s
//   phi: k2_ts_bound = 5 + 0.5 / t_s; |1 - 100 t_s|; Euler radius max(0.5 + 5 t_s, |1 - 100 t_s|)
//   theta: 90 t_s; psi: 95 t_s
BOOST_AUTO_TEST_CASE(paper84_at_the_four_sample_times_by_hand) {
  const double ts[4] = {0.001, 0.005, 0.01, 0.0125};
  const double z_ts_bound[4] = {1.01, 1.002, 1.001, 1.0008};
  const double phi_ts_bound[4] = {505.0, 105.0, 55.0, 45.0};
  const double phi_conv[4] = {0.9, 0.5, 0.0, 0.25};
  const double phi_euler_rho[4] = {0.9, 0.525, 0.55, 0.5625};
  const bool phi_monotone[4] = {true, true, true, false};    // 100 t_s = 0.1, 0.5, 1.0 (deadbeat), 1.25
  const bool theta_monotone[4] = {true, true, true, false}; // 90 t_s = ..., 0.9, 1.125
  const bool psi_monotone[4] = {true, true, true, false};   // 95 t_s = ..., 0.95, 1.1875
  for (int i = 0; i < 4; ++i) {
    const auto cs = check_gains(with_gains("paper84", ts[i]));
    // Relative 1e-12: each value is two or three roundings of numbers of order 1..500.
    auto close = [](double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(b)); };
    BOOST_TEST(close(find(cs, "z", "k2_ts_bound").value, z_ts_bound[i]));
    BOOST_TEST(close(*find(cs, "z", "k2_lower_bound").limit, 0.1 * 0.99999 / 1.00001));
    BOOST_TEST(close(find(cs, "phi", "k2_ts_bound").value, phi_ts_bound[i]));
    BOOST_TEST(close(*find(cs, "phi", "k2_lower_bound").limit, 0.1 * 0.5 / 1.5));
    BOOST_TEST(close(find(cs, "phi", "lambda_convergence").value, phi_conv[i]));
    BOOST_TEST(close(find(cs, "phi", "euler_spectral_radius").value, phi_euler_rho[i]));
    BOOST_TEST(close(find(cs, "z", "lambda_monotone").value, 50 * ts[i]));
    BOOST_TEST(find(cs, "phi", "lambda_monotone").pass == phi_monotone[i]);
    BOOST_TEST(find(cs, "theta", "lambda_monotone").pass == theta_monotone[i]);
    BOOST_TEST(find(cs, "psi", "lambda_monotone").pass == psi_monotone[i]);
    // Theorem 1's k_z1 < -1 fails for k_z1 = -1e-5; the proof's k_z1 < 1 holds (errata E10).
    BOOST_TEST(!find(cs, "z", "k1_theorem").pass);
    BOOST_TEST(find(cs, "z", "k1_proof").pass);
    BOOST_TEST(close(find(cs, "z", "hover_thrust").value, 29.43));
    BOOST_TEST(close(find(cs, "phi", "torque_authority").value, 3.0671 * 0.1));
  }
}

// Gains (86) are (84) halved (section IV); check the transcription and the hand values.
BOOST_AUTO_TEST_CASE(paper86_is_paper84_halved_and_by_hand) {
  const Gains a = Gains::paper84(), b = Gains::paper86();
  BOOST_TEST(b.lambda_x1 == a.lambda_x1 / 2);
  BOOST_TEST(b.lambda_x2 == a.lambda_x2 / 2);
  BOOST_TEST(b.lambda_y1 == a.lambda_y1 / 2);
  BOOST_TEST(b.lambda_y2 == a.lambda_y2 / 2);
  for (int c = 0; c < kChannelCount; ++c) {
    BOOST_TEST(b.k1[c] == a.k1[c] / 2);
    BOOST_TEST(b.k2[c] == a.k2[c] / 2);
    BOOST_TEST(b.lambda[c] == a.lambda[c] / 2);
  }
  const double ts[4] = {0.001, 0.005, 0.01, 0.0125};
  for (int i = 0; i < 4; ++i) {
    const auto cs = check_gains(with_gains("paper86", ts[i]));
    // phi: k1 = -0.25, k2 = 2.5, lambda = 50 -> k2_ts_bound = 2.5 + 0.25 / t_s, t_s lambda = 50 t_s
    BOOST_TEST(std::abs(find(cs, "phi", "k2_ts_bound").value - (2.5 + 0.25 / ts[i])) <= 1e-12 * 300);
    BOOST_TEST(find(cs, "phi", "lambda_monotone").pass);  // 50 t_s <= 0.625
    BOOST_TEST(std::abs(*find(cs, "phi", "k2_lower_bound").limit - 0.1 * 0.75 / 1.25) <= 1e-15);
    // Everything but Theorem 1's sign condition and the Euler cascade holds for (86) at the
    // paper's sample times.
    BOOST_TEST((failing(with_gains("paper86", ts[i])) == kBaseline));
  }
}

// Each crafted gain set breaks one condition on top of the baseline's failures (kBaseline);
// where a condition cannot break alone, the expected companions are derived
// in the comment.
BOOST_AUTO_TEST_CASE(crafted_violations_fail_exactly_the_expected_conditions) {
  struct Case {
    const char* what;
    void (*edit)(Scenario&);
    std::set<std::string> expected;
  };
  const Case cases[] = {
      // d (1 + k1)/(1 - k1) = 0.1 * 0.1 / 1.9 = 0.00526 > 0.004; (t_s k2 - k1)/t_s = 900.004
      {"k2 below (34)", [](Scenario& s) { s.controller.gains.k1[kChZ] = -0.9; s.controller.gains.k2[kChZ] = 0.004; },
       with_baseline({"z.k2_lower_bound", "z.k2_crossing"})},  // k2 = 0.004 < d too
      // lower bound 0.1 * 1.5 / 0.5 = 0.3 < 0.35; (0.00035 - 0.5)/0.001 = -499.65 < 0.1
      {"k2 t_s bound", [](Scenario& s) { s.controller.gains.k1[kChZ] = 0.5; s.controller.gains.k2[kChZ] = 0.35; },
       with_baseline({"z.k2_ts_bound"})},  // crossing: 0.35 > 0.1 * max(1, 3) = 0.3
      {"k1 = 0", [](Scenario& s) { s.controller.gains.k1[kChZ] = 0.0; }, with_baseline({"z.k1_nonzero"})},
      // (60): d (1 + k1)/(1 - k1) = 0.1 * 0.5 / 1.5 = 0.0333 > 0.03; (t_s k2 - k1)/t_s = 500.03
      {"k_phi2 below (60)", [](Scenario& s) { s.controller.gains.k2[kChPhi] = 0.03; },
       with_baseline({"phi.k2_lower_bound", "phi.k2_crossing"})},
      // (62): lower bound 0.06 * 1.5 / 0.5 = 0.18 < 0.2; (0.0002 - 0.5)/0.001 = -499.8 < 0.06
      {"(62) t_s bound", [](Scenario& s) { s.controller.gains.k1[kChPsi] = 0.5; s.controller.gains.k2[kChPsi] = 0.2; },
       with_baseline({"psi.k2_ts_bound"})},  // crossing: 0.2 > 0.06 * 3 = 0.18
      // k1 = 1: the lower bound is undefined and (t_s - 1)/t_s < d, so they fail with it;
      // c = 1 - t_s k2 = 0.999 keeps both spectral radii below 1; k2_crossing is undefined.
      {"k1 = 1", [](Scenario& s) { s.controller.gains.k1[kChZ] = 1.0; },
       with_baseline({"z.k1_proof", "z.k2_lower_bound", "z.k2_ts_bound", "z.k2_crossing"})},
      // Theorem 1 satisfied (k_z1 < -1) -> |c| = 1.501 > 1: both spectral radii fail, and
      // the tanh law's linear band is undefined.
      {"Theorem 1 honoured", [](Scenario& s) { s.controller.gains.k1[kChZ] = -1.5; },
       {"z.euler_spectral_radius", "z.zoh_spectral_radius", "z.tanh_linear_band", "x.cascade_euler_spectral_radius",
        "y.cascade_euler_spectral_radius"}},
      // t_s lambda = 1.2: |1 - 1.2| = 0.2 converges but alternates; the ZOH loop does not
      // converge (radius 2.0, see the next test for the mechanism), and the y cascade, which
      // contains the phi loop, with it.
      {"t_s lambda in (1, 2)", [](Scenario& s) { s.controller.gains.lambda[kChPhi] = 1200; },
       with_baseline({"phi.lambda_monotone", "phi.zoh_spectral_radius", "y.cascade_zoh_spectral_radius"})},
      // c = -0.995: stable on the Euler model, unstable under zero-order hold (so is the y cascade).
      {"Euler-only stability", [](Scenario& s) { s.controller.gains.k1[kChPhi] = -0.99; },
       with_baseline({"phi.zoh_spectral_radius", "y.cascade_zoh_spectral_radius"})},
      // lambda = 0: |1 - 0| = 1 and an eigenvalue 1 follow, so four fail together.
      {"lambda = 0", [](Scenario& s) { s.controller.gains.lambda[kChPsi] = 0.0; },
       with_baseline({"psi.lambda_positive", "psi.lambda_convergence", "psi.euler_spectral_radius", "psi.zoh_spectral_radius"})},
      // m (g + d_z) = 29.73 > 29.5 >= m g = 29.43
      {"thrust authority", [](Scenario& s) { s.controller.saturation.u_t_max = 29.5; },
       with_baseline({"z.disturbance_thrust"})},
      {"hover thrust", [](Scenario& s) { s.controller.saturation.u_t_max = 29.0; },
       with_baseline({"z.disturbance_thrust", "z.hover_thrust"})},
      // I_y d_theta = 0.368 > 0.35 > I_x d_phi = 0.307
      {"torque authority", [](Scenario& s) { s.controller.saturation.tau_max = 0.35; },
       with_baseline({"theta.torque_authority"})},
      // An outer gain of zero or below: the cascade's x (y) integrator no longer closes, an
      // eigenvalue at or beyond 1, so its radii fail on both models and its damping is <= 0.
      {"lambda_x1", [](Scenario& s) { s.controller.gains.lambda_x1 = 0.0; },
       with_baseline({"x.lambda_x1_positive", "x.cascade_zoh_spectral_radius", "x.cascade_damping_ratio"})},
      {"lambda_x2", [](Scenario& s) { s.controller.gains.lambda_x2 = -1e-4; },
       with_baseline({"x.lambda_x2_positive", "x.cascade_zoh_spectral_radius", "x.cascade_damping_ratio"})},
      {"lambda_y1", [](Scenario& s) { s.controller.gains.lambda_y1 = -1.0; },
       with_baseline({"y.lambda_y1_positive", "y.cascade_zoh_spectral_radius", "y.cascade_damping_ratio"})},
      {"lambda_y2", [](Scenario& s) { s.controller.gains.lambda_y2 = 0.0; },
       with_baseline({"y.lambda_y2_positive", "y.cascade_zoh_spectral_radius", "y.cascade_damping_ratio"})},
  };
  BOOST_TEST((failing(Scenario{}) == kBaseline));
  for (const Case& c : cases) {
    Scenario s;
    c.edit(s);
    const auto got = failing(s);
    std::string list;
    for (const auto& g : got) list += g + " ";
    BOOST_TEST((got == c.expected), c.what << ": failing = " << list);
  }
}

// The spectral radii against the controller itself: drive one channel from a small error
// (tanh S ~ S), no disturbance, no saturation, fixed reference, and identify the map
// x(k+1) = A x(k), x = (e, e_dot), from the first samples by least squares, on the Euler
// model and on the hybrid plant (CVODE). The cases include unstable loops (phi at 12.5 ms,
// radius 2.17) and a marginal one (theta at 5 ms, radius 1.000).
BOOST_AUTO_TEST_CASE(closed_loop_matrices_match_the_simulated_loop) {
  struct Case { int channel; int state; double t_s; };
  const Case cases[] = {{kChZ, kZ, 0.0125}, {kChPhi, kPhi, 0.0125}, {kChTheta, kTheta, 0.005}, {kChPsi, kPsi, 0.001}};
  for (const Case& c : cases) {
    for (PlantKind plant : {PlantKind::euler, PlantKind::hybrid}) {
      Scenario s;
      s.sim.t_s = c.t_s;
      s.sim.T = 8 * c.t_s;
      s.sim.plant = plant;
      s.controller.saturation.enabled = false;
      s.controller.gains.lambda_x1 = s.controller.gains.lambda_x2 = 0.0;  // phi_d = theta_d = 0
      s.controller.gains.lambda_y1 = s.controller.gains.lambda_y2 = 0.0;
      for (auto& ch : s.disturbance.ch) ch.kind = DistKind::none;
      for (auto& axis : s.mission.axes) axis.segments.clear();
      s.initial_state[c.state] = 1e-5;  // S(0) = lambda * 1e-5 <= 1e-3
      const Trajectory t = simulate(s);
      BOOST_TEST_REQUIRE(t.status == RunStatus::ok);
      Eigen::Matrix<double, 2, 5> X, Y;
      for (int k = 0; k < 5; ++k) {
        const StateVec& a = t.samples[static_cast<std::size_t>(k)].X;
        const StateVec& b = t.samples[static_cast<std::size_t>(k + 1)].X;
        X.col(k) << a[c.state], a[c.state + 6];
        Y.col(k) << b[c.state], b[c.state + 6];
      }
      const Eigen::Matrix2d XXt = X * X.transpose();
      const Eigen::Matrix2d A_sim = Y * X.transpose() * XXt.inverse();
      const Gains& G = s.controller.gains;
      const Eigen::Matrix2d A = plant == PlantKind::euler
                                    ? euler_closed_loop(G.k1[c.channel], G.k2[c.channel], G.lambda[c.channel], c.t_s)
                                    : zoh_closed_loop(G.k1[c.channel], G.k2[c.channel], G.lambda[c.channel], c.t_s);
      // Relative 1e-3 of the matrix norm: the loop is linear but for t_s k2 (tanh S - S),
      // of relative size t_s k2 S^2 / 3 < 1e-5 here (S grows at most 2.2^5 x from 0.01);
      // CVODE's 1e-12 tolerance on states >= 1e-6 adds < 1e-6.
      // Entrywise: relative 1e-5 of each entry (floor 1e-2 of the matrix norm for entries near
      // zero). What separates the identified map from the linear one is t_s k2 (tanh S - S)
      // ~ t_s k2 S^3 / 3, largest in the unstable phi loop at 12.5 ms where S grows ~48x in 5
      // samples from 1e-3, and CVODE's 1e-12 tolerance on states >= 1e-5. Measured worst:
      // 2.9e-6 (phi, hybrid); the next largest 1e-7. The Euler and ZOH matrices differ by
      // >= 5 % of an entry in every case, 5000x the bound, so the test tells them apart.
      const Eigen::Matrix2d other = plant == PlantKind::euler
                                        ? zoh_closed_loop(G.k1[c.channel], G.k2[c.channel], G.lambda[c.channel], c.t_s)
                                        : euler_closed_loop(G.k1[c.channel], G.k2[c.channel], G.lambda[c.channel], c.t_s);
      double worst = 0.0, separation = 0.0;
      for (int i = 0; i < 2; ++i) {
        for (int k = 0; k < 2; ++k) {
          const double scale = std::max(std::abs(A(i, k)), 1e-2 * A.norm());
          worst = std::max(worst, std::abs(A_sim(i, k) - A(i, k)) / scale);
          separation = std::max(separation, std::abs(other(i, k) - A(i, k)) / scale);
        }
      }
      BOOST_TEST_MESSAGE(kChannelNames[c.channel] << " " << to_string(plant) << ": " << worst << " separation " << separation);
      BOOST_TEST(worst <= 1e-5, kChannelNames[c.channel] << " " << to_string(plant) << ": relative entry error " << worst
                                                         << "\n" << A_sim << "\nvs\n" << A);
      BOOST_TEST(separation > 100 * 1e-5, "the test must tell Euler from ZOH");
      BOOST_TEST(std::abs(spectral_radius(A_sim) - spectral_radius(A)) <= 1e-3 * spectral_radius(A));
    }
  }
}

// admissible_ts: the edges of the admissible t_s intervals against closed forms.
// Euler model, gains (84): the surface dynamics need |1 - t_s lambda| < 1, i.e. t_s < 2 / lambda
// (20 ms for phi, 22.2 ms for theta, 21.05 ms for psi, 40 ms for z), and the reaching law
// |k1 - t_s k2| < 1 holds far beyond (t_s < 0.1 s); every other condition holds for all t_s.
// The edges are refined to 1e-9 s, so they must agree with 2 / lambda to 2e-9 (two bisection
// tolerances: the grid point and the edge may each round once).
BOOST_AUTO_TEST_CASE(admissible_ts_euler_edges_are_two_over_lambda) {
  Scenario s = with_gains("paper84", 0.001);
  const auto adm = admissible_ts(s, LoopModel::euler, 0.001, 0.03, 1e-4, 1e-9);
  BOOST_REQUIRE_EQUAL(adm.size(), 5u);
  const double lambda[4] = {50.0, 100.0, 90.0, 95.0};
  for (int c = 0; c < 4; ++c) {
    BOOST_TEST_CONTEXT("channel " << kChannelNames[c]) {
      BOOST_REQUIRE_EQUAL(adm[c].admissible.size(), 1u);
      BOOST_TEST(adm[c].admissible[0].lo == 0.001);
      const double edge = std::min(2.0 / lambda[c], 0.03);
      BOOST_TEST(std::abs(adm[c].admissible[0].hi - edge) < 2e-9);
    }
  }
  BOOST_TEST(adm[4].channel == "all");
  BOOST_REQUIRE_EQUAL(adm[4].admissible.size(), 1u);
  BOOST_TEST(std::abs(adm[4].admissible[0].hi - 0.02) < 2e-9);
  BOOST_TEST(adm[4].first_failing == "phi.lambda_convergence");
  BOOST_TEST(adm[0].first_failing.empty());  // z holds up to t_max
}

// The zoh design (errata E28) under ZOH: its loop's eigenvalues are kappa = k1 - t_s k2 and
// the surface mode (2 - t_s lambda) / (2 + t_s lambda), inside the unit disc for every
// t_s lambda > 0, so the Euler surface's |1 - t_s lambda| < 1 is shown, not counted, and each
// sliding channel's edge is |k1 - t_s k2| = 1: for (84) (k1 = -0.5) t_s = 0.5 / k2, i.e.
// 100 ms for phi (k2 = 5), 50 ms for theta (10), 71.43 ms for psi (7), and z (k1 = -1e-5,
// k2 = 1) holds to t_max. To 2e-9 as above. The whole loop's answer also counts the x/y
// cascade, which ends it first (at 19.5 ms on this grid; only its cause is checked here).
BOOST_AUTO_TEST_CASE(admissible_ts_of_the_zoh_design_are_the_reaching_laws) {
  Scenario s = with_gains("paper84", 0.001);
  s.controller.design_model = DesignModel::zoh;
  for (const Condition& c : check_gains(s)) {
    if (c.id != "lambda_convergence") continue;
    BOOST_TEST(!decides_admissibility(c, s.controller.type, LoopModel::zoh), c.channel);
    BOOST_TEST(decides_admissibility(c, s.controller.type, LoopModel::euler), c.channel);  // not stable there
  }
  Scenario e = with_gains("paper84", 0.001);
  for (const Condition& c : check_gains(e)) {
    if (c.id == "lambda_convergence") BOOST_TEST(decides_admissibility(c, e.controller.type, LoopModel::zoh), c.channel);
  }
  const auto adm = admissible_ts(s, LoopModel::zoh, 0.001, 0.12, 1e-4, 1e-9);
  BOOST_REQUIRE_EQUAL(adm.size(), 5u);
  const double edge[4] = {0.12, 0.1, 0.05, 0.5 / 7.0};
  for (int c = 0; c < 4; ++c) {
    BOOST_TEST_CONTEXT("channel " << kChannelNames[c]) {
      BOOST_REQUIRE_EQUAL(adm[c].admissible.size(), 1u);
      BOOST_TEST(std::abs(adm[c].admissible[0].hi - edge[c]) < 2e-9);
      if (c > 0) BOOST_TEST(adm[c].first_failing == std::string(kChannelNames[c]) + ".zoh_spectral_radius");
    }
  }
  const auto whole = admissible_ts(s, LoopModel::zoh, 0.001, 0.12, 1e-4, 1e-9, AdmissibilityScope::whole_loop);
  BOOST_REQUIRE_EQUAL(whole[4].admissible.size(), 1u);
  BOOST_TEST(whole[4].admissible[0].hi < 0.05);  // below every sliding channel's edge
  BOOST_TEST(whole[4].first_failing.find("cascade_zoh_spectral_radius") != std::string::npos, whole[4].first_failing);
}

// Under ZOH the edge is where the 2x2 loop leaves the unit disc. A second method: Jury's
// criterion for z^2 - tr z + det (stable iff |det| < 1 and |tr| < 1 + det), with tr and det of
// A_zoh written out from the derivation in admissibility.hpp, and the root found by plain
// bisection here. For (84) phi the radius passes 1 between 1 and 5 ms (1.031 at 5 ms).
BOOST_AUTO_TEST_CASE(admissible_ts_zoh_edge_matches_jury) {
  auto jury_stable = [](double k1, double k2, double lam, double t) {
    const double c = k1 - t * k2;
    const double a11 = 1.0 + t * lam * (c - 1.0) / 2.0, a12 = t * (1.0 + c - t * lam) / 2.0;
    const double a21 = lam * (c - 1.0), a22 = c - t * lam;
    const double tr = a11 + a22, det = a11 * a22 - a12 * a21;
    return std::abs(det) < 1.0 && std::abs(tr) < 1.0 + det;
  };
  Scenario s = with_gains("paper84", 0.001);
  const auto adm = admissible_ts(s, LoopModel::zoh, 0.001, 0.0125, 1e-5, 1e-10);
  const Gains G = Gains::paper84();
  for (int c = 1; c < 4; ++c) {
    double lo = 0.001, hi = 0.0125;  // stable at 1 ms, unstable at 12.5 ms
    BOOST_REQUIRE(jury_stable(G.k1[c], G.k2[c], G.lambda[c], lo));
    BOOST_REQUIRE(!jury_stable(G.k1[c], G.k2[c], G.lambda[c], hi));
    while (hi - lo > 1e-12) {
      const double mid = 0.5 * (lo + hi);
      (jury_stable(G.k1[c], G.k2[c], G.lambda[c], mid) ? lo : hi) = mid;
    }
    BOOST_TEST_CONTEXT("channel " << kChannelNames[c] << ", Jury edge " << lo) {
      BOOST_REQUIRE_EQUAL(adm[c].admissible.size(), 1u);
      // 1e-10 bisection tolerance plus the eigenvalue solver's rounding near modulus 1.
      BOOST_TEST(std::abs(adm[c].admissible[0].hi - lo) < 1e-9);
      BOOST_TEST(adm[c].first_failing == std::string(kChannelNames[c]) + ".zoh_spectral_radius");
    }
  }
  // Every interval is sound: at its upper end every deciding condition holds, and just
  // beyond it (two tolerances) one fails.
  for (int c = 1; c < 4; ++c) {
    const double hi = adm[c].admissible[0].hi;
    auto holds_at = [&](double t) {
      Scenario at = s;
      at.sim.t_s = t;
      for (const Condition& k : check_gains(at)) {
        if (k.channel == kChannelNames[c] && !k.pass && decides_admissibility(k, at.controller.type, LoopModel::zoh)) return false;
      }
      return true;
    };
    BOOST_TEST(holds_at(hi), kChannelNames[c] << " at its edge " << hi);
    BOOST_TEST(!holds_at(hi + 2e-10), kChannelNames[c] << " beyond its edge " << hi);
  }
  // z stays admissible under ZOH over the whole range (0.590 at 12.5 ms).
  BOOST_REQUIRE_EQUAL(adm[0].admissible.size(), 1u);
  BOOST_TEST(adm[0].admissible[0].hi == 0.0125);
}

// What does not decide admissibility: Theorem 1's k_z1 < -1 as printed, t_s lambda <= 1, the
// other model's radius, and switching authority for the tanh law (it counts for sgn).
BOOST_AUTO_TEST_CASE(decides_admissibility_by_role) {
  Condition c;
  c.channel = "z";
  c.id = "k1_theorem";
  BOOST_TEST(!decides_admissibility(c, ControllerType::dtqsmc, LoopModel::zoh));
  c.channel = "phi";  // Theorem 2's k1 < 1 counts
  BOOST_TEST(decides_admissibility(c, ControllerType::dtqsmc, LoopModel::zoh));
  c.id = "lambda_monotone";
  BOOST_TEST(!decides_admissibility(c, ControllerType::dtqsmc, LoopModel::euler));
  c.id = "euler_spectral_radius";
  BOOST_TEST(decides_admissibility(c, ControllerType::dtqsmc, LoopModel::euler));
  BOOST_TEST(!decides_admissibility(c, ControllerType::dtqsmc, LoopModel::zoh));
  c.id = "switching_authority";
  c.laws = condition_laws(c.id);
  BOOST_TEST(c.laws == "sgn");
  BOOST_TEST(!decides_admissibility(c, ControllerType::dtqsmc, LoopModel::zoh));
  BOOST_TEST(decides_admissibility(c, ControllerType::dtsmc, LoopModel::zoh));
  // With the sgn law, (84)'s phi and theta lack switching authority at every t_s: nothing admissible.
  Scenario s = with_gains("paper84", 0.001);
  s.controller.type = ControllerType::dtsmc;
  const auto adm = admissible_ts(s, LoopModel::euler, 0.001, 0.0125, 1e-4, 1e-9);
  BOOST_TEST(adm[1].admissible.empty());
  BOOST_TEST(adm[1].first_failing == "phi.switching_authority");
  BOOST_TEST(adm[0].admissible.size() == 1u);  // z: m k_z2 within the thrust margin
}

// The whole-loop scope: the cascade counts for "all" only. On the Euler model it grows at
// every t_s for (84) and (86), so nothing is admissible for the whole loop; under ZOH the
// cascade decays wherever the four sliding loops are stable, so "all" is unchanged (phi's
// edge, 4.76 ms for (84), 14.3 ms for (86)). Per channel nothing changes.
BOOST_AUTO_TEST_CASE(whole_loop_scope_counts_the_cascade_for_all_only) {
  for (const char* g : {"paper84", "paper86"}) {
    BOOST_TEST_CONTEXT(g) {
      const Scenario s = with_gains(g, 0.001);
      for (LoopModel m : {LoopModel::euler, LoopModel::zoh}) {
        const auto a = admissible_ts(s, m, 0.001, 0.03, 1e-4, 1e-9, AdmissibilityScope::sliding_loops);
        const auto b = admissible_ts(s, m, 0.001, 0.03, 1e-4, 1e-9, AdmissibilityScope::whole_loop);
        for (int c = 0; c < kChannelCount; ++c) {
          BOOST_REQUIRE_EQUAL(a[c].admissible.size(), b[c].admissible.size());
          for (std::size_t i = 0; i < a[c].admissible.size(); ++i) BOOST_TEST(a[c].admissible[i].hi == b[c].admissible[i].hi);
        }
        if (m == LoopModel::euler) {
          BOOST_TEST(!a[4].admissible.empty());
          BOOST_TEST(b[4].admissible.empty());
          BOOST_TEST(b[4].first_failing == "x.cascade_euler_spectral_radius");
        } else {
          BOOST_REQUIRE_EQUAL(b[4].admissible.size(), 1u);
          BOOST_TEST(b[4].admissible[0].hi == a[4].admissible[0].hi);
          BOOST_TEST(b[4].first_failing == "phi.zoh_spectral_radius");
        }
      }
    }
  }
  // The scope decides only the cascade's radii, and only for the chosen model.
  Condition c;
  c.channel = "x";
  c.id = "cascade_zoh_spectral_radius";
  c.laws = condition_laws(c.id);
  BOOST_TEST(!decides_admissibility(c, ControllerType::dtqsmc, LoopModel::zoh));
  BOOST_TEST(decides_admissibility(c, ControllerType::dtqsmc, LoopModel::zoh, AdmissibilityScope::whole_loop));
  BOOST_TEST(!decides_admissibility(c, ControllerType::dtqsmc, LoopModel::euler, AdmissibilityScope::whole_loop));
  BOOST_TEST(!decides_admissibility(c, ControllerType::dtsmc, LoopModel::zoh, AdmissibilityScope::whole_loop));
}

// Errata E23: k_phi2 = 0.05 lies in (d/3, d) for d_phi = 0.1 (delta_phi = 0.1 sin t in the
// paper's disturbance model: sup |0.1 sin t| = 0.1), k_phi1 = -0.5. (60)'s first
// inequality asks k2 > 0.1 * 0.5 / 1.5 = 0.0333, the second 0.05 + 0.5 / 0.001 = 500.05 >
// 0.1: both pass, and so does every other phi condition, while the crossing needs k2 > 0.1.
BOOST_AUTO_TEST_CASE(k2_between_d_over_3_and_d_passes_60_but_not_the_crossing) {
  for (ControllerType law : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
    Scenario s;
    s.controller.type = law;
    set_gain(s, "k_phi2", 0.05);
    const auto cs = check_gains(s);
    BOOST_TEST(s.disturbance.bounds()[kChPhi] == 0.1);
    const Condition& k = find(cs, "phi", "k2_crossing");
    BOOST_TEST(!k.pass);
    BOOST_TEST(*k.limit == 0.1);  // d * max(1, 1/3)
    BOOST_TEST(k.laws == "sgn");
    BOOST_TEST(k.reference.find("E23") != std::string::npos);
    std::set<std::string> phi_failing;
    for (const Condition& c : cs) {
      if (c.channel == "phi" && !c.pass) phi_failing.insert(c.id);
    }
    BOOST_TEST((phi_failing == std::set<std::string>{"k2_crossing"}));
    BOOST_TEST(std::abs(*find(cs, "phi", "k2_lower_bound").limit - 0.1 / 3.0) < 1e-15);
    // Bears on sgn only: decides for DTSMC, not for DTQSMC.
    BOOST_TEST(decides_admissibility(k, ControllerType::dtsmc, LoopModel::zoh));
    BOOST_TEST(!decides_admissibility(k, ControllerType::dtqsmc, LoopModel::zoh));
  }
  // k1 >= 0: the limit is (34)'s d (1 + k1) / (1 - k1) = 0.1 * 1.5 / 0.5 = 0.3 for k1 = 0.5.
  Scenario s;
  set_gain(s, "k_phi1", 0.5);
  const auto cs = check_gains(s);
  BOOST_TEST(std::abs(*find(cs, "phi", "k2_crossing").limit - 0.3) < 1e-15);
}

// The crossing on the Euler model with the sgn law and a constant delta_phi = +d = 0.1: the
// reaching law is exact there, S(k+1) = k1 S - t_s k2 sgn S + t_s d (outer loop off, so
// phi_d = 0 and the feed-forward vanishes). From S -> 0+ (here S(0) = 1e-5 rad/s):
//   k2 < d: S(1) = k1 S(0) + t_s (d - k2) > 0 and S converges to the positive fixed point
//           S* = t_s (d - k2) / (1 - k1) without ever crossing (|S - S*| shrinks by |k1|
//           from below S*);
//   k2 > d: no positive fixed point; S settles on the 2-cycle
//           S+ = t_s ((1 - k1) k2 + (1 + k1) d) / (1 - k1^2),  S- = k1 S+ - t_s (k2 - d),
//           crossing every sample.
// With k1 < 0 the same 2-cycle also exists for k2 < d when S+ > t_s (d - k2) / |k1|
// (here 1.667e-4 > 1e-4): a start far out (S(0) = -0.01) lands on it. k2 > d removes the
// one-signed fixed point; it is k1 < 0 that makes S alternate.
BOOST_AUTO_TEST_CASE(sgn_law_crosses_only_when_k2_exceeds_d) {
  const double d = 0.1, k1 = -0.5, t_s = 0.001;
  auto run = [&](double k2, double phi0) {
    Scenario s;
    s.sim.plant = PlantKind::euler;
    s.sim.T = 0.2;
    s.controller.type = ControllerType::dtsmc;
    s.controller.saturation.enabled = false;
    s.controller.gains.lambda_y1 = s.controller.gains.lambda_y2 = 0.0;
    s.controller.gains.lambda_x1 = s.controller.gains.lambda_x2 = 0.0;
    s.controller.gains.k2[kChPhi] = k2;
    for (auto& ch : s.disturbance.ch) ch = ChannelDisturbance{};
    s.disturbance.ch[kChPhi].kind = DistKind::constant;
    s.disturbance.ch[kChPhi].amplitude = d;
    for (auto& axis : s.mission.axes) axis.segments.clear();
    s.initial_state[kPhi] = phi0;  // S(0) = lambda_phi phi0 = 100 phi0
    const Trajectory t = simulate(s);
    BOOST_REQUIRE(t.status == RunStatus::ok);
    std::vector<double> S;
    for (const Sample& k : t.samples) S.push_back(k.ctrl.S[kChPhi]);
    return S;
  };
  auto crossings = [](const std::vector<double>& S) {
    long n = 0;
    for (std::size_t k = 0; k + 1 < S.size(); ++k) n += S[k] * S[k + 1] < 0.0;
    return n;
  };
  // The values are reached to round-off (|k1|^100 ~ 1e-30 after 100 of the 200 samples);
  // 1e-9 relative is far above the rounding of a few hundred steps of size 1e-4.
  auto cycle_ok = [&](const std::vector<double>& S, double k2) {
    const double S_plus = t_s * ((1.0 - k1) * k2 + (1.0 + k1) * d) / (1.0 - k1 * k1);
    const double S_minus = k1 * S_plus - t_s * (k2 - d);
    const double a = S[S.size() - 1], b = S[S.size() - 2];
    return std::abs(std::max(a, b) - S_plus) < 1e-9 * S_plus && std::abs(std::min(a, b) - S_minus) < 1e-9 * std::abs(S_minus);
  };
  const std::vector<double> below = run(0.05, 1e-7), above = run(0.15, 1e-7);
  BOOST_TEST(crossings(below) == 0);
  for (double v : below) BOOST_TEST_REQUIRE(v > 0.0);
  BOOST_TEST(std::abs(below.back() - t_s * (d - 0.05) / (1.0 - k1)) < 1e-9 * 3.3e-5);
  const std::vector<double> tail(above.begin() + 100, above.end());
  BOOST_TEST(crossings(tail) == static_cast<long>(tail.size() - 1));
  BOOST_TEST(cycle_ok(above, 0.15));
  // k2 < d from far out: the crossing 2-cycle S+ = 1.667e-4, S- = -3.333e-5.
  const std::vector<double> far = run(0.05, -1e-4);
  BOOST_TEST(cycle_ok(far, 0.05));
  BOOST_TEST(std::abs(far.back() * far[far.size() - 2] + 1.6667e-4 * 3.3333e-5) < 1e-12);
}

// Errata E24: near the band tanh S ~ S, so the tanh law's band is the linear fixed point
// t_s d / (1 - |c|): for (84) phi at 1 ms, c = -0.5 - 0.001 * 5 = -0.505 and
// b = 1e-4 / 0.495 = 2.0202e-4 rad/s. It grows with k2 (k1 < 0): k_phi2 = 50 gives
// c = -0.55, b = 1e-4 / 0.45. The nonlinear map's band (qsm_band, iterated) agrees to
// tanh's cubic term, relative b^2 / 3 ~ 1e-8; allowed 1e-6.
BOOST_AUTO_TEST_CASE(tanh_linear_band_by_hand_and_against_qsm) {
  Scenario s;
  const auto cs = check_gains(s);
  const Condition& b = find(cs, "phi", "tanh_linear_band");
  BOOST_TEST(std::abs(b.value - 1e-4 / 0.495) < 1e-15);
  BOOST_TEST(b.laws == "tanh");
  BOOST_TEST(b.informational);
  BOOST_TEST(b.pass);
  const double q = *qsm_band(ControllerType::dtqsmc, -0.5, 5.0, 0.001, 0.1);
  BOOST_TEST(std::abs(q - b.value) < 1e-6 * b.value);
  set_gain(s, "k_phi2", 50.0);
  const auto cs2 = check_gains(s);
  const Condition& b2 = find(cs2, "phi", "tanh_linear_band");
  BOOST_TEST(std::abs(b2.value - 1e-4 / 0.45) < 1e-15);
  BOOST_TEST(b2.value > b.value);
  BOOST_TEST(!decides_admissibility(b2, ControllerType::dtqsmc, LoopModel::zoh));
}

// Errata E22: one sgn flip steps the torque by 2 I k2. (84) phi: 2 * 3.0671 * 5 = 30.671 N m
// against 2 tau_max = 4 N m; psi: 2 I_z k2 with I_z = 0.00075474 / 0.06 (torque_authority
// I_z d_psi = 7.5474e-4 N m above) and k2 = 7. z: 2 m k_z2 = 6 N within
// 2 min(60 - 29.43, 29.43 + 60) = 61.14 N.
BOOST_AUTO_TEST_CASE(switching_authority_is_the_two_sided_step) {
  Scenario s;
  s.controller.type = ControllerType::dtsmc;
  const auto cs = check_gains(s);
  const Condition& phi = find(cs, "phi", "switching_authority");
  BOOST_TEST(std::abs(phi.value - 30.671) < 1e-12);
  BOOST_TEST(*phi.limit == 4.0);
  BOOST_TEST(!phi.pass);
  BOOST_TEST(phi.note.find("2 I k2") != std::string::npos);
  const Condition& psi = find(cs, "psi", "switching_authority");
  BOOST_TEST(std::abs(psi.value - 2.0 * 7.0 * 0.00075474 / 0.06) < 1e-12);
  const Condition& z = find(cs, "z", "switching_authority");
  BOOST_TEST(std::abs(z.value - 6.0) < 1e-12);
  BOOST_TEST(std::abs(*z.limit - 61.14) < 1e-12);
  // At I k2 = tau_max exactly the step 2 I k2 fills the range: <= holds.
  set_gain(s, "k_phi2", 2.0 / 3.0671);
  const auto cs_edge = check_gains(s);
  const Condition& edge = find(cs_edge, "phi", "switching_authority");
  BOOST_TEST(std::abs(edge.value - 4.0) < 1e-12);
}

// (84) theta at 5 ms under ZOH: p(-1) = 2 (1 + c - t_s lambda) with c = -0.5 - 0.05 and
// t_s lambda = 0.45 is exactly 0, so |lambda| = 1 analytically; check-gains says rounding
// decides. det(A + I) = p(-1) (p(z) = det(z I - A), so p(-1) = det(A + I) for a 2x2).
// At 1 ms the radius is 0.914 and no such note appears.
BOOST_AUTO_TEST_CASE(theta_at_5_ms_under_zoh_is_marginal) {
  const Eigen::Matrix2d A = zoh_closed_loop(-0.5, 10.0, 90.0, 0.005);
  const double c = -0.5 - 0.005 * 10.0;
  BOOST_TEST(std::abs(2.0 * (1.0 + c - 0.005 * 90.0)) < 1e-15);
  BOOST_TEST(std::abs((A + Eigen::Matrix2d::Identity()).determinant()) < 1e-14);
  const auto c5 = check_gains(with_gains("paper84", 0.005)), c1 = check_gains(with_gains("paper84", 0.001));
  const Condition& r = find(c5, "theta", "zoh_spectral_radius");
  BOOST_TEST(std::abs(r.value - 1.0) <= kMarginalRadius);
  BOOST_TEST(r.note.find("marginal: |lambda| = 1 within rounding") != std::string::npos, r.note);
  const Condition& r1 = find(c1, "theta", "zoh_spectral_radius");
  BOOST_TEST(r1.note.find("marginal") == std::string::npos);
}

// Every condition names its laws, and decides_admissibility follows them: the sgn-only ones
// never decide for tanh, the tanh-only ones never for sgn.
BOOST_AUTO_TEST_CASE(every_condition_names_its_laws) {
  for (ControllerType law : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
    Scenario s;
    s.controller.type = law;
    for (const Condition& c : check_gains(s)) {
      BOOST_TEST((c.laws == "sgn" || c.laws == "tanh" || c.laws == "both"), c.id);
      BOOST_TEST(c.laws == condition_laws(c.id));
      if (!bears_on(c.laws, law)) {
        for (LoopModel m : {LoopModel::euler, LoopModel::zoh}) BOOST_TEST(!decides_admissibility(c, law, m), c.id);
      }
    }
  }
  BOOST_TEST(condition_laws("k2_lower_bound") == "sgn");
  BOOST_TEST(condition_laws("k2_ts_bound") == "sgn");
  BOOST_TEST(condition_laws("k2_crossing") == "sgn");
  BOOST_TEST(condition_laws("zoh_spectral_radius") == "tanh");
  BOOST_TEST(condition_laws("cascade_euler_spectral_radius") == "tanh");
  BOOST_TEST(condition_laws("lambda_convergence") == "both");
}

// The loop as flown with a computation delay and a backward-difference velocity error,
// against the simulated loop: phi on the hybrid plant (CVODE), outer loop off, delay 0.5 t_s,
// e_dot read as (e - e(k-1)) / t_s. The state (phi, phi_dot, tau(k-1) / I_x, phi(k-1)) is
// read from the log (the previous input is what the actuators hold for the first half of
// the interval) and the map identified by least squares from samples 1..9 (sample 0 has
// no previous error). Without delay and backward difference the map is zoh_closed_loop.
BOOST_AUTO_TEST_CASE(flown_zoh_loop_matches_the_simulated_loop) {
  const Gains G = Gains::paper84();
  const double t_s = 0.002;
  const Eigen::MatrixXd plain = zoh_closed_loop_flown(G.k1[kChPhi], G.k2[kChPhi], G.lambda[kChPhi], t_s, 0.0, false);
  const Eigen::Matrix2d ref = zoh_closed_loop(G.k1[kChPhi], G.k2[kChPhi], G.lambda[kChPhi], t_s);
  BOOST_TEST((plain - Eigen::MatrixXd(ref)).norm() < 1e-14 * ref.norm());
  Scenario s;
  s.sim.t_s = t_s;
  s.sim.T = 12 * t_s;
  s.timing.delay = 0.5;
  s.controller.velocity_error = VelocityError::backward_difference;
  s.controller.saturation.enabled = false;
  s.controller.gains.lambda_x1 = s.controller.gains.lambda_x2 = 0.0;
  s.controller.gains.lambda_y1 = s.controller.gains.lambda_y2 = 0.0;
  for (auto& ch : s.disturbance.ch) ch.kind = DistKind::none;
  for (auto& axis : s.mission.axes) axis.segments.clear();
  s.initial_state[kPhi] = 1e-5;
  s.initial_state[kPhiDot] = -3e-4;  // a second direction, so the four states are excited
  const Trajectory t = simulate(s);
  BOOST_REQUIRE(t.status == RunStatus::ok);
  auto state = [&](std::size_t k) {
    Eigen::Vector4d v;
    const Sample& a = t.samples[k];
    v << a.X[kPhi], a.X[kPhiDot], t.samples[k - 1].ctrl.u_applied[kTauPhi] / s.plant.I_x, t.samples[k - 1].X[kPhi];
    return v;
  };
  Eigen::Matrix<double, 4, 9> X, Y;
  for (int k = 0; k < 9; ++k) {
    X.col(k) = state(static_cast<std::size_t>(k + 1));
    Y.col(k) = state(static_cast<std::size_t>(k + 2));
  }
  const Eigen::Matrix4d A_sim = Y * X.transpose() * (X * X.transpose()).inverse();
  const Eigen::MatrixXd A = zoh_closed_loop_flown(G.k1[kChPhi], G.k2[kChPhi], G.lambda[kChPhi], t_s, 0.5, true);
  BOOST_REQUIRE_EQUAL(A.rows(), 4);
  // Relative to the matrix norm: measured 5.4e-7 (tanh S - S ~ S^3 / 3 with S <= 1e-2,
  // CVODE's 1e-12 on states >= 1e-7); allowed 5e-6. The norm is that of the input row
  // (~7e5), so the held input's column, which the delay creates, is checked on its own:
  // entrywise within 1e-6 (measured <= 3.6e-7, in the input row's zero), against entries
  // D^2 / 2 + D r = 1.5e-6 and D = 1e-3 in the kinematic rows. (The e and e(k-1) columns are
  // nearly collinear along one trajectory, so their entries are identified less sharply.)
  const double err = (A_sim - A).norm() / A.norm();
  BOOST_TEST(err < 5e-6, A_sim << "\nvs\n" << A);
  for (int i = 0; i < 4; ++i) BOOST_TEST(std::abs(A_sim(i, 2) - A(i, 2)) < 1e-6, "row " << i);
  BOOST_TEST(A(1, 2) == 0.001);
  // And it differs from the loop without delay and backward difference by far more.
  BOOST_TEST(std::abs(spectral_radius(A) - spectral_radius(ref)) > 1e-2);
}

// The open loop discretised: the double integrator's ZOH map in closed form,
// A = [[1, t], [0, 1]], B = [t^2 / 2, t] (integrate e_dot' = w, e' = e_dot over a sample with
// w held), and one Euler step, B = [0, t]. The entries are sums of at most three terms of
// order 1..t, so 4 rounding units of 1 (1e-15) bound the difference.
BOOST_AUTO_TEST_CASE(double_integrator_discretised_in_closed_form) {
  for (double t : {0.001, 0.005, 0.0125, 0.3}) {
    BOOST_TEST_CONTEXT("t_s = " << t) {
      const DiscretePlant z = discretise_double_integrator(t, LoopModel::zoh);
      const DiscretePlant e = discretise_double_integrator(t, LoopModel::euler);
      Eigen::Matrix2d A;
      A << 1.0, t, 0.0, 1.0;
      BOOST_TEST((z.A - A).cwiseAbs().maxCoeff() <= 1e-15);
      BOOST_TEST((e.A - A).cwiseAbs().maxCoeff() <= 1e-15);
      BOOST_TEST(std::abs(z.B(0) - t * t / 2.0) <= 1e-15);
      BOOST_TEST(std::abs(z.B(1) - t) <= 1e-15);
      BOOST_TEST(e.B(0) == 0.0);
      BOOST_TEST(std::abs(e.B(1) - t) <= 1e-15);
    }
  }
}

// The closed loops of the derivation (written out entry by entry) against A + B K built from
// the discretised plant and the feedback row: (84)'s four channels at 5 ms, both designs.
// Entries of A + B K are O(1) with K ~ lambda / t_s (1e4) times B ~ t_s^2: 1e-12 covers the
// rounding of the products.
BOOST_AUTO_TEST_CASE(closed_loops_are_plant_plus_feedback) {
  const Gains G = Gains::paper84();
  const double t = 0.005;
  for (DesignModel dm : {DesignModel::euler, DesignModel::zoh}) {
    for (int c = 0; c < kChannelCount; ++c) {
      BOOST_TEST_CONTEXT(to_string(dm) << " " << kChannelNames[c]) {
        const Eigen::RowVector2d K = sliding_feedback(G.k1[c], G.k2[c], G.lambda[c], t, dm);
        for (LoopModel m : {LoopModel::euler, LoopModel::zoh}) {
          const DiscretePlant p = discretise_double_integrator(t, m);
          const Eigen::Matrix2d composed = p.A + p.B * K;
          const Eigen::Matrix2d direct = m == LoopModel::euler ? euler_closed_loop(G.k1[c], G.k2[c], G.lambda[c], t, dm)
                                                               : zoh_closed_loop(G.k1[c], G.k2[c], G.lambda[c], t, dm);
          BOOST_TEST((composed - direct).cwiseAbs().maxCoeff() <= 1e-12);
        }
      }
    }
  }
  // K by hand for phi, Euler design: c = -0.5 - 0.005 * 5 = -0.525;
  // K = [100 (-1.525), -1.525 - 0.5] / 0.005 = [-30500, -405].
  const Eigen::RowVector2d K = sliding_feedback(-0.5, 5.0, 100.0, t);
  BOOST_TEST(std::abs(K(0) + 30500.0) <= 1e-9);
  BOOST_TEST(std::abs(K(1) + 405.0) <= 1e-9);
}

// The k_z1 reading (errata E10): the proof's k_z1 < 1 counts by default, Theorem 1's
// k_z1 < -1 only when asked; never both. The printed condition and its erratum travel with
// the evaluated one.
BOOST_AUTO_TEST_CASE(k1_reading_selects_one_sign_condition) {
  const auto cs = check_gains(with_gains("paper84", 0.001));
  const Condition& th = find(cs, "z", "k1_theorem");
  const Condition& pr = find(cs, "z", "k1_proof");
  for (LoopModel m : {LoopModel::euler, LoopModel::zoh}) {
    BOOST_TEST(!decides_admissibility(th, ControllerType::dtqsmc, m));
    BOOST_TEST(decides_admissibility(pr, ControllerType::dtqsmc, m));
    BOOST_TEST(decides_admissibility(th, ControllerType::dtqsmc, m, AdmissibilityScope::sliding_loops, K1Reading::theorem));
    BOOST_TEST(!decides_admissibility(pr, ControllerType::dtqsmc, m, AdmissibilityScope::sliding_loops, K1Reading::theorem));
  }
  BOOST_TEST(!th.pass);  // k_z1 = -1e-5 is not < -1
  BOOST_TEST(pr.pass);
  BOOST_TEST(pr.printed == "k_z1 < -1 (Theorem 1)");
  BOOST_TEST(pr.erratum == "E10");
  BOOST_TEST(th.printed.empty());  // evaluated as printed
  BOOST_TEST(find(cs, "phi", "k1_theorem").printed.empty());
  BOOST_TEST(find(cs, "phi", "k2_crossing").erratum == "E23");
  BOOST_TEST(find(cs, "phi", "zoh_spectral_radius").erratum == "E21");
  const auto j = to_json(pr);
  BOOST_TEST(j["printed"] == "k_z1 < -1 (Theorem 1)");
  BOOST_TEST(j["erratum"] == "E10");
  BOOST_TEST(to_json(th)["erratum"].is_null());
  // What check-gains and a campaign count: the ZOH model's radius and cascade, not Euler's.
  BOOST_TEST(counted_by_check_gains(find(cs, "phi", "zoh_spectral_radius"), ControllerType::dtqsmc));
  BOOST_TEST(!counted_by_check_gains(find(cs, "phi", "euler_spectral_radius"), ControllerType::dtqsmc));
  BOOST_TEST(counted_by_check_gains(find(cs, "x", "cascade_zoh_spectral_radius"), ControllerType::dtqsmc));
  BOOST_TEST(!counted_by_check_gains(find(cs, "x", "cascade_euler_spectral_radius"), ControllerType::dtqsmc));
}

// A radius below 1 by less than kMarginalRadius has no margin: it fails (the rule check-gains,
// F5, tune and assess share), where plain rho < 1 would pass it. theta of (84) at 5 ms with
// k2 moved so that 1 + c - t_s lambda = 1e-13: the eigenvalue near -1 moves by about that.
BOOST_AUTO_TEST_CASE(a_radius_within_rounding_of_one_fails) {
  Scenario s = with_gains("paper84", 0.005);
  const double t_s = 0.005, lam = 90.0, k1 = -0.5;
  s.controller.gains.k2[kChTheta] = (1.0 + k1 - t_s * lam - 1e-13) / t_s;
  const std::vector<Condition> conds = check_gains(s);
  const Condition& r = find(conds, "theta", "zoh_spectral_radius");
  BOOST_REQUIRE(r.value < 1.0);
  BOOST_REQUIRE(r.value > 1.0 - kMarginalRadius);
  BOOST_TEST(!r.pass);
  BOOST_TEST(r.note.find("counted as failing") != std::string::npos, r.note);
  BOOST_TEST(!(perturbed_radius(s, kLoopTheta, {}) < stable_radius()));  // margins.hpp: the same rule
}

// The actuator-gain margins of a channel loop against Jury's conditions solved in closed form.
// With no delay the loop is A(kappa) = A0 + kappa N (margins.hpp), A0 = [[1, t_s], [0, 1]],
// so tr A = 2 + kappa tr N and det A = 1 + kappa (N11 + N22 - t_s N21) + kappa^2 det N, and the
// 2x2 is stable iff |det| < 1 and |tr| < 1 + det: each edge is a root of a polynomial of
// degree <= 2 in kappa. The margins are the nearest roots below and above 1; loop_margins
// finds them on its grid and bisects to 1e-6 relative, so they agree to 2e-6.
BOOST_AUTO_TEST_CASE(gain_margins_are_the_jury_edges) {
  for (const char* g : {"paper84", "paper86"}) {
    for (double t_s : {0.001, 0.005, 0.01}) {
      Scenario s = with_gains(g, t_s);
      s.controller.design_model = DesignModel::zoh;
      for (int c = 0; c < kChannelCount; ++c) {
        const Gains& G = s.controller.gains;
        const double gam = 1.0 / (1.0 + G.lambda[c] * t_s / 2.0), cc = G.k1[c] - t_s * G.k2[c];
        const double we = gam * G.lambda[c] * (cc - 1.0) / t_s, wd = gam * (cc - 1.0 - t_s * G.lambda[c]) / t_s;
        const double n11 = t_s * t_s / 2.0 * we, n12 = t_s * t_s / 2.0 * wd, n21 = t_s * we, n22 = t_s * wd;
        // N = [t_s / 2, 1]^T t_s [w_e, w_edot] has rank one: det N = 0 exactly (in floating point
        // n11 n22 - n12 n21 is a rounding residue, which would turn each linear edge into a spurious
        // quadratic), so det A = 1 + kappa b is linear in kappa.
        const double trN = n11 + n22, b = n11 + n22 - t_s * n21, detN = 0.0;
        (void)n12;
        // Roots of det - 1 = kappa (b + kappa detN), of 1 + det - tr = kappa (b - trN + kappa detN) and of
        // 1 + det + tr = 4 + kappa (b + trN) + kappa^2 detN.
        std::vector<double> roots;
        auto quad = [&](double a2, double a1, double a0) {
          if (a2 == 0.0) {
            if (a1 != 0.0) roots.push_back(-a0 / a1);
            return;
          }
          const double disc = a1 * a1 - 4.0 * a2 * a0;
          if (disc < 0.0) return;
          roots.push_back((-a1 - std::sqrt(disc)) / (2.0 * a2));
          roots.push_back((-a1 + std::sqrt(disc)) / (2.0 * a2));
        };
        quad(detN, b, 0.0);
        quad(detN, b - trN, 0.0);
        quad(detN, b + trN, 4.0);
        double lo = 0.02, hi = 50.0;  // the grid's ends (margins.hpp)
        for (double r : roots) {
          if (r > 1.0) hi = std::min(hi, r);
          if (r < 1.0 && r > 0.0) lo = std::max(lo, r);
        }
        const LoopMargins m = loop_margins(s, c);
        if (!(m.radius < stable_radius())) continue;  // unstable as it stands: no margin to compare
        BOOST_TEST_CONTEXT(g << " t_s=" << t_s << " " << kChannelNames[c]) {
          BOOST_TEST(m.gain_high == hi, boost::test_tools::tolerance(2e-6));
          BOOST_TEST(m.gain_low == lo, boost::test_tools::tolerance(2e-6));
          BOOST_TEST(m.high_capped == (hi == 50.0));
        }
      }
    }
  }
}

// With no perturbation the channel loop is zoh_closed_loop's (a second derivation of the same
// map in admissibility.cpp), and a delay adds w(k-1) with one zero eigenvalue at tau = 0+.
BOOST_AUTO_TEST_CASE(unperturbed_channel_loop_is_the_zoh_closed_loop) {
  for (DesignModel dm : {DesignModel::euler, DesignModel::zoh}) {
    Scenario s = with_gains("paper86", 0.005);
    s.controller.design_model = dm;
    for (int c = 0; c < kChannelCount; ++c) {
      const Gains& G = s.controller.gains;
      const Eigen::MatrixXd A = perturbed_loop(s, c, {});
      const Eigen::Matrix2d B = zoh_closed_loop(G.k1[c], G.k2[c], G.lambda[c], 0.005, dm);
      // The same entries in another order of operations (w / t_s, then u^2 / 2 w): a few
      // rounding units of the largest entry (|lambda (c - 1)| ~ 60), measured 7e-15.
      BOOST_TEST((A - B).cwiseAbs().maxCoeff() < 8.0 * 2.2e-16 * B.cwiseAbs().maxCoeff());
      BOOST_TEST(perturbed_radius(s, c, {1.0, 1e-12}) == spectral_radius(B), boost::test_tools::tolerance(1e-6));
    }
  }
}

// The quick check a search makes fails where the margins say it must, and names the loop.
BOOST_AUTO_TEST_CASE(margin_failure_names_the_breaking_perturbation) {
  Scenario s = with_gains("paper86", 0.005);
  const LoopMargins m = loop_margins(s, kLoopPhi);
  BOOST_REQUIRE(m.radius < stable_radius() && !m.delay_capped);
  Requirements r;
  r.gain_margin_low = r.gain_margin_high = 1.0;  // (86)'s phi fails the default 1.4 (unstable at 1.342)
  r.delay_margin = 0.9 * m.delay / 0.005;
  BOOST_TEST(margin_failure(s, kLoopPhi, r).empty());
  r.delay_margin = std::min(0.99, 1.1 * m.delay / 0.005);
  BOOST_TEST(margin_failure(s, kLoopPhi, r).find("phi: unstable at delay") == 0u, margin_failure(s, kLoopPhi, r));
  r = Requirements{};
  r.delay_margin = 0.0;
  r.gain_margin_high = std::min(99.0, 1.01 * m.gain_high);
  BOOST_TEST(margin_failure(s, kLoopPhi, r).find("phi: unstable at actuator gain") == 0u, margin_failure(s, kLoopPhi, r));
  const Scenario bad = with_gains("paper84", 0.01);  // phi unstable under ZOH (radius 1.76)
  BOOST_TEST(margin_failure(bad, kLoopPhi, Requirements{}).find("phi: unstable at radius") == 0u);
}

// The loop requirements take each one's worst loop: recomputed here from loop_margins of
// every loop, (86) at 5 ms with the damped outer gains.
BOOST_AUTO_TEST_CASE(loop_requirements_take_the_worst_loop) {
  Scenario s = with_gains("paper86", 0.005);
  s.controller.gains.lambda_x1 = s.controller.gains.lambda_y1 = 0.4;
  s.controller.gains.lambda_x2 = s.controller.gains.lambda_y2 = 0.28;
  const auto m = all_margins(s);
  double rho = 0.0, delay = 1e300, low = 0.0, high = 1e300;
  for (int l = 0; l < kMarginLoopCount; ++l) {
    const LoopMargins own = loop_margins(s, l);
    rho = std::max(rho, own.radius);
    delay = std::min(delay, own.delay / 0.005);
    low = std::max(low, own.gain_low);
    high = std::min(high, own.gain_high);
  }
  for (const RequirementCheck& k : loop_requirements(s, m)) {
    if (k.key == "spectral_radius") BOOST_TEST(k.value == rho);
    if (k.key == "delay_margin") BOOST_TEST(k.value == delay);
    if (k.key == "gain_margin_low") BOOST_TEST(k.value == low);
    if (k.key == "gain_margin_high") BOOST_TEST(k.value == high);
    if (k.key == "damping_ratio") {
      BOOST_TEST(k.value == std::min(cascade_damping(s, CascadeAxis::x), cascade_damping(s, CascadeAxis::y)));
    }
    BOOST_TEST(k.met == (k.relation == ">=" ? k.value >= k.required : k.value <= k.required));
  }
}

// An overdamped outer loop (zeta of the continuous pair g l2 / (2 sqrt(g l1)) = 15.7) has no
// complex pair under the hold: no mode oscillates, and its damping counts 1 (margins.hpp), not
// 0, so that the requirement zeta >= 0.5 accepts it.
BOOST_AUTO_TEST_CASE(a_cascade_with_real_modes_counts_zeta_one) {
  Scenario s = with_gains("paper86", 0.005);
  s.controller.gains.lambda_x1 = 0.01;
  s.controller.gains.lambda_x2 = 1.0;
  BOOST_REQUIRE(!cascade_modes(cascade_map(s, CascadeAxis::x, LoopModel::zoh).A, 0.005).outer_found);
  BOOST_TEST(cascade_damping(s, CascadeAxis::x) == 1.0);
}

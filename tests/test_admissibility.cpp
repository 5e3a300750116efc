// check-gains against values computed by hand, crafted violations, and the spectral radii
// against a direct simulation of the closed loop.
#define BOOST_TEST_MODULE admissibility
#include <boost/test/unit_test.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <set>
#include <string>

#include "vtolverify/analysis/admissibility.hpp"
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

// One Euler step against (19)-(24) written out term by term.
#define BOOST_TEST_MODULE design_model
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <limits>

#include "vtolverify/analysis/measures/mismatch.hpp"
#include "vtolverify/model/design_model.hpp"
#include "vtolverify/sim/simulator.hpp"

using namespace vtol;

BOOST_AUTO_TEST_CASE(one_step_equals_equations_19_to_24) {
  PlantParams p;
  const double t_s = 0.01;
  StateVec X;
  X << 1.0, -2.0, 3.0, 0.1, -0.2, 0.3, 0.4, -0.5, 0.6, 0.7, -0.8, 0.9;
  const InputVec U(31.0, 0.5, -0.25, 0.125);
  const DistVec d(0.05, -0.02, 0.03, -0.04);
  const StateVec Xn = euler_step(X, U, d, p, t_s);

  const double phi = X[3], th = X[4], psi = X[5];
  const double pd = X[9], td = X[10], sd = X[11];
  const double wphi = (p.I_y - p.I_z) / p.I_x, wth = (p.I_z - p.I_x) / p.I_y,
               wpsi = (p.I_x - p.I_y) / p.I_z;
  StateVec E;
  E[0] = X[0] + t_s * X[6];                                                         // (19)
  E[6] = X[6] + t_s * (std::cos(phi) * std::sin(th) * std::cos(psi) + std::sin(phi) * std::sin(psi)) * U[0] / p.m;
  E[1] = X[1] + t_s * X[7];                                                         // (20)
  E[7] = X[7] + t_s * (std::cos(phi) * std::sin(th) * std::sin(psi) - std::sin(phi) * std::cos(psi)) * U[0] / p.m;
  E[2] = X[2] + t_s * X[8];                                                         // (21)
  E[8] = X[8] + t_s * (-p.g + d[0] + std::cos(phi) * std::cos(th) * U[0] / p.m);
  E[3] = X[3] + t_s * X[9];                                                         // (22)
  E[9] = X[9] + t_s * (wphi * td * sd + d[1] + U[1] / p.I_x);
  E[4] = X[4] + t_s * X[10];                                                        // (23)
  E[10] = X[10] + t_s * (wth * pd * sd + d[2] + U[2] / p.I_y);
  E[5] = X[5] + t_s * X[11];                                                        // (24)
  E[11] = X[11] + t_s * (wpsi * pd * td + d[3] + U[3] / p.I_z);
  // Same arithmetic in a different association order: agreement to a few ulps of each
  // entry's magnitude (all below 10 here).
  for (int i = 0; i < kStateDim; ++i) {
    BOOST_TEST(std::abs(Xn[i] - E[i]) <= 8 * std::numeric_limits<double>::epsilon() * 10.0,
               "state " << i << ": " << Xn[i] << " vs " << E[i]);
  }
}

// The one-step defect of S_z between the true plant and the Euler model, from the same state
// and held input (mismatch.hpp, what F19 divides by the band), against the closed form of
// qsm.hpp: on a disturbance-free climb with the consistent feed-forward it is
// lambda_z t_s^2/2 z_ddot(t_k) at every sample (the thrust is held, so the acceleration does
// not change within a step: the reference's jerk never acts there, J = 0), so its largest
// value is epsilon = lambda_z t_s^2/2 max|z_d_ddot| up to the flown acceleration's distance
// from the reference's (the band's size). Measured: 1 - 1.7e-6 of epsilon (a model with the
// reference's jerk in J, 0.6 m/s^3, would put it at 0.980 of its own epsilon). With phi =
// theta = 0 the acceleration is constant within the step, so no O(t_s^3) remainder is left:
// the floor 0.999 is the flown acceleration's distance from the reference's, far above the
// 1.7e-6 measured, and below the 0.980 that the jerk term would give.
BOOST_AUTO_TEST_CASE(one_step_s_defect_is_the_hold_term) {
  Scenario s;
  s.sim.t_s = 0.005;
  s.sim.T = 12.0;
  s.controller.feedforward = Feedforward::consistent;
  for (auto& ch : s.disturbance.ch) ch.kind = DistKind::none;
  Scenario e = s;
  s.sim.plant = PlantKind::hybrid;
  e.sim.plant = PlantKind::euler;
  const Trajectory th = simulate(s), te = simulate(e);
  BOOST_TEST_REQUIRE(th.status == RunStatus::ok);
  BOOST_TEST_REQUIRE(te.status == RunStatus::ok);
  const ClosedLoopMismatch m = closed_loop_mismatch(s, th, te);
  // Hand values for the quintic 0 -> 10 m over 10 s: A = 0.57735 m/s^2, J = 0 (no disturbance).
  const double eps = 0.005 * 0.005 / 2.0 * (50.0 * 10.0 / std::sqrt(3.0) / 10.0);
  BOOST_TEST(m.s_max[kChZ] <= eps, m.s_max[kChZ] << " vs " << eps);
  BOOST_TEST(m.s_max[kChZ] >= 0.999 * eps, m.s_max[kChZ] << " vs " << eps);
}

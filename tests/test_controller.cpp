// The control laws against the paper's closed-loop identities on the Euler design model.
#define BOOST_TEST_MODULE controller
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <limits>

#include "vtolverify/controller.hpp"
#include "vtolverify/simulator.hpp"

using namespace vtol;

namespace {

// The reaching laws (36), (66)-(68), written from the paper:
//   S(k+1) = k1 S(k) - t_s k2 sigma(S(k)) + t_s delta(k).
double reaching_law(ControllerType type, double k1, double k2, double t_s, double S, double delta) {
  const double sigma = type == ControllerType::dtqsmc ? std::tanh(S) : (S > 0 ? 1.0 : (S < 0 ? -1.0 : 0.0));
  return k1 * S - t_s * k2 * sigma + t_s * delta;
}

Scenario euler_scenario(ControllerType type, double t_s) {
  Scenario s;
  s.sim.plant = PlantKind::euler;
  s.sim.t_s = t_s;
  s.sim.T = 50.0;
  s.controller.type = type;
  s.controller.feedforward = Feedforward::consistent;
  s.controller.saturation.enabled = false;
  return s;
}

// Round-off bound for the identity. S_c(k+1) is assembled from terms of size up to
// lambda_c * |position| (50 * 10 m = 500 m/s for z; for attitude 100 * |angle|): each
// rounding of the state or of e = meas - ref costs lambda * ulp(|position| <= 16), and about
// a dozen such roundings enter (controller, Euler step, next controller call). 64 ulps of
// lambda * 16 is therefore a safe bound (2e-11 for z), still eight orders of magnitude
// below the smallest term of the law, t_s k2 >= 5e-4.
double roundoff_tol(double lambda) {
  return 64 * std::numeric_limits<double>::epsilon() * lambda * 16.0;
}

void check_identity(const Scenario& s, std::initializer_list<int> channels) {
  const Trajectory traj = simulate(s);
  BOOST_TEST_REQUIRE(traj.status == RunStatus::ok);
  const Gains& G = s.controller.gains;
  for (int c : channels) {
    double worst = 0.0;
    for (std::size_t k = 0; k + 1 < traj.samples.size(); ++k) {
      const Sample& a = traj.samples[k];
      const double predicted = reaching_law(s.controller.type, G.k1[c], G.k2[c], s.sim.t_s,
                                            a.ctrl.S[c], a.delta[c]);
      worst = std::max(worst, std::abs(traj.samples[k + 1].ctrl.S[c] - predicted));
    }
    BOOST_TEST(worst <= roundoff_tol(G.lambda[c]),
               "channel " << kChannelNames[c] << ": worst |S(k+1) - law| = " << worst);
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(sgn_follows_equation_36_not_42) {
  BOOST_TEST(sgn(2.5) == 1.0);
  BOOST_TEST(sgn(-1e-300) == -1.0);
  BOOST_TEST(sgn(0.0) == 0.0);
}

// z and psi: their references are known ahead exactly (mission; psi_d = 0), so with the
// consistent feed-forward the Euler model obeys (36) / (68) to round-off with the paper's
// full outer loop running.
BOOST_AUTO_TEST_CASE(reaching_law_z_psi_tanh_and_sgn) {
  for (ControllerType type : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
    for (double t_s : {0.001, 0.0125}) {
      check_identity(euler_scenario(type, t_s), {kChZ, kChPsi});
    }
  }
}

// phi and theta: phi_d(k+1) is extrapolated (errata E5), so the identity is exact only
// when the outer loop is predictable; with lambda_x*, lambda_y* = 0, phi_d = theta_d = 0.
BOOST_AUTO_TEST_CASE(reaching_law_all_channels_with_fixed_attitude_reference) {
  for (ControllerType type : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
    Scenario s = euler_scenario(type, 0.005);
    s.controller.gains.lambda_x1 = s.controller.gains.lambda_x2 = 0.0;
    s.controller.gains.lambda_y1 = s.controller.gains.lambda_y2 = 0.0;
    s.initial_state[kPhi] = 0.05;   // start off the surface so that the law has work to do
    s.initial_state[kTheta] = -0.04;
    s.initial_state[kPsiDot] = 0.3;
    check_identity(s, {kChZ, kChPhi, kChTheta, kChPsi});
  }
}

// With the feed-forward as printed, the Euler S_z(k+1) misses the law by exactly
// FF_consistent(k) - FF_printed(k), computed here from the mission alone.
BOOST_AUTO_TEST_CASE(as_printed_feedforward_residual_is_the_derived_difference) {
  Scenario s = euler_scenario(ControllerType::dtqsmc, 0.01);
  s.controller.feedforward = Feedforward::as_printed;
  const Trajectory traj = simulate(s);
  BOOST_TEST_REQUIRE(traj.status == RunStatus::ok);
  const Gains& G = s.controller.gains;
  const double t_s = s.sim.t_s, lam = G.lambda[kChZ];
  double worst = 0.0, largest_residual = 0.0;
  for (std::size_t k = 0; k + 1 < traj.samples.size(); ++k) {
    const Sample& a = traj.samples[k];
    const AxisSample r0 = s.mission.at(a.t)[2];
    const AxisSample r1 = s.mission.at(static_cast<double>(k + 1) * t_s)[2];
    const double ff_consistent = lam * (r0.pos + t_s * r0.vel - r1.pos) - (r1.vel - r0.vel);
    const double ff_printed = (r1.vel - r0.vel) / t_s;
    const double predicted = reaching_law(s.controller.type, G.k1[kChZ], G.k2[kChZ], t_s,
                                          a.ctrl.S[kChZ], a.delta[kChZ]) +
                             ff_consistent - ff_printed;
    worst = std::max(worst, std::abs(traj.samples[k + 1].ctrl.S[kChZ] - predicted));
    largest_residual = std::max(largest_residual, std::abs(ff_consistent - ff_printed));
  }
  BOOST_TEST(worst <= roundoff_tol(lam));
  // And the printed term matters: about the peak desired acceleration, 0.577 m/s^2
  // (10 m in 10 s: 10 * 5.7735 / 100), far above round-off.
  BOOST_TEST(largest_residual > 0.5);
}

BOOST_AUTO_TEST_CASE(thrust_law_33_at_a_hand_computed_state) {
  PlantParams p;
  ControllerConfig cfg;  // paper84, tanh, as-printed
  cfg.saturation.enabled = false;
  const double t_s = 0.01;
  Controller c(cfg, p, t_s);
  StateVec X = StateVec::Zero();
  X[kZ] = 0.3;
  X[kZDot] = -0.2;
  X[kPhi] = 0.1;
  X[kTheta] = -0.05;
  std::array<AxisSample, 3> r0{}, r1{};
  r0[2] = {0.5, 0.1, 0.0};
  r1[2] = {0.501, 0.102, 0.0};
  const ControlOutput out = c.step(X, r0, r1);
  // (27), (30): e = -0.2, e_dot = -0.3, S = 50 * -0.2 - 0.3 = -10.3
  const double S = -10.3;
  BOOST_TEST(std::abs(out.S[kChZ] - S) <= 1e-13);
  // (33): u = -m / (t_s cos phi cos theta) (lambda e + (t_s lambda + 1) e_dot
  //          + (0.102 - 0.1) / t_s + t_s (-g - k1 / t_s S + k2 tanh S))
  const double bracket = 50 * -0.2 + (0.01 * 50 + 1) * -0.3 + 0.002 / 0.01 +
                         0.01 * (-9.81 - (-1e-5 / 0.01) * S + 1.0 * std::tanh(S));
  const double u = -3.0 / (0.01 * std::cos(0.1) * std::cos(-0.05)) * bracket;
  // Both sides sum the same ~10 terms of size <= 10.5 and divide by 0.01: relative 1e-13.
  BOOST_TEST(std::abs(out.u_cmd[kUt] - u) <= 1e-13 * std::abs(u));
}

BOOST_AUTO_TEST_CASE(saturation_clamps_after_the_law_and_logs_both) {
  PlantParams p;
  ControllerConfig cfg;
  Controller c(cfg, p, 0.001);
  StateVec X = StateVec::Zero();
  X[kPhi] = 0.2;  // large attitude error -> torque far beyond 2 N*m
  std::array<AxisSample, 3> r0{}, r1{};
  r0[2] = {5.0, 0.0, 0.0};  // 5 m altitude error -> thrust far beyond 60 N
  r1[2] = r0[2];
  const ControlOutput out = c.step(X, r0, r1);
  BOOST_TEST(out.u_cmd[kUt] > 60.0);
  BOOST_TEST(out.u_applied[kUt] == 60.0);
  BOOST_TEST(out.u_cmd[kTauPhi] < -2.0);
  BOOST_TEST(out.u_applied[kTauPhi] == -2.0);
}

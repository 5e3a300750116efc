// The control laws against the paper's closed-loop identities on the Euler design model.
#define BOOST_TEST_MODULE controller
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "vtolverify/model/controller.hpp"
#include "vtolverify/sim/simulator.hpp"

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

// The paper's disturbances of section IV at time t (m/s^2, rad/s^2), written from the text:
// delta_z = 0.1 sin t, delta_phi = 0.1 sin t, delta_theta = 0.12 cos t, delta_psi = 0.06 cos t.
double paper_delta(int c, double t) {
  switch (c) {
    case kChZ: return 0.1 * std::sin(t);
    case kChPhi: return 0.1 * std::sin(t);
    case kChTheta: return 0.12 * std::cos(t);
    default: return 0.06 * std::cos(t);
  }
}

// S(k+1) against the reaching law with delta(k) evaluated by the test at t_k = k t_s from the
// paper's formulas (not the logged value: a disturbance taken at the wrong time by the
// simulator would be logged and used alike).
void check_identity(const Scenario& s, std::initializer_list<int> channels) {
  const Trajectory traj = simulate(s);
  BOOST_TEST_REQUIRE(traj.status == RunStatus::ok);
  const Gains& G = s.controller.gains;
  for (int c : channels) {
    double worst = 0.0;
    for (std::size_t k = 0; k + 1 < traj.samples.size(); ++k) {
      const Sample& a = traj.samples[k];
      const double t_k = static_cast<double>(k) * s.sim.t_s;
      const double predicted = reaching_law(s.controller.type, G.k1[c], G.k2[c], s.sim.t_s,
                                            a.ctrl.S[c], paper_delta(c, t_k));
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

// With the consistent feed-forward the Euler model obeys (36), (66)-(68) to round-off on
// every channel, with the paper's outer loop running (phi_d(k+1), theta_d(k+1) predicted
// by the design model, errata E5).
BOOST_AUTO_TEST_CASE(reaching_law_all_channels_tanh_and_sgn) {
  for (ControllerType type : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
    for (double t_s : {0.001, 0.0125}) {
      check_identity(euler_scenario(type, t_s), {kChZ, kChPhi, kChTheta, kChPsi});
    }
  }
}

// The same from an attitude and yaw-rate offset (the reaching phase, gyroscopic terms).
BOOST_AUTO_TEST_CASE(reaching_law_all_channels_from_an_offset) {
  for (ControllerType type : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
    Scenario s = euler_scenario(type, 0.005);
    s.initial_state[kPhi] = 0.05;
    s.initial_state[kTheta] = -0.04;
    s.initial_state[kPsiDot] = 0.3;
    s.initial_state[kThetaDot] = 0.2;
    check_identity(s, {kChZ, kChPhi, kChTheta, kChPsi});
  }
}

// With the feed-forward as printed, phi_d(k+1) is extrapolated, so the attitude identity
// misses by (lambda + 1/t_s) times the extrapolation error: measurably non-zero with the
// outer loop moving (the test can tell the two readings apart).
BOOST_AUTO_TEST_CASE(as_printed_attitude_reference_is_only_extrapolated) {
  Scenario s = euler_scenario(ControllerType::dtqsmc, 0.0125);
  s.controller.feedforward = Feedforward::as_printed;
  const Trajectory traj = simulate(s);
  BOOST_TEST_REQUIRE(traj.status == RunStatus::ok);
  const Gains& G = s.controller.gains;
  double worst = 0.0;
  for (std::size_t k = 0; k + 1 < traj.samples.size(); ++k) {
    const Sample& a = traj.samples[k];
    worst = std::max(worst, std::abs(traj.samples[k + 1].ctrl.S[kChPhi] -
                                     reaching_law(s.controller.type, G.k1[kChPhi], G.k2[kChPhi], s.sim.t_s,
                                                  a.ctrl.S[kChPhi], a.delta[kChPhi])));
  }
  BOOST_TEST(worst > 1e3 * roundoff_tol(G.lambda[kChPhi]));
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

// (57)-(59) by hand with distinct inertias, body rates and a moving phi_d, over two
// samples: phi_d_dot(0) = 0, phi_d_dot(1) = (phi_d(1) - phi_d(0)) / t_s.
BOOST_AUTO_TEST_CASE(torque_laws_by_hand_with_distinct_inertias) {
  PlantParams p;
  p.I_x = 2.0;
  p.I_y = 3.0;
  p.I_z = 5.0;
  ControllerConfig cfg;  // paper84, tanh, as-printed, measured, backward-difference
  cfg.saturation.enabled = false;
  const double t_s = 0.01;
  Controller c(cfg, p, t_s);
  std::array<AxisSample, 3> r0{}, r1{};
  r0[0] = {0.2, 0.0, 0.0};  // x_d
  r0[1] = {-0.1, 0.0, 0.0}; // y_d
  r1 = r0;
  StateVec X = StateVec::Zero();
  X[kPhi] = 0.02;
  X[kTheta] = -0.01;
  X[kPsi] = 0.03;
  X[kPhiDot] = 0.1;
  X[kThetaDot] = -0.2;
  X[kPsiDot] = 0.4;
  X[kYDot] = 0.5;
  const ControlOutput o0 = c.step(X, r0, r1);
  // (25): phi_d = 1 * (0 - -0.1) + 1e-4 * (0.5 - 0) = 0.10005; (26): theta_d = -1 * (0 - 0.2) = 0.2
  BOOST_TEST(std::abs(o0.att_d[0] - 0.10005) <= 1e-15);
  BOOST_TEST(std::abs(o0.att_d[1] - 0.2) <= 1e-15);
  BOOST_TEST(o0.att_d_dot[0] == 0.0);
  // tau_phi = -I_x / t_s (lambda e + (t_s lambda + 1) e_dot + 0 + t_s (w_phi f_phi - k1/t_s S + k2 tanh S))
  auto tau = [&](double I, double lam, double k1, double k2, double e, double e_dot, double wf) {
    const double S = lam * e + e_dot;
    return -I / t_s * (lam * e + (t_s * lam + 1) * e_dot + t_s * (wf - k1 / t_s * S + k2 * std::tanh(S)));
  };
  const double w_phi = (3.0 - 5.0) / 2.0, w_theta = (5.0 - 2.0) / 3.0, w_psi = (2.0 - 3.0) / 5.0;
  const double tp = tau(2.0, 100, -0.5, 5, 0.02 - 0.10005, 0.1 - 0.0, w_phi * -0.2 * 0.4);
  const double tt = tau(3.0, 90, -0.5, 10, -0.01 - 0.2, -0.2 - 0.0, w_theta * 0.1 * 0.4);
  const double tq = tau(5.0, 95, -0.5, 7, 0.03, 0.4, w_psi * 0.1 * -0.2);
  // Same ~10 operations in another order on numbers <= 10^4: relative 1e-13.
  BOOST_TEST(std::abs(o0.u_cmd[kTauPhi] - tp) <= 1e-13 * std::abs(tp));
  BOOST_TEST(std::abs(o0.u_cmd[kTauTheta] - tt) <= 1e-13 * std::abs(tt));
  BOOST_TEST(std::abs(o0.u_cmd[kTauPsi] - tq) <= 1e-13 * std::abs(tq));
  // Second sample: y has moved, so phi_d and its backward-difference rate change.
  X[kY] = 0.004;
  const ControlOutput o1 = c.step(X, r0, r1);
  const double phi_d1 = 1.0 * (0.004 + 0.1) + 1e-4 * 0.5;
  BOOST_TEST(std::abs(o1.att_d[0] - phi_d1) <= 1e-15);
  BOOST_TEST(std::abs(o1.att_d_dot[0] - (phi_d1 - 0.10005) / t_s) <= 1e-12);
  const double tp1 = tau(2.0, 100, -0.5, 5, 0.02 - phi_d1, 0.1 - (phi_d1 - 0.10005) / t_s, w_phi * -0.2 * 0.4);
  BOOST_TEST(std::abs(o1.u_cmd[kTauPhi] - tp1) <= 1e-12 * std::abs(tp1));
}

// VelocityError::backward_difference and DesiredRate::zero, checked on a logged run
// against the definitions: e_dot(k) = (e(k) - e(k-1)) / t_s, e_dot(0) = 0; rates = 0.
BOOST_AUTO_TEST_CASE(backward_difference_velocity_error_and_zero_desired_rate) {
  Scenario s = euler_scenario(ControllerType::dtqsmc, 0.001);
  s.controller.saturation.enabled = true;  // without it this variant diverges (its extra lag)
  s.controller.velocity_error = VelocityError::backward_difference;
  s.controller.desired_rate = DesiredRate::zero;
  s.sim.T = 20.0;
  const Trajectory t = simulate(s);
  BOOST_TEST_REQUIRE(t.status == RunStatus::ok);
  const double lam_z = s.controller.gains.lambda[kChZ], lam_phi = s.controller.gains.lambda[kChPhi];
  double worst_z = 0.0, worst_phi = 0.0;
  for (std::size_t k = 1; k < t.samples.size(); ++k) {
    const Sample& a = t.samples[k - 1];
    const Sample& b = t.samples[k];
    const double ez0 = a.X[kZ] - a.ref[2].pos, ez1 = b.X[kZ] - b.ref[2].pos;
    worst_z = std::max(worst_z, std::abs(b.ctrl.S[kChZ] - (lam_z * ez1 + (ez1 - ez0) / s.sim.t_s)));
    const double ep0 = a.X[kPhi] - a.ctrl.att_d[0], ep1 = b.X[kPhi] - b.ctrl.att_d[0];
    worst_phi = std::max(worst_phi, std::abs(b.ctrl.S[kChPhi] - (lam_phi * ep1 + (ep1 - ep0) / s.sim.t_s)));
    BOOST_TEST_REQUIRE(b.ctrl.att_d_dot[0] == 0.0);
    BOOST_TEST_REQUIRE(b.ctrl.att_d_dot[1] == 0.0);
  }
  // S is recomputed from the logged states with the same formula: agreement to the
  // round-off of (e1 - e0) / t_s, about eps * 10 m / 1 ms = 2e-12, plus lambda ulp(e).
  BOOST_TEST(worst_z <= 1e-10);
  BOOST_TEST(worst_phi <= 1e-10);
  BOOST_TEST(t.samples[0].ctrl.S[kChZ] == 0.0);  // e(0) = 0 and e_dot(0) = 0
}

// VelocityError::backward_difference on a hand-built two-sample state history (no
// simulator): e_dot(0) = 0 for every channel and for x, y; e_dot(1) = (e(1) - e(0)) / t_s
// with each error's own memory. The reference is at rest: x_d = y_d = 0, z_d = 0.5 m.
//   k = 0: x = 0.3, y = -0.2, z = 0.1, phi = 0.02, theta = -0.01, psi = 0.03 (rates 0)
//     (25) phi_d = 1 * (-0.2) = -0.2; (26) theta_d = -1 * 0.3 = -0.3
//     S_z = 50 (0.1 - 0.5) = -20; S_phi = 100 (0.02 + 0.2) = 22; S_theta = 90 (-0.01 + 0.3) = 26.1;
//     S_psi = 95 * 0.03 = 2.85
//   k = 1: x = 0.31, y = -0.15, z = 0.12, phi = 0.025, theta = -0.012, psi = 0.031
//     e_x_dot = 0.01 / 0.001 = 10, e_y_dot = 0.05 / 0.001 = 50
//     phi_d = -0.15 + 1e-4 * 50 = -0.145; theta_d = -0.31 - 1e-4 * 10 = -0.311
//     phi_d_dot = (-0.145 + 0.2) / 0.001 = 55; theta_d_dot = (-0.311 + 0.3) / 0.001 = -11
//     S_z = 50 (-0.38) + (-0.38 + 0.4) / 0.001 = -19 + 20 = 1
//     S_phi: e = 0.025 + 0.145 = 0.17, e_dot = (0.17 - 0.22) / 0.001 = -50: 17 - 50 = -33
//     S_theta: e = -0.012 + 0.311 = 0.299, e_dot = (0.299 - 0.29) / 0.001 = 9: 26.91 + 9 = 35.91
//     S_psi: e = 0.031, e_dot = 1: 2.945 + 1 = 3.945
BOOST_AUTO_TEST_CASE(backward_difference_on_a_hand_built_history) {
  PlantParams p;
  ControllerConfig cfg;  // paper84, tanh, as-printed, desired rate by backward difference
  cfg.velocity_error = VelocityError::backward_difference;
  cfg.saturation.enabled = false;
  Controller c(cfg, p, 0.001);
  std::array<AxisSample, 3> ref{};
  ref[2].pos = 0.5;
  StateVec X = StateVec::Zero();
  X[kX] = 0.3, X[kY] = -0.2, X[kZ] = 0.1, X[kPhi] = 0.02, X[kTheta] = -0.01, X[kPsi] = 0.03;
  const ControlOutput o0 = c.step(X, ref, ref);
  X[kX] = 0.31, X[kY] = -0.15, X[kZ] = 0.12, X[kPhi] = 0.025, X[kTheta] = -0.012, X[kPsi] = 0.031;
  const ControlOutput o1 = c.step(X, ref, ref);
  // The differences (e(1) - e(0)) / t_s divide a rounding of the errors (|e| <= 0.5,
  // ulp 5.6e-17) by 1e-3, and lambda <= 100 multiplies e: measured 1.8e-14; bound 1e-13.
  const double tol = 1e-13;
  const double want0[] = {-20.0, 22.0, 26.1, 2.85}, want1[] = {1.0, -33.0, 35.91, 3.945};
  double worst = 0.0;
  for (int ch = 0; ch < kChannelCount; ++ch) {
    worst = std::max({worst, std::abs(o0.S[ch] - want0[ch]), std::abs(o1.S[ch] - want1[ch])});
  }
  BOOST_TEST_MESSAGE("backward-difference S: worst deviation from the hand values " << worst);
  for (int ch = 0; ch < kChannelCount; ++ch) {
    BOOST_TEST(std::abs(o0.S[ch] - want0[ch]) <= tol, kChannelNames[ch] << " S(0) = " << o0.S[ch]);
    BOOST_TEST(std::abs(o1.S[ch] - want1[ch]) <= tol, kChannelNames[ch] << " S(1) = " << o1.S[ch]);
  }
  BOOST_TEST(std::abs(o0.att_d[0] + 0.2) <= tol);
  BOOST_TEST(std::abs(o0.att_d[1] + 0.3) <= tol);
  BOOST_TEST(std::abs(o1.att_d[0] + 0.145) <= tol);
  BOOST_TEST(std::abs(o1.att_d[1] + 0.311) <= tol);
  // A difference of 0.2-sized values over 1e-3: ulp(0.2) / 1e-3 = 2.8e-14 per rounding.
  BOOST_TEST(std::abs(o1.att_d_dot[0] - 55.0) <= 2e-13);
  BOOST_TEST(std::abs(o1.att_d_dot[1] + 11.0) <= 2e-13);
}

// The lower thrust limit: a command below u_t_min is held at u_t_min, whatever its value,
// and one between the limits passes unchanged. Through the law: 5 m above z_d the thrust
// law commands far below -60 N.
BOOST_AUTO_TEST_CASE(lower_thrust_limit_is_applied) {
  Saturation sat;
  sat.u_t_min = 5.0;
  sat.u_t_max = 60.0;
  BOOST_TEST(sat.apply(InputVec(2.0, 0.0, 0.0, 0.0))[kUt] == 5.0);
  BOOST_TEST(sat.apply(InputVec(-100.0, 0.0, 0.0, 0.0))[kUt] == 5.0);
  BOOST_TEST(sat.apply(InputVec(7.5, 0.0, 0.0, 0.0))[kUt] == 7.5);
  BOOST_TEST(sat.apply(InputVec(99.0, 0.0, 0.0, 0.0))[kUt] == 60.0);
  PlantParams p;
  ControllerConfig cfg;  // u_t in [-60, 60] N
  Controller c(cfg, p, 0.001);
  StateVec X = StateVec::Zero();
  X[kZ] = 5.0;
  std::array<AxisSample, 3> r{};
  const ControlOutput out = c.step(X, r, r);
  BOOST_TEST(out.u_cmd[kUt] < -60.0);
  BOOST_TEST(out.u_applied[kUt] == -60.0);
}

// The cascade x -> theta_d -> theta (y -> phi_d -> phi) against a brute-force linearisation
// of the controller and plant actually flown, the continuous-time limit, and simulated
// growth or decay of a small position offset.
#define BOOST_TEST_MODULE outer_loop
#include <boost/test/unit_test.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <cstdio>
#include <iostream>
#include <utility>

#include "vtolverify/analysis/linear/margins.hpp"
#include "vtolverify/analysis/linear/outer_loop.hpp"
#include "vtolverify/model/controller.hpp"
#include "vtolverify/model/design_model.hpp"
#include "vtolverify/sim/cvode_integrator.hpp"
#include "vtolverify/sim/held_plant.hpp"
#include "vtolverify/sim/simulator.hpp"

using namespace vtol;

namespace {

// Hover at the origin, no disturbance, no saturation in the way (the torques near hover are
// far inside the limits), a constant reference at the origin.
Scenario hover(const std::string& preset, double t_s) {
  Scenario s;
  apply_gain_preset(s, preset);
  s.sim.t_s = t_s;
  for (ChannelDisturbance& c : s.disturbance.ch) c = ChannelDisturbance{};
  s.mission = Mission{};  // every axis held at 0
  s.solver.rtol = 1e-12;
  s.solver.atol = 1e-14;  // the finite differences below divide by h
  return s;
}

// The full one-sample map of the flown loop on the lifted state (X(k), X(k-1)): a fresh
// controller steps once at X(k-1) (filling its memories: theta_d(k-1), the previous errors)
// and then at X(k); the plant advances X(k) under the second input. Its nonzero
// eigenvalues are those of the map on (X, controller memory), since the memory after a
// sample is a linear function of the state of that sample (measured velocity error).
Eigen::Matrix<double, 24, 1> full_map(const Scenario& s, LoopModel model, const Eigen::Matrix<double, 24, 1>& z) {
  const StateVec Xk = z.head<12>(), Xp = z.tail<12>();
  Controller ctl(s.controller, s.model(), s.sim.t_s);
  const std::array<AxisSample, 3> ref{};
  ctl.step(Xp, ref, ref);
  const InputVec u = s.controller.saturation.apply(ctl.step(Xk, ref, ref).u_cmd);
  StateVec X1;
  if (model == LoopModel::euler) {
    X1 = euler_step(Xk, u, DistVec::Zero(), s.plant, s.sim.t_s);
  } else {
    HeldPlant plant(s.plant, s.disturbance);
    plant.hold(u);
    CvodeIntegrator cv(plant, s.solver);
    X1 = Xk;
    BOOST_REQUIRE(cv.advance(0.0, s.sim.t_s, X1.data()) == 0);
  }
  Eigen::Matrix<double, 24, 1> out;
  out << X1, Xk;
  return out;
}

// Central-difference Jacobian of a lifted one-sample map about hover (z = 0), step h in
// every coordinate.
template <class Map>
Eigen::MatrixXd central_jacobian(const Map& map, double h) {
  Eigen::MatrixXd J(24, 24);
  for (int i = 0; i < 24; ++i) {
    Eigen::Matrix<double, 24, 1> zp = Eigen::Matrix<double, 24, 1>::Zero(), zm = zp;
    zp[i] += h;
    zm[i] -= h;
    J.col(i) = (map(zp) - map(zm)) / (2.0 * h);
  }
  return J;
}

Eigen::MatrixXd jacobian(const Scenario& s, LoopModel model, double h) {
  return central_jacobian([&](const Eigen::Matrix<double, 24, 1>& z) { return full_map(s, model, z); }, h);
}

// The block of J on one cascade's coordinates at k and k-1 (x, x_dot, theta, theta_dot or
// y, y_dot, phi, phi_dot). To first order about hover the x-theta and y-phi loops couple
// to nothing else (z, psi and the other loop enter at second order), so J is block
// diagonal up to the finite-difference error and this block carries the cascade's
// eigenvalues; taking it keeps the two loops' nearly equal outer pairs from mixing.
Eigen::MatrixXd block(const Eigen::MatrixXd& J, CascadeAxis axis) {
  const std::array<int, 4> own = axis == CascadeAxis::x ? std::array<int, 4>{kX, kXDot, kTheta, kThetaDot}
                                                        : std::array<int, 4>{kY, kYDot, kPhi, kPhiDot};
  std::array<int, 8> idx{};
  for (int i = 0; i < 4; ++i) {
    idx[i] = own[i];
    idx[i + 4] = own[i] + 12;
  }
  Eigen::MatrixXd B(8, 8);
  for (int r = 0; r < 8; ++r) {
    for (int c = 0; c < 8; ++c) B(r, c) = J(idx[r], idx[c]);
  }
  return B;
}

// Distance from each eigenvalue of `small` with |z| > 1e-3 to the nearest eigenvalue of
// `big` (the lifting keeps the nonzero eigenvalues only; the near-zero ones of a lifted,
// nearly defective block move by the square root of the difference error).
double worst_match(const Eigen::MatrixXd& small, const Eigen::MatrixXd& big) {
  const Eigen::VectorXcd a = eigenvalues(small), b = eigenvalues(big);  // the lifting is under test, not the solver
  double worst = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (std::abs(a[i]) <= 1e-3) continue;
    double best = 1e300;
    for (Eigen::Index j = 0; j < b.size(); ++j) best = std::min(best, std::abs(a[i] - b[j]));
    worst = std::max(worst, best);
  }
  return worst;
}

}  // namespace

// Every eigenvalue of the cascade is an eigenvalue of the flown loop's brute-force Jacobian,
// and the outer pair's decay rate agrees. The step h = 1e-7 (t_s / 1 ms)^2 keeps every
// perturbed input inside its limit: the largest path is x(k-1) through the backward-
// difference rate theta_d_dot ~ h / t_s, which asks for a torque of about
// I_y (2 - c) h / t_s^2 ~ 0.6 N m < tau_max = 2 N m (ten times h and the torque saturates:
// the difference no longer linearises). A larger h is wanted for the ZOH runs, whose
// Jacobian error is CVODE's error (~1e-13 absolute) divided by h.
BOOST_AUTO_TEST_CASE(cascade_matches_the_flown_loops_jacobian) {
  struct Case {
    const char* gains;
    double t_s;
    Feedforward ff;
    DesignModel design = DesignModel::euler;  // the zoh design: errata E28
  };
  for (const Case& k : {Case{"paper84", 0.001, Feedforward::as_printed}, Case{"paper84", 0.005, Feedforward::as_printed},
                        Case{"paper86", 0.0125, Feedforward::as_printed}, Case{"paper84", 0.002, Feedforward::consistent},
                        Case{"paper84", 0.005, Feedforward::as_printed, DesignModel::zoh},
                        Case{"paper84", 0.002, Feedforward::consistent, DesignModel::zoh}}) {
    Scenario s = hover(k.gains, k.t_s);
    s.controller.feedforward = k.ff;
    s.controller.design_model = k.design;
    for (LoopModel m : {LoopModel::euler, LoopModel::zoh}) {
      const Eigen::MatrixXd J = jacobian(s, m, 1e-7 * (k.t_s / 1e-3) * (k.t_s / 1e-3));
      for (CascadeAxis ax : {CascadeAxis::x, CascadeAxis::y}) {
        BOOST_TEST_CONTEXT(k.gains << " t_s=" << k.t_s << " ff=" << to_string(k.ff) << " " << to_string(k.design) << " "
                                   << (m == LoopModel::euler ? "euler" : "zoh") << " " << (ax == CascadeAxis::x ? "x" : "y")) {
          const Eigen::MatrixXd A = cascade_map(s, ax, m).A;
          const Eigen::MatrixXd Jb = block(J, ax);
          // Measured: <= 3.4e-7 on the Euler model, <= 1.9e-6 under ZOH (at 5 ms, CVODE's
          // error through the Jacobian); the inner eigenvalues lie 0.1 and more apart.
          BOOST_TEST(worst_match(A, Jb) < 1e-5);
          const CascadeModes a = cascade_modes(A, k.t_s), b = cascade_modes(Jb, k.t_s);
          BOOST_REQUIRE(a.outer_found && b.outer_found);
          // |z| - 1 of the outer pair is t_s Re(s), ~5e-7 at 1 ms: the decay rates must agree
          // to 2e-5 1/s, i.e. |z| to 2e-5 t_s (<= 2.5e-7), well below the effect measured.
          BOOST_TEST(std::abs(a.decay_rate - b.decay_rate) < 2e-5, a.decay_rate << " vs " << b.decay_rate);
          BOOST_TEST(std::abs(a.frequency - b.frequency) < 1e-5 * a.frequency);
        }
      }
    }
  }
}

// The continuous-time limit: as t_s -> 0 the outer pair tends to the roots of
// s^2 + g lambda_x2 s + g lambda_x1 = 0, |s| = sqrt(g lambda_x1), Re(s) = -g lambda_x2 / 2.
// On the Euler model the position chain is the forward-Euler image of that oscillator
// (theta follows theta_d within the fast inner loop), z = 1 + t_s s_c, so
// Re(ln z / t_s) = Re(s_c) - t_s Re(s_c^2) / 2 + O(t_s^2) = -g lambda_x2 / 2 + t_s g lambda_x1 / 2:
// it grows once t_s > lambda_x2 / lambda_x1 = 0.1 ms.
BOOST_AUTO_TEST_CASE(continuous_time_limit) {
  for (const char* g : {"paper84", "paper86"}) {
    const Scenario base = hover(g, 1e-4);
    const double grav = base.plant.g, l1 = base.controller.gains.lambda_x1, l2 = base.controller.gains.lambda_x2;
    const double w0 = std::sqrt(grav * l1), zeta0 = grav * l2 / (2.0 * w0);
    for (CascadeAxis ax : {CascadeAxis::x, CascadeAxis::y}) {
      BOOST_TEST_CONTEXT(g << (ax == CascadeAxis::x ? " x" : " y")) {
        const CascadeModes zoh = cascade_modes(cascade_map(base, ax, LoopModel::zoh).A, 1e-4);
        // Measured at 0.1 ms: |s| within 1e-6 of sqrt(g l1) relative, Re(s) within 0.3 %
        // of -g l2 / 2 (the O(t_s) shift of the inner loop and hold): 1e-5 and 1 %.
        BOOST_TEST(std::abs(zoh.frequency - w0) < 1e-5 * w0);
        BOOST_TEST(std::abs(zoh.decay_rate + grav * l2 / 2.0) < 1e-2 * grav * l2 / 2.0);
        BOOST_TEST(std::abs(zoh.damping_ratio - zeta0) < 1e-2 * zeta0);
        // Euler at 1 ms: measured 0.3 % from the first-order formula (the inner loop's
        // lag and O(t_s^2)); 1 %.
        Scenario s = hover(g, 1e-3);
        const CascadeModes eu = cascade_modes(cascade_map(s, ax, LoopModel::euler).A, 1e-3);
        const double predicted = -grav * l2 / 2.0 + 1e-3 * grav * l1 / 2.0;
        BOOST_TEST(std::abs(eu.decay_rate - predicted) < 1e-2 * predicted, eu.decay_rate << " vs " << predicted);
      }
    }
  }
}

// A small x (y) offset flown on both plants: the envelope of x(t) grows or decays at the
// outer pair's Re(s). The envelope is read as max |x| over the first and the last period
// 2 pi / |s|; sampling the peak at 1 ms misses it by a relative (|s| t_s)^2 / 8 ~ 1e-6.
BOOST_AUTO_TEST_CASE(offset_grows_or_decays_at_re_s) {
  const double t_s = 0.001, T = 30.0, offset = 1e-3;  // s, s, m
  for (PlantKind pk : {PlantKind::euler, PlantKind::hybrid}) {
    for (CascadeAxis ax : {CascadeAxis::x, CascadeAxis::y}) {
      Scenario s = hover("paper84", t_s);
      s.sim.plant = pk;
      s.sim.T = T;
      s.solver = CvodeOptions{};
      s.initial_state[ax == CascadeAxis::x ? kX : kY] = offset;
      const Trajectory tr = simulate(s);
      BOOST_REQUIRE(tr.status == RunStatus::ok);
      const CascadeModes md =
          cascade_modes(cascade_map(s, ax, pk == PlantKind::euler ? LoopModel::euler : LoopModel::zoh).A, t_s);
      const double period = 2.0 * M_PI / md.frequency;
      double first = 0.0, last = 0.0;
      for (const Sample& smp : tr.samples) {
        const double v = std::abs(smp.X[ax == CascadeAxis::x ? kX : kY]);
        if (smp.t <= period) first = std::max(first, v);
        if (smp.t >= T - period) last = std::max(last, v);
      }
      const double measured = std::log(last / first) / (T - period);
      BOOST_TEST_CONTEXT((pk == PlantKind::euler ? "euler" : "hybrid") << (ax == CascadeAxis::x ? " x" : " y")) {
        // Measured: 1.4 % (Euler) and 3.1 % (hybrid) apart; the first period carries the
        // inner loop's transient from the offset. 5 % of |Re(s)|, while Re(s) differs in sign
        // between the plants and by 10 % between Euler and its first-order formula.
        BOOST_TEST(std::abs(measured - md.decay_rate) < 0.05 * std::abs(md.decay_rate),
                   measured << " vs Re(s) = " << md.decay_rate);
      }
    }
  }
}

namespace {

// The flown loop's one-sample map with the actuators perturbed as margins.hpp models it: the
// commands scaled by kappa (the thrust's part above hover for z, the torques) and the previous
// sample's command acting over [0, tau). A memoryless controller (desired rate zero, measured
// velocity error) makes u(k-1) the law at X(k-1), so the lifted state (X(k), X(k-1)) carries it.
Eigen::Matrix<double, 24, 1> perturbed_flown_map(const Scenario& s, const LoopPerturbation& p,
                                                 const Eigen::Matrix<double, 24, 1>& z) {
  const StateVec Xk = z.head<12>(), Xp = z.tail<12>();
  const std::array<AxisSample, 3> ref{};
  auto law = [&](const StateVec& X) {
    Controller ctl(s.controller, s.model(), s.sim.t_s);
    InputVec u = ctl.step(X, ref, ref).u_cmd;
    const double hover = s.plant.m * s.plant.g;
    u[0] = hover + p.input_gain * (u[0] - hover);
    for (int i = 1; i < kInputDim; ++i) u[i] *= p.input_gain;
    return u;
  };
  HeldPlant plant(s.plant, s.disturbance);
  StateVec X1 = Xk;
  double t = 0.0;
  for (const auto& [u, t_end] : {std::pair{law(Xp), p.delay}, std::pair{law(Xk), s.sim.t_s}}) {
    if (t_end <= t) continue;
    plant.hold(u);
    CvodeIntegrator cv(plant, s.solver);
    BOOST_REQUIRE(cv.advance(t, t_end, X1.data()) == 0);
    t = t_end;
  }
  Eigen::Matrix<double, 24, 1> out;
  out << X1, Xk;
  return out;
}

Eigen::MatrixXd perturbed_jacobian(const Scenario& s, const LoopPerturbation& p, double h) {
  return central_jacobian([&](const Eigen::Matrix<double, 24, 1>& z) { return perturbed_flown_map(s, p, z); }, h);
}

Eigen::MatrixXd z_block(const Eigen::MatrixXd& J) {
  const int idx[4] = {kZ, kZDot, kZ + 12, kZDot + 12};
  Eigen::MatrixXd B(4, 4);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) B(r, c) = J(idx[r], idx[c]);
  }
  return B;
}

}  // namespace

// margins.hpp's perturbed loops against the brute-force Jacobian of the flown loop with the
// actuators scaled and delayed as modelled: every eigenvalue of the model (|z| > 1e-3) is
// one of the Jacobian's, for both cascades and the z channel, both designs. (84) and (86) at
// 5 ms with outer gains that damp the outer pair (ζ ~ 0.7), hover, tolerances as in the first
// test (the ZOH Jacobian's error is CVODE's over h: measured below 2e-6).
BOOST_AUTO_TEST_CASE(perturbed_loops_match_the_flown_loops_jacobian) {
  for (const char* g : {"paper84", "paper86"}) {
    for (DesignModel dm : {DesignModel::euler, DesignModel::zoh}) {
      Scenario s = hover(g, 0.005);
      s.controller.desired_rate = DesiredRate::zero;
      s.controller.design_model = dm;
      s.controller.gains.lambda_x1 = s.controller.gains.lambda_y1 = 0.4;
      s.controller.gains.lambda_x2 = s.controller.gains.lambda_y2 = 0.28;
      s.controller.saturation.enabled = false;  // the perturbed differences stay linear
      for (const LoopPerturbation p : {LoopPerturbation{1.0, 0.0}, LoopPerturbation{0.7, 0.0}, LoopPerturbation{1.4, 0.0025},
                                       LoopPerturbation{1.0, 0.004}}) {
        const Eigen::MatrixXd J = perturbed_jacobian(s, p, 1e-7 * 25.0);
        BOOST_TEST_CONTEXT(g << " " << to_string(dm) << " kappa=" << p.input_gain << " tau=" << p.delay) {
          BOOST_TEST(worst_match(perturbed_loop(s, kLoopX, p), block(J, CascadeAxis::x)) < 1e-5);
          BOOST_TEST(worst_match(perturbed_loop(s, kLoopY, p), block(J, CascadeAxis::y)) < 1e-5);
          BOOST_TEST(worst_match(perturbed_loop(s, kLoopZ, p), z_block(J)) < 1e-5);
        }
      }
    }
  }
}

// The law derived on the exact zero-order-hold model (controller.design_model = zoh,
// controller.hpp) against closed forms written here from the channel's double integrator.
#define BOOST_TEST_MODULE zoh_design
#include <boost/test/unit_test.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>
#include <unistd.h>

#include "vtolverify/analysis/linear/admissibility.hpp"
#include "vtolverify/analysis/proofs/certificate.hpp"
#include "vtolverify/cli/cli.hpp"
#include "vtolverify/model/controller.hpp"
#include "vtolverify/sim/simulator.hpp"

using namespace vtol;

namespace {

// A flight in which z and psi are decoupled from everything else: x_d = y_d = 0 and
// phi = theta = 0 throughout (phi_d = theta_d = 0, no torque on roll or pitch, so
// cos(phi) cos(theta) = 1 and the drifts w f vanish). z climbs 0 -> 2 m over [0, 2] s from a
// 0.3 m offset, psi starts at 0.05 rad with 0.3 rad/s; constant disturbances
// delta_z = 0.05 m/s^2, delta_psi = 0.03 rad/s^2.
Scenario decoupled(PlantKind plant, DesignModel design, ControllerType type, double t_s) {
  Scenario s;
  s.sim.plant = plant;
  s.sim.t_s = t_s;
  s.sim.T = 3.0;
  s.controller.type = type;
  s.controller.design_model = design;
  s.controller.feedforward = Feedforward::consistent;
  s.controller.saturation.enabled = false;
  s.mission = Mission{};
  s.mission.axes[2].segments = {{0.0, 2.0, 2.0}};
  s.initial_state[kZ] = 0.3;
  s.initial_state[kPsi] = 0.05;
  s.initial_state[kPsiDot] = 0.3;
  for (int c = 0; c < 4; ++c) s.disturbance.ch[c] = ChannelDisturbance{};
  s.disturbance.ch[kChZ].kind = DistKind::constant;
  s.disturbance.ch[kChZ].amplitude = 0.05;
  s.disturbance.ch[kChPsi].kind = DistKind::constant;
  s.disturbance.ch[kChPsi].amplitude = 0.03;
  return s;
}

// S(k+1) of one channel q_ddot = a(k) + delta over one sample, the acceleration a(k) held,
// written from the double integrator (not from the controller): with e = q - r,
// e_dot = q_dot - r_dot and the references' next values r1, r1_dot,
//   exact ZOH:  q(k+1) = q + t_s q_dot + t_s^2 (a + delta) / 2, q_dot(k+1) = q_dot + t_s (a + delta)
//   Euler:      q(k+1) = q + t_s q_dot,                         q_dot(k+1) = q_dot + t_s (a + delta)
// and S(k+1) = lambda (q(k+1) - r1) + q_dot(k+1) - r1_dot. The test feeds it the logged
// state and the applied input's acceleration.
double next_S(bool zoh_plant, double lambda, double t_s, double q, double q_dot, double acc,
              double r1, double r1_dot) {
  const double q1 = q + t_s * q_dot + (zoh_plant ? t_s * t_s * acc / 2.0 : 0.0);
  return lambda * (q1 - r1) + (q_dot + t_s * acc) - r1_dot;
}

double sigma(ControllerType t, double S) { return t == ControllerType::dtqsmc ? std::tanh(S) : sgn(S); }

struct Residual {
  double law = 0.0;     // max |S(k+1) - reaching law (36) with the disturbance's term|
  double model = 0.0;   // max |S(k+1) - next_S of the plant flown|
};

// The worst residuals over a flight: against the reaching law S(k+1) = k1 S - t_s k2 sigma(S)
// + t_s beta_p delta, beta_p = 1 + lambda t_s / 2 on the hybrid plant (the constant delta
// integrated exactly) and 1 on Euler; and against next_S.
Residual residual(const Scenario& s, int c) {
  const Trajectory traj = simulate(s);
  BOOST_TEST_REQUIRE(traj.status == RunStatus::ok);
  const Gains& G = s.controller.gains;
  const double t_s = s.sim.t_s, lam = G.lambda[c];
  const bool hybrid = s.sim.plant == PlantKind::hybrid;
  const double delta = s.disturbance.ch[c].amplitude;
  const double beta_p = hybrid ? 1.0 + lam * t_s / 2.0 : 1.0;
  const int q = c == kChZ ? kZ : kPsi, qd = c == kChZ ? kZDot : kPsiDot;
  Residual r;
  for (std::size_t k = 0; k + 1 < traj.samples.size(); ++k) {
    const Sample& a = traj.samples[k];
    const double S = a.ctrl.S[c], S1 = traj.samples[k + 1].ctrl.S[c];
    const double law = G.k1[c] * S - t_s * G.k2[c] * sigma(s.controller.type, S) + t_s * beta_p * delta;
    r.law = std::max(r.law, std::abs(S1 - law));
    const double acc = (c == kChZ ? -s.plant.g + a.ctrl.u_applied[kUt] / s.plant.m
                                  : a.ctrl.u_applied[kTauPsi] / s.plant.I_z) + delta;
    const double r1 = c == kChZ ? traj.samples[k + 1].ref[2].pos : 0.0;
    const double r1_dot = c == kChZ ? traj.samples[k + 1].ref[2].vel : 0.0;
    r.model = std::max(r.model, std::abs(S1 - next_S(hybrid, lam, t_s, a.X[q], a.X[qd], acc, r1, r1_dot)));
    // The decoupling the scenario relies on: roll and pitch stay exactly at rest.
    BOOST_TEST_REQUIRE(a.X[kPhi] == 0.0);
    BOOST_TEST_REQUIRE(a.X[kTheta] == 0.0);
  }
  return r;
}

}  // namespace

// The zoh law on the hybrid plant obeys the reaching law to the integrator's tolerance. The
// states are of size |z| <= 2 m, |S| <= 50 * 0.3 = 15 m/s; CVODE at rtol = atol = 1e-12 over
// one sample leaves errors of ~1e-12 in q, q_dot, so lambda ~1e2 times that is ~1e-10 in S.
// Measured: 2.6e-10 (z), 1.7e-10 (psi), equal to the residual against the exact ZOH step
// (so it is the integrator's). Bound 1e-9.
BOOST_AUTO_TEST_CASE(zoh_law_obeys_the_reaching_law_on_the_true_plant) {
  for (ControllerType type : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
    for (double t_s : {0.001, 0.005, 0.0125}) {
      const Scenario s = decoupled(PlantKind::hybrid, DesignModel::zoh, type, t_s);
      for (int c : {kChZ, kChPsi}) {
        const Residual r = residual(s, c);
        BOOST_TEST(r.law <= 1e-9, to_string(type) << " t_s " << t_s << " " << kChannelNames[c] << ": " << r.law);
        // The plant flown is the exact ZOH integrator (a check of the comparison itself).
        BOOST_TEST(r.model <= 1e-9, "model residual " << r.model);
      }
    }
  }
}

// The Euler law obeys it on the Euler plant (round-off: 64 ulps of lambda * 16, as in
// test_controller.cpp) and misses it on the hybrid plant by the held acceleration's
// t_s^2 / 2 term: lambda t_s / 2 times t_s a, of order 1 in the reaching phase (measured
// 1.9 m/s for z, 2.4 rad/s for psi; the zoh law on the Euler plant 1.7, 1.5). Bound: > 0.1.
BOOST_AUTO_TEST_CASE(euler_law_obeys_it_only_on_the_euler_model) {
  const double t_s = 0.005;
  for (int c : {kChZ, kChPsi}) {
    const double lam = Gains::paper84().lambda[c];
    const Residual eu = residual(decoupled(PlantKind::euler, DesignModel::euler, ControllerType::dtqsmc, t_s), c);
    BOOST_TEST(eu.law <= 64 * 2.2e-16 * lam * 16.0, kChannelNames[c] << ": " << eu.law);
    const Residual hy = residual(decoupled(PlantKind::hybrid, DesignModel::euler, ControllerType::dtqsmc, t_s), c);
    BOOST_TEST(hy.law > 0.1, kChannelNames[c] << ": " << hy.law);
    BOOST_TEST(hy.model <= 1e-9);
    // And the zoh law misses it on the Euler plant (the design model is what decides).
    const Residual ze = residual(decoupled(PlantKind::euler, DesignModel::zoh, ControllerType::dtqsmc, t_s), c);
    BOOST_TEST(ze.law > 0.1, kChannelNames[c] << ": " << ze.law);
  }
}

// (33) for the zoh design at a hand-computed state (the Euler version is in
// test_controller.cpp): u = -m / (t_s beta cos(phi) cos(theta)) * B_z with
// B_z = lambda e + (t_s lambda + 1) e_dot + FF + t_s (beta (-g) - k1 S / t_s + k2 tanh S),
// beta = 1 + 0.01 * 50 / 2 = 1.25, and FF as printed = beta (r1_dot - r_dot) / t_s.
BOOST_AUTO_TEST_CASE(thrust_law_at_a_hand_computed_state) {
  PlantParams p;
  ControllerConfig cfg;  // paper84, tanh, as-printed
  cfg.saturation.enabled = false;
  cfg.design_model = DesignModel::zoh;
  Controller ctl(cfg, p, 0.01);
  StateVec X = StateVec::Zero();
  X[kZ] = 0.3;
  X[kZDot] = -0.2;
  X[kPhi] = 0.1;
  X[kTheta] = -0.05;
  std::array<AxisSample, 3> r0{}, r1{};
  r0[2] = {0.5, 0.1, 0.0};
  r1[2] = {0.501, 0.102, 0.0};
  const ControlOutput out = ctl.step(X, r0, r1);
  const double S = -10.3, beta = 1.25;
  const double B = 50 * -0.2 + 1.5 * -0.3 + beta * 0.002 / 0.01 +
                   0.01 * (beta * -9.81 - (-1e-5 / 0.01) * S + 1.0 * std::tanh(S));
  const double u = -3.0 / (0.01 * beta * std::cos(0.1) * std::cos(-0.05)) * B;
  // About ten terms of size <= 12, then a division: relative 1e-13 (as the Euler test).
  BOOST_TEST(std::abs(out.u_cmd[kUt] - u) <= 1e-13 * std::abs(u));
  // The torques of a channel at rest on its reference with zero drift are zero.
  BOOST_TEST(out.u_cmd[kTauPsi] == 0.0);
}

// The linearised loops of the zoh design (admissibility.hpp) have the eigenvalues derived
// there: on the ZOH model c = k1 - t_s k2 and (2 - t_s lambda) / (2 + t_s lambda); on the
// Euler model the Euler design has c and 1 - t_s lambda. The reaching eigenvalue of the zoh
// design under ZOH is the Euler design's on the Euler model; the radii agree where |c|
// dominates both surface eigenvalues. Tolerance 1e-12: eigenvalues of a 2x2 with entries of
// order 1..1e2 t_s, a few hundred rounding units.
BOOST_AUTO_TEST_CASE(spectral_radius_closed_forms) {
  for (const Gains& G : {Gains::paper84(), Gains::paper86()}) {
    for (double t_s : {0.001, 0.005, 0.01, 0.0125}) {
      for (int c = 0; c < 4; ++c) {
        const double k1 = G.k1[c], k2 = G.k2[c], lam = G.lambda[c], u = t_s * lam;
        const double cc = k1 - t_s * k2, surf_zoh = (2.0 - u) / (2.0 + u), surf_euler = 1.0 - u;
        Eigen::Vector2cd ev = Eigen::EigenSolver<Eigen::Matrix2d>(
            zoh_closed_loop(k1, k2, lam, t_s, DesignModel::zoh), false).eigenvalues();
        const double d1 = std::abs(ev[0] - cc) + std::abs(ev[1] - surf_zoh);
        const double d2 = std::abs(ev[1] - cc) + std::abs(ev[0] - surf_zoh);
        BOOST_TEST(std::min(d1, d2) <= 1e-12, "t_s " << t_s << " " << kChannelNames[c]);
        const double rho_zoh = spectral_radius(zoh_closed_loop(k1, k2, lam, t_s, DesignModel::zoh));
        const double rho_eu = spectral_radius(euler_closed_loop(k1, k2, lam, t_s, DesignModel::euler));
        BOOST_TEST(std::abs(rho_zoh - std::max(std::abs(cc), std::abs(surf_zoh))) <= 1e-12);
        BOOST_TEST(std::abs(rho_eu - std::max(std::abs(cc), std::abs(surf_euler))) <= 1e-12);
        if (std::abs(cc) >= std::max(std::abs(surf_zoh), std::abs(surf_euler))) {
          BOOST_TEST(std::abs(rho_zoh - rho_eu) <= 1e-12);
        }
        // The certificate's map in (S, e) is the same loop (similar matrices).
        const ChannelSums cs = channel_sums(lam, k1, k2, t_s, false, CertifyOptions{}, DesignModel::zoh);
        BOOST_TEST(std::abs(cs.spectral_radius - rho_zoh) <= 1e-12);
      }
    }
  }
}

// The radius under ZOH of the zoh design is that of a simulated linear loop: the
// double integrator under ZOH driven by the linearised law, 400 samples from e = 1e-3,
// e_dot = 0, grows or decays as rho^k (ratio of successive norms at the end).
BOOST_AUTO_TEST_CASE(zoh_design_loop_against_its_simulation) {
  const Gains G = Gains::paper84();
  const double t_s = 0.01;
  for (int c = 0; c < 4; ++c) {
    const double lam = G.lambda[c], cc = G.k1[c] - t_s * G.k2[c], beta = 1.0 + lam * t_s / 2.0;
    double e = 1e-3, ed = 0.0, prev = 0.0, now = 0.0;
    for (int k = 0; k < 400; ++k) {
      const double S = lam * e + ed;
      const double w = (cc * S - lam * e - (1.0 + t_s * lam) * ed) / (t_s * beta);  // held
      e += t_s * ed + t_s * t_s * w / 2.0;
      ed += t_s * w;
      prev = now;
      now = std::hypot(lam * e, ed);
    }
    const double rho = spectral_radius(zoh_closed_loop(G.k1[c], G.k2[c], lam, t_s, DesignModel::zoh));
    // After 400 steps the dominant mode leads the other by (rho2 / rho)^400 < 1e-6 here,
    // except where the two are close; 1e-3 relative covers the transient.
    BOOST_TEST(std::abs(now / prev - rho) <= 1e-3 * rho, kChannelNames[c] << ": " << now / prev << " vs " << rho);
  }
}

// The zoh design's consistent prediction of the attitude references (controller.hpp): x, y
// advance as the double integrator under the held thrust, x + t_s x_dot + t_s^2 x_ddot / 2,
// with x_ddot, y_ddot from (1), (2) at the sample; then (25), (26). Evaluated here by hand.
BOOST_AUTO_TEST_CASE(zoh_prediction_of_the_attitude_reference) {
  const Gains G = Gains::paper84();
  const PlantParams p;
  StateVec X = StateVec::Zero();
  X[kX] = 1.0;
  X[kXDot] = 0.5;
  X[kY] = -1.0;
  X[kYDot] = 0.2;
  X[kPhi] = 0.1;
  X[kTheta] = -0.05;
  X[kPsi] = 0.2;
  const double t_s = 0.01, u_t = 30.0;
  const AxisSample xr{1.2, 0.4, 0.0}, yr{-0.9, 0.1, 0.0};
  const double xdd = (std::cos(0.1) * std::sin(-0.05) * std::cos(0.2) + std::sin(0.1) * std::sin(0.2)) * u_t / p.m;
  const double ydd = (std::cos(0.1) * std::sin(-0.05) * std::sin(0.2) - std::sin(0.1) * std::cos(0.2)) * u_t / p.m;
  const double ex1 = 1.0 + t_s * 0.5 + t_s * t_s * xdd / 2.0 - 1.2, exd1 = 0.5 + t_s * xdd - 0.4;
  const double ey1 = -1.0 + t_s * 0.2 + t_s * t_s * ydd / 2.0 + 0.9, eyd1 = 0.2 + t_s * ydd - 0.1;
  const std::array<double, 2> zoh = predict_attitude_reference(G, p, VelocityError::measured, DesignModel::zoh, t_s, X,
                                                               u_t, xr, yr, 0.0, 0.0);
  // A handful of operations on values of order 1: 1e-15.
  BOOST_TEST(std::abs(zoh[0] - (G.lambda_y1 * ey1 + G.lambda_y2 * eyd1)) <= 1e-15);
  BOOST_TEST(std::abs(zoh[1] - (-G.lambda_x1 * ex1 - G.lambda_x2 * exd1)) <= 1e-15);
  // The Euler prediction differs by lambda_x1 t_s^2 x_ddot / 2 (here about 2e-4 rad).
  const std::array<double, 2> eu = predict_attitude_reference(G, p, VelocityError::measured, DesignModel::euler, t_s,
                                                              X, u_t, xr, yr, 0.0, 0.0);
  BOOST_TEST(std::abs((zoh[1] - eu[1]) - (-G.lambda_x1 * t_s * t_s * xdd / 2.0)) <= 1e-15);
}

// The certificate of the zoh design on psi (I_x = I_y: no drift; psi_d = 0: no reference
// inputs) is a closed form: the map is S(k+1) = kappa S + n(S) + D with
// D = int_0^t_s (1 + lambda s) delta, so the band is (d t_s beta + n) / (1 - |kappa|),
// n = t_s k2 (b - tanh b) at the band b (certificate.hpp). A bang-bang disturbance
// delta(k) = d sgn(kappa^(K-1-k)) attains it at sample K to |kappa|^K; the flight never
// exceeds the certificate.
BOOST_AUTO_TEST_CASE(zoh_certificate_on_psi_is_the_closed_form_and_attained) {
  Scenario s;
  s.sim.t_s = 0.005;
  s.sim.T = 1.0;
  s.controller.design_model = DesignModel::zoh;
  s.controller.feedforward = Feedforward::consistent;
  const Gains G = s.controller.gains;
  const double t_s = s.sim.t_s, d = s.disturbance.ch[kChPsi].amplitude, lam = G.lambda[kChPsi];
  const double kappa = G.k1[kChPsi] - t_s * G.k2[kChPsi], beta = 1.0 + lam * t_s / 2.0;
  const long K = 120;
  auto table = std::make_shared<DisturbanceTable>();
  table->t_s = t_s;
  for (long k = 0; k < K; ++k) {
    const double sign = (K - 1 - k) % 2 == 0 || kappa > 0 ? 1.0 : -1.0;  // sgn(kappa^(K-1-k))
    table->rows.push_back({0.0, 0.0, 0.0, d * sign});
  }
  s.disturbance.table = table;
  s.disturbance.ch[kChPsi].kind = DistKind::table;
  double b = d * t_s * beta / (1.0 - std::abs(kappa));
  for (int i = 0; i < 3; ++i) b = (d * t_s * beta + t_s * G.k2[kChPsi] * (b - std::tanh(b))) / (1.0 - std::abs(kappa));
  const Certificate cert = certify(s, {kChPsi});
  BOOST_TEST_REQUIRE(cert.channels.size() == 1u);
  BOOST_TEST_REQUIRE(cert.channels[0].status == "certified", cert.channels[0].reason);
  // The tail (||A^M|| <= 1e-12) and the outward rounding: 1e-10 relative.
  BOOST_TEST(std::abs(*cert.channels[0].band - b) <= 1e-10 * b, *cert.channels[0].band << " vs " << b);
  const Trajectory traj = simulate(s);
  BOOST_TEST_REQUIRE(traj.status == RunStatus::ok);
  double worst = 0.0;
  for (const Sample& smp : traj.samples) worst = std::max(worst, std::abs(smp.ctrl.S[kChPsi]));
  BOOST_TEST(worst <= *cert.channels[0].band);
  // Attained at K: 1 - |kappa|^K ~ 1 - 1e-33, less the integrator's 1e-10 (above): 1e-6.
  BOOST_TEST(std::abs(traj.samples[static_cast<std::size_t>(K)].ctrl.S[kChPsi]) >= (1.0 - 1e-6) * b);
}

// The scenario key controller.design_model: "zoh" and "euler" are read, anything else is
// bad input naming the key.
BOOST_AUTO_TEST_CASE(scenario_key_design_model) {
  const std::string dir = std::filesystem::temp_directory_path().string();
  auto load = [&](const std::string& value) {
    const std::string path = dir + "/vtolverify-zoh-design-" + std::to_string(::getpid()) + ".toml";
    std::ofstream(path) << "[controller]\ndesign_model = \"" << value << "\"\n";
    KeyOrigins origins;
    return load_scenario(path, Scenario{}, origins);
  };
  BOOST_TEST((load("zoh").controller.design_model == DesignModel::zoh));
  BOOST_TEST((load("euler").controller.design_model == DesignModel::euler));
  BOOST_TEST((Scenario{}.controller.design_model == DesignModel::euler));  // the paper's law by default
  try {
    load("tustin");
    BOOST_ERROR("a bad design_model was accepted");
  } catch (const ScenarioError& e) {
    BOOST_TEST(std::string(e.what()).find("design_model") != std::string::npos, e.what());
  }
}

// The report takes a scenario file that sets what its grid varies (a tuned.toml): the grid
// flies the paper's gain sets on the file's vehicle and the file's case is flown in section
// 5d; the same keys set by a flag are refused (exit 2). Validated with check_cli (no work).
BOOST_AUTO_TEST_CASE(report_takes_a_file_with_gains_and_refuses_the_flag) {
  const std::string path = std::filesystem::temp_directory_path().string() + "/vtolverify-zoh-report-" +
                           std::to_string(::getpid()) + ".toml";
  std::ofstream(path) << "[simulation]\nt_s = 0.004\n[controller]\ndesign_model = \"zoh\"\n[gains]\nk_phi2 = 3\n";
  auto check = [](std::vector<std::string> args) {
    std::vector<const char*> argv = {"vtolverify"};
    for (const std::string& a : args) argv.push_back(a.c_str());
    return check_cli(static_cast<int>(argv.size()), argv.data());
  };
  BOOST_TEST(check({"report", "--config", path, "--out", "/tmp/vtolverify-zoh-report"}) == kExitOk);
  BOOST_TEST(check({"report", "--design-model", "zoh", "--out", "/tmp/vtolverify-zoh-report"}) == kExitBadInput);
  BOOST_TEST(check({"report", "--gain", "k_phi2=3", "--out", "/tmp/vtolverify-zoh-report"}) == kExitBadInput);
}

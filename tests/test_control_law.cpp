// The control-law interface (model/control_law.hpp) and the simulator's overload that flies
// it (sim/simulator.hpp): the paper's Controller through a factory, a user's wrapper of it
// under every effect, a user's law with a closed-form response, and the saturation rule.
#define BOOST_TEST_MODULE control_law
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <memory>
#include <stdexcept>

#include "vtolverify/model/control_law.hpp"
#include "vtolverify/model/design_model.hpp"
#include "vtolverify/output/run_output.hpp"
#include "vtolverify/sim/simulator.hpp"

using namespace vtol;

namespace {

// A user's class around the paper's law: it reaches the simulator only through ControlLaw.
class Forwarding : public ControlLaw {
 public:
  Forwarding(const Scenario& s, int& resets) : inner_(s.controller, s.model(), s.sim.t_s), resets_(resets) {}
  void reset() override {
    ++resets_;
    inner_.reset();
  }
  ControlOutput step(const StateVec& X, const std::array<AxisSample, 3>& ref_k,
                     const std::array<AxisSample, 3>& ref_k1) override {
    ControlOutput out = inner_.step(X, ref_k, ref_k1);
    out.u_applied = InputVec::Constant(1e9);  // the simulator must overwrite this
    return out;
  }

 private:
  Controller inner_;
  int& resets_;  // counts the calls of reset(), outliving the law
};

// Altitude hold by a PD law on z, level attitude, no torque: u_t = m (g + a_k),
// a_k = -k_p e_k - k_d e_dot_k. Under the zero-order hold the z channel of (1)-(6) with
// phi = theta = 0 and no disturbance is a double integrator with a_k held over the sample:
//   e(k+1) = e + h e_dot + (h^2 / 2) a_k,  e_dot(k+1) = e_dot + h a_k,
// whose closed-loop matrix [[1 - k_p h^2/2, h - k_d h^2/2], [-k_p h, 1 - k_d h]] has trace
// 2 - k_p h^2/2 - k_d h and determinant 1 - k_d h + k_p h^2/2 (by hand). Both vanish for
// k_p = 1/h^2, k_d = 3/(2h): deadbeat, the error is gone after two samples. From e(0) = e0
// at rest: e(1) = e0/2, e_dot(1) = -e0/h, e(2) = e_dot(2) = 0.
class DeadbeatHover : public ControlLaw {
 public:
  explicit DeadbeatHover(const Scenario& s) : m_(s.model().m), g_(s.model().g), h_(s.sim.t_s) {}
  void reset() override {}
  ControlOutput step(const StateVec& X, const std::array<AxisSample, 3>& ref_k,
                     const std::array<AxisSample, 3>&) override {
    const double k_p = 1.0 / (h_ * h_), k_d = 1.5 / h_;
    const double a = -k_p * (X[kZ] - ref_k[2].pos) - k_d * (X[kZDot] - ref_k[2].vel);
    ControlOutput out;
    out.u_cmd[kUt] = m_ * (g_ + a);
    out.S = sliding_variables({10.0, 10.0, 10.0, 10.0}, X, ref_k, out.att_d, out.att_d_dot);
    return out;
  }

 private:
  double m_, g_, h_;
};

// A law that asks for more than the actuators give.
class Greedy : public ControlLaw {
 public:
  void reset() override {}
  ControlOutput step(const StateVec&, const std::array<AxisSample, 3>&,
                     const std::array<AxisSample, 3>&) override {
    ControlOutput out;
    out.u_cmd = InputVec(1000.0, -5.0, 0.5, 3.0);
    return out;
  }
};

Scenario short_paper_flight() {
  Scenario s;  // the paper's case
  s.sim.T = 12.0;  // take-off and the start of the x/y manoeuvre
  s.sim.t_s = 0.005;
  return s;
}

}  // namespace

// The factory overload flies the paper's law exactly as simulate(s) does, on both plants.
BOOST_AUTO_TEST_CASE(paper_law_through_the_factory_is_bit_identical) {
  for (PlantKind plant : {PlantKind::hybrid, PlantKind::euler}) {
    Scenario s = short_paper_flight();
    s.sim.plant = plant;
    const std::string a = trajectory_csv(simulate(s));
    const std::string b = trajectory_csv(simulate(s, paper_control_law));
    BOOST_TEST(a == b);
    BOOST_TEST(a.size() > 1000u);
  }
}

// A second method: the Euler-plant loop written out by hand (controller, saturation, one
// step of (19)-(24)) gives the simulator's samples bit for bit.
BOOST_AUTO_TEST_CASE(paper_law_matches_a_hand_written_euler_loop) {
  Scenario s = short_paper_flight();
  s.sim.plant = PlantKind::euler;
  const Trajectory traj = simulate(s, paper_control_law);
  BOOST_TEST_REQUIRE(traj.status == RunStatus::ok);
  BOOST_TEST_REQUIRE(static_cast<long>(traj.samples.size()) == s.sample_count());
  Controller c(s.controller, s.model(), s.sim.t_s);
  Disturbance dist = s.disturbance;
  dist.realise(s.seed);
  StateVec X = s.initial_state;
  long mismatches = 0;
  for (const Sample& smp : traj.samples) {
    const double t = static_cast<double>(smp.k) * s.sim.t_s;
    const ControlOutput out = c.step(X, s.mission.at(t), s.mission.at(static_cast<double>(smp.k + 1) * s.sim.t_s));
    if (smp.X != X || smp.ctrl.u_applied != out.u_applied || smp.ctrl.S != out.S) ++mismatches;
    // sliding_variables' S is the law's, for the measured velocity error (the default).
    if (sliding_variables(s.controller.gains.lambda, X, smp.ref, out.att_d, out.att_d_dot) != out.S) ++mismatches;
    X = euler_step(X, s.controller.saturation.apply(out.u_cmd), dist.at(t), s.plant, s.sim.t_s);
  }
  BOOST_TEST(mismatches == 0);
  BOOST_TEST((traj.final_state == X));
}

// A user's class flies under every effect like the paper's law: delay, jitter, drops,
// sensor noise and the worst-case disturbance (which reads S). The simulator resets the
// law once and sets u_applied itself.
BOOST_AUTO_TEST_CASE(user_class_under_every_effect_is_bit_identical) {
  Scenario s = short_paper_flight();
  s.timing.delay = 0.3;
  s.timing.jitter = 0.1;
  s.timing.drop_probability = 0.05;
  s.sensor.noise_std = {1e-4, 1e-5, 1e-4, 1e-5};
  s.disturbance.ch[kChPhi] = ChannelDisturbance{DistKind::worst, 0.5, 1.0};
  s.seed = 7;
  int resets = 0;
  const Trajectory b = simulate(s, [&](const Scenario& sc) { return std::make_unique<Forwarding>(sc, resets); });
  const Trajectory a = simulate(s);
  BOOST_TEST_REQUIRE(a.status == RunStatus::ok);
  BOOST_TEST(a.dropped > 0);
  BOOST_TEST(trajectory_csv(a) == trajectory_csv(b));
  BOOST_TEST(resets == 1);
}

// The deadbeat hover law's response on the hybrid plant (CVODE) against its closed form.
BOOST_AUTO_TEST_CASE(deadbeat_hover_matches_its_closed_form) {
  Scenario s;
  s.sim.t_s = 0.01;
  s.sim.T = 0.5;
  s.disturbance = Disturbance{};  // none
  s.mission = Mission{};          // hold the origin
  const double e0 = 1e-3;         // m; a_0 = -10 m/s^2, a_1 = +10 m/s^2: u_t in [0, 60] N
  s.initial_state[kZ] = e0;
  const Trajectory traj = simulate(s, [](const Scenario& sc) { return std::make_unique<DeadbeatHover>(sc); });
  BOOST_TEST_REQUIRE(traj.status == RunStatus::ok);
  BOOST_TEST_REQUIRE(traj.samples.size() == 50u);
  const double h = s.sim.t_s;
  // CVODE at rtol = atol = 1e-12 over a polynomial (constant-acceleration) interval: the
  // states agree with the closed form far below 1e-9 m, m/s (the suite's convergence test
  // bounds the whole flight's position error by 1e-8).
  const double tol = 1e-9;
  BOOST_TEST(std::abs(traj.samples[1].X[kZ] - e0 / 2) < tol);
  BOOST_TEST(std::abs(traj.samples[1].X[kZDot] + e0 / h) < tol);
  for (std::size_t k = 2; k < traj.samples.size(); ++k) {
    BOOST_TEST_REQUIRE(std::abs(traj.samples[k].X[kZ]) < tol);
    BOOST_TEST_REQUIRE(std::abs(traj.samples[k].X[kZDot]) < tol);
  }
  for (const Sample& smp : traj.samples) {
    BOOST_TEST_REQUIRE((smp.ctrl.u_applied == smp.ctrl.u_cmd));  // never saturated
    BOOST_TEST_REQUIRE(smp.X[kPhi] == 0.0);                      // no torque, level
  }
  // S_z = lambda_z e + e_dot at k = 1, by hand: 10 e0/2 - e0/h.
  BOOST_TEST(std::abs(traj.samples[1].ctrl.S[kChZ] - (10.0 * e0 / 2 - e0 / h)) < 11 * tol);
}

// Saturation is the simulator's: s.controller.saturation on the law's u_cmd.
BOOST_AUTO_TEST_CASE(the_simulator_saturates_every_law) {
  Scenario s;
  s.sim.t_s = 0.01;
  s.sim.T = 0.03;
  s.sim.plant = PlantKind::euler;
  const Trajectory traj = simulate(s, [](const Scenario&) { return std::make_unique<Greedy>(); });
  BOOST_TEST_REQUIRE(traj.samples.size() == 3u);
  const InputVec u = traj.samples[0].ctrl.u_applied;
  BOOST_TEST(u[kUt] == 60.0);  // section IV: u_t <= 60 N, |tau| <= 2 N*m
  BOOST_TEST(u[kTauPhi] == -2.0);
  BOOST_TEST(u[kTauTheta] == 0.5);
  BOOST_TEST(u[kTauPsi] == 2.0);
  BOOST_TEST(traj.samples[0].ctrl.u_cmd[kUt] == 1000.0);
}

BOOST_AUTO_TEST_CASE(an_empty_factory_is_refused) {
  const Scenario s;
  BOOST_CHECK_THROW(simulate(s, ControlLawFactory{}), std::invalid_argument);
  BOOST_CHECK_THROW(simulate(s, [](const Scenario&) { return std::unique_ptr<ControlLaw>{}; }),
                    std::invalid_argument);
}

// The lane-parallel simulator against the scalar one. A one-lane (double) flight performs
// simulate()'s operations in its order, so with IntegratorKind::rk4 every logged state, S
// and input must be equal bit for bit, and so must the status, the failure time and the
// counts. A vector lane (AVX2 or AVX-512) performs the same operations, so it must equal
// them bit for bit too; and a run's values must not depend on which runs share its vector.
#define BOOST_TEST_MODULE lanes
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "lanes/recorder.hpp"
#include "vtolverify/sim/simulator.hpp"

using namespace vtol;
using namespace vtol::test;

namespace {

Scenario base(double T = 5.0) {
  Scenario s;  // the paper's case
  s.sim.T = T;
  s.sim.integrator = IntegratorKind::rk4;
  return s;
}

// Scenarios that between them use every branch of the loop and of the law.
std::vector<std::pair<std::string, Scenario>> variants() {
  std::vector<std::pair<std::string, Scenario>> v;
  v.emplace_back("paper", base());
  { Scenario s = base(); s.controller.type = ControllerType::dtsmc; v.emplace_back("dtsmc", s); }
  { Scenario s = base(); s.controller.feedforward = Feedforward::consistent; v.emplace_back("consistent", s); }
  { Scenario s = base(); s.controller.feedforward = Feedforward::consistent;
    s.controller.velocity_error = VelocityError::backward_difference; s.controller.design_model = DesignModel::zoh;
    v.emplace_back("consistent-bd-zoh", s); }
  { Scenario s = base(); s.controller.desired_rate = DesiredRate::zero; v.emplace_back("rate-zero", s); }
  { Scenario s = base(); s.sim.plant = PlantKind::euler; v.emplace_back("euler", s); }
  { Scenario s = base(); s.controller.saturation.enabled = false; v.emplace_back("no-saturation", s); }
  { Scenario s = base(); s.controller.saturation.tau_max = 0.05; v.emplace_back("hard-saturation", s); }
  { Scenario s = base(50.0); s.sim.t_s = 0.01; v.emplace_back("ts10ms-unstable", s); }
  { Scenario s = base(); s.seed = 7;
    for (auto& d : s.disturbance.ch) { d.kind = DistKind::random; d.omega = 5.0; }
    v.emplace_back("random", s); }
  { Scenario s = base(); for (auto& d : s.disturbance.ch) d.kind = DistKind::worst; v.emplace_back("worst", s); }
  { Scenario s = base(); s.disturbance.ch[0].kind = DistKind::constant; s.disturbance.ch[2].kind = DistKind::none;
    s.disturbance.ch[3].omega = 2.0; v.emplace_back("mixed", s); }
  { Scenario s = base(); auto t = std::make_shared<DisturbanceTable>(); t->t_s = s.sim.t_s;
    for (int k = 0; k < 3000; ++k) t->rows.push_back({0.1 * std::sin(0.01 * k), -0.05, 0.1 * ((k / 7) % 2 ? 1 : -1), 0.0});
    for (auto& d : s.disturbance.ch) { d.kind = DistKind::table; }
    s.disturbance.table = t; v.emplace_back("table", s); }
  { Scenario s = base(); s.seed = 11; s.timing.delay = 0.3; v.emplace_back("delay", s); }
  { Scenario s = base(); s.seed = 12; s.timing.jitter = 0.2; s.timing.drop_probability = 0.05; v.emplace_back("jitter-drop", s); }
  { Scenario s = base(); s.seed = 13; s.sensor.noise_std = {1e-3, 1e-4, 1e-3, 1e-4}; s.sensor.quantum = {0.0, 1e-5, 0.0, 0.0};
    v.emplace_back("sensor", s); }
  { Scenario s = base(); PlantParams m = s.plant; s.plant.m *= 1.1; s.plant.I_z *= 0.8; s.controller_model = m;
    v.emplace_back("mismatch", s); }
  { Scenario s = base(); s.sim.divergence_rate = 0.2; v.emplace_back("rate-limit", s); }  // diverged early
  return v;
}

std::vector<LaneRun> lane_runs(const std::vector<std::pair<std::string, Scenario>>& v) {
  std::vector<LaneRun> r;
  for (const auto& [name, s] : v) r.push_back(make_lane_run(s));
  return r;
}

}  // namespace

BOOST_AUTO_TEST_CASE(one_lane_equals_the_scalar_simulator_bit_for_bit) {
  const auto v = variants();
  const auto rec = fly_recorded<double>(lane_runs(v), 1);
  for (std::size_t i = 0; i < v.size(); ++i) {
    BOOST_TEST_CONTEXT(v[i].first) {
      const Trajectory t = simulate(v[i].second);
      const Recorded& r = rec[i];
      BOOST_TEST(to_string(r.outcome.status) == to_string(t.status));
      BOOST_TEST(r.outcome.fail_time == t.fail_time);
      BOOST_TEST(r.outcome.samples_logged == static_cast<long>(t.samples.size()));
      BOOST_TEST(r.outcome.dropped == t.dropped);
      BOOST_TEST(r.outcome.rhs_evals == t.solver.rhs_evals);
      BOOST_REQUIRE(r.X.size() == t.samples.size());
      long mismatched = 0;
      for (std::size_t k = 0; k < t.samples.size(); ++k) {
        const Sample& s = t.samples[k];
        for (int j = 0; j < kStateDim; ++j) mismatched += r.X[k][j] != s.X[j];
        for (int c = 0; c < kChannelCount; ++c) mismatched += r.S[k][c] != s.ctrl.S[c];
        for (int j = 0; j < kInputDim; ++j) mismatched += r.u[k][j] != s.ctrl.u_applied[j];
      }
      BOOST_TEST(mismatched == 0);
      if (t.status == RunStatus::ok) {
        for (int j = 0; j < kStateDim; ++j) BOOST_TEST(r.outcome.final_state[j] == t.final_state[j]);
      }
    }
  }
}

namespace {

bool identical(const Recorded& a, const Recorded& b) {
  if (a.X.size() != b.X.size() || a.outcome.status != b.outcome.status || a.outcome.fail_time != b.outcome.fail_time) {
    return false;
  }
  for (std::size_t k = 0; k < a.X.size(); ++k) {
    for (int i = 0; i < kStateDim; ++i) if (a.X[k][i] != b.X[k][i]) return false;
    if (a.S[k] != b.S[k] || a.u[k] != b.u[k]) return false;
  }
  return true;
}

}  // namespace

// Every vector width flies simulate()'s flight bit for bit: the loop's elementary functions
// are vtol::elem's IEEE-only algorithms (model/elementary.hpp) and no unit contracts a
// multiply-add, so 4 AVX2 lanes, 8 lanes as two AVX2 vectors and 8 AVX-512 lanes perform
// the one-lane flight's operations, which test 1 shows are simulate()'s. This includes the
// unstable 10-ms flight and the switching (sgn, worst-case) flights, where any last-bit
// difference would grow or flip a switch. Units the CPU lacks are skipped, by name.
BOOST_AUTO_TEST_CASE(vector_lanes_equal_the_scalar_flight_bit_for_bit) {
  const auto v = variants();
  const auto runs = lane_runs(v);
  const auto one = fly_recorded<double>(runs, 1);
  std::vector<std::pair<std::string, std::vector<Recorded>>> widths;
  if (cpu_has_avx2()) {
    widths.emplace_back("avx2 x4", fly_recorded_avx2(runs, 4));
    widths.emplace_back("avx2 x8", fly_recorded_avx2x2(runs, 8));
  } else {
    BOOST_TEST_MESSAGE("no AVX2+FMA on this CPU: its widths skipped");
  }
  if (cpu_has_avx512()) {
    widths.emplace_back("avx512 x8", fly_recorded_avx512(runs, 8));
  } else {
    BOOST_TEST_MESSAGE("no AVX-512F on this CPU: its width skipped");
  }
  for (const auto& [name, flown] : widths) {
    for (std::size_t i = 0; i < v.size(); ++i) {
      BOOST_TEST_CONTEXT(name << ", " << v[i].first) { BOOST_TEST(identical(flown[i], one[i])); }
    }
  }
}

// A run's values do not depend on the runs that share its vector, nor on the vector's width:
// each run alone in a vector, in vectors of 4 in the given order and in reverse order
// (other neighbours, other lane positions), and in vectors of 8 (two AVX2 vectors) give
// identical values, bit for bit.
BOOST_AUTO_TEST_CASE(a_lane_does_not_depend_on_its_neighbours) {
  if (!cpu_has_avx2()) return;
  const auto v = variants();
  const auto runs = lane_runs(v);
  std::vector<LaneRun> reversed(runs.rbegin(), runs.rend());
  const auto alone = fly_recorded_avx2(runs, 1);
  const auto four = fly_recorded_avx2(runs, 4);
  const auto rev = fly_recorded_avx2(reversed, 4);
  const auto eight = fly_recorded_avx2x2(runs, 8);
  const auto eight_rev = fly_recorded_avx2x2(reversed, 8);
  for (std::size_t i = 0; i < v.size(); ++i) {
    BOOST_TEST_CONTEXT(v[i].first) {
      BOOST_TEST(identical(alone[i], four[i]));
      BOOST_TEST(identical(alone[i], eight[i]));
      BOOST_TEST(identical(alone[i], eight_rev[v.size() - 1 - i]));
      BOOST_TEST(identical(alone[i], rev[v.size() - 1 - i]));
    }
  }
}

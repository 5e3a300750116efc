// The sampled-data loop: convergence in the integrator tolerance, determinism, the RK4
// floor against CVODE, and failures that stop cleanly.
#define BOOST_TEST_MODULE simulator
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <vector>

#include "vtolverify/output/run_output.hpp"
#include "vtolverify/sim/simulator.hpp"

using namespace vtol;

namespace {

// Largest |a - b| over all logged samples, for the state entries [first, last].
double max_state_diff(const Trajectory& a, const Trajectory& b, int first, int last) {
  double worst = 0.0;
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    for (int i = first; i <= last; ++i) {
      worst = std::max(worst, std::abs(a.samples[k].X[i] - b.samples[k].X[i]));
    }
  }
  return worst;
}

}  // namespace

// The default tolerances give a converged trajectory: tightening them 100x changes the
// logged states at t_s = 1 ms by less than 1e-8 (m, rad) and 3e-8 (m/s, rad/s) over the
// whole 50-s flight. Measured on the paper's flight: 2.5e-9 and 7.9e-9. The rates move
// more than the positions because phi_d_dot, theta_d_dot are backward differences of the
// outer loop's output, which amplify a position change by 1/t_s (errata E5).
BOOST_AUTO_TEST_CASE(default_tolerances_are_converged_at_1ms) {
  Scenario s;  // the paper's case, t_s = 1 ms
  Scenario tight = s;
  tight.solver.rtol = s.solver.rtol / 100;
  tight.solver.atol = s.solver.atol / 100;
  const Trajectory a = simulate(s), b = simulate(tight);
  BOOST_TEST_REQUIRE(a.status == RunStatus::ok);
  BOOST_TEST_REQUIRE(b.status == RunStatus::ok);
  BOOST_TEST_REQUIRE(a.samples.size() == 50000u);
  const double pos = max_state_diff(a, b, kX, kPsi), rate = max_state_diff(a, b, kXDot, kPsiDot);
  BOOST_TEST_MESSAGE("tolerance/100 changes positions by " << pos << ", rates by " << rate);
  BOOST_TEST(pos < 1e-8);
  BOOST_TEST(rate < 3e-8);
  // And the comparison can see a real change: 1e4 x looser tolerances move the states
  // by far more than the bound (measured ~1e-4 at 1e-8).
  Scenario loose = s;
  loose.solver.rtol = loose.solver.atol = 1e-8;
  BOOST_TEST(max_state_diff(a, simulate(loose), kX, kPsi) > 1e-7);
}

BOOST_AUTO_TEST_CASE(repeated_runs_are_bit_identical) {
  for (PlantKind plant : {PlantKind::hybrid, PlantKind::euler}) {
    for (ControllerType type : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
      Scenario s;
      s.sim.T = 15.0;  // through take-off and into the x/y manoeuvre
      s.sim.t_s = 0.005;
      s.sim.plant = plant;
      s.controller.type = type;
      const std::string a = trajectory_csv(simulate(s));
      const std::string b = trajectory_csv(simulate(s));
      BOOST_TEST(a == b);
      BOOST_TEST(a.size() > 1000u);
    }
  }
}

// One RK4 step per sample against CVODE at t_s = 1 ms. RK4's local error is
// O(t_s^5 |x^(5)|); with the held input the state is smooth within a sample, so the global
// difference stays small; measured 2.5e-9 m / rad on the paper's flight: bound 1e-8, far
// below the hybrid-vs-Euler difference the suite measures (~1e-3).
BOOST_AUTO_TEST_CASE(rk4_floor_agrees_with_cvode_at_1ms) {
  Scenario s;
  Scenario r = s;
  r.sim.integrator = IntegratorKind::rk4;
  const Trajectory a = simulate(s), b = simulate(r);
  BOOST_TEST_REQUIRE(b.status == RunStatus::ok);
  const double d = max_state_diff(a, b, kX, kPsi);
  BOOST_TEST_MESSAGE("RK4 vs CVODE: " << d);
  BOOST_TEST(d < 1e-8);
  BOOST_TEST(b.solver.rhs_evals == 4 * 50000);
}

BOOST_AUTO_TEST_CASE(hybrid_and_euler_differ_by_the_discretisation) {
  Scenario s;
  s.sim.t_s = 0.0125;
  Scenario e = s;
  e.sim.plant = PlantKind::euler;
  const Trajectory a = simulate(s), b = simulate(e);
  // Forward Euler's one-step error in position is t_s^2/2 |a| ~ 1e-4 m per sample at
  // 0.6 m/s^2; the loops keep it bounded but it cannot vanish.
  BOOST_TEST(max_state_diff(a, b, kX, kZ) > 1e-5);
  BOOST_TEST(a.solver.rhs_evals > 0);
  BOOST_TEST(b.solver.rhs_evals == 0);
}

BOOST_AUTO_TEST_CASE(diverging_gains_stop_with_a_named_status) {
  Scenario s;
  s.controller.gains.lambda[kChPhi] = -5.0;  // unstable sliding surface for phi
  const Trajectory t = simulate(s);
  BOOST_TEST(t.status == RunStatus::attitude_singularity);
  BOOST_TEST(t.message.find("at t=") != std::string::npos);
  BOOST_TEST(t.message.find("last good sample k=" + std::to_string(t.last_good_sample())) != std::string::npos);
  BOOST_TEST(t.samples.size() < 50000u);
  BOOST_TEST(t.samples.size() > 10u);
  for (const Sample& smp : t.samples) {
    BOOST_TEST_REQUIRE(smp.X.allFinite());
    BOOST_TEST_REQUIRE(std::abs(smp.X[kPhi]) < M_PI / 2);
  }
  // The fail time is the first sample that was not logged.
  BOOST_TEST(t.fail_time == static_cast<double>(t.samples.size()) * s.sim.t_s);
}

BOOST_AUTO_TEST_CASE(solver_failure_keeps_the_good_samples) {
  Scenario s;
  s.solver.max_steps = 1;  // CVODE cannot reach the end of the first interval
  const Trajectory t = simulate(s);
  BOOST_TEST(t.status == RunStatus::solver_failure);
  BOOST_TEST(t.message.find("CVODE") != std::string::npos);
  BOOST_TEST(t.samples.size() == 1u);  // sample 0 (state at t_0) is valid and kept
}

// ---- The loop allocates nothing per sample ------------------------------------------
// malloc, calloc and realloc are replaced in this executable and forward to glibc's own
// entry points; symbol interposition routes the shared libraries' calls (SUNDIALS,
// libstdc++'s operator new) through them too, so the count sees every heap allocation.
// The count during simulate() must not grow with the number of samples.
// Not in the sanitizer build: AddressSanitizer owns malloc there (its interceptors cannot
// coexist with these), and counts nothing of its own that this test could use.
#ifndef VTOLVERIFY_SANITIZED
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
}
namespace {
std::size_t g_allocations = 0;
}
extern "C" void* malloc(std::size_t n) {
  ++g_allocations;
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t m) {
  ++g_allocations;
  return __libc_calloc(n, m);
}
extern "C" void* realloc(void* p, std::size_t n) {
  ++g_allocations;
  return __libc_realloc(p, n);
}

BOOST_AUTO_TEST_CASE(no_heap_allocation_per_sample) {
  auto allocations_for = [](double T, PlantKind plant) {
    Scenario s;
    s.sim.T = T;
    s.sim.t_s = 0.001;
    s.sim.plant = plant;
    const std::size_t before = g_allocations;
    const Trajectory t = simulate(s);
    BOOST_TEST_REQUIRE(t.status == RunStatus::ok);
    return g_allocations - before;
  };
  for (PlantKind plant : {PlantKind::hybrid, PlantKind::euler}) {
    const std::size_t a = allocations_for(1.0, plant), b = allocations_for(4.0, plant);
    // 1000 vs 4000 samples: equal counts mean nothing is allocated per sample.
    BOOST_TEST(a == b, "allocations for 1000 samples: " << a << ", for 4000: " << b);
    BOOST_TEST(a > 0u);  // the counter sees the trajectory's reservation at least
  }
}
#endif  // VTOLVERIFY_SANITIZED

// Output numbers read back as the doubles computed (shortest round-trip form): awkward
// values, extremes and a sweep of pseudo-random ones, parsed by strtod, a second reader.
BOOST_AUTO_TEST_CASE(format_double_reads_back_exactly) {
  std::vector<double> v = {0.1 + 0.2, 1.0 / 3.0, -2.0 / 7.0, 1e-300, 1.7976931348623157e308, 4.9e-324, 123456789.0123456789};
  std::uint64_t x = 0x9e3779b97f4a7c15ULL;
  for (int i = 0; i < 1000; ++i) {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    v.push_back(static_cast<double>(x % 2000001) / 1000.0 - 1000.0 + static_cast<double>(x >> 40) * 1e-17);
  }
  for (double d : v) BOOST_TEST(std::strtod(format_double(d).c_str(), nullptr) == d, format_double(d));
}

// [controller_model]: the controller computes its law with the m, g and I it believes, the
// plant flies with the true ones. The laws b_c u_c = -B_c / t_s (controller.hpp) make the
// commanded inputs, at a state with zero body rates (so the gyroscopic drift, which depends
// on the believed I, is zero) and B_z containing t_s (-g):
//   u_t = m (g + L) / (cos phi cos theta),   tau_c = I_c L_c
// with L, L_c independent of m, g and I. So with believed m' = 1.5 m, g' = g + 0.5,
// I' = (2 I_x, 3 I_y, 0.5 I_z) the first sample commands
//   u_t' = 1.5 u_t + m' (g' - g) / (cos phi cos theta),   tau' = (2, 3, 0.5) tau.
BOOST_AUTO_TEST_CASE(controller_model_is_what_the_law_uses) {
  Scenario s;
  s.sim.T = 0.002;
  s.controller.saturation.enabled = false;
  s.initial_state[kPhi] = 0.05;
  s.initial_state[kTheta] = -0.04;
  s.initial_state[kPsi] = 0.03;
  s.initial_state[kZ] = -0.2;
  Scenario b = s;
  PlantParams believed = s.plant;
  believed.m *= 1.5;
  believed.g += 0.5;
  believed.I_x *= 2.0;
  believed.I_y *= 3.0;
  believed.I_z *= 0.5;
  b.controller_model = believed;
  const Trajectory ta = simulate(s), tb = simulate(b);
  BOOST_TEST_REQUIRE(ta.status == RunStatus::ok);
  BOOST_TEST_REQUIRE(tb.status == RunStatus::ok);
  const InputVec& ua = ta.samples[0].ctrl.u_cmd;
  const InputVec& ub = tb.samples[0].ctrl.u_cmd;
  const double cc = std::cos(0.05) * std::cos(-0.04);
  const double ut = 1.5 * ua[kUt] + believed.m * 0.5 / cc;
  // Each side is a product or sum of a few roundings: measured relative 1.6e-16 (thrust) and
  // 0 (torques, scaled by powers of two or 3); bound 1e-15.
  BOOST_TEST(std::abs(ub[kUt] - ut) <= 1e-15 * std::abs(ut), ub[kUt] << " vs " << ut);
  const double f[] = {2.0, 3.0, 0.5};
  BOOST_TEST_MESSAGE("controller_model: relative deviations " << (ub[kUt] - ut) / ut << " "
                     << (ub[kTauPhi] - 2 * ua[kTauPhi]) / ub[kTauPhi] << " " << (ub[kTauTheta] - 3 * ua[kTauTheta]) / ub[kTauTheta]
                     << " " << (ub[kTauPsi] - 0.5 * ua[kTauPsi]) / ub[kTauPsi]);
  for (int i = 0; i < 3; ++i) {
    BOOST_TEST_REQUIRE(std::abs(ua[kTauPhi + i]) > 1.0);  // the torques are not trivially zero
    BOOST_TEST(std::abs(ub[kTauPhi + i] - f[i] * ua[kTauPhi + i]) <= 1e-15 * std::abs(ub[kTauPhi + i]));
  }
}

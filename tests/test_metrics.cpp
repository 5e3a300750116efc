// Fitness (85) against hand computation.
#define BOOST_TEST_MODULE metrics
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <vector>

#include "vtolverify/analysis/metrics.hpp"

using namespace vtol;

BOOST_AUTO_TEST_CASE(fitness_by_hand) {
  const std::vector<double> desired = {3.0, 4.0};   // ||d|| = 5
  const std::vector<double> actual = {3.0, 3.0};    // ||d - a|| = 1
  const auto f = fitness_percent(desired, actual);
  BOOST_TEST_REQUIRE(f.has_value());
  BOOST_TEST(std::abs(*f - 80.0) <= 1e-12);         // 100 (1 - 1/5)
}

BOOST_AUTO_TEST_CASE(fitness_undefined_for_zero_reference) {
  const std::vector<double> zero = {0.0, 0.0, 0.0};
  const std::vector<double> actual = {1e-3, -2e-3, 0.0};
  BOOST_TEST(!fitness_percent(zero, actual).has_value());
}

BOOST_AUTO_TEST_CASE(metrics_of_a_constructed_trajectory) {
  Trajectory traj;
  for (int k = 0; k < 4; ++k) {
    Sample s;
    s.k = k;
    s.X = StateVec::Zero();
    s.ref = {};
    s.ref[2].pos = 1.0;                 // z_d = 1
    s.X[kZ] = (k % 2 == 0) ? 1.1 : 0.9; // |error| = 0.1 every sample
    s.ctrl.att_d = {0.0, 0.0, 0.0};
    traj.samples.push_back(s);
  }
  const Metrics m = compute_metrics(traj);
  BOOST_TEST(std::abs(m.rms_error[kTrZ] - 0.1) <= 1e-15);
  BOOST_TEST(std::abs(m.max_abs_error[kTrZ] - 0.1) <= 1e-15);
  // ||e|| = 0.2, ||z_d|| = 2 -> 90 %.
  BOOST_TEST_REQUIRE(m.fitness[kTrZ].has_value());
  BOOST_TEST(std::abs(*m.fitness[kTrZ] - 90.0) <= 1e-12);
  BOOST_TEST(!m.fitness[kTrX].has_value());   // x_d = 0 throughout
  BOOST_TEST(!m.fitness_average.has_value()); // so the average is undefined too
}

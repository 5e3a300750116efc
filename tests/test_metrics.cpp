// Fitness (85) against hand computation.
#define BOOST_TEST_MODULE metrics
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <vector>

#include "vtolverify/analysis/measures/metrics.hpp"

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

// Each tracked state against its own reference: phi against phi_d, theta against theta_d
// (distinct here, so exchanging them would change both fitnesses), x, y, z against the
// mission. Two samples:
//   phi_d = (0.1, -0.2), phi = (0.1, -0.1): ||e|| = 0.1, ||phi_d|| = sqrt(0.05): 100 (1 - 0.1 / 0.223607) = 55.2786
//   theta_d = (0.3, 0.4), theta = (0.3, 0.3): ||e|| = 0.1, ||theta_d|| = 0.5: 80
//   x_d = (1, 1), x = (1, 0.5): 100 (1 - 0.5 / sqrt 2) = 64.6447;  y_d = (0, 2), y = (0, 2): 100
//   z_d = (4, 3), z = (4, 2): 100 (1 - 1 / 5) = 80; average of the five: 75.9847
BOOST_AUTO_TEST_CASE(each_state_against_its_own_reference) {
  Trajectory traj;
  const double phi_d[] = {0.1, -0.2}, phi[] = {0.1, -0.1}, theta_d[] = {0.3, 0.4}, theta[] = {0.3, 0.3};
  const double x_d[] = {1, 1}, x[] = {1, 0.5}, y_d[] = {0, 2}, z_d[] = {4, 3}, z[] = {4, 2};
  for (int k = 0; k < 2; ++k) {
    Sample s;
    s.k = k;
    s.ctrl.att_d = {phi_d[k], theta_d[k], 0.0};
    s.X[kPhi] = phi[k];
    s.X[kTheta] = theta[k];
    s.ref[0].pos = x_d[k];
    s.ref[1].pos = y_d[k];
    s.ref[2].pos = z_d[k];
    s.X[kX] = x[k];
    s.X[kY] = y_d[k];
    s.X[kZ] = z[k];
    traj.samples.push_back(s);
  }
  const Metrics m = compute_metrics(traj);
  const double want[] = {100 * (1 - 0.1 / std::sqrt(0.05)), 80.0, 100 * (1 - 0.5 / std::sqrt(2.0)), 100.0, 80.0};
  const int idx[] = {kTrPhi, kTrTheta, kTrX, kTrY, kTrZ};
  double sum = 0.0;
  for (int i = 0; i < 5; ++i) {
    BOOST_TEST_REQUIRE(m.fitness[idx[i]].has_value());
    // Sums of two squares and a square root: a few ulps of 100 (1.4e-14 each); bound 7 ulps.
    BOOST_TEST(std::abs(*m.fitness[idx[i]] - want[i]) <= 1e-13, kTrackedNames[idx[i]] << ": " << *m.fitness[idx[i]]);
    sum += want[i];
  }
  BOOST_TEST_REQUIRE(m.fitness_average.has_value());
  BOOST_TEST(std::abs(*m.fitness_average - sum / 5) <= 1e-13);
  BOOST_TEST(std::abs(m.max_abs_error[kTrPhi] - 0.1) <= 1e-16);
  BOOST_TEST(std::abs(m.rms_error[kTrTheta] - 0.1 / std::sqrt(2.0)) <= 1e-16);
}

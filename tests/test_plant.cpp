// The right-hand side (1)-(6) against values computed by hand.
#define BOOST_TEST_MODULE plant
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <limits>

#include "vtolverify/model/plant.hpp"

using namespace vtol;

namespace {
constexpr double kEps = std::numeric_limits<double>::epsilon();
}

BOOST_AUTO_TEST_CASE(hover_is_an_equilibrium) {
  PlantParams p;
  StateVec X = StateVec::Zero();
  X[kX] = 1.0;  // position does not matter
  X[kZ] = 10.0;
  const InputVec U(p.m * p.g, 0.0, 0.0, 0.0);
  const StateVec dX = plant_rhs(X, U, DistVec::Zero(), p);
  // -g + (m g)/m: one rounding in m*g and one in the division, so a few ulps of g.
  for (int i = 0; i < kStateDim; ++i) BOOST_TEST(std::abs(dX[i]) <= 4 * kEps * p.g);
}

BOOST_AUTO_TEST_CASE(translational_accelerations_at_a_tilted_state) {
  PlantParams p;  // m = 3 kg
  StateVec X = StateVec::Zero();
  X[kPhi] = M_PI / 6;    // 30 deg
  X[kTheta] = M_PI / 4;  // 45 deg
  X[kPsi] = M_PI / 3;    // 60 deg
  X[kXDot] = 0.7;
  const InputVec U(30.0, 0.0, 0.0, 0.0);  // u_t/m = 10 m/s^2
  const DistVec d(0.25, 0.0, 0.0, 0.0);
  const StateVec dX = plant_rhs(X, U, d, p);
  // By hand: cos30 = sqrt3/2, sin30 = 1/2, cos45 = sin45 = sqrt2/2, cos60 = 1/2, sin60 = sqrt3/2.
  const double s2 = std::sqrt(2.0), s3 = std::sqrt(3.0);
  const double xdd = (s3 / 2 * s2 / 2 * 0.5 + 0.5 * s3 / 2) * 10.0;   // (1)
  const double ydd = (s3 / 2 * s2 / 2 * s3 / 2 - 0.5 * 0.5) * 10.0;   // (2)
  const double zdd = -9.81 + 0.25 + (s3 / 2 * s2 / 2) * 10.0;         // (3)
  // Tolerance: the two routes differ only by the rounding of sin/cos (1 ulp each) and a
  // handful of products, so 16 ulps of the magnitude (~10 m/s^2) is ample.
  const double tol = 16 * kEps * 10.0;
  BOOST_TEST(std::abs(dX[kXDot] - xdd) <= tol);
  BOOST_TEST(std::abs(dX[kYDot] - ydd) <= tol);
  BOOST_TEST(std::abs(dX[kZDot] - zdd) <= tol);
  BOOST_TEST(dX[kX] == 0.7);  // position derivative is the velocity, exactly
}

BOOST_AUTO_TEST_CASE(rotational_accelerations_with_gyroscopic_terms) {
  PlantParams p;
  p.I_x = 2.0;
  p.I_y = 3.0;
  p.I_z = 5.0;
  StateVec X = StateVec::Zero();
  X[kPhiDot] = 0.5;
  X[kThetaDot] = -2.0;
  X[kPsiDot] = 4.0;
  const InputVec U(0.0, 1.0, -3.0, 10.0);
  const DistVec d(0.0, 0.1, 0.2, -0.3);
  const StateVec dX = plant_rhs(X, U, d, p);
  // w_phi = (3-5)/2 = -1, f_phi = theta_dot psi_dot = -8  -> 8 + 0.1 + 1/2
  // w_theta = (5-2)/3 = 1, f_theta = phi_dot psi_dot = 2  -> 2 + 0.2 - 1
  // w_psi = (2-3)/5 = -0.2, f_psi = phi_dot theta_dot = -1 -> 0.2 - 0.3 + 2
  // Exact in binary except 0.1, 0.2, 0.3 and -0.2: a few ulps of the result.
  BOOST_TEST(std::abs(dX[kPhiDot] - 8.6) <= 8 * kEps * 8.6);
  BOOST_TEST(std::abs(dX[kThetaDot] - 1.2) <= 8 * kEps * 2.2);
  BOOST_TEST(std::abs(dX[kPsiDot] - 1.9) <= 8 * kEps * 2.3);
  BOOST_TEST(dX[kPhi] == 0.5);
  BOOST_TEST(dX[kTheta] == -2.0);
  BOOST_TEST(dX[kPsi] == 4.0);
}

BOOST_AUTO_TEST_CASE(table1_defaults_read_I_z_literally) {
  PlantParams p;
  BOOST_TEST(p.m == 3.0);
  BOOST_TEST(p.I_x == 3.0671);
  BOOST_TEST(p.I_z == 12.579e-3);  // "12.579 g.m^2" (errata E1)
}

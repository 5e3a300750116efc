// The hybrid integrator against closed-form zero-order-hold solutions.
#define BOOST_TEST_MODULE integrator
#include <boost/test/unit_test.hpp>

#include <cmath>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include "vtolverify/cvode_integrator.hpp"
#include "vtolverify/held_plant.hpp"

using namespace vtol;

namespace {

// dx/dt = A x + B u with u held: a damped oscillator (omega 3 rad/s, zeta 0.2).
class LinearSystem final : public OdeSystem {
 public:
  Eigen::Matrix2d A;
  Eigen::Vector2d B;
  double u = 0.0;
  LinearSystem() {
    A << 0.0, 1.0, -9.0, -1.2;
    B << 0.0, 1.0;
  }
  int dim() const override { return 2; }
  void rhs(double, const double* x, double* xdot) override {
    Eigen::Map<const Eigen::Vector2d> X(x);
    Eigen::Map<Eigen::Vector2d> dX(xdot);
    dX = A * X + B * u;
  }
};

}  // namespace

BOOST_AUTO_TEST_CASE(linear_system_matches_matrix_exponential_zoh) {
  LinearSystem sys;
  CvodeOptions opts;  // defaults: rtol = atol = 1e-10
  CvodeIntegrator cv(sys, opts);
  const double t_s = 0.01;
  // Exact ZOH discretisation from the augmented exponential expm([[A, B], [0, 0]] t_s).
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  M.topLeftCorner<2, 2>() = sys.A * t_s;
  M.topRightCorner<2, 1>() = sys.B * t_s;
  const Eigen::Matrix3d E = M.exp();
  const Eigen::Matrix2d Phi = E.topLeftCorner<2, 2>();
  const Eigen::Vector2d Gamma = E.topRightCorner<2, 1>();

  Eigen::Vector2d x(1.0, -0.5), x_exact = x;
  double worst = 0.0;
  for (int k = 0; k < 300; ++k) {
    sys.u = std::sin(0.37 * k) * 4.0;  // a new held input every sample
    const int flag = cv.advance(k * t_s, (k + 1) * t_s, x.data());
    BOOST_TEST_REQUIRE(flag == 0);
    x_exact = Phi * x_exact + Gamma * sys.u;
    worst = std::max(worst, (x - x_exact).cwiseAbs().maxCoeff());
  }
  // Per interval CVODE keeps the local error near rtol*|x| + atol ~ 1e-10 (|x| <= 1); the
  // damped system does not amplify it, so 300 intervals accumulate at most ~3e-8.
  BOOST_TEST(worst <= 3e-8, "worst error " << worst);
  BOOST_TEST(cv.stats().intervals == 300);
  BOOST_TEST(cv.stats().rhs_evals > 300);
}

// The true plant with zero angles and constant thrust is a constant-input double integrator
// in z; a torque with no other body rate gives one in phi; and the disturbance is evaluated
// at the integrator's time, so delta_z = a sin(w t) integrates in closed form.
BOOST_AUTO_TEST_CASE(plant_under_hold_matches_closed_forms) {
  PlantParams p;
  Disturbance d;  // none
  d.ch[kChZ] = {DistKind::sine, 0.4, 2.0};
  HeldPlant plant(p, d);
  CvodeIntegrator cv(plant, CvodeOptions{});
  const double a_thrust = 1.5;  // m/s^2 net of gravity
  const double tau = 0.3;       // N*m
  plant.hold(InputVec(p.m * (p.g + a_thrust), tau, 0.0, 0.0));

  StateVec X = StateVec::Zero();
  X[kZ] = 2.0;
  X[kZDot] = -1.0;
  X[kPhiDot] = 0.0;
  const double t0 = 3.0, h = 0.0125;
  const StateVec X0 = X;
  BOOST_TEST_REQUIRE(cv.advance(t0, t0 + h, X.data()) == 0);
  // phi(t) = phi0 + phi_dot0 h + tau / (2 I_x) h^2; theta, psi unchanged.
  const double alpha = tau / p.I_x;
  BOOST_TEST(std::abs(X[kPhi] - 0.5 * alpha * h * h) <= 1e-12);
  BOOST_TEST(std::abs(X[kPhiDot] - alpha * h) <= 1e-12);
  BOOST_TEST(X[kTheta] == 0.0);
  BOOST_TEST(X[kPsi] == 0.0);
  // z: thrust tilts with phi(t) inside the interval, so compare against the closed form
  // with cos(phi) ~ 1 - phi^2/2 (phi <= 3e-6 rad here, so its effect is < 1e-13).
  const double w = 2.0, A = 0.4, t1 = t0 + h;
  const double z_exact = X0[kZ] + X0[kZDot] * h + 0.5 * a_thrust * h * h +
                         (A / w) * std::cos(w * t0) * h - (A / (w * w)) * (std::sin(w * t1) - std::sin(w * t0));
  const double zd_exact = X0[kZDot] + a_thrust * h + (A / w) * (std::cos(w * t0) - std::cos(w * t1));
  // Tolerance: rtol 1e-10 on |z| ~ 2 m gives ~2e-10; the phi-tilt effect is < 1e-13.
  BOOST_TEST(std::abs(X[kZ] - z_exact) <= 1e-9);
  BOOST_TEST(std::abs(X[kZDot] - zd_exact) <= 1e-9);
  // Had the disturbance been frozen at t0 (Euler's reading), z_dot would differ by
  // about A w cos(w t0) h^2 / 2 = 3e-5: the test can tell the two apart.
  BOOST_TEST(std::abs(A * w * std::cos(w * t0) * h * h / 2) > 1e-6);
}

BOOST_AUTO_TEST_CASE(rk4_is_exact_for_a_constant_input_double_integrator) {
  PlantParams p;
  HeldPlant plant(p, Disturbance{});
  plant.hold(InputVec(p.m * (p.g + 2.0), 0.0, 0.0, 0.0));
  StateVec X = StateVec::Zero();
  X[kZDot] = 0.5;
  double work[5 * kStateDim];
  const double h = 0.01;
  rk4_step(plant, 0.0, h, X.data(), work);
  // RK4 integrates quadratics exactly; left is round-off of a few ulps of 5e-3 m.
  BOOST_TEST(std::abs(X[kZ] - (0.5 * h + 0.5 * 2.0 * h * h)) <= 1e-16);
  BOOST_TEST(std::abs(X[kZDot] - (0.5 + 2.0 * h)) <= 1e-14);
}

BOOST_AUTO_TEST_CASE(bad_tolerances_are_rejected) {
  LinearSystem sys;
  CvodeOptions opts;
  opts.rtol = -1.0;
  BOOST_CHECK_THROW(CvodeIntegrator(sys, opts), std::runtime_error);
}

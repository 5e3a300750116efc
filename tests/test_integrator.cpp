// The hybrid integrator against closed-form zero-order-hold solutions.
#define BOOST_TEST_MODULE integrator
#include <boost/test/unit_test.hpp>

#include <cmath>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include "vtolverify/sim/arkode_integrator.hpp"
#include "vtolverify/sim/cvode_integrator.hpp"
#include "vtolverify/sim/held_plant.hpp"

using namespace vtol;

namespace {

// dx/dt = A x + B u with u held: a damped oscillator (omega 3 rad/s, zeta 0.2).
class LinearSystem final : public OdeSystem {
 public:
  Eigen::Matrix2d A;
  Eigen::Vector2d B;
  double u = 0.0;
  long calls = 0;  // evaluations of the right-hand side, counted here
  LinearSystem() {
    A << 0.0, 1.0, -9.0, -1.2;
    B << 0.0, 1.0;
  }
  int dim() const override { return 2; }
  void rhs(double, const double* x, double* xdot) override {
    ++calls;
    Eigen::Map<const Eigen::Vector2d> X(x);
    Eigen::Map<Eigen::Vector2d> dX(xdot);
    dX = A * X + B * u;
  }
};

}  // namespace

BOOST_AUTO_TEST_CASE(linear_system_matches_matrix_exponential_zoh) {
  LinearSystem sys;
  CvodeOptions opts;  // defaults: rtol = atol = 1e-12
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
  // Per interval CVODE keeps the local error near rtol*|x| + atol ~ 2e-12 (|x| <= 1), with
  // its usual safety factor of ~10 in practice; the damped system does not amplify it, so
  // 300 intervals accumulate at most ~300 * 1e-11 = 3e-9. Measured 2.2e-10; bound 1e-9.
  BOOST_TEST_MESSAGE("linear ZOH: worst " << worst);
  BOOST_TEST(worst <= 1e-9, "worst error " << worst);
  BOOST_TEST(cv.stats().intervals == 300);
  // The evaluations CVODE reports, summed over its 300 re-initialisations, are those the
  // system saw.
  BOOST_TEST(cv.stats().rhs_evals == sys.calls);
  BOOST_TEST(sys.calls > 2 * 300);  // at least two per interval: the count is not trivially small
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
  const double t0 = 3.0, h = 0.0125;
  const StateVec X0 = X;
  BOOST_TEST_REQUIRE(cv.advance(t0, t0 + h, X.data()) == 0);
  // phi(t) = tau / (2 I_x) (t - t0)^2 (7.6e-6 rad at the end); theta, psi unchanged.
  const double alpha = tau / p.I_x;
  BOOST_TEST(std::abs(X[kPhi] - 0.5 * alpha * h * h) <= 1e-15);
  BOOST_TEST(std::abs(X[kPhiDot] - alpha * h) <= 1e-15);
  BOOST_TEST(X[kTheta] == 0.0);
  BOOST_TEST(X[kPsi] == 0.0);
  // z: the thrust tilts by cos(phi(t)) ~ 1 - phi^2/2 inside the interval; that changes
  // z_dot by at most a * phi^2 / 2 * h ~ 5e-13 and z by less. With rtol = 1e-12 on |z| ~ 2 m,
  // measured residuals 6.5e-13 in z, 1.9e-12 in z_dot: bounds 3e-12 and 1e-11.
  const double w = 2.0, A = 0.4, t1 = t0 + h;
  const double z_exact = X0[kZ] + X0[kZDot] * h + 0.5 * a_thrust * h * h +
                         (A / w) * std::cos(w * t0) * h - (A / (w * w)) * (std::sin(w * t1) - std::sin(w * t0));
  const double zd_exact = X0[kZDot] + a_thrust * h + (A / w) * (std::cos(w * t0) - std::cos(w * t1));
  BOOST_TEST_MESSAGE("closed forms: z " << std::abs(X[kZ] - z_exact) << " z_dot " << std::abs(X[kZDot] - zd_exact));
  BOOST_TEST(std::abs(X[kZ] - z_exact) <= 3e-12);
  BOOST_TEST(std::abs(X[kZDot] - zd_exact) <= 1e-11);
  // Had the disturbance been frozen at t0 (Euler's reading), z_dot would differ by
  // about A w cos(w t0) h^2 / 2 = 3e-5: the test can tell the two apart.
  BOOST_TEST(std::abs(A * w * std::cos(w * t0) * h * h / 2) > 1e-6);
}

// Many intervals, a new held thrust in each (no tilt): z follows the piecewise closed form
// across every input discontinuity.
BOOST_AUTO_TEST_CASE(plant_over_many_held_inputs_matches_piecewise_closed_form) {
  PlantParams p;
  Disturbance d;
  d.ch[kChZ] = {DistKind::cosine, 0.25, 3.0};
  HeldPlant plant(p, d);
  CvodeIntegrator cv(plant, CvodeOptions{});
  StateVec X = StateVec::Zero();
  double z = 0.0, zd = 0.0, worst = 0.0;
  const double h = 0.01, w = 3.0, A = 0.25;
  for (int k = 0; k < 200; ++k) {
    const double a = 2.0 * std::sin(0.7 * k);  // net acceleration held over [t_k, t_k+1)
    plant.hold(InputVec(p.m * (p.g + a), 0.0, 0.0, 0.0));
    const double t0 = k * h, t1 = (k + 1) * h;
    BOOST_TEST_REQUIRE(cv.advance(t0, t1, X.data()) == 0);
    // z'' = a + A cos(w t): integrate the cosine twice over the interval.
    z += zd * h + 0.5 * a * h * h + (A / (w * w)) * (std::cos(w * t0) - std::cos(w * t1)) -
         (A / w) * std::sin(w * t0) * h;
    zd += a * h + (A / w) * (std::sin(w * t1) - std::sin(w * t0));
    worst = std::max({worst, std::abs(X[kZ] - z), std::abs(X[kZDot] - zd)});
  }
  // 200 intervals of local error ~1e-12 (|z| <= 1 m): at most ~2e-10 (measured 3.2e-11).
  BOOST_TEST_MESSAGE("piecewise CVODE: worst " << worst);
  BOOST_TEST(worst <= 2e-10, "worst " << worst);
  BOOST_TEST(cv.stats().intervals == 200);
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

// ARKODE ERKStep against the same piecewise closed form as CVODE above: the held thrust
// changes every interval, the disturbance is a cosine at the integrator's time.
//   fixed rk4, one step per 10-ms interval: on z'' = a + A cos(w t) RK4 is Simpson's rule
//     for z_dot, local error h^5 max|d4f/dt4| / 2880 = 1e-10 * 0.25 * 81 / 2880 = 7e-13 per
//     step (the held, quadratic part is exact); over 200 steps at most 1.4e-10
//     (measured 4.7e-11). Bound 2e-10.
//   adaptive dormand-prince at rtol = atol = 1e-12: like CVODE, bound 2e-10.
// The counters: rk4 uses exactly 4 RHS evaluations and 1 step per interval.
BOOST_AUTO_TEST_CASE(arkode_matches_the_piecewise_closed_form) {
  for (bool adaptive : {false, true}) {
    PlantParams p;
    Disturbance d;
    d.ch[kChZ] = {DistKind::cosine, 0.25, 3.0};
    HeldPlant plant(p, d);
    ArkodeOptions o;
    if (adaptive) {
      o.adaptive = true;
      o.table = "dormand-prince";
      o.rtol = o.atol = 1e-12;
    }
    ArkodeIntegrator ark(plant, o);
    StateVec X = StateVec::Zero();
    double z = 0.0, zd = 0.0, worst = 0.0;
    const double h = 0.01, w = 3.0, A = 0.25;
    for (int k = 0; k < 200; ++k) {
      const double a = 2.0 * std::sin(0.7 * k);
      plant.hold(InputVec(p.m * (p.g + a), 0.0, 0.0, 0.0));
      const double t0 = k * h, t1 = (k + 1) * h;
      BOOST_TEST_REQUIRE(ark.advance(t0, t1, X.data()) == 0);
      z += zd * h + 0.5 * a * h * h + (A / (w * w)) * (std::cos(w * t0) - std::cos(w * t1)) -
           (A / w) * std::sin(w * t0) * h;
      zd += a * h + (A / w) * (std::sin(w * t1) - std::sin(w * t0));
      worst = std::max({worst, std::abs(X[kZ] - z), std::abs(X[kZDot] - zd)});
    }
    BOOST_TEST_MESSAGE("piecewise ARKODE adaptive=" << adaptive << ": worst " << worst);
    // Fixed RK4 steps of 10 ms: measured 4.7e-11, bound 2e-10; adaptive to its tolerance:
    // measured 6.4e-15, bound 5e-14.
    BOOST_TEST(worst <= (adaptive ? 5e-14 : 2e-10), "adaptive=" << adaptive << " worst " << worst);
    BOOST_TEST(ark.stats().intervals == 200);
    if (!adaptive) {
      BOOST_TEST(ark.stats().steps == 200);
      BOOST_TEST(ark.stats().rhs_evals == 800);
    }
  }
}

// Two implementations of classical RK4 (ERKStep with the tableau built in
// arkode_integrator.cpp, and rk4_step) must agree to round-off on a nonlinear state: a
// tilted, spinning body under thrust and torques. A wrong tableau entry would show at
// the h^2..h^4 level (>= 1e-10 here); operation order alone gives ~1e-16 per step
// (measured 3.6e-15 after 100 steps; bound 2e-14).
BOOST_AUTO_TEST_CASE(arkode_rk4_table_is_classical_rk4) {
  PlantParams p;
  HeldPlant plant(p, Disturbance::paper());
  ArkodeIntegrator ark(plant, ArkodeOptions{});
  StateVec Xa = StateVec::Zero();
  Xa[kPhi] = 0.3;
  Xa[kTheta] = -0.2;
  Xa[kPsiDot] = 2.0;
  Xa[kPhiDot] = 1.0;
  Xa[kXDot] = 1.0;
  StateVec Xr = Xa;
  double work[5 * kStateDim];
  const double h = 0.01;
  for (int k = 0; k < 100; ++k) {
    plant.hold(InputVec(35.0 + k * 0.1, 0.5, -0.3, 0.01));
    BOOST_TEST_REQUIRE(ark.advance(k * h, (k + 1) * h, Xa.data()) == 0);
    rk4_step(plant, k * h, h, Xr.data(), work);
  }
  BOOST_TEST_MESSAGE("ERKStep RK4 vs rk4_step: " << (Xa - Xr).cwiseAbs().maxCoeff());
  BOOST_TEST((Xa - Xr).cwiseAbs().maxCoeff() <= 2e-14);
  // And the comparison is sensitive: two steps of h/2 per interval (a different
  // truncation error, ~h^5 per step) are told apart: measured 8.2e-8.
  ArkodeOptions two;
  two.steps = 2;
  ArkodeIntegrator ark2(plant, two);
  StateVec X2 = StateVec::Zero();
  X2[kPhi] = 0.3;
  X2[kTheta] = -0.2;
  X2[kPsiDot] = 2.0;
  X2[kPhiDot] = 1.0;
  X2[kXDot] = 1.0;
  for (int k = 0; k < 100; ++k) {
    plant.hold(InputVec(35.0 + k * 0.1, 0.5, -0.3, 0.01));
    BOOST_TEST_REQUIRE(ark2.advance(k * h, (k + 1) * h, X2.data()) == 0);
  }
  BOOST_TEST_MESSAGE("two half steps vs one: " << (X2 - Xr).cwiseAbs().maxCoeff());
  BOOST_TEST((X2 - Xr).cwiseAbs().maxCoeff() > 1e-9);
}

BOOST_AUTO_TEST_CASE(arkode_rejects_bad_settings) {
  LinearSystem sys;
  ArkodeOptions o;
  o.table = "no-such-table";
  BOOST_CHECK_THROW(ArkodeIntegrator(sys, o), std::runtime_error);
  o.table = "rk4";
  o.adaptive = true;  // rk4 has no embedded error estimate
  BOOST_CHECK_THROW(ArkodeIntegrator(sys, o), std::runtime_error);
  o.table = "dormand-prince";
  o.rtol = -1.0;
  BOOST_CHECK_THROW(ArkodeIntegrator(sys, o), std::runtime_error);
}

#pragma once
// A first-order ODE system dx/dt = f(t, x) as the integrators see it. The held input of a
// zero-order hold is state of the system object, set between intervals; the right-hand
// side only reads it, so f is smooth within a sample.
#include <cstddef>

namespace vtol {

class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  /// Number of states.
  virtual int dim() const = 0;
  /// Writes f(t, x) into xdot (both of length dim()).
  virtual void rhs(double t, const double* x, double* xdot) = 0;
};

// Integrator work summed over all samples of a run.
struct SolverStats {
  long steps = 0;              // internal integrator steps
  long rhs_evals = 0;          // right-hand-side evaluations
  long err_test_fails = 0;     // local error test failures
  long nonlin_iters = 0;       // nonlinear (fixed-point) iterations
  long nonlin_conv_fails = 0;  // nonlinear convergence failures
  long intervals = 0;          // sample intervals integrated
  void add(const SolverStats& o);
};

/// One classical fourth-order Runge-Kutta step of size h from (t, x), in place.
/// Four right-hand-side evaluations; the floor against which CVODE's cost is measured.
/// \param work scratch of length 5 * sys.dim(), owned by the caller (no allocation here).
void rk4_step(OdeSystem& sys, double t, double h, double* x, double* work);

}  // namespace vtol

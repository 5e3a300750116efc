#include "vtolverify/sim/ode.hpp"

#include "vtolverify/sim/rk4.hpp"

namespace vtol {

void SolverStats::add(const SolverStats& o) {
  steps += o.steps;
  rhs_evals += o.rhs_evals;
  err_test_fails += o.err_test_fails;
  nonlin_iters += o.nonlin_iters;
  nonlin_conv_fails += o.nonlin_conv_fails;
  intervals += o.intervals;
}

void rk4_step(OdeSystem& sys, double t, double h, double* x, double* work) {
  const double half = 0.5 * h;
  auto stage = [&](int i, const double* xs, double* k) { sys.rhs(i == 0 ? t : (i == 3 ? t + h : t + half), xs, k); };
  rk4_stages(stage, sys.dim(), h, x, work);
}

}  // namespace vtol

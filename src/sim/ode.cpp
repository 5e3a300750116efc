#include "vtolverify/sim/ode.hpp"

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
  const int n = sys.dim();
  double* k1 = work;
  double* k2 = work + n;
  double* k3 = work + 2 * n;
  double* k4 = work + 3 * n;
  double* xs = work + 4 * n;
  sys.rhs(t, x, k1);
  for (int i = 0; i < n; ++i) xs[i] = x[i] + 0.5 * h * k1[i];
  sys.rhs(t + 0.5 * h, xs, k2);
  for (int i = 0; i < n; ++i) xs[i] = x[i] + 0.5 * h * k2[i];
  sys.rhs(t + 0.5 * h, xs, k3);
  for (int i = 0; i < n; ++i) xs[i] = x[i] + h * k3[i];
  sys.rhs(t + h, xs, k4);
  for (int i = 0; i < n; ++i) x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

}  // namespace vtol

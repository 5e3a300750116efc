#pragma once
// The classical fourth-order Runge-Kutta step, written once over the value type V: the
// scalar integrator (ode.hpp's rk4_step, V = double) and the lane simulator
// (sim/lane_kernel.hpp, V a vector of lanes) both call it, so their steps perform the same
// IEEE operations in the same order.
namespace vtol {

/// One step of size h (s) of x' = f(t, x), x of dimension n, in place. stage(i, xs, k)
/// writes f at stage i's time (0: t, 1 and 2: t + h/2, 3: t + h; the caller knows t) and
/// state xs into k. work holds 5 n values.
template <class V, class Stage>
void rk4_stages(Stage&& stage, int n, const V& h, V* x, V* work) {
  V* k1 = work;
  V* k2 = work + n;
  V* k3 = work + 2 * n;
  V* k4 = work + 3 * n;
  V* xs = work + 4 * n;
  const V half = 0.5 * h;
  stage(0, x, k1);
  for (int i = 0; i < n; ++i) xs[i] = x[i] + half * k1[i];
  stage(1, xs, k2);
  for (int i = 0; i < n; ++i) xs[i] = x[i] + half * k2[i];
  stage(2, xs, k3);
  for (int i = 0; i < n; ++i) xs[i] = x[i] + h * k3[i];
  stage(3, xs, k4);
  const V sixth = h / 6.0;
  for (int i = 0; i < n; ++i) x[i] += sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

}  // namespace vtol

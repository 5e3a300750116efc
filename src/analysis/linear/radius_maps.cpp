#include "vtolverify/analysis/linear/radius_maps.hpp"

namespace vtol {

RadiusSweep radius_sweep(double k1, double k2, double lambda, double step, int count) {
  RadiusSweep out;
  for (int i = 1; i <= count; ++i) {
    const double ts = step * i;
    out.ts.push_back(ts);
    out.euler.push_back(spectral_radius(euler_closed_loop(k1, k2, lambda, ts)));
    out.zoh.push_back(spectral_radius(zoh_closed_loop(k1, k2, lambda, ts)));
  }
  return out;
}

RadiusMap radius_map(double lambda, double t_s, const GainRectangle& a) {
  RadiusMap out{a, {}};
  for (int j = 0; j <= a.k2_steps; ++j) {
    for (int i = 0; i <= a.k1_steps; ++i) {
      const double k1 = a.k1_min + (a.k1_max - a.k1_min) * i / a.k1_steps, k2 = a.k2_max * j / a.k2_steps;
      out.points.push_back({k1, k2, spectral_radius(zoh_closed_loop(k1, k2, lambda, t_s))});
    }
  }
  return out;
}

std::vector<std::array<double, 2>> radius_boundary(double lambda, double t_s, LoopModel model, const GainRectangle& a) {
  auto rho = [&](double k1, double k2) {
    return spectral_radius(model == LoopModel::zoh ? zoh_closed_loop(k1, k2, lambda, t_s)
                                                   : euler_closed_loop(k1, k2, lambda, t_s)) - 1.0;
  };
  std::vector<std::array<double, 2>> out;
  const double width = a.k1_max - a.k1_min;
  for (int j = 0; j <= a.k2_steps; ++j) {
    const double k2 = a.k2_max * j / a.k2_steps;
    for (int i = 0; i < a.k1_steps; ++i) {
      double lo = a.k1_min + width * i / a.k1_steps, hi = a.k1_min + width * (i + 1) / a.k1_steps;
      if ((rho(lo, k2) < 0) == (rho(hi, k2) < 0)) continue;
      for (int it = 0; it < 50; ++it) {
        const double mid = 0.5 * (lo + hi);
        ((rho(mid, k2) < 0) == (rho(lo, k2) < 0) ? lo : hi) = mid;
      }
      out.push_back({0.5 * (lo + hi), k2});
    }
  }
  return out;
}

}  // namespace vtol

#pragma once
// The spectral radius of a sliding channel's linearised loop (admissibility.hpp) mapped over
// t_s and over the gains, for the report's figures: computed here, rendered there.
//   radius_sweep: rho against t_s on the Euler model and under zero-order hold;
//   radius_map:   rho under ZOH over a (k1, k2) grid at one t_s;
//   radius_boundary: the points where rho = 1, found per k2 row by bisection in k1 (each
//                    sign change of rho - 1 between neighbouring k1 bracketed, then halved
//                    50 times), so a boundary is exact to far below the plotted resolution.
// Units: t_s [s], lambda [1/s], k1 dimensionless, k2 [m/s^2] (z) or [rad/s^2] (angles).
#include <array>
#include <vector>

#include "vtolverify/analysis/linear/admissibility.hpp"

namespace vtol {

struct RadiusSweep {
  std::vector<double> ts, euler, zoh;  // t_s [s] and both radii, one entry per t_s
};

/// rho of the loop (k1, k2, lambda) at t_s = step, 2 step, ..., count step.
RadiusSweep radius_sweep(double k1, double k2, double lambda, double step, int count);

// A (k1, k2) rectangle [k1_min, k1_max] x [0, k2_max] and its divisions.
struct GainRectangle {
  double k1_min = 0.0, k1_max = 0.0, k2_max = 0.0;
  int k1_steps = 1, k2_steps = 1;
};

struct RadiusMap {
  GainRectangle area;
  std::vector<std::array<double, 3>> points;  // k1, k2, ZOH rho; k1 fastest, (k1_steps + 1) x (k2_steps + 1)
};

/// rho under ZOH at every grid point of `area` (k1 the inner loop).
RadiusMap radius_map(double lambda, double t_s, const GainRectangle& area);

/// The points (k1, k2) where rho = 1 on `model`, k2 on area.k2_steps + 1 rows and k1
/// bracketed on area.k1_steps intervals (see above).
std::vector<std::array<double, 2>> radius_boundary(double lambda, double t_s, LoopModel model, const GainRectangle& area);

}  // namespace vtol

#pragma once
// Chattering of the applied inputs, which fitness (85) cannot see.
#include <array>

#include "vtolverify/sim/trajectory.hpp"

namespace vtol {

inline constexpr const char* kInputNames[kInputDim] = {"u_t", "tau_phi", "tau_theta", "tau_psi"};

struct ChatterResult {
  int input = 0;                      // InputIndex
  double saturation_fraction = 0.0;   // share of samples where the law's value was clamped
  double sign_flip_rate = 0.0;        // share of successive pairs where u changes sign
  double increment_reversal_rate = 0.0;  // share of successive increments that reverse
  double total_variation_per_s = 0.0; // sum |u(k) - u(k-1)| / (N t_s)  (N/s or N*m/s)
  double nyquist_power_share = 0.0;   // share of the (mean-removed) power in [0.8, 1] f_Nyquist
};

/// Chattering measures of each applied input of a run with sample time t_s (s).
std::array<ChatterResult, kInputDim> analyse_chattering(const Trajectory& traj, double t_s);

/// Share of the power of x (mean removed) at frequencies >= fraction * Nyquist, by FFT.
double high_frequency_power_share(const std::vector<double>& x, double fraction);

}  // namespace vtol

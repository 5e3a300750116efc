#pragma once
// Tracking metrics of one trajectory: fitness (85), RMS and maximum absolute error.
#include <array>
#include <optional>
#include <span>

#include "vtolverify/sim/trajectory.hpp"

namespace vtol {

// Tracked states, in this order everywhere metrics are reported.
enum TrackedIndex : int { kTrPhi = 0, kTrTheta, kTrPsi, kTrX, kTrY, kTrZ, kTrackedCount };
inline constexpr const char* kTrackedNames[kTrackedCount] = {"phi", "theta", "psi", "x", "y", "z"};

/// Fitness (85): 100 (1 - ||desired - actual|| / ||desired||) in percent, Euclidean norms
/// over the samples given. Undefined (nullopt) when ||desired|| = 0, as for psi (psi_d = 0).
std::optional<double> fitness_percent(std::span<const double> desired, std::span<const double> actual);

struct Metrics {
  long samples = 0;  // samples the metrics are computed over
  // Fitness (85) per tracked state; psi is always undefined in the paper's mission.
  std::array<std::optional<double>, kTrackedCount> fitness{};
  // Mean of the fitness of phi, theta, x, y, z (the "Average" row of Tables 2 and 3);
  // undefined when any of the five is.
  std::optional<double> fitness_average;
  std::array<double, kTrackedCount> rms_error{};      // m or rad
  std::array<double, kTrackedCount> max_abs_error{};  // m or rad
};

/// Metrics over every logged sample. phi_d, theta_d are the outer loop's (25), (26) values
/// at t_k, psi_d = 0, x_d, y_d, z_d the mission.
Metrics compute_metrics(const Trajectory& traj);

/// Largest |x, y, z| difference (m) between two runs of the same flight, over the samples
/// both logged (used for the CVODE reference checks of campaigns and the benchmark).
double max_position_difference(const Trajectory& a, const Trajectory& b);

}  // namespace vtol

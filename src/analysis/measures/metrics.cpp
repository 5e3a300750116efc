#include "vtolverify/analysis/measures/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "analysis/measures/online.hpp"

namespace vtol {

std::optional<double> fitness_percent(std::span<const double> desired,
                                      std::span<const double> actual) {
  double err2 = 0.0, des2 = 0.0;
  for (std::size_t i = 0; i < desired.size(); ++i) {
    const double e = desired[i] - actual[i];
    err2 += e * e;
    des2 += desired[i] * desired[i];
  }
  return fitness_from_sums(err2, des2);  // (85)
}

// The accumulator of the campaign rows over the stored samples (analysis/measures/online.hpp).
Metrics compute_metrics(const Trajectory& traj) {
  const FlightStats f = analyse_stored(traj, FlightSetup{{}, 1.0});  // t_s: no rate is read here
  Metrics m;
  m.samples = f.samples;
  m.fitness = f.fitness;
  m.fitness_average = f.fitness_average;
  m.rms_error = f.rms_error;
  m.max_abs_error = f.max_abs_error;
  return m;
}

double max_position_difference(const Trajectory& a, const Trajectory& b) {
  double worst = 0.0;
  const std::size_t n = std::min(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < n; ++k) {
    for (int i : {kX, kY, kZ}) worst = std::max(worst, std::abs(a.samples[k].X[i] - b.samples[k].X[i]));
  }
  return worst;
}

}  // namespace vtol

#include "vtolverify/analysis/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace vtol {

std::optional<double> fitness_percent(std::span<const double> desired,
                                      std::span<const double> actual) {
  double err2 = 0.0, des2 = 0.0;
  for (std::size_t i = 0; i < desired.size(); ++i) {
    const double e = desired[i] - actual[i];
    err2 += e * e;
    des2 += desired[i] * desired[i];
  }
  if (!(des2 > 0.0)) return std::nullopt;
  return 100.0 * (1.0 - std::sqrt(err2) / std::sqrt(des2));  // (85)
}

Metrics compute_metrics(const Trajectory& traj) {
  Metrics m;
  const std::size_t n = traj.samples.size();
  m.samples = static_cast<long>(n);
  if (n == 0) return m;
  std::vector<double> des(n), act(n);
  for (int s = 0; s < kTrackedCount; ++s) {
    for (std::size_t i = 0; i < n; ++i) {
      const Sample& smp = traj.samples[i];
      switch (s) {
        case kTrPhi: des[i] = smp.ctrl.att_d[0]; act[i] = smp.X[kPhi]; break;
        case kTrTheta: des[i] = smp.ctrl.att_d[1]; act[i] = smp.X[kTheta]; break;
        case kTrPsi: des[i] = smp.ctrl.att_d[2]; act[i] = smp.X[kPsi]; break;
        case kTrX: des[i] = smp.ref[0].pos; act[i] = smp.X[kX]; break;
        case kTrY: des[i] = smp.ref[1].pos; act[i] = smp.X[kY]; break;
        case kTrZ: des[i] = smp.ref[2].pos; act[i] = smp.X[kZ]; break;
      }
    }
    m.fitness[s] = fitness_percent(des, act);
    double sum2 = 0.0, mx = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double e = act[i] - des[i];
      sum2 += e * e;
      mx = std::max(mx, std::abs(e));
    }
    m.rms_error[s] = std::sqrt(sum2 / static_cast<double>(n));
    m.max_abs_error[s] = mx;
  }
  double sum = 0.0;
  bool all = true;
  for (int s : {kTrPhi, kTrTheta, kTrX, kTrY, kTrZ}) {
    if (!m.fitness[s]) {
      all = false;
      break;
    }
    sum += *m.fitness[s];
  }
  if (all) m.fitness_average = sum / 5.0;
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

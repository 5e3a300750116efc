#include "vtolverify/model/reference.hpp"

namespace vtol {

AxisSample AxisPlan::at(double t) const {
  double held = initial;
  for (const Segment& seg : segments) {
    if (t < seg.t_start) break;
    if (t >= seg.t_end) {
      held = seg.to;
      continue;
    }
    // Quintic minimum-jerk blend from `held` to seg.to.
    const double D = seg.t_end - seg.t_start;
    const double tau = (t - seg.t_start) / D;
    const double tau2 = tau * tau, tau3 = tau2 * tau;
    const double s = tau3 * (10.0 + tau * (-15.0 + 6.0 * tau));
    const double ds = 30.0 * tau2 * (1.0 + tau * (-2.0 + tau)) / D;  // 30 tau^2 (1-tau)^2 / D
    const double dds = 60.0 * tau * (1.0 + tau * (-3.0 + 2.0 * tau)) / (D * D);
    const double amp = seg.to - held;
    return {held + amp * s, amp * ds, amp * dds};
  }
  return {held, 0.0, 0.0};
}

Mission Mission::paper() {
  Mission m;
  m.axes[0].segments = {{13.0, 40.0, 5.0}};
  m.axes[1].segments = {{13.0, 40.0, 5.0}};
  m.axes[2].segments = {{0.0, 10.0, 10.0}, {40.0, 50.0, 0.0}};
  return m;
}

}  // namespace vtol

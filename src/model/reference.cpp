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
    AxisSample a;
    quintic_sample(held, seg, t, a.pos, a.vel, a.acc);
    return a;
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

#pragma once
// The reference mission: x_d, y_d, z_d as sequences of quintic minimum-jerk segments.
//
// The paper's figures are not available, so its mission is reconstructed from the text of
// section IV (see verification/errata.md, E17): z_d 0 -> 10 m over [0, 10] s, held, then
// 10 -> 0 m over [40, 50] s; x_d and y_d 0 -> 5 m over [13, 40] s. The mission is data in
// the scenario, not code. psi_d = 0 always (the paper's choice).
#include <array>
#include <vector>

namespace vtol {

// One rest-to-rest segment of one axis: between t_start and t_end the axis moves from the
// value it holds at t_start to `to` along s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, which has
// zero velocity and acceleration at both ends. Times in s, positions in m.
struct Segment {
  double t_start = 0.0;
  double t_end = 0.0;
  double to = 0.0;
};

// Desired position, velocity and acceleration of one axis at one time (m, m/s, m/s^2).
struct AxisSample {
  double pos = 0.0;
  double vel = 0.0;
  double acc = 0.0;
};

/// One segment's quintic blend from `held` at t (t_start <= t < t_end), over the value type
/// T: double for the flight; analysis/proofs/rounded.hpp's Rounded bounds the flight's rounding from
/// this same code. pos (m), vel (m/s), acc (m/s^2).
template <class T>
void quintic_sample(double held, const Segment& seg, const T& t, T& pos, T& vel, T& acc) {
  const T D = T(seg.t_end) - T(seg.t_start);  // over T too: its rounding is the flight's
  const T tau = (t - seg.t_start) / D;
  const T tau2 = tau * tau, tau3 = tau2 * tau;
  const T s = tau3 * (10.0 + tau * (-15.0 + 6.0 * tau));
  const T ds = 30.0 * tau2 * (1.0 + tau * (-2.0 + tau)) / D;  // 30 tau^2 (1-tau)^2 / D
  const T dds = 60.0 * tau * (1.0 + tau * (-3.0 + 2.0 * tau)) / (D * D);
  const T amp = T(seg.to) - T(held);
  pos = held + amp * s;
  vel = amp * ds;
  acc = amp * dds;
}

struct AxisPlan {
  double initial = 0.0;            // value held before the first segment (m)
  std::vector<Segment> segments;   // sorted, non-overlapping (checked by the scenario)
  AxisSample at(double t) const;
};

struct Mission {
  std::array<AxisPlan, 3> axes;    // x, y, z
  /// Desired [x, y, z] position/velocity/acceleration at time t (s).
  std::array<AxisSample, 3> at(double t) const {
    return {axes[0].at(t), axes[1].at(t), axes[2].at(t)};
  }
  /// The paper's mission as reconstructed (see the header comment).
  static Mission paper();
};

inline constexpr const char* kAxisNames[3] = {"x", "y", "z"};

}  // namespace vtol

#pragma once
// Bounded time-varying disturbances of Assumption 1, one model per channel (z, phi, theta,
// psi). The paper's section IV: delta_z = 0.1 sin t, delta_phi = 0.1 sin t,
// delta_theta = 0.12 cos t, delta_psi = 0.06 cos t. Units: m/s^2 for z, rad/s^2 otherwise.
//
// The continuous plant evaluates a model at the integrator's own time t; the Euler design
// model evaluates it at t_k (see simulator.hpp).
#include <array>

#include "vtolverify/types.hpp"

namespace vtol {

enum class DistKind { none, sine, cosine, constant };

// delta(t) = amplitude * sin(omega t) | amplitude * cos(omega t) | amplitude | 0.
struct ChannelDisturbance {
  DistKind kind = DistKind::none;
  double amplitude = 0.0;  // m/s^2 (z) or rad/s^2 (attitude)
  double omega = 1.0;      // rad/s
  double value(double t) const;
  /// The bound d of Assumption 1 implied by this model: sup_t |delta(t)|.
  double bound() const;
};

struct Disturbance {
  std::array<ChannelDisturbance, kChannelCount> ch;
  DistVec at(double t) const {
    return DistVec(ch[0].value(t), ch[1].value(t), ch[2].value(t), ch[3].value(t));
  }
  /// d = (d_z, d_phi, d_theta, d_psi), computed from the models.
  DistVec bounds() const {
    return DistVec(ch[0].bound(), ch[1].bound(), ch[2].bound(), ch[3].bound());
  }
  static Disturbance paper();
};

const char* to_string(DistKind k);

}  // namespace vtol

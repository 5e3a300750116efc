#pragma once
// One run's parameters for the lane-parallel simulator (sim/lane_kernel.hpp), resolved from
// its Scenario once, before the flight: every number the loop reads, per lane, with the
// discrete options turned into flags and every disturbance model into coefficients of one
// formula (below), so that lanes with different models share a vector.
//
// Disturbance of channel c at time t (disturbance.hpp):
//   delta_c(t) = (A_sin sin(omega t) + A_cos cos(omega t)) + C + sum_i a_i sin(w_i t + p_i)
//                + d_worst sigma_k + table_k
// where exactly the terms of the channel's model are non-zero: sine/cosine (A_sin, A_cos,
// omega), constant (C), random (a_i, w_i, p_i, realised from the seed), worst (d_worst =
// |amplitude|, sigma_k = +-1 set each sample), table (the file's row k). Adding exact zeros
// leaves the value of the scalar simulator's formula unchanged.
#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "vtolverify/model/controller.hpp"
#include "vtolverify/model/reference.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/model/types.hpp"

namespace vtol {

struct LaneChannelDisturbance {
  double A_sin = 0.0, A_cos = 0.0, omega = 0.0, C = 0.0, d_worst = 0.0;
  std::array<double, ChannelDisturbance::kComponents> a{}, w{}, p{};
  bool random = false, worst = false, table = false;
};

struct LaneRun {
  std::uint64_t seed = 0;
  bool hybrid = true;           // true plant (RK4 under ZOH) or the Euler model (19)-(24)
  double t_s = 0.0;             // s
  long N = 0;                   // samples
  PlantParams plant, model;     // true plant; the controller's model
  ControllerConfig controller;
  kernel::Body<double> body;    // the true plant's constants for kernel::plant_rhs
  kernel::LawParams<double, bool> law;  // law_params(controller, model, t_s): what the law reads
  std::array<LaneChannelDisturbance, kChannelCount> dist;
  std::shared_ptr<const DisturbanceTable> table;
  double delay = 0.0, jitter = 0.0, drop_probability = 0.0;  // s, s, probability
  SensorEffects sensor;
  std::array<double, kStateDim> X0{};
  double divergence_limit = 1000.0;  // m
  double divergence_rate = 1e4;      // m/s or rad/s
  Mission mission;

  // Out of line (lane_run.cpp), so that the instruction-set-specific units of the lane
  // simulator call them rather than compile their own copies (docs/lanes.md).
  /// The reference at the nominal time k t_s: positions (m) and velocities (m/s) of x, y, z.
  void reference(long k, double pos[3], double vel[3]) const;
  /// Whether this run's reference is the same function of k as o's (same t_s and mission).
  bool same_reference(const LaneRun& o) const;
  /// The jitter offset of sample k (s), 0 without jitter and at k = 0 and k = N.
  double jitter_offset(long k) const;
  /// Whether sample k's input is dropped.
  bool dropped(long k) const;
  /// The standard normal draw of the sensor noise of state entry i at sample k.
  double noise(long k, int i) const;
  /// The table disturbance of channel c over [t_k, t_k+1), 0 where c is not of kind table.
  double table_value(long k, int c) const;
};

/// The lane parameters of scenario s. Throws std::invalid_argument, naming the feature,
/// for what the lane simulator does not fly: the CVODE or ARKODE integrator on the true
/// plant (the lane path is one RK4 step per interval, IntegratorKind::rk4).
LaneRun make_lane_run(const Scenario& s);

}  // namespace vtol

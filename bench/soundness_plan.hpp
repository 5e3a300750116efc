#pragma once
// A flight of the soundness runs (bench_certify, bench_lanes): T (2 s by default) of a
// certified cell under one of six admissible disturbance kinds on every channel at once, each
// within the cell's bounds d.
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>

#include "vtolverify/model/scenario.hpp"

namespace vtol::bench {

/// Flight `i` of `cell` with disturbance kind `kind` (0 random with bandwidth 10-500 rad/s,
/// 1 worst-case signs, 2 constant +d or, with `negative`, -d, 3 the paper's sinusoids, 4 a
/// random bang-bang table, 5 energy pumping: delta_z = d_z sin(2 sqrt(g lambda_x1) t), the
/// outer oscillator's parametric resonance, beside random bang-bang on the attitude), seed i,
/// `integrator` on the true plant.
inline Scenario soundness_flight(const Scenario& cell, long i, int kind, bool negative, IntegratorKind integrator,
                                 double T = 2.0) {
  Scenario s = cell;
  s.sim.T = T;
  s.sim.integrator = integrator;
  s.seed = static_cast<std::uint64_t>(i);
  const DistKind kinds[4] = {DistKind::random, DistKind::worst, DistKind::constant, DistKind::sine};
  if (kind < 4) {
    for (int ch = 0; ch < 4; ++ch) {
      ChannelDisturbance& d = s.disturbance.ch[ch];
      d.kind = kinds[kind];
      d.omega = kind == 0 ? 10.0 + 490.0 * static_cast<double>((i * 7919) % 1000) / 1000.0 : 1.0;
      if (kind == 2 && negative) d.amplitude = -d.amplitude;
    }
    return s;
  }
  std::mt19937_64 rng(static_cast<std::uint64_t>(i));
  auto t = std::make_shared<DisturbanceTable>();
  t->t_s = s.sim.t_s;
  t->rows.resize(static_cast<std::size_t>(std::lround(s.sim.T / s.sim.t_s)));
  for (auto& r : t->rows) {
    for (int ch = 0; ch < 4; ++ch) r[ch] = (rng() % 2 ? 1.0 : -1.0) * s.disturbance.ch[ch].bound();
  }
  for (int ch = 0; ch < 4; ++ch) s.disturbance.ch[ch].kind = DistKind::table;
  s.disturbance.table = t;
  if (kind == 5) {
    ChannelDisturbance& z = s.disturbance.ch[kChZ];
    z.kind = DistKind::sine;
    z.amplitude = z.amplitude < 0 ? -z.amplitude : z.amplitude;
    z.omega = 2.0 * std::sqrt(s.plant.g * s.controller.gains.lambda_x1);
  }
  return s;
}

}  // namespace vtol::bench

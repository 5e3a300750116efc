#include "sim/lane_run.hpp"

#include "vtolverify/model/rng.hpp"

#include <limits>
#include <cstdint>
#include <stdexcept>

namespace vtol {

namespace {

LaneChannelDisturbance lane_disturbance(const ChannelDisturbance& d, bool has_table) {
  LaneChannelDisturbance L;
  switch (d.kind) {
    case DistKind::none: break;
    case DistKind::sine: L.A_sin = d.amplitude; L.omega = d.omega; break;
    case DistKind::cosine: L.A_cos = d.amplitude; L.omega = d.omega; break;
    case DistKind::constant: L.C = d.amplitude; break;
    case DistKind::random:
      L.random = true;
      L.a = d.a;
      L.w = d.w;
      L.p = d.phase;
      break;
    case DistKind::worst:
      L.worst = true;
      L.d_worst = std::abs(d.amplitude);
      break;
    case DistKind::table: L.table = has_table; break;
  }
  return L;
}

}  // namespace

LaneRun make_lane_run(const Scenario& s) {
  LaneRun r;
  r.hybrid = s.sim.plant == PlantKind::hybrid;
  if (r.hybrid && s.sim.integrator != IntegratorKind::rk4) {
    throw std::invalid_argument(std::string("the lane simulator integrates the true plant by one RK4 step per "
                                            "interval; integrator '") + to_string(s.sim.integrator) +
                                "' is flown by the scalar simulator");
  }
  r.seed = s.seed;
  r.t_s = s.sim.t_s;
  r.N = s.sample_count();
  r.plant = s.plant;
  r.model = s.model();
  r.controller = s.controller;
  r.body = kernel_body(s.plant);
  r.law = law_params(s.controller, r.model, r.t_s);
  Disturbance d = s.disturbance;
  d.realise(s.seed);
  r.table = d.table;
  for (int c = 0; c < kChannelCount; ++c) r.dist[c] = lane_disturbance(d.ch[c], d.table != nullptr);
  r.delay = s.timing.delay * r.t_s;
  r.jitter = s.timing.jitter * r.t_s;
  r.drop_probability = s.timing.drop_probability;
  r.sensor = s.sensor;
  for (int i = 0; i < kStateDim; ++i) r.X0[i] = s.initial_state[i];
  r.divergence_limit = s.sim.divergence_limit;
  r.divergence_rate = s.sim.divergence_rate;
  r.mission = s.mission;
  return r;
}

void LaneRun::reference(long k, double pos[3], double vel[3]) const {
  const auto ref = mission.at(static_cast<double>(k) * t_s);
  for (int a = 0; a < 3; ++a) pos[a] = ref[a].pos, vel[a] = ref[a].vel;
}

bool LaneRun::same_reference(const LaneRun& o) const {
  if (t_s != o.t_s) return false;
  for (int ax = 0; ax < 3; ++ax) {
    const AxisPlan& a = mission.axes[ax];
    const AxisPlan& b = o.mission.axes[ax];
    if (a.initial != b.initial || a.segments.size() != b.segments.size()) return false;
    for (std::size_t j = 0; j < a.segments.size(); ++j) {
      const Segment& p = a.segments[j];
      const Segment& q = b.segments[j];
      if (p.t_start != q.t_start || p.t_end != q.t_end || p.to != q.to) return false;
    }
  }
  return true;
}

// simulator.cpp's instant(k) less k t_s.
double LaneRun::jitter_offset(long k) const {
  if (jitter == 0.0 || k == 0 || k == N) return 0.0;
  return jitter * (2.0 * CounterRng(seed).uniform(Stream::jitter, static_cast<std::uint64_t>(k)) - 1.0);
}

bool LaneRun::dropped(long k) const {
  return drop_probability > 0.0 &&
         CounterRng(seed).uniform(Stream::drop, static_cast<std::uint64_t>(k)) < drop_probability;
}

double LaneRun::noise(long k, int i) const {
  return CounterRng(seed).normal(Stream::noise, static_cast<std::uint64_t>(k) * kStateDim + i);
}

double LaneRun::table_value(long k, int c) const {
  return dist[c].table && table ? table->at(k, c) : 0.0;
}

}  // namespace vtol

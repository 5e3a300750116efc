#include "vtolverify/model/disturbance.hpp"

#include <cmath>
#include <numbers>

#include "vtolverify/model/elementary.hpp"
#include "vtolverify/model/rng.hpp"

namespace vtol {

double ChannelDisturbance::value(double t) const {
  switch (kind) {
    case DistKind::none: return 0.0;
    case DistKind::sine: return amplitude * elem::sin(omega * t);
    case DistKind::cosine: return amplitude * elem::cos(omega * t);
    case DistKind::constant: return amplitude;
    case DistKind::random: {
      double v = 0.0;
      for (int i = 0; i < kComponents; ++i) v += a[i] * elem::sin(w[i] * t + phase[i]);
      return v;
    }
    case DistKind::worst: return std::abs(amplitude) * held_sign;
    case DistKind::table: return held_value;
  }
  return 0.0;
}

DistVec Disturbance::at(double t) const {
  DistVec v;
  double w_done = std::nan(""), sin_wt = 0.0, cos_wt = 0.0;
  for (int c = 0; c < kChannelCount; ++c) {
    const ChannelDisturbance& d = ch[c];
    if (d.kind == DistKind::sine || d.kind == DistKind::cosine) {
      if (d.omega != w_done) {
        w_done = d.omega;
        sin_wt = elem::sin(d.omega * t);
        cos_wt = elem::cos(d.omega * t);
      }
      v[c] = d.amplitude * (d.kind == DistKind::sine ? sin_wt : cos_wt);
    } else {
      v[c] = d.value(t);
    }
  }
  return v;
}

void Disturbance::realise(std::uint64_t seed) {
  const CounterRng rng(seed);
  constexpr int n = ChannelDisturbance::kComponents;
  for (int c = 0; c < kChannelCount; ++c) {
    ChannelDisturbance& d = ch[c];
    if (d.kind != DistKind::random) continue;
    const std::uint64_t base = static_cast<std::uint64_t>(c) * 3 * n;
    std::array<double, n> u{};
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      u[i] = 1.0 - rng.uniform(Stream::disturbance, base + i);  // (0, 1]
      sum += u[i];
    }
    for (int i = 0; i < n; ++i) {
      d.a[i] = std::abs(d.amplitude) * u[i] / sum;
      d.w[i] = d.omega * rng.uniform(Stream::disturbance, base + n + i);
      d.phase[i] = 2.0 * std::numbers::pi * rng.uniform(Stream::disturbance, base + 2 * n + i);
    }
  }
}

double ChannelDisturbance::bound() const {
  return kind == DistKind::none ? 0.0 : std::abs(amplitude);
}

Disturbance Disturbance::paper() {
  Disturbance d;
  d.ch[kChZ] = {DistKind::sine, 0.1, 1.0};
  d.ch[kChPhi] = {DistKind::sine, 0.1, 1.0};
  d.ch[kChTheta] = {DistKind::cosine, 0.12, 1.0};
  d.ch[kChPsi] = {DistKind::cosine, 0.06, 1.0};
  return d;
}

const char* to_string(DistKind k) {
  switch (k) {
    case DistKind::none: return "none";
    case DistKind::sine: return "sin";
    case DistKind::cosine: return "cos";
    case DistKind::constant: return "constant";
    case DistKind::random: return "random";
    case DistKind::worst: return "worst";
    case DistKind::table: return "table";
  }
  return "?";
}

}  // namespace vtol

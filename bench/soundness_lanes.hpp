#pragma once
// The benchmark's soundness observer: per lane, the largest |S_c(k)| / b_c over every sample
// and channel with a certified band b_c, and the outer loop's envelope as
// measure_outer_envelope (analysis/proofs/certificate.cpp) measures it from a trajectory.
#include <array>
#include <cstddef>

#include "sim/lane_kernel.hpp"

namespace vtol::bench {

struct SoundnessResult {
  double worst_ratio = 0.0;         // max |S| / b
  int worst_channel = -1;
  std::array<double, 2> r{}, r_dot{}, d2{}, p{};  // OuterEnvelope's fields
  LaneOutcome outcome;
};

struct SoundnessJob {
  const LaneRun* run = nullptr;
  std::array<double, kChannelCount> band{};  // certified band (units of S); +inf: none
  bool consistent = false;                    // the consistent feed-forward (envelope's p)
};

template <class V>
struct SoundnessObserver {
  static constexpr std::size_t W = lanes::width<V>;
  V band[kChannelCount], t_s, worst, worst_ch, r[2], r_dot[2], d2[2], p[2], prev_rd[2], prev_pred[2], seen;
  lanes::Mask<V> consistent;
  void sample(const lanes::Mask<V>& logged, const LaneSample<V>& s) {
    for (int c = 0; c < kChannelCount; ++c) {
      const V ratio = lanes::abs(s.S[c]) / band[c];
      const lanes::Mask<V> up = lanes::lane_and(logged, worst < ratio);
      worst = lanes::select(up, ratio, worst);
      worst_ch = lanes::select(up, V(static_cast<double>(c)), worst_ch);
    }
    const lanes::Mask<V> later = lanes::lane_and(logged, seen > V(0.0));
    const lanes::Mask<V> later_p = lanes::lane_and(later, consistent);
    for (int i = 0; i < 2; ++i) {
      r[i] = lanes::select(logged, lanes::max(r[i], lanes::abs(s.att_d[i])), r[i]);
      r_dot[i] = lanes::select(logged, lanes::max(r_dot[i], lanes::abs(s.att_d_dot[i])), r_dot[i]);
      d2[i] = lanes::select(later, lanes::max(d2[i], lanes::abs(s.att_d_dot[i] - prev_rd[i]) / t_s), d2[i]);
      p[i] = lanes::select(later_p, lanes::max(p[i], lanes::abs(s.att_d[i] - prev_pred[i])), p[i]);
      prev_rd[i] = lanes::select(logged, s.att_d_dot[i], prev_rd[i]);
      prev_pred[i] = lanes::select(logged, s.att_pred[i], prev_pred[i]);
    }
    seen = lanes::select(logged, V(1.0), seen);
  }
};

/// Flies jobs[0 .. n-1] (n <= the width of V) in one vector.
template <class V>
void fly_soundness(const SoundnessJob* jobs, std::size_t n, SoundnessResult* out) {
  constexpr std::size_t W = lanes::width<V>;
  const LaneRun* runs[W];
  double band[kChannelCount][W], ts[W];
  bool cons[W];
  for (std::size_t l = 0; l < W; ++l) {
    const SoundnessJob& j = jobs[l < n ? l : 0];
    runs[l] = j.run;
    for (int c = 0; c < kChannelCount; ++c) band[c][l] = j.band[c];
    ts[l] = j.run->t_s;
    cons[l] = j.consistent;
  }
  LaneFlight<V> flight(runs, n);
  SoundnessObserver<V> obs;
  for (int c = 0; c < kChannelCount; ++c) obs.band[c] = lanes::load_lanes<V>(band[c]);
  obs.t_s = lanes::load_lanes<V>(ts);
  obs.consistent = lanes::mask_lanes<V>(cons);
  obs.worst = obs.seen = V(0.0);
  obs.worst_ch = V(-1.0);
  for (int i = 0; i < 2; ++i) obs.r[i] = obs.r_dot[i] = obs.d2[i] = obs.p[i] = obs.prev_rd[i] = obs.prev_pred[i] = V(0.0);
  flight.fly(obs);
  double w[W], wc[W], v[8][W];
  lanes::store_lanes(obs.worst, w);
  lanes::store_lanes(obs.worst_ch, wc);
  for (int i = 0; i < 2; ++i) {
    lanes::store_lanes(obs.r[i], v[i]);
    lanes::store_lanes(obs.r_dot[i], v[2 + i]);
    lanes::store_lanes(obs.d2[i], v[4 + i]);
    lanes::store_lanes(obs.p[i], v[6 + i]);
  }
  for (std::size_t l = 0; l < n; ++l) {
    out[l].worst_ratio = w[l];
    out[l].worst_channel = static_cast<int>(wc[l]);
    for (int i = 0; i < 2; ++i) {
      out[l].r[i] = v[i][l];
      out[l].r_dot[i] = v[2 + i][l];
      out[l].d2[i] = v[4 + i][l];
      out[l].p[i] = v[6 + i][l];
    }
    out[l].outcome = flight.outcome(l);
  }
}

// 8 lanes from two AVX2 vectors (soundness_avx2.cpp, compiled for AVX2 + FMA).
void fly_soundness_avx2x2(const SoundnessJob* jobs, std::size_t n, SoundnessResult* out);

}  // namespace vtol::bench

#pragma once
// Test support: flies LaneRuns through LaneFlight<V> and records, per run, every logged
// sample's state, S and applied input, and the run's outcome.
#include <cstddef>
#include <vector>

#include "sim/lane_kernel.hpp"

namespace vtol::test {

struct Recorded {
  std::vector<StateVec> X;
  std::vector<std::array<double, kChannelCount>> S;
  std::vector<std::array<double, kInputDim>> u;
  LaneOutcome outcome;
};

template <class V>
struct Recorder {
  static constexpr std::size_t W = lanes::width<V>;
  std::vector<Recorded>* out;
  std::size_t first;
  void sample(const lanes::Mask<V>& logged, const LaneSample<V>& s) {
    bool m[W];
    lanes::store_mask_lanes<V>(logged, m);
    double x[kStateDim][W], S[kChannelCount][W], u[kInputDim][W];
    for (int i = 0; i < kStateDim; ++i) lanes::store_lanes(s.X[i], x[i]);
    for (int c = 0; c < kChannelCount; ++c) lanes::store_lanes(s.S[c], S[c]);
    for (int i = 0; i < kInputDim; ++i) lanes::store_lanes(s.u_applied[i], u[i]);
    for (std::size_t l = 0; l < W && first + l < out->size(); ++l) {
      if (!m[l]) continue;
      Recorded& r = (*out)[first + l];
      StateVec X;
      for (int i = 0; i < kStateDim; ++i) X[i] = x[i][l];
      r.X.push_back(X);
      r.S.push_back({S[0][l], S[1][l], S[2][l], S[3][l]});
      r.u.push_back({u[0][l], u[1][l], u[2][l], u[3][l]});
    }
  }
};

/// Flies runs in vectors of V, up to `per_vector` consecutive runs of one plant kind to a
/// vector (<= width), in order.
template <class V>
std::vector<Recorded> fly_recorded(const std::vector<LaneRun>& runs, std::size_t per_vector) {
  std::vector<Recorded> out(runs.size());
  for (std::size_t first = 0, n = 0; first < runs.size(); first += n) {
    n = 1;
    while (n < per_vector && first + n < runs.size() && runs[first + n].hybrid == runs[first].hybrid) ++n;
    std::vector<const LaneRun*> ptr;
    for (std::size_t i = 0; i < n; ++i) ptr.push_back(&runs[first + i]);
    LaneFlight<V> flight(ptr.data(), n);
    Recorder<V> rec{&out, first};
    flight.fly(rec);
    for (std::size_t i = 0; i < n; ++i) out[first + i].outcome = flight.outcome(i);
  }
  return out;
}

// Defined in avx2.cpp (compiled for AVX2 + FMA): vectors of 4 lanes.
std::vector<Recorded> fly_recorded_avx2(const std::vector<LaneRun>& runs, std::size_t per_vector);
// Vectors of 8 lanes as two AVX2 vectors.
std::vector<Recorded> fly_recorded_avx2x2(const std::vector<LaneRun>& runs, std::size_t per_vector);
// Defined in avx512.cpp (compiled for AVX-512F): vectors of 8 lanes.
std::vector<Recorded> fly_recorded_avx512(const std::vector<LaneRun>& runs, std::size_t per_vector);

inline bool cpu_has_avx2() { return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"); }
inline bool cpu_has_avx512() { return __builtin_cpu_supports("avx512f"); }

}  // namespace vtol::test

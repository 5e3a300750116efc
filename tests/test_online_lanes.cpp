// FlightAccumulator over 4 AVX2 lanes, for test_online.cpp (built with -mavx2 -mfma
// -ffp-contract=off).
#include <chrono>
#include <limits>

#include "online_lanes.hpp"

namespace vtol::test {

namespace {

using Batch = xsimd::batch<double, xsimd::fma3<xsimd::avx2>>;
static_assert(lanes::width<Batch> == kLanes);

// Sample k of four lanes: each field gathered lane by lane; NaN in a lane past its end.
LaneSample<Batch> gather(const std::array<const LaneSample<double>*, kLanes>& k) {
  auto lane_vals = [&](auto field) {
    double d[kLanes];
    for (std::size_t l = 0; l < kLanes; ++l) d[l] = k[l] ? field(*k[l]) : std::numeric_limits<double>::quiet_NaN();
    return lanes::load_lanes<Batch>(d);
  };
  LaneSample<Batch> s;
  s.t = lane_vals([](const LaneSample<double>& x) { return x.t; });
  for (int i = 0; i < kStateDim; ++i) s.X[i] = lane_vals([i](const LaneSample<double>& x) { return x.X[i]; });
  for (int a = 0; a < 3; ++a) {
    s.ref_pos[a] = lane_vals([a](const LaneSample<double>& x) { return x.ref_pos[a]; });
    s.att_d[a] = lane_vals([a](const LaneSample<double>& x) { return x.att_d[a]; });
  }
  for (int c = 0; c < kChannelCount; ++c) s.S[c] = lane_vals([c](const LaneSample<double>& x) { return x.S[c]; });
  for (int i = 0; i < kInputDim; ++i) {
    s.u_cmd[i] = lane_vals([i](const LaneSample<double>& x) { return x.u_cmd[i]; });
    s.u_applied[i] = lane_vals([i](const LaneSample<double>& x) { return x.u_applied[i]; });
  }
  return s;
}

}  // namespace

std::array<FlightStats, kLanes> accumulate_avx2(const std::array<std::vector<LaneSample<double>>, kLanes>& flights,
                                                const std::array<FlightSetup, kLanes>& setup) {
  FlightAccumulator<Batch> acc(setup);
  std::size_t n = 0;
  for (const auto& f : flights) n = std::max(n, f.size());
  for (std::size_t k = 0; k < n; ++k) {
    std::array<const LaneSample<double>*, kLanes> at{};
    bool logged[kLanes];
    for (std::size_t l = 0; l < kLanes; ++l) {
      logged[l] = k < flights[l].size();
      at[l] = logged[l] ? &flights[l][k] : nullptr;
    }
    acc.sample(lanes::mask_lanes<Batch>(logged), gather(at));
  }
  std::array<FlightStats, kLanes> out;
  for (std::size_t l = 0; l < kLanes; ++l) out[l] = acc.result(l);
  return out;
}

double ns_per_lane_sample_avx2(const std::vector<LaneSample<double>>& flight, const FlightSetup& setup, int reps) {
  std::vector<LaneSample<Batch>> batch;  // the first kRing samples, cycled (they stay in L1/L2)
  for (std::size_t k = 0; k < kRing && k < flight.size(); ++k) {
    const LaneSample<double>* p = &flight[k];
    batch.push_back(gather({p, p, p, p}));
  }
  const std::array<FlightSetup, kLanes> su{setup, setup, setup, setup};
  const auto logged = Batch(0.0) == Batch(0.0);
  double sink = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < reps; ++r) {
    FlightAccumulator<Batch> acc(su);
    for (std::size_t k = 0; k < flight.size(); ++k) acc.sample(logged, batch[k % batch.size()]);
    sink += acc.result(0).input[kTauPhi].nyquist_power_share;
  }
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
  if (sink < 0.0) return -1.0;  // keeps the loop
  return ns / (static_cast<double>(reps) * static_cast<double>(flight.size()) * kLanes);
}

}  // namespace vtol::test

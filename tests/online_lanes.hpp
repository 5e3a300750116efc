#pragma once
// The vector side of test_online: FlightAccumulator over xsimd::batch<double,
// fma3<avx2>> (4 lanes), in test_online_lanes.cpp, the one file built with -mavx2 -mfma
// (it never sees sim/trajectory.hpp, whose Sample changes size under AVX).
#include <array>
#include <vector>

#include "analysis/measures/online.hpp"

namespace vtol::test {

inline constexpr std::size_t kLanes = 4;

/// Lane l is fed flights[l][k] while k < flights[l].size() and masked out after (a lane's
/// values after its end are NaN, which a masked lane must ignore).
std::array<FlightStats, kLanes> accumulate_avx2(const std::array<std::vector<LaneSample<double>>, kLanes>& flights,
                                                const std::array<FlightSetup, kLanes>& setup);

/// Wall time (ns) per sample per lane of FlightAccumulator<batch> alone over `reps` passes of
/// flight.size() samples in every lane, cycling through the first kRing samples of `flight`
/// (as a simulator hands over one sample at a time from its registers, not from memory).
inline constexpr std::size_t kRing = 256;
double ns_per_lane_sample_avx2(const std::vector<LaneSample<double>>& flight, const FlightSetup& setup, int reps);

}  // namespace vtol::test

#pragma once
// Lane-parallel flights: W runs to a SIMD vector (sim/lane_kernel.hpp), each analysed as it
// flies (analysis/measures/online.hpp); the campaign's runs and the report's robustness searches fly
// here. One unit per instruction set (lanes_scalar.cpp,
// lanes_avx2.cpp, lanes_avx512.cpp), chosen at run time by the CPU.
//
// The instruction-set units are compiled with -mavx2 -mfma or -mavx512f. Their interface is
// plain data, and everything they call out of their own templates is out of line in
// ordinary units (LaneRun's methods), so that they define no inline function that the rest
// of the program could end up calling on a CPU without those instructions;
// tests/check_isa_symbols.sh checks their objects for such definitions.
#include <cstddef>
#include <stdexcept>

#include "analysis/measures/online.hpp"
#include "sim/lane_kernel.hpp"

namespace vtol::detail {

struct LaneJob {
  const LaneRun* run = nullptr;
  FlightSetup setup;           // the run's bands and t_s for the analyses
  double* positions = nullptr; // when not null: x, y, z (m) of every logged sample, 3 N doubles
  double* times = nullptr;     // when not null: the actual instant t_k (s) of every logged sample, N doubles
};

/// A lane width this CPU does not run (lane_batch).
class LaneWidthError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct LaneResult {
  LaneOutcome outcome;
  FlightStats stats;
};

/// Flies jobs[0 .. n-1] (n <= the unit's width, one plant kind) in one vector.
using LaneBatchFn = void (*)(const LaneJob* jobs, std::size_t n, LaneResult* out);

void fly_lane_batch_scalar(const LaneJob* jobs, std::size_t n, LaneResult* out);
void fly_lane_batch_avx2(const LaneJob* jobs, std::size_t n, LaneResult* out);    // x86-64 only
void fly_lane_batch_avx2x2(const LaneJob* jobs, std::size_t n, LaneResult* out);  // x86-64 only: 2 x 4 lanes
void fly_lane_batch_avx512(const LaneJob* jobs, std::size_t n, LaneResult* out);  // x86-64 only

/// The lane count `lanes = "auto"` takes: 8 (AVX-512F, or two AVX2 vectors), or 1 without
/// AVX2 and FMA.
int widest_lanes();
/// The unit for `width` lanes (1, 4 or 8: AVX-512F where the CPU has it, else two AVX2
/// vectors); throws LaneWidthError if this CPU lacks it.
LaneBatchFn lane_batch(int width);

}  // namespace vtol::detail

#include "analysis/lanes/lanes.hpp"

#include <string>


namespace vtol::detail {

namespace {

bool has_avx2() {
#if defined(__x86_64__) && defined(VTOLVERIFY_HAVE_ISA_UNITS)
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

bool has_avx512() {
#if defined(__x86_64__) && defined(VTOLVERIFY_HAVE_ISA_UNITS)
  return __builtin_cpu_supports("avx512f");
#else
  return false;
#endif
}

}  // namespace

int widest_lanes() { return has_avx512() || has_avx2() ? 8 : 1; }

LaneBatchFn lane_batch(int width) {
#if defined(VTOLVERIFY_HAVE_ISA_UNITS)
  if (width == 8 && has_avx512()) return fly_lane_batch_avx512;
  if (width == 8 && has_avx2()) return fly_lane_batch_avx2x2;
  if (width == 4 && has_avx2()) return fly_lane_batch_avx2;
#endif
  if (width == 1) return fly_lane_batch_scalar;
  throw LaneWidthError("lanes = " + std::to_string(width) + ": this CPU does not run " + std::to_string(width) +
                      " lanes (" + (width == 8 || width == 4 ? "AVX2 with FMA" : "1, 4 or 8 lanes") +
                      " needed); the widest it runs is " + std::to_string(widest_lanes()));
}

}  // namespace vtol::detail

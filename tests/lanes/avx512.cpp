// The AVX-512F instantiation for the lane tests (compiled with -mavx512f): vectors of 8.
#include "lanes/recorder.hpp"

namespace vtol::test {

std::vector<Recorded> fly_recorded_avx512(const std::vector<LaneRun>& runs, std::size_t per_vector) {
  return fly_recorded<xsimd::batch<double, xsimd::avx512f>>(runs, per_vector);
}

}  // namespace vtol::test

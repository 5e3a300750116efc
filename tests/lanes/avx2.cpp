// The AVX2 + FMA instantiation for the lane tests (compiled with -mavx2 -mfma).
#include "lanes/recorder.hpp"

namespace vtol::test {

std::vector<Recorded> fly_recorded_avx2(const std::vector<LaneRun>& runs, std::size_t per_vector) {
  return fly_recorded<xsimd::batch<double, xsimd::fma3<xsimd::avx2>>>(runs, per_vector);
}

std::vector<Recorded> fly_recorded_avx2x2(const std::vector<LaneRun>& runs, std::size_t per_vector) {
  return fly_recorded<lanes::Pair<xsimd::batch<double, xsimd::fma3<xsimd::avx2>>>>(runs, per_vector);
}

}  // namespace vtol::test

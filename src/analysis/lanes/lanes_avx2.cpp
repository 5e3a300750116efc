// Four runs to a vector: AVX2 with FMA (compiled with -mavx2 -mfma); and eight, as two
// such vectors (lanes::Pair).
#include "analysis/lanes/lanes.hpp"
#include "analysis/lanes/lanes_isa.ipp"

namespace vtol::detail {

void fly_lane_batch_avx2(const LaneJob* jobs, std::size_t n, LaneResult* out) {
  fly_vector<xsimd::batch<double, xsimd::fma3<xsimd::avx2>>>(jobs, n, out);
}

void fly_lane_batch_avx2x2(const LaneJob* jobs, std::size_t n, LaneResult* out) {
  fly_vector<lanes::Pair<xsimd::batch<double, xsimd::fma3<xsimd::avx2>>>>(jobs, n, out);
}

}  // namespace vtol::detail

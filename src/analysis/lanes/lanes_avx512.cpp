// Eight runs to a vector: AVX-512F (compiled with -mavx512f).
#include "analysis/lanes/lanes.hpp"
#include "analysis/lanes/lanes_isa.ipp"

namespace vtol::detail {

void fly_lane_batch_avx512(const LaneJob* jobs, std::size_t n, LaneResult* out) {
  fly_vector<xsimd::batch<double, xsimd::avx512f>>(jobs, n, out);
}

}  // namespace vtol::detail

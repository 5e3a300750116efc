// One run at a time (V = double): the portable unit, for CPUs without AVX2.
#include "analysis/lanes/lanes.hpp"
#include "analysis/lanes/lanes_isa.ipp"

namespace vtol::detail {

void fly_lane_batch_scalar(const LaneJob* jobs, std::size_t n, LaneResult* out) {
  for (std::size_t i = 0; i < n; ++i) fly_vector<double>(jobs + i, 1, out + i);
}

}  // namespace vtol::detail

// The soundness observer's 8-lane unit (compiled with -mavx2 -mfma, as the campaign's).
#include "soundness_lanes.hpp"

namespace vtol::bench {

void fly_soundness_avx2x2(const SoundnessJob* jobs, std::size_t n, SoundnessResult* out) {
  fly_soundness<lanes::Pair<xsimd::batch<double, xsimd::fma3<xsimd::avx2>>>>(jobs, n, out);
}

}  // namespace vtol::bench

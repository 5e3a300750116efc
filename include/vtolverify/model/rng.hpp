#pragma once
// Counter-based pseudo-random numbers: every draw is a pure function of (key, stream,
// counter), so a run's randomness depends only on its seed and on which quantity is drawn
// at which sample -- never on the thread or process that runs it, nor on the order in
// which runs finish (campaign.hpp). The mixer is SplitMix64's finaliser (Steele, Lea and
// Flood, "Fast splittable pseudorandom number generators", OOPSLA 2014), applied to the
// key, the stream and the counter in turn.
#include <cmath>
#include <cstdint>
#include <numbers>

#include "vtolverify/model/elementary.hpp"

namespace vtol {

inline constexpr std::uint64_t splitmix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// What is drawn; each quantity has its own stream, so adding one never shifts another.
enum class Stream : std::uint64_t {
  disturbance = 1,  // random disturbance components and constant-offset signs
  noise = 2,        // sensor noise, counter = 12 k + state index (two draws each)
  jitter = 3,       // sampling jitter, counter = k
  drop = 4,         // dropped samples, counter = k
  mismatch = 5,     // model-mismatch factors (campaign/run.cpp)
};

class CounterRng {
 public:
  explicit constexpr CounterRng(std::uint64_t seed) : key_(splitmix64(seed)) {}
  constexpr std::uint64_t bits(Stream stream, std::uint64_t counter) const {
    return splitmix64(key_ ^ splitmix64(static_cast<std::uint64_t>(stream) * 0xd1b54a32d192ed03ULL ^
                                        splitmix64(counter)));
  }
  /// Uniform on [0, 1), 53 random bits.
  double uniform(Stream stream, std::uint64_t counter) const {
    return static_cast<double>(bits(stream, counter) >> 11) * 0x1.0p-53;
  }
  /// Standard normal by Box-Muller from the uniforms at counters 2c and 2c + 1.
  double normal(Stream stream, std::uint64_t counter) const {
    const double u1 = 1.0 - uniform(stream, 2 * counter);  // (0, 1]: log is finite
    const double u2 = uniform(stream, 2 * counter + 1);
    // elem's log and cos (elementary.hpp): the same draw on every CPU, which glibc's
    // per-CPU variants of log and cos do not promise. sqrt is correctly rounded.
    return std::sqrt(-2.0 * elem::log(u1)) * elem::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::uint64_t key_;
};

/// The seed of run `index` of a campaign with seed `campaign_seed`.
inline constexpr std::uint64_t run_seed(std::uint64_t campaign_seed, std::uint64_t index) {
  return splitmix64(campaign_seed ^ splitmix64(index + 0x632be59bd9b4e019ULL));
}

}  // namespace vtol

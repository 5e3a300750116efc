#pragma once
// Bounded time-varying disturbances of Assumption 1, one model per channel (z, phi, theta,
// psi). The paper's section IV: delta_z = 0.1 sin t, delta_phi = 0.1 sin t,
// delta_theta = 0.12 cos t, delta_psi = 0.06 cos t. Units: m/s^2 for z, rad/s^2 otherwise.
//
// The continuous plant evaluates a model at the integrator's own time t; the Euler design
// model evaluates it at t_k (see simulator.hpp).
//
// Beyond the paper (for campaigns), every model stays within its bound d = |amplitude|:
//   random: band-limited, delta(t) = sum_i a_i sin(w_i t + p_i), i = 1..8, with w_i uniform
//           in [0, omega], p_i uniform in [0, 2 pi), a_i = d u_i / sum_j u_j (u_i uniform in
//           (0, 1]); sum_i |a_i| = d, so |delta(t)| <= d for every t. The draws come from the
//           run's seed (realise()).
//   worst:  delta = +-d, held over each sample interval and switched at t_k so as to push
//           S(k+1) away from zero on the design model: with the reaching law (36),
//           S(k+1) = g(S(k)) + t_s delta(k), g(S) = k1 S - t_s k2 sigma(S), the choice
//           delta(k) = d sgn(g(S(k))) (+d when g = 0) maximises |S(k+1)| for every S(k).
//           The simulator sets the sign each sample (held_sign).
//   table:  piecewise constant per sample, read from a CSV file (disturbance_table.hpp):
//           delta(t) = v_k on [t_k, t_{k+1}), v_k the table's row k, 0 after its last row.
//           The simulator sets the value each sample (held_value). The channel's amplitude
//           is its bound d; the file is refused if a value exceeds it. A witness of the
//           falsifier is such a table, so `simulate` replays it.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vtolverify/model/types.hpp"

namespace vtol {

enum class DistKind { none, sine, cosine, constant, random, worst, table };

// delta(t) = amplitude * sin(omega t) | amplitude * cos(omega t) | amplitude | 0 |
//            random (omega = bandwidth) | worst (+-|amplitude|) | table (held_value).
struct ChannelDisturbance {
  static constexpr int kComponents = 8;  // sinusoids of the random model
  DistKind kind = DistKind::none;
  double amplitude = 0.0;  // m/s^2 (z) or rad/s^2 (attitude)
  double omega = 1.0;      // rad/s; the bandwidth of the random model
  // random: drawn by Disturbance::realise(); zero until then.
  std::array<double, kComponents> a{}, w{}, phase{};
  // worst: the sign held over the current sample interval, set by the simulator.
  double held_sign = 1.0;
  // table: the value held over the current sample interval, set by the simulator.
  double held_value = 0.0;
  double value(double t) const;
  /// The bound d of Assumption 1 implied by this model: sup_t |delta(t)|.
  double bound() const;
};

// Per-sample values of a `table` disturbance: row k holds delta(t) on [t_k, t_{k+1}) for
// the four channels (z in m/s^2, the others in rad/s^2); samples at k t_s, t_s in s.
struct DisturbanceTable {
  double t_s = 0.0;                            // s, the sample time the rows are spaced by
  std::vector<std::array<double, 4>> rows;     // rows[k][c], ChannelIndex c
  std::string source;                          // the file it was read from, for messages
  /// Row k's value for channel c; 0 beyond the last row.
  double at(long k, int c) const {
    return k >= 0 && static_cast<std::size_t>(k) < rows.size() ? rows[static_cast<std::size_t>(k)][c] : 0.0;
  }
};

struct Disturbance {
  std::array<ChannelDisturbance, kChannelCount> ch;
  // The values of every channel of kind table (shared: copies of a scenario share it).
  std::shared_ptr<const DisturbanceTable> table;
  /// delta(t); equal, value for value, to ch[i].value(t) (sin and cos of a shared omega t
  /// are computed once: the paper's four channels share omega = 1 rad/s).
  DistVec at(double t) const;
  /// d = (d_z, d_phi, d_theta, d_psi), computed from the models.
  DistVec bounds() const {
    return DistVec(ch[0].bound(), ch[1].bound(), ch[2].bound(), ch[3].bound());
  }
  static Disturbance paper();
  /// Draws the random models' components from `seed` (rng.hpp, Stream::disturbance).
  void realise(std::uint64_t seed);
  bool has(DistKind k) const {
    for (const ChannelDisturbance& c : ch) {
      if (c.kind == k) return true;
    }
    return false;
  }
};

const char* to_string(DistKind k);

}  // namespace vtol

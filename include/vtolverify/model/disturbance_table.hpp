#pragma once
// The file of a `table` disturbance (disturbance.hpp): per-sample values of delta, one row
// per sample k, held over [t_k, t_{k+1}). CSV, comma-separated, no spaces:
//
//   k,t,delta_z,delta_phi,delta_theta,delta_psi
//   0,0,0.1,-0.1,0.12,0
//   1,0.001,-0.1,0.1,-0.12,0.06
//
// k = 0, 1, 2, ... (each row's k is its index: no gap, no repeat), t = k t_s in s (within
// 1e-9 t_s), delta_z in m/s^2, the others in rad/s^2. Every number finite. For every
// channel whose kind is table, |value| <= d, that channel's |amplitude| (Assumption 1);
// the other channels' columns are read but not used. Lines end in LF or CRLF; the last
// newline is optional. At least one row; at most 256 MiB.
#include <cstdint>
#include <string>

#include "vtolverify/model/disturbance.hpp"

namespace vtol {

/// The largest table file read (bytes).
inline constexpr std::uintmax_t kMaxDisturbanceTableBytes = std::uintmax_t{256} << 20;

/// Reads the table in `path` for a flight sampled every `t_s` (s), its values bounded by
/// the amplitudes of `bounds_from`'s channels of kind table. The result's `t_s` is `t_s`,
/// `source` is `path`. Throws ScenarioError (scenario.hpp) as "path:LINE: what" on any
/// departure from the format above (a file-level one, such as a missing file, without LINE).
DisturbanceTable read_disturbance_table(const std::string& path, double t_s, const Disturbance& bounds_from);

/// Writes `table` to `path` in the format above (atomically, io/files.hpp), every number
/// as %.17g so that reading it back gives the same doubles bit for bit. Throws
/// std::runtime_error, writing nothing, when t_s is not > 0 and finite or a value is not
/// finite, and when the write fails.
void write_disturbance_table(const std::string& path, const DisturbanceTable& table);

}  // namespace vtol

#pragma once
// The quasi-sliding band: theory from the reaching laws, and what a run actually does.
//
// Reaching law per channel (36), (66)-(68): S(k+1) = g(S(k)) + t_s delta(k), |delta| <= d,
// with g(S) = k1 S - t_s k2 sigma(S), sigma = sgn (DTSMC) or tanh (DTQSMC).
// The theoretical band is the ultimate bound of this scalar map: the limit of
//   b_{n+1} = sup_{|S| <= b_n} |g(S)| + t_s d
// iterated from a large b_0 (the smallest interval [-b, b] that every trajectory enters and
// never leaves, for every admissible disturbance sequence).
//   sgn:  sup |g| over 0 < S <= b is max(t_s k2, |k1 b - t_s k2|); for -1 < k1 < 1 the
//         limit is b = t_s (k2 + d) / (1 + min(k1, 0)) when k2 >= d (Gao's and
//         Bartoszewicz's band: the image of S -> 0+ is -t_s (k2 -+ d), and k1 < 0 adds
//         |k1| b on the way back); used in closed form. For k1 < 0 the band is tight;
//         for k1 >= 0 it is invariant but not tight (its edge t_s (k2 + d) is the image
//         of S -> 0+, which a trajectory inside cannot reach again).
//   tanh: no closed form; sup |g| is found on a grid of [0, b] refined around the maximum.
// No band exists when |k1| >= 1 (the map is not contracting for large |S|).
#include <optional>
#include <string>

#include "vtolverify/model/controller.hpp"
#include "vtolverify/sim/trajectory.hpp"

namespace vtol {

/// Ultimate bound of the reaching-law map; nullopt when none exists.
/// \param k1, k2 gains (k2 in the units of delta), t_s sample time (s), d disturbance bound.
std::optional<double> qsm_band(ControllerType type, double k1, double k2, double t_s, double d);

/// The closed form for sgn (see above); nullopt unless -1 < k1 < 1 and k2 >= d.
std::optional<double> sgn_band_closed_form(double k1, double k2, double t_s, double d);

struct QsmResult {
  int channel = 0;                       // ChannelIndex
  std::optional<double> band;            // theoretical band (units of S)
  std::optional<long> reaching_step;     // first k with |S(k)| <= band
  double max_abs_after_reaching = 0.0;   // largest |S(k)| for k >= reaching_step
  double inside_fraction = 0.0;          // share of samples k >= reaching_step inside the band
  double sign_alternation_rate = 0.0;    // share of pairs (k, k+1) after reaching with S(k) S(k+1) < 0
  std::string verdict;                   // holds | fails | not reached | no band
};

/// The band analysis of channel `ch` of a run, with the band of its scenario.
QsmResult analyse_qsm(const Trajectory& traj, int ch, std::optional<double> band);

}  // namespace vtol

#pragma once
// Gain synthesis for a given sample time (`vtolverify tune`): an extension beyond the paper.
//
// Per sliding channel c (z, phi, theta, psi) the search chooses (lambda_c, k_c1, k_c2) for the
// scenario's law (tanh or sgn), design model (controller.design_model) and sample time, such
// that every condition that decides admissibility holds (admissibility.hpp,
// decides_admissibility with LoopModel::zoh, sliding-loop scope): (34), (60)-(62) with the
// proofs' k1 < 1 (errata E10), 0 < t_s lambda < 2, the chosen design's ZOH spectral radius
// < 1, hover thrust and torque authority, and for sgn switching authority and k2_crossing.
// For sgn, whose law has no linearisation, the certificate's linear part (kappa = k1,
// certificate.hpp) must also have radius < 1. For phi and theta (tanh), the ZOH radius of the
// cascade each closes (outer_loop.hpp: y -> phi_d -> phi, x -> theta_d -> theta; errata E27)
// must stay below 1 too: no tuned inner loop may destabilise the outer one. The outer-loop
// gains are kept.
//
// Objectives:
//   band    the smallest band on |S_c| the certificate's linear part proves for the
//           disturbance bound d_c and the switching term n (certificate.hpp: channel_bound
//           with inputs (d, 0, n(b), 0, 0), n(b) = t_s k2 (b - tanh b) for tanh, t_s k2 for
//           sgn, iterated to its fixed point in b). The coupling, the drift's change and the
//           references (J, mu, q_ref) are left to the full certificate of the result, which
//           `tune` computes once at the end; the search's value is a lower bound of it.
//   margin  the largest 1 - rho, rho the chosen design's ZOH spectral radius.
// lambda is held at the scenario's value unless free_lambda: then it is searched in
// [lambda_0 / 2, min(2 lambda_0, 1.99 / t_s)] (the band of S = lambda e + e_dot is in units
// that depend on lambda; holding it keeps bands comparable with the scenario's).
#include <string>
#include <vector>

#include "vtolverify/analysis/admissibility.hpp"
#include "vtolverify/model/scenario.hpp"

namespace vtol {

enum class TuneObjective { band, margin };

struct TuneOptions {
  TuneObjective objective = TuneObjective::band;
  bool free_lambda = false;  // search lambda too (header)
  int budget = 2000;         // objective evaluations per channel
  unsigned seed = 1;         // of the search (the result is reproducible for a seed)
};

struct ChannelTune {
  int channel = 0;                 // ChannelIndex
  bool feasible = false;
  double lambda = 0, k1 = 0, k2 = 0;  // 1/s, -, units of S / s (m/s^2 or rad/s^2)
  double objective = 0;            // tune_band at the chosen point (units of S), or 1 - rho
  std::string reason;              // why infeasible: the first condition no gains can meet
  bool searched = true;            // false: a stop request came before this channel's search
  bool cut_short = false;          // a stop request ended its search before the budget
};

struct TuneResult {
  Scenario tuned;                      // the input scenario with the chosen gains
  std::vector<ChannelTune> channels;   // z, phi, theta, psi
  std::vector<Condition> conditions;   // check_gains(tuned)
  bool feasible = false;               // every channel feasible
};

/// Searches gains for `s` at its sample time (s.sim.t_s). Never throws on an infeasible
/// request: the channel says why.
TuneResult tune(const Scenario& s, const TuneOptions& o = {});

// The search's pieces, for the figure of the admissible region and the tests.
//
// The box. k1 in (-1, 1) without |k1| < 1e-6; log10 k2 in [log10 k2_max - 7, log10 k2_max]
// (k2 spans decades: the sgn bounds sit near d, the tanh optimum near k1 / t_s), with
//   sgn:  k2_max = tau_max / I_c, z: min(u_t_max - m g, m g - u_t_min) / m: the switching
//         authority 2 I k2 <= 2 tau_max (errata E22) at tau_eq = 0, a hard ceiling;
//   tanh: k2_max = 4 / t_s: every admissible point has |k1 - t_s k2| < 1 (the reaching
//         mode of either design's ZOH loop, to within the Euler design's coupling), so
//         t_s k2 < 2 with |k1| < 1; the box holds twice that.
// The margin objective's rho for sgn (no linearisation) is the radius of the certificate's
// linear part (kappa = k1), the loop channel_sums proves the band on.

/// The k2 ceiling of the box for `channel` (units of S / s: m/s^2 for z, rad/s^2 otherwise).
double tune_k2_max(const Scenario& s, int channel);

/// The band objective of the header for one channel's gains (lambda 1/s, k2 units of S / s,
/// t_s s, d the disturbance bound): units of S; +inf when the certificate's sums do not
/// converge or the fixed point in b is not reached.
double tune_band(double lambda, double k1, double k2, double t_s, double d, bool sgn, DesignModel design);

struct TunePoint {
  bool feasible = false;
  double objective = 0;      // band (units of S) or 1 - rho, when feasible
  double violation = 0;      // sum of the failing conditions' relative distances (0 when feasible)
  std::string failing;       // the first failing condition, "channel.id (value REL limit)"
};

/// Feasibility (header) and the objective of (lambda, k1, k2) for `channel` of `s`. The band
/// here is the search's floating-point estimate of tune_band (the same sums of the e_S row,
/// without the tail below ||A^M|| <= 1e-12): some 10 us against 7 ms in balls. The result's
/// band (ChannelTune::objective) is tune_band at the chosen point.
TunePoint tune_point(const Scenario& s, int channel, double lambda, double k1, double k2, TuneObjective objective);

}  // namespace vtol

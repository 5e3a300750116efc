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
// certificate.hpp) must also have radius < 1. And the scenario's requirements
// (model/requirements.hpp): the channel's radius <= spectral_radius and, for tanh, its delay
// and gain margins (margins.hpp); for phi and theta (tanh) also the cascade each closes
// (outer_loop.hpp: y -> phi_d -> phi, x -> theta_d -> theta; errata E27) meets the outer
// requirements (radius, damping_ratio, margins) at the reference outer design (tuning.cpp:
// critically damped, decaying 1.1 times faster than the radius requirement asks).
//
// Then per outer axis (unless !outer) the gains (lambda_1, lambda_2) of (25), (26): the least
// lambda_1 (the gentlest loop: the attitude commanded per metre of error) over log10 of each
// in [-3, 1] at which the cascade through the tuned inner loop meets spectral_radius,
// damping_ratio and the margins. TuneResult::requirements judges them all on the result.
//
// The flat line (tanh, band objective): near its band the law is linear and the loop reads
// k1, k2 only through c = k1 - t_s k2, so the band is flat along c = c*; the point of that
// line within kFlatTolerance (1e-3) of the band nearest the scenario's (k1, log10 k2) is
// chosen (ChannelTune::flat and its k2 range say so).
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
#include <array>
#include <string>
#include <vector>

#include "vtolverify/analysis/linear/admissibility.hpp"
#include "vtolverify/analysis/linear/margins.hpp"
#include "vtolverify/model/scenario.hpp"

namespace vtol {

enum class TuneObjective { band, margin };

struct TuneOptions {
  TuneObjective objective = TuneObjective::band;
  bool free_lambda = false;  // search lambda too (header)
  int budget = 2000;         // objective evaluations per channel
  unsigned seed = 1;         // of the search (the result is reproducible for a seed)
  bool outer = true;         // search the outer gains too (header); false: keep the scenario's
};

struct ChannelTune {
  int channel = 0;                 // ChannelIndex
  bool feasible = false;
  double lambda = 0, k1 = 0, k2 = 0;  // 1/s, -, units of S / s (m/s^2 or rad/s^2)
  double objective = 0;            // tune_band at the chosen point (units of S), or 1 - rho
  std::string reason;              // why infeasible: the first condition no gains can meet
  bool searched = true;            // false: a stop request came before this channel's search
  bool cut_short = false;          // a stop request ended its search before the budget
  // The flat line (header): k2 in [flat_k2_min, flat_k2_max] along k1 - t_s k2 = const gives
  // the band to kFlatTolerance; flat when that range is not one point.
  bool flat = false;
  double flat_k2_min = 0, flat_k2_max = 0;
};

// The outer gains of one axis (header): lambda_x1 (rad/m), lambda_x2 (rad s/m), or y's.
struct AxisTune {
  int axis = 0;                    // 0: x (through theta), 1: y (through phi)
  bool searched = true, feasible = false, cut_short = false;
  double l1 = 0, l2 = 0;
  double damping = 0, radius = 0;  // of the cascade under ZOH at the chosen gains
  std::string reason;              // why infeasible: the requirement no point met, closest first
};

struct TuneResult {
  Scenario tuned;                      // the input scenario with the chosen gains
  std::vector<ChannelTune> channels;   // z, phi, theta, psi
  std::array<AxisTune, 2> axes{};      // x, y
  std::vector<Condition> conditions;   // check_gains(tuned)
  std::vector<RequirementCheck> requirements;  // loop_requirements(tuned) (margins.hpp)
  bool feasible = false;               // every channel and axis feasible
};

/// Searches gains for `s` at its sample time (s.sim.t_s). Never throws on an infeasible
/// request: the channel says why.
TuneResult tune(const Scenario& s, const TuneOptions& o = {});

/// The outer search alone, through res.tuned's inner gains (the second half of tune): sets
/// res.axes, the outer gains of res.tuned, res.feasible (channels and axes), res.conditions
/// and res.requirements.
void tune_outer(TuneResult& res, const TuneOptions& o = {});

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
/// `own_outer`: the phi and theta searches hold the cascade they close stable (radius below
/// stable_radius, margins.hpp) at the scenario's own outer gains, not the outer requirements
/// at the reference outer design: the search when the outer gains are kept (TuneOptions::outer).
TunePoint tune_point(const Scenario& s, int channel, double lambda, double k1, double k2, TuneObjective objective,
                     bool own_outer = false);

}  // namespace vtol

#pragma once
// The falsifier: a search over admissible disturbance signals for the largest |S_c| on the
// plant as flown, by CMA-ES (pagmo2). It gives a lower end of the quasi-sliding band of
// channel c (the certificate gives an upper bound): a replayable signal whose flight reaches
// witness_flown, witness_band less the integration error a tolerance ladder estimates. The Euler band of the reaching law (36), (66)-(68) (qsm.hpp, qsm_band) is
// the paper's claim; a signal whose max |S_c| exceeds it falsifies that claim on the true
// plant.
//
// The signal. delta_c(t) = v_i held over [t_k, t_{k+1}) for the W samples
// k = k* - W + i, i = 0 .. W-1, with |v_i| <= d_c (Assumption 1, d_c = the scenario's bound
// of channel c); zero at every other sample and on every other channel. It is admissible:
// |delta| <= d everywhere. The flight runs from t = 0 to (k* + 1) t_s, so S_c(k*) is its last
// logged sample, with the scenario's plant, controller, gains, t_s, saturation, mission,
// feed-forward, timing and sensor effects. The search flies the decision vector
// x_i = v_i / d_c in [-1, 1] (CMA-ES works in a box of unit scale) and maximises
//   J(x) = max_{k* - W <= k <= k*} |S_c(k)|
// (pagmo minimises -J / (t_s d_c): O(1) values, so its flatness tolerances mean the same on
// every channel). A flight that fails (diverged, attitude singularity, solver failure) is a
// falsification outright: the trial stops there, before pagmo is given a value for it (so
// pagmo never sees a NaN), and the failed signal outranks every flown one as the trial's best.
//
// Why a short window suffices. Linearised about S = 0 (tanh S ~ S), the reaching law is
// S(k+1) = kappa S(k) + t_s delta(k), kappa = k1 - t_s k2, so
//   S(k*) = t_s sum_{j >= 0} kappa^j delta(k* - 1 - j):
// a disturbance j samples back weighs |kappa|^j. For phi, theta, psi at (84) |kappa| ~ 0.5
// (k1 = -0.5), so the samples before the window weigh at most 0.5^48 ~ 4e-15 of the first:
// nothing to gain there. z is nearly deadbeat (k_z1 = -1e-5, |kappa| = 1e-5 + t_s k_z2),
// a window of one sample would do. Under ZOH the loop is second order and its slowest mode
// decides (admissibility.hpp, zoh_closed_loop); where that mode is unstable (radius > 1) a
// longer window grows the witness, but the point is then made already (the Euler band fails
// within the first seed's flight: 2.1 times over on phi at (84), 5 ms).
//
// k*. With target_t >= 0, k* = round(target_t / t_s) (it must be >= W). Otherwise k* is
// max(W + 16, argmax_k |S_c(k)|) over the whole flight, k t_s <= T, of the calm flight: the
// scenario with every disturbance set to zero. The signal is zero outside the window, so this
// is the flight the window's disturbance rides on (the scenario's own disturbance is not
// flown), and its largest |S_c| is where the mission loads the channel most (for z the
// reference's acceleration, through the hold term and the printed feed-forward, qsm.hpp: 7.9 s
// on the paper's mission; for phi and theta 18.0 s, where the x and y moves tilt the vehicle
// most and the coupling terms are largest). Searched only over the first 5 s (before
// 2026-12-22), phi at (86), 1 ms found 1.434e-4 rad/s; at 18.0 s 1.530e-4. The argmax is
// the first k within 1e-9 t_s d_c of the maximum, so that round-off in an S that is 0 in
// exact arithmetic does not move k* to a random late sample: on the attitude channels before
// the x, y motion S is exactly 0, the first maximum is k = 0 and k* = W + 16. The 16 samples
// let the transient of the controller's memory at t = 0 (desired-rate differences) die out.
//
// The initial population (before CMA-ES's first generation; pagmo starts its mean at the
// best of it):
//   (a) the bang-bang sequence that maximises the linearised S(k*) above: x_i =
//       sgn(kappa^(W-1-i)) (alternating for kappa < 0), and its negative;
//   (b) all +1 and all -1;
//   (c) the same for the ZOH loop (admissibility.hpp, zoh_closed_loop): x_i = sgn(h A^j b),
//       j = W-1-i, with h = [lambda, 1] (S = lambda e + e_dot) and b = [t_s^2 / 2, t_s] (a held
//       acceleration over one step), and its negative; on the Euler plant (a) is exact, on
//       the true plant (c) is the linear optimum;
//   the rest uniform in the box, from the trial's seed (all of it with seeded = false, to
//   measure what the search does alone). For a channel that is linear about S = 0 the
//   supremum of a linear function over the box is a vertex, the one the matching seed
//   names: CMA-ES then has nothing to add, and a trial's best is that seed's J.
//
// Protocol (ARCH-COMP falsification): `trials` independent runs with seeds seed, seed + 1,
// ..., each with a budget of `budget` simulations, every objective evaluation counted (the
// initial population included). CMA-ES with force_bounds; when it stops on its own flatness
// tolerances before the budget is spent it is restarted from the best signal found so far
// (a fresh step size and covariance), until the budget is spent. A trial records the count
// at its first simulation with J > `threshold` (the band it falsifies, or a failed flight)
// and searches on: it stops early only at a failed flight or at its first J > `stop_at` (the
// certified band, which a right proof makes unreachable), so that the witness is the best
// the budget finds, not the first signal past the claim. FalsifierTrial::simulations is what
// each trial really flew. falsification_rate = falsified trials / trials;
// median_simulations_to_falsify is the median of those counts over the falsified trials.
//
// Warm start (cost). A flight from t = 0 costs k* + 1 samples, and for z k* is where the
// reference's acceleration peaks (2.1 s: 2114 samples at 1 ms, 47 s for 10 x 1500 flights on
// one core). With warm_start the search's flights start instead at k0 = k* - W - 16 from the
// state the calm flight (every disturbance zero) reached there, with the mission shifted by
// k0 t_s: before the window the signal is zero, so the search's flight is the calm flight's
// tail. What differs from the flight from rest: the controller starts without memory (its
// desired-attitude rates and backward-difference errors start at 0, as at t = 0; 16 samples
// before the window), the mission's times are formed from shifted operands (last bits), and
// jitter, drops and sensor noise, where the scenario has them, are drawn for the shifted
// sample numbers. The search's J (FalsifierTrial::best, the
// threshold test) is on these flights; witness_band_search and witness_band fly the best
// signal again from t = 0. With k0 <= 0 (the attitude channels' k* = W + 16) nothing changes.
//
// The witness: the best signal over all trials, flown again on CVODE with the scenario's
// solver settings (witness_flown); `replay` is that flight's scenario, so simulate(replay)
// reproduces witness_flown bit for bit. The same flight with both CVODE tolerances 100 times
// tighter gives a second value; their difference is witness_error, the tolerance ladder's
// estimate of witness_flown's integration error (an estimate, not a proof: two rungs can
// share a bias), and witness_band = witness_flown - witness_error is the witness's lower end,
// the value compared with a certificate. Where the two rungs end with different statuses the
// error bar is the whole value (no lower end is claimed). The caller writes `witness` to a file
// (disturbance_table.hpp).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vtolverify/model/disturbance.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/sim/trajectory.hpp"

namespace vtol {

struct FalsifierOptions {
  int window = 48;            // W, samples of the signal before k*
  int budget = 1500;          // simulations per trial
  int trials = 10;
  std::uint64_t seed = 1;     // trial i uses seed + i
  int population = 0;         // 0: pagmo's default 4 + floor(3 ln W)
  IntegratorKind search = IntegratorKind::arkode;  // the integrator of the search's flights
  double target_t = -1.0;     // s; < 0: k* chosen as in the header comment
  std::optional<double> threshold;  // the band to break (units of S_c); falsified when J > it (counted)
  std::optional<double> stop_at;    // a trial ends at its first J above this (the certified band)
  int threads = 1;            // trials run on this many threads (each its own problem)
  bool seeded = true;         // false: the whole initial population uniform (the search alone)
  bool warm_start = true;     // the search's flights start at k* - W - 16 (see above)
  // falsifier_calm_flight(s), when the caller has it (run_certify flies it once for the four
  // channels); unset, falsify flies it.
  std::shared_ptr<const Trajectory> calm;
};

struct FalsifierTrial {
  std::uint64_t seed = 0;
  int simulations = 0;                        // objective evaluations spent
  std::optional<int> simulations_to_falsify;  // the count at the first falsifying one
  double best = 0.0;                          // largest J found on the search's flights (units of S_c)
  bool flight_failed = false;                 // its best signal made the flight fail
};

struct FalsifierResult {
  int channel = 0;                 // ChannelIndex
  double witness_band = 0.0;       // the witness's lower end: witness_flown - witness_error (units of S_c)
  double witness_flown = 0.0;      // J of the best signal on CVODE at the scenario's tolerances (replay)
  double witness_error = 0.0;      // |witness_flown - J at tolerances / 100|, the ladder's error bar
  double witness_band_search = 0.0;  // J of the best signal on the search integrator, from t = 0
  RunStatus witness_status = RunStatus::ok;  // of the CVODE flight; not ok: J over its logged samples
  long target_k = 0;               // k*
  int window = 0;                  // W
  std::vector<FalsifierTrial> trials;
  double falsification_rate = 0.0;
  std::optional<double> median_simulations_to_falsify;
  DisturbanceTable witness;        // rows k = 0 .. k*-1; channel c holds the signal, others 0
  Scenario replay;                 // kinds table, T = (k* + 1) t_s, CVODE
  double seconds = 0.0;            // wall-clock time of falsify()
};

/// Searches channel `channel`'s admissible signals for the largest |S_c| (see above).
/// Throws std::invalid_argument naming the problem: a channel out of range, a bound d_c of 0,
/// W < 1, trials < 1, a budget below the population, a population below 5 (CMA-ES), a
/// target_t with k* < W, or a T shorter than the flight.
FalsifierResult falsify(const Scenario& s, int channel, const FalsifierOptions& o);

/// k* of the header comment for scenario `s` (its sample time, mission, gains).
long falsifier_target_k(const Scenario& s, int channel, const FalsifierOptions& o);
/// The calm flight of the header: `s` with every disturbance set to zero, to T.
Trajectory falsifier_calm_flight(const Scenario& s);
/// The tolerance ladder's second rung: `s` with both CVODE tolerances 100 times tighter (the
/// witness's error bar, and simulate --check-certificate's).
Scenario ladder_rung(const Scenario& s);

/// The flight of signal `v` (v[i] = delta_c at sample k* - W + i, units of delta_c): `s` with
/// kind table on every channel (amplitudes the bounds, so the bounds stay), the table holding
/// v for channel c and zeros elsewhere, T = (k* + 1) t_s, `integrator` for the hybrid plant
/// (the scenario's plant kind is kept).
Scenario falsifier_flight(const Scenario& s, int channel, long target_k, const std::vector<double>& v,
                          IntegratorKind integrator);

/// Seed (c) of the header: x_i = sgn(h A^j b), j = W - 1 - i, the ZOH loop's linear optimum
/// for a peak of S_c W samples after the window's first (units of d_c, entries +-1).
std::vector<double> zoh_linear_optimum(const Scenario& s, int channel, int W);

/// J = max |S_c(k)| over the logged samples k* - W <= k <= k*.
double window_peak(const Trajectory& traj, int channel, long target_k, int window);

}  // namespace vtol

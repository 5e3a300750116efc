#pragma once
// The horizon falsifier: a search over admissible disturbance signals on every channel at once
// and over the certificate's whole horizon, for a flight that leaves a certificate (the proof
// falsified) or that drives the outer loop furthest from the nominal flight. It is the test of
// the proof as a whole that the per-channel falsifier (falsifier.hpp: one channel, a window
// before its worst sample, the band alone) cannot be: delta_z moves x and y through the
// attitude (thrust times phi, theta), and the outer loop is nearly undamped, so a signal over
// the whole flight can pump it.
//
// The signal (units: each channel's bound d_c; admissible, |delta_c| <= d_c everywhere). Per
// channel c with d_c > 0, over the samples k = 0 .. N-1 of the horizon (t_k = k t_s):
//   delta_c(k) = d_c w_{c,i}                          in the window k = k*_c - W + i, i < W,
//   delta_c(k) = d_c a_c sq(omega_c t_k + pi phi_c) m_c(k)   elsewhere,
// sq = the sign of sin (a bang-bang carrier), omega_c = omega_0 4^{f_c} (f_c in [-1, 1]: a
// quarter to four times omega_0, the outer oscillator's frequency: sqrt(g lambda_y1) for the
// carriers that drive y, phi's and z's modulated by sgn phi, sqrt(g lambda_x1) for the rest),
// and for z the modulation m_z(k) = sgn theta(k) (mu_z > 1/3), sgn phi(k) (mu_z < -1/3) or 1,
// theta and phi those of the calm flight (every disturbance zero; sgn 0 = +1). The modulation is the pump: the
// thrust cancels delta_z, so delta_z reaches x as -theta delta_z and y as phi delta_z; with
// delta_z's sign following theta's the x error is forced by d_z |theta| sq(.), a carrier at
// the oscillator's frequency. k*_c is the per-channel falsifier's (falsifier_target_k: the calm
// flight's worst sample over the horizon), and the window's values are free per sample, so the
// linear bang-bang at the whole flight's worst time is in the family. The decision vector
// x in [-1, 1]^n holds, per active channel, a_c, f_c, phi_c (and mu_z for z) and the W window
// values.
//
// The objective. `certificate`: J = flight_ratio (certificate.hpp), the largest ratio of the
// flight's peak to any bound the certificate states (every band, |e_c|, torque, the outer
// loop's tracking, angles and enclosure), at the samples each bound covers; J > 1 falsifies
// the proof. `outer_excursion`: J = the largest ratio of the outer loop's twelve quantities
// (certificate.hpp, OuterEnvelope) to the scenario's own flight (Certificate::nominal_outer);
// J > 2 is counted (the excursion the outer loop's pumping was found to reach). The flight is
// the scenario (plant, controller, timing, sensor effects) with every channel of kind table,
// flown on the search integrator over the samples t_k <= T_h: T_h the certificate's horizon
// (the largest `until` of its certified channels, at most the scenario's T) for `certificate`,
// the scenario's T for `outer_excursion`. A flight counts as leaving the certificate when it
// diverges, meets the attitude singularity or turns non-finite before a sample a bound covers
// (flight_ratio); a solver failure is numerical and does not count.
//
// Seeds (before CMA-ES's first generation): the windows at the ZOH loop's linear optimum
// (falsifier.hpp, zoh_linear_optimum) on every channel with no carrier, and its negative; the
// same with the z carrier at omega_0 modulated by theta, by phi, and at 2 omega_0 (parametric)
// by theta; and with the phi and theta carriers at omega_0 (the oscillator forced through the
// attitude); the rest uniform. Protocol: ARCH-COMP, as falsifier.hpp (analysis/searches/signal_search.hpp):
// trials x budget, every flight counted; a trial counts at its first J above the threshold and
// stops early only at a failed flight or J > 1 on the `certificate` objective.
//
// The witness: the best signal over all trials flown again on CVODE at the scenario's
// tolerances and at tolerances / 100; its ratio on each, and the lower end min - |difference|
// (the ladder's estimate, not a proof; infinite where both ratios are, a peak above 0 against a
// stated bound of 0; 0 where the rungs end differently). `contradiction` is set when that lower
// end is above 1, or when both rungs leave the certificate by failing: a flight leaving a
// proven bound, never hidden.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vtolverify/analysis/proofs/certificate.hpp"
#include "vtolverify/analysis/searches/falsifier.hpp"
#include "vtolverify/model/disturbance.hpp"
#include "vtolverify/model/scenario.hpp"

namespace vtol {

enum class HorizonObjective { certificate, outer_excursion };

struct HorizonFalsifierOptions {
  HorizonObjective objective = HorizonObjective::certificate;
  int window = 24;            // W, samples per channel before its k*
  int budget = 300;           // simulations per trial
  int trials = 10;
  std::uint64_t seed = 1;     // trial i uses seed + i
  int population = 0;         // 0: pagmo's default 4 + floor(3 ln n)
  int threads = 1;
  bool seeded = true;         // false: the initial population uniform (the search alone)
  IntegratorKind search = IntegratorKind::rk4;  // the search's flights (the witness flies CVODE)
};

struct HorizonFalsifierResult {
  HorizonObjective objective = HorizonObjective::certificate;
  double horizon = 0.0;               // T_h (s)
  std::size_t dimension = 0;          // n
  std::array<long, 4> target_k{};     // k*_c (-1: the channel has d_c = 0)
  std::vector<FalsifierTrial> trials;
  double falsification_rate = 0.0;    // trials with J above the threshold / trials
  std::optional<double> median_simulations_to_falsify;
  double threshold = 1.0;             // 1 (certificate) or 2 (outer excursion)
  double best_search = 0.0;           // J of the best signal on the search integrator, from t = 0
  FlightRatio witness;                // the best signal on CVODE against the certificate
  double witness_fine = 0.0;          // its certificate ratio at tolerances / 100
  double witness_low = 0.0;           // min of the two less their difference
  double outer_to_nominal = 0.0;      // the CVODE witness's outer loop / the nominal flight's (largest quantity)
  std::string outer_quantity;         // which: e, r, r_dot, d2, d2p or p of phi_d or theta_d
  double outer_to_enclosure = 0.0;    // the same against the certified enclosure (0: not built)
  RunStatus witness_status = RunStatus::ok;
  bool contradiction = false;
  DisturbanceTable signal;            // the witness, every channel, rows k = 0 .. N-1
  Scenario replay;                    // its flight on CVODE
  double seconds = 0.0;
};

/// Searches (above). Throws std::invalid_argument naming the problem: no certified channel
/// (objective certificate), a nominal outer loop at rest (objective outer_excursion: nothing to
/// compare with), every bound d_c 0, W < 1, trials or threads < 1, a budget below the
/// population.
HorizonFalsifierResult falsify_horizon(const Scenario& s, const Certificate& cert, const HorizonFalsifierOptions& o);

/// The CMA-ES population of a search of `s` with options `o` (the budget must reach it).
int horizon_population(const Scenario& s, const HorizonFalsifierOptions& o);

const char* to_string(HorizonObjective o);

}  // namespace vtol

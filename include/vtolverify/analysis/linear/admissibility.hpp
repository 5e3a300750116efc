#pragma once
// Gain admissibility: every condition the paper's stability argument needs, evaluated for a
// scenario's gains, sample time, disturbance bounds and limits (`vtolverify check-gains`).
//
// Per sliding channel c in {z, phi, theta, psi} with gains k1, k2, lambda, sample time t_s
// and disturbance bound d (computed from the scenario's disturbance model); [laws] names
// the law a condition bears on (below):
//   k2_lower_bound   k2 > d (1 + k1) / (1 - k1)          (34), (60)-(62); needs k1 < 1   [sgn]
//   k2_ts_bound      (t_s k2 - k1) / t_s > d             (34), (60)-(62)                 [sgn]
//   k2_crossing      k2 > d max(1, (1 + k1) / (1 - k1))  (40), (78)-(80); errata E23     [sgn]
//   k1_theorem       k_z1 < -1 (Theorem 1) | k_c1 < 1 (Theorem 2)                        [both]
//   k1_proof         k_z1 < 1  (proof of Theorem 1; errata E10)          [z only]        [both]
//   k1_nonzero       k1 != 0                              (34), (62)                      [both]
//   lambda_positive  lambda > 0                           (34), (60)-(62)                 [both]
//   lambda_convergence  0 < t_s lambda < 2                (31), (51)-(53): |1 - t_s lambda| < 1
//   lambda_monotone     t_s lambda <= 1                   (31), (51)-(53): no sign alternation
//                                                         (t_s lambda = 1 is deadbeat)  [both]
//   switching_authority 2 b^-1 k2 within the actuator range (errata E22, below)          [sgn]
//   euler_spectral_radius, zoh_spectral_radius < 1        sampled-data (derived below)   [tanh]
//   tanh_linear_band t_s d / (1 - |c|) < 0.1              the tanh law's band (below)    [tanh]
// and, for the limits: hover_thrust m g <= u_t_max, disturbance_thrust m (g + d_z) <= u_t_max
// (z); torque_authority I d <= tau_max (phi, theta, psi); for the outer loop (x, y):
// lambda_x1, lambda_x2 > 0 and lambda_y1, lambda_y2 > 0 ((25), (26)); and the cascade
// (analysis/linear/outer_loop.hpp) on the Euler model and under ZOH:
//   cascade_euler_spectral_radius, cascade_zoh_spectral_radius < 1                       [tanh]
//   cascade_damping_ratio  zeta of the outer pair under ZOH > 0 (information; the decay
//                          rate Re(s) and the frequency in the note)                     [tanh]
//
// Crossing (errata E23). From S(k) -> 0+ the sgn reaching law (36) gives
//   S(k+1) = k1 S(k) - t_s k2 + t_s delta(k) -> -t_s (k2 - delta(k)),
// and the disturbance that keeps S from crossing zero is delta(k) = +d, not -d as (40) and
// (78)-(80) take it: S(k+1) -> -t_s (k2 - d). Crossing back needs, with delta(k+1) = -d
// (which now opposes it) and sgn S(k+1) = -1,
//   S(k+2) = k1 S(k+1) + t_s k2 - t_s d = -k1 t_s (k2 - d) + t_s (k2 - d) = t_s (1 - k1)(k2 - d),
// positive iff k2 > d (1 - k1 > 0). So for k1 < 0 the trajectory crosses in the limit
// S -> 0+ only if k2 > d; there k1 S(k) < 0 helps crossing, so S -> 0+ is the worst start.
// (34) and (60)-(62) do not imply it: at k1 = -0.5 their first inequality asks k2 > d / 3,
// the second (t_s k2 - k1) / t_s > d is k2 > d + k1 / t_s, vacuous. For 0 <= k1 < 1,
// k1 S(k) >= 0 opposes crossing and the worst start is the band's edge S = t_s (k2 + d)
// (qsm.hpp); from there S(k+1) = k1 t_s (k2 + d) - t_s (k2 - d) < 0 iff
// k2 > d (1 + k1) / (1 - k1), which is (34)'s first inequality and is >= d. Together:
// k2 > d max(1, (1 + k1) / (1 - k1)); undefined for k1 >= 1.
//
// Which law a condition bears on (errata E24). Theorems 1-2 state the tanh law, their
// proofs treat sgn. S carries units (m/s, rad/s), so tanh's boundary layer |S| ~ 1 is far
// wider than the bands (1e-4..1e-3): near the band tanh S ~ S and the law is linear,
//   S(k+1) ~ (k1 - t_s k2) S + t_s delta = c S + t_s delta,
// which never forces a crossing; its band is b_lin = t_s d / (1 - |c|) (the fixed point of
// b = |c| b + t_s d), which grows with k2 when k1 < 0 (|c| = |k1| + t_s k2). The k2 bounds
// of (34), (60)-(62), k2_crossing and switching_authority therefore bear on the sgn law
// only; the linearised loops (spectral radii, the cascade) and tanh_linear_band on tanh
// only (sgn has no linearisation); the rest on both. tanh_linear_band is information: its
// value is b_lin, its limit 0.1 (tanh S / S > 0.9967 for |S| < 0.1, so b_lin is the band
// to 0.4 %); qsm_band (qsm.hpp) iterates the nonlinear map (too costly to evaluate here,
// where admissible_ts calls check_gains thousands of times; the tests compare the two).
//
// Switching authority (errata E22). The sgn law's torque is I (tau_eq / I - k2 sgn S): one
// flip of sgn S steps it by 2 I k2. Both I (tau_eq / I +- k2) lie in [-tau_max, tau_max]
// only if 2 I k2 <= 2 tau_max - 2 |tau_eq|; at best (tau_eq = 0) 2 I k2 <= 2 tau_max, the
// comparison made (value 2 I k2, limit 2 tau_max). For z the step 2 m k_z2 about hover
// thrust m g must fit in 2 min(u_t_max - m g, m g - u_t_min).
//
// Marginal radii. Where |rho - 1| <= kMarginalRadius (1e-12, some 4500 rounding units of an
// eigenvalue of a 2x2 with entries of order 1) the note says the radius is 1 to rounding, and
// the condition fails: a loop with no margin is not counted stable, by check-gains, F5, tune
// and assess alike (margins.hpp's stable_radius). (84)'s theta at t_s = 5 ms is such a case: the
// characteristic polynomial p(z) = z^2 - tr A_zoh z + det A_zoh has
//   p(-1) = 2 (1 + c - t_s lambda)   (tr = 1 + c - u + u (c - 1) / 2, det = c (1 - u / 2) - u / 2,
//                                     u = t_s lambda)
// and 1 + k1 - t_s (k2 + lambda) = 1 - 0.5 - 0.005 (10 + 90) = 0: z = -1 is an eigenvalue.
//
// Sampled-data spectral radius. Linearise one channel about its sliding surface: tanh S ~ S
// (sgn has no linearisation), disturbance and the drift a0 and the reference cancelled exactly. In error
// coordinates (e, e_dot), with w the error acceleration held over [t_k, t_{k+1}] and
// c = k1 - t_s k2, the law (33)/(57)-(59) sets
//   t_s w = -lambda e - (1 + t_s lambda) e_dot + c S,   S = lambda e + e_dot,
//         = lambda (c - 1) e + (c - 1 - t_s lambda) e_dot.
// (a) On the Euler model e' = e + t_s e_dot, e_dot' = e_dot + t_s w:
//   A_euler = [ 1                  t_s             ]
//             [ lambda (c - 1)     c - t_s lambda  ]
//   with eigenvalues c and 1 - t_s lambda (the reaching law and the surface dynamics (31)).
// (b) On the true double integrator under zero-order hold, e' = e + t_s e_dot + t_s^2 w / 2:
//   A_zoh = [ 1 + t_s lambda (c - 1) / 2     t_s (1 + c - t_s lambda) / 2 ]
//           [ lambda (c - 1)                 c - t_s lambda               ]
// The law is designed for (a); (b) is what it meets on a flight computer.
// The zoh design (controller.hpp, errata E28) divides the commanded acceleration by
// beta = 1 + t_s lambda / 2: with gamma = 1 / beta,
//   t_s w = gamma (lambda (c - 1) e + (c - 1 - t_s lambda) e_dot),
// and (a), (b) with this w. On the ZOH model its eigenvalues are c (S(k+1) = c S exactly) and
// (2 - t_s lambda) / (2 + t_s lambda) (the surface: S = 0 at both ends of a sample). So the
// reaching mode is the Euler design's on the Euler model, while the surface mode is the
// bilinear image of -lambda, not 1 - t_s lambda: the two radii agree where |c| dominates.
// Every radius condition below is of the scenario's design model (controller.design_model);
// lambda_convergence is (31)'s |1 - t_s lambda| < 1 for either design, but for the zoh design
// it counts on the Euler loop model only: under ZOH that design's surface is stable for every
// t_s lambda > 0 (errata E28), while on the Euler model it is not.
#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vtolverify/model/scenario.hpp"

namespace vtol {

/// The model a linearised loop is evaluated on: the Euler model (19)-(24) or the double
/// integrator under zero-order hold.
enum class LoopModel { euler, zoh };

struct Condition {
  std::string channel;    // z, phi, theta, psi, x, y
  std::string id;         // e.g. k2_lower_bound, zoh_spectral_radius
  std::string reference;  // the paper's equation, or "sampled-data"
  std::string relation;   // "<", ">", "<=", "!=" : pass when value RELATION limit
  double value = 0.0;
  std::optional<double> limit;  // nullopt when undefined (e.g. k1 >= 1 in k2_lower_bound)
  double margin = 0.0;    // signed distance to the limit, positive when it holds
  bool pass = false;
  std::string note;       // why a limit is undefined, or what the condition means
  std::string laws = "both";   // the law it bears on: "sgn", "tanh" or "both" (errata E24)
  bool informational = false;  // shown, never decides admissibility or an exit status
  // Counts on the Euler loop model only: the zoh design's lambda_convergence, whose surface
  // mode is stable for every t_s lambda > 0 under ZOH but not on the Euler model (errata E28).
  bool euler_model_only = false;
  // Where what is evaluated differs from what the paper prints: the printed condition and
  // the erratum that explains the difference ("" where they agree).
  std::string printed{};  // e.g. "k_z1 < -1 (Theorem 1)"
  std::string erratum{};  // e.g. "E10"
};

/// The laws condition `id` bears on (header): "sgn", "tanh" or "both".
std::string condition_laws(const std::string& id);
/// Whether a condition bearing on `laws` bears on `controller`'s law.
bool bears_on(const std::string& laws, ControllerType controller);

/// |rho - 1| at or below this counts as a radius of 1 to rounding (header).
inline constexpr double kMarginalRadius = 1e-12;

/// The 2x2 linearised closed loops of the derivation above, for the law derived on `design`.
Eigen::Matrix2d euler_closed_loop(double k1, double k2, double lambda, double t_s,
                                  DesignModel design = DesignModel::euler);
Eigen::Matrix2d zoh_closed_loop(double k1, double k2, double lambda, double t_s,
                                DesignModel design = DesignModel::euler);
/// Largest eigenvalue modulus of a 2x2 matrix.
double spectral_radius(const Eigen::Matrix2d& A);

// The open loop of one channel, x = (e, e_dot) (m, m/s for z; rad, rad/s for the angles),
// driven by the error acceleration w (m/s^2, rad/s^2) held over each sample of t_s (s):
// the continuous double integrator x_dot = A_c x + B_c w, A_c = [[0, 1], [0, 0]],
// B_c = [0, 1]^T, discretised
//   zoh:   x(k+1) = A x(k) + B w(k) with [A B; 0 1] = exp([A_c B_c; 0 0] t_s) (Van Loan),
//   euler: A = I + t_s A_c, B = t_s B_c (the model (19)-(24) the proofs use).
// The sliding law sets w(k) = K x(k) (derivation above), and the closed loops are
//   euler_closed_loop = A_euler + B_euler K,  zoh_closed_loop = A_zoh + B_zoh K.
struct DiscretePlant {
  Eigen::Matrix2d A;
  Eigen::Vector2d B;
};
DiscretePlant discretise_double_integrator(double t_s, LoopModel model);
/// K of w = K x (1/s^2, 1/s): (gamma / t_s) [lambda (c - 1), c - 1 - t_s lambda], c = k1 - t_s k2,
/// gamma = 1 for the Euler design, 1 / (1 + t_s lambda / 2) for the zoh design.
Eigen::RowVector2d sliding_feedback(double k1, double k2, double lambda, double t_s,
                                    DesignModel design = DesignModel::euler);

// The ZOH loop as flown with a computation delay or a backward-difference velocity error
// (simulator.hpp, controller.hpp). State (e, e_dot[, w_prev][, e_prev]):
//   delay D = delay t_s (0 <= delay < 1): the previous input's acceleration w_prev stays on
//     for D, the new one w for the rest r = t_s - D of the interval, so
//       e'     = e + t_s e_dot + w_prev (D^2 / 2 + D r) + w r^2 / 2,
//       e_dot' = e_dot + w_prev D + w r,            w_prev' = w;
//   backward difference: the law reads e_hat_dot = (e - e_prev) / t_s instead of e_dot, so
//       t_s w = lambda (c - 1) e + (c - 1 - t_s lambda) e_hat_dot,   e_prev' = e.
// With delay 0 and the measured velocity it is zoh_closed_loop.
Eigen::MatrixXd zoh_closed_loop_flown(double k1, double k2, double lambda, double t_s, double delay,
                                      bool backward_difference, DesignModel design = DesignModel::euler);
/// The eigenvalues of a square matrix (Eigen's real Schur method, the suite's one
/// instantiation of it for dynamic sizes).
Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& A);
/// Largest eigenvalue modulus of a square matrix.
double spectral_radius(const Eigen::MatrixXd& A);

/// The condition `id` of channel `ch` in `cs`, or nullptr.
inline const Condition* find_condition(const std::vector<Condition>& cs, const std::string& ch, const std::string& id) {
  for (const Condition& c : cs) {
    if (c.channel == ch && c.id == id) return &c;
  }
  return nullptr;
}

/// Every condition for the scenario's gains at its sample time.
std::vector<Condition> check_gains(const Scenario& s);

/// {channel, id, reference, relation, value, limit, margin, pass, note, laws, informational,
/// printed, erratum}; limit null when undefined, printed and erratum null where the paper's
/// condition is the one evaluated.
nlohmann::json to_json(const Condition& c);

// ---- Which sample times are admissible --------------------------------------------------
// "Admissible on a model" means: every condition that decides stability of the scenario's law
// holds, with the spectral radius of that model's linearised loop:
//   counted:      the conditions bearing on the law (laws above): for sgn (DTSMC) (34),
//                 (60)-(62) both inequalities, k2_crossing and switching_authority; for tanh
//                 (DTQSMC) the chosen model's spectral radius < 1; for both k1 < 1 as in the
//                 proofs (for z the proof of Theorem 1, errata E10); k1 != 0; lambda > 0;
//                 0 < t_s lambda < 2; the thrust and torque limits; the outer-loop gains
//                 positive;
//   not counted:  Theorem 1's k_z1 < -1 as printed (errata E10: meeting it destabilises the
//                 reaching law; K1Reading::theorem counts it instead of the proof's k_z1 < 1), t_s lambda <= 1 (sign alternation of a convergent error, not
//                 instability), the other model's spectral radius, informational conditions,
//                 those bearing on the other law only.
// The cascade's radius is whole-loop stability, not a property of a sliding channel: it
// never counts for the per-channel answers z, phi, theta, psi. For the answer "all" it
// counts (the chosen model's cascade_*_spectral_radius, tanh law) in the whole-loop scope;
// in the sliding-loop scope "all" is the intersection of the four sliding channels and the
// outer gains' signs, as before the cascade was analysed. On (84) and (86) the Euler cascade
// grows at every t_s (Re(s) ~ -g lambda_x2 / 2 + t_s g lambda_x1 / 2 > 0 once
// t_s > lambda_x2 / lambda_x1 = 0.1 ms), so the whole-loop Euler answer "all" is empty;
// under ZOH the cascade decays wherever the sliding loops are stable (tests).
enum class AdmissibilityScope { sliding_loops, whole_loop };

// The reading of the k_z1 sign condition that counts (errata E10): the proof's k_z1 < 1
// (every caller but one), or Theorem 1's k_z1 < -1 as printed (`check-gains --k1-sign
// theorem`, to show that no stable design meets it).
enum class K1Reading { proof, theorem };

/// Whether condition `c` decides admissibility of a `controller` law on `model` (see above).
bool decides_admissibility(const Condition& c, ControllerType controller, LoopModel model,
                           AdmissibilityScope scope = AdmissibilityScope::sliding_loops,
                           K1Reading k1 = K1Reading::proof);

// What `check-gains` counts for its exit status and a campaign for its gains_admissible:
// admissibility on the model the flight computer meets (the double integrator under ZOH),
// for the whole loop (the ZOH cascade counts), the proof's reading of k_z1 unless told.
inline constexpr LoopModel kGainsModel = LoopModel::zoh;
inline constexpr AdmissibilityScope kGainsScope = AdmissibilityScope::whole_loop;
inline bool counted_by_check_gains(const Condition& c, ControllerType controller,
                                   K1Reading k1 = K1Reading::proof) {
  return decides_admissibility(c, controller, kGainsModel, kGainsScope, k1);
}

/// A closed interval of sample times [lo, hi] (s).
struct TsInterval {
  double lo = 0.0, hi = 0.0;
};

struct TsAdmissibility {
  std::string channel;                 // z, phi, theta, psi, or "all" (every channel, x and y too)
  std::vector<TsInterval> admissible;  // where every deciding condition holds, in order
  std::string first_failing;           // "channel.id" failing just above the first interval ("" if none)
};

/// Where in [t_min, t_max] (s) the scenario's gains are admissible on `model`, per sliding
/// channel and for all together. The conditions are evaluated on a grid of spacing `step`
/// (s) from t_min; every edge between a passing and a failing grid point is refined by
/// bisection to `tol` (s), so an interval's ends are within `tol` of the true edge. A
/// stretch narrower than `step` between two grid points of the same result can be missed.
std::vector<TsAdmissibility> admissible_ts(const Scenario& s, LoopModel model, double t_min, double t_max,
                                           double step, double tol,
                                           AdmissibilityScope scope = AdmissibilityScope::sliding_loops);

/// The largest-t_s search of `check-gains --max-ts` and `assess` (s): from 10 us (below every
/// t_s a flight computer runs) to 100 ms (beyond every admissible t_s of (84), (86): t_s lambda
/// < 2 ends them by 40 ms), a grid step of 0.1 ms, edges bisected to 0.1 us.
struct TsSearch {
  double t_min, t_max, step, tol;
};
inline constexpr TsSearch kMaxTsSearch{1e-5, 0.1, 1e-4, 1e-7};

}  // namespace vtol

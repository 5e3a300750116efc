#pragma once
// Gain admissibility: every condition the paper's stability argument needs, evaluated for a
// scenario's gains, sample time, disturbance bounds and limits (`vtolverify check-gains`).
//
// Per sliding channel c in {z, phi, theta, psi} with gains k1, k2, lambda, sample time t_s
// and disturbance bound d (computed from the scenario's disturbance model):
//   k2_lower_bound   k2 > d (1 + k1) / (1 - k1)          (34), (60)-(62); needs k1 < 1
//   k2_ts_bound      (t_s k2 - k1) / t_s > d             (34), (60)-(62)
//   k1_theorem       k_z1 < -1 (Theorem 1) | k_c1 < 1 (Theorem 2)
//   k1_proof         k_z1 < 1  (proof of Theorem 1; errata E10)          [z only]
//   k1_nonzero       k1 != 0                              (34), (62)
//   lambda_positive  lambda > 0                           (34), (60)-(62)
//   lambda_convergence  0 < t_s lambda < 2                (31), (51)-(53): |1 - t_s lambda| < 1
//   lambda_monotone     t_s lambda <= 1                   (31), (51)-(53): no sign alternation
//                                                         (t_s lambda = 1 is deadbeat)
//   switching_authority b^-1 k2 within the actuator limit [DTSMC only]: the sgn law steps its
//                    input by m k_z2 or I k2 every sample (margin above hover for z)
//   euler_spectral_radius, zoh_spectral_radius < 1        sampled-data (derived below)
// and, for the limits: hover_thrust m g <= u_t_max, disturbance_thrust m (g + d_z) <= u_t_max
// (z); torque_authority I d <= tau_max (phi, theta, psi); for the outer loop (x, y):
// lambda_x1, lambda_x2 > 0 and lambda_y1, lambda_y2 > 0 ((25), (26)).
//
// Sampled-data spectral radius. Linearise one channel about its sliding surface: tanh S ~ S
// (sgn has no linearisation; the same matrices are reported for both), disturbance and
// saturation left out, the drift a0 and the reference cancelled exactly. In error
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
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vtolverify/model/scenario.hpp"

namespace vtol {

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
};

/// The 2x2 linearised closed loops of the derivation above.
Eigen::Matrix2d euler_closed_loop(double k1, double k2, double lambda, double t_s);
Eigen::Matrix2d zoh_closed_loop(double k1, double k2, double lambda, double t_s);
/// Largest eigenvalue modulus of a 2x2 matrix.
double spectral_radius(const Eigen::Matrix2d& A);

/// Every condition for the scenario's gains at its sample time.
std::vector<Condition> check_gains(const Scenario& s);

/// {channel, id, reference, relation, value, limit, margin, pass, note}; limit null when undefined.
nlohmann::json to_json(const Condition& c);

// ---- Which sample times are admissible --------------------------------------------------
// "Admissible on a model" means: every condition that decides stability of the scenario's law
// holds, with the spectral radius of that model's linearised loop:
//   counted:      (34), (60)-(62) both inequalities; k1 < 1 as in the proofs (for z the proof
//                 of Theorem 1, errata E10); k1 != 0; lambda > 0; 0 < t_s lambda < 2; the
//                 thrust and torque limits; the outer-loop gains positive; the chosen model's
//                 spectral radius < 1; switching_authority for the sgn law (DTSMC) only;
//   not counted:  Theorem 1's k_z1 < -1 as printed (errata E10: meeting it destabilises the
//                 reaching law), t_s lambda <= 1 (sign alternation of a convergent error, not
//                 instability), the other model's spectral radius, switching_authority for the
//                 tanh law (DTQSMC).
enum class LoopModel { euler, zoh };

/// Whether condition `c` decides admissibility of a `controller` law on `model` (see above).
bool decides_admissibility(const Condition& c, ControllerType controller, LoopModel model);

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
                                           double step, double tol);

}  // namespace vtol

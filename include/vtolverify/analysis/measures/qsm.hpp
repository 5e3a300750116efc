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
//   tanh: no closed form for the band; sup |g| over [0, b] is max(|g(b)|, |g(S*)|) with S*
//         the one critical point of g on S > 0, sech^2 S* = k1 / (t_s k2), where it lies
//         below b (g' = k1 - t_s k2 sech^2 S is monotone in S).
// No band exists when |k1| >= 1 (the map is not contracting for large |S|).
//
// The sampled-data band of z. The law is designed on the Euler model (21): with the
// consistent feed-forward it makes the Euler prediction of S_z(k+1) obey the reaching law
// exactly. On the true plant z, z_dot evolve in continuous time over [t_k, t_k + t_s] with
// the thrust held; writing a(t) = z_ddot(t) (= -g + delta_z(t) + cos(phi) cos(theta) u_t / m,
// phi, theta moving during the step) and tau = t - t_k,
//   z(k+1)     = z(k) + t_s z_dot(k) + int_0^t_s (t_s - tau) a dtau
//   z_dot(k+1) = z_dot(k) + int_0^t_s a dtau,
// while the Euler model has z(k) + t_s z_dot(k) and z_dot(k) + t_s a(t_k). Both S_z(k+1)
// are formed against the same z_d(k+1), z_d_dot(k+1), so with S_z = lambda_z e_z + e_z_dot
//   S_true(k+1) - S_euler(k+1) = lambda_z int_0^t_s (t_s - tau) a dtau
//                                + int_0^t_s (a(tau) - a(t_k)) dtau            (exact)
//                              = t_s^2 / 2 (lambda_z a(t_k) + a_dot(t_k)) + O(t_s^3).
// The first part is the hold term (the position integrates the held acceleration over the
// step); the second is the change of a within the step. With the thrust held, a changes
// within a step only with the disturbance (the Euler model evaluates delta_z at t_k) and the
// attitude's motion (cos phi cos theta): the reference's jerk moves the acceleration from one
// step to the next, never within one. With |a| <= A and |a_dot| <= J over the flight,
// |S_true - S_euler| <= epsilon with
//   epsilon = t_s^2 / 2 (lambda_z A + J).
// On the band the error is small, z_ddot = z_d_ddot + e_ddot with e_ddot of the band's size
// per sample (O(t_s) for a smooth disturbance), so to the order kept (the attitude's share of
// a_dot, u_t / m times the rate of cos phi cos theta, left out)
//   A = max |z_d_ddot|,  J = max |delta_z_dot|
// over the mission. For the reconstructed mission (a quintic 0 -> 10 m over 10 s) by hand:
// A = 10 (10 / sqrt 3) / 10^2 = 0.5774 m/s^2, and J = 0.1 * 1 = 0.1 m/s^3 for
// delta_z = 0.1 sin t. (Before 2026-12-22 J also held max |z_d_dddot| = 0.6 m/s^3, 1-2 % of
// epsilon: a disturbance-free climb's one-step defect is lambda_z A t_s^2 / 2 to 2e-6.)
// An Euler-consistent feed-forward cannot cancel this term: it is absent from the model
// the law inverts. The true reaching law is therefore the Euler one with one more bounded
// input,  S(k+1) = g(S(k)) + t_s delta(k) + eta(k), |eta| <= epsilon, i.e. the same map with
// d replaced by d + epsilon / t_s, and its ultimate bound (computed as above) is the
// sampled-data band. For the tanh law with |S| small (tanh S ~ S) and k1 <= 0 it is about
//   b_sd = (t_s d + epsilon) / (1 - |k1| - t_s k2).
// This is an estimate to the order kept, not a proven bound, for two reasons: A and J are the
// reference's, not the flown acceleration's; and on the true plant S_z(k+1) also depends on
// e_z through the hold term, so the loop near the band is of second order, not the scalar
// map above. An independent review found the disturbance part alone, for delta_z switching
// sign every sample, reaching 3.45e-3 m/s at (84), 12.5 ms, against t_s d / (1 - |c|) =
// 1.27e-3. The report uses b_sd to tell a hold-term overshoot from a divergence (its bins),
// never as a certificate.
#include <array>
#include <optional>
#include <string>

#include "vtolverify/model/controller.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/sim/trajectory.hpp"

namespace vtol {

/// Ultimate bound of the reaching-law map; nullopt when none exists.
/// \param k1, k2 gains (k2 in the units of delta), t_s sample time (s), d disturbance bound.
std::optional<double> qsm_band(ControllerType type, double k1, double k2, double t_s, double d);

/// The closed form for sgn (see above); nullopt unless -1 < k1 < 1 and k2 >= d.
std::optional<double> sgn_band_closed_form(double k1, double k2, double t_s, double d);

// The bounds of the hold term over a mission (see above): A, J and epsilon.
struct HoldTermBound {
  double acc_max = 0.0;      // A = max |z_d_ddot| (m/s^2)
  double jerk_max = 0.0;     // J = max |delta_z_dot|: a's rate within a step (m/s^3)
  double epsilon = 0.0;      // t_s^2 / 2 (lambda_z A + J) (m/s, units of S_z)
};

/// epsilon = t_s^2 / 2 (lambda_z A + J): the bound of S_true(k+1) - S_euler(k+1) for z.
/// \param lambda_z (1/s), t_s (s), acc_max A (m/s^2), jerk_max J (m/s^3).
double hold_term_epsilon(double lambda_z, double t_s, double acc_max, double jerk_max);

/// A, J and epsilon of the scenario's z channel: z_d_ddot sampled over [0, T] every 0.1 ms,
/// and the disturbance model's largest rate (sine, cosine: amplitude * omega; random:
/// d * omega; constant, none, worst, table: 0, worst and table being held over each step as on
/// the Euler model).
HoldTermBound z_hold_term_bound(const Scenario& s);

/// The sampled-data band of z: the ultimate bound of the reaching law with d replaced by
/// d + epsilon / t_s; nullopt when none exists.
std::optional<double> sampled_data_band(ControllerType type, double k1, double k2, double t_s, double d,
                                        double epsilon);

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
/// The same for every channel in one pass over the samples (bands[c]: channel c's band).
std::array<QsmResult, kChannelCount> analyse_qsm(const Trajectory& traj,
                                                 const std::array<std::optional<double>, kChannelCount>& bands);

}  // namespace vtol

#pragma once
// Certificates: a band on |S_c(k)| proven for every disturbance allowed by Assumption 1
// (any measurable delta_c(t) with |delta_c(t)| <= d_c), on the plant the scenario flies.
// All arithmetic of the proof is outward rounded (interval.hpp, Arb); the derivation is
// below, and docs/guarantees.md states what is and is not covered.
//
// One sliding channel c (z, phi, theta, psi) over one sample [t_k, t_k + t_s], tau = t - t_k.
// The channel's coordinate q (z, phi, theta or psi) obeys q_ddot = a(tau) + delta(tau) with
// a the non-disturbance acceleration: -g + cos(phi) cos(theta) u_t / m for z, w f + tau_c / I
// for the attitude (1)-(6). With the controller's model equal to the plant and no actuator
// saturating, a(0) is exactly the acceleration v the law (33), (57)-(59) commands:
//   t_s v = G(S) - S - lambda t_s e_dot - FF,   G(S) = k1 S - t_s k2 sigma(S),
// (B_c of controller.hpp, with S = lambda e + e_dot). Write Da(tau) = a(tau) - a(0): the
// change of the drift w f and of cos(phi) cos(theta) within the sample. Integrating exactly,
//   q(k+1)     = q + t_s q_dot + t_s^2 v / 2 + int (t_s - tau) (delta + Da)
//   q_dot(k+1) = q_dot + t_s v + int (delta + Da).
// Against the references r(k), r_dot(k) and r1 = r(k+1), r1_dot = r_dot(k+1) that the next
// sample uses, e(k+1) = q(k+1) - r1 and e_dot(k+1) = q_dot(k+1) - r1_dot give (exact):
//   S(k+1) = G(S) + (lambda t_s / 2) (G(S) - S - lambda t_s e_dot) + mu + D + R
//   e(k+1) = e + t_s e_dot + (t_s / 2) (G(S) - S - lambda t_s e_dot) + q_ref + E + E_R
// with
//   D   = int_0^t_s (1 + lambda s) delta ds,   E   = int_0^t_s s delta ds     (s = t_s - tau)
//   R   = int_0^t_s (1 + lambda s) Da ds,      E_R = int_0^t_s s Da ds
//   rho = lambda (r + t_s r_dot - r1) + (r_dot - r1_dot)     (the consistent FF, true r1)
//   mu  = rho - (1 + lambda t_s / 2) FF,       q_ref = (r + t_s r_dot - r1) - (t_s / 2) FF.
// On the Euler model (19)-(24) the same steps give S(k+1) = G(S) + t_s delta(k) + rho - FF:
// with the consistent FF the reaching law (36) exactly, which is how the law was designed
// (for phi, theta because the FF's prediction of phi_d(k+1) is the Euler step itself, P = 0,
// to the rounding the header's last paragraph sets aside).
//
// The zoh design (controller.hpp, DesignModel::zoh) commands t_s beta v = G(S) - S -
// lambda t_s e_dot - FF, beta = 1 + lambda t_s / 2. Write gamma = 1 / beta (gamma = 1 for the
// Euler design); then in general
//   S(k+1) = S + lambda t_s e_dot + beta gamma (G(S) - S - lambda t_s e_dot) + mu + D + R
//   e(k+1) = e + t_s e_dot + (t_s gamma / 2)(G(S) - S - lambda t_s e_dot) + q_ref + E + E_R
//   mu = rho - beta gamma FF,   q_ref = (r + t_s r_dot - r1) - (t_s gamma / 2) FF,
// and for zoh (beta gamma = 1) S(k+1) = G(S) + mu + D + R: the reaching law up to the
// disturbance, the drift's change and the references' residue.
//
// Linear part. sigma = tanh: G(S) = kappa S + n(S), kappa = k1 - t_s k2,
// n(S) = t_s k2 (S - tanh S), |n| <= t_s k2 (b - tanh b) for |S| <= b (S - tanh S is odd and
// increasing). sigma = sgn: kappa = k1, n = -t_s k2 sgn(S), |n| <= t_s k2. With
// e_dot = S - lambda e the state x = (S, e) obeys x(k+1) = A x(k) + inputs,
//   A = [ kappa + (lambda t_s / 2)(kappa - 1 - lambda t_s)    lambda^3 t_s^2 / 2             ]
//       [ (t_s / 2)(1 + kappa - lambda t_s)                   1 - lambda t_s + lambda^2 t_s^2 / 2 ]
// (similar to admissibility.hpp's A_zoh in (e, e_dot): the tests compare the eigenvalues),
// and the inputs enter as n (1 + lambda t_s / 2, t_s / 2), mu (1, 0), q_ref (0, 1),
// delta through (D, E) and Da through (R, E_R). For the zoh design
//   A = [ kappa                                  0                                  ]
//       [ t_s + (t_s gamma / 2)(kappa - 1 - lambda t_s)   1 - lambda t_s + gamma lambda^2 t_s^2 / 2 ]
// (eigenvalues kappa and (2 - lambda t_s) / (2 + lambda t_s)), n enters as (1, t_s gamma / 2).
//
// The band. From x(0) = 0 (the scenario starts on the reference: checked; an initial box adds
// A^k x(0), "The initial set" below), x(k) = sum_j A^j w(k-1-j), so for a row vector l, l x(k) <= sum_{j>=0} h(l A^j), h the
// support function of one sample's inputs. With (m1, m2) = l A^j:
//   delta: d int_0^t_s |m1 + (lambda m1 + m2) s| ds   (closed form; the sup over |delta| <= d
//          of any measurable signal: attained by delta = d sgn(m1 + (lambda m1 + m2) s))
//   Da:    |Da(tau)| <= J tau, so J (|m1| (t_s^2/2 + lambda t_s^3/6) + |m2| t_s^3/6)
//   n, mu, q_ref: |l A^j g| times the input's bound.
// The sum is taken to M terms, M the first with ||A^M||_inf <= tail_tolerance; the rest is
// bounded by ||l A^M||_1 X / (1 - ||A^M||_inf), X the same sums' largest over l = e_S, e_e
// (a reachable state's sup norm). Every term is a Ball; b_cert is the upper end.
// The linear part is exact: with only delta acting, the bound is the supremum (no
// over-approximation beyond rounding), which is why the witness can come close to it.
//
// The envelope (assume-guarantee). J, mu, q_ref, n and the saturation check need bounds on
// the flight: each channel's |S|, |e| (its own certificate), the attitude's angles, rates and
// accelerations, the thrust. Given bounds B = (|S_c| <= b_c, |e_c| <= be_c) at the samples:
//   |e_dot| <= b + lambda be;  |v| <= gamma (|kappa - 1 - lambda t_s| b + lambda^2 t_s be + n + |FF|) / t_s
//   at a sample: |angle| <= |r| + be, |rate| <= |r_dot| + |e_dot| (e_dot and l_v x bounded by
//                their own directions of the sums, not by |S| and |e| separately);
//   within it:   |accel| <= alpha = |v| + J t_s + d (v = a(0) already holds the drift),
//                |rate| <= Om = sample rate + t_s alpha, |angle| <= sample angle + t_s Om;
//   J_z = (u_t / m)(sin Phi Om_phi + sin Theta Om_theta),  u_t <= m (g + |v_z|) / (cos Phi cos Theta)
//   (Phi, Theta the sample's angle bounds in the thrust, the sample's plus t_s Om in the sines);
//   J_phi = |w_phi| (alpha_theta Om_psi + Om_theta alpha_psi), and cyclically;
//   saturation inactive: u_t within [u_t_min, u_t_max], I_c (|v_c| + |w_c| r_i r_j) <= tau_max
//   with r_i, r_j the other two channels' rate bounds at the sample.
// The map B -> B' (every channel's certificate with these inputs) is monotone. It is iterated
// from the bounds with delta alone; when a candidate C (the iterate, enlarged by a small
// factor tried in turn: a search, not a bound) satisfies B'(C) <= C componentwise, checked in
// ball arithmetic, C is invariant: if the flight is inside C up to sample k, it is inside at
// k + 1 (the inputs of step k are bounded by C's), so by induction at every sample. The band
// reported is B'(C). Otherwise the channel is undecided ("did not close after N iterations").
// Within a sample the bounds are mutually dependent (J_phi needs alpha_theta and the reverse);
// a continuous induction closes it: the set of tau in [0, t_s] up to which every rate is
// <= Om_C and every |Da| <= J_C tau holds contains 0 and is closed, and it is open in
// [0, t_s) because up to such a tau each bound is met with the value B'(C) <= C computes,
// which the flow cannot exceed in an instant; so it is all of [0, t_s].
//
// References. z: the mission's quintic segments, |z_d_ddot| <= (10 / sqrt 3) |Delta z| / T^2
// per segment (exact maximum), so |rho| <= A (t_s + lambda t_s^2 / 2) and, with the
// consistent FF, |mu| <= (lambda t_s / 2) A (t_s + lambda t_s^2 / 2),
// |q_ref| <= A (t_s^2 / 4 + lambda t_s^3 / 4); as printed FF = (r1_dot - r_dot) / t_s:
// |mu| <= A (t_s + lambda t_s^2 / 2) + (1 + lambda t_s / 2) A, |q_ref| <= A (t_s^2 + t_s) / 2.
// zoh design: consistent, FF = rho, mu = 0, q_ref = int_0^t_s ((t_s gamma / 2)(1 + lambda s) - s)
// z_d_ddot(t_k+1 - s) ds, bounded by A times the integral of the absolute value (closed form);
// as printed FF = beta (r1_dot - r_dot) / t_s, so mu and q_ref are those of the Euler design.
// psi: psi_d = 0, so rho = FF = mu = q_ref = 0.
// phi, theta: phi_d, theta_d come from the outer loop (25), (26) at every sample, their rates
// by backward difference. With D2 = (r1_dot - r_dot) / t_s and the consistent FF's prediction
// error P = r1 - r1_pred (the design model's x(k+1) against the flown one):
//   rho = -(lambda t_s^2 + t_s) D2,   FF = rho + (lambda + 1 / t_s) P,
//   mu = (lambda t_s / 2)(lambda t_s^2 + t_s) D2 - (1 + lambda t_s / 2)(lambda + 1 / t_s) P,
//   q_ref = -(t_s^2 / 2)(1 - lambda t_s) D2 - ((1 + lambda t_s) / 2) P;
// as printed (r1_pred = r + t_s r_dot, FF = 0): mu = rho, q_ref = -t_s^2 D2.
// The consistent FF itself is -(lambda + 1 / t_s) t_s^2 D2p, D2p the second difference with the
// predicted r1_pred (outer_enclosure.hpp): |FF| <= (lambda t_s^2 + t_s) |D2p|, a bound known at
// the sample (the law's output v(k) must not be bounded by what the step's end decides).
// zoh design, consistent (r1_pred from the zoh prediction): mu = -(lambda + 1 / t_s) P,
//   q_ref = -t_s^2 D2 / (2 + lambda t_s) - ((1 + lambda t_s) / (2 + lambda t_s)) P;
// as printed: as for the Euler design (FF = 0).
// The initial set. Without a box, x(0) = 0 on every channel and xi(0) = 0 (checked). With a
// box, x(k) = A^k x(0) + (the sums), so each direction l gains sup |l A^k x(0)| over the box
// and over k >= 0: x(0) = (lambda e0 + e0_dot, e0) with |e0| <= E, |e0_dot| <= E_dot gives
// |l A^k x(0)| <= |lambda m1 + m2| E + |m1| E_dot, (m1, m2) = l A^k, taken for k < M and, beyond,
// bounded by ||l A^M||_1 X, X the largest of the e_S, e_e values below M (||A^j x0|| <= c X
// for j >= M, c = ||A^M|| < 1). E and E_dot per channel: z (dz, dz_dot); theta (dtheta +
// lambda_x1 dx + lambda_x2 dx_dot, dtheta_dot): e_theta(0) = theta(0) - theta_d(0), theta_d(0)
// = -lambda_x1 e_x(0) - lambda_x2 e_x_dot(0), and the law's first rate of theta_d is 0; phi
// likewise with y; psi (dpsi, dpsi_dot). The outer enclosure adds A^k xi(0) (outer_enclosure.hpp).
//
// THE OUTER LOOP, INSIDE THE PROOF (outer_enclosure.hpp). The bounds of |r|, |r_dot|, |D2|
// (and of the feed-forward's predicted D2p, which bounds |FF| causally at the sample) and |P|
// of phi_d and theta_d, and of the tracking errors e_x, e_y, are not taken from a flight:
// they are an enclosure of the outer loop (25), (26) driven by everything that moves it (the
// inner loops' errors and rates, delta_z through the thrust and the attitude, the reference),
// over a finite horizon [0, T]. The outer loop is marginally damped, so its bounds grow with
// T: the horizon is cut into phases, and the fixed point below is closed phase by phase, in
// time order. Phase p's candidate C_p (inner envelope and outer bounds) is checked with every
// input bounded by the running maximum of the bounds proven for phases 0..p-1 and C_p itself
// (the inner sums read every past input, the outer sums each phase's own input bound), so the
// induction over the samples runs through the phases: if every sample before k lies in its
// phase's bounds, sample k does. The first phase that does not close ends the proof there:
// the channels reading the outer loop are `certified up to T_cert`, T_cert that phase's start.
//
// Stated restrictions, each checked (a violation makes the channel undecided, with the
// reason): the hybrid or the Euler plant; no delay, jitter, drops or sensor effects; the
// controller's model equal to the plant; the measured velocity error; not the zoh design on
// the Euler plant; backward-difference
// desired rates; the initial state on the reference (S = e = 0 on every channel, and x, y
// and their rates on theirs: xi(0) = 0 of the outer enclosure), or within the initial box; the
// actuators never saturating (proven from the envelope, or saturation disabled); the
// spectral radius of A below 1. The flight computer's rounding is modelled (flown_rounding.hpp):
// the law's as a held input eps_c = u_err / I_c (u_err / m for z) added to d_c, the Euler
// plant's step as inputs on (S, e) and on the outer loop; the band is the flown loop's, and
// exact_band the exact-arithmetic law's at the same envelope (invariant for it too: the map is
// monotone in the inputs). Not modelled: the integrator's truncation error in the flights
// compared against the bound (the tolerance ladder's).
// FOR ALL TIME: where every phase closed and the outer loop is proven to decay, a tail phase
// (outer_enclosure.hpp) bounds every sample after T with one candidate, closed by the same
// fixed point: the hull of all bounds is then an invariant set of the loop from T on, under
// every admissible disturbance, with the reference held after the mission.
// A certified bound holds at every sample t_k <= T of the flight (t_k < T_cert when certified up
// to T_cert; t_k <= T_all with the tail; for all time for a channel that reads no other: psi with w_psi = 0), from the
// start on the reference (reaching step 0) or, with a box, from any start in it, the reaching
// phase included; between samples it is not given.
#include <array>
#include <cmath>
#include <limits>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vtolverify/analysis/linear/channel_map.hpp"
#include "vtolverify/model/disturbance.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/sim/trajectory.hpp"

namespace vtol {

// A box of initial offsets, half-widths about the state on the reference at t = 0 (x_d(0),
// its rates, zero attitude and rates): m, m/s, rad, rad/s. With a box the certificate covers
// every flight starting in it, the reaching phase included (header: "The initial set").
struct InitialBox {
  double x = 0, y = 0, z = 0, x_dot = 0, y_dot = 0, z_dot = 0;
  double phi = 0, theta = 0, psi = 0, phi_dot = 0, theta_dot = 0, psi_dot = 0;
  bool any() const;
};
/// The box's half-widths by name, in the order of initial_offsets (kInitialBoxAngles the angles').
struct InitialBoxField {
  const char* name;
  double InitialBox::*width;
};
inline constexpr std::array<InitialBoxField, 12> kInitialBoxFields = {{{"x", &InitialBox::x},
                                                                       {"y", &InitialBox::y},
                                                                       {"z", &InitialBox::z},
                                                                       {"x_dot", &InitialBox::x_dot},
                                                                       {"y_dot", &InitialBox::y_dot},
                                                                       {"z_dot", &InitialBox::z_dot},
                                                                       {"phi", &InitialBox::phi},
                                                                       {"theta", &InitialBox::theta},
                                                                       {"psi", &InitialBox::psi},
                                                                       {"phi_dot", &InitialBox::phi_dot},
                                                                       {"theta_dot", &InitialBox::theta_dot},
                                                                       {"psi_dot", &InitialBox::psi_dot}}};
inline constexpr std::size_t kInitialBoxAngles[3] = {6, 7, 8};
/// The scenario's initial state as offsets from the reference at t = 0 (x_d(0) and its rates,
/// zero attitude and rates), in kInitialBoxFields' order (m, m/s, rad, rad/s).
std::array<double, 12> initial_offsets(const Scenario& s);
/// Throws std::invalid_argument naming the field: a width negative or not finite, or an angle
/// width reaching pi/2.
void validate(const InitialBox& b);

struct CertifyOptions {
  std::optional<InitialBox> initial_box;  // none: the flight starts on the reference (checked)
  double horizon = 0;                  // T (s): the samples t_k <= T are certified; 0: the scenario's flight time
  int phases = 200;                    // of the horizon, for the outer enclosure (at most one per sample)
  double tail_tolerance = 1e-12;       // ||A^M||_inf at which the sum is cut (its tail bounded)
  long max_terms = 200000;             // M at most; beyond it the channel is undecided
  int max_iterations = 60;             // of the envelope's fixed point
  // For all time (an extension beyond the paper, outer_enclosure.hpp "FOR ALL TIME"): once
  // every phase of [0, T] closed, one more phase covers every sample after T where the outer
  // loop is proven to decay. Its bounds are uniform in k; this horizon (s) bounds only the
  // flight computer's rounding of the instants fl(k t_s) and of the references. 0: not tried.
  double clock_horizon = 1e5;
};

// Bounds of the outer loop's outputs for phi_d (index 0, the y axis) and theta_d (1, x), SI.
struct OuterEnvelope {
  std::array<double, 2> e{};       // |e_y|, |e_x|, the tracking errors at the samples (m)
  std::array<double, 2> r{};       // |phi_d|, |theta_d| (rad)
  std::array<double, 2> r_dot{};   // their backward-difference rates (rad/s)
  std::array<double, 2> d2{};      // (r_dot(k+1) - r_dot(k)) / t_s (rad/s^2)
  std::array<double, 2> d2p{};     // the same with the predicted r(k+1): the consistent FF's (rad/s^2)
  std::array<double, 2> edot{};    // |e_y_dot|, |e_x_dot| at the samples (m/s)
  std::array<double, 2> p{};       // |r(k+1) - r_pred(k+1)|, the consistent FF's prediction error (rad)
};

/// The outer loop's outputs measured on a flight (the maxima over its samples with t_k <= t_max).
OuterEnvelope measure_outer_envelope(const Trajectory& traj, const Scenario& s,
                                     double t_max = std::numeric_limits<double>::infinity());
/// The largest ratio measured / bound over the twelve quantities (<= 1: the flight keeps the
/// bounds). 0 / 0 counts as 0; measured > 0 against 0 as +inf.
double outer_ratio(const OuterEnvelope& measured, const OuterEnvelope& bound);

// One assumption of the proof: what it is, its value, and how it stands.
struct Assumption {
  std::string name;
  std::string value;     // with its unit
  std::string status;    // proven | checked | not proven | violated
  std::string detail;
};

// The exact sampled-data map's linear part and one channel's sums (header; computed by
// analysis/linear/channel_map.hpp over balls): the unit-input sums for the directions
// l = e_S (index 0), e_e (1), l_v = (kappa - 1 - lambda t_s, lambda^2 t_s) (2: t_s v less n
// and FF) and l_edot = (1, -lambda) (3: e_dot): delta, Da (J), n, mu, q_ref, upper bounds;
// the tail factors ||l A^M||_1 and c = ||A^M||_inf; M = terms; converged when
// ||A^M||_inf <= tail_tolerance within max_terms.
struct ChannelSums : channel::Sums {
  std::array<double, 4> A{};   // row-major 2x2 (S, e), rounded to nearest (for display)
  double spectral_radius = 0;  // of A (floating point, for display and the first check)
};
/// The sums for one channel on the true plant (hybrid). sigma = tanh unless `sgn`.
ChannelSums channel_sums(double lambda, double k1, double k2, double t_s, bool sgn,
                         const CertifyOptions& o, DesignModel design = DesignModel::euler);
/// Upper bound of |l x| over every reachable state, inputs bounded by
/// w = (d, J, n, mu, q_ref), for the four directions of ChannelSums: |S|, |e|, |l_v x|, |e_dot|.
std::array<double, 4> channel_bound(const ChannelSums& cs, const std::array<double, 5>& w);

/// The Euler model's certified band: the least b with sup_{|S|<=b} |G(S)| + t_s d <= b,
/// verified in ball arithmetic; nullopt when none exists (|k1| >= 1) or none verified.
std::optional<double> euler_certified_band(double k1, double k2, double t_s, double d, bool sgn);

/// The largest |z_d_ddot| of the mission's z axis (m/s^2) over the times [t0, t1] (s), an upper
/// bound (the exact maximum of each quintic segment that meets [t0, t1], rounded up).
double mission_acc_bound(const AxisPlan& axis, double t0 = -std::numeric_limits<double>::infinity(),
                         double t1 = std::numeric_limits<double>::infinity());

struct ChannelCertificate {
  int channel = 0;
  std::string status;          // certified | certified up to T_cert | undecided
  std::optional<double> band;  // b_cert (units of S: m/s for z, rad/s otherwise), up to `until`: the
                               // loop the flight computer flies, the law's rounding included
  std::optional<double> exact_band;  // the same envelope's band for the law in exact arithmetic (the
                                     // paper's controller): the verdict on the paper's band reads it
  std::optional<double> e_bound;  // |e_c| at the samples (m or rad), up to `until`
  double until = 0;            // the bounds hold at every sample t_k <= until (s; +inf: all time)
  bool all_time = false;       // they hold after the mission too: the tail closed (until = T_all), or psi reads no other
  std::string reason;          // why undecided, or why the proof ends at T_cert
  bool reads_outer_loop = false;  // the bound reads the outer loop's enclosure (all but psi with w_psi = 0)
  std::optional<double> torque_bound;  // |tau_c| (N m; for z, the thrust's upper end, N), up to `until`,
                                       // of the command as flown (its rounding included)
  // What the flight computer logs obeys (flown_rounding.hpp): the band and the e bound plus
  // the rounding of the logged S and e; and the law's rounding as the held acceleration it
  // adds to d (m/s^2 or rad/s^2).
  std::optional<double> logged_band, logged_e_bound;
  // On the Euler plant, its step's rounding of S per sample (lambda rho_q + rho_q_dot, units of S).
  double rounding_eps = 0, rounding_S = 0, rounding_step = 0;
  double spectral_radius = 0;
  long terms = 0;
  // b_cert's parts: the disturbance alone, and the rest (hold, coupling, reference, tanh).
  double disturbance_part = 0, remainder_part = 0;
  std::array<double, 5> inputs{};  // the final d, J, n, mu, q_ref bounds
};

struct Certificate {
  std::vector<ChannelCertificate> channels;
  std::vector<Assumption> assumptions;
  OuterEnvelope nominal_outer;     // measured on the scenario's own flight (display)
  OuterEnvelope outer;             // certified, at the samples t_k < T_cert (the enclosure)
  std::optional<OuterEnvelope> outer_logged;  // the same for the quantities as computed from logged samples
  /// What a flight's logged outer quantities are checked against (outer for a certificate made by hand).
  const OuterEnvelope& logged_outer() const { return outer_logged ? *outer_logged : outer; }
  std::array<double, 2> max_angle{};  // certified max |phi|, |theta| within the flight (rad)
  double T = 0, T_cert = 0;        // the horizon asked for, and how far the outer loop's proof reaches (s; 0: not built)
  // Beyond T: the clock horizon when the tail phase closed (every sample t_k up to it is
  // certified; the channels reading the outer loop say `until` = T_all), else 0 and why not.
  double T_all = 0;
  std::string all_time;
  std::optional<InitialBox> initial_box;  // the initial set certified (none: on the reference)
  int phases = 0;                  // of the horizon
  std::array<double, 4> nominal_max_abs_S{};  // the scenario's own flight, every sample
  int iterations = 0;
  // The channels whose torque (thrust for z) the proof found may saturate, where it stopped
  // (a channel left undecided, or the phase where T_cert ends), in the order found.
  std::vector<int> saturating;
  std::string horizon;
  double seconds = 0;
};

/// Certifies `channels` (ChannelIndex) of the scenario. Flies the scenario once (CVODE) for
/// the nominal max|S| and the outer loop's outputs. Never throws on a case it cannot
/// prove: the channel is undecided with the reason.
Certificate certify(const Scenario& s, const std::vector<int>& channels, const CertifyOptions& o = {});

/// A proven lower bound of max_k |S_c(k)|, k < samples, of the flight disturbed by `table` on
/// the exact map, replayed in ball arithmetic from the start on the reference: where the map
/// is exact and needs nothing else, channel psi with w_psi = 0 on either plant, within the
/// certificate's restrictions and the torque not saturating on the way; nullopt elsewhere. The flown value differs
/// from it by the flown code's rounding only.
std::optional<double> exact_replay_peak(const Scenario& s, int c, const DisturbanceTable& table, long samples);

/// A flight against every bound a certificate states, at the samples each covers (the horizon
/// rule of `simulate --check-certificate`): per channel with a band |S_c|, |e_c| and the commanded
/// torque or thrust at t_k <= until (t_k < until where the status is `certified up to T_cert`);
/// the outer loop's |e_x|, |e_y|, |phi|, |theta| and its twelve enclosure quantities to the
/// latest `until` of the channels reading it, with that channel's rule. `ratio` is the largest
/// peak / bound (> 1: the flight leaves the certificate), `bound` names it and `t` is the
/// sample's instant (s; the enclosure's rates and differences are not located: the horizon's
/// end). A flight that diverges, meets the attitude singularity or turns non-finite before a
/// sample a bound covers (the first sample it did not reach, (k_last + 1) t_s, within the
/// bound's horizon) leaves the certificate too, which proves it flies on: `failed`, with the
/// ratio over the samples it has. A solver failure is numerical and does not count. Point
/// values, no integration error bar (the caller's).
/// e_c of a logged sample, the quantity a certificate's e_bound bounds: z - z_d (m), or the
/// attitude angle less its desired value (rad).
double channel_tracking_error(const Sample& m, int c);

// The largest |value(m)| of a flight over the samples a bound holds at, t_k <= until (t_k <
// until with `strict`: where the proof ends at until), and its first instant (s).
struct FlightPeak {
  double v = 0.0, t = 0.0;
};
template <class F>
FlightPeak flight_peak(const Trajectory& flight, double until, bool strict, F value) {
  FlightPeak p;
  for (const Sample& m : flight.samples) {
    if (strict ? m.t >= until : m.t > until) break;
    const double v = std::abs(value(m));
    if (v > p.v) p = {v, m.t};
  }
  return p;
}

struct FlightRatio {
  double ratio = 0.0;
  std::string bound;
  double t = 0.0;
  bool failed = false;
  bool leaves() const { return failed || ratio > 1.0; }
};
FlightRatio flight_ratio(const Certificate& cert, const Trajectory& flight, const Scenario& s);

nlohmann::json to_json(const Certificate& c);

}  // namespace vtol

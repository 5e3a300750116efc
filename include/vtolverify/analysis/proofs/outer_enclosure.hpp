#pragma once
// The outer loop (25), (26) inside the certificate: a validated enclosure over a finite
// horizon of everything the inner certificates read from it (certificate.hpp).
//
// One axis at a time: x with theta_d (26), y with phi_d (25); below for x, with y in brackets.
// The tracking state xi(k) = (e_x, e_x_dot) at the samples (m, m/s), velocity measured;
// theta_d(k) = L xi(k), L = (-lambda_x1, -lambda_x2) [phi_d = L xi, L = (lambda_y1, lambda_y2)].
// The true horizontal acceleration within the sample is a_x(tau) = G_t f_x(tau) with
// G_t = u_t / m = (g + v_z) / (cos phi_k cos theta_k) (the z law with the true model, no
// saturation: certificate.hpp) and f_x = c_phi s_theta c_psi + s_phi s_psi
// [f_y = c_phi s_theta s_psi - s_phi c_psi]. Write
//   a_x(tau) = g_s L xi(k) + u(tau),   g_s = g  [g_s = -g],
//   u(tau) = g_s (theta(tau) - theta_d(k)) + (a_x - g theta)  [-g (phi - phi_d(k)) + (a_y + g phi)].
// Integrating exactly over the sample (hybrid plant), with the reference's increments
// Delta(k) = (x_d(k+1) - x_d(k) - t_s x_d_dot(k), x_d_dot(k+1) - x_d_dot(k)):
//   xi(k+1) = A xi(k) + w(k) - Delta(k),   w(k) = int_0^t_s (t_s - tau, 1) u(tau) dtau,
//   A = I + [0 t_s; 0 0] + (t_s^2 / 2, t_s)^T g_s L.
// On the Euler plant (19), (20): w(k) = (0, t_s) u(0) and A = I + [0 t_s; 0 0] + (0, t_s)^T g_s L.
// The design model's prediction (errata E5, consistent feed-forward) advances with
// (h, t_s) a_x(0), h = t_s^2 / 2 (zoh design) or 0 (Euler design):
//   xi_pred(k+1) = A_pred xi(k) + (h, t_s)^T u(0) - Delta(k),  A_pred = I + [0 t_s; 0 0] + (h, t_s)^T g_s L.
// Exact: no linearisation; the nonlinearity is all in u, bounded below.
//
// The quantities, each a functional of the state at the step k (the step from sample k to k+1):
//   e(k) = (1, 0) xi(k)                               the tracking error (m)
//   e_dot(k) = (0, 1) xi(k)                           its rate (m/s): the law's rounding reads it
//   r(k) = L xi(k)                                    theta_d (rad)
//   r_dot(k) = L (xi(k) - xi(k-1)) / t_s              its backward-difference rate (rad/s)
//   D2(k) = L (xi(k+1) - 2 xi(k) + xi(k-1)) / t_s^2   its second difference (rad/s^2): mu, q_ref
//   D2p(k) = L (xi_pred(k+1) - 2 xi(k) + xi(k-1)) / t_s^2   the predicted one: the feed-forward,
//            |FF| <= (lambda t_s^2 + t_s) |D2p| (the law's consistent FF is exactly
//            -(lambda + 1 / t_s) t_s^2 D2p), known at the sample, so the bound of v(k) is causal.
// (At k = 0 the law's rate is 0, which is xi(-1) = xi(0); from the reference xi(0) = 0, and an
// initial box's xi(0) adds its homogeneous response, the constructor's xi0.)
// Each is F(k) = a xi(k) + b xi(k-1) + c_w w(k) + c_u u(0) - c_ref Delta(k). By superposition
// F = F_nom + F_dev: F_nom the exact response to the reference alone (xi_nom(k+1) =
// A xi_nom(k) - Delta(k), computed in ball arithmetic, the reference's quintics in balls at
// the flown sample times), and, from xi(k) = sum_{j<k} A^j w(k-1-j),
//   |F_dev(k)| <= sum_{j<k} h(m_j) U(k-1-j) + (h(c_w) + |c_u|) U(k),
//   m_0 = a, m_j = a A^j + b A^(j-1),
// U(i) a bound of |u| over step i and h(m) = int_0^t_s |m1 s + m2| ds (hybrid) or t_s |m2|
// (Euler plant), the support function of one step's input set per unit bound.
//
// The horizon [0, T] is cut into phases of equal numbers of steps, and U is one number per
// phase. Then the sum for step k is sum_q U_q (H(k - a_q) - H(k - min(b_q, k))), H(n) the
// prefix sums of h(m_j) (balls, stored as outward-rounded doubles), phase q the steps
// [a_q, b_q). The bound of a phase is the maximum over its steps, every step evaluated.
// All of this is outward rounded: the sums in Arb balls, the per-step evaluation in double with
// every operation rounded up (std::nextafter after the round-to-nearest result).
//
// The bound of u (certificate.cpp computes it from the inner envelope, phase by phase): with
// Phi_k, Theta_k the sample's angle bounds, Phi, Theta, Psi those within the sample, V_z the
// bound of the commanded vertical acceleration (V_z < g proven), Gmax = (g + V_z) / (cos Phi_k
// cos Theta_k) >= G_t >= g - V_z, and
//   a_x - g theta = (G_t c_phi c_psi - g) s_theta + g (s_theta - theta) + G_t s_phi s_psi,
//   |G_t c_phi c_psi - g| <= Dx = max(Gmax - g, g - (g - V_z) cos Phi cos Psi):
//   |u| <= g (|e_theta(k)| + t_s Om_theta) + Dx sin Theta + g (Theta - sin Theta) + Gmax sin Phi sin Psi
// [a_y + g phi = G_t c_phi s_theta s_psi - (G_t c_psi - g) s_phi - g (s_phi - phi),
//  Dy = max(Gmax - g, g - (g - V_z) cos Psi):
//  |u| <= g (|e_phi(k)| + t_s Om_phi) + Dy sin Phi + g (Phi - sin Phi) + Gmax sin Theta sin Psi],
// using theta(tau) - theta_d(k) = e_theta(k) + int theta_dot, |theta_dot| <= Om_theta in the
// sample (on the Euler plant the sample's values: t_s Om = 0, the sample's angles).
// The prediction error P = r(k+1) - r_pred(k+1) = L (xi(k+1) - xi_pred(k+1)) is bounded
// locally: |a_x| <= Ax = Gmax (sin Theta + sin Phi sin Psi) and |a_x(tau) - a_x(0)| <= Jx tau,
// Jx = Gmax (Om_theta + Om_phi (sin Phi sin Theta + sin Psi) + Om_psi (sin Theta sin Psi + sin Phi))
// [Ay = Gmax (sin Phi + sin Theta sin Psi), Jy = Gmax (Om_phi (1 + sin Phi sin Theta sin Psi) +
//  Om_theta sin Psi + Om_psi (sin Theta + sin Phi sin Psi))], so
//   |P| <= |L_1| (h = 0: Ax t_s^2 / 2; h = t_s^2 / 2: Jx t_s^3 / 6) + |L_2| Jx t_s^2 / 2,
// and on the Euler plant with the Euler design P = 0 in exact arithmetic (the prediction is the
// plant's step); the flown loop's P is the plant step's and the thrust's rounding
// (certificate.cpp, outer_inputs and close_phase).
//
// FOR ALL TIME (an extension beyond the paper: an invariant set of the damped outer loop).
// One more phase, the tail, covers every step k >= N = steps with one bound U_inf of |u|.
// It exists when A is proven to decay: q = ||A^M||_inf <= 1/16 in balls for a power of two
// M <= 2^20. Then for n >= 1, m_(n+M) = m_n A^M, so ||m_(n+iM)||_1 <= ||m_n||_1 q^i, and with
// h(m) <= c_h ||m||_1 (c_h = max(t_s^2 / 2, t_s) hybrid, t_s Euler plant) the whole sum is
//   H_inf = H(K0 + M) + c_h q / (1 - q) sum_(n in [K0, K0 + M)) ||m_n||_1
// (He_inf the same with c_h = 1). The sums are stored explicitly up to K0 + M, K0 = 4M past
// the later of N and the step from which the reference is held (Delta = 0: the mission's last
// segment ended), so that what follows has decayed by q^4 before the crude bound below takes
// over. For k >= K0 the reference's response is m_(k - K0 + 1) xi_nom(K0 - 1), and
// the initial box's m_k xi(0), each at most max_(1 <= n <= M) ||m_n||_1 times the vector's
// sup norm. The phases before the tail reach a step k >= K0 through the steps [k - N, k) of the
// impulse response: at most U_max (H_inf - H(K0 - N)). So the tail's bound is the largest of the
// explicit steps [N, K0) and that far bound, plus U_inf (H_inf + local) (+ R_inf likewise).
// Every operation is outward rounded as above. Uniform in k: the certificate's clock horizon
// (certificate.hpp) bounds only the flight computer's rounding of the sample instants.
#include <array>
#include <string>
#include <vector>

#include "vtolverify/model/scenario.hpp"

namespace vtol::outer {

enum Quantity { kE, kR, kRDot, kD2, kD2p, kEDot, kQuantityCount };

/// The enclosure of one axis (0: x and theta_d, 1: y and phi_d) over `steps` steps of t_s
/// cut into `phases` phases. Built once (the sums, the reference's response); then the
/// phases are closed in order: bounds(p, U_p) with U_0..U_{p-1} fixed by fix().
class AxisEnclosure {
 public:
  /// xi0: half-widths of the initial (e, e_dot) box (m, m/s); 0: the flight starts on the
  /// reference. The response A^k xi(0) (xi(-1) = xi(0): the law's first rate is 0) is added to
  /// the reference's, |m_k| |xi0| with m_k the lag direction of step k (a + b at k = 0).
  /// all_time: also build the tail (header, "FOR ALL TIME"), when A is proven to decay.
  AxisEnclosure(const Scenario& s, int axis, long steps, int phases, std::array<double, 2> xi0 = {0.0, 0.0},
                bool all_time = false);

  int phases() const { return static_cast<int>(start_.size()) - 1; }  // the finite ones
  long start(int p) const { return start_[p]; }  // first step of phase p; start(phases()) = steps
  /// The tail phase, index phases(), covering every step k >= steps: built, or why not.
  bool has_tail() const { return tail_why_.empty(); }
  const std::string& tail_why() const { return tail_why_; }
  /// Upper bounds of |F| over the steps of phase p (p = phases(): the tail, every step from
  /// `steps` on) for each quantity, given |u| <= U_p over
  /// phase p and the fixed bounds of the phases before it. Requires fixed(p - 1). R_p (m): a
  /// bound of an input of e alone per step, the direction (1, 0) of xi, summed with the support
  /// |m1|: on the Euler plant its step's rounding of the position (the velocity's enters as u
  /// does: the caller adds it to U_p divided by t_s), on the hybrid plant the flow over an
  /// interval t_s + eta (certificate.cpp).
  std::array<double, kQuantityCount> bounds(int p, double U_p, double R_p = 0.0);
  /// Records U_p and R_p as phase p's input bounds (after its bounds closed).
  void fix(int p, double U_p, double R_p = 0.0);
  /// Forgets every fixed phase (a new run from phase 0).
  void reset();

 private:
  struct Series {
    std::vector<double> H_up, H_lo;  // prefix sums of h(m_j), j < n, outward rounded
    std::vector<double> He_up, He_lo;  // the same of |m_j1| (the Euler plant's position rounding)
    double local_e = 0;
    std::vector<double> nom;         // |F_nom(k)| rounded up, k < steps (k < K0 with the tail)
    double local = 0;                // h(c_w) + |c_u|, rounded up
    double H_inf = 0, He_inf = 0;    // the whole sums (the tail's, upper bounds)
    double far_nom = 0;              // sup over k >= K0 of |F_nom(k)| and the box's response
  };
  void prepare(int p);  // the fixed part and phase p's own sum, per step of phase p
  double far_bound(int q, double U_p, double R_p) const;  // the tail's, over the steps k >= K0
  long end(int p) const { return p < phases() ? start_[p + 1] : K0_; }  // the explicit steps' end
  std::array<Series, kQuantityCount> q_;
  std::vector<long> start_;
  std::string tail_why_ = "not asked for";
  long K0_ = 0;  // the tail's explicit steps are [steps, K0)
  std::vector<double> U_, R_;  // the fixed phases' input bounds
  int prepared_ = -1;
  std::array<std::vector<double>, kQuantityCount> fixed_part_, own_sum_, own_sum_e_;
};

}  // namespace vtol::outer

#pragma once
// The outer loop (25), (26) closed through the inner sliding loop: the cascade
// x -> theta_d -> theta (and y -> phi_d -> phi), linearised about hover with a constant
// reference, as one linear map per sample.
//
// Plant near hover. With u_t = m g (the z law (33) cancels a0_z = -g; the cosines are 1 to
// first order), (1) gives x_ddot = (cos phi sin theta cos psi + sin phi sin psi) u_t / m
// ~ a theta and (2) y_ddot ~ -a phi, with a = g_hat m_hat / m (g_hat, m_hat what the
// controller believes, m the true mass: a = g without mismatch). (5): theta_ddot = tau / I_y.
// With q = -y, (25) phi_d = lambda_y1 e_y + lambda_y2 e_y_dot becomes
// phi_d = -lambda_y1 q - lambda_y2 q_dot and q_ddot = a phi: the y-phi loop is the x-theta
// loop with (lambda_y1, lambda_y2, lambda_phi, k_phi1, k_phi2, I_x). Below for x-theta.
//
// Controller, exactly as Controller::step computes it (model/controller.cpp), about
// x = x_d = 0, hover, after the first sample (the memories are filled):
//   e_x = x,  e_x_dot = x_dot (measured) | (x - x(k-1)) / t_s (backward difference)
//   theta_d = -lambda_x1 e_x - lambda_x2 e_x_dot                                    (26)
//   theta_d_dot = (theta_d - theta_d(k-1)) / t_s (DesiredRate backward difference) | 0
//   e = theta - theta_d,  e_dot = theta_dot - theta_d_dot (measured) | (e - e(k-1)) / t_s
//   S = lambda e + e_dot                                                             (49)
//   FF: as-printed, theta_d(k+1) = theta_d + t_s theta_d_dot and the rate is held, so
//       FF = (theta_d_dot(k+1) - theta_d_dot) / t_s = 0;
//       consistent, the design model's prediction x1 = x + t_s x_dot,
//       x1_dot = x_dot + t_s g_hat theta, theta_d(k+1) = -lambda_x1 x1 - lambda_x2 e1_dot
//       (e1_dot = x1_dot measured | (x1 - x) / t_s = x_dot backward), its rate by the
//       same rule, and FF = lambda (theta_d + t_s theta_d_dot - theta_d(k+1))
//       - (theta_d_dot(k+1) - theta_d_dot);
//   B = lambda e + (1 + t_s lambda) e_dot + FF - c S,  c = k1 - t_s k2                (58)
//   with tanh S ~ S (the drift w_theta phi_dot psi_dot is second order). The sgn law has
//   no linearisation: the same map is reported for it (its reaching phase is not linear).
//   theta_ddot = w = -(I_hat / I) B / t_s, held over the sample.
// All of these are linear in the state
//   X = [x, x_dot, theta, theta_dot, theta_d(k-1)?, x(k-1)?, e(k-1)?]
// (the last three present only when the rate rule or the velocity error keeps them), so the
// suite builds each quantity as a row of coefficients over X and stacks the next state.
// (a) Euler model (19)-(24): x' = x + t_s x_dot, x_dot' = x_dot + t_s a theta,
//     theta' = theta + t_s theta_dot, theta_dot' = theta_dot + t_s w.
// (b) Zero-order hold on the true chain x <- x_dot <- theta <- theta_dot <- w (w constant):
//     the chain's matrix N is nilpotent (N^5 = 0), so exp(N t_s) = sum_{j<5} (N t_s)^j / j!
//     exactly: theta(t) = theta + t theta_dot + t^2 w / 2 over the hold, and
//       theta'     = theta + t_s theta_dot + t_s^2 w / 2,   theta_dot' = theta_dot + t_s w,
//       x_dot'     = x_dot + a (t_s theta + t_s^2 theta_dot / 2 + t_s^3 w / 6),
//       x'         = x + t_s x_dot + a (t_s^2 theta / 2 + t_s^3 theta_dot / 6 + t_s^4 w / 24).
// The memories advance as theta_d(k-1)' = theta_d, x(k-1)' = x, e(k-1)' = e.
//
// Dominant (outer, slow) pair: of the eigenvalues z with Im z > 0, the one with the
// smallest |s|, s = ln(z) / t_s (the outer oscillator is some 30 times slower than the
// fastest inner mode); its decay rate is Re(s) (1/s, negative when it decays), its
// frequency |s| (rad/s) and its damping ratio zeta = -Re(s) / |s|.
// Continuous-time limit (t_s -> 0, inner loop ideal): s^2 + g lambda_x2 s + g lambda_x1 = 0,
// |s| = sqrt(g lambda_x1), zeta = g lambda_x2 / (2 sqrt(g lambda_x1)); the discrete inner
// loop and the sampling move Re(s) by O(t_s).
#include <Eigen/Core>
#include <complex>
#include <string>
#include <vector>

#include "vtolverify/analysis/linear/admissibility.hpp"
#include "vtolverify/model/scenario.hpp"

namespace vtol {

enum class CascadeAxis { x, y };  // x -> theta_d -> theta | y -> phi_d -> phi

// A perturbation of the loop at the plant's input (analysis/linear/margins.hpp), under ZOH only: the
// plant's angular acceleration is input_gain times what the law commands (the actuator's gain;
// the model mismatch I_hat / I stays on top), and it arrives `delay` after its sample, so that
// over [t_k, t_k + delay) the previous sample's command acts. With a delay the state gains
// the previous command w(k-1) (rad/s^2), and the chain's rows integrate the two held pieces:
// a constant w over [a, b] of the sample adds (b - a) w to theta_dot, ((t_s - a)^2 - (t_s - b)^2) / 2 w
// to theta, a ((t_s - a)^3 - (t_s - b)^3) / 6 w to x_dot and a ((t_s - a)^4 - (t_s - b)^4) / 24 w to x.
struct LoopPerturbation {
  double input_gain = 1.0;  // -
  double delay = 0.0;       // s, in [0, t_s)
};

struct CascadeMap {
  Eigen::MatrixXd A;                // X(k+1) = A X(k)
  std::vector<std::string> states;  // names of X's entries, in order (SI units: m, m/s, rad, rad/s)
};

/// The linear one-sample map of the cascade on `model` (see above) for the scenario's gains,
/// sample time, feed-forward, rate rule and velocity error; `p` perturbs the ZOH model only.
CascadeMap cascade_map(const Scenario& s, CascadeAxis axis, LoopModel model, const LoopPerturbation& p = {});

struct CascadeModes {
  double spectral_radius = 0.0;      // largest |z| of the whole map
  std::complex<double> z_outer;      // the outer pair's eigenvalue with Im z > 0
  double decay_rate = 0.0;           // Re(s) (1/s); < 0: decays
  double frequency = 0.0;            // |s| (rad/s)
  double damping_ratio = 0.0;        // -Re(s) / |s|
  bool outer_found = false;          // false when no eigenvalue has Im z > 0
};

/// The eigenvalues of A (sample time t_s, s) reduced to the quantities above.
CascadeModes cascade_modes(const Eigen::MatrixXd& A, double t_s);

}  // namespace vtol

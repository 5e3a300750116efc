#pragma once
// The paper's discrete-time controllers, section III:
//   outer loop (25), (26): desired roll and pitch from the x, y errors;
//   thrust (33) [tanh, DTQSMC] or (35) [sgn, conventional DTSMC];
//   torques (57)-(59) [tanh] or (63)-(65) [sgn].
// Pure model code: no solver types. One call of Controller::step is one sample t_k.
//
// Every sliding-mode channel c in {z, phi, theta, psi} has the same shape. With
//   e_c(k) the position error, e_c_dot(k) the velocity error,
//   S_c(k) = lambda_c e_c(k) + e_c_dot(k)                                   (30), (48)-(50)
//   B_c(k) = lambda_c e_c + (t_s lambda_c + 1) e_c_dot + FF_c
//            + t_s (a0_c - (k_c1 / t_s) S_c + k_c2 sigma(S_c))
// where a0_z = -g, a0_phi = w_phi f_phi(k) (etc.) is the known drift and sigma is tanh or
// sgn, the law is  b_c u_c = -B_c / t_s  with b_z = cos(phi) cos(theta) / m,
// b_phi = 1 / I_x, b_theta = 1 / I_y, b_psi = 1 / I_z. This is (33), (57)-(59) [tanh] and
// (35), (63)-(65) [sgn] exactly as printed, up to the feed-forward FF_c:
//
// Feed-forward FF_c (errata E6). The paper prints FF_z = (z_d_dot(k+1) - z_d_dot(k)) / t_s
// in (29), (32), (33). Deriving the Euler model's S_z(k+1) from (21), (27), (30) with the
// measured velocity error e_z_dot(k) = z_dot(k) - z_d_dot(k) gives instead
//   S_z(k+1) = lambda_z (z(k) + t_s z_dot(k) - z_d(k+1)) + z_dot(k) + t_s a(k) - z_d_dot(k+1)
//            = lambda_z e_z + (t_s lambda_z + 1) e_z_dot + t_s a(k)
//              + [ lambda_z (z_d(k) + t_s z_d_dot(k) - z_d(k+1)) - (z_d_dot(k+1) - z_d_dot(k)) ]
// with a(k) = -g + delta_z(k) + cos(phi) cos(theta) u_t / m. The bracket is the
// `consistent` FF_z: with it the law makes S_z(k+1) = k_z1 S_z - t_s k_z2 sigma(S_z)
// + t_s delta_z(k), the reaching law (36), exactly on the Euler model. The printed term has
// the units of an acceleration where the bracket has those of a velocity, and the opposite
// sign. The same holds for phi, theta, psi with (45)-(59) and (66)-(68).
//
// Desired attitude (errata E5): phi_d(k), theta_d(k) come from (25), (26) at t_k;
// psi_d = 0. Their rates are phi_d_dot(k) = (phi_d(k) - phi_d(k-1)) / t_s with
// phi_d_dot(0) = 0 (DesiredRate::backward_difference) or 0 (DesiredRate::zero). The values
// at k+1 that (45)-(59) need are
//   as-printed: extrapolated at constant rate, phi_d_dot(k+1) = phi_d_dot(k) and
//               phi_d(k+1) = phi_d(k) + t_s phi_d_dot(k), so the printed FF vanishes;
//   consistent: predicted by the design model: x, y and their rates at k+1 from (19), (20)
//               with X(k) and the thrust u_t(k) just computed (saturated), then (25), (26)
//               at k+1 and the same rate rule. On the Euler model this is exactly what the
//               next sample computes, so S_phi(k+1), S_theta(k+1) obey (66), (67) to
//               round-off with the outer loop running (tests/test_controller.cpp).
//
// Design model (errata E28; an extension beyond the paper). The paper derives (33),
// (57)-(59) on the forward-Euler model (19)-(24), where the position advances by t_s e_dot
// alone. DesignModel::zoh derives the same law on the exact zero-order-hold discretisation
// of each channel's double integrator under the held input: with the acceleration a(k)
// held over [t_k, t_k + t_s],
//   q(k+1) = q(k) + t_s q_dot(k) + (t_s^2 / 2) a(k),   q_dot(k+1) = q_dot(k) + t_s a(k),
// so, against the references r1 = r(k+1), r1_dot = r_dot(k+1),
//   S(k+1) = lambda e + (1 + t_s lambda) e_dot + t_s beta a(k) + rho,
//   beta = 1 + lambda t_s / 2,  rho = lambda (r + t_s r_dot - r1) - (r1_dot - r_dot).
// Asking for the reaching law S(k+1) = k1 S - t_s k2 sigma(S) as the paper does gives
//   B_c = lambda e + (t_s lambda + 1) e_dot + FF_c + t_s (beta a0_c - (k1 / t_s) S + k2 sigma(S)),
//   b_c u_c = -B_c / (t_s beta),
// which is the Euler law with beta = 1. The feed-forward: `consistent` is the bracket rho
// with the references' own r1 (the same as on Euler: it uses no model); `as-printed`
// carries the printed term over with the factor the acceleration now has,
// FF_c = beta (r1_dot - r_dot) / t_s (on Euler, beta = 1: unchanged). The consistent reading's
// prediction of phi_d(k+1), theta_d(k+1) (E5) uses the same discretisation for x, y:
// x(k+1) = x + t_s x_dot + (t_s^2 / 2) x_ddot. With coupling, disturbance and the drift's
// change within the sample removed, the zoh law makes S(k+1) obey the reaching law exactly
// on the true plant (tests/test_controller.cpp); its linearised loop there has the
// eigenvalues k1 - t_s k2 (the reaching law) and (2 - t_s lambda) / (2 + t_s lambda) (the
// surface, S = 0 at both ends of the sample), where the Euler design on the Euler model has
// k1 - t_s k2 and 1 - t_s lambda (admissibility.hpp).
//
// Velocity errors (errata E4): (28) defines e_dot(k) by a forward difference, which needs
// x(k+1). VelocityError::measured uses the measured rate minus the desired rate;
// VelocityError::backward_difference uses (e(k) - e(k-1)) / t_s with e_dot(0) = 0, as a
// flight computer without rate sensing would. The same choice applies to (25), (26).
#include <array>
#include <memory>

#include "vtolverify/model/control_law.hpp"
#include "vtolverify/model/kernel.hpp"
#include "vtolverify/model/plant.hpp"
#include "vtolverify/model/reference.hpp"
#include "vtolverify/model/types.hpp"

namespace vtol {

enum class ControllerType { dtqsmc, dtsmc };  // tanh (33),(57)-(59) | sgn (35),(63)-(65)
enum class Feedforward { as_printed, consistent };
enum class VelocityError { measured, backward_difference };
enum class DesiredRate { backward_difference, zero };
enum class DesignModel { euler, zoh };  // the discrete model the law is derived on (above)

/// beta = 1 + lambda t_s / 2 for DesignModel::zoh, 1 for euler (header): the factor of the
/// held acceleration in S(k+1). lambda in 1/s, t_s in s.
double design_factor(DesignModel dm, double lambda, double t_s);

// Controller gains; names follow the paper's symbols. Indexing of the per-channel arrays
// is ChannelIndex (z, phi, theta, psi).
struct Gains {
  double lambda_x1 = 0, lambda_x2 = 0, lambda_y1 = 0, lambda_y2 = 0;  // (25), (26)
  std::array<double, kChannelCount> lambda{};  // lambda_z (1/s), lambda_phi, ...
  std::array<double, kChannelCount> k1{};      // k_z1, k_phi1, ... (dimensionless)
  std::array<double, kChannelCount> k2{};      // k_z2 (m/s^2), k_phi2 (rad/s^2), ...
  static Gains paper84();  // eq. (84)
  static Gains paper86();  // eq. (86): (84) halved
  /// Every gain multiplied by f (the relation between (84) and (86), with f = 1/2).
  Gains scaled(double f) const;
};

// Actuator limits, applied after the control law. Section IV: u_t in [-60, 60] N and
// each torque in [-2, 2] N*m.
struct Saturation {
  bool enabled = true;
  double u_t_min = -60.0;  // N
  double u_t_max = 60.0;   // N
  double tau_max = 2.0;    // N*m, symmetric for each of the three torques
  InputVec apply(const InputVec& u) const;
};

struct ControllerConfig {
  ControllerType type = ControllerType::dtqsmc;
  Gains gains = Gains::paper84();
  Feedforward feedforward = Feedforward::as_printed;
  VelocityError velocity_error = VelocityError::measured;
  DesiredRate desired_rate = DesiredRate::backward_difference;
  DesignModel design_model = DesignModel::euler;
  Saturation saturation;
};

/// The consistent reading's prediction of phi_d(k+1), theta_d(k+1) (errata E5): x, y and
/// their rates at k+1 from the design model, (19), (20) for euler or their zero-order-hold
/// form for zoh, with X(k) and the saturated thrust u_t (N), then (25), (26). e_x, e_y are the position errors at k (m), for the
/// backward-difference velocity error. Returns {phi_d(k+1), theta_d(k+1)} (rad).
std::array<double, 2> predict_attitude_reference(const Gains& G, const PlantParams& model,
                                                 VelocityError velocity_error, DesignModel design,
                                                 double t_s,
                                                 const StateVec& X, double u_t,
                                                 const AxisSample& x_ref_k1,
                                                 const AxisSample& y_ref_k1, double e_x,
                                                 double e_y);

/// The law's parameters for the kernel (kernel.hpp) from a configuration, the controller's
/// model and t_s (s): beta from design_factor, h_pred, saturation as +-inf when disabled.
kernel::LawParams<double, bool> law_params(const ControllerConfig& cfg, const PlantParams& model, double t_s);

/// sgn as the reaching law (36) needs it: +1 for s > 0, -1 for s < 0, 0 at 0 (errata E8).
double sgn(double s);

// The paper's law as a ControlLaw (control_law.hpp): an adapter over kernel::law_step. Its ControlOutput fills every field:
// S with its own velocity-error reading, u_applied with cfg.saturation (what the simulator
// applies too, from the scenario's copy of the same settings).
class Controller final : public ControlLaw {
 public:
  /// \param cfg   gains and the documented reading of each ambiguous equation.
  /// \param model the parameters the controller believes (m, g, I_x, I_y, I_z).
  /// \param t_s   sample time (s), > 0.
  Controller(const ControllerConfig& cfg, const PlantParams& model, double t_s);

  /// Forget the memory of earlier samples (desired attitude, previous errors).
  void reset() override;

  /// The control at sample k from the measured state and the reference.
  /// \param X      state measured at t_k.
  /// \param ref_k  desired x, y, z with rates at t_k.
  /// \param ref_k1 desired x, y, z with rates at t_{k+1} (the mission is planned ahead).
  ControlOutput step(const StateVec& X, const std::array<AxisSample, 3>& ref_k,
                     const std::array<AxisSample, 3>& ref_k1) override;

  const ControllerConfig& config() const { return cfg_; }
  double t_s() const { return t_s_; }

 private:
  ControllerConfig cfg_;
  double t_s_;
  // The law itself is kernel::law_step (kernel.hpp), the code the lanes fly; its memory:
  // phi_d(k-1), theta_d(k-1) and the previous position errors (slots z, phi, theta, psi, x, y).
  kernel::LawParams<double, bool> law_;
  kernel::LawMemory<double> mem_;
};

/// The paper's law for a scenario: Controller(s.controller, s.model(), s.sim.t_s). A
/// ControlLawFactory (control_law.hpp); simulate(s) flies it.
std::unique_ptr<ControlLaw> paper_control_law(const Scenario& s);

const char* to_string(ControllerType t);
const char* to_string(Feedforward f);
const char* to_string(VelocityError v);
const char* to_string(DesiredRate d);
const char* to_string(DesignModel d);

}  // namespace vtol

#pragma once
// A control law the simulator can fly (sim/simulator.hpp): the paper's Controller
// (controller.hpp) is one, and a user of the library may bring another.
//
// One call of ControlLaw::step is one sample t_k. The simulator calls reset() once before
// sample 0, then step() at every sample with the state the law measures (sensor effects
// applied, scenario.hpp) and the reference at t_k and t_{k+1}; its result becomes
// Sample::ctrl of the trajectory (trajectory.hpp). What each field of ControlOutput is for:
//
//   u_cmd      the law must fill it: u_t (N), tau_phi, tau_theta, tau_psi (N*m). A
//              non-finite entry stops the run with status nonfinite.
//   u_applied  the law need not fill it: the simulator overwrites it with
//              Scenario::controller.saturation applied to u_cmd (one rule for every law;
//              the saturation is part of the vehicle, not of the law). A dropped sample
//              then logs the previous input instead (timing effects).
//   att_d      the law should fill it with the desired phi, theta, psi (rad) it tracks:
//              the metrics' fitness (85) of phi and theta compares the flown attitude with
//              it (analysis/measures/metrics.hpp). Left at 0, those two fitnesses are undefined.
//   att_d_dot  the rates of att_d (rad/s), logged in trajectory.csv and read by the
//              certificate's reference bounds; 0 is a valid value for a law without them.
//   S          the sliding variables S_z (m/s), S_phi, S_theta, S_psi (rad/s) at k: the
//              band analyses (analysis/measures/qsm.hpp) read them, and so does the worst-case
//              disturbance (disturbance.hpp), which takes its sign from S with the
//              scenario's gains k1, k2. A law that is not a sliding-mode law can still fill
//              them with sliding_variables() below, for the paper's surfaces at its lambda.
//
// The controller belongs to the model layer: no solver type, no simulator type here.
#include <array>
#include <functional>
#include <memory>

#include "vtolverify/model/reference.hpp"
#include "vtolverify/model/types.hpp"

namespace vtol {

struct Scenario;  // model/scenario.hpp

// Everything a control law reports at one sample t_k (which fields it fills: above).
struct ControlOutput {
  std::array<double, 3> att_d{};      // phi_d, theta_d, psi_d (rad)
  std::array<double, 3> att_d_dot{};  // their rates (rad/s)
  std::array<double, kChannelCount> S{};  // S_z (m/s), S_phi, S_theta, S_psi (rad/s) at k
  InputVec u_cmd = InputVec::Zero();      // the law's output (N, N*m)
  InputVec u_applied = InputVec::Zero();  // after saturation
};

class ControlLaw {
 public:
  virtual ~ControlLaw() = default;

  /// Forget the memory of earlier samples; the simulator calls it before sample 0.
  virtual void reset() = 0;

  /// The control at sample k from the measured state and the reference.
  /// \param X      state measured at t_k (types.hpp: m, rad, m/s, rad/s).
  /// \param ref_k  desired x, y, z with rates at t_k (m, m/s).
  /// \param ref_k1 desired x, y, z with rates at t_{k+1} (the mission is planned ahead).
  virtual ControlOutput step(const StateVec& X, const std::array<AxisSample, 3>& ref_k,
                             const std::array<AxisSample, 3>& ref_k1) = 0;
};

/// Builds the law for one flight of a scenario (its sample time s.sim.t_s, the parameters
/// s.model() the controller believes, ...). Called once per simulate().
using ControlLawFactory = std::function<std::unique_ptr<ControlLaw>(const Scenario&)>;

/// The paper's sliding variables (30), (48)-(50) with measured velocity errors:
///   S_c = lambda_c e_c + e_c_dot,  e_c = q_c - r_c,  e_c_dot = q_c_dot - r_c_dot,
/// for c = z (r = z_d, z_d_dot from ref_k[2]) and phi, theta, psi (r = att_d, att_d_dot).
/// \param lambda    lambda_z, lambda_phi, lambda_theta, lambda_psi (1/s).
/// \param X         the measured state at t_k.
/// \param ref_k     desired x, y, z with rates at t_k (only z is used).
/// \param att_d     desired phi, theta, psi (rad); att_d_dot their rates (rad/s).
/// Returns S_z (m/s), S_phi, S_theta, S_psi (rad/s): what the paper's Controller reports
/// with VelocityError::measured, bit for bit.
std::array<double, kChannelCount> sliding_variables(const std::array<double, kChannelCount>& lambda,
                                                    const StateVec& X,
                                                    const std::array<AxisSample, 3>& ref_k,
                                                    const std::array<double, 3>& att_d,
                                                    const std::array<double, 3>& att_d_dot);

}  // namespace vtol

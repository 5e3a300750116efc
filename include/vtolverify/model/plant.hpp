#pragma once
// The true continuous nonlinear VTOL UAV dynamics, eqs. (1)-(6) of the paper.
// Physics only: no solver types appear here.
#include "vtolverify/model/kernel.hpp"
#include "vtolverify/model/types.hpp"

namespace vtol {

// Table 1 of the paper; every value configurable through the scenario.
struct PlantParams {
  double m = 3.0;        // Mass (kg).
  double g = 9.81;       // Gravitational acceleration (m/s^2).
  double I_x = 3.0671;   // Inertia about the body x axis (kg*m^2).
  double I_y = 3.0671;   // Inertia about the body y axis (kg*m^2).
  // Table 1 prints "12.579 g.m^2"; read literally as 0.012579 kg*m^2 (errata E1).
  double I_z = 0.012579; // Inertia about the body z axis (kg*m^2).

  double w_phi() const { return (I_y - I_z) / I_x; }    // below (6), dimensionless
  double w_theta() const { return (I_z - I_x) / I_y; }  // below (6)
  double w_psi() const { return (I_x - I_y) / I_z; }    // below (6)
};

/// The constants kernel::plant_rhs reads (kernel.hpp), from the parameters.
kernel::Body<double> kernel_body(const PlantParams& p);

/// Time derivative of the state under the continuous dynamics (1)-(6): kernel::plant_rhs,
/// the code the lanes fly.
/// \param[in] X     state at the evaluation time (layout in types.hpp, SI units).
/// \param[in] U     input held over the sample: u_t (N), tau_phi, tau_theta, tau_psi (N*m).
/// \param[in] delta disturbance at the evaluation time: delta_z (m/s^2), others (rad/s^2).
/// \param[in] p     plant parameters.
/// \return dX/dt: velocities in the first six entries, accelerations in the last six.
StateVec plant_rhs(const StateVec& X, const InputVec& U, const DistVec& delta,
                   const PlantParams& p);

}  // namespace vtol

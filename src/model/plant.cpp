#include "vtolverify/model/plant.hpp"

#include <cmath>

namespace vtol {

StateVec plant_rhs(const StateVec& X, const InputVec& U, const DistVec& delta,
                   const PlantParams& p) {
  const double phi = X[kPhi], theta = X[kTheta], psi = X[kPsi];
  const double c_phi = std::cos(phi), s_phi = std::sin(phi);
  const double c_theta = std::cos(theta), s_theta = std::sin(theta);
  const double c_psi = std::cos(psi), s_psi = std::sin(psi);
  const double thrust_per_mass = U[kUt] / p.m;  // u_t/m (m/s^2)

  StateVec dX;
  dX.head<6>() = X.tail<6>();
  // (1)-(3): translational accelerations.
  dX[kXDot] = (c_phi * s_theta * c_psi + s_phi * s_psi) * thrust_per_mass;
  dX[kYDot] = (c_phi * s_theta * s_psi - s_phi * c_psi) * thrust_per_mass;
  dX[kZDot] = -p.g + delta[kChZ] + (c_phi * c_theta) * thrust_per_mass;
  // (4)-(6): rotational accelerations with f_phi = theta_dot psi_dot, etc.
  const double phi_dot = X[kPhiDot], theta_dot = X[kThetaDot], psi_dot = X[kPsiDot];
  dX[kPhiDot] = p.w_phi() * theta_dot * psi_dot + delta[kChPhi] + U[kTauPhi] / p.I_x;
  dX[kThetaDot] = p.w_theta() * phi_dot * psi_dot + delta[kChTheta] + U[kTauTheta] / p.I_y;
  dX[kPsiDot] = p.w_psi() * phi_dot * theta_dot + delta[kChPsi] + U[kTauPsi] / p.I_z;
  return dX;
}

}  // namespace vtol

#pragma once
// State, input and disturbance vectors shared by every model and simulator.
//
// State X (dimension 12), SI units:
//   X = [x, y, z, phi, theta, psi, x_dot, y_dot, z_dot, phi_dot, theta_dot, psi_dot]
//   positions in m, Euler angles in rad, velocities in m/s, angular rates in rad/s.
// Input U (dimension 4), as held by the zero-order hold:
//   U = [u_t, tau_phi, tau_theta, tau_psi]  (u_t total thrust in N, torques in N*m).
// Disturbance delta (dimension 4), eqs. (3)-(6):
//   delta = [delta_z, delta_phi, delta_theta, delta_psi]
//   delta_z in m/s^2, the others in rad/s^2 (they enter as accelerations, not torques).
#include <string_view>

#include <Eigen/Core>

namespace vtol {

using StateVec = Eigen::Matrix<double, 12, 1>;
using InputVec = Eigen::Matrix<double, 4, 1>;
using DistVec = Eigen::Matrix<double, 4, 1>;

// Indices into StateVec.
enum StateIndex : int {
  kX = 0, kY, kZ, kPhi, kTheta, kPsi,
  kXDot, kYDot, kZDot, kPhiDot, kThetaDot, kPsiDot,
  kStateDim
};

// Indices into InputVec.
enum InputIndex : int { kUt = 0, kTauPhi, kTauTheta, kTauPsi, kInputDim };

// Indices into DistVec and into every per-sliding-channel array (z, phi, theta, psi).
enum ChannelIndex : int { kChZ = 0, kChPhi, kChTheta, kChPsi, kChannelCount };

inline constexpr const char* kChannelNames[kChannelCount] = {"z", "phi", "theta", "psi"};
/// Each sliding channel's coordinate q and its rate q_dot in StateVec.
inline constexpr int kChannelCoordinate[kChannelCount] = {kZ, kPhi, kTheta, kPsi};
inline constexpr int kChannelRate[kChannelCount] = {kZDot, kPhiDot, kThetaDot, kPsiDot};

/// The index of sliding channel `name` in kChannelNames, or kChannelCount if it is none
/// (the outer-loop channels x and y, say).
inline int channel_index(std::string_view name) {
  int c = 0;
  while (c < kChannelCount && name != kChannelNames[c]) ++c;
  return c;
}

}  // namespace vtol

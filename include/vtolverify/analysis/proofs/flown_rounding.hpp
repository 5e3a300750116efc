#pragma once
// The flight computer's rounding, bounded from the code that flies (rounded.hpp's running
// error analysis over model/kernel.hpp's law and model/reference.hpp's mission).
//
// The certificates (certificate.hpp) prove bands for the law in exact real arithmetic at the
// flown state. The flown law is the same program in binary64, on references evaluated in
// binary64 at t^_k = fl(k t_s). Over a box of the law's inputs (every sample the envelope
// allows), law_rounding bounds
//   u_err: |u_flown - u_exact| of the commanded thrust (N) and torques (N m). With no
//          actuator saturating the difference is a held input: it moves the channel's
//          acceleration by u_err / m (z, at most: cos phi cos theta <= 1) or u_err / I, which
//          enters (S, e) exactly as a disturbance of that size does, so the certificate's d_c
//          becomes d_c + eps_c;
//   S_err: |S_logged - S_exact| of each channel's logged sliding variable, so a flight's
//          logged |S| is bounded by the band + S_err.
// The exact program reads the exact mission r(t^_k) at the flown instants t^_k = fl(k t_s)
// (the instants the plant is sampled at, as the certificate's reference bounds take them);
// the flown one reads at(t^_k): reference_rounding bounds that difference, and it enters as
// the references' input error.
// Units SI throughout.
#include <array>
#include <string>

#include "vtolverify/model/scenario.hpp"

namespace vtol {

struct Range {
  double lo = 0.0, hi = 0.0;  // lo <= hi, finite
};

/// The law's inputs at every sample the certificate's envelope allows, in its coordinates
/// (SI): the references at t_k (x, y, z: ranges of position and velocity), the bound of their
/// acceleration (so r(k+1) = r + t_s r_dot + [-A t_s^2/2, A t_s^2/2], r_dot(k+1) = r_dot +
/// [-A t_s, A t_s]) and their evaluation error (reference_rounding); the x, y tracking errors
/// and rates; per sliding channel |S_c| and |e_c| (the state is rebuilt from them: z = z_d +
/// e, z_dot = z_d_dot + S - lambda e; phi = phi_d + e_phi with phi_d the law's own (25) of
/// the x, y errors, likewise theta and (26); psi_d = 0); and the desired attitude's rate
/// (the previous sample's phi_d = phi_d - t_s rate).
struct LawEnvelope {
  std::array<Range, 3> ref_pos{}, ref_vel{};
  double eta = 0;  // the sample instants' spacing error |t^_(k+1) - t^_k - t_s| (s): r(k+1) is read t_s + eta on
  std::array<double, 3> ref_acc{}, ref_pos_err{}, ref_vel_err{};
  std::array<double, 2> e_xy{}, edot_xy{};
  std::array<double, kChannelCount> S{}, e{};
  std::array<double, 2> att_rate{};
};

struct LawRounding {
  std::array<double, kInputDim> u_err{};      // N, N m
  std::array<double, kInputDim> u_mag{};      // sup |u_cmd| over the box, flown or exact
  std::array<double, kChannelCount> S_err{};  // m/s (z), rad/s (attitude)
  std::array<double, 2> att_d_err{};          // phi_d, theta_d as computed (rad)
  std::array<double, 2> att_pred_err{};       // the predicted phi_d(k+1), theta_d(k+1) (rad)
  // The Euler plant's step X + t_s f(X, U, delta) at these states and the flown inputs, per
  // state component (m, rad, m/s, rad/s): what a flight on that plant adds to the exact map.
  std::array<double, kStateDim> step_err{};
};

/// Bounds over every input in `env`, for the law of scenario `s` (its gains, readings,
/// controller model, t_s) at a sample after the first (the desired rates by backward
/// difference read the previous phi_d, theta_d, whose own error is att_d_err). Throws
/// std::domain_error, naming the cause, where the bound is not decided: a branch the inputs
/// straddle with a jump (the sgn law near S = 0, a saturating actuator), |S_c| >= 22
/// (tanh's proven domain), an angle >= pi/4, a thrust divisor reaching 0.
LawRounding law_rounding(const Scenario& s, const LawEnvelope& env);

/// |at(t^_k) - r(t^_k)| of each axis's position (m) and velocity (m/s) at the flown instants
/// t^_k = fl(k t_s) <= t_max + t_s (t_s in s): the mission's own code over Rounded, per
/// segment, and the samples next to a segment's end one by one, exactly.
struct ReferenceRounding {
  std::array<double, 3> pos{}, vel{};
};
ReferenceRounding reference_rounding(const Mission& m, double t_s, double t_max);

}  // namespace vtol

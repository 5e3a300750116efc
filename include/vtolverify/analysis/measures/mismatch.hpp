#pragma once
// Discretisation mismatch between the true sampled-data plant and the Euler design model.
//
// One step: from a state X(t_k) with the input U held, the defect
//   D(h) = Phi_h(X) - (X + h f(t_k, X))
// between the true flow over [t_k, t_k + h] (CVODE, tight tolerances) and one Euler step
// (19)-(24). Forward Euler has local error O(h^2), so log|D| against log h has slope 2;
// the fitted slope is reported per state group.
// Closed loop: the hybrid and the Euler trajectories of one scenario, sample by sample.
// Induced sliding mismatch: S_c computed from the true X(k+1) minus S_c computed from the
// Euler prediction X(k) + t_s f, both against the same reference, which reduces to
//   lambda_c (pos_true - pos_euler) + (vel_true - vel_euler).
#include <array>
#include <string>
#include <vector>

#include "vtolverify/sim/cvode_integrator.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/sim/trajectory.hpp"

namespace vtol {

/// Euler defect of a generic system over one step of size h from (t, x):
/// flow by `cv` (over sys) minus x + h sys.rhs(t, x). `out` has length sys.dim().
/// Returns CVODE's flag (0 on success).
int euler_defect(OdeSystem& sys, CvodeIntegrator& cv, double t, const double* x, double h, double* out);

/// Least-squares slope of log(err) against log(h); points with err <= 0 are skipped.
double fitted_order(const std::vector<double>& h, const std::vector<double>& err);

// State groups for the one-step report.
inline constexpr const char* kStateGroups[4] = {"position", "attitude", "velocity", "rate"};

struct OneStepMismatch {
  std::vector<double> h;                                   // step sizes (s)
  // Per step size and state: max and RMS of |D| over the sampled states (SI units).
  std::vector<std::array<double, kStateDim>> max_abs, rms;
  std::array<double, kStateDim> order{};                   // fitted slope per state
  std::array<double, 4> group_order{};                     // slope of the group max
  int points = 0;                                          // states sampled from the run
};

/// One-step mismatch along a hybrid run: every `stride`-th logged (X, U) pair, for each h.
OneStepMismatch one_step_mismatch(const Scenario& s, const Trajectory& hybrid,
                                  const std::vector<double>& h_ladder, int stride);

struct ClosedLoopMismatch {
  long samples = 0;                            // common prefix of both runs
  std::array<double, kStateDim> max_abs{}, rms{};  // hybrid - euler
  std::array<double, kChannelCount> s_max{}, s_rms{};  // induced S(k+1) mismatch, one step
};

/// Hybrid minus Euler over the common samples, and the one-step S(k+1) mismatch along the
/// hybrid run (Euler prediction from each hybrid state with its held input).
ClosedLoopMismatch closed_loop_mismatch(const Scenario& s, const Trajectory& hybrid,
                                        const Trajectory& euler);

inline constexpr const char* kStateNames[kStateDim] = {
    "x", "y", "z", "phi", "theta", "psi", "x_dot", "y_dot", "z_dot", "phi_dot", "theta_dot", "psi_dot"};

}  // namespace vtol

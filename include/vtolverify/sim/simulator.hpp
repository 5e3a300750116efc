#pragma once
// The sampled-data loop, shared by both plants. For k = 0 .. N-1, with t_k = k t_s (integer
// indexed, never an accumulated sum):
//   1. measure X(t_k); stop if a stop was requested (SIGINT/SIGTERM, interrupt.hpp), if X
//      is non-finite, if |phi| or |theta| >= pi/2, or if it diverged (below);
//   2. the control law computes the input from X(t_k) and the reference at t_k, t_{k+1};
//   3. saturate (s.controller.saturation, whatever the law), log sample k (state before the input is applied);
//   4. advance the plant over [t_k, t_{k+1}] with the input held (zero-order hold):
//        hybrid: the true dynamics (1)-(6), disturbance at the integrator's own time,
//                by CVODE (or one RK4 step, the cost floor);
//        euler:  one step of the design model (19)-(24), disturbance at t_k.
// Timing and sensor effects (scenario.hpp) change this as follows: with jitter, t_k is the
// actual instant k t_s + j_k (logged as Sample::t) while the controller and the reference
// use k t_s; with a delay, the interval is integrated in two segments, the previous input
// held for delay t_s and then the new one, and Sample::ctrl.u_applied is the new input
// (what the actuators hold after the delay); a dropped sample logs the previous input as
// applied, with Sample::dropped set. The controller sees the measured state (noise,
// quantisation); the log holds the true state.
// A failure stops the run: the status names the time and the cause; the samples logged so
// far are kept. The loop allocates nothing per sample.
// Diverged: a position error |x - x_d|, |y - y_d| or |z - z_d| above
// simulation.divergence_limit (m, default 1000), or a speed or angular rate above
// simulation.divergence_rate (default 1e4 m/s or rad/s, far beyond any vehicle): the loop is unstable, and is
// stopped while the state is still finite rather than left to overflow or to make CVODE
// fail, so that the status says why.
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/sim/trajectory.hpp"

namespace vtol {

/// Runs one scenario to completion or first failure with the paper's controller:
/// simulate(s, paper_control_law) (model/controller.hpp).
Trajectory simulate(const Scenario& s);

/// Runs one scenario with the control law `law` builds for it (model/control_law.hpp),
/// under every effect above: the plant, integrator, disturbance, timing and sensor effects
/// and the failure checks are the scenario's; the law replaces the paper's controller at
/// step 2, and the simulator applies s.controller.saturation to its u_cmd at step 3. The
/// worst-case disturbance takes its sign from the law's S with s.controller's gains.
/// Throws std::invalid_argument when `law` is empty or builds no law.
Trajectory simulate(const Scenario& s, const ControlLawFactory& law);

}  // namespace vtol

#pragma once
// The sampled-data loop, shared by both plants. For k = 0 .. N-1, with t_k = k t_s (integer
// indexed, never an accumulated sum):
//   1. measure X(t_k); stop if it is non-finite or |phi| or |theta| >= pi/2;
//   2. the controller computes the input from X(t_k) and the reference at t_k, t_{k+1};
//   3. saturate, log sample k (state before the input is applied);
//   4. advance the plant over [t_k, t_{k+1}] with the input held (zero-order hold):
//        hybrid: the true dynamics (1)-(6), disturbance at the integrator's own time,
//                by CVODE (or one RK4 step, the cost floor);
//        euler:  one step of the design model (19)-(24), disturbance at t_k.
// A failure stops the run: the status names the time and the cause; the samples logged so
// far are kept. The loop allocates nothing per sample.
#include "vtolverify/scenario.hpp"
#include "vtolverify/trajectory.hpp"

namespace vtol {

/// Runs one scenario to completion or first failure.
Trajectory simulate(const Scenario& s);

}  // namespace vtol

#pragma once
// The record of one run: one Sample per k = 0 .. N-1, the only thing analyses read.
//
// Sampled-data semantics: sample k holds the state at t_k = k t_s *before* the k-th input
// is applied, what the controller computed from it, and the input it then held over
// [t_k, t_{k+1}). The state at t_N is `final_state` (not a row: no input is computed there).
#include <array>
#include <ostream>
#include <string>
#include <vector>

#include "vtolverify/model/controller.hpp"
#include "vtolverify/sim/ode.hpp"
#include "vtolverify/model/reference.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/model/types.hpp"

namespace vtol {

struct Sample {
  long k = 0;
  double t = 0.0;                   // t_k (s)
  StateVec X = StateVec::Zero();    // state at t_k
  std::array<AxisSample, 3> ref;    // x_d, y_d, z_d with rates at t_k
  ControlOutput ctrl;               // phi_d, theta_d, S, commanded and applied inputs
  DistVec delta = DistVec::Zero();  // disturbance at t_k (the Euler model's value)
  bool dropped = false;             // the new input was lost; u_applied is the previous one
};
static_assert(sizeof(Sample) == kSampleBytes, "update kSampleBytes (model/scenario.hpp): validation estimates memory from it");

// How a run ended. Every status but ok stops the run at the sample named in the message;
// the samples before it are kept (trajectory.csv, metrics over them).
//   solver_failure        CVODE or ARKODE gave up (tolerances, step limit), or could not start
//   nonfinite             the state or the control law's input was NaN or infinite
//   attitude_singularity  |phi| or |theta| reached pi/2: the thrust law (33) divides by cos(phi)cos(theta)
//   diverged              a position error above simulation.divergence_limit, or a speed or rate
//                         above simulation.divergence_rate (the loop is unstable; the state is still finite)
//   interrupted           SIGINT or SIGTERM (interrupt.hpp): not a result, never recorded as one
enum class RunStatus { ok, solver_failure, nonfinite, attitude_singularity, diverged, interrupted };

struct Trajectory {
  std::vector<Sample> samples;
  long planned = 0;                 // N
  StateVec final_state = StateVec::Zero();  // state at t_N (valid when status is ok)
  RunStatus status = RunStatus::ok;
  std::string message;              // human-readable cause when status != ok
  double fail_time = 0.0;           // s, when status != ok
  SolverStats solver;               // summed over all sample intervals (hybrid plant)
  long dropped = 0;                 // samples whose new input was lost (timing effects)
  double wall_s = 0.0;              // wall-clock time of the run (s)
  long last_good_sample() const { return static_cast<long>(samples.size()) - 1; }
};

const char* to_string(RunStatus s);
inline std::ostream& operator<<(std::ostream& os, RunStatus s) { return os << to_string(s); }

}  // namespace vtol

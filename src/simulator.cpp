#include "vtolverify/simulator.hpp"

#include <chrono>
#include <cstdio>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <string>

#include "vtolverify/design_model.hpp"
#include "vtolverify/held_plant.hpp"
#include "vtolverify/plant.hpp"

namespace vtol {

namespace {

bool all_finite(const StateVec& X) { return X.allFinite(); }

std::string fmt_time(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g s", t);
  return buf;
}

}  // namespace

Trajectory simulate(const Scenario& s) {
  const auto wall_start = std::chrono::steady_clock::now();
  const double t_s = s.sim.t_s;
  const long N = s.sample_count();

  Trajectory traj;
  traj.planned = N;
  traj.samples.reserve(static_cast<std::size_t>(N));

  Controller controller(s.controller, s.plant, t_s);
  HeldPlant held(s.plant, s.disturbance);
  std::optional<CvodeIntegrator> cvode;
  const bool hybrid = s.sim.plant == PlantKind::hybrid;
  if (hybrid && s.sim.integrator == IntegratorKind::cvode) cvode.emplace(held, s.solver);
  double rk4_work[5 * kStateDim];

  auto fail = [&](RunStatus st, double t, const std::string& why) {
    traj.status = st;
    traj.fail_time = t;
    traj.message = why + " at t=" + fmt_time(t) + "; last good sample k=" +
                   std::to_string(traj.last_good_sample());
  };

  StateVec X = s.initial_state;
  constexpr double kHalfPi = std::numbers::pi / 2.0;
  for (long k = 0; k < N; ++k) {
    const double t_k = static_cast<double>(k) * t_s;
    const double t_k1 = static_cast<double>(k + 1) * t_s;
    if (!all_finite(X)) {
      fail(RunStatus::nonfinite, t_k, "state became non-finite");
      break;
    }
    if (std::abs(X[kPhi]) >= kHalfPi || std::abs(X[kTheta]) >= kHalfPi) {
      fail(RunStatus::attitude_singularity, t_k,
           "|phi| or |theta| reached pi/2 (thrust law (33) divides by cos(phi)cos(theta))");
      break;
    }
    Sample& smp = traj.samples.emplace_back();
    smp.k = k;
    smp.t = t_k;
    smp.X = X;
    smp.ref = s.mission.at(t_k);
    smp.delta = s.disturbance.at(t_k);
    smp.ctrl = controller.step(X, smp.ref, s.mission.at(t_k1));
    if (!smp.ctrl.u_cmd.allFinite()) {
      traj.samples.pop_back();
      fail(RunStatus::nonfinite, t_k, "control law produced a non-finite input");
      break;
    }
    const InputVec& U = smp.ctrl.u_applied;

    if (!hybrid) {
      X = euler_step(X, U, smp.delta, s.plant, t_s);  // (19)-(24)
      continue;
    }
    held.hold(U);
    if (cvode) {
      const int flag = cvode->advance(t_k, t_k1, X.data());
      if (flag != 0) {
        fail(RunStatus::solver_failure, t_k, "CVODE failed (" + cvode->last_error() + ")");
        break;
      }
    } else {
      rk4_step(held, t_k, t_s, X.data(), rk4_work);
      traj.solver.steps += 1;
      traj.solver.rhs_evals += 4;
      traj.solver.intervals += 1;
    }
  }
  if (traj.status == RunStatus::ok) {
    if (all_finite(X)) {
      traj.final_state = X;
    } else {
      fail(RunStatus::nonfinite, static_cast<double>(N) * t_s, "state became non-finite");
    }
  }
  if (cvode) traj.solver = cvode->stats();
  traj.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return traj;
}

const char* to_string(RunStatus st) {
  switch (st) {
    case RunStatus::ok: return "ok";
    case RunStatus::solver_failure: return "solver_failure";
    case RunStatus::nonfinite: return "nonfinite";
    case RunStatus::attitude_singularity: return "attitude_singularity";
  }
  return "?";
}

}  // namespace vtol

#include "vtolverify/sim/simulator.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "vtolverify/model/elementary.hpp"
#include "vtolverify/sim/arkode_integrator.hpp"
#include "vtolverify/sim/cvode_integrator.hpp"
#include "vtolverify/model/design_model.hpp"
#include "vtolverify/sim/held_plant.hpp"
#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/model/plant.hpp"
#include "vtolverify/model/rng.hpp"

namespace vtol {

namespace {

bool all_finite(const StateVec& X) { return X.allFinite(); }

std::string fmt_time(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g s", t);
  return buf;
}

// What the controller measures: X plus white Gaussian noise, then quantised (SensorEffects).
StateVec measure(const StateVec& X, const SensorEffects& sensor, const CounterRng& rng, long k) {
  StateVec Xm = X;
  for (int i = 0; i < kStateDim; ++i) {
    const int g = i / 3;  // position, attitude, velocity, rate
    if (sensor.noise_std[g] > 0.0) {
      Xm[i] += sensor.noise_std[g] * rng.normal(Stream::noise, static_cast<std::uint64_t>(k) * kStateDim + i);
    }
    if (sensor.quantum[g] > 0.0) Xm[i] = sensor.quantum[g] * std::round(Xm[i] / sensor.quantum[g]);
  }
  return Xm;
}

// Why the state counts as diverged (simulator.hpp), or "" when it does not.
std::string divergence(const StateVec& X, const std::array<AxisSample, 3>& ref, double limit, double rate) {
  const int pos[3] = {kX, kY, kZ};
  for (int a = 0; a < 3; ++a) {
    const double e = X[pos[a]] - ref[a].pos;
    if (std::abs(e) > limit) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "the %c error reached %.3g m, beyond simulation.divergence_limit = %g m",
                    "xyz"[a], e, limit);
      return buf;
    }
  }
  for (int i = kXDot; i < kStateDim; ++i) {
    if (std::abs(X[i]) > rate) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "a %s reached %.3g, beyond simulation.divergence_rate = %g",
                    i < kPhiDot ? "speed [m/s]" : "rate [rad/s]", X[i], rate);
      return buf;
    }
  }
  return "";
}

// The worst-case disturbance sign for the interval after sample k (disturbance.hpp):
// sgn(g(S)), g(S) = k1 S - t_s k2 sigma(S), +1 when g(S) = 0.
double worst_sign(const ControllerConfig& c, int ch, double S, double t_s) {
  const double sigma = c.type == ControllerType::dtqsmc ? elem::tanh(S) : sgn(S);
  const double g = c.gains.k1[ch] * S - t_s * c.gains.k2[ch] * sigma;
  return g < 0.0 ? -1.0 : 1.0;
}

// The held values of the worst-case and table disturbances for sample k (each channel of
// that kind): the sign against S, the table's row k.
void hold_disturbance(Disturbance& dist, const ControllerConfig& c, const std::array<double, kChannelCount>& S, long k,
                      double t_s) {
  for (int ch = 0; ch < kChannelCount; ++ch) {
    if (dist.ch[ch].kind == DistKind::worst) dist.ch[ch].held_sign = worst_sign(c, ch, S[ch], t_s);
    if (dist.ch[ch].kind == DistKind::table && dist.table) dist.ch[ch].held_value = dist.table->at(k, ch);
  }
}

// Why the state at a sample ends the run (nonfinite, attitude_singularity, diverged), or
// nothing. The divergence message is "" (a short string: no allocation) while all is well.
std::optional<std::pair<RunStatus, std::string>> state_failure(const StateVec& X, const std::array<AxisSample, 3>& ref,
                                                               const SimulationSettings& sim) {
  constexpr double kHalfPi = std::numbers::pi / 2.0;
  if (!all_finite(X)) return std::pair{RunStatus::nonfinite, std::string("state became non-finite")};
  if (std::abs(X[kPhi]) >= kHalfPi || std::abs(X[kTheta]) >= kHalfPi) {
    return std::pair{RunStatus::attitude_singularity,
                     std::string("|phi| or |theta| reached pi/2 (thrust law (33) divides by cos(phi)cos(theta))")};
  }
  if (std::string why = divergence(X, ref, sim.divergence_limit, sim.divergence_rate); !why.empty()) {
    return std::pair{RunStatus::diverged, why};
  }
  return std::nullopt;
}

}  // namespace

Trajectory simulate(const Scenario& s) { return simulate(s, paper_control_law); }

Trajectory simulate(const Scenario& s, const ControlLawFactory& law) {
  if (!law) throw std::invalid_argument("simulate: the control-law factory is empty");
  const std::unique_ptr<ControlLaw> controller = law(s);
  if (!controller) throw std::invalid_argument("simulate: the control-law factory built no law");
  const auto wall_start = std::chrono::steady_clock::now();
  const double t_s = s.sim.t_s;
  const long N = s.sample_count();

  Trajectory traj;
  traj.planned = N;
  traj.samples.reserve(static_cast<std::size_t>(N));

  controller->reset();
  HeldPlant held(s.plant, s.disturbance);
  Disturbance& dist = held.disturbance();  // the one copy both plants read
  dist.realise(s.seed);
  const bool worst = dist.has(DistKind::worst);
  const bool table = dist.has(DistKind::table) && dist.table;
  const CounterRng rng(s.seed);
  const bool sensed = s.sensor.any();

  std::optional<CvodeIntegrator> cvode;
  std::optional<ArkodeIntegrator> arkode;
  const bool hybrid = s.sim.plant == PlantKind::hybrid;
  if (hybrid && s.sim.integrator == IntegratorKind::cvode) cvode.emplace(held, s.solver);
  if (hybrid && s.sim.integrator == IntegratorKind::arkode) arkode.emplace(held, s.arkode);
  double rk4_work[5 * kStateDim];

  auto fail = [&](RunStatus st, double t, const std::string& why) {
    traj.status = st;
    traj.fail_time = t;
    traj.message = why + " at t=" + fmt_time(t) + "; last good sample k=" +
                   std::to_string(traj.last_good_sample());
  };
  // Integrates the true plant over [t0, t1] with the input held; false on failure.
  auto advance = [&](double t0, double t1, StateVec& X) {
    if (cvode) {
      if (cvode->advance(t0, t1, X.data()) != 0) {
        fail(RunStatus::solver_failure, t0, "CVODE failed (" + cvode->last_error() + ")");
        return false;
      }
    } else if (arkode) {
      if (arkode->advance(t0, t1, X.data()) != 0) {
        fail(RunStatus::solver_failure, t0, "ARKODE failed (" + arkode->last_error() + ")");
        return false;
      }
    } else {
      rk4_step(held, t0, t1 - t0, X.data(), rk4_work);
      traj.solver.steps += 1;
      traj.solver.rhs_evals += 4;
      traj.solver.intervals += 1;
    }
    return true;
  };
  // Actual sampling instant of sample k: k t_s, plus jitter for 0 < k < N.
  const double jitter = s.timing.jitter * t_s;
  auto instant = [&](long k) {
    const double t = static_cast<double>(k) * t_s;
    if (jitter == 0.0 || k == 0 || k == N) return t;
    return t + jitter * (2.0 * rng.uniform(Stream::jitter, static_cast<std::uint64_t>(k)) - 1.0);
  };
  const double delay = s.timing.delay * t_s;

  StateVec X = s.initial_state;
  InputVec u_held = InputVec::Zero();  // what the actuators hold before the first sample
  double t_k = instant(0);
  for (long k = 0; k < N; ++k) {
    const double t_nom = static_cast<double>(k) * t_s;  // the time the controller believes
    const double t_k1 = instant(k + 1);
    if (stop_requested()) {
      fail(RunStatus::interrupted, t_k, "interrupted by signal " + std::to_string(stop_signal()));
      break;
    }
    const std::array<AxisSample, 3> ref = s.mission.at(t_nom);
    if (const auto bad = state_failure(X, ref, s.sim)) {
      fail(bad->first, t_k, bad->second);
      break;
    }
    Sample& smp = traj.samples.emplace_back();
    smp.k = k;
    smp.t = t_k;
    smp.X = X;
    smp.ref = ref;
    smp.ctrl = controller->step(sensed ? measure(X, s.sensor, rng, k) : X, smp.ref,
                               s.mission.at(static_cast<double>(k + 1) * t_s));
    if (!smp.ctrl.u_cmd.allFinite()) {
      traj.samples.pop_back();
      fail(RunStatus::nonfinite, t_k, "control law produced a non-finite input");
      break;
    }
    smp.ctrl.u_applied = s.controller.saturation.apply(smp.ctrl.u_cmd);  // one rule for every law
    if (worst || table) hold_disturbance(dist, s.controller, smp.ctrl.S, k, t_s);
    smp.delta = dist.at(t_k);
    if (s.timing.drop_probability > 0.0 &&
        rng.uniform(Stream::drop, static_cast<std::uint64_t>(k)) < s.timing.drop_probability) {
      smp.dropped = true;  // computed, but never reached the actuators: the hold keeps u_held
      smp.ctrl.u_applied = u_held;
      ++traj.dropped;
    }
    const InputVec& U = smp.ctrl.u_applied;

    if (!hybrid) {
      X = euler_step(X, U, smp.delta, s.plant, t_s);  // (19)-(24)
      u_held = U;
      t_k = t_k1;
      continue;
    }
    if (delay > 0.0) {
      // Computation delay: the previous input stays on for delay s, then the new one.
      held.hold(u_held);
      if (!advance(t_k, t_k + delay, X)) break;
      held.hold(U);
      if (!advance(t_k + delay, t_k1, X)) break;
    } else {
      held.hold(U);
      if (!advance(t_k, t_k1, X)) break;
    }
    u_held = U;
    t_k = t_k1;
  }
  if (traj.status == RunStatus::ok) {
    if (all_finite(X)) {
      traj.final_state = X;
    } else {
      fail(RunStatus::nonfinite, static_cast<double>(N) * t_s, "state became non-finite");
    }
  }
  if (cvode) traj.solver = cvode->stats();
  if (arkode) traj.solver = arkode->stats();
  traj.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return traj;
}

const char* to_string(RunStatus st) {
  switch (st) {
    case RunStatus::ok: return "ok";
    case RunStatus::solver_failure: return "solver_failure";
    case RunStatus::nonfinite: return "nonfinite";
    case RunStatus::attitude_singularity: return "attitude_singularity";
    case RunStatus::diverged: return "diverged";
    case RunStatus::interrupted: return "interrupted";
  }
  return "?";
}

}  // namespace vtol

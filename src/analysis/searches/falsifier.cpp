#include "vtolverify/analysis/searches/falsifier.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Core>

#include "analysis/searches/signal_search.hpp"
#include "vtolverify/analysis/linear/admissibility.hpp"
#include "vtolverify/sim/simulator.hpp"

namespace vtol {

namespace {

// What one trial's flights need; shared by the trials (read only).
struct Context {
  Scenario s;
  int channel = 0;
  long target_k = 0;
  int window = 0;
  double d = 0.0;  // the channel's bound (units of delta_c)
  IntegratorKind integrator = IntegratorKind::arkode;
};

std::vector<double> values(const Context& c, const std::vector<double>& x) {
  std::vector<double> v(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) v[i] = c.d * x[i];
  return v;
}

// One counted flight of x: J of the window, or a failed flight.
detail::Evaluation fly(const Context& c, const std::vector<double>& x) {
  const Trajectory traj = simulate(falsifier_flight(c.s, c.channel, c.target_k, values(c, x), c.integrator));
  if (traj.status == RunStatus::interrupted) return {0.0, false, true};
  return {window_peak(traj, c.channel, c.target_k, c.window), traj.status != RunStatus::ok, false};
}

// Seeds (a), (b), (c) of the header comment, each with its negative where it has one.
std::vector<std::vector<double>> seeds(const Context& c) {
  const Gains& g = c.s.controller.gains;
  const int ch = c.channel, W = c.window;
  const double kappa = g.k1[ch] - c.s.sim.t_s * g.k2[ch];
  std::vector<double> a(static_cast<std::size_t>(W));
  double kappa_j = 1.0;
  for (int j = 0; j < W; ++j) {  // j samples before k*: decision index W - 1 - j
    a[static_cast<std::size_t>(W - 1 - j)] = kappa_j < 0.0 ? -1.0 : 1.0;
    kappa_j *= kappa;
  }
  const std::vector<double> zoh = zoh_linear_optimum(c.s, ch, W);
  auto neg = [](std::vector<double> v) {
    for (double& x : v) x = -x;
    return v;
  };
  return {a, neg(a), std::vector<double>(static_cast<std::size_t>(W), 1.0),
          std::vector<double>(static_cast<std::size_t>(W), -1.0), zoh, neg(zoh)};
}

void check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("falsifier: " + what);
}

// The flight the search perturbs, unperturbed: every disturbance zero, over [0, T_end].

long target_from(const Trajectory& calm, const Scenario& s, int channel, int window) {
  double peak = 0.0;
  for (const Sample& smp : calm.samples) peak = std::max(peak, std::abs(smp.ctrl.S[channel]));
  // The first k within 1e-9 t_s d of the peak: round-off (S exactly 0 but for it) moves no k*.
  const double slack = 1e-9 * s.sim.t_s * s.disturbance.ch[channel].bound();
  long arg = 0;
  while (arg < static_cast<long>(calm.samples.size()) &&
         std::abs(calm.samples[static_cast<std::size_t>(arg)].ctrl.S[channel]) < peak - slack) {
    ++arg;
  }
  return std::max<long>(window + 16, arg);
}

// `s` started at sample k0 of its calm flight: that state, the mission k0 t_s earlier.
Scenario warm_started(const Scenario& s, const Trajectory& calm, long k0) {
  Scenario w = s;
  const double t0 = static_cast<double>(k0) * s.sim.t_s;
  w.initial_state = calm.samples[static_cast<std::size_t>(k0)].X;
  for (AxisPlan& axis : w.mission.axes) {
    for (Segment& seg : axis.segments) {
      seg.t_start -= t0;
      seg.t_end -= t0;
    }
  }
  return w;
}

}  // namespace

std::vector<double> zoh_linear_optimum(const Scenario& s, int channel, int W) {
  const Gains& g = s.controller.gains;
  const double t_s = s.sim.t_s;
  const Eigen::Matrix2d A =
      zoh_closed_loop(g.k1[channel], g.k2[channel], g.lambda[channel], t_s, s.controller.design_model);
  const Eigen::RowVector2d h(g.lambda[channel], 1.0);
  Eigen::Vector2d Ajb(t_s * t_s / 2.0, t_s);  // A^j b, j = 0 first
  std::vector<double> x(static_cast<std::size_t>(W));
  for (int j = 0; j < W; ++j) {  // j samples before k*: index W - 1 - j
    x[static_cast<std::size_t>(W - 1 - j)] = h * Ajb < 0.0 ? -1.0 : 1.0;
    Ajb = A * Ajb;
  }
  return x;
}

Trajectory falsifier_calm_flight(const Scenario& s) {
  Scenario calm = s;
  for (ChannelDisturbance& c : calm.disturbance.ch) c = ChannelDisturbance{};
  calm.disturbance.table.reset();
  return simulate(calm);
}

Scenario ladder_rung(const Scenario& s) {
  Scenario fine = s;
  fine.solver.rtol /= 100.0, fine.solver.atol /= 100.0;
  return fine;
}

long falsifier_target_k(const Scenario& s, int channel, const FalsifierOptions& o) {
  if (o.target_t >= 0.0) return std::lround(o.target_t / s.sim.t_s);
  return target_from(o.calm ? *o.calm : falsifier_calm_flight(s), s, channel, o.window);  // the whole horizon
}

Scenario falsifier_flight(const Scenario& s, int channel, long target_k, const std::vector<double>& v,
                          IntegratorKind integrator) {
  Scenario f = s;
  auto table = std::make_shared<DisturbanceTable>();
  table->t_s = s.sim.t_s;
  table->source = "falsifier witness";
  table->rows.assign(static_cast<std::size_t>(target_k), {0.0, 0.0, 0.0, 0.0});
  const long first = target_k - static_cast<long>(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) table->rows[static_cast<std::size_t>(first) + i][channel] = v[i];
  for (ChannelDisturbance& c : f.disturbance.ch) {
    const double d = c.bound();
    c = ChannelDisturbance{};
    c.kind = DistKind::table;
    c.amplitude = d;
  }
  f.disturbance.table = std::move(table);
  f.sim.T = static_cast<double>(target_k + 1) * s.sim.t_s;
  f.sim.integrator = integrator;
  return f;
}

double window_peak(const Trajectory& traj, int channel, long target_k, int window) {
  double J = 0.0;
  for (const Sample& smp : traj.samples) {
    if (smp.k >= target_k - window && smp.k <= target_k) J = std::max(J, std::abs(smp.ctrl.S[channel]));
  }
  return J;
}

FalsifierResult falsify(const Scenario& s, int channel, const FalsifierOptions& o) {
  const auto wall_start = std::chrono::steady_clock::now();
  check(channel >= 0 && channel < kChannelCount, "channel " + std::to_string(channel) + " is not one of z, phi, theta, psi");
  const double d = s.disturbance.ch[channel].bound();
  check(d > 0.0, std::string("the disturbance bound d of channel ") + kChannelNames[channel] + " is 0: nothing to search");
  check(o.window >= 1, "window must be at least 1 sample");
  check(o.trials >= 1, "trials must be at least 1");
  check(o.threads >= 1, "threads must be at least 1");
  const int pop_size = detail::search_population(o.population, static_cast<std::size_t>(o.window));
  check(pop_size >= 5, "CMA-ES needs a population of at least 5, got " + std::to_string(pop_size));
  check(o.budget >= pop_size, "the budget (" + std::to_string(o.budget) + ") is below the population (" +
                                  std::to_string(pop_size) + ")");
  // The calm flight, flown only where needed (k* from it, or the warm start's state), to T_end.
  std::shared_ptr<const Trajectory> calm = o.calm;
  auto calm_to = [&](double T_end) {
    if (calm) return;
    Scenario c = s;
    c.sim.T = std::min(s.sim.T, T_end);
    calm = std::make_shared<const Trajectory>(falsifier_calm_flight(c));
  };
  if (o.target_t < 0.0) calm_to(s.sim.T);
  FalsifierOptions with_calm = o;
  with_calm.calm = calm;
  const long k_star = falsifier_target_k(s, channel, with_calm);
  check(k_star >= o.window, "k* = " + std::to_string(k_star) + " leaves no room for a window of " +
                                std::to_string(o.window) + " samples");
  check(k_star < s.sample_count(), "k* = " + std::to_string(k_star) + " is beyond the flight's last sample " +
                                       std::to_string(s.sample_count() - 1));
  Context ctx;
  ctx.s = s;
  ctx.target_k = k_star;
  const long k0 = k_star - o.window - 16;
  if (o.warm_start && k0 > 0) {
    calm_to(static_cast<double>(k0 + 1) * s.sim.t_s);
    if (static_cast<long>(calm->samples.size()) > k0) {  // the calm flight reached k0
      ctx.s = warm_started(s, *calm, k0);
      ctx.target_k = k_star - k0;
    }
  }
  ctx.channel = channel;
  ctx.window = o.window;
  ctx.d = d;
  ctx.integrator = o.search;
  detail::SearchSpec spec;
  spec.dimension = static_cast<std::size_t>(o.window);
  spec.fly = [&ctx](const std::vector<double>& x) { return fly(ctx, x); };
  spec.scale = s.sim.t_s * d;  // J / (t_s d) is O(1) on every channel
  spec.threshold = o.threshold;
  spec.stop_at = o.stop_at;
  spec.budget = o.budget;

  FalsifierResult r;
  r.channel = channel;
  r.target_k = k_star;
  r.window = o.window;
  detail::Trials t = detail::run_trials(spec, o.seeded ? seeds(ctx) : std::vector<std::vector<double>>{}, pop_size,
                                        o.seed, o.trials, o.threads);
  r.trials = std::move(t.trials);
  r.falsification_rate = t.falsification_rate;
  r.median_simulations_to_falsify = t.median_simulations_to_falsify;
  const std::vector<double> v = values(ctx, t.best_x);  // the zero signal when nothing flew
  // Both confirmations fly from t = 0, warm start or not.
  r.witness_band_search = window_peak(simulate(falsifier_flight(s, channel, k_star, v, o.search)), channel, k_star, o.window);
  r.replay = falsifier_flight(s, channel, k_star, v, IntegratorKind::cvode);
  r.witness = *r.replay.disturbance.table;
  const Trajectory witness = simulate(r.replay);
  r.witness_status = witness.status;
  r.witness_flown = window_peak(witness, channel, k_star, o.window);
  const Trajectory fine_flight = simulate(ladder_rung(r.replay));
  // Rungs that end differently (one fails, one does not) estimate nothing: no lower end.
  r.witness_error = fine_flight.status != witness.status
                        ? r.witness_flown
                        : std::abs(r.witness_flown - window_peak(fine_flight, channel, k_star, o.window));
  r.witness_band = std::max(0.0, r.witness_flown - r.witness_error);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return r;
}

}  // namespace vtol

#include "vtolverify/analysis/falsifier.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#include <Eigen/Core>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>

#include "vtolverify/analysis/admissibility.hpp"
#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/sim/simulator.hpp"

namespace vtol {

namespace {


// Thrown out of the fitness to end a trial (pagmo passes exceptions through evolve).
struct TrialOver {};

// What one trial's problem needs; shared by every copy pagmo makes of the problem.
struct Context {
  Scenario s;
  int channel = 0;
  long target_k = 0;
  int window = 0;
  double d = 0.0;      // the channel's bound (units of delta_c)
  double scale = 0.0;  // t_s d: the fitness is -J / scale
  IntegratorKind integrator = IntegratorKind::arkode;
  std::optional<double> threshold, stop_at;
  int budget = 0;
};

// The trial's record, shared by every copy of its problem (pagmo copies problems).
struct TrialState {
  int count = 0;
  double best = -1.0;
  std::vector<double> best_x;
  bool best_failed = false;
  std::optional<int> to_falsify;
};

std::vector<double> values(const Context& c, const std::vector<double>& x) {
  std::vector<double> v(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) v[i] = c.d * x[i];
  return v;
}

// The pagmo problem: x in [-1, 1]^W, fitness -J / (t_s d); every call is one counted flight.
struct SignalProblem {
  std::shared_ptr<const Context> ctx;
  std::shared_ptr<TrialState> st;

  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    if (st->count >= ctx->budget || stop_requested()) throw TrialOver{};
    ++st->count;
    const Trajectory traj =
        simulate(falsifier_flight(ctx->s, ctx->channel, ctx->target_k, values(*ctx, x), ctx->integrator));
    const bool failed = traj.status != RunStatus::ok;
    if (traj.status == RunStatus::interrupted) throw TrialOver{};
    const double J = window_peak(traj, ctx->channel, ctx->target_k, ctx->window);
    // A failed flight outranks every flown one; among flown ones the larger J.
    if ((failed && !st->best_failed) || (failed == st->best_failed && J > st->best)) {
      st->best = J;
      st->best_x = x;
      st->best_failed = failed;
    }
    const bool falsified = failed || (ctx->threshold && J > *ctx->threshold);
    if (falsified && !st->to_falsify) st->to_falsify = st->count;
    if (failed || (ctx->stop_at && J > *ctx->stop_at)) throw TrialOver{};
    return {-J / ctx->scale};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    const std::size_t W = ctx ? static_cast<std::size_t>(ctx->window) : 1u;
    return {pagmo::vector_double(W, -1.0), pagmo::vector_double(W, 1.0)};
  }
};

// Seeds (a), (b), (c) of the header comment, each with its negative where it has one.
std::vector<std::vector<double>> seeds(const Context& c) {
  const Gains& g = c.s.controller.gains;
  const int ch = c.channel, W = c.window;
  const double t_s = c.s.sim.t_s, kappa = g.k1[ch] - t_s * g.k2[ch];
  const Eigen::Matrix2d A = zoh_closed_loop(g.k1[ch], g.k2[ch], g.lambda[ch], t_s, c.s.controller.design_model);
  const Eigen::RowVector2d h(g.lambda[ch], 1.0);
  Eigen::Vector2d Ajb(t_s * t_s / 2.0, t_s);  // A^j b, j = 0 first
  std::vector<double> a(W), zoh(W);
  double kappa_j = 1.0;
  for (int j = 0; j < W; ++j) {  // j samples before k*: decision index W - 1 - j
    a[W - 1 - j] = kappa_j < 0.0 ? -1.0 : 1.0;
    zoh[W - 1 - j] = h * Ajb < 0.0 ? -1.0 : 1.0;
    kappa_j *= kappa;
    Ajb = A * Ajb;
  }
  auto neg = [](std::vector<double> v) {
    for (double& x : v) x = -x;
    return v;
  };
  return {a, neg(a), std::vector<double>(W, 1.0), std::vector<double>(W, -1.0), zoh, neg(zoh)};
}

int population_size(const FalsifierOptions& o) {
  return o.population > 0 ? o.population : 4 + static_cast<int>(3.0 * std::log(static_cast<double>(o.window)));
}

// One trial: the seeded population, CMA-ES restarted from the best until the budget is spent.
FalsifierTrial run_trial(const std::shared_ptr<const Context>& ctx, int pop_size, bool seeded, std::uint64_t seed,
                         std::vector<double>& best_x) {
  auto st = std::make_shared<TrialState>();
  const pagmo::problem prob{SignalProblem{ctx, st}};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> box(-1.0, 1.0);
  auto uniform_point = [&] {
    std::vector<double> x(static_cast<std::size_t>(ctx->window));
    for (double& xi : x) xi = box(rng);
    return x;
  };
  try {
    pagmo::population pop(prob, 0u, static_cast<unsigned>(seed));
    std::vector<std::vector<double>> init = seeded ? seeds(*ctx) : std::vector<std::vector<double>>{};
    init.resize(std::min<std::size_t>(init.size(), static_cast<std::size_t>(pop_size)));
    while (init.size() < static_cast<std::size_t>(pop_size)) init.push_back(uniform_point());
    for (const auto& x : init) pop.push_back(x);
    for (unsigned restart = 0;; ++restart) {
      const int left = ctx->budget - st->count;
      if (left <= 0) break;  // the initial population spent the budget: no generation to run
      const auto gen = static_cast<unsigned>(left / pop_size + 1);
      const pagmo::cmaes algo(gen, -1, -1, -1, -1, 0.5, 1e-6, 1e-6, false, true,
                              static_cast<unsigned>(seed) + 7919u * restart);
      const int before = st->count;
      pop = algo.evolve(pop);
      // Stopped on its tolerances: restart around the best so far (pagmo starts at pop's best).
      pop.set_xf(pop.worst_idx(), st->best_x, {-st->best / ctx->scale});
      if (st->count == before) {
        // A population flat in J stops CMA-ES before it flies anything: fresh random points
        // beside the best, so that every restart spends budget.
        const auto keep = pop.best_idx();
        for (pagmo::population::size_type i = 0; i < pop.size(); ++i) {
          if (i != keep) pop.set_x(i, uniform_point());
        }
      }
    }
  } catch (const TrialOver&) {
  }
  best_x = st->best_x;
  return {seed, st->count, st->to_falsify, st->best, st->best_failed};
}

double median(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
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
  const int pop_size = population_size(o);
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
  auto ctx = std::make_shared<Context>();
  ctx->s = s;
  ctx->target_k = k_star;
  const long k0 = k_star - o.window - 16;
  if (o.warm_start && k0 > 0) {
    calm_to(static_cast<double>(k0 + 1) * s.sim.t_s);
    if (static_cast<long>(calm->samples.size()) > k0) {  // the calm flight reached k0
      ctx->s = warm_started(s, *calm, k0);
      ctx->target_k = k_star - k0;
    }
  }
  ctx->channel = channel;
  ctx->window = o.window;
  ctx->d = d;
  ctx->scale = s.sim.t_s * d;
  ctx->integrator = o.search;
  ctx->threshold = o.threshold;
  ctx->stop_at = o.stop_at;
  ctx->budget = o.budget;

  FalsifierResult r;
  r.channel = channel;
  r.target_k = k_star;
  r.window = o.window;
  r.trials.resize(static_cast<std::size_t>(o.trials));
  std::vector<std::vector<double>> best_x(r.trials.size());
  auto worker = [&](int first) {
    for (int i = first; i < o.trials && !stop_requested(); i += o.threads) {
      const auto u = static_cast<std::size_t>(i);
      r.trials[u] = run_trial(ctx, pop_size, o.seeded, o.seed + static_cast<std::uint64_t>(i), best_x[u]);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(o.threads, o.trials); ++t) pool.emplace_back(worker, t);
  worker(0);
  for (std::thread& t : pool) t.join();

  std::vector<int> counts;
  std::size_t best = 0;
  for (std::size_t i = 0; i < r.trials.size(); ++i) {
    const FalsifierTrial& t = r.trials[i];
    if (t.simulations_to_falsify) counts.push_back(*t.simulations_to_falsify);
    const FalsifierTrial& b = r.trials[best];
    if ((t.flight_failed && !b.flight_failed) || (t.flight_failed == b.flight_failed && t.best > b.best)) best = i;
  }
  r.falsification_rate = static_cast<double>(counts.size()) / static_cast<double>(o.trials);
  if (!counts.empty()) r.median_simulations_to_falsify = median(counts);

  // No flight at all (stopped by a signal before the first): the zero signal.
  if (best_x[best].empty()) best_x[best].assign(static_cast<std::size_t>(o.window), 0.0);
  const std::vector<double> v = values(*ctx, best_x[best]);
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

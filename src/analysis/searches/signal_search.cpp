#include "analysis/searches/signal_search.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <thread>
#include <utility>

#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>

#include "vtolverify/io/interrupt.hpp"

namespace vtol::detail {

namespace {

// Thrown out of the fitness to end a trial (pagmo passes exceptions through evolve).
struct TrialOver {};

// The trial's record, shared by every copy pagmo makes of the problem.
struct TrialState {
  int count = 0;
  double best = -1.0;
  std::vector<double> best_x;
  bool best_failed = false;
  std::optional<int> to_falsify;
};

struct Problem {
  const SearchSpec* spec = nullptr;
  std::shared_ptr<TrialState> st;

  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    if (st->count >= spec->budget || stop_requested()) throw TrialOver{};
    ++st->count;
    const Evaluation e = spec->fly(x);
    if (e.interrupted) throw TrialOver{};
    // A failed flight outranks every flown one; among flown ones the larger J.
    if ((e.failed && !st->best_failed) || (e.failed == st->best_failed && e.J > st->best)) {
      st->best = e.J;
      st->best_x = x;
      st->best_failed = e.failed;
    }
    const bool falsified = e.failed || (spec->threshold && e.J > *spec->threshold);
    if (falsified && !st->to_falsify) st->to_falsify = st->count;
    if (e.failed || (spec->stop_at && e.J > *spec->stop_at)) throw TrialOver{};
    return {-e.J / spec->scale};
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    const std::size_t n = spec ? spec->dimension : 1u;
    return {pagmo::vector_double(n, -1.0), pagmo::vector_double(n, 1.0)};
  }
};

}  // namespace

int search_population(int population, std::size_t n) {
  return population > 0 ? population : 4 + static_cast<int>(3.0 * std::log(static_cast<double>(n)));
}

FalsifierTrial run_search(const SearchSpec& spec, std::vector<std::vector<double>> init, int pop_size,
                          std::uint64_t seed, std::vector<double>& best_x) {
  auto st = std::make_shared<TrialState>();
  const pagmo::problem prob{Problem{&spec, st}};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> box(-1.0, 1.0);
  auto uniform_point = [&] {
    std::vector<double> x(spec.dimension);
    for (double& xi : x) xi = box(rng);
    return x;
  };
  try {
    pagmo::population pop(prob, 0u, static_cast<unsigned>(seed));
    init.resize(std::min<std::size_t>(init.size(), static_cast<std::size_t>(pop_size)));
    while (init.size() < static_cast<std::size_t>(pop_size)) init.push_back(uniform_point());
    for (const auto& x : init) pop.push_back(x);
    for (unsigned restart = 0;; ++restart) {
      const int left = spec.budget - st->count;
      if (left <= 0) break;  // the initial population spent the budget: no generation to run
      const auto gen = static_cast<unsigned>(left / pop_size + 1);
      const pagmo::cmaes algo(gen, -1, -1, -1, -1, 0.5, 1e-6, 1e-6, false, true,
                              static_cast<unsigned>(seed) + 7919u * restart);
      const int before = st->count;
      pop = algo.evolve(pop);
      // Stopped on its tolerances: restart around the best so far (pagmo starts at pop's best).
      pop.set_xf(pop.worst_idx(), st->best_x, {-st->best / spec.scale});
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

Trials run_trials(const SearchSpec& spec, const std::vector<std::vector<double>>& seeds, int pop_size,
                  std::uint64_t seed0, int trials, int threads) {
  Trials r;
  r.trials.resize(static_cast<std::size_t>(trials));
  std::vector<std::vector<double>> best_x(r.trials.size());
  auto worker = [&](int first) {
    for (int i = first; i < trials && !stop_requested(); i += threads) {
      const auto u = static_cast<std::size_t>(i);
      r.trials[u] = run_search(spec, seeds, pop_size, seed0 + static_cast<std::uint64_t>(i), best_x[u]);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(threads, trials); ++t) pool.emplace_back(worker, t);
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
  r.falsification_rate = static_cast<double>(counts.size()) / static_cast<double>(trials);
  if (!counts.empty()) {
    std::sort(counts.begin(), counts.end());
    const std::size_t n = counts.size();
    r.median_simulations_to_falsify = n % 2 == 1 ? counts[n / 2] : 0.5 * (counts[n / 2 - 1] + counts[n / 2]);
  }
  r.best_x = std::move(best_x[best]);
  if (r.best_x.empty()) r.best_x.assign(spec.dimension, 0.0);  // stopped before the first flight: the zero signal
  return r;
}

}  // namespace vtol::detail

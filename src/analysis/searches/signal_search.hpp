#pragma once
// The search both falsifiers run (falsifier.hpp: one channel's window; horizon_falsifier.hpp:
// every channel over the whole horizon): one ARCH-COMP trial of CMA-ES (pagmo2) over a
// decision vector x in [-1, 1]^n, every objective evaluation one counted flight.
//
// A trial starts from `seeds` (cut to the population) and uniform points from its seed,
// runs CMA-ES with force_bounds until the budget is spent, and restarts it around the best
// signal whenever it stops on its own flatness tolerances (a fresh step size and
// covariance). It records the count at its first evaluation with J > threshold (or a failed
// flight) and stops early only at a failed flight or at its first J > stop_at. pagmo
// minimises -J / scale: `scale` makes J O(1), so the tolerances mean the same on every
// objective. A failed flight never reaches pagmo (no NaN or infinity is handed to it): the
// trial ends there, and the failed signal outranks every flown one.
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "vtolverify/analysis/searches/falsifier.hpp"

namespace vtol::detail {

struct Evaluation {
  double J = 0.0;
  bool failed = false;       // the flight did not end ok (diverged, singular, solver failure)
  bool interrupted = false;  // a stop request cut it short: not a result
};

struct SearchSpec {
  std::size_t dimension = 0;
  std::function<Evaluation(const std::vector<double>&)> fly;  // one flight of x; called from the trial's thread
  double scale = 1.0;
  std::optional<double> threshold, stop_at;
  int budget = 0;
};

/// pagmo's default population for n decision variables, 4 + floor(3 ln n), or `population` > 0.
int search_population(int population, std::size_t n);

/// One trial (above); `best_x` receives its best signal (empty when nothing flew).
FalsifierTrial run_search(const SearchSpec& spec, std::vector<std::vector<double>> seeds, int pop_size,
                          std::uint64_t seed, std::vector<double>& best_x);

/// `trials` trials with seeds seed0, seed0 + 1, ... on `threads` threads (each trial its
/// own state), and the ARCH-COMP metrics over them.
struct Trials {
  std::vector<FalsifierTrial> trials;
  std::vector<double> best_x;  // the best trial's best signal (a failed flight first, then the largest J); zeros: none flew
  double falsification_rate = 0.0;
  std::optional<double> median_simulations_to_falsify;
};
Trials run_trials(const SearchSpec& spec, const std::vector<std::vector<double>>& seeds, int pop_size,
                  std::uint64_t seed0, int trials, int threads);

}  // namespace vtol::detail

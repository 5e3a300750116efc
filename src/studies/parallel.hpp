#pragma once
// The report's work lists on threads: work(i) for every i in [0, n), each index taken once,
// on `jobs` threads (at least one). work returns true when item i finished, false when it
// was cut short (a stop request): that worker then stops taking items. The first exception
// stops every worker, and is rethrown as std::runtime_error with its message after all have
// joined. done(i, count) runs under a lock after each finished item (progress lines).
// Returns finished[i] = 1 for every item that finished.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "vtolverify/io/interrupt.hpp"

namespace vtol {

inline std::vector<char> run_parallel(std::size_t n, int jobs, const std::function<bool(std::size_t)>& work,
                                      const std::function<void(std::size_t, std::size_t)>& done) {
  std::vector<char> finished(n, 0);
  std::atomic<std::size_t> next{0}, count{0};
  std::mutex mu;
  std::string error;
  auto worker = [&] {
    for (std::size_t i = next++; i < n && !stop_requested(); i = next++) {
      try {
        if (!work(i)) break;
      } catch (const std::exception& e) {
        const std::lock_guard<std::mutex> lock(mu);
        if (error.empty()) error = e.what();
        next.store(n);
        break;
      }
      finished[i] = 1;
      const std::size_t c = ++count;
      const std::lock_guard<std::mutex> lock(mu);
      if (done) done(i, c);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, jobs); ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  if (!error.empty()) throw std::runtime_error(error);
  return finished;
}

}  // namespace vtol

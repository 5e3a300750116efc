// Benchmark of the lane-parallel campaign path (docs/lanes.md), all in one run:
//   1. the plain scalar closed loop: LaneFlight<double> with no observer, the paper's 50-s
//      flight at t_s = 1 ms (12-state plant, one RK4 step per sample, both loops);
//   2. whole campaigns (run_campaign, no reference check, no figures, every per-run
//      analysis) of 50-s flights at 1 ms with lanes = 1, 4 (and 8 where the CPU has
//      AVX-512), with the paper's disturbance, the random one and timing effects, on 1
//      thread; the paper's case also on 2 threads (parallel efficiency);
//   3. the accuracy of every lane against CVODE at rtol = atol = 1e-14.
// Samples per second are simulated samples over wall time; the ratio divides the
// campaign's samples/s/core by the plain scalar loop's, measured in the same run. Medians of
// --repeats (default 3); 4. a soundness campaign of --soundness flights (default 10^5) over
// the certificates of the report's grid (bench_certify's soundness run, in lanes).
// Usage: vtolverify_bench_lanes [--repeats N] [--flights N] [--soundness N] [--soundness-T SECONDS]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <atomic>
#include <limits>
#include <memory>
#include <mutex>
#include <random>
#include <thread>

#include "analysis/lanes/lanes.hpp"
#include "soundness_lanes.hpp"
#include "soundness_plan.hpp"
#include "timing.hpp"
#include "vtolverify/analysis/proofs/certificate.hpp"
#include "vtolverify/campaign/campaign.hpp"
#include "vtolverify/studies/certificates.hpp"
#include "vtolverify/studies/grid.hpp"
#include "vtolverify/campaign/rows.hpp"
#include "vtolverify/sim/simulator.hpp"

using namespace vtol;
namespace fs = std::filesystem;

namespace {

using bench::median;
using bench::seconds_since;

struct NoObserver {
  template <class M, class S>
  void sample(const M&, const S&) {}
};

// Samples/s of the plain scalar loop.
double plain_scalar(int repeats) {
  Scenario s;
  s.sim.integrator = IntegratorKind::rk4;
  const LaneRun run = make_lane_run(s);
  const LaneRun* runs[1] = {&run};
  std::vector<double> t;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    LaneFlight<double> f(runs, 1);
    NoObserver obs;
    f.fly(obs);
    t.push_back(seconds_since(t0));
  }
  return static_cast<double>(run.N) / median(t);
}

// Wall time (s) and samples of a campaign of `flights` runs.
std::pair<double, long> campaign(const std::string& extra, int lanes, int jobs, long flights, int repeats) {
  const fs::path dir = fs::temp_directory_path() / ("vtv_bench_lanes_" + std::to_string(::getpid()));
  std::vector<double> t;
  long samples = 0;
  for (int r = 0; r < repeats; ++r) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "c.toml") << "[campaign]\nname = \"bench\"\nseed = 1\nsamples = " << flights
                                  << "\nintegrator = \"rk4\"\nreference_check = false\nlanes = " << lanes
                                  << "\n[axes]\nt_s = [0.001]\n" << extra;
    const Campaign c = load_campaign((dir / "c.toml").string());
    CampaignOptions o;
    o.jobs = jobs;
    o.progress = false;
    o.figures = false;
    const auto t0 = std::chrono::steady_clock::now();
    const CampaignOutcome out = run_campaign(c, dir / "out", o);
    t.push_back(seconds_since(t0));
    samples = out.samples_simulated;
  }
  fs::remove_all(dir);
  return {median(t), samples};
}

// Largest position difference (m) to CVODE at 1e-14 over 8 flights (the paper's and the
// random disturbance x gain scales 1, 0.9, 0.8, 0.7) flown together in vectors of `lanes`;
// each is the only run of its cell, so each gets the CVODE check.
double accuracy(int lanes) {
  const fs::path dir = fs::temp_directory_path() / ("vtv_bench_acc_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "s.toml") << "[solver]\nrtol = 1e-14\natol = 1e-14\n";
  std::ofstream(dir / "c.toml") << "[campaign]\nname = \"acc\"\nseed = 1\nsamples = 1\nintegrator = \"rk4\"\n"
                                << "reference_check = true\nlanes = " << lanes << "\nscenario = \"s.toml\"\n[axes]\n"
                                << "t_s = [0.001]\ngain_scale = [1.0, 0.9, 0.8, 0.7]\ndisturbance = [\"paper\", \"random\"]\n";
  const Campaign c = load_campaign((dir / "c.toml").string());
  std::vector<long> all;
  for (long r = 0; r < c.run_count(); ++r) all.push_back(r);
  double worst = 0.0;
  for (const RunRow& r : execute_runs(c, all)) {
    if (r.reference_diff_m) worst = std::max(worst, *r.reference_diff_m);
  }
  fs::remove_all(dir);
  return worst;
}

// A soundness campaign of `flights` flights over the certified cells of the report's grid,
// 8 flights of one cell to a vector, on 2 threads: the largest max|S| / b_cert and the
// largest outer-loop hypothesis ratio.
void soundness(long flights, double T) {
  const auto tc = std::chrono::steady_clock::now();
  std::vector<std::pair<Scenario, Certificate>> cells;
  for (const char* g : kGridGainSets) {
    for (double ts : kGridSampleTimes) {
      const Scenario s = certificate_scenario(Scenario{}, g, ts);
      Certificate cert = certify(s, {0, 1, 2, 3});
      bool any = false;
      for (const ChannelCertificate& c : cert.channels) any = any || c.band.has_value();
      if (any) cells.emplace_back(s, std::move(cert));
    }
  }
  const double cert_s = seconds_since(tc);
#if defined(VTOLVERIFY_BENCH_AVX2)
  const bool wide = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  const bool wide = false;
#endif
  const std::size_t W = wide ? 8 : 1;
  std::atomic<long> next{0};
  std::mutex mu;
  double worst = 0.0, worst_outer = 0.0;
  long failed = 0, samples = 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    std::vector<LaneRun> runs(W);
    std::vector<bench::SoundnessJob> jobs(W);
    std::vector<bench::SoundnessResult> res(W);
    for (long first = next.fetch_add(static_cast<long>(W)); first < flights; first = next.fetch_add(static_cast<long>(W))) {
      const std::size_t n = static_cast<std::size_t>(std::min<long>(static_cast<long>(W), flights - first));
      const auto& [cell, cert] = cells[static_cast<std::size_t>((first / 8) % static_cast<long>(cells.size()))];
      for (std::size_t l = 0; l < n; ++l) {
        const long i = first + static_cast<long>(l);
        runs[l] = make_lane_run(bench::soundness_flight(cell, i, static_cast<int>((i / 8) % 6), i % 2 != 0, IntegratorKind::rk4, T));
        jobs[l].run = &runs[l];
        jobs[l].band.fill(std::numeric_limits<double>::infinity());
        for (const ChannelCertificate& c : cert.channels) {
          if (c.band && c.until >= T) jobs[l].band[c.channel] = *c.band;  // the bands that hold over the whole flight
        }
        jobs[l].consistent = cell.controller.feedforward == Feedforward::consistent;
      }
#if defined(VTOLVERIFY_BENCH_AVX2)
      if (wide) {
        bench::fly_soundness_avx2x2(jobs.data(), n, res.data());
      } else {
        bench::fly_soundness<double>(jobs.data(), n, res.data());
      }
#else
      bench::fly_soundness<double>(jobs.data(), n, res.data());
#endif
      const std::lock_guard<std::mutex> lock(mu);
      for (std::size_t l = 0; l < n; ++l) {
        OuterEnvelope m;
        m.r = res[l].r;
        m.r_dot = res[l].r_dot;
        m.d2 = res[l].d2;
        m.p = res[l].p;
        worst_outer = std::max(worst_outer, cert.T_cert >= T ? outer_ratio(m, cert.outer) : 0.0);
        worst = std::max(worst, res[l].worst_ratio);
        failed += res[l].outcome.status != RunStatus::ok;
        samples += res[l].outcome.samples_logged;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < 2; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  std::printf("\nSoundness campaign: %ld flights of %g s (RK4, %zu lanes) over %zu certified cells (certified in %.1f s): "
              "%ld samples in %.1f s on 2 threads; %ld did not end ok. Largest max|S| / b_cert: %.6f. "
              "Largest outer loop / its certified enclosure: %.4f.\n",
              flights, T, W, cells.size(), cert_s, samples, seconds_since(t0), failed, worst, worst_outer);
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 3;
  long flights = 128, soundness_flights = 100000;
  double soundness_T = 2.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--repeats") repeats = std::atoi(argv[i + 1]);
    if (a == "--flights") flights = std::atol(argv[i + 1]);
    if (a == "--soundness") soundness_flights = std::atol(argv[i + 1]);
    if (a == "--soundness-T") soundness_T = std::atof(argv[i + 1]);
  }
  const double plain = plain_scalar(repeats);
  std::printf("plain scalar closed loop (no analyses): %.3g samples/s\n\n", plain);
  std::printf("| effects | lanes | threads | flights | wall [s] | samples/s/core | ratio to plain scalar | parallel efficiency |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  std::vector<int> widths = {1, 4};
  if (detail::widest_lanes() == 8) widths.push_back(8);
  if (detail::widest_lanes() < 4) widths = {1};
  const std::pair<const char*, const char*> effects[] = {
      {"paper", ""},
      {"random", "disturbance = [\"random\"]\n"},
      {"timing (delay 0.2, jitter 0.1, drop 0.01)", "delay = [0.2]\njitter = [0.1]\ndrop_probability = [0.01]\n"}};
  for (const auto& [name, extra] : effects) {
    for (int w : widths) {
      const auto [wall, samples] = campaign(extra, w, 1, flights, repeats);
      const double rate = static_cast<double>(samples) / wall;
      std::printf("| %s | %d | 1 | %ld | %.3f | %.3g | %.2f | 1 (reference) |\n", name, w, flights, wall, rate, rate / plain);
      if (std::string(name) == "paper" && w == widths.back()) {
        const auto [wall2, samples2] = campaign(extra, w, 2, flights, repeats);
        const double rate2 = static_cast<double>(samples2) / wall2 / 2.0;
        std::printf("| %s | %d | 2 | %ld | %.3f | %.3g | %.2f | %.0f %% |\n", name, w, flights, wall2, rate2, rate2 / plain,
                    100.0 * wall / (2.0 * wall2));
      }
    }
  }
  std::printf("\n| lanes | largest position difference to CVODE 1e-14 over 50 s, 8 flights [m] |\n|---|---|\n");
  for (int w : widths) std::printf("| %d | %.2g |\n", w, accuracy(w));
  if (soundness_flights > 0) soundness(soundness_flights, soundness_T);
  return 0;
}

// Benchmark of the 50-s paper flight (gains (84), tanh) on the hybrid plant.
// For t_s = 1 ms and 10 ms and each integrator (CVODE at the default tolerances; one
// classical RK4 step per sample, the cost floor) and the Euler design model, reports the
// median wall time over repeats, simulated samples per second and right-hand-side
// evaluations per sample. Output: a Markdown table on stdout; with --json FILE, the same
// numbers as JSON. Then the whole verification report (`vtolverify report` without writing
// files) on 1 thread and on all cores, in the same run, for its wall time and parallel
// efficiency. Usage: vtolverify_bench [--repeats N] [--json FILE] [--no-report]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <sys/utsname.h>
#include <vector>

#include <nlohmann/json.hpp>

#include "vtolverify/sim/cvode_integrator.hpp"
#include "vtolverify/sim/arkode_integrator.hpp"
#include "vtolverify/campaign/campaign.hpp"
#include <filesystem>
#include <unistd.h>
#include <cmath>
#include "vtolverify/analysis/measures/metrics.hpp"
#include "vtolverify/rendering/report.hpp"
#include "vtolverify/sim/simulator.hpp"
#include <thread>

using namespace vtol;

namespace {

struct Row {
  std::string plant;
  double t_s = 0.0;
  long samples = 0;
  double median_s = 0.0;
  double samples_per_s = 0.0;
  double rhs_per_sample = 0.0;
  double position_error_m = -1.0;  // max |x, y, z - reference| over the samples; < 0: not measured
};

Row measure(const std::string& name, Scenario s, int repeats, const Trajectory* reference = nullptr) {
  std::vector<double> walls;
  Row r;
  r.plant = name;
  r.t_s = s.sim.t_s;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const Trajectory t = simulate(s);
    const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (t.status != RunStatus::ok) {
      std::fprintf(stderr, "bench: %s run failed: %s\n", name.c_str(), t.message.c_str());
      std::exit(1);
    }
    walls.push_back(w);
    if (reference && i == 0) r.position_error_m = max_position_difference(t, *reference);
    r.samples = static_cast<long>(t.samples.size());
    r.rhs_per_sample = static_cast<double>(t.solver.rhs_evals) / static_cast<double>(r.samples);
  }
  std::sort(walls.begin(), walls.end());
  r.median_s = walls[walls.size() / 2];
  r.samples_per_s = static_cast<double>(r.samples) / r.median_s;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 7;
  std::string json_path;
  bool with_report = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeats" && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--json" && i + 1 < argc) {
      json_path = argv[++i];
    } else if (a == "--no-report") {
      with_report = false;
    } else {
      std::fprintf(stderr, "usage: vtolverify_bench [--repeats N] [--json FILE] [--no-report]\n");
      return 2;
    }
  }
  std::vector<Row> rows;
  for (double t_s : {0.001, 0.01}) {
    Scenario s;
    s.sim.t_s = t_s;
    // The tight reference: CVODE at rtol = atol = 1e-14 (100x tighter than the default;
    // the default's own error at 1 ms is ~2.5e-9 m, README).
    Scenario tight = s;
    tight.solver.rtol = tight.solver.atol = 1e-14;
    const Trajectory ref = simulate(tight);
    rows.push_back(measure("hybrid/cvode", s, repeats, &ref));
    s.sim.integrator = IntegratorKind::arkode;
    rows.push_back(measure("hybrid/arkode-erk rk4x1", s, repeats, &ref));
    s.arkode.table = "zonneveld";
    rows.push_back(measure("hybrid/arkode-erk zonneveld x1", s, repeats, &ref));
    s.arkode = ArkodeOptions{};
    s.arkode.steps = 2;
    rows.push_back(measure("hybrid/arkode-erk rk4x2", s, repeats, &ref));
    s.arkode = ArkodeOptions{};
    s.sim.integrator = IntegratorKind::rk4;
    rows.push_back(measure("hybrid/rk4 (floor)", s, repeats, &ref));
    s.sim.plant = PlantKind::euler;
    rows.push_back(measure("euler", s, repeats));
  }
  utsname u{};
  uname(&u);
  std::printf("50-s paper flight, gains (84), tanh; median of %d runs; %s %s, SUNDIALS %s\n\n",
              repeats, u.sysname, u.machine, sundials_version());
  std::printf("| plant/integrator | t_s [s] | samples | median wall [s] | samples/s (1 core) | RHS evals/sample "
              "| max position error vs CVODE 1e-14 [m] |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  nlohmann::json j = nlohmann::json::array();
  for (const Row& r : rows) {
    char err[32] = "n/a (design model)";
    if (r.position_error_m >= 0) std::snprintf(err, sizeof err, "%.2g", r.position_error_m);
    std::printf("| %s | %g | %ld | %.4f | %.3g | %.2f | %s |\n", r.plant.c_str(), r.t_s, r.samples,
                r.median_s, r.samples_per_s, r.rhs_per_sample, err);
    j.push_back({{"plant", r.plant}, {"t_s", r.t_s}, {"samples", r.samples},
                 {"median_wall_s", r.median_s}, {"samples_per_s", r.samples_per_s},
                 {"rhs_evals_per_sample", r.rhs_per_sample},
                 {"max_position_error_m", r.position_error_m >= 0 ? nlohmann::json(r.position_error_m) : nlohmann::json()}});
  }
  for (double t_s : {0.001, 0.01}) {
    double cv = 0, rk = 0;
    for (const Row& r : rows) {
      if (r.t_s != t_s) continue;
      if (r.plant == "hybrid/cvode") cv = r.median_s;
      if (r.plant == "hybrid/rk4 (floor)") rk = r.median_s;
    }
    std::printf("\nt_s = %g s: CVODE / RK4 wall-time ratio %.2f (same run)\n", t_s, cv / rk);
  }
  nlohmann::json out = {{"flights", j}};

  // Campaign throughput: 16 flights of 50 s at 1 ms through the whole campaign path --
  // simulation, analyses, rows appended -- on 1 thread and on all cores: with the paper's
  // disturbance, with the random one (8 sinusoids per channel at every RHS evaluation), and
  // with the CVODE reference check of each cell's first run. Simulated samples per second
  // per core, and the parallel efficiency.
  {
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const std::filesystem::path tmp = std::filesystem::temp_directory_path() / ("vtolverify-bench-" + std::to_string(::getpid()));
    std::filesystem::create_directories(tmp);
    nlohmann::json cj = nlohmann::json::array();
    std::printf("\ncampaign throughput (16 flights of 50 s at t_s = 1 ms, ARKODE rk4x1; median of %d):\n\n"
                "| disturbance | reference check | threads | wall [s] | samples/s/core | parallel efficiency |\n"
                "|---|---|---|---|---|---|\n", std::max(1, repeats / 2));
    for (int variant = 0; variant < 3; ++variant) {
      const bool ref = variant == 2;
      const char* dist = variant == 1 ? "random" : "paper";
      const std::string text = std::string("[campaign]\nname = \"bench\"\nsamples = 8\nreference_check = ") +
                               (ref ? "true" : "false") + "\n[axes]\ngains = [\"paper84\", \"paper86\"]\n"
                               "disturbance = [\"" + dist + "\"]\n";
      const std::filesystem::path cfg = tmp / "bench.toml";
      std::ofstream(cfg) << text;
      const Campaign c = load_campaign(cfg.string());
      double per_core_1 = 0.0;
      for (int threads : {1, cores}) {
        std::vector<double> walls;
        long samples = 0;
        for (int rep = 0; rep < std::max(1, repeats / 2); ++rep) {
          std::filesystem::remove_all(tmp / "out");
          CampaignOptions o;
          o.jobs = threads;
          o.progress = false;
          o.figures = false;
          const auto t0 = std::chrono::steady_clock::now();
          const CampaignOutcome oc = run_campaign(c, tmp / "out", o);
          walls.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
          samples = oc.samples_simulated;
        }
        std::sort(walls.begin(), walls.end());
        const double w = walls[walls.size() / 2];
        const double per_core = static_cast<double>(samples) / w / threads;
        if (threads == 1) per_core_1 = per_core;
        const double eff = per_core / per_core_1;
        std::printf("| %s | %s | %d | %.3f | %.3g | %s |\n", dist, ref ? "on" : "off", threads, w, per_core,
                    threads == 1 ? "1 (reference)" : (std::to_string(static_cast<int>(std::lround(100 * eff))) + " %").c_str());
        cj.push_back({{"disturbance", dist}, {"reference_check", ref}, {"threads", threads}, {"wall_s", w}, {"samples", samples},
                      {"samples_per_s_per_core", per_core}, {"parallel_efficiency", eff}});
      }
    }
    std::filesystem::remove_all(tmp);
    out["campaign"] = cj;
  }
  if (with_report) {
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const ReportData one = run_report(Scenario{}, ReportOptions{1, false});
    const ReportData all = run_report(Scenario{}, ReportOptions{cores, false});
    const double speedup = one.wall_s / all.wall_s;
    std::printf("\nverification report (%zu flights, each with its repeats): %.2f s on 1 thread, %.2f s on %d "
                "threads; speed-up %.2f, parallel efficiency %.0f %%\n",
                one.runs.size(), one.wall_s, all.wall_s, cores, speedup, 100.0 * speedup / cores);
    out["report"] = {{"wall_s_1_thread", one.wall_s}, {"wall_s_all", all.wall_s}, {"threads", cores},
                     {"parallel_efficiency", speedup / cores}};
  }
  if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
  return 0;
}

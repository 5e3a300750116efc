// Benchmark of the certificates and the falsifier (docs/benchmark.md, "Certificates").
//   1. Time: certify() on the report's 8 cells (gains (84), (86) x t_s = 1, 5, 10, 12.5 ms),
//      four channels each, DTQSMC, consistent feed-forward, the paper's d; the median of
//      --repeats runs, on 1 thread (certify is sequential; the nominal CVODE flight is part).
//   2. Falsification with the ARCH-COMP protocol (10 seeded trials x 1500 simulations):
//      refutation of the Euler band for (84) at 5, 10, 12.5 ms on phi, theta, psi (rate and
//      median simulations), and the witnesses of the certified cells for certified / witness.
//   2a. The horizon: T_cert for (86) at 1 and 5 ms and (84) at 1 ms, T = 50 s and 500 s.
//   2b. The certified region: the largest initial box per axis and as a cube (not with --quick).
//   2c. Energy pumping: delta_z near the outer oscillator's parametric resonance, sine and square wave.
//   2d. The horizon falsifier (every channel at once, the whole horizon): against the
//       certificate (the largest ratio to any certified bound) and for the outer loop's
//       excursion over the nominal flight, (86) at 1 ms and (84) at 1 ms, T = 50 s.
//   3. Soundness at scale: --flights flights (default 10^4) of 2 s on ARKODE over the
//      certified cells, disturbances random, worst, constant, the paper's and random
//      bang-bang tables, plus every witness; the largest max|S| / b_cert and the largest
//      ratio of a flight's outer loop to its certified enclosure.
// Output: Markdown on stdout. Usage: vtolverify_bench_certify [--repeats N] [--flights N]
//   [--trials N] [--budget N] [--quick] [--pumping (2c alone)]
//   [--horizon-search (2d alone)] [--horizon-budget N] [--horizon-trials N]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <tuple>
#include <thread>
#include <vector>

#include "vtolverify/analysis/proofs/certificate.hpp"
#include "vtolverify/analysis/searches/horizon_falsifier.hpp"
#include "vtolverify/analysis/measures/qsm.hpp"
#include "vtolverify/model/disturbance.hpp"
#include "vtolverify/studies/certificates.hpp"
#include "vtolverify/studies/certify.hpp"
#include "vtolverify/studies/grid.hpp"
#include "vtolverify/sim/simulator.hpp"
#include "vtolverify/rendering/certify_output.hpp"
#include "soundness_plan.hpp"
#include "timing.hpp"

using namespace vtol;

namespace {

using bench::median;
using bench::seconds_since;

Scenario cell(const char* g, double ts) { return certificate_scenario(Scenario{}, g, ts); }

void time_certificates(int repeats) {
  std::printf("## Certification time (8 cells x 4 channels, 1 thread)\n\n| run | seconds |\n|---|---|\n");
  std::vector<double> times;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (const char* g : kGridGainSets) {
      for (double ts : kGridSampleTimes) (void)certify(cell(g, ts), {0, 1, 2, 3});
    }
    times.push_back(seconds_since(t0));
    std::printf("| %d | %.2f |\n", r + 1, times.back());
  }
  std::printf("\nmedian %.2f s (goal: 60 s)\n\n", median(times));
}

// How far the proof reaches: T_cert at the horizons 50 s and 500 s, with the outer loop's
// certified bounds beside the nominal flight's (the goal: T_cert >= 50 s at T = 50 s).
void horizons() {
  std::printf("## Horizon: how far the proof reaches (T_cert)\n\n| gains | t_s [s] | T [s] | T_cert [s] | z | phi | theta | "
              "psi | max |theta_d| (nominal) [rad] | max |e_x| (nominal) [m] | seconds | ends because |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  const std::pair<const char*, double> cells[] = {{"paper86", 0.001}, {"paper86", 0.005}, {"paper84", 0.001}};
  for (const auto& [g, ts] : cells) {
    for (double T : {50.0, 500.0}) {
      Scenario s = cell(g, ts);
      s.sim.T = T;
      const auto t0 = std::chrono::steady_clock::now();
      const Certificate c = certify(s, {0, 1, 2, 3});
      const double sec = seconds_since(t0);
      std::string st[4], why = "-";
      for (const ChannelCertificate& cc : c.channels) {
        st[cc.channel] = cc.band ? (std::to_string(*cc.band).substr(0, 10) + (cc.status == "certified" ? "" : " (to T_cert)"))
                                 : "undecided";
        if (!cc.reason.empty() && why == "-") why = cc.reason;
      }
      std::printf("| %s | %g | %g | %g | %s | %s | %s | %s | %.4g (%.4g) | %.4g (%.4g) | %.1f | %s |\n", g, ts, T, c.T_cert,
                  st[0].c_str(), st[1].c_str(), st[2].c_str(), st[3].c_str(), c.outer.r[1], c.nominal_outer.r[1],
                  c.outer.e[1], c.nominal_outer.e[1], sec, why.c_str());
      std::fflush(stdout);
    }
  }
  std::printf("\n");
}

// The largest initial box certified over the horizon (every channel `certified`), per axis
// (the others 0) and as a cube in x, y, z (m) and phi, theta, psi (rad): geometric bisection
// between 1e-9 and 1e-1, 16 steps; the bracket is printed.
void regions() {
  std::printf("## Certified region: the largest initial box (half-widths) with every channel certified\n\n"
              "| gains | t_s [s] | T [s] | x [m] | y [m] | z [m] | phi [rad] | theta [rad] | psi [rad] | cube (all six) | "
              "seconds |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  const std::tuple<const char*, double, double> cells[] = {{"paper86", 0.001, 50.0}, {"paper84", 0.001, 10.0}};
  double InitialBox::*axes[6] = {&InitialBox::x, &InitialBox::y, &InitialBox::z,
                                 &InitialBox::phi, &InitialBox::theta, &InitialBox::psi};
  for (const auto& [g, ts, T] : cells) {
    Scenario s = cell(g, ts);
    s.sim.T = T;
    const auto t0 = std::chrono::steady_clock::now();
    auto certified = [&](const InitialBox& b) {
      CertifyOptions o;
      o.initial_box = b;
      const Certificate c = certify(s, {0, 1, 2, 3}, o);
      for (const ChannelCertificate& cc : c.channels) {
        if (cc.status != "certified") return false;
      }
      return true;
    };
    auto largest = [&](auto make) {
      if (!certified(make(1e-9))) return std::string("< 1e-9");
      double lo = 1e-9, hi = 0.1;
      for (int i = 0; i < 16; ++i) {
        const double mid = std::sqrt(lo * hi);
        (certified(make(mid)) ? lo : hi) = mid;
      }
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.3g (not %.3g)", lo, hi);
      return std::string(buf);
    };
    std::string col[7];
    for (int a = 0; a < 6; ++a) {
      col[a] = largest([&](double w) { InitialBox b; b.*axes[a] = w; return b; });
    }
    col[6] = largest([&](double w) { InitialBox b; for (double InitialBox::*f : axes) b.*f = w; return b; });
    std::printf("| %s | %g | %g | %s | %s | %s | %s | %s | %s | %s | %.0f |\n", g, ts, T, col[0].c_str(), col[1].c_str(),
                col[2].c_str(), col[3].c_str(), col[4].c_str(), col[5].c_str(), col[6].c_str(), seconds_since(t0));
    std::fflush(stdout);
  }
  std::printf("\n");
}

// Energy pumping: delta_z at about twice the outer oscillator's frequency (its parametric
// resonance, through the thrust), as a sine and as a bang-bang square wave, over the paper's
// 50 s on RK4; the outer loop's excursion against the nominal flight's (max |theta_d|,
// max |phi_d|, and the largest ratio over the enclosure's quantities), and against the
// certified enclosure where it reaches 50 s.
void pumping() {
  std::printf("## Energy pumping through delta_z (50 s, RK4)\n\n| gains | t_s [s] | signal | omega / (2 sqrt(g lambda_x1)) | "
              "max |theta_d| / nominal | max |phi_d| / nominal | largest outer ratio to nominal | to the enclosure |\n"
              "|---|---|---|---|---|---|---|---|\n");
  for (const char* g : {"paper86", "paper84"}) {
    const Scenario base = cell(g, 0.001);
    const Certificate cert = certify(base, {0, 1, 2, 3});
    const double w0 = 2.0 * std::sqrt(base.plant.g * base.controller.gains.lambda_x1), d = base.disturbance.ch[kChZ].bound();
    for (bool square : {false, true}) {
      double best_f = 0.0, best[4] = {0, 0, 0, 0};
      for (double f = 0.9; f <= 1.1 + 1e-9; f += 0.025) {
        Scenario s = base;
        s.sim.integrator = IntegratorKind::rk4;
        for (int c = 0; c < 4; ++c) s.disturbance.ch[c].kind = DistKind::none;
        if (!square) {
          s.disturbance.ch[kChZ].kind = DistKind::sine;
          s.disturbance.ch[kChZ].amplitude = d;
          s.disturbance.ch[kChZ].omega = f * w0;
        } else {
          auto t = std::make_shared<DisturbanceTable>();
          t->t_s = s.sim.t_s;
          t->rows.resize(static_cast<std::size_t>(std::lround(s.sim.T / s.sim.t_s)));
          for (std::size_t k = 0; k < t->rows.size(); ++k) {
            t->rows[k] = {std::sin(f * w0 * static_cast<double>(k) * s.sim.t_s) >= 0.0 ? d : -d, 0.0, 0.0, 0.0};
          }
          s.disturbance.ch[kChZ].kind = DistKind::table;
          s.disturbance.ch[kChZ].amplitude = d;
          s.disturbance.table = t;
        }
        const Trajectory tr = simulate(s);
        const OuterEnvelope m = measure_outer_envelope(tr, s);
        const double r1 = m.r[1] / cert.nominal_outer.r[1], r0 = m.r[0] / cert.nominal_outer.r[0];
        if (r1 > best[0]) {
          best_f = f;
          best[0] = r1;
          best[1] = r0;
          best[2] = outer_ratio(m, cert.nominal_outer);
          best[3] = cert.T_cert >= s.sim.T ? outer_ratio(m, cert.outer) : -1.0;
        }
      }
      std::printf("| %s | 0.001 | %s | %.3f | %.3f | %.3f | %.3f | %s |\n", g, square ? "square wave" : "sine", best_f,
                  best[0], best[1], best[2], best[3] < 0 ? "- (T_cert < 50 s)" : std::to_string(best[3]).c_str());
      std::fflush(stdout);
    }
  }
  std::printf("\n");
}

// The horizon falsifier at T = 50 s on both objectives: the ARCH-COMP metrics, the best
// ratio on the search's RK4 and on CVODE with the ladder's lower end, the bound it names, and
// the witness's outer loop against the nominal flight and the enclosure.
void horizon_search(int trials, int budget, int jobs) {
  std::printf("## The horizon falsifier (every channel, T = 50 s; ARCH-COMP: %d trials x %d simulations, RK4 search)\n\n"
              "| gains | t_s [s] | objective | n | falsification rate | median simulations | mean simulations | best (RK4) | "
              "witness on CVODE (lower end) | bound | outer / nominal | quantity | outer / enclosure | seconds |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
              trials, budget);
  for (const char* g : {"paper86", "paper84"}) {
    const Scenario s = cell(g, 0.001);
    // psi's |e| bound is reached to 1e-10 by its linear optimum (an exact supremum), so it
    // decides the ratio over every bound; without psi certified the search is on the rest
    // (psi's disturbance still flies).
    const Certificate all = certify(s, {0, 1, 2, 3}), no_psi = certify(s, {0, 1, 2});
    const std::tuple<const char*, HorizonObjective, const Certificate*> rows[] = {
        {"certificate", HorizonObjective::certificate, &all},
        {"certificate without psi", HorizonObjective::certificate, &no_psi},
        {"outer excursion", HorizonObjective::outer_excursion, &all}};
    for (const auto& [label, obj, cp] : rows) {
      const Certificate& cert = *cp;
      HorizonFalsifierOptions o;
      o.objective = obj;
      o.trials = trials;
      o.budget = budget;
      o.threads = jobs;
      const HorizonFalsifierResult r = falsify_horizon(s, cert, o);
      double mean = 0.0;
      for (const FalsifierTrial& t : r.trials) mean += t.simulations;
      mean /= static_cast<double>(r.trials.size());
      std::printf("| %s | 0.001 | %s | %zu | %.2f | %s | %.1f | %.9f | %.9f (%.9f) | %s | %.4f | %s | %.4f | %.0f |\n", g,
                  label, r.dimension, r.falsification_rate,
                  r.median_simulations_to_falsify ? std::to_string(*r.median_simulations_to_falsify).c_str() : "-", mean,
                  r.best_search, r.witness.ratio, r.witness_low, r.witness.bound.c_str(), r.outer_to_nominal,
                  r.outer_quantity.c_str(), r.outer_to_enclosure, r.seconds);
      std::fflush(stdout);
    }
  }
  std::printf("\n");
}

struct Flight {
  Scenario s;
  int cell = 0;
};

// Flights of 2 s over the certified cells, every disturbance kind, on `jobs` threads.
void soundness(const std::vector<std::pair<Scenario, Certificate>>& cells, long flights, int jobs,
               const std::vector<Scenario>& witnesses, const std::vector<int>& witness_cell) {
  std::vector<Flight> plan;
  for (long i = 0; i < flights; ++i) {
    const int c = static_cast<int>(i % static_cast<long>(cells.size()));
    const int kind = static_cast<int>((i / static_cast<long>(cells.size())) % 5);
    const Scenario s = bench::soundness_flight(cells[static_cast<std::size_t>(c)].first, i, kind, (i / 2) % 2 != 0,
                                               IntegratorKind::arkode);
    plan.push_back({s, c});
  }
  for (std::size_t w = 0; w < witnesses.size(); ++w) plan.push_back({witnesses[w], witness_cell[w]});
  std::atomic<std::size_t> next{0};
  std::mutex mu;
  double worst_ratio = 0, worst_outer = 0;
  FlightRatio worst_every;
  long failed = 0;
  std::string worst_what;
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (std::size_t i = next++; i < plan.size(); i = next++) {
      const Trajectory tr = simulate(plan[i].s);
      const Certificate& cert = cells[static_cast<std::size_t>(plan[i].cell)].second;
      double r = 0;
      int rc = 0;
      for (const Sample& smp : tr.samples) {
        for (const ChannelCertificate& cc : cert.channels) {
          const std::optional<double>& b = cc.band;
          if (!b || smp.t > cc.until) continue;
          const double x = std::abs(smp.ctrl.S[cc.channel]) / *b;
          if (x > r) {
            r = x;
            rc = cc.channel;
          }
        }
      }
      const FlightRatio every = flight_ratio(cert, tr, plan[i].s);  // every bound the certificate states
      const double o = cert.T_cert > 0.0 ? outer_ratio(measure_outer_envelope(tr, plan[i].s, cert.T_cert), cert.outer) : 0.0;
      const std::lock_guard<std::mutex> lock(mu);
      if (tr.status != RunStatus::ok) ++failed;
      worst_outer = std::max(worst_outer, o);
      if (every.failed || every.ratio > worst_every.ratio) worst_every = every;
      if (r > worst_ratio) {
        worst_ratio = r;
        char b[128];
        std::snprintf(b, sizeof b, "flight %zu (cell %d, channel %s)", i, plan[i].cell, kChannelNames[rc]);
        worst_what = b;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < jobs; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  std::printf("## Soundness at scale\n\n%zu flights (%ld of 2 s on ARKODE over %zu certified cells, %zu witnesses on CVODE) "
              "in %.1f s on %d threads; %ld did not end ok.\n\nLargest max|S| / b_cert: **%.6f** (%s). Largest outer loop / its certified "
              "enclosure: %.4f. Largest ratio to any certified bound (flight_ratio): %.6f (%s)%s.\n\n",
              plan.size(), flights, cells.size(), witnesses.size(), seconds_since(t0), jobs, failed, worst_ratio,
              worst_what.c_str(), worst_outer, worst_every.ratio, worst_every.bound.c_str(),
              worst_every.failed ? ", a flight failed within a certified horizon" : "");
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 3, trials = 10, budget = 1500;
  long flights = 10000;
  bool quick = false, horizon_only = false;
  int horizon_trials = 10, horizon_budget = 300;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return i + 1 < argc ? std::atol(argv[++i]) : 0L; };
    if (a == "--repeats") repeats = static_cast<int>(next());
    else if (a == "--flights") flights = next();
    else if (a == "--trials") trials = static_cast<int>(next());
    else if (a == "--budget") budget = static_cast<int>(next());
    else if (a == "--quick") quick = true;
    else if (a == "--pumping") {  // that section alone
      pumping();
      return 0;
    }
    else if (a == "--horizon-search") horizon_only = true;
    else if (a == "--horizon-budget") horizon_budget = static_cast<int>(next());
    else if (a == "--horizon-trials") horizon_trials = static_cast<int>(next());
    else {
      std::fprintf(stderr, "usage: vtolverify_bench_certify [--repeats N] [--flights N] [--trials N] [--budget N] [--quick] [--pumping] [--horizon-search] [--horizon-budget N] [--horizon-trials N]\n");
      return 2;
    }
  }
  if (quick) {
    repeats = 1;
    flights = 200;
    trials = 2;
    budget = 200;
  }
  const int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (horizon_only) {
    horizon_search(horizon_trials, horizon_budget, jobs);
    return 0;
  }
  time_certificates(repeats);
  horizons();
  if (!quick) regions();
  pumping();
  horizon_search(quick ? 2 : horizon_trials, quick ? 40 : horizon_budget, jobs);

  std::printf("## Falsification (ARCH-COMP: %d trials x %d simulations) and tightness\n\n", trials, budget);
  std::printf("| gains | t_s [s] | channel | Euler band | witness | certified | certified / witness | verdict | "
              "falsification rate | median simulations | seconds |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<std::pair<Scenario, Certificate>> certified;
  std::vector<Scenario> witnesses;
  std::vector<int> witness_cell;
  const std::pair<const char*, double> cells[] = {{"paper84", 0.001},  {"paper84", 0.005}, {"paper84", 0.01},
                                                  {"paper84", 0.0125}, {"paper86", 0.001}, {"paper86", 0.005},
                                                  {"paper86", 0.01},   {"paper86", 0.0125}};
  for (const auto& [g, ts] : cells) {
    CertifyRunOptions o;
    o.falsifier.trials = trials;
    o.falsifier.budget = budget;
    o.falsifier.threads = jobs;
    const CertifyRun run = run_certify(cell(g, ts), o);
    bool any = false;
    for (const ChannelVerdict& v : run.channels) {
      const FalsifierResult& f = *v.falsifier;
      std::printf("| %s | %g | %s | %.4g | %.4g | %s | %s | %s | %.2f | %s | %.1f |\n", g, ts, kChannelNames[v.channel],
                  v.euler_band.value_or(0.0), f.witness_band,
                  v.certificate.band ? std::to_string(*v.certificate.band).c_str() : "undecided",
                  v.tightness ? std::to_string(*v.tightness).c_str() : "-", v.verdict.c_str(), f.falsification_rate,
                  f.median_simulations_to_falsify ? std::to_string(*f.median_simulations_to_falsify).c_str() : "-",
                  f.seconds);
      any = any || v.certificate.band.has_value();
    }
    if (any) {
      certified.push_back({run.scenario, run.certificate});
      for (const ChannelVerdict& v : run.channels) {
        if (v.certificate.band) {
          witnesses.push_back(v.falsifier->replay);
          witness_cell.push_back(static_cast<int>(certified.size() - 1));
        }
      }
    }
    std::fflush(stdout);
  }
  std::printf("\n");
  soundness(certified, flights, jobs, witnesses, witness_cell);
  return 0;
}

#include "vtolverify/studies/grid.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/studies/variants.hpp"
#include "vtolverify/sim/cvode_integrator.hpp"
#include "vtolverify/sim/simulator.hpp"

namespace vtol {

namespace {

constexpr double kSensitiveChange = 1e-6;  // m or rad, for a 1e-12 relative perturbation

// Largest |change| of a position or angle over the common samples; a run that ended at a
// different sample counts as changed beyond any threshold (reported as +1e300, flagged).
double state_change(const Trajectory& a, const Trajectory& b) {
  double worst = 0.0;
  const std::size_t n = std::min(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < n; ++k) {
    for (int i = kX; i <= kPsi; ++i) worst = std::max(worst, std::abs(a.samples[k].X[i] - b.samples[k].X[i]));
  }
  return worst;
}

double fitness_change(const std::optional<double>& a, const std::optional<double>& b) {
  if (a.has_value() != b.has_value()) return 100.0;
  return a ? std::abs(*a - *b) : 0.0;
}

RunRecord analyse_run(const Scenario& s, const RunKey& key, const Trajectory& t) {
  RunRecord r;
  r.key = key;
  r.status = t.status;
  r.message = t.message;
  r.samples = static_cast<long>(t.samples.size());
  r.metrics = compute_metrics(t);
  const DistVec d = s.disturbance.bounds();
  const Gains& G = s.controller.gains;
  std::array<std::optional<double>, kChannelCount> bands;
  for (int c = 0; c < kChannelCount; ++c) bands[c] = qsm_band(s.controller.type, G.k1[c], G.k2[c], s.sim.t_s, d[c]);
  r.qsm = analyse_qsm(t, bands);
  r.chatter = analyse_chattering(t, s.sim.t_s);
  r.wall_s = t.wall_s;
  return r;
}

void record_repeat(RunRecord& r, const Scenario& s, const Trajectory& base, const Trajectory& other, bool tight) {
  const Metrics m = compute_metrics(other);
  const RunRecord o = analyse_run(s, r.key, other);
  for (int c = 0; c < kChannelCount; ++c) {
    r.qsm_max_delta[c] = std::max(r.qsm_max_delta[c], std::abs(r.qsm[c].max_abs_after_reaching - o.qsm[c].max_abs_after_reaching));
  }
  for (int i = 0; i < kInputDim; ++i) {
    r.tv_delta[i] = std::max(r.tv_delta[i], std::abs(r.chatter[i].total_variation_per_s - o.chatter[i].total_variation_per_s));
    r.reversal_delta[i] = std::max(r.reversal_delta[i], std::abs(r.chatter[i].increment_reversal_rate - o.chatter[i].increment_reversal_rate));
  }
  for (int i = 0; i < kTrackedCount; ++i) {
    r.fitness_delta[i] = std::max(r.fitness_delta[i], fitness_change(r.metrics.fitness[i], m.fitness[i]));
  }
  r.average_delta = std::max(r.average_delta, fitness_change(r.metrics.fitness_average, m.fitness_average));
  const bool same_length = base.samples.size() == other.samples.size() && base.status == other.status;
  const double change = state_change(base, other);
  if (tight) {
    r.tight_state_change = change;
  } else {
    r.perturbed_state_change = change;
    r.sensitive = r.sensitive || change > kSensitiveChange;
  }
  if (!same_length) r.sensitive = true;
}

RunSeries make_series(const Scenario& s, const RunKey& key, const Trajectory& t) {
  RunSeries r;
  r.key = key;
  const std::size_t n = t.samples.size();
  r.stride = std::max<long>(1, static_cast<long>(n / 1000));
  auto row = [](const Sample& m) {
    return std::array<double, 21>{m.t, m.X[kX], m.X[kY], m.X[kZ], m.ref[0].pos, m.ref[1].pos, m.ref[2].pos,
                                  m.X[kPhi], m.X[kTheta], m.X[kPsi], m.ctrl.att_d[0], m.ctrl.att_d[1],
                                  m.ctrl.u_applied[kUt], m.ctrl.u_applied[kTauPhi], m.ctrl.u_applied[kTauTheta],
                                  m.ctrl.u_applied[kTauPsi], m.ctrl.S[kChZ], m.ctrl.S[kChPhi], m.ctrl.S[kChTheta],
                                  m.ctrl.S[kChPsi], 0.0};
  };
  // Bins of `stride` samples, each kept as two rows: per column the extreme that comes first
  // and the one that comes later, so that a signal alternating every sample keeps its
  // envelope (every k-th sample would alias it to a constant); t is the bin's first and last
  // sample time.
  const std::size_t bin = static_cast<std::size_t>(r.stride);
  for (std::size_t k0 = 0; k0 < n; k0 += bin) {
    const std::size_t k1 = std::min(n, k0 + bin);
    std::array<double, 21> first = row(t.samples[k0]), later = first;
    if (k1 - k0 > 1) {
      std::array<std::size_t, 21> lo{}, hi{};
      lo.fill(k0), hi.fill(k0);
      std::array<double, 21> vlo = first, vhi = first;
      for (std::size_t k = k0 + 1; k < k1; ++k) {
        const std::array<double, 21> v = row(t.samples[k]);
        for (std::size_t c = 1; c < v.size(); ++c) {
          if (v[c] < vlo[c]) vlo[c] = v[c], lo[c] = k;
          if (v[c] > vhi[c]) vhi[c] = v[c], hi[c] = k;
        }
      }
      for (std::size_t c = 1; c < first.size(); ++c) {
        first[c] = lo[c] <= hi[c] ? vlo[c] : vhi[c];
        later[c] = lo[c] <= hi[c] ? vhi[c] : vlo[c];
      }
      later[0] = t.samples[k1 - 1].t;
      r.thinned.push_back(first);
    }
    r.thinned.push_back(later);
  }
  constexpr double kWindowStart = 20.0, kWindowLength = 0.25;  // s: hover-to-cruise, after reaching
  for (const Sample& m : t.samples) {
    if (m.t >= kWindowStart && m.t < kWindowStart + kWindowLength) r.window.push_back(row(m));
  }
  const DistVec d = s.disturbance.bounds();
  for (int c = 0; c < kChannelCount; ++c) {
    r.band[c] = qsm_band(s.controller.type, s.controller.gains.k1[c], s.controller.gains.k2[c], s.sim.t_s, d[c]);
  }
  return r;
}

struct CellResult {
  std::vector<RunRecord> runs;
  std::vector<RunSeries> series;
  CellMismatch mismatch;
  std::optional<OneStepMismatch> ladder;
};

struct Interrupted {};  // a flight of the cell stopped by SIGINT/SIGTERM

// simulate(), or Interrupted when the flight was stopped by a signal.
Trajectory fly(const Scenario& s) {
  Trajectory t = simulate(s);
  if (t.status == RunStatus::interrupted) throw Interrupted{};
  return t;
}

CellResult run_cell(const Scenario& base, const RunKey& cell) {
  CellResult out;
  Trajectory traj[2];
  Scenario scen[2];
  const PlantKind plants[2] = {PlantKind::hybrid, PlantKind::euler};
  for (int p = 0; p < 2; ++p) {
    RunKey key = cell;
    key.plant = plants[p];
    scen[p] = cell_scenario(base, key);
    traj[p] = fly(scen[p]);
    RunRecord rec = analyse_run(scen[p], key, traj[p]);
    out.series.push_back(make_series(scen[p], key, traj[p]));
    if (plants[p] == PlantKind::hybrid) {
      Scenario tight = scen[p];
      tight.solver.rtol /= 100.0;
      tight.solver.atol /= 100.0;
      record_repeat(rec, tight, traj[p], fly(tight), true);
    }
    Scenario pert = scen[p];
    for (auto& ch : pert.disturbance.ch) ch.amplitude *= 1.0 + 1e-12;
    record_repeat(rec, pert, traj[p], fly(pert), false);
    for (int i = 0; i < kTrackedCount; ++i) rec.fitness_decimals[i] = surviving_decimals(rec.fitness_delta[i]);
    rec.average_decimals = surviving_decimals(rec.average_delta);
    out.runs.push_back(std::move(rec));
  }
  out.mismatch.key = cell;
  out.mismatch.closed_loop = closed_loop_mismatch(scen[0], traj[0], traj[1]);
  if (cell.controller == ControllerType::dtqsmc && cell.feedforward == Feedforward::as_printed) {
    const int stride = std::max<int>(1, static_cast<int>(traj[0].samples.size() / 200));
    out.mismatch.one_step = one_step_mismatch(scen[0], traj[0], {cell.ts}, stride);
    if (cell.gains == "paper84" && cell.ts == 0.001) {
      out.ladder = one_step_mismatch(scen[0], traj[0],
                                     {1e-4, 2.5e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 1.25e-2, 2e-2}, stride);
    }
  }
  return out;
}

}  // namespace

Scenario cell_scenario(const Scenario& base, const RunKey& k) {
  Scenario s = base;
  apply_gain_preset(s, k.gains);
  s.sim.t_s = k.ts;
  s.sim.plant = k.plant;
  s.controller.type = k.controller;
  s.controller.feedforward = k.feedforward;
  return s;
}

int surviving_decimals(double delta) {
  if (!(delta > 0.0)) return 4;
  const double p = std::floor(-std::log10(2.0 * delta));
  return static_cast<int>(std::clamp(p, 0.0, 4.0));
}

namespace {

// check-gains per gain set and t_s (with the sgn law's switching authority added), and
// the admissible t_s ranges per gain set, law and model.
void admissibility(const Scenario& base, ReportData& d) {
  for (const char* g : kGridGainSets) {
    for (double ts : kGridSampleTimes) {
      RunKey k{g, ts};
      std::vector<Condition> conds = check_gains(cell_scenario(base, k));
      // The sgn law's switching authority is a condition of the DTSMC only: add it.
      RunKey sk = k;
      sk.controller = ControllerType::dtsmc;
      for (const Condition& c : check_gains(cell_scenario(base, sk))) {
        if (c.id == "switching_authority") conds.push_back(c);
      }
      std::array<std::vector<std::string>, 2> failing;
      for (const Condition& c : conds) {
        for (LoopModel m : {LoopModel::euler, LoopModel::zoh}) {
          if (!c.pass && decides_admissibility(c, ControllerType::dtqsmc, m)) failing[m == LoopModel::zoh].push_back(c.channel + "." + c.id);
        }
      }
      d.conditions.push_back({k, conds});
      d.counted_failures.push_back(std::move(failing));
    }
    for (ControllerType c : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
      for (LoopModel m : {LoopModel::euler, LoopModel::zoh}) {
        Scenario s = cell_scenario(base, {g, kAdmissibleTsMin, PlantKind::hybrid, c});
        d.admissible.push_back(
            {g, c, m, admissible_ts(s, m, kAdmissibleTsMin, kAdmissibleTsMax, kAdmissibleTsStep, kAdmissibleTsTol)});
      }
    }
  }
}

// The admissibility figures' radii (grid.hpp: RadiusFigures).
RadiusFigures radius_figures(const Scenario& base) {
  RadiusFigures r;
  for (std::size_t g = 0; g < 2; ++g) {
    Scenario s = base;
    apply_gain_preset(s, kGridGainSets[g]);
    const Gains& G = s.controller.gains;
    for (int c = 0; c < kChannelCount; ++c) {
      r.sweeps[g][static_cast<std::size_t>(c)] = radius_sweep(G.k1[c], G.k2[c], G.lambda[c], kRadiusSweepStep, kRadiusSweepCount);
    }
  }
  Scenario s = base;
  apply_gain_preset(s, "paper84");
  r.map_lambda = s.controller.gains.lambda[kChPhi];
  r.map = radius_map(r.map_lambda, kGainMapTs, kGainMapArea);
  r.zoh_boundary = radius_boundary(r.map_lambda, kGainMapTs, LoopModel::zoh, kGainBoundaryArea);
  r.euler_boundary = radius_boundary(r.map_lambda, kGainMapTs, LoopModel::euler, kGainBoundaryArea);
  return r;
}

// The grid's cells, hybrid-keyed: smallest t_s (the longest runs) first, for load balance.
std::vector<RunKey> grid_cells() {
  std::vector<RunKey> cells;
  for (double ts : kGridSampleTimes) {
    for (const char* g : kGridGainSets) {
      for (ControllerType c : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
        for (Feedforward ff : {Feedforward::as_printed, Feedforward::consistent}) {
          cells.push_back({g, ts, PlantKind::hybrid, c, ff});
        }
      }
    }
  }
  return cells;
}

// Every cell on `jobs` threads; `finished[i]` says whether cell i completed (a cell stopped
// by SIGINT/SIGTERM is dropped whole). Rethrows the first failure to set up a flight.
std::vector<CellResult> run_cells(const Scenario& base, const std::vector<RunKey>& cells, int jobs, bool progress,
                                  std::vector<char>& finished) {
  std::vector<CellResult> results(cells.size());
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex print_mutex;
  finished.assign(cells.size(), 0);
  std::string error;
  auto worker = [&] {
    for (std::size_t i = next++; i < cells.size() && !stop_requested(); i = next++) {
      const auto t0 = std::chrono::steady_clock::now();
      try {
        results[i] = run_cell(base, cells[i]);
      } catch (const Interrupted&) {
        break;  // the cell is dropped whole; the others in flight stop at their next sample
      } catch (const std::exception& e) {  // e.g. SUNDIALS could not be set up: rethrown below
        const std::lock_guard<std::mutex> lock(print_mutex);
        if (error.empty()) error = e.what();
        next.store(cells.size());
        break;
      }
      finished[i] = 1;
      const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const std::size_t n = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(print_mutex);
        std::fprintf(stderr, "[%2zu/%zu] %s t_s=%g %s %s: 5 flights in %.1f s\n", n, cells.size(),
                     cells[i].gains.c_str(), cells[i].ts, to_string(cells[i].controller),
                     to_string(cells[i].feedforward), w);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < jobs; ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  if (!error.empty()) throw std::runtime_error(error);
  return results;
}

}  // namespace

ReportData run_report(const Scenario& base, const ReportOptions& opts) {
  const auto start = std::chrono::steady_clock::now();
  ReportData d;
  d.base = base;
  d.sundials = sundials_version();
  admissibility(base, d);
  d.radii = radius_figures(base);
  const std::vector<RunKey> cells = grid_cells();
  const unsigned hw = std::thread::hardware_concurrency();
  d.jobs = opts.jobs > 0 ? opts.jobs : static_cast<int>(hw ? hw : 1);
  std::vector<char> finished;
  std::vector<CellResult> results = run_cells(base, cells, d.jobs, opts.progress, finished);
  d.cells_planned = cells.size();
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (!finished[i]) {
      d.not_run.push_back(cells[i]);
      continue;
    }
    CellResult& r = results[i];
    for (RunRecord& rec : r.runs) d.runs.push_back(std::move(rec));
    for (RunSeries& ser : r.series) d.series.push_back(std::move(ser));
    d.mismatch.push_back(std::move(r.mismatch));
    if (r.ladder) d.ladder = std::move(*r.ladder);
  }
  if (d.complete() && !stop_requested()) d.robustness = run_robustness(base, opts.robustness, d.jobs, opts.progress);
  if (d.complete() && !stop_requested()) {
    d.certificates = run_certificates(base, opts.certificates, d.jobs, opts.progress);
  }
  if (d.complete() && !stop_requested()) d.repair = run_repair(base, opts.repair, d.jobs, opts.progress);
  if (!d.complete()) d.interrupted_by = stop_signal();
  d.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (opts.variants && d.complete()) d.variants = run_variants(base, opts);
  return d;
}

}  // namespace vtol

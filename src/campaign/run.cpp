// One run of a campaign: its scenario (the cell's axis values and the run's seed), its
// flight, its analyses and its CVODE reference, recorded as a row.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <exception>
#include <map>
#include <optional>
#include <tuple>
#include <new>
#include <string>
#include <vector>

#include "campaign/internal.hpp"
#include "analysis/lanes/lanes.hpp"
#include "vtolverify/model/settings.hpp"
#include "vtolverify/analysis/measures/chattering.hpp"
#include "vtolverify/analysis/measures/metrics.hpp"
#include "vtolverify/analysis/measures/qsm.hpp"
#include "vtolverify/campaign/run.hpp"
#include "vtolverify/model/rng.hpp"
#include "vtolverify/sim/simulator.hpp"

namespace vtol {

using detail::disturbance_models;

namespace {

// The disturbance axis value `spec`: each channel's model, with the campaign's bound d
// (and bandwidth, for the random model).
void apply_disturbance(const Campaign& c, const std::string& spec, const CounterRng& rng, Scenario& s) {
  const auto models = disturbance_models(spec);
  const Disturbance paper = Disturbance::paper();
  for (int ch = 0; ch < kChannelCount; ++ch) {
    ChannelDisturbance& d = s.disturbance.ch[ch];
    const double bound = c.bound[ch];
    d = ChannelDisturbance{};
    if (models[ch] == "paper") {
      d.kind = paper.ch[ch].kind;
      d.amplitude = bound;
      d.omega = paper.ch[ch].omega;
    } else if (models[ch] == "random") {
      d.kind = DistKind::random;
      d.amplitude = bound;
      d.omega = c.bandwidth;
    } else if (models[ch] == "worst") {
      d.kind = DistKind::worst;
      d.amplitude = bound;
    } else if (models[ch] == "constant") {
      // A constant offset of +d or -d, the sign drawn per run and channel.
      d.kind = DistKind::constant;
      const bool negative = rng.uniform(Stream::disturbance, 10000 + static_cast<std::uint64_t>(ch)) < 0.5;
      d.amplitude = negative ? -bound : bound;
    } else {
      d.kind = DistKind::none;
    }
  }
}

// Model mismatch p > 0: the true m, I_x, I_y, I_z are the nominal ones times (1 + e_i);
// the controller keeps the nominal model.
void apply_mismatch(const Campaign& c, double p, long sample, const CounterRng& rng, Scenario& s) {
  const PlantParams nominal = c.base.plant;
  s.controller_model = c.base.model();
  double* params[4] = {&s.plant.m, &s.plant.I_x, &s.plant.I_y, &s.plant.I_z};
  const double nominal_values[4] = {nominal.m, nominal.I_x, nominal.I_y, nominal.I_z};
  for (int i = 0; i < 4; ++i) {
    const double e = c.mismatch_mode == MismatchMode::corners
                         ? ((sample % 16) >> i & 1 ? p : -p)
                         : p * (2.0 * rng.uniform(Stream::mismatch, static_cast<std::uint64_t>(i)) - 1.0);
    *params[i] = nominal_values[i] * (1.0 + e);
  }
}

// The physical axes: the true m, I_x, I_y, I_z times `plant` (on top of any mismatch),
// the controller's model pinned at the nominal one when a factor is not 1; every channel's
// amplitude (so its bound d) times `bound`.
void apply_physical_scales(const Campaign& c, const std::array<double, 4>& plant, double bound, Scenario& s) {
  double* params[4] = {&s.plant.m, &s.plant.I_x, &s.plant.I_y, &s.plant.I_z};
  for (int i = 0; i < 4; ++i) {
    if (plant[i] == 1.0) continue;
    s.controller_model = c.base.model();
    *params[i] *= plant[i];
  }
  if (bound != 1.0) {
    for (ChannelDisturbance& d : s.disturbance.ch) d.amplitude *= bound;
  }
}

}  // namespace

Scenario run_scenario(const Campaign& c, long run) {
  const long cell = run / c.samples, sample = run % c.samples;
  const auto ix = c.coords(cell);
  auto num = [&](int a) { return c.axes[a].values[ix[a]]; };
  auto label = [&](int a) -> const std::string& { return c.axes[a].labels[ix[a]]; };

  Scenario s = c.base;
  s.seed = run_seed(c.seed, static_cast<std::uint64_t>(run));
  s.sim.integrator = c.integrator;
  for (int a = 0; a < kCampaignAxisCount; ++a) {  // the axes that set a scenario key (description.hpp)
    if (!*kCampaignAxisKeys[a]) continue;
    const Setting& key = *find_setting(kCampaignAxisKeys[a]);
    if (key.type == SettingType::choice) key.set_text(s, label(a));
    else key.number(s) = num(a);
  }
  if (label(1) != "scenario") apply_gain_preset(s, label(1));
  s.controller.gains = s.controller.gains.scaled(num(2));

  const CounterRng rng(s.seed);
  if (label(6) != "scenario") apply_disturbance(c, label(6), rng, s);
  const double p = num(7);
  if (p > 0.0) apply_mismatch(c, p, sample, rng, s);
  for (int g = 0; g < 4; ++g) s.sensor.noise_std[g] = c.sensor.noise_std[g] * num(11);
  s.sensor.quantum = c.sensor.quantum;
  apply_physical_scales(c, {num(kAxisMScale), num(kAxisMScale + 1), num(kAxisMScale + 2), num(kAxisMScale + 3)},
                        num(kAxisBoundScale), s);
  return s;
}

namespace {

// SuccessCriteria: the run completed, its largest position error is within bounds, every
// channel held its band if that is required, and no torque chatters beyond the limit.
bool succeeded(const Campaign& c, const RunRow& r) {
  return r.status == "ok" && r.max_position_error_m <= c.success.max_position_error &&
         (!c.success.require_band || r.band_holds) &&
         r.torque_nyquist_share <= c.success.max_torque_nyquist_share;
}

// The identity of run `run`: indices and axis values, every result empty.
RunRow row_identity(const Campaign& c, long run) {
  RunRow r;
  r.run = run;
  r.cell = run / c.samples;
  r.sample = run % c.samples;
  const auto ix = c.coords(r.cell);
  for (int a = 0; a < kCampaignAxisCount; ++a) r.axis[a] = c.axes[a].labels[ix[a]];
  r.seed = run_seed(c.seed, static_cast<std::uint64_t>(run));
  return r;
}

// The flight, and its status and failure time in the row.
Trajectory fly(const Scenario& s, RunRow& r) {
  Trajectory t;
  try {
    t = simulate(s);
    r.status = to_string(t.status);
    r.fail_time_s = t.status == RunStatus::ok ? 0.0 : t.fail_time;
  } catch (const std::bad_alloc&) {
    throw;  // recorded as out_of_memory by execute_run
  } catch (const std::exception& e) {  // e.g. a solver that rejects its settings
    r.status = "solver_failure";
  }
  return t;
}

// The analyses of a flight with logged samples: fitness and tracking errors, each channel's
// QSM band, and the inputs' chattering and saturation.
void analyse(const Trajectory& t, const Scenario& s, RunRow& r) {
  const Metrics m = compute_metrics(t);
  const int order[6] = {kTrPhi, kTrTheta, kTrX, kTrY, kTrZ, -1};
  for (int i = 0; i < 5; ++i) r.fitness[i] = m.fitness[order[i]];
  r.fitness[5] = m.fitness_average;
  for (int i = 0; i < kTrackedCount; ++i) r.max_abs_error[i] = m.max_abs_error[i];
  r.max_position_error_m = std::max({m.max_abs_error[kTrX], m.max_abs_error[kTrY], m.max_abs_error[kTrZ]});
  const DistVec d = s.disturbance.bounds();
  r.band_holds = true;
  for (int ch = 0; ch < kChannelCount; ++ch) {
    r.band[ch] = qsm_band(s.controller.type, s.controller.gains.k1[ch], s.controller.gains.k2[ch], s.sim.t_s, d[ch]);
  }
  const std::array<QsmResult, kChannelCount> qsm = analyse_qsm(t, r.band);
  for (int ch = 0; ch < kChannelCount; ++ch) {
    const QsmResult& q = qsm[ch];
    r.max_abs_S[ch] = q.max_abs_after_reaching;
    r.inside_fraction[ch] = q.inside_fraction;
    r.band_holds = r.band_holds && q.verdict == "holds";
  }
  if (t.samples.size() >= 2) {
    const auto ch = analyse_chattering(t, s.sim.t_s);
    for (int i = 0; i < kInputDim; ++i) {
      r.saturation_fraction = std::max(r.saturation_fraction, ch[i].saturation_fraction);
      if (i == kUt) continue;
      r.torque_nyquist_share = std::max(r.torque_nyquist_share, ch[i].nyquist_power_share);
      r.torque_variation = std::max(r.torque_variation, ch[i].total_variation_per_s);
    }
  }
}

// The same flight with CVODE: its status, and its largest position difference (m) to the
// flight as flown, which `diff` measures on the CVODE trajectory.
template <class Diff>
void reference_run(const Scenario& s, RunRow& r, Diff diff) {
  Scenario ref = s;
  ref.sim.integrator = IntegratorKind::cvode;
  try {
    const Trajectory tr = simulate(ref);
    r.reference_status = to_string(tr.status);
    r.reference_diff_m = diff(tr);
  } catch (const std::exception&) {
    r.reference_status = "solver_failure";
  }
}

RunRow execute_run_unguarded(const Campaign& c, long run) {
  const auto wall0 = std::chrono::steady_clock::now();
  RunRow r = row_identity(c, run);
  const Scenario s = run_scenario(c, run);
  r.seed = s.seed;
  const bool hybrid = s.sim.plant == PlantKind::hybrid;
  r.integrator = hybrid ? to_string(s.sim.integrator) : "none (euler)";

  const Trajectory t = fly(s, r);
  r.samples_planned = s.sample_count();
  if (t.status == RunStatus::interrupted) return r;  // not a result: no analyses, no reference
  r.samples_logged = static_cast<long>(t.samples.size());
  r.dropped = t.dropped;
  r.rhs_evals = t.solver.rhs_evals;
  r.steps = t.solver.steps;
  if (!t.samples.empty()) analyse(t, s, r);
  if (r.status != "ok") r.band_holds = false;
  r.success = succeeded(c, r);

  // The CVODE reference for the first run of each hybrid cell.
  if (r.sample == 0 && c.reference_check && hybrid && s.sim.integrator != IntegratorKind::cvode) {
    reference_run(s, r, [&](const Trajectory& tr) { return max_position_difference(tr, t); });
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

}  // namespace

namespace {

RunRow execute_run_scalar(const Campaign& c, long run) {
  // Whatever goes wrong in one run is that run's recorded failure, never the campaign's:
  // out_of_memory, or error (an exception from the analyses; a bug, reported in the row).
  try {
    return execute_run_unguarded(c, run);
  } catch (const std::bad_alloc&) {
    RunRow r = row_identity(c, run);
    r.status = "out_of_memory";
    r.samples_planned = run_scenario(c, run).sample_count();
    return r;
  } catch (const std::exception&) {
    RunRow r = row_identity(c, run);
    r.status = "error";
    r.samples_planned = run_scenario(c, run).sample_count();
    return r;
  }
}

}  // namespace

namespace {

// The row fields of a lane flight's outcome and analyses (as fly and analyse above).
void lane_row(const Campaign& c, const Scenario& s, const detail::LaneResult& res, RunRow& r) {
  const LaneOutcome& o = res.outcome;
  r.status = to_string(o.status);
  r.fail_time_s = o.status == RunStatus::ok ? 0.0 : o.fail_time;
  r.samples_planned = s.sample_count();
  r.samples_logged = o.samples_logged;
  r.dropped = o.dropped;
  r.rhs_evals = o.rhs_evals;
  r.steps = o.steps;
  const FlightStats& f = res.stats;
  if (o.samples_logged > 0) {
    const int order[5] = {kTrPhi, kTrTheta, kTrX, kTrY, kTrZ};
    for (int i = 0; i < 5; ++i) r.fitness[i] = f.fitness[order[i]];
    r.fitness[5] = f.fitness_average;
    for (int i = 0; i < kTrackedCount; ++i) r.max_abs_error[i] = f.max_abs_error[i];
    r.max_position_error_m = std::max({f.max_abs_error[kTrX], f.max_abs_error[kTrY], f.max_abs_error[kTrZ]});
    r.band_holds = true;
    for (int ch = 0; ch < kChannelCount; ++ch) {
      r.max_abs_S[ch] = f.qsm[ch].max_abs_after_reaching;
      r.inside_fraction[ch] = f.qsm[ch].inside_fraction;
      r.band_holds = r.band_holds && f.qsm[ch].verdict == QsmVerdict::holds;
    }
    if (o.samples_logged >= 2) {
      for (int i = 0; i < kInputDim; ++i) {
        r.saturation_fraction = std::max(r.saturation_fraction, f.input[i].saturation_fraction);
        if (i == kUt) continue;
        r.torque_nyquist_share = std::max(r.torque_nyquist_share, f.input[i].nyquist_power_share);
        r.torque_variation = std::max(r.torque_variation, f.input[i].total_variation_per_s);
      }
    }
  }
  if (r.status != "ok") r.band_holds = false;
  r.success = succeeded(c, r);
}

// Largest |x, y, z difference| (m) of a CVODE trajectory to the positions a lane flight
// recorded (3 per logged sample), over the samples both have.
double position_difference(const Trajectory& tr, const std::vector<double>& pos, long logged) {
  double worst = 0.0;
  const long n = std::min<long>(logged, static_cast<long>(tr.samples.size()));
  for (long k = 0; k < n; ++k) {
    for (int a = 0; a < 3; ++a) worst = std::max(worst, std::abs(tr.samples[k].X[a] - pos[3 * k + a]));
  }
  return worst;
}

// qsm_band, remembered per thread: it iterates to a fixed point (milliseconds), and a
// cell's runs share their gains, t_s and bounds.
std::optional<double> cached_band(ControllerType type, double k1, double k2, double t_s, double d) {
  using Key = std::tuple<int, double, double, double, double>;
  thread_local std::map<Key, std::optional<double>> cache;
  const Key key{static_cast<int>(type), k1, k2, t_s, d};
  if (const auto it = cache.find(key); it != cache.end()) return it->second;
  if (cache.size() > 4096) cache.clear();
  return cache[key] = qsm_band(type, k1, k2, t_s, d);
}

struct LaneCase {
  std::size_t index = 0;  // into the rows
  Scenario s;
  LaneRun run;
  std::vector<double> positions;  // for the CVODE check
};

// Flies `cases` (one plant kind) in vectors of the campaign's width, in order, and fills
// their rows.
void fly_lane_cases(const Campaign& c, std::vector<LaneCase>& cases, std::vector<RunRow>& rows) {
  const int width = c.lanes > 0 ? c.lanes : detail::widest_lanes();
  const detail::LaneBatchFn fly_batch = detail::lane_batch(width);
  for (std::size_t first = 0; first < cases.size();) {
    const std::size_t n = std::min(static_cast<std::size_t>(width), cases.size() - first);
    const auto wall0 = std::chrono::steady_clock::now();
    std::vector<detail::LaneJob> jobs(n);
    std::vector<detail::LaneResult> res(n);
    for (std::size_t i = 0; i < n; ++i) {
      LaneCase& lc = cases[first + i];
      RunRow& r = rows[lc.index];
      jobs[i].run = &lc.run;
      jobs[i].setup.t_s = lc.s.sim.t_s;
      const DistVec d = lc.s.disturbance.bounds();
      for (int ch = 0; ch < kChannelCount; ++ch) {
        r.band[ch] = cached_band(lc.s.controller.type, lc.s.controller.gains.k1[ch], lc.s.controller.gains.k2[ch],
                                 lc.s.sim.t_s, d[ch]);
        jobs[i].setup.band[ch] = r.band[ch];
      }
      if (r.sample == 0 && c.reference_check && lc.run.hybrid) {
        lc.positions.assign(3 * static_cast<std::size_t>(lc.run.N), 0.0);
        jobs[i].positions = lc.positions.data();
      }
    }
    fly_batch(jobs.data(), n, res.data());
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    for (std::size_t i = 0; i < n; ++i) {
      LaneCase& lc = cases[first + i];
      RunRow& r = rows[lc.index];
      lane_row(c, lc.s, res[i], r);
      if (res[i].outcome.status != RunStatus::interrupted && jobs[i].positions) {
        const long logged = res[i].outcome.samples_logged;
        reference_run(lc.s, r, [&](const Trajectory& tr) { return position_difference(tr, lc.positions, logged); });
      }
      r.wall_s = wall / static_cast<double>(n);
    }
    first += n;
  }
}

}  // namespace

bool flies_in_lanes(const Scenario& s) {
  return s.sim.plant == PlantKind::euler || s.sim.integrator == IntegratorKind::rk4;
}

std::vector<RunRow> execute_runs(const Campaign& c, const std::vector<long>& runs) {
  std::vector<RunRow> rows(runs.size());
  std::vector<LaneCase> hybrid, euler;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    Scenario s = run_scenario(c, runs[i]);
    if (!flies_in_lanes(s)) {
      rows[i] = execute_run_scalar(c, runs[i]);
      continue;
    }
    rows[i] = row_identity(c, runs[i]);
    rows[i].seed = s.seed;
    const bool is_hybrid = s.sim.plant == PlantKind::hybrid;
    rows[i].integrator = is_hybrid ? to_string(s.sim.integrator) : "none (euler)";
    LaneCase lc;
    lc.index = i;
    lc.run = make_lane_run(s);
    lc.s = std::move(s);
    (is_hybrid ? hybrid : euler).push_back(std::move(lc));
  }
  for (std::vector<LaneCase>* cases : {&hybrid, &euler}) {
    try {
      fly_lane_cases(c, *cases, rows);
    } catch (const detail::LaneWidthError& e) {
      throw CampaignError(e.what());  // a width this CPU does not run: the campaign's error
    } catch (const std::bad_alloc&) {
      for (const LaneCase& lc : *cases) rows[lc.index].status = "out_of_memory";
    } catch (const std::exception&) {
      for (const LaneCase& lc : *cases) rows[lc.index].status = "error";
    }
  }
  return rows;
}

RunRow execute_run(const Campaign& c, long run) { return execute_runs(c, {run}).front(); }

}  // namespace vtol

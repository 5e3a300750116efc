// Aggregation: the Wilson interval of a success rate, percentiles, and each cell's
// statistics over its recorded runs (with a sequential rule, those before its decision).
#include <algorithm>
#include <cmath>
#include <tuple>
#include <vector>

#include "vtolverify/analysis/linear/admissibility.hpp"
#include "vtolverify/campaign/aggregate.hpp"
#include "vtolverify/campaign/run.hpp"
#include "vtolverify/campaign/statistics.hpp"

namespace vtol {

std::pair<double, double> wilson_interval(long k, long n) {
  if (n <= 0) return {0.0, 1.0};
  const double z = 1.959963984540054;
  const double nn = static_cast<double>(n), p = static_cast<double>(k) / nn;
  const double denom = 1.0 + z * z / nn;
  const double centre = (p + z * z / (2.0 * nn)) / denom;
  const double half = z * std::sqrt(p * (1.0 - p) / nn + z * z / (4.0 * nn * nn)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

namespace {

// Linear-interpolation percentile (the "type 7" estimator) of finite values; nullopt if none.
std::optional<double> percentile(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
}

// What a cell's percentiles, rates and worst run are computed from.
struct CellTally {
  std::vector<double> fit, err, ratio, nyq;
  long holds = 0;
  const RunRow* worst = nullptr;
};

// Goes through a cell's runs: the counts and the largest reference difference into `st`,
// the values of the statistics into the tally.
CellTally tally(const std::vector<const RunRow*>& rs, CellStats& st) {
  CellTally x;
  for (const RunRow* r : rs) {
    const bool ok = r->status == "ok";
    st.completed += ok;
    st.successes += r->success;
    x.holds += r->band_holds;
    if (r->fitness[5]) x.fit.push_back(*r->fitness[5]);
    if (ok) x.err.push_back(r->max_position_error_m);
    double worst_ratio = 0.0;
    bool have_ratio = false;
    for (int ch = 0; ch < kChannelCount; ++ch) {
      if (r->band[ch] && *r->band[ch] > 0) {
        worst_ratio = std::max(worst_ratio, r->max_abs_S[ch] / *r->band[ch]);
        have_ratio = true;
      }
    }
    if (have_ratio && ok) x.ratio.push_back(worst_ratio);
    if (ok) x.nyq.push_back(r->torque_nyquist_share);
    if (r->reference_diff_m) st.reference_diff_max_m = std::max(st.reference_diff_max_m.value_or(0.0), *r->reference_diff_m);
    // Worst: a failed run before any completed one, then the largest position error.
    auto badness = [](const RunRow* w) { return std::make_pair(w->status != "ok", w->max_position_error_m); };
    if (!x.worst || badness(r) > badness(x.worst)) x.worst = r;
  }
  return x;
}

// The rates (with the Wilson interval), the percentiles and the worst run of a cell.
void summarise(const CellTally& x, CellStats& st) {
  if (st.runs > 0) {
    st.success_rate = static_cast<double>(st.successes) / static_cast<double>(st.runs);
    st.band_hold_rate = static_cast<double>(x.holds) / static_cast<double>(st.runs);
    std::tie(st.success_lo, st.success_hi) = wilson_interval(st.successes, st.runs);
  }
  st.fitness_p05 = percentile(x.fit, 0.05);
  st.fitness_p50 = percentile(x.fit, 0.50);
  st.fitness_p95 = percentile(x.fit, 0.95);
  st.error_p50 = percentile(x.err, 0.50);
  st.error_p95 = percentile(x.err, 0.95);
  st.error_max = percentile(x.err, 1.0);
  st.s_over_band_p50 = percentile(x.ratio, 0.5);
  st.nyquist_share_p50 = percentile(x.nyq, 0.5);
  if (x.worst) {
    st.worst_run = x.worst->run;
    st.worst_seed = x.worst->seed;
    st.worst_status = x.worst->status;
  }
}

// Why a cell's loop has no fixed one-sample map ("" if it has one): jittered sampling
// instants and dropped samples switch the loop at random from sample to sample.
std::string radius_not_applicable(const Scenario& s) {
  if (s.timing.jitter > 0.0) return "not applicable: jitter makes the sampling instants random";
  if (s.timing.drop_probability > 0.0) return "not applicable: dropped samples switch the loop at random";
  return "";
}

// Admissibility of the cell's gains for the nominal plant (the one the controller
// believes), not for one run's randomly perturbed plant; the ZOH radius of the loop the
// cell flies (delay, velocity error), or why there is none.
void check_cell_gains(const Campaign& c, long cell, CellStats& st) {
  Scenario nominal = run_scenario(c, cell * c.samples);
  nominal.plant = nominal.model();
  const std::vector<Condition> conds = check_gains(nominal);
  // The conditions check-gains counts for its exit status (analysis/linear/admissibility.hpp): the
  // proof's k_z1 (errata E10), the flown law's (E24), on the ZOH model, the ZOH cascade too.
  st.gains_admissible = true;
  for (const Condition& cd : conds) {
    if (!counted_by_check_gains(cd, nominal.controller.type)) continue;
    st.gains_admissible = st.gains_admissible && cd.pass;
    if (cd.id == "zoh_spectral_radius" && !std::isfinite(cd.value)) st.gains_admissible = false;
  }
  st.zoh_radius_status = radius_not_applicable(nominal);
  if (!st.zoh_radius_status.empty()) return;
  const Gains& G = nominal.controller.gains;
  const bool bd = nominal.controller.velocity_error == VelocityError::backward_difference;
  double radius = 0.0;
  for (int ch = 0; ch < kChannelCount; ++ch) {
    const double r = spectral_radius(
        zoh_closed_loop_flown(G.k1[ch], G.k2[ch], G.lambda[ch], nominal.sim.t_s, nominal.timing.delay, bd,
                              nominal.controller.design_model));
    if (!std::isfinite(r)) {
      st.zoh_radius_status = "not applicable: the radius is not finite";
      return;
    }
    radius = std::max(radius, r);
  }
  st.zoh_radius_max = radius;
}

// The runs a cell's statistics count, with its verdict against the target: with a
// sequential rule the samples 0 .. N-1 before its decision (or before the first sample not
// recorded), whichever threads ran further; otherwise every recorded run.
std::vector<const RunRow*> runs_used(const TargetTest& t, const std::vector<const RunRow*>& rs, CellStats& st) {
  const long recorded = static_cast<long>(rs.size());
  if (!t.active || t.rule == SequentialRule::off) {
    st.settled = recorded == t.samples;
    long failures = 0;
    for (const RunRow* r : rs) failures += !r->success;
    if (t.active) st.target = bound_verdict(t.target, failures, recorded, t.alpha);
    return rs;
  }
  CellSequence seq(t.samples);
  for (const RunRow* r : rs) seq.record(r->sample, !r->success);
  const bool decided = cell_decided(t, seq);
  st.target = sequence_verdict(t, seq);
  st.settled = decided || seq.prefix == t.samples;
  if (decided) st.runs_saved = t.samples - seq.prefix;
  std::vector<const RunRow*> used;
  for (const RunRow* r : rs) {
    if (r->sample < seq.prefix) used.push_back(r);
  }
  st.runs_ignored = recorded - static_cast<long>(used.size());
  return used;
}

}  // namespace

std::vector<CellStats> aggregate(const Campaign& c, const std::vector<RunRow>& rows) {
  std::vector<std::vector<const RunRow*>> by_cell(static_cast<std::size_t>(c.cell_count()));
  for (const RunRow& r : rows) {
    if (r.cell >= 0 && r.cell < c.cell_count()) by_cell[static_cast<std::size_t>(r.cell)].push_back(&r);
  }
  const TargetTest test = target_test(c.success, c.samples);
  std::vector<CellStats> out;
  for (long cell = 0; cell < c.cell_count(); ++cell) {
    CellStats st;
    st.cell = cell;
    const auto ix = c.coords(cell);
    for (int a = 0; a < kCampaignAxisCount; ++a) st.axis[a] = c.axes[a].labels[ix[a]];
    const std::vector<const RunRow*> rs = runs_used(test, by_cell[static_cast<std::size_t>(cell)], st);
    st.runs = static_cast<long>(rs.size());
    summarise(tally(rs, st), st);
    if (st.runs > 0) std::tie(st.success_cp_lo, st.success_cp_hi) = clopper_pearson_interval(st.successes, st.runs, c.success.confidence);
    check_cell_gains(c, cell, st);
    out.push_back(std::move(st));
  }
  return out;
}

}  // namespace vtol

#include "vtolverify/studies/robustness.hpp"

#include "analysis/lanes/lanes.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "vtolverify/output/format.hpp"
#include "studies/parallel.hpp"
#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/studies/grid.hpp"
#include "vtolverify/sim/simulator.hpp"

namespace vtol {

const char* to_string(EdgeOutcome o) {
  switch (o) {
    case EdgeOutcome::bracketed: return "bracketed";
    case EdgeOutcome::all_survive: return "all_survive";
    case EdgeOutcome::all_fail: return "all_fail";
  }
  return "?";
}

EdgeBisection::EdgeBisection(double good, double bad, double resolution) {
  if (!(good > 0.0) || !(bad > 0.0) || !std::isfinite(good) || !std::isfinite(bad) || good == bad) {
    throw std::invalid_argument("find_edge: the bracket's ends must be distinct, finite and > 0, got " +
                                fmt(good, "%g") + " and " + fmt(bad, "%g"));
  }
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    throw std::invalid_argument("find_edge: the resolution must be finite and > 0, got " + fmt(resolution, "%g"));
  }
  constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  e_.good = good, e_.bad = bad, e_.resolution = resolution, e_.survived = kUnset, e_.failed = kUnset;
  v_ = good;  // both ends first
}

std::optional<double> EdgeBisection::next() const {
  if (step_ == Step::done) return std::nullopt;
  return v_;
}

void EdgeBisection::halve_or_check() {
  const double m = std::sqrt(g_ * b_);  // the midpoint on a log scale
  if (std::max(g_, b_) / std::min(g_, b_) > 1.0 + e_.resolution && m != g_ && m != b_) {  // a double between them
    step_ = Step::halve, v_ = m;
    return;
  }
  e_.outcome = EdgeOutcome::bracketed, e_.survived = g_, e_.failed = b_, e_.failed_status = b_status_;
  step_ = Step::check, v_ = e_.good + 0.25 * (g_ - e_.good);
}

void EdgeBisection::record(const Probe& p) {
  if (step_ == Step::done) throw std::logic_error("EdgeBisection::record: the search is over");
  ++e_.flights;
  switch (step_) {
    case Step::good:
      if (!p.survived) {
        e_.outcome = EdgeOutcome::all_fail, e_.failed = e_.good, e_.failed_status = p.status, step_ = Step::done;
      } else {
        step_ = Step::bad, v_ = e_.bad;
      }
      return;
    case Step::bad:
      if (p.survived) {
        e_.outcome = EdgeOutcome::all_survive, e_.survived = e_.bad, step_ = Step::done;
        return;
      }
      g_ = e_.good, b_ = e_.bad, b_status_ = p.status;
      halve_or_check();
      return;
    case Step::halve:
      if (p.survived) {
        g_ = v_;
      } else {
        b_ = v_, b_status_ = p.status;
      }
      halve_or_check();
      return;
    case Step::check: {
      e_.checks.push_back({v_, p});
      e_.monotone = e_.monotone && p.survived;
      const double f[] = {0.25, 0.5, 0.75};  // of the way from the good end to the survived edge
      if (e_.checks.size() == std::size(f)) {
        step_ = Step::done;
      } else {
        v_ = e_.good + f[e_.checks.size()] * (g_ - e_.good);
      }
      return;
    }
    case Step::done: return;
  }
}

EdgeSearch find_edge(const std::function<Probe(double)>& survives, double good, double bad, double resolution) {
  EdgeBisection b(good, bad, resolution);
  while (const std::optional<double> v = b.next()) b.record(survives(*v));
  return b.result();
}

const RobustQuantityInfo& info(RobustQuantity q) {
  // Brackets: offsets from 1 mm (or 1 mrad, 1 mm/s) to 1 unit, three decades (12 flights at
  // 10 %); the x move from the mission's own duration down to move_bad_s.
  static const RobustQuantityInfo kInfo[] = {
      {"x", "m", "initial offset in x", kX, 1e-3, 1.0},
      {"x_dot", "m/s", "initial velocity in x", kXDot, 1e-3, 1.0},
      {"theta", "rad", "initial pitch theta", kTheta, 1e-3, 1.0},
      {"y", "m", "initial offset in y", kY, 1e-3, 1.0},
      {"y_dot", "m/s", "initial velocity in y", kYDot, 1e-3, 1.0},
      {"phi", "rad", "initial roll phi", kPhi, 1e-3, 1.0},
      {"x_move", "s", "duration of the x move", -1, 0.0, 0.0},
  };
  return kInfo[static_cast<int>(q)];
}

double small_disturbance(RobustQuantity q) {
  switch (q) {
    case RobustQuantity::x:
    case RobustQuantity::y: return 0.1;  // m
    case RobustQuantity::x_dot:
    case RobustQuantity::y_dot: return 0.1;  // m/s
    case RobustQuantity::theta:
    case RobustQuantity::phi: return 0.05;  // rad
    case RobustQuantity::x_move: return 0.0;
  }
  return 0.0;
}

namespace {

// The largest position error |x - x_d|, |y - y_d|, |z - z_d| (m) of the samples shown, with
// its axis; a NaN error counts as the worst and stays it.
struct WorstError {
  int axis = 0;
  double e = -1.0;  // m
  void add(const double* x, const std::array<AxisSample, 3>& ref) {  // x: x, y, z (m)
    for (int a = 0; a < 3; ++a) {
      const double d = std::abs(x[a] - ref[a].pos);
      if (std::isnan(e)) return;
      if (!(d <= e)) e = d, axis = a;
    }
  }
};
static_assert(kX == 0 && kY == 1 && kZ == 2, "the positions lead the state");

Probe failed_flight(RunStatus status, double fail_time) {
  return {false, std::string(to_string(status)) + " at " + fmt(fail_time, "%.3g") + " s"};
}

// x-move flights: the last window's largest error against the tolerance (header).
Probe verdict(const WorstError& w, const RobustnessOptions& o) {
  if (!(w.e < o.tolerance_m)) {
    return {false, std::string("off the reference: |e_") + kAxisNames[w.axis] + "| = " + fmt(w.e, "%.3g") +
                       " m in the last " + fmt(o.window_s, "%g") + " s"};
  }
  return {true, "ok"};
}

// Offset flights: the second half's largest error against growth_limit times the first's (header).
Probe growth_verdict(const WorstError& first, const WorstError& last, const RobustnessOptions& o) {
  Probe p{true, "ok", first.e, last.e};
  if (!(last.e <= o.growth_limit * first.e)) {
    p.survived = false;
    p.status = std::string("diverging: |e_") + kAxisNames[last.axis] + "| = " + fmt(last.e, "%.3g") +
               " m in the second half against " + fmt(first.e, "%.3g") + " m in the first";
  }
  return p;
}

// The flight's samples (instant t, positions x of x, y, z, reference ref) split at t_N / 2
// for offset flights, or the last window for x moves; then the verdict.
template <class Each>
Probe judge(double t_N, const RobustnessOptions& o, RobustQuantity q, Each each) {
  WorstError first, last;
  const bool offset = q != RobustQuantity::x_move;
  each([&](double t, const double* x, const std::array<AxisSample, 3>& ref) {
    if (offset) {
      (t > t_N / 2.0 ? last : first).add(x, ref);
    } else if (t >= t_N - o.window_s) {
      last.add(x, ref);
    }
  });
  return offset ? growth_verdict(first, last, o) : verdict(last, o);
}

}  // namespace

Probe judge_flight(const Scenario& s, const Trajectory& t, const RobustnessOptions& o, RobustQuantity q) {
  if (t.status != RunStatus::ok) return failed_flight(t.status, t.fail_time);
  const double t_N = static_cast<double>(t.planned) * s.sim.t_s;  // s: the instant of final_state
  return judge(t_N, o, q, [&](const auto& add) {
    for (const Sample& m : t.samples) add(m.t, m.X.data() + kX, m.ref);
    add(t_N, t.final_state.data() + kX, s.mission.at(t_N));
  });
}

double x_move_duration(const Scenario& s) {
  const std::vector<Segment>& segs = s.mission.axes[0].segments;
  return segs.empty() ? 0.0 : segs.front().t_end - segs.front().t_start;
}

Scenario robust_scenario(const Scenario& cell, RobustQuantity q, double v, const RobustnessOptions& o) {
  Scenario s = cell;
  const RobustQuantityInfo& qi = info(q);
  if (qi.state >= 0) {
    s.initial_state[qi.state] += v;
    s.sim.T = o.flight_s;
    return s;
  }
  std::vector<Segment>& segs = s.mission.axes[0].segments;
  const double D0 = x_move_duration(s);
  if (!(D0 > 0.0)) throw std::invalid_argument("robust_scenario: the mission's x axis has no move to scale");
  const double t0 = segs.front().t_start, f = v / D0;  // time scale about t0
  for (Segment& g : segs) {
    g.t_start = t0 + (g.t_start - t0) * f;
    g.t_end = t0 + (g.t_end - t0) * f;
  }
  s.sim.T = segs.back().t_end + o.settle_s;
  return s;
}

namespace {

struct Stopped {};  // a flight of the search was stopped by SIGINT/SIGTERM

struct Plan {
  Scenario cell;
  RobustEdge edge;  // key only, filled by the search
  double good = 0.0, bad = 0.0;
  std::optional<EdgeBisection> lanes;  // the search flown in lanes
};

// The probe of quantity q at value v, with the hybrid plant flown by `integrator`.
Scenario probe_scenario(const Plan& p, const RobustnessOptions& o, IntegratorKind integrator, double v) {
  Scenario s = robust_scenario(p.cell, p.edge.quantity, v, o);
  s.sim.integrator = integrator;
  validate(s, KeyOrigins{});
  return s;
}

Probe fly_probe(const Plan& p, const RobustnessOptions& o, IntegratorKind integrator, double v) {
  const Scenario s = probe_scenario(p, o, integrator, v);
  const Trajectory t = simulate(s);
  if (t.status == RunStatus::interrupted) throw Stopped{};
  return judge_flight(s, t, o, p.edge.quantity);
}

// judge_flight on a lane flight of s: its outcome, and the instants and positions it recorded.
Probe judge_lane(const Scenario& s, const LaneOutcome& out, const std::vector<double>& times,
                 const std::vector<double>& positions, long N, const RobustnessOptions& o, RobustQuantity q) {
  if (out.status != RunStatus::ok) return failed_flight(out.status, out.fail_time);
  const double t_N = static_cast<double>(N) * s.sim.t_s;
  return judge(t_N, o, q, [&](const auto& add) {
    for (long k = 0; k < out.samples_logged; ++k) {  // simulate()'s Sample k: ref at the nominal k t_s
      add(times[k], &positions[3 * k], s.mission.at(static_cast<double>(k) * s.sim.t_s));
    }
    add(t_N, out.final_state.data() + kX, s.mission.at(t_N));
  });
}

// The integrator of the lane flights: one RK4 step per sample interval on the true plant.
IntegratorKind lane_integrator(const Plan& p) {
  return p.cell.sim.plant == PlantKind::hybrid ? IntegratorKind::rk4 : p.cell.sim.integrator;
}

// Flies the next probe of every search in `batch` (one plant kind, at most the vector's
// width) in one vector, and records each verdict. Throws Stopped on SIGINT/SIGTERM.
void fly_next_probes(const std::vector<Plan*>& batch, const RobustnessOptions& o, detail::LaneBatchFn fly) {
  struct Lane {
    Scenario s;
    LaneRun run;
    std::vector<double> times, positions;
  };
  const std::size_t n = batch.size();
  std::vector<Lane> lane(n);
  std::vector<detail::LaneJob> jobs(n);
  std::vector<detail::LaneResult> res(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Plan& p = *batch[i];
    lane[i].s = probe_scenario(p, o, lane_integrator(p), *p.lanes->next());
    lane[i].run = make_lane_run(lane[i].s);
    lane[i].times.assign(static_cast<std::size_t>(lane[i].run.N), 0.0);
    lane[i].positions.assign(3 * static_cast<std::size_t>(lane[i].run.N), 0.0);
    jobs[i].run = &lane[i].run;
    jobs[i].setup.t_s = lane[i].s.sim.t_s;
    jobs[i].times = lane[i].times.data(), jobs[i].positions = lane[i].positions.data();
  }
  const auto t0 = std::chrono::steady_clock::now();
  fly(jobs.data(), n, res.data());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (std::size_t i = 0; i < n; ++i) {
    if (res[i].outcome.status == RunStatus::interrupted) throw Stopped{};
    batch[i]->lanes->record(judge_lane(lane[i].s, res[i].outcome, lane[i].times, lane[i].positions, lane[i].run.N, o,
                                       batch[i]->edge.quantity));
    batch[i]->edge.wall_s += wall / static_cast<double>(n);  // the vector's time, shared
  }
}

// The values whose verdicts decide a search's outcome, with the verdict each had.
std::vector<std::pair<double, bool>> deciding_flights(const EdgeSearch& e) {
  switch (e.outcome) {
    case EdgeOutcome::bracketed: return {{e.survived, true}, {e.failed, false}};
    case EdgeOutcome::all_survive: return {{e.survived, true}};
    case EdgeOutcome::all_fail: return {{e.failed, false}};
  }
  return {};
}

// After the lanes' search: on the true plant, the deciding flights again on CVODE, and where
// they disagree the whole search on CVODE, one flight at a time.
void confirm(Plan& p, const RobustnessOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  p.edge.search = p.lanes->result();
  if (p.cell.sim.plant == PlantKind::hybrid) {
    bool agree = true;
    for (const auto& [v, survived] : deciding_flights(p.edge.search)) {
      ++p.edge.cvode_flights;
      agree = agree && fly_probe(p, o, IntegratorKind::cvode, v).survived == survived;
    }
    p.edge.confirmed = agree;
    if (!agree) {  // RK4 and CVODE part at the edge: the search again, on CVODE
      p.edge.search = find_edge([&](double v) { return fly_probe(p, o, IntegratorKind::cvode, v); }, p.good, p.bad,
                                o.resolution);
      p.edge.cvode_flights += p.edge.search.flights;
    }
  }
  p.edge.wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string edge_text(const EdgeSearch& s, const char* unit) {
  switch (s.outcome) {
    case EdgeOutcome::bracketed:
      return std::string("[") + fmt(s.survived, "%.3g") + ", " + fmt(s.failed, "%.3g") + "] " + unit +
             (s.monotone ? "" : " not monotone");
    case EdgeOutcome::all_survive: return std::string("all survive up to ") + fmt(s.bad, "%.3g") + " " + unit;
    case EdgeOutcome::all_fail: return std::string("all fail from ") + fmt(s.good, "%.3g") + " " + unit;
  }
  return "?";
}

// Every plan's search, on `jobs` threads. A thread takes up to one vector's worth of ready
// searches on the plant of the first ready one, in plan order (the longest flights first),
// flies their next probes in one vector, hands back those still searching and confirms the
// finished ones on CVODE (confirm). done(edge, count) runs under the lock for each finished
// plan. The first exception stops every thread and is rethrown as std::runtime_error after
// all have joined; a stop request (SIGINT/SIGTERM) drops the unfinished searches. Returns
// finished[i] = 1 for every plan finished.
std::vector<char> search_in_lanes(std::vector<Plan>& plan, const RobustnessOptions& o, int jobs,
                                  const std::function<void(const RobustEdge&, std::size_t)>& done) {
  enum State : char { ready, busy, finished };
  const int lanes = detail::widest_lanes();
  const detail::LaneBatchFn fly = detail::lane_batch(lanes);
  const std::size_t width = static_cast<std::size_t>(lanes);
  std::vector<char> state(plan.size(), ready);
  std::mutex mu;
  std::condition_variable changed;
  std::size_t count = 0;
  bool stop = false;
  std::string error;
  // Under the lock: the next batch, empty when no search is ready.
  auto take = [&] {
    std::vector<Plan*> batch;
    for (std::size_t i = 0; i < plan.size() && batch.size() < width; ++i) {
      if (state[i] != ready || (!batch.empty() && plan[i].cell.sim.plant != batch.front()->cell.sim.plant)) continue;
      state[i] = busy;
      batch.push_back(&plan[i]);
    }
    return batch;
  };
  auto settle = [&](Plan* p, State s) {  // under the lock
    state[static_cast<std::size_t>(p - plan.data())] = s;
    if (s == finished && done) done(p->edge, ++count);
  };
  auto worker = [&] {
    for (;;) {
      std::vector<Plan*> batch;
      {
        std::unique_lock<std::mutex> lock(mu);
        changed.wait(lock, [&] {
          return stop || std::count(state.begin(), state.end(), ready) > 0 ||
                 std::count(state.begin(), state.end(), busy) == 0;
        });
        if (stop || stop_requested()) return;
        batch = take();
        if (batch.empty()) return;  // nothing ready, nothing flying: every search is over
      }
      try {
        fly_next_probes(batch, o, fly);
        std::vector<Plan*> over;
        {
          const std::lock_guard<std::mutex> lock(mu);
          for (Plan* p : batch) {
            if (p->lanes->done()) {
              over.push_back(p);
            } else {
              settle(p, ready);
            }
          }
        }
        changed.notify_all();
        for (Plan* p : over) {
          confirm(*p, o);
          const std::lock_guard<std::mutex> lock(mu);
          settle(p, finished);
        }
      } catch (const Stopped&) {
        const std::lock_guard<std::mutex> lock(mu);
        stop = true;
      } catch (const std::exception& e) {
        const std::lock_guard<std::mutex> lock(mu);
        if (error.empty()) error = e.what();
        stop = true;
      }
      changed.notify_all();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, jobs); ++t) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  if (!error.empty()) throw std::runtime_error(error);
  std::vector<char> out(plan.size());
  for (std::size_t i = 0; i < plan.size(); ++i) out[i] = state[i] == finished;
  return out;
}

// F20's flights at the small offsets (header, "Convergence"): at the smallest searched t_s,
// every gain set, plant, offset quantity and scale, in that order.
std::vector<SmallOffsetFlight> small_offset_plan(const RobustnessOptions& o) {
  std::vector<SmallOffsetFlight> plan;
  if (o.ts.empty()) return plan;
  const double ts = *std::min_element(o.ts.begin(), o.ts.end());
  for (const std::string& g : o.gains) {
    for (PlantKind plant : o.plants) {
      for (RobustQuantity q : o.quantities) {
        if (q == RobustQuantity::x_move) continue;
        for (double scale : o.small_offset_scales) {
          plan.push_back({g, ts, plant, q, scale, scale * small_disturbance(q), {}});
        }
      }
    }
  }
  return plan;
}

// Flies small_offset_plan on `jobs` threads (CVODE on the true plant); the unfinished ones
// (a stop request) are dropped.
std::vector<SmallOffsetFlight> fly_small_offsets(const Scenario& base, const RobustnessOptions& o, int jobs) {
  std::vector<SmallOffsetFlight> plan = small_offset_plan(o);
  const std::vector<char> done = run_parallel(plan.size(), jobs, [&](std::size_t i) {
    SmallOffsetFlight& f = plan[i];
    Scenario s = robust_scenario(cell_scenario(base, {f.gains, f.ts, f.plant, ControllerType::dtqsmc, base.controller.feedforward}),
                                 f.quantity, f.value, o);
    if (f.plant == PlantKind::hybrid) s.sim.integrator = IntegratorKind::cvode;
    const Trajectory t = simulate(s);
    if (t.status == RunStatus::interrupted) return false;
    f.probe = judge_flight(s, t, o, f.quantity);
    return true;
  }, nullptr);
  std::vector<SmallOffsetFlight> out;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    if (done[i]) out.push_back(std::move(plan[i]));
  }
  return out;
}

}  // namespace

RobustnessData run_robustness(const Scenario& base, const RobustnessOptions& o, int jobs, bool progress) {
  const auto start = std::chrono::steady_clock::now();
  RobustnessData out;
  out.options = o;
  if (!o.enabled) return out;
  if (!(o.resolution > 0.0) || !(o.flight_s > 0.0) || !(o.settle_s >= 0.0) || !(o.tolerance_m > 0.0) ||
      !(o.move_bad_s > 0.0) || !(o.window_s >= 0.0) || !(o.growth_limit > 0.0)) {
    throw std::invalid_argument("robustness options: resolution, flight_s, tolerance_m, move_bad_s and growth_limit "
                                "must be > 0, settle_s and window_s >= 0");
  }
  // Longest flights first (hybrid, x move), for load balance.
  std::vector<Plan> plan;
  std::vector<RobustQuantity> quantities = o.quantities;  // the x move first: its flights are the longest
  std::stable_partition(quantities.begin(), quantities.end(), [](RobustQuantity q) { return q == RobustQuantity::x_move; });
  std::vector<PlantKind> plants = o.plants;  // the hybrid plant first: its flights cost the most
  std::stable_partition(plants.begin(), plants.end(), [](PlantKind p) { return p == PlantKind::hybrid; });
  for (PlantKind plant : plants) {
    for (RobustQuantity q : quantities) {
      for (double ts : o.ts) {
        for (const std::string& g : o.gains) {
          Plan p;
          p.cell = cell_scenario(base, {g, ts, plant, ControllerType::dtqsmc, base.controller.feedforward});
          p.edge.gains = g, p.edge.ts = ts, p.edge.plant = plant, p.edge.quantity = q;
          if (q == RobustQuantity::x_move) {
            p.good = x_move_duration(p.cell), p.bad = o.move_bad_s;
            if (!(p.good > p.bad)) continue;  // no x move longer than the short end: nothing to search
          } else {
            p.good = info(q).good, p.bad = info(q).bad;
          }
          p.lanes.emplace(p.good, p.bad, o.resolution);
          plan.push_back(std::move(p));
        }
      }
    }
  }
  out.planned = plan.size();
  const std::vector<char> finished = search_in_lanes(plan, o, jobs, [&](const RobustEdge& r, std::size_t n) {
    if (!progress) return;
    std::fprintf(stderr, "[%2zu/%zu] robustness %s t_s=%g %s %s: %s (%d flights in %.1f s)\n", n, plan.size(),
                 r.gains.c_str(), r.ts, to_string(r.plant), info(r.quantity).name,
                 edge_text(r.search, info(r.quantity).unit).c_str(), r.search.flights, r.wall_s);
  });
  for (std::size_t i = 0; i < plan.size(); ++i) {
    if (finished[i]) out.edges.push_back(std::move(plan[i].edge));
  }
  out.small_offsets = fly_small_offsets(base, o, jobs);
  out.interrupted = out.edges.size() < out.planned ||
                    out.small_offsets.size() < small_offset_plan(o).size();
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

const RobustEdge* find_edge_result(const RobustnessData& r, const std::string& gains, double ts, PlantKind plant,
                                   RobustQuantity q) {
  for (const RobustEdge& e : r.edges) {
    if (e.gains == gains && e.ts == ts && e.plant == plant && e.quantity == q) return &e;
  }
  return nullptr;
}

}  // namespace vtol

#include "vtolverify/report/robustness.hpp"

#include "report/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "report/format.hpp"
#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/report/grid.hpp"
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

EdgeSearch find_edge(const std::function<Probe(double)>& survives, double good, double bad, double resolution) {
  if (!(good > 0.0) || !(bad > 0.0) || !std::isfinite(good) || !std::isfinite(bad) || good == bad) {
    throw std::invalid_argument("find_edge: the bracket's ends must be distinct, finite and > 0, got " +
                                fmt(good, "%g") + " and " + fmt(bad, "%g"));
  }
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    throw std::invalid_argument("find_edge: the resolution must be finite and > 0, got " + fmt(resolution, "%g"));
  }
  constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  EdgeSearch e;
  e.good = good, e.bad = bad, e.resolution = resolution, e.survived = kUnset, e.failed = kUnset;
  auto fly = [&](double v) {
    ++e.flights;
    return survives(v);
  };
  const Probe at_good = fly(good);
  if (!at_good.survived) {
    e.outcome = EdgeOutcome::all_fail, e.failed = good, e.failed_status = at_good.status;
    return e;
  }
  const Probe at_bad = fly(bad);
  if (at_bad.survived) {
    e.outcome = EdgeOutcome::all_survive, e.survived = bad;
    return e;
  }
  double g = good, b = bad;
  std::string b_status = at_bad.status;
  while (std::max(g, b) / std::min(g, b) > 1.0 + resolution) {
    const double m = std::sqrt(g * b);  // the midpoint on a log scale
    if (m == g || m == b) break;        // no double between them
    const Probe p = fly(m);
    if (p.survived) {
      g = m;
    } else {
      b = m, b_status = p.status;
    }
  }
  e.outcome = EdgeOutcome::bracketed, e.survived = g, e.failed = b, e.failed_status = b_status;
  for (double f : {0.25, 0.5, 0.75}) {
    const double v = good + f * (g - good);
    e.checks.push_back({v, fly(v)});
    e.monotone = e.monotone && e.checks.back().probe.survived;
  }
  return e;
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

Probe judge_flight(const Scenario& s, const Trajectory& t, const RobustnessOptions& o) {
  if (t.status != RunStatus::ok) {
    return {false, std::string(to_string(t.status)) + " at " + fmt(t.fail_time, "%.3g") + " s"};
  }
  const double t_N = static_cast<double>(t.planned) * s.sim.t_s;  // s: the instant of final_state
  int worst = 0;
  double e_worst = -1.0;  // m
  auto consider = [&](const StateVec& X, const std::array<AxisSample, 3>& ref) {
    for (int a = 0; a < 3; ++a) {
      const double e = std::abs(X[kX + a] - ref[a].pos);
      if (std::isnan(e_worst)) return;              // a NaN error stays the worst
      if (!(e <= e_worst)) e_worst = e, worst = a;  // NaN counts as the worst
    }
  };
  for (const Sample& m : t.samples) {
    if (m.t >= t_N - o.window_s) consider(m.X, m.ref);
  }
  consider(t.final_state, s.mission.at(t_N));
  if (!(e_worst < o.tolerance_m)) {
    return {false, std::string("off the reference: |e_") + kAxisNames[worst] + "| = " + fmt(e_worst, "%.3g") +
                       " m in the last " + fmt(o.window_s, "%g") + " s"};
  }
  return {true, "ok"};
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
  RobustEdge edge;  // key only, filled by run()
  double good = 0.0, bad = 0.0;
};

// The probe of quantity q at value v, with the hybrid plant flown by `integrator`.
Probe fly_probe(const Plan& p, const RobustnessOptions& o, IntegratorKind integrator, double v) {
  Scenario s = robust_scenario(p.cell, p.edge.quantity, v, o);
  s.sim.integrator = integrator;
  validate(s, KeyOrigins{});
  const Trajectory t = simulate(s);
  if (t.status == RunStatus::interrupted) throw Stopped{};
  return judge_flight(s, t, o);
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

void run(Plan& p, const RobustnessOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const bool hybrid = p.cell.sim.plant == PlantKind::hybrid;
  auto search_with = [&](IntegratorKind integrator) {
    return find_edge([&](double v) { return fly_probe(p, o, integrator, v); }, p.good, p.bad, o.resolution);
  };
  p.edge.search = search_with(hybrid ? IntegratorKind::rk4 : p.cell.sim.integrator);
  if (hybrid) {
    bool agree = true;
    for (const auto& [v, survived] : deciding_flights(p.edge.search)) {
      ++p.edge.cvode_flights;
      agree = agree && fly_probe(p, o, IntegratorKind::cvode, v).survived == survived;
    }
    p.edge.confirmed = agree;
    if (!agree) {  // RK4 and CVODE part at the edge: the search again, on CVODE
      p.edge.search = search_with(IntegratorKind::cvode);
      p.edge.cvode_flights += p.edge.search.flights;
    }
  }
  p.edge.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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

}  // namespace

RobustnessData run_robustness(const Scenario& base, const RobustnessOptions& o, int jobs, bool progress) {
  const auto start = std::chrono::steady_clock::now();
  RobustnessData out;
  out.options = o;
  if (!o.enabled) return out;
  if (!(o.resolution > 0.0) || !(o.flight_s > 0.0) || !(o.settle_s >= 0.0) || !(o.tolerance_m > 0.0) ||
      !(o.move_bad_s > 0.0) || !(o.window_s >= 0.0)) {
    throw std::invalid_argument("robustness options: resolution, flight_s, tolerance_m and move_bad_s must be > 0, "
                                "settle_s and window_s >= 0");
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
          plan.push_back(std::move(p));
        }
      }
    }
  }
  out.planned = plan.size();
  const std::vector<char> finished = run_parallel(
      plan.size(), jobs,
      [&](std::size_t i) {
        try {
          run(plan[i], o);
        } catch (const Stopped&) {
          return false;
        }
        return true;
      },
      [&](std::size_t i, std::size_t n) {
        if (!progress) return;
        const RobustEdge& r = plan[i].edge;
        std::fprintf(stderr, "[%2zu/%zu] robustness %s t_s=%g %s %s: %s (%d flights in %.1f s)\n", n, plan.size(),
                     r.gains.c_str(), r.ts, to_string(r.plant), info(r.quantity).name,
                     edge_text(r.search, info(r.quantity).unit).c_str(), r.search.flights, r.wall_s);
      });
  for (std::size_t i = 0; i < plan.size(); ++i) {
    if (finished[i]) out.edges.push_back(std::move(plan[i].edge));
  }
  out.interrupted = out.edges.size() < out.planned;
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

std::string survival_definition(const RobustnessOptions& o) {
  return "A flight survives when it ends with status ok (no attitude singularity, divergence, solver failure or "
         "non-finite state) and over its last " + fmt(o.window_s, "%g") + " s (up to t_N) every position error "
         "|x - x_d|, |y - y_d|, |z - z_d| stays below " + fmt(o.tolerance_m, "%g") + " m. Offset flights add the offset to the scenario's initial state and last " +
         fmt(o.flight_s, "%g") + " s (positive offsets only); x-move flights scale the mission's x segments in time so "
         "that the first lasts D, and end " + fmt(o.settle_s, "%g") + " s after the scaled x plan. Each edge is "
         "bisected on a log scale to a relative resolution of " + fmt(100.0 * o.resolution, "%g") +
         " %, both bracket ends flown first; monotonicity is checked at 0.25, 0.5 and 0.75 of the way from the "
         "bracket's surviving end to the surviving edge. On the true plant the search flies one RK4 step per sample "
         "interval and the flights that decide each edge are flown again on CVODE (a disagreement repeats the "
         "search on CVODE). DTQSMC with gains (84) or (86), disturbances of the scenario.";
}

namespace {

// "0.0142 m in x" for an offset search; the x move as "x moves no faster than 9.3 s".
std::string scope_item(const RobustEdge& e) {
  const RobustQuantityInfo& qi = info(e.quantity);
  const EdgeSearch& s = e.search;
  const std::string mono = s.monotone ? "" : " (not monotone below it)";
  if (e.quantity == RobustQuantity::x_move) {
    switch (s.outcome) {
      case EdgeOutcome::bracketed:
        return "x moves of " + fmt(s.survived, "%.3g") + " s or slower (" + fmt(s.failed, "%.3g") + " s fails)" + mono;
      case EdgeOutcome::all_survive: return "x moves down to " + fmt(s.bad, "%.3g") + " s (every one survived)";
      case EdgeOutcome::all_fail: return "no x move at all (even " + fmt(s.good, "%.3g") + " s fails)";
    }
  }
  switch (s.outcome) {
    case EdgeOutcome::bracketed:
      return fmt(s.survived, "%.3g") + " " + qi.unit + " in " + qi.name + " (" + fmt(s.failed, "%.3g") + " fails)" + mono;
    case EdgeOutcome::all_survive: return "at least " + fmt(s.bad, "%.3g") + " " + qi.unit + " in " + qi.name;
    case EdgeOutcome::all_fail: return std::string("none in ") + qi.name + " (" + fmt(s.good, "%.3g") + " fails)";
  }
  return "?";
}

}  // namespace

std::string tracking_scope(const ReportData& d, const std::string& gains) {
  const RobustnessData& r = d.robustness;
  if (!r.options.enabled || r.options.ts.empty() || r.edges.empty()) return "The robustness searches were not run.";
  const double ts = *std::min_element(r.options.ts.begin(), r.options.ts.end());
  std::vector<std::string> parts;
  for (PlantKind plant : {PlantKind::hybrid, PlantKind::euler}) {
    std::vector<std::string> offsets, moves;
    for (RobustQuantity q : kRobustQuantities) {
      const RobustEdge* e = find_edge_result(r, gains, ts, plant, q);
      if (e) (q == RobustQuantity::x_move ? moves : offsets).push_back(scope_item(*e));
    }
    if (offsets.empty() && moves.empty()) continue;
    parts.push_back(std::string(plant == PlantKind::hybrid ? "on the true plant (hybrid)" : "on the Euler model") +
                    ", initial offsets up to " + join(offsets, ", ") + (moves.empty() ? "" : "; " + join(moves, ", ")));
  }
  if (parts.empty()) return "No robustness search was run for " + gains + ".";
  return "With " + gains + " at t_s = " + ts_str(ts) + " s the DTQSMC reaches its trajectory only within the measured "
         "region (survival: status ok and every position error below " + fmt(r.options.tolerance_m, "%g") +
         " m over the last " + fmt(r.options.window_s, "%g") + " s; the mission's own x move takes " + fmt(x_move_duration(d.base), "%g") + " s): " +
         join(parts, "; ") + ".";
}

}  // namespace vtol

// The robustness searches: the bisection on survival predicates with a known edge (the
// final bracket predicted in closed form), the survival judgement, the probe scenarios, and
// on real flights that each reported edge flight ends as reported when flown again from a
// scenario built here by hand.
#define BOOST_TEST_MODULE robustness
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <stdexcept>

#include "vtolverify/judgement/findings.hpp"
#include "vtolverify/studies/grid.hpp"
#include "vtolverify/studies/robustness.hpp"
#include "vtolverify/judgement/robustness_text.hpp"
#include "vtolverify/sim/simulator.hpp"

namespace utf = boost::unit_test;  // end_to_end: a flight-heavy case, run in the Release suite only

using namespace vtol;

namespace {

// The log-grid point j of 2^n between a and b: a (b/a)^(j/2^n). Geometric bisection of
// [a, b] visits only such points, so after n halvings the bracket is the pair of
// neighbours (j, j+1) around the edge.
double grid_point(double a, double b, int n, long j) {
  return a * std::pow(b / a, static_cast<double>(j) / std::ldexp(1.0, n));
}

// Halvings needed to bring a ratio r down to 1 + res: the least n with r^(1/2^n) <= 1 + res.
int halvings(double r, double res) {
  int n = 0;
  while (std::pow(r, 1.0 / std::ldexp(1.0, n)) > 1.0 + res) ++n;
  return n;
}

// Relative agreement of two doubles built by different sequences of sqrt / pow: a few
// ulps per operation over <= 8 operations, so 1e-12 is far above what rounding gives
// (measured < 1e-15) and far below a grid step (>= 1e-3 relative).
bool close(double a, double b) { return std::abs(a - b) <= 1e-12 * std::abs(b); }

Probe below(double v, double edge) { return {v < edge, v < edge ? "ok" : "beyond"}; }

}  // namespace

BOOST_AUTO_TEST_CASE(bisection_brackets_a_known_edge_exactly) {
  const double edge = 0.0314159, a = 1e-3, b = 1.0, res = 0.1;
  int calls = 0;
  const EdgeSearch s = find_edge([&](double v) { ++calls; return below(v, edge); }, a, b, res);
  const int n = halvings(b / a, res);
  BOOST_TEST(n == 7);  // 1000^(1/64) = 1.114 > 1.1 >= 1000^(1/128) = 1.055
  const long j = static_cast<long>(std::floor(std::log(edge / a) / std::log(b / a) * std::ldexp(1.0, n)));
  BOOST_TEST(s.outcome == EdgeOutcome::bracketed);
  BOOST_TEST(close(s.survived, grid_point(a, b, n, j)));
  BOOST_TEST(close(s.failed, grid_point(a, b, n, j + 1)));
  BOOST_TEST(s.survived < edge);
  BOOST_TEST(s.failed >= edge);
  BOOST_TEST(s.failed / s.survived <= 1.0 + res);
  BOOST_TEST(s.failed_status == "beyond");
  BOOST_TEST(s.monotone);
  BOOST_TEST(s.checks.size() == 3u);
  BOOST_TEST(close(s.checks[1].value, a + 0.5 * (s.survived - a)));
  BOOST_TEST(s.flights == 2 + n + 3);
  BOOST_TEST(calls == s.flights);
}

BOOST_AUTO_TEST_CASE(bisection_downwards_for_durations) {
  // Survives when the move lasts more than 5.5 s; bracket from the mission's 27 s to 0.5 s.
  const double edge = 5.5, a = 27.0, b = 0.5, res = 0.1;
  const EdgeSearch s = find_edge([&](double v) { return Probe{v > edge, v > edge ? "ok" : "too fast"}; }, a, b, res);
  const int n = halvings(a / b, res);
  BOOST_TEST(n == 6);  // 54^(1/32) = 1.133 > 1.1 >= 54^(1/64) = 1.064
  const long j = static_cast<long>(std::floor(std::log(edge / a) / std::log(b / a) * std::ldexp(1.0, n)));
  BOOST_TEST(s.outcome == EdgeOutcome::bracketed);
  BOOST_TEST(close(s.survived, grid_point(a, b, n, j)));
  BOOST_TEST(close(s.failed, grid_point(a, b, n, j + 1)));
  BOOST_TEST(s.survived > edge);
  BOOST_TEST(s.failed <= edge);
  // The checks lie between the good end (27 s) and the survived edge.
  for (const EdgeCheck& c : s.checks) BOOST_TEST((c.value > s.survived && c.value < a));
}

BOOST_AUTO_TEST_CASE(resolution_is_honoured) {
  for (double res : {0.5, 0.1, 0.01, 0.001}) {
    const EdgeSearch s = find_edge([](double v) { return below(v, 0.2); }, 1e-3, 1.0, res);
    BOOST_TEST(s.failed / s.survived <= 1.0 + res);
    // Not finer than needed: one halving fewer would leave the bracket wider than res.
    const int n = halvings(1000.0, res);
    BOOST_TEST(std::pow(1000.0, 1.0 / std::ldexp(1.0, n - 1)) > 1.0 + res);
    BOOST_TEST(s.flights == 2 + n + 3);
  }
}

BOOST_AUTO_TEST_CASE(a_hole_below_the_edge_is_reported_not_monotone) {
  // Survives below 0.1 except on [0.04, 0.06], which holds the check at half the edge.
  const auto hole = [](double v) { return Probe{v < 0.1 && !(v >= 0.04 && v <= 0.06), "x"}; };
  const EdgeSearch s = find_edge(hole, 1e-3, 1.0, 0.1);
  BOOST_TEST(s.outcome == EdgeOutcome::bracketed);
  BOOST_TEST(!s.monotone);
  BOOST_TEST(s.checks[0].probe.survived);
  BOOST_TEST(!s.checks[1].probe.survived);
  BOOST_TEST(s.checks[2].probe.survived);
  // The same predicate without the hole is monotone.
  BOOST_TEST(find_edge([](double v) { return below(v, 0.1); }, 1e-3, 1.0, 0.1).monotone);
}

BOOST_AUTO_TEST_CASE(whole_bracket_survives_or_fails) {
  const EdgeSearch all = find_edge([](double) { return Probe{true, "ok"}; }, 1e-3, 1.0, 0.1);
  BOOST_TEST(all.outcome == EdgeOutcome::all_survive);
  BOOST_TEST(all.survived == 1.0);
  BOOST_TEST(std::isnan(all.failed));
  BOOST_TEST(all.flights == 2);
  BOOST_TEST(all.checks.empty());
  const EdgeSearch none = find_edge([](double) { return Probe{false, "diverged"}; }, 1e-3, 1.0, 0.1);
  BOOST_TEST(none.outcome == EdgeOutcome::all_fail);
  BOOST_TEST(none.failed == 1e-3);
  BOOST_TEST(std::isnan(none.survived));
  BOOST_TEST(none.failed_status == "diverged");
  BOOST_TEST(none.flights == 1);
}

BOOST_AUTO_TEST_CASE(bad_brackets_are_refused) {
  const auto f = [](double v) { return below(v, 0.5); };
  BOOST_CHECK_THROW(find_edge(f, 1.0, 1.0, 0.1), std::invalid_argument);
  BOOST_CHECK_THROW(find_edge(f, -1.0, 1.0, 0.1), std::invalid_argument);
  BOOST_CHECK_THROW(find_edge(f, 0.0, 1.0, 0.1), std::invalid_argument);
  BOOST_CHECK_THROW(find_edge(f, 1e-3, INFINITY, 0.1), std::invalid_argument);
  BOOST_CHECK_THROW(find_edge(f, 1e-3, 1.0, 0.0), std::invalid_argument);
  BOOST_CHECK_THROW(find_edge(f, 1e-3, 1.0, NAN), std::invalid_argument);
}

namespace {

// A hand-made 3-s hover on the reference at the origin's mission start (x_d = y_d = 0, z_d from
// the climb), samples every t_s = 0.5 s of s.
Trajectory hover(const Scenario& s) {
  Trajectory t;
  t.planned = 6;  // t_N = 3 s
  for (long k = 0; k < t.planned; ++k) {
    Sample m;
    m.k = k;
    m.t = s.sim.t_s * static_cast<double>(k);
    m.ref = s.mission.at(m.t);
    m.X[kZ] = m.ref[2].pos;
    t.samples.push_back(m);
  }
  t.final_state[kZ] = s.mission.at(3.0)[2].pos;
  return t;
}

}  // namespace

// The survival judgement of x moves on hand-made trajectories (hover).
BOOST_AUTO_TEST_CASE(survival_needs_ok_and_small_errors_over_the_window) {
  Scenario s;
  s.sim.t_s = 0.5;
  RobustnessOptions o;  // x moves: 0.1 m over the last 2.5 s
  Trajectory t = hover(s);
  BOOST_TEST(judge_flight(s, t, o, RobustQuantity::x_move).survived);
  // An error of 0.2 m at t = 0 s lies before the window [0.5, 3] s: still survived.
  t.samples[0].X[kX] = 0.2;
  BOOST_TEST(judge_flight(s, t, o, RobustQuantity::x_move).survived);
  // The same error at t = 1 s, inside it: not survived, and the status names the axis.
  t.samples[2].X[kY] = -0.2;
  const Probe p = judge_flight(s, t, o, RobustQuantity::x_move);
  BOOST_TEST(!p.survived);
  BOOST_TEST(p.status.find("|e_y| = 0.2 m") != std::string::npos);
  t.samples[2].X[kY] = -0.099;  // just inside the tolerance
  BOOST_TEST(judge_flight(s, t, o, RobustQuantity::x_move).survived);
  t.final_state[kX] = 0.1;  // the final state counts: exactly the tolerance is not below it
  BOOST_TEST(!judge_flight(s, t, o, RobustQuantity::x_move).survived);
  t.final_state[kX] = NAN;
  BOOST_TEST(!judge_flight(s, t, o, RobustQuantity::x_move).survived);
  t.final_state[kX] = 0.0;
  t.status = RunStatus::attitude_singularity;
  t.fail_time = 2.25;
  const Probe q = judge_flight(s, t, o, RobustQuantity::x_move);
  BOOST_TEST(!q.survived);
  BOOST_TEST(q.status == "attitude_singularity at 2.25 s");
}

// Offset flights: the second half's largest error against growth_limit (2) times the first
// half's, split at t_N / 2 = 1.5 s; the final state belongs to the second half. Hand-made
// 3-s trajectories as above.
BOOST_AUTO_TEST_CASE(offset_survival_is_non_divergence) {
  Scenario s;
  s.sim.t_s = 0.5;
  RobustnessOptions o;
  Trajectory t = hover(s);
  t.samples[1].X[kX] = 0.3;  // first half (t = 0.5 s): an offset of 0.3 m, far above 0.1 m
  t.samples[4].X[kX] = 0.3;  // second half (t = 2 s): the same amplitude, undamped: survives
  Probe p = judge_flight(s, t, o, RobustQuantity::x);
  BOOST_TEST(p.survived);
  BOOST_TEST(p.first == 0.3);
  BOOST_TEST(p.last == 0.3);
  t.samples[4].X[kX] = 0.6;
  t.samples[3].X[kY] = -0.7;  // t = 1.5 s = t_N / 2 belongs to the first half (else 0.7 > 2 x 0.3 fails)
  BOOST_TEST(judge_flight(s, t, o, RobustQuantity::x).survived);
  t.samples[3].X[kY] = 0.0;  // the first half's peak 0.3 again: the second half's 0.6 is exactly 2x, survives
  BOOST_TEST(judge_flight(s, t, o, RobustQuantity::x).survived);
  t.final_state[kY] = 0.61;  // the final state counts in the second half: above 2x
  p = judge_flight(s, t, o, RobustQuantity::x);
  BOOST_TEST(!p.survived);
  BOOST_TEST(p.status.find("diverging: |e_y| = 0.61 m in the second half against 0.3 m in the first") != std::string::npos,
             p.status);
  t.final_state[kY] = NAN;
  BOOST_TEST(!judge_flight(s, t, o, RobustQuantity::x).survived);
  t.final_state[kY] = 0.0;
  t.status = RunStatus::diverged;
  t.fail_time = 2.0;
  BOOST_TEST(!judge_flight(s, t, o, RobustQuantity::theta).survived);
}

BOOST_AUTO_TEST_CASE(probe_scenarios) {
  Scenario base;
  base.initial_state[kTheta] = 0.01;
  RobustnessOptions o;
  const Scenario off = robust_scenario(base, RobustQuantity::theta, 0.02, o);
  BOOST_TEST(off.initial_state[kTheta] == 0.03);  // added to the scenario's own initial state
  BOOST_TEST(off.sim.T == o.flight_s);
  BOOST_TEST(off.initial_state[kX] == 0.0);
  // The paper's x move [13, 40] s done in 9 s: [13, 22] s, flown to 22 + settle_s; y keeps
  // its [13, 40] s.
  BOOST_TEST(x_move_duration(base) == 27.0);
  const Scenario mv = robust_scenario(base, RobustQuantity::x_move, 9.0, o);
  BOOST_TEST(mv.mission.axes[0].segments.size() == 1u);
  BOOST_TEST(mv.mission.axes[0].segments[0].t_start == 13.0);
  BOOST_TEST(std::abs(mv.mission.axes[0].segments[0].t_end - 22.0) < 1e-12);
  BOOST_TEST(mv.mission.axes[0].segments[0].to == 5.0);
  BOOST_TEST(mv.mission.axes[1].segments[0].t_end == 40.0);
  BOOST_TEST(std::abs(mv.sim.T - (22.0 + o.settle_s)) < 1e-12);
  // A second segment is scaled about the first one's start: [40, 49] -> [13 + 27/3, 13 + 36/3].
  Scenario two = base;
  two.mission.axes[0].segments.push_back({40.0, 49.0, 0.0});
  const Scenario mv2 = robust_scenario(two, RobustQuantity::x_move, 9.0, o);
  BOOST_TEST(std::abs(mv2.mission.axes[0].segments[1].t_start - 22.0) < 1e-12);
  BOOST_TEST(std::abs(mv2.mission.axes[0].segments[1].t_end - 25.0) < 1e-12);
  Scenario still = base;
  still.mission.axes[0].segments.clear();
  BOOST_CHECK_THROW(robust_scenario(still, RobustQuantity::x_move, 9.0, o), std::invalid_argument);
}

namespace {

// A flight built here from the paper's scenario, independently of robust_scenario, and
// judged here: status ok and every position error below 0.1 m over the last 2.5 s.
bool flies(const std::string& gains, PlantKind plant, RobustQuantity q, double v) {
  Scenario s;
  apply_gain_preset(s, gains);
  s.sim.plant = plant;
  if (q == RobustQuantity::x_move) {
    s.mission.axes[0].segments = {Segment{13.0, 13.0 + v, 5.0}};
    s.sim.T = 13.0 + v + 10.0;
  } else {
    const int idx[] = {kX, kXDot, kTheta, kY, kYDot, kPhi};
    s.initial_state[idx[static_cast<int>(q)]] = v;
    s.sim.T = 10.0;
  }
  const Trajectory t = simulate(s);
  if (t.status != RunStatus::ok) return false;
  double worst = 0.0;
  for (const Sample& m : t.samples) {
    if (m.t < s.sim.T - 2.5) continue;
    for (int a = 0; a < 3; ++a) worst = std::max(worst, std::abs(m.X[kX + a] - m.ref[a].pos));
  }
  return worst < 0.1;
}

}  // namespace

// Every reported edge on the Euler model (cheap), and x and the x move on the hybrid plant
// for (84): the survived edge survives and the failed edge fails when flown again.
BOOST_AUTO_TEST_CASE(reported_edges_fly_as_reported) {
  RobustnessOptions o;
  o.gains = {"paper84"};
  o.plants = {PlantKind::euler};
  const RobustnessData eu = run_robustness(Scenario{}, o, 2, false);
  o.plants = {PlantKind::hybrid};
#ifndef VTOLVERIFY_SANITIZED
  o.quantities = {RobustQuantity::x, RobustQuantity::x_move};
#else  // the x move's flights (up to 47 s each) are the Release pass's
  o.quantities = {RobustQuantity::x};
#endif
  const RobustnessData hy = run_robustness(Scenario{}, o, 2, false);
  BOOST_TEST(eu.edges.size() == 7u);
  BOOST_TEST(hy.edges.size() == o.quantities.size());
  BOOST_TEST(!eu.interrupted);
  for (const RobustnessData* r : {&eu, &hy}) {
    for (const RobustEdge& e : r->edges) {
      BOOST_TEST_CONTEXT(to_string(e.plant) << " " << info(e.quantity).name) {
        BOOST_TEST(e.search.outcome == EdgeOutcome::bracketed);
        BOOST_TEST(flies(e.gains, e.plant, e.quantity, e.search.survived));
        BOOST_TEST(!flies(e.gains, e.plant, e.quantity, e.search.failed));
        BOOST_TEST(std::max(e.search.survived, e.search.failed) / std::min(e.search.survived, e.search.failed) <= 1.1);
      }
    }
  }
  // The loop's region is small: (84) on the true plant does not survive a 5 cm offset in x,
  // nor the x move in 2 s, and survives 5 mm and the mission's own 27 s.
  const RobustEdge* x = find_edge_result(hy, "paper84", 0.001, PlantKind::hybrid, RobustQuantity::x);
  BOOST_REQUIRE(x);
  BOOST_TEST(x->search.failed < 0.05);
  BOOST_TEST(x->search.survived > 0.005);
#ifndef VTOLVERIFY_SANITIZED
  BOOST_TEST(flies("paper84", PlantKind::hybrid, RobustQuantity::x_move, 27.0));
  BOOST_TEST(!flies("paper84", PlantKind::hybrid, RobustQuantity::x_move, 2.0));
#endif
}

// The searches fly in SIMD lanes, several searches to a vector; each must be the search of
// one flight at a time: find_edge here, on simulate() with one RK4 step per interval (the
// lanes' method on the true plant) and judge_flight. Every value flown, verdict and status
// must be equal, not close: a lane flight equals simulate() bit for bit (test_lanes).
// Both gain sets on both plants for theta and the x move (8 searches: the two plants must
// not share a vector), and on the Euler model for all seven quantities (14 searches, more
// than one vector, so that searches change vectors between probes).
BOOST_AUTO_TEST_CASE(searches_in_lanes_equal_one_flight_at_a_time, *utf::label("end_to_end")) {
  RobustnessOptions o;
  o.gains = {"paper86", "paper84"};
  o.quantities = {RobustQuantity::theta, RobustQuantity::x_move};
  RobustnessData r = run_robustness(Scenario{}, o, 2, false);
  // F20's flights at the small offsets: every gain set, plant, offset quantity and scale, each
  // equal to its flight by hand (CVODE on the true plant, judge_flight).
  BOOST_TEST(r.small_offsets.size() == o.gains.size() * o.plants.size() * 3u);  // theta only
  for (const SmallOffsetFlight& f : r.small_offsets) {
    BOOST_TEST_CONTEXT(f.gains << " " << to_string(f.plant) << " " << info(f.quantity).name << " x " << f.scale) {
      BOOST_TEST(f.value == f.scale * small_disturbance(f.quantity));
      const Scenario base;
      Scenario s = robust_scenario(cell_scenario(base, {f.gains, f.ts, f.plant, ControllerType::dtqsmc, base.controller.feedforward}),
                                   f.quantity, f.value, o);
      if (f.plant == PlantKind::hybrid) s.sim.integrator = IntegratorKind::cvode;
      const Probe p = judge_flight(s, simulate(s), o, f.quantity);
      BOOST_TEST(f.probe.status == p.status);
      BOOST_TEST((f.probe.last == p.last || (std::isnan(f.probe.last) && std::isnan(p.last))));
    }
  }
  o.plants = {PlantKind::euler};
  o.quantities = {std::begin(kRobustQuantities), std::end(kRobustQuantities)};
  const RobustnessData eu = run_robustness(Scenario{}, o, 2, false);
  r.edges.insert(r.edges.end(), eu.edges.begin(), eu.edges.end());
  BOOST_TEST(r.edges.size() == 8u + 14u);  // 2 gains x 2 plants x 2 quantities, then 2 x 7 on Euler
  for (const RobustEdge& e : r.edges) {
    BOOST_TEST_CONTEXT(e.gains << " " << to_string(e.plant) << " " << info(e.quantity).name) {
      const Scenario base;
      const Scenario cell = cell_scenario(base, {e.gains, e.ts, e.plant, ControllerType::dtqsmc, base.controller.feedforward});
      std::vector<double> flown;
      const EdgeSearch one = find_edge(
          [&](double v) {
            flown.push_back(v);
            Scenario s = robust_scenario(cell, e.quantity, v, o);
            s.sim.integrator = IntegratorKind::rk4;
            return judge_flight(s, simulate(s), o, e.quantity);
          },
          e.search.good, e.search.bad, o.resolution);
      const EdgeSearch& lanes = e.search;
      BOOST_TEST(e.confirmed == (e.plant == PlantKind::hybrid));  // else the search was repeated on CVODE
      BOOST_TEST(lanes.outcome == one.outcome);
      BOOST_TEST(lanes.flights == one.flights);
      BOOST_TEST(lanes.failed_status == one.failed_status);
      BOOST_TEST(lanes.monotone == one.monotone);
      BOOST_TEST((lanes.survived == one.survived || (std::isnan(lanes.survived) && std::isnan(one.survived))));
      BOOST_TEST((lanes.failed == one.failed || (std::isnan(lanes.failed) && std::isnan(one.failed))));
      BOOST_REQUIRE(lanes.checks.size() == one.checks.size());
      for (std::size_t i = 0; i < one.checks.size(); ++i) {
        BOOST_TEST(lanes.checks[i].value == one.checks[i].value);
        BOOST_TEST(lanes.checks[i].probe.status == one.checks[i].probe.status);
      }
    }
  }
}

BOOST_AUTO_TEST_CASE(disabled_runs_nothing) {
  RobustnessOptions o;
  o.enabled = false;
  const RobustnessData r = run_robustness(Scenario{}, o, 1, false);
  BOOST_TEST(r.edges.empty());
  BOOST_TEST(r.planned == 0u);
  BOOST_TEST(!r.interrupted);
}

namespace {

// Report data holding only robustness results: every offset search of paper84 on the
// hybrid plant bracketed at [v, 1.05 v], with v = `edge` times the quantity's threshold.
ReportData synthetic(double edge) {
  ReportData d;
  for (RobustQuantity q : kRobustQuantities) {
    if (q == RobustQuantity::x_move) continue;
    RobustEdge e;
    e.gains = "paper84", e.ts = 0.001, e.plant = PlantKind::hybrid, e.quantity = q;
    e.search.outcome = EdgeOutcome::bracketed;
    e.search.survived = edge * small_disturbance(q);
    e.search.failed = 1.05 * e.search.survived;
    e.search.failed_status = "attitude_singularity at 5 s";
    d.robustness.edges.push_back(e);
  }
  d.robustness.planned = d.robustness.edges.size();
  return d;
}

// Adds F20's flights at the small offsets: paper84 on the hybrid plant, each offset quantity
// at the three scales, the first half's largest error 0.1 m and the second half's `ratio`
// times it (ratio(scale) when given per scale).
void add_flights(ReportData& d, const std::function<double(double)>& ratio) {
  for (RobustQuantity q : kRobustQuantities) {
    if (q == RobustQuantity::x_move) continue;
    for (double scale : {0.8, 1.0, 1.2}) {
      SmallOffsetFlight f{"paper84", 0.001, PlantKind::hybrid, q, scale, scale * small_disturbance(q), {}};
      f.probe = {true, "ok", 0.1, 0.1 * ratio(scale)};
      d.robustness.small_offsets.push_back(f);
    }
  }
}
void add_flights(ReportData& d, double ratio) {
  add_flights(d, [ratio](double) { return ratio; });
}

// The whole-loop rule (F20), found by its claim and evaluated alone (the other rules need a
// whole grid).
FindingVerdict whole_loop(const ReportData& d) {
  for (const FindingRule& rule : finding_rules()) {
    if (rule.claim.find("entire closed-loop system is stable") != std::string::npos) {
      return rule.evaluate_with ? rule.evaluate_with(d, VerdictThresholds{}) : rule.evaluate(d);
    }
  }
  BOOST_FAIL("no whole-loop rule in the registry");
  return {};
}

}  // namespace

// The whole-loop finding's rule (F20): judged on the flights at the small offsets (0.1 m,
// 0.1 m/s, 0.05 rad), each diverging (second half > 2x the first, or failed), converging
// (<= 0.5x) or bounded; fails on a diverging one, holds when all converge, else not testable.
// The searches' edges only describe the region: they no longer decide it (edges at half the
// threshold with converging flights hold).
BOOST_AUTO_TEST_CASE(whole_loop_finding_rule) {
  BOOST_TEST(small_disturbance(RobustQuantity::x) == 0.1);
  BOOST_TEST(small_disturbance(RobustQuantity::y_dot) == 0.1);
  BOOST_TEST(small_disturbance(RobustQuantity::phi) == 0.05);
  ReportData d = synthetic(0.5);
  add_flights(d, 0.3);
  FindingVerdict f = whole_loop(d);
  BOOST_TEST(f.verdict == "holds");
  BOOST_TEST(f.headline.find("Of 6 flights of 10 s at a physically small initial offset (0.1 m, 0.1 m/s, 0.05 rad)") !=
             std::string::npos, f.headline);
  BOOST_TEST(f.headline.find("0 diverge, 6 converge and 0 stay bounded") != std::string::npos, f.headline);
  BOOST_TEST(f.headline.find("x(0) up to 0.05 m") != std::string::npos, f.headline);
  BOOST_TEST(f.headline.find("theta(0) up to 0.025 rad") != std::string::npos, f.headline);
  d = synthetic(2.0);
  add_flights(d, 0.5);  // exactly convergence_share: converges
  BOOST_TEST(whole_loop(d).verdict == "holds");
  d = synthetic(2.0);
  add_flights(d, 1.0);  // an undamped oscillation: bounded, neither claim shown
  f = whole_loop(d);
  BOOST_TEST(f.verdict == "not testable");
  BOOST_TEST(f.headline.find("6 stay bounded without converging (largest second-half / first-half error 1, paper84 "
                             "hybrid") != std::string::npos, f.headline);
  d = synthetic(2.0);
  add_flights(d, 2.0);  // exactly divergence_growth: still bounded
  BOOST_TEST(whole_loop(d).verdict == "not testable");
  d = synthetic(2.0);
  add_flights(d, 2.5);
  f = whole_loop(d);
  BOOST_TEST(f.verdict == "fails");
  BOOST_TEST(f.details.find("Diverging: paper84 hybrid x(0) = 0.1 m (second half 2.5x the first)") != std::string::npos,
             f.details);
  d = synthetic(2.0);
  add_flights(d, 0.3);
  d.robustness.small_offsets[4].probe = {false, "attitude_singularity at 4 s"};  // x_dot at scale 1: failed
  f = whole_loop(d);
  BOOST_TEST(f.verdict == "fails");
  BOOST_TEST(f.details.find("x_dot(0) = 0.1 m/s (attitude_singularity at 4 s)") != std::string::npos, f.details);
  // Without flights nothing is claimed.
  BOOST_TEST(whole_loop(ReportData{}).verdict == "not testable");
  BOOST_TEST(whole_loop(synthetic(2.0)).verdict == "not testable");
}

BOOST_AUTO_TEST_CASE(tracking_scope_sentence) {
  const ReportData d = synthetic(0.5);
  const std::string s = tracking_scope(d, "paper84");
  BOOST_TEST(s.find("With paper84 at t_s = 0.001 s") != std::string::npos);
  BOOST_TEST(s.find("0.05 m in x (0.0525 fails)") != std::string::npos);
  BOOST_TEST(s.find("0.025 rad in theta") != std::string::npos);
  BOOST_TEST(s.find("Euler") == std::string::npos);  // no search on it
  BOOST_TEST(tracking_scope(d, "paper86") == "No robustness search was run for paper86.");
  BOOST_TEST(tracking_scope(ReportData{}, "paper84") == "The robustness searches were not run.");
}

// F20's thresholds are in the sensitivity table: converging flights at 0.45 flip to bounded
// when convergence_share drops to 0.4 (holds -> not testable); diverging ones at 2.2 become
// bounded when divergence_growth rises to 2.4 (fails -> not testable); bounded flights at the
// default offsets, converging at 0.8 of them, flip with small_offset_scale. F20 cites the
// design model's own prediction: a cascade radius above 1 on the Euler model in the one cell.
BOOST_AUTO_TEST_CASE(whole_loop_threshold_and_the_design_models_cascade) {
  auto flips = [](const ReportData& d, const std::string& name, bool low, const std::string& change) {
    for (const ThresholdSensitivity& s : threshold_sensitivity(d)) {
      if (s.name != name) continue;
      for (const std::string& c : low ? s.change_low : s.change_high) {
        if (c.find(change) != std::string::npos) return true;
      }
    }
    return false;
  };
  ReportData d = synthetic(2.0);
  add_flights(d, 0.45);
  BOOST_TEST(whole_loop(d).verdict == "holds");
  BOOST_TEST(flips(d, "convergence_share", true, "(holds -> not testable)"));
  d = synthetic(2.0);
  add_flights(d, 2.2);
  BOOST_TEST(whole_loop(d).verdict == "fails");
  BOOST_TEST(flips(d, "divergence_growth", false, "(fails -> not testable)"));
  d = synthetic(2.0);
  add_flights(d, [](double scale) { return scale < 1.0 ? 0.3 : 1.0; });
  BOOST_TEST(whole_loop(d).verdict == "not testable");
  BOOST_TEST(flips(d, "small_offset_scale", true, "(not testable -> holds)"));
  Condition eu{"x", "cascade_euler_spectral_radius", "(26)", "<", 1.000004427, 1.0, -4.4e-6, false, ""};
  Condition zo{"x", "cascade_zoh_spectral_radius", "(26)", "<", 0.9999995168, 1.0, 4.8e-7, true, ""};
  d.conditions.push_back({RunKey{"paper84", 0.001}, {eu, zo}});
  const FindingVerdict f = whole_loop(d);
  BOOST_TEST(f.headline.find("the x/y cascade is unstable in 1 of 1 (gains, t_s) cells (radius up to 1.000004427), "
                             "under zero-order hold in 0: the design model does not predict a stable outer loop "
                             "either.") != std::string::npos, f.headline);
}

// The tracking claims are the paper's about its own mission: the searches do not decide them
// (F20, the whole loop's stability, rests on them). paper84 failing below every small offset
// makes F20 fail and leaves F14 and F18 to the mission (none flown here: not testable).
BOOST_AUTO_TEST_CASE(tracking_claims_rest_on_the_mission_and_the_searches_on_f20) {
  auto verdict_of = [](const ReportData& d, const std::string& start) {
    for (const Finding& f : evaluate_findings(d)) {
      if (f.claim.rfind(start, 0) == 0) return f;
    }
    return Finding{};
  };
  for (const double scale : {0.5, 2.0}) {
    const Finding f14 = verdict_of(synthetic(scale), "The DTQSMC drives every state");
    BOOST_TEST(f14.verdict == "not testable", scale);
    BOOST_TEST(f14.headline.find("the whole loop's stability is F20's claim") != std::string::npos, f14.headline);
    BOOST_TEST(verdict_of(synthetic(scale), "With the gains halved (86)").verdict == "not testable");
  }
  ReportData d = synthetic(0.5);
  add_flights(d, 2.5);
  BOOST_TEST(verdict_of(d, "The entire closed-loop system is stable").verdict == "fails");
}

#include "vtolverify/judgement/robustness_text.hpp"

#include <algorithm>

#include "vtolverify/output/format.hpp"

namespace vtol {

std::string survival_definition(const RobustnessOptions& o) {
  return "A flight survives when it ends with status ok (no attitude singularity, divergence, solver failure or "
         "non-finite state) and does not diverge: an offset flight when the largest position error |x - x_d|, "
         "|y - y_d|, |z - z_d| over its second half (the final state included) is at most " + fmt(o.growth_limit, "%g") +
         " times that over its first half (scale-free: an undamped oscillation survives; convergence is judged apart, "
         "F20), an x-move flight when over its last " + fmt(o.window_s, "%g") + " s (up to t_N) every position error "
         "stays below " + fmt(o.tolerance_m, "%g") + " m. Offset flights add the offset to the scenario's initial state and last " +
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

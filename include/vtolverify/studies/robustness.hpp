#pragma once
// Robustness of the closed loop: how far from the paper's gentle flight each gain set still
// brings the vehicle to its reference, on the true plant and on the Euler model.
//
// Why: with gains (84)/(86), lambda_x2 = lambda_y2 = 1e-4, the linearised cascade
// x -> theta_d (25) -> theta is an oscillator of about sqrt(g lambda_x1) rad/s with a damping
// ratio of order 1e-4, and the torque limit (tau_max = 2 N m against I_y = 3.0671 kg m^2)
// bounds theta's acceleration to 0.65 rad/s^2. Its region of attraction is therefore small;
// Theorems 1-2 treat the sliding channels (z, phi, theta, psi) only, not this outer loop.
//
// Survival. A flight survives when simulate() ends with status ok (no attitude_singularity,
// divergence, solver failure or non-finite state) and
//   - offset flights: it does not diverge. The largest position error |x - x_d|, |y - y_d|,
//     |z - z_d| over the flight's second half (t > t_N / 2, the final state included) is at
//     most growth_limit (default 2) times that over its first half. Each half holds 2.5
//     periods 2 pi / sqrt(g lambda_x1) = 2.0 s of the outer oscillation, so the test does not
//     depend on its phase. The rule is scale-free: an undamped oscillation keeps its amplitude
//     and survives at any offset until the flight diverges or fails, so the edge found is the
//     edge of non-divergence, independent of the offsets' thresholds (an absolute tolerance
//     of 0.1 m, the old rule, equal to the small offset of F20, made that verdict circular);
//   - x-move flights: over its last window_s (default 2.5 s, more than one period), including
//     the final state at t_N, every position error stays below tolerance_m (default 0.1 m:
//     2 % of the 5 m horizontal move): the vehicle has settled after the move.
// Convergence is a separate question, asked at the small offsets themselves (F20): each
// (gains, plant, offset quantity) is flown at the smallest searched t_s at small_offset_scales
// (0.8, 1, 1.2: the sensitivity table's scales of small_offset_scale) times small_disturbance
// (CVODE on the true plant), and its two halves' errors are recorded (SmallOffsetFlight);
// findings.cpp judges them: diverging, converging, or bounded without converging.
// The flights use the DTQSMC (tanh) with the base scenario's feed-forward, the gain set and
// t_s of the search, on the hybrid plant (one RK4 step per sample interval, the flights that
// decide the outcome confirmed on CVODE: RobustEdge) or on the Euler model (19)-(24);
// disturbances and everything else as in the base scenario.
//
// Quantities searched (per gain set, plant and t_s):
//   - an initial offset added to one state of the base scenario's initial state: x, y (m),
//     x_dot, y_dot (m/s), theta, phi (rad); positive offsets only (the disturbances are not
//     symmetric, so the negative side may differ). The flight lasts flight_s (default 10 s,
//     five periods of the ~2 s outer oscillation: offsets beyond the edge end in an
//     attitude singularity within 4-7 s, measured);
//   - the duration D of the x move: every segment of the mission's x axis is scaled in time
//     about the first segment's start t0 by D / D0 (D0 the first segment's duration, 27 s on
//     the paper's mission), so the first move takes D; the flight lasts until the scaled x
//     plan ends plus settle_s (default 10 s). The other axes keep their timing.
//
// Search (find_edge). A predicate survives(v) is evaluated at a `good` end and a `bad` end of
// a bracket (for offsets good < bad, for durations good > bad). Both ends are flown first: if
// the good end fails the whole bracket fails (all_fail), if the bad end survives it all
// survives (all_survive); no edge is reported then. Otherwise the bracket [g, b], g survived
// and b failed, is halved on a log scale (the geometric mean) until max(g,b)/min(g,b) <=
// 1 + resolution; the result is the final pair (survived edge, failed edge). Bisection assumes
// survival is monotone in v; the assumption is checked at three points between the good end
// and the survived edge, v = good + f (survived - good), f = 0.25, 0.5, 0.75: a failure there
// marks the search "not monotone" (the reported edge is then only the edge of the bracket
// followed, not the edge of the region). Within the final bracket survival may alternate at
// a finer scale than the resolution (measured, (84) on the hybrid plant: theta(0) = 0.0228 rad
// fails, 0.02285 survives, 0.0229 fails): the reported pair are two flights, one of each
// outcome, and the edge is known to the resolution only.
//
// Cost: a search takes 2 + ceil(log2(ln(bad/good) / ln(1 + resolution))) + 3 flights (12 for
// a bracket of 1000 at 10 %). The searches are independent. They fly in SIMD lanes
// (analysis/lanes/lanes.hpp): each of the report's threads takes up to one vector's worth of
// searches on one plant kind and flies the next probe of each in one vector, so a lane is
// one search's flight. A lane flight equals simulate() with IntegratorKind::rk4 (or the
// Euler model) bit for bit, so the searches and their outcomes are those of one flight at a
// time; only the CVODE flights are flown one at a time.
#include <functional>
#include <iterator>
#include <limits>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "vtolverify/model/scenario.hpp"
#include "vtolverify/sim/trajectory.hpp"

namespace vtol {

struct ReportData;

// ---- The search, independent of what is flown -------------------------------------------

struct Probe {
  bool survived = false;
  std::string status;  // how the flight ended: "ok", or why it did not survive
  // Offset flights: the largest position error over the first and the second half (m; NaN
  // where not judged on them: a failed flight, an x move).
  double first = std::numeric_limits<double>::quiet_NaN(), last = std::numeric_limits<double>::quiet_NaN();
};

enum class EdgeOutcome { bracketed, all_survive, all_fail };
const char* to_string(EdgeOutcome o);
inline std::ostream& operator<<(std::ostream& os, EdgeOutcome o) { return os << to_string(o); }

struct EdgeCheck {
  double value = 0.0;
  Probe probe;
};

struct EdgeSearch {
  EdgeOutcome outcome = EdgeOutcome::all_fail;
  double good = 0.0, bad = 0.0;  // the bracket's ends as given
  double resolution = 0.0;       // relative: the final |failed / survived - 1| is at most this
  double survived = 0.0;         // bracketed: the survived edge; all_survive: `bad`; all_fail: unset (NaN)
  double failed = 0.0;           // bracketed: the failed edge; all_fail: `good`; all_survive: unset (NaN)
  std::string failed_status;     // how the flight at `failed` ended ("" if none failed)
  std::vector<EdgeCheck> checks; // the monotonicity checks (bracketed only)
  bool monotone = true;          // every check survived
  int flights = 0;               // evaluations of the predicate
};

/// The search of find_edge, one question at a time: next() is the value to fly next (none
/// once the search is over), record() takes its verdict. run_robustness asks up to one SIMD
/// vector's worth of searches their next values and flies them together.
class EdgeBisection {
 public:
  /// Throws std::invalid_argument on a bad bracket or resolution (find_edge).
  EdgeBisection(double good, double bad, double resolution);
  std::optional<double> next() const;
  void record(const Probe& p);  // the verdict at *next()
  bool done() const { return step_ == Step::done; }
  const EdgeSearch& result() const { return e_; }

 private:
  enum class Step { good, bad, halve, check, done };
  void halve_or_check();  // after a verdict inside the bracket [g_, b_]
  Step step_ = Step::good;
  double g_ = 0.0, b_ = 0.0, v_ = 0.0;  // the bracket followed; the value asked
  std::string b_status_;
  EdgeSearch e_;
};

/// Bisects `survives` between `good` and `bad` (both > 0, distinct) to a relative
/// `resolution` (> 0) as the header describes. Throws std::invalid_argument on a bad bracket.
EdgeSearch find_edge(const std::function<Probe(double)>& survives, double good, double bad, double resolution);

// ---- What is flown ----------------------------------------------------------------------

enum class RobustQuantity { x, x_dot, theta, y, y_dot, phi, x_move };
inline constexpr RobustQuantity kRobustQuantities[] = {RobustQuantity::x,     RobustQuantity::x_dot,
                                                       RobustQuantity::theta, RobustQuantity::y,
                                                       RobustQuantity::y_dot, RobustQuantity::phi,
                                                       RobustQuantity::x_move};

struct RobustQuantityInfo {
  const char* name;     // "x", ..., "x_move"
  const char* unit;     // m, m/s, rad, s
  const char* meaning;  // for the report
  int state = -1;       // index into StateVec of the offset; -1 for x_move
  double good, bad;     // the default bracket (x_move: good is replaced by the mission's D0)
};
const RobustQuantityInfo& info(RobustQuantity q);

/// A physically small disturbance of quantity q, the threshold of the whole-loop stability
/// finding: 0.1 m (below a satellite fix's error), 0.1 m/s (a light gust's push), 0.05 rad
/// (about 3 degrees, a level-sensor's error); 0 for x_move (no threshold).
double small_disturbance(RobustQuantity q);

struct RobustnessOptions {
  bool enabled = true;
  std::vector<std::string> gains = {"paper84", "paper86"};  // presets searched
  std::vector<PlantKind> plants = {PlantKind::hybrid, PlantKind::euler};
  std::vector<RobustQuantity> quantities = {std::begin(kRobustQuantities), std::end(kRobustQuantities)};
  std::vector<double> ts = {0.001};  // s: the sample times searched
  double resolution = 0.1;           // relative width of the final bracket
  double flight_s = 10.0;            // s: length of an offset flight
  double settle_s = 10.0;            // s: flown after the end of the scaled x move
  double growth_limit = 2.0;         // offset flights: second half's largest error / first half's, at most
  double tolerance_m = 0.1;          // m: x-move flights: largest position error of a surviving flight ...
  double window_s = 2.5;             // s: ... over its last window_s
  std::vector<double> small_offset_scales = {0.8, 1.0, 1.2};  // F20's flights at the small offsets (header)
  double move_bad_s = 0.5;           // s: the bracket's short end for the x move
};

/// How a finished flight of quantity q ends against the survival definition (header): `t`
/// flown on `s`.
Probe judge_flight(const Scenario& s, const Trajectory& t, const RobustnessOptions& o, RobustQuantity q);

/// The flight of one probe: `cell` (gains, t_s, plant already set) with offset `v` added to
/// the initial state (offset quantities) or with the x move lasting `v` s (x_move), and its T.
Scenario robust_scenario(const Scenario& cell, RobustQuantity q, double v, const RobustnessOptions& o);

/// Duration of the first x segment of `s`'s mission (s), 0 if the x axis never moves.
double x_move_duration(const Scenario& s);

struct RobustEdge {
  std::string gains;
  double ts = 0.0;
  PlantKind plant = PlantKind::hybrid;
  RobustQuantity quantity = RobustQuantity::x;
  EdgeSearch search;
  // Hybrid plant: the search flies one RK4 step per sample interval (the campaigns' method);
  // the flights that decide its outcome (both ends of the final bracket, or the end that
  // all flights share) are flown again on CVODE, the reference integrator. `confirmed`: CVODE
  // agrees with every one of them; where it does not, the whole search is repeated on CVODE
  // and `confirmed` stays false. cvode_flights counts the CVODE flights. Euler: both unset.
  bool confirmed = false;
  int cvode_flights = 0;
  double wall_s = 0.0;
};

// One flight at a small offset (header, "Convergence"): scale x small_disturbance(quantity).
struct SmallOffsetFlight {
  std::string gains;
  double ts = 0.0;
  PlantKind plant = PlantKind::hybrid;
  RobustQuantity quantity = RobustQuantity::x;
  double scale = 1.0, value = 0.0;  // value in the quantity's unit
  Probe probe;                      // survived: did not diverge; first, last: the halves' errors (m)
};

struct RobustnessData {
  RobustnessOptions options;
  std::vector<RobustEdge> edges;  // the finished searches, in plan order
  std::vector<SmallOffsetFlight> small_offsets;  // in plan order
  std::size_t planned = 0;
  bool interrupted = false;       // a search was stopped by SIGINT/SIGTERM (dropped whole)
  double wall_s = 0.0;
};

/// Every search for `base` over options.gains x plants x ts x quantities (by default
/// {paper84, paper86} x {hybrid, euler} x {0.001 s} x all seven), on `jobs` threads. Stops handing out searches on SIGINT/SIGTERM.
RobustnessData run_robustness(const Scenario& base, const RobustnessOptions& o, int jobs, bool progress);

/// The finished search of one key, or nullptr.
const RobustEdge* find_edge_result(const RobustnessData& r, const std::string& gains, double ts, PlantKind plant,
                                   RobustQuantity q);

}  // namespace vtol

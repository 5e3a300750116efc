#include "vtolverify/analysis/searches/tuning.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <utility>

#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>

#include "vtolverify/analysis/proofs/certificate.hpp"
#include "vtolverify/analysis/proofs/interval.hpp"
#include "vtolverify/analysis/linear/margins.hpp"
#include "vtolverify/io/interrupt.hpp"

namespace vtol {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kK1Gap = 1e-6;      // |k1| below this is outside the box (header)
constexpr double kK2Decades = 7.0;   // log10 k2 spans this many decades below k2_max
constexpr double kPenalty = 1e9;     // every infeasible fitness is above it
constexpr double kFeasibleCap = 1e8; // feasible fitness values are capped below the penalty
constexpr int kPopulation = 16;      // CMA-ES population (default 4 + 3 ln n is 6..7 for n = 2, 3)

// The conditions that do not depend on the gains (actuator limits against d).
bool limit_condition(const std::string& id) {
  return id == "hover_thrust" || id == "disturbance_thrust" || id == "torque_authority";
}

std::string describe(const Condition& c) {
  char buf[160];
  if (c.limit) {
    std::snprintf(buf, sizeof buf, "%s.%s (%.6g %s %.6g fails)", c.channel.c_str(), c.id.c_str(), c.value,
                  c.relation.c_str(), *c.limit);
  } else {
    std::snprintf(buf, sizeof buf, "%s.%s (undefined)", c.channel.c_str(), c.id.c_str());
  }
  return buf;
}

Scenario with_gains(const Scenario& s, int ch, double lambda, double k1, double k2) {
  Scenario c = s;
  c.controller.gains.lambda[ch] = lambda;
  c.controller.gains.k1[ch] = k1;
  c.controller.gains.k2[ch] = k2;
  return c;
}

// The counted conditions of channel `ch` failing at the scenario's gains, into p. The
// cascades phi and theta close are the outer search's (search_axis).
void add_failures(const Scenario& s, int ch, TunePoint& p) {
  for (const Condition& c : check_gains(s)) {
    if (c.pass || c.channel != kChannelNames[ch]) continue;
    if (!decides_admissibility(c, s.controller.type, LoopModel::zoh, AdmissibilityScope::whole_loop)) continue;
    p.violation += 1.0 + (c.limit ? std::abs(c.margin) / std::max(1.0, std::abs(*c.limit)) : 1.0);
    if (p.failing.empty()) p.failing = describe(c);
  }
}

void add_failure(TunePoint& p, double distance, const std::string& what) {
  p.violation += 1.0 + distance;
  if (p.failing.empty()) p.failing = what;
}

// The requirements a channel's own loop must meet (model/requirements.hpp): its radius, and
// for tanh its delay and gain margins (margins.hpp; sgn has no linearisation).
void add_requirement_failures(const Scenario& s, int ch, double rho, bool sgn, TunePoint& p) {
  const Requirements& r = s.requirements;
  if (rho > r.spectral_radius) {
    char buf[120];
    std::snprintf(buf, sizeof buf, "requirements.spectral_radius (%s radius %.6g > %.6g)", kChannelNames[ch], rho,
                  r.spectral_radius);
    add_failure(p, (rho - r.spectral_radius) / r.spectral_radius, buf);
  }
  if (sgn) return;
  const std::string m = margin_failure(s, ch, r);
  if (!m.empty()) add_failure(p, 1.0, "requirements.delay_margin or gain_margin (" + m + ")");
}

// The outer search (header): (lambda_1, lambda_2) of one axis, log10 of each in
// [kOuterLogLo, kOuterLogHi].
constexpr double kOuterLogLo = -3.0, kOuterLogHi = 1.0;

Scenario with_outer(const Scenario& s, CascadeAxis axis, double l1, double l2) {
  Scenario c = s;
  Gains& g = c.controller.gains;
  (axis == CascadeAxis::x ? g.lambda_x1 : g.lambda_y1) = l1;
  (axis == CascadeAxis::x ? g.lambda_x2 : g.lambda_y2) = l2;
  return c;
}

// The outer requirements at (l1, l2): their violation (0 when all hold) and the first failing;
// `held` (when given) gets the requirements that hold, of kOuterRequirements.
constexpr std::array<const char*, 3> kOuterRequirements = {"spectral_radius", "damping_ratio", "delay_margin or gain_margin"};

double outer_violation(const Scenario& c, CascadeAxis axis, std::string& failing, std::array<bool, 3>* held = nullptr) {
  const Requirements& r = c.requirements;
  const int loop = axis == CascadeAxis::x ? kLoopX : kLoopY;
  double v = 0.0;
  auto fail = [&](double distance, const std::string& what) {
    v += 1.0 + distance;
    if (failing.empty()) failing = what;
  };
  const double rho = perturbed_radius(c, loop, {}), zeta = cascade_damping(c, axis);
  char buf[160];
  const bool radius_ok = rho <= r.spectral_radius, damping_ok = zeta >= r.damping_ratio;
  if (!radius_ok) {
    std::snprintf(buf, sizeof buf, "requirements.spectral_radius (%s cascade radius %.6g > %.6g)", kMarginLoopNames[loop],
                  rho, r.spectral_radius);
    fail((rho - r.spectral_radius) / r.spectral_radius, buf);
  }
  if (!damping_ok) {
    std::snprintf(buf, sizeof buf, "requirements.damping_ratio (%s zeta %.4g < %.4g)", kMarginLoopNames[loop], zeta,
                  r.damping_ratio);
    fail((r.damping_ratio - zeta) / std::max(r.damping_ratio, 1e-300), buf);
  }
  // The margins only where the radius holds (a loop unstable as it stands has none).
  const std::string m = radius_ok || held ? margin_failure(c, loop, r) : "";
  if (!m.empty()) fail(1.0, "requirements.delay_margin or gain_margin (" + m + ")");
  if (held) *held = {radius_ok, damping_ok, m.empty()};
  return v;
}

// The reference outer design the inner phi and theta searches are held to (header): the
// continuous-time critically damped pair s^2 + g l2 s + g l1 = 0 with the decay rate 1.1 times
// the radius requirement's -ln(rho_max) / t_s (at least kReferenceDecay), so that the outer
// search has a feasible start.
constexpr double kReferenceDecay = 0.5;  // 1/s: where the radius requirement asks less (rho_max -> 1)

std::array<double, 2> reference_outer(const Scenario& s) {
  const double sigma = std::max(kReferenceDecay, -std::log(s.requirements.spectral_radius) / s.sim.t_s * 1.1);
  const double grav = s.model().g;
  const double l2 = 2.0 * sigma / grav;
  return {grav * l2 * l2 / 4.0, l2};
}

// The band of the header from a channel's sums: b = bound(n(b)), n(b) = t_s k2 (b - tanh b),
// iterated up from n = 0; V = Ball rounds each bound up (tune_band), V = double is the
// search's estimate (some 50 us a point, against some 7 ms in balls).
template <class V>
double band_from_sums(const channel::Sums& cs, double k2, double t_s, double d, bool sgn) {
  if (!cs.converged) return kInf;
  if (sgn) return channel::bound<V>(cs, {d, 0.0, t_s * k2, 0.0, 0.0})[0];
  double b = channel::bound<V>(cs, {d, 0.0, 0.0, 0.0, 0.0})[0];
  for (int i = 0; i < 100 && std::isfinite(b); ++i) {
    const double next = channel::bound<V>(cs, {d, 0.0, t_s * k2 * (b - std::tanh(b)), 0.0, 0.0})[0];
    if (next <= b * (1.0 + 1e-12)) return next;
    b = next;
  }
  return kInf;
}

// The certificate's linear part (channel_map.hpp) and its sums in floating point, for the
// search only; the chosen point's band is recomputed in balls (tune_band).
double band_estimate(const channel::Map<double>& m, double lambda, double k2, double t_s, double d, bool sgn) {
  const CertifyOptions o;
  if (!(channel::spectral_radius(m.a11, m.a12, m.a21, m.a22) < 1.0)) return kInf;
  return band_from_sums<double>(channel::sums(m, lambda, t_s, o.max_terms, o.tail_tolerance), k2, t_s, d, sgn);
}

}  // namespace

double tune_k2_max(const Scenario& s, int ch) {
  if (s.controller.type == ControllerType::dtqsmc) return 4.0 / s.sim.t_s;
  const Saturation& sat = s.controller.saturation;
  const double mg = s.plant.m * s.plant.g;
  const double inertia[kChannelCount] = {s.plant.m, s.plant.I_x, s.plant.I_y, s.plant.I_z};
  const double range = ch == kChZ ? std::min(sat.u_t_max - mg, mg - sat.u_t_min) : sat.tau_max;
  return range / inertia[ch];
}

double tune_band(double lambda, double k1, double k2, double t_s, double d, bool sgn, DesignModel design) {
  return band_from_sums<Ball>(channel_sums(lambda, k1, k2, t_s, sgn, CertifyOptions{}, design), k2, t_s, d, sgn);
}

TunePoint tune_point(const Scenario& s, int ch, double lambda, double k1, double k2, TuneObjective objective,
                     bool own_outer) {
  const Scenario c = with_gains(s, ch, lambda, k1, k2);
  const bool sgn = s.controller.type == ControllerType::dtsmc;
  const double t_s = s.sim.t_s;
  const DesignModel dm = s.controller.design_model;
  TunePoint p;
  add_failures(c, ch, p);
  if (std::abs(k1) < kK1Gap) add_failure(p, (kK1Gap - std::abs(k1)) / kK1Gap, "|k1| < 1e-6 (outside the search box)");
  const channel::Map<double> lm = channel::map<double>(lambda, k1, k2, t_s, sgn, dm);
  const double rho = channel::spectral_radius(lm.a11, lm.a12, lm.a21, lm.a22);
  if (sgn && !(rho < 1.0)) {
    add_failure(p, rho - 1.0, "the certificate's linear part (kappa = k1) has radius >= 1");
  }
  add_requirement_failures(c, ch, sgn ? rho : perturbed_radius(c, ch, {}), sgn, p);
  if (!sgn && own_outer && (ch == kChPhi || ch == kChTheta) && p.violation == 0.0) {  // at the scenario's outer gains
    const int loop = ch == kChTheta ? kLoopX : kLoopY;
    const double cascade = perturbed_radius(c, loop, {});
    if (!(cascade < stable_radius())) {
      add_failure(p, cascade - stable_radius(), std::string(kMarginLoopNames[loop]) + ".cascade_zoh_spectral_radius (" +
                                                    std::to_string(cascade) + " >= 1 at the scenario's outer gains)");
    }
  } else if (!sgn && (ch == kChPhi || ch == kChTheta) && p.violation == 0.0) {  // the cascade it closes, at the reference
    const CascadeAxis axis = ch == kChTheta ? CascadeAxis::x : CascadeAxis::y;
    const auto ref = reference_outer(c);
    Scenario at = with_outer(c, axis, ref[0], ref[1]);
    at.requirements.damping_ratio = 0.0;  // the reference is critically damped: the damping is the outer search's
    std::string failing;
    const double v = outer_violation(at, axis, failing);
    if (v > 0.0) add_failure(p, v, failing + " at the reference outer gains");
  }
  if (p.violation > 0.0) return p;
  if (objective == TuneObjective::margin) {
    p.objective = 1.0 - (sgn ? rho : spectral_radius(zoh_closed_loop(k1, k2, lambda, t_s, dm)));
  } else {
    p.objective = band_estimate(lm, lambda, k2, t_s, s.disturbance.bounds()[ch], sgn);
    if (!std::isfinite(p.objective)) {
      add_failure(p, 1.0, "the certificate's sums did not converge (radius too close to 1)");
      return p;
    }
  }
  p.feasible = true;
  return p;
}

namespace {

// Thrown out of the fitness when the budget is spent or a stop is requested.
struct SearchOver {};

// One channel's search: the box in normalised coordinates x in [0, 1]^n,
// x = ((k1 + 1) / 2, (log10 k2 - lo) / kK2Decades[, (lambda - lambda_lo) / (lambda_hi - lambda_lo)]).
struct TuneContext {
  Scenario s;
  int ch = 0;
  TuneOptions o;
  double log_k2_hi = 0, lambda_lo = 0, lambda_hi = 0, lambda0 = 0;
  double scale = 1;  // t_s d (t_s when d = 0): the band fitness is band / scale

  std::size_t dim() const { return o.free_lambda ? 3u : 2u; }
  std::array<double, 3> gains(const pagmo::vector_double& x) const {  // lambda, k1, k2
    const double lam = o.free_lambda ? lambda_lo + (lambda_hi - lambda_lo) * x[2] : lambda0;
    return {lam, -1.0 + 2.0 * x[0], std::pow(10.0, log_k2_hi - kK2Decades + kK2Decades * x[1])};
  }
  pagmo::vector_double coords(double lambda, double k1, double k2) const {
    auto unit = [](double v) { return std::clamp(v, 0.0, 1.0); };
    pagmo::vector_double x = {unit((k1 + 1.0) / 2.0),
                              unit(k2 > 0.0 ? (std::log10(k2) - log_k2_hi + kK2Decades) / kK2Decades : 0.0)};
    if (o.free_lambda) x.push_back(lambda_hi > lambda_lo ? unit((lambda - lambda_lo) / (lambda_hi - lambda_lo)) : 0.0);
    return x;
  }
};

// The best point so far, shared by every copy pagmo makes of the problem.
struct SearchState {
  int count = 0;
  bool found = false;
  std::array<double, 3> best{};   // lambda, k1, k2
  double best_fitness = kInf, best_objective = 0;
  double least_violation = kInf;
  std::string failing;
};

double fitness_of(const TuneContext& c, const TunePoint& p) {
  if (!p.feasible) return kPenalty * (1.0 + p.violation);
  const double f = c.o.objective == TuneObjective::band ? p.objective / c.scale : -p.objective;
  return std::min(f, kFeasibleCap);
}

// Evaluates one gain triple, counted against the budget, and records it.
double evaluate(const TuneContext& c, SearchState& st, const std::array<double, 3>& g) {
  if (st.count >= c.o.budget || stop_requested()) throw SearchOver{};
  ++st.count;
  const TunePoint p = tune_point(c.s, c.ch, g[0], g[1], g[2], c.o.objective, !c.o.outer);
  const double f = fitness_of(c, p);
  if (p.feasible && f < st.best_fitness) {
    st = {st.count, true, g, f, p.objective, 0.0, ""};
  } else if (!p.feasible && !st.found && p.violation < st.least_violation) {
    st.least_violation = p.violation;
    st.failing = p.failing;
  }
  return f;
}

struct TuneProblem {
  std::shared_ptr<const TuneContext> ctx;
  std::shared_ptr<SearchState> st;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const { return {evaluate(*ctx, *st, ctx->gains(x))}; }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    const std::size_t n = ctx ? ctx->dim() : 2u;
    return {pagmo::vector_double(n, 0.0), pagmo::vector_double(n, 1.0)};
  }
};

std::shared_ptr<const TuneContext> make_context(const Scenario& s, int ch, const TuneOptions& o) {
  auto c = std::make_shared<TuneContext>();
  c->s = s;
  c->ch = ch;
  c->o = o;
  c->log_k2_hi = std::log10(tune_k2_max(s, ch));
  c->lambda0 = s.controller.gains.lambda[ch];
  c->lambda_lo = c->lambda0 / 2.0;
  c->lambda_hi = std::max(c->lambda_lo, std::min(2.0 * c->lambda0, 1.99 / s.sim.t_s));  // an empty range: lambda_0 / 2
  const double d = s.disturbance.bounds()[ch];
  c->scale = s.sim.t_s * (d > 0.0 ? d : 1.0);
  return c;
}

// The initial population: the scenario's gains, (84)'s and (86)'s, then uniform points.
pagmo::population initial_population(const pagmo::problem& prob, const TuneContext& c, std::mt19937_64& rng) {
  pagmo::population pop(prob, 0u, static_cast<unsigned>(c.o.seed));
  const Gains& g = c.s.controller.gains;
  for (const Gains& h : {g, Gains::paper84(), Gains::paper86()}) {
    pop.push_back(c.coords(c.o.free_lambda ? h.lambda[c.ch] : c.lambda0, h.k1[c.ch], h.k2[c.ch]));
  }
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  while (pop.size() < static_cast<pagmo::population::size_type>(kPopulation)) {
    pagmo::vector_double x(c.dim());
    for (double& xi : x) xi = unit(rng);
    pop.push_back(x);
  }
  return pop;
}

// CMA-ES from the population's best, restarted (new step size, fresh points beside the
// best when it stalled) until the budget is spent.
void run_search(const std::shared_ptr<const TuneContext>& ctx, const std::shared_ptr<SearchState>& st) {
  const pagmo::problem prob{TuneProblem{ctx, st}};
  std::mt19937_64 rng(ctx->o.seed * 1000003ull + static_cast<unsigned>(ctx->ch));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  try {
    evaluate(*ctx, *st, {ctx->lambda0, ctx->s.controller.gains.k1[ctx->ch], ctx->s.controller.gains.k2[ctx->ch]});
    pagmo::population pop = initial_population(prob, *ctx, rng);
    for (unsigned restart = 0;; ++restart) {
      const auto gen = static_cast<unsigned>((ctx->o.budget - st->count) / kPopulation + 1);
      const pagmo::cmaes algo(gen, -1, -1, -1, -1, 0.3, 1e-12, 1e-9, false, true, ctx->o.seed + 7919u * restart);
      const int before = st->count;
      pop = algo.evolve(pop);
      if (st->count != before) continue;
      const auto keep = pop.best_idx();
      for (pagmo::population::size_type i = 0; i < pop.size(); ++i) {
        if (i == keep) continue;
        pagmo::vector_double x(ctx->dim());
        for (double& xi : x) xi = unit(rng);
        pop.set_x(i, x);
      }
    }
  } catch (const SearchOver&) {
  }
}

// The flat line (header): with the tanh law linear near its band, the linearised loop, its
// radius, margins and the band's linear part read k1 and k2 only through c = k1 - t_s k2, so
// the band is flat along c = c* but for the small tanh term. The choice along the line: the
// admissible point within kFlatTolerance of the band found that lies nearest the scenario's
// own (k1, log10 k2), in the search box's unit coordinates: the least change of the user's
// gains. kFlatSteps points of log10 k2 over the box are tried, and the search's own point.
constexpr double kFlatTolerance = 1e-3;
constexpr int kFlatSteps = 400;

void choose_on_flat_line(const Scenario& s, const TuneContext& ctx, ChannelTune& r) {
  const double t_s = s.sim.t_s, c_star = r.k1 - t_s * r.k2;
  const double best = tune_point(s, r.channel, r.lambda, r.k1, r.k2, TuneObjective::band, !ctx.o.outer).objective;
  const Gains& g0 = s.controller.gains;
  auto distance = [&](double k1, double k2) {
    const double dk1 = (k1 - g0.k1[r.channel]) / 2.0;
    const double dk2 = (std::log10(k2) - std::log10(std::max(g0.k2[r.channel], 1e-300))) / kK2Decades;
    return std::hypot(dk1, dk2);
  };
  double chosen_k1 = r.k1, chosen_k2 = r.k2, chosen_d = distance(r.k1, r.k2);
  double lo = r.k2, hi = r.k2;
  for (int j = 0; j <= kFlatSteps; ++j) {
    const double k2 = std::pow(10.0, ctx.log_k2_hi - kK2Decades + kK2Decades * j / kFlatSteps), k1 = c_star + t_s * k2;
    if (!(std::abs(k1) < 1.0)) continue;
    const TunePoint p = tune_point(s, r.channel, r.lambda, k1, k2, TuneObjective::band, !ctx.o.outer);
    if (!p.feasible || !(p.objective <= best * (1.0 + kFlatTolerance))) continue;
    lo = std::min(lo, k2);
    hi = std::max(hi, k2);
    if (distance(k1, k2) < chosen_d) {
      chosen_d = distance(k1, k2);
      chosen_k1 = k1;
      chosen_k2 = k2;
    }
  }
  r.flat = hi > lo;
  r.flat_k2_min = lo;
  r.flat_k2_max = hi;
  r.k1 = chosen_k1;
  r.k2 = chosen_k2;
}

ChannelTune search_channel(const Scenario& s, int ch, const TuneOptions& o) {
  ChannelTune r;
  r.channel = ch;
  for (const Condition& c : check_gains(s)) {  // limits no gains can change
    if (c.channel == kChannelNames[ch] && limit_condition(c.id) && !c.pass) {
      r.reason = describe(c);
      return r;
    }
  }
  const auto ctx = make_context(s, ch, o);
  const auto st = std::make_shared<SearchState>();
  run_search(ctx, st);
  r.feasible = st->found;
  if (!st->found) {
    r.reason = st->failing.empty() ? "no point evaluated" : st->failing;
    return r;
  }
  r.lambda = st->best[0];
  r.k1 = st->best[1];
  r.k2 = st->best[2];
  r.objective = st->best_objective;
  if (o.objective == TuneObjective::band && s.controller.type == ControllerType::dtqsmc) {
    choose_on_flat_line(s, *ctx, r);
  }
  if (o.objective == TuneObjective::band) {  // the search's estimate, recomputed in balls
    r.objective = tune_band(r.lambda, r.k1, r.k2, s.sim.t_s, s.disturbance.bounds()[ch],
                            s.controller.type == ControllerType::dtsmc, s.controller.design_model);
  }
  return r;
}

struct OuterProblem {
  std::shared_ptr<const std::function<double(const pagmo::vector_double&)>> f;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const { return {(*f)(x)}; }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const { return {{0.0, 0.0}, {1.0, 1.0}}; }
};

AxisTune search_axis(const Scenario& s, CascadeAxis axis, const TuneOptions& o) {
  AxisTune r;
  r.axis = axis == CascadeAxis::x ? 0 : 1;
  auto gains = [](const pagmo::vector_double& x) {
    return std::array<double, 2>{std::pow(10.0, kOuterLogLo + (kOuterLogHi - kOuterLogLo) * x[0]),
                                 std::pow(10.0, kOuterLogLo + (kOuterLogHi - kOuterLogLo) * x[1])};
  };
  auto coords = [](double l1, double l2) {
    auto unit = [](double l) { return std::clamp((std::log10(std::max(l, 1e-300)) - kOuterLogLo) / (kOuterLogHi - kOuterLogLo), 0.0, 1.0); };
    return pagmo::vector_double{unit(l1), unit(l2)};
  };
  // Objective: the gentlest loop, least lambda_1 (the attitude per metre of error), that meets
  // every requirement; every infeasible point is above kPenalty.
  auto st = std::make_shared<SearchState>();
  std::array<bool, 3> ever_held{};  // each requirement held at some point tried
  auto f = std::make_shared<std::function<double(const pagmo::vector_double&)>>([&, st](const pagmo::vector_double& x) {
    if (st->count >= o.budget || stop_requested()) throw SearchOver{};
    ++st->count;
    const auto g = gains(x);
    std::string failing;
    std::array<bool, 3> held{};
    const double v = outer_violation(with_outer(s, axis, g[0], g[1]), axis, failing, &held);
    for (std::size_t i = 0; i < held.size(); ++i) ever_held[i] = ever_held[i] || held[i];
    if (v > 0.0) {
      if (!st->found && v < st->least_violation) {
        st->least_violation = v;
        st->failing = failing;
      }
      return kPenalty * (1.0 + v);
    }
    const double fit = std::log10(g[0]);
    if (fit < st->best_fitness) *st = {st->count, true, {g[0], g[1], 0.0}, fit, fit, 0.0, ""};
    return fit;
  });
  const pagmo::problem prob{OuterProblem{f}};
  pagmo::population pop(prob, 0u, static_cast<unsigned>(o.seed));
  const Gains& g0 = s.controller.gains;
  // Seeds: the scenario's gains, (84)'s, a middle point and the reference (reference_outer).
  const auto ref = reference_outer(s);
  try {
    for (const auto& [l1, l2] : std::vector<std::pair<double, double>>{
             {axis == CascadeAxis::x ? g0.lambda_x1 : g0.lambda_y1, axis == CascadeAxis::x ? g0.lambda_x2 : g0.lambda_y2},
             {1.0, 1e-4}, {0.5, 0.5}, {ref[0], ref[1]}}) {
      pop.push_back(coords(l1, l2));
    }
    std::mt19937_64 rng(o.seed * 1000003ull + 17u + static_cast<unsigned>(r.axis));
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    while (pop.size() < static_cast<pagmo::population::size_type>(kPopulation)) pop.push_back({unit(rng), unit(rng)});
    for (unsigned restart = 0;; ++restart) {
      const auto gen = static_cast<unsigned>((o.budget - st->count) / kPopulation + 1);
      const pagmo::cmaes algo(gen, -1, -1, -1, -1, 0.3, 1e-12, 1e-9, false, true, o.seed + 7919u * restart);
      const int before = st->count;
      pop = algo.evolve(pop);
      if (st->count != before) continue;
      for (pagmo::population::size_type i = 0; i < pop.size(); ++i) {
        if (i != pop.best_idx()) pop.set_x(i, {unit(rng), unit(rng)});
      }
    }
  } catch (const SearchOver&) {
  }
  r.cut_short = stop_requested();
  r.feasible = st->found;
  if (!st->found) {  // a requirement that held nowhere binds; else their combination, closest first
    std::string never;
    for (std::size_t i = 0; i < ever_held.size(); ++i) {
      if (!ever_held[i]) never += std::string(never.empty() ? "" : ", ") + "requirements." + kOuterRequirements[i];
    }
    r.reason = !never.empty() ? never + " held at none of the " + std::to_string(st->count) + " gains tried (closest: " +
                                    st->failing + ")"
               : st->failing.empty() ? "no point evaluated"
                                     : "each requirement held somewhere but never all together; closest: " + st->failing;
    return r;
  }
  r.l1 = st->best[0];
  r.l2 = st->best[1];
  const Scenario c = with_outer(s, axis, r.l1, r.l2);
  r.damping = cascade_damping(c, axis);
  r.radius = perturbed_radius(c, axis == CascadeAxis::x ? kLoopX : kLoopY, {});
  return r;
}

}  // namespace

TuneResult tune(const Scenario& s, const TuneOptions& o) {
  TuneResult res;
  res.tuned = s;
  res.tuned.gains_preset = "tuned";
  res.feasible = true;
  for (int ch = 0; ch < kChannelCount; ++ch) {
    if (stop_requested()) {  // never searched: the scenario's own gains stay
      ChannelTune c;
      c.channel = ch;
      c.searched = false;
      c.reason = "not searched: interrupted";
      res.channels.push_back(c);
      res.feasible = false;
      continue;
    }
    ChannelTune c = search_channel(s, ch, o);
    c.cut_short = stop_requested();
    res.channels.push_back(c);
    res.feasible = res.feasible && c.feasible;
    if (c.feasible) res.tuned = with_gains(res.tuned, ch, c.lambda, c.k1, c.k2);
  }
  tune_outer(res, o);
  return res;
}

void tune_outer(TuneResult& res, const TuneOptions& o) {
  bool feasible = true;
  for (const ChannelTune& c : res.channels) feasible = feasible && c.feasible;
  for (CascadeAxis axis : {CascadeAxis::x, CascadeAxis::y}) {  // through the tuned inner loops
    if (!o.outer || stop_requested()) {
      AxisTune a;
      a.axis = axis == CascadeAxis::x ? 0 : 1;
      a.searched = false;
      a.reason = o.outer ? "not searched: interrupted" : "not searched: the scenario's outer gains kept";
      if (o.outer) feasible = false;
      res.axes[a.axis] = a;
      continue;
    }
    const AxisTune a = search_axis(res.tuned, axis, o);
    res.axes[a.axis] = a;
    feasible = feasible && a.feasible;
    if (a.feasible) res.tuned = with_outer(res.tuned, axis, a.l1, a.l2);
  }
  res.feasible = feasible;
  res.conditions = check_gains(res.tuned);
  res.requirements = loop_requirements(res.tuned, all_margins(res.tuned));
}

}  // namespace vtol

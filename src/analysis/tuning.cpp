#include "vtolverify/analysis/tuning.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <utility>

#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/types.hpp>

#include "vtolverify/analysis/certificate.hpp"
#include "vtolverify/analysis/interval.hpp"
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

// The counted conditions of channel `ch` failing at the scenario's gains, into p; for phi
// and theta also the ZOH radius of the cascade they close (y -> phi_d -> phi, x -> theta_d
// -> theta; outer_loop.hpp, errata E27), so that no tuned inner loop destabilises the outer.
bool outer_of(const Condition& c, int ch) {
  return c.id == "cascade_zoh_spectral_radius" &&
         ((ch == kChPhi && c.channel == "y") || (ch == kChTheta && c.channel == "x"));
}

void add_failures(const Scenario& s, int ch, TunePoint& p) {
  for (const Condition& c : check_gains(s)) {
    if (c.pass || (c.channel != kChannelNames[ch] && !outer_of(c, ch))) continue;
    if (!decides_admissibility(c, s.controller.type, LoopModel::zoh, AdmissibilityScope::whole_loop)) continue;
    p.violation += 1.0 + (c.limit ? std::abs(c.margin) / std::max(1.0, std::abs(*c.limit)) : 1.0);
    if (p.failing.empty()) p.failing = describe(c);
  }
}

void add_failure(TunePoint& p, double distance, const std::string& what) {
  p.violation += 1.0 + distance;
  if (p.failing.empty()) p.failing = what;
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

TunePoint tune_point(const Scenario& s, int ch, double lambda, double k1, double k2, TuneObjective objective) {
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
struct Context {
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

double fitness_of(const Context& c, const TunePoint& p) {
  if (!p.feasible) return kPenalty * (1.0 + p.violation);
  const double f = c.o.objective == TuneObjective::band ? p.objective / c.scale : -p.objective;
  return std::min(f, kFeasibleCap);
}

// Evaluates one gain triple, counted against the budget, and records it.
double evaluate(const Context& c, SearchState& st, const std::array<double, 3>& g) {
  if (st.count >= c.o.budget || stop_requested()) throw SearchOver{};
  ++st.count;
  const TunePoint p = tune_point(c.s, c.ch, g[0], g[1], g[2], c.o.objective);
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
  std::shared_ptr<const Context> ctx;
  std::shared_ptr<SearchState> st;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const { return {evaluate(*ctx, *st, ctx->gains(x))}; }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    const std::size_t n = ctx ? ctx->dim() : 2u;
    return {pagmo::vector_double(n, 0.0), pagmo::vector_double(n, 1.0)};
  }
};

std::shared_ptr<const Context> make_context(const Scenario& s, int ch, const TuneOptions& o) {
  auto c = std::make_shared<Context>();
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
pagmo::population initial_population(const pagmo::problem& prob, const Context& c, std::mt19937_64& rng) {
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
void run_search(const std::shared_ptr<const Context>& ctx, const std::shared_ptr<SearchState>& st) {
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
  if (o.objective == TuneObjective::band) {  // the search's estimate, recomputed in balls
    r.objective = tune_band(r.lambda, r.k1, r.k2, s.sim.t_s, s.disturbance.bounds()[ch],
                            s.controller.type == ControllerType::dtsmc, s.controller.design_model);
  }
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
  res.conditions = check_gains(res.tuned);
  return res;
}

}  // namespace vtol

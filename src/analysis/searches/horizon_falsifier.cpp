#include "vtolverify/analysis/searches/horizon_falsifier.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

#include "analysis/searches/signal_search.hpp"
#include "vtolverify/sim/simulator.hpp"

namespace vtol {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Carrier parameters per channel: a, f, phi, and mu for z (the modulation).
std::size_t carrier_params(int c) { return c == kChZ ? 4u : 3u; }

// What every flight of a search shares: the flight's base scenario and the signal's layout.
struct Layout {
  Scenario base;  // kinds table on every channel, T = T_h + t_s (the sample at T_h flown)
  long N = 0;     // samples flown, k = 0 .. N-1
  int W = 0;
  double omega_x = 0.0, omega_y = 0.0;  // sqrt(g lambda_x1), sqrt(g lambda_y1) (rad/s)
  std::array<double, 4> d{};
  std::array<long, 4> kstar{-1, -1, -1, -1};
  std::array<std::size_t, 4> offset{};  // channel c's first decision variable
  std::size_t n = 0;
  std::vector<double> sgn_theta, sgn_phi;  // of the calm flight, per sample (+1 at 0; 1 beyond it)
};

// T_h: the largest `until` of the certified channels (cert.T where one holds for all time),
// at most the scenario's T; 0 where nothing is certified.
double horizon_of(const Scenario& s, const Certificate& cert) {
  double T = 0.0;
  for (const ChannelCertificate& cc : cert.channels) {
    if (cc.band) T = std::max(T, std::isinf(cc.until) ? cert.T : cc.until);
  }
  return std::min(T, s.sim.T);
}

Layout make_layout(const Scenario& s, double T_h, int W) {
  Layout L;
  L.base = s;
  L.base.sim.T = T_h + s.sim.t_s;  // simulate logs t_k < T: one more sample reaches t_k = T_h
  L.N = L.base.sample_count();
  L.W = W;
  L.omega_x = std::sqrt(s.plant.g * s.controller.gains.lambda_x1);
  L.omega_y = std::sqrt(s.plant.g * s.controller.gains.lambda_y1);
  FalsifierOptions fo;
  fo.window = W;
  fo.calm = std::make_shared<const Trajectory>(falsifier_calm_flight(L.base));
  for (const Sample& m : fo.calm->samples) {
    L.sgn_theta.push_back(m.X[kTheta] < 0.0 ? -1.0 : 1.0);
    L.sgn_phi.push_back(m.X[kPhi] < 0.0 ? -1.0 : 1.0);
  }
  for (int c = 0; c < kChannelCount; ++c) {
    L.d[c] = s.disturbance.ch[c].bound();
    if (!(L.d[c] > 0.0)) continue;
    L.kstar[c] = std::min(falsifier_target_k(L.base, c, fo), L.N - 1);
    L.offset[c] = L.n;
    L.n += carrier_params(c) + static_cast<std::size_t>(W);
  }
  for (ChannelDisturbance& c : L.base.disturbance.ch) {
    const double d = c.bound();
    c = ChannelDisturbance{};
    c.kind = DistKind::table;
    c.amplitude = d;
  }
  return L;
}

// delta of decision vector x (the header's formula), every channel, rows k = 0 .. N-1.
std::shared_ptr<DisturbanceTable> signal_of(const Layout& L, const std::vector<double>& x) {
  auto table = std::make_shared<DisturbanceTable>();
  table->t_s = L.base.sim.t_s;
  table->source = "horizon falsifier witness";
  table->rows.assign(static_cast<std::size_t>(L.N), {0.0, 0.0, 0.0, 0.0});
  for (int c = 0; c < kChannelCount; ++c) {
    if (L.kstar[c] < 0) continue;
    const std::size_t o = L.offset[c], w = o + carrier_params(c);
    const double mu = c == kChZ ? x[o + 3] : 0.0;
    const std::vector<double>* mod = mu > 1.0 / 3.0 ? &L.sgn_theta : mu < -1.0 / 3.0 ? &L.sgn_phi : nullptr;
    // The oscillator the carrier drives: y through phi (and z's pump by sgn phi), x otherwise.
    const double omega0 = c == kChPhi || mod == &L.sgn_phi ? L.omega_y : L.omega_x;
    const double a = x[o], omega = omega0 * std::pow(4.0, x[o + 1]), phase = kPi * x[o + 2];
    const long first = L.kstar[c] - L.W;
    for (long k = 0; k < L.N; ++k) {
      double v;
      if (k >= first && k < L.kstar[c]) {
        v = x[w + static_cast<std::size_t>(k - first)];
      } else {
        v = a * (std::sin(omega * static_cast<double>(k) * L.base.sim.t_s + phase) >= 0.0 ? 1.0 : -1.0);
        if (mod) v *= static_cast<std::size_t>(k) < mod->size() ? (*mod)[static_cast<std::size_t>(k)] : 1.0;
      }
      table->rows[static_cast<std::size_t>(k)][c] = L.d[c] * std::clamp(v, -1.0, 1.0);  // admissible
    }
  }
  return table;
}

Scenario flight_of(const Layout& L, const std::vector<double>& x, IntegratorKind integrator) {
  Scenario f = L.base;
  f.disturbance.table = signal_of(L, x);
  f.sim.integrator = integrator;
  return f;
}

// The largest measured / nominal over the outer loop's quantities with a nominal above 0, and
// its name.
std::pair<double, std::string> excursion(const OuterEnvelope& m, const OuterEnvelope& nominal) {
  const std::pair<const char*, std::array<double, 2> OuterEnvelope::*> q[] = {
      {"e", &OuterEnvelope::e},   {"r", &OuterEnvelope::r},     {"r_dot", &OuterEnvelope::r_dot},
      {"d2", &OuterEnvelope::d2}, {"d2p", &OuterEnvelope::d2p}, {"p", &OuterEnvelope::p}};
  std::pair<double, std::string> worst{0.0, ""};
  for (const auto& [name, f] : q) {
    for (int i = 0; i < 2; ++i) {
      if (!((nominal.*f)[i] > 0.0)) continue;
      const double x = (m.*f)[i] / (nominal.*f)[i];
      if (x > worst.first) worst = {x, std::string(name) + (i == 0 ? " of phi_d" : " of theta_d")};
    }
  }
  return worst;
}

// J of one flight for the objective.
detail::Evaluation evaluate(const Certificate& cert, HorizonObjective obj, const Scenario& f, const Trajectory& tr) {
  if (tr.status == RunStatus::interrupted) return {0.0, false, true};
  if (obj == HorizonObjective::certificate) {
    const FlightRatio r = flight_ratio(cert, tr, f);
    return {r.ratio, r.failed, false};
  }
  return {excursion(measure_outer_envelope(tr, f), cert.nominal_outer).first, tr.status != RunStatus::ok, false};
}

// The header's seeds: the windows' linear optimum, then the pumps.
std::vector<std::vector<double>> seeds(const Layout& L) {
  std::vector<double> lin(L.n, 0.0);
  for (int c = 0; c < kChannelCount; ++c) {
    if (L.kstar[c] < 0) continue;
    const std::vector<double> w = zoh_linear_optimum(L.base, c, L.W);
    std::copy(w.begin(), w.end(), lin.begin() + static_cast<std::ptrdiff_t>(L.offset[c] + carrier_params(c)));
  }
  std::vector<double> neg = lin;
  for (double& v : neg) v = -v;
  // lin with channel c's carrier at a = 1, omega_0 4^f, phase 0 and modulation mu.
  auto pump = [&](std::initializer_list<int> channels, double f, double mu) {
    std::vector<double> x = lin;
    for (int c : channels) {
      if (L.kstar[c] < 0) continue;
      const std::size_t o = L.offset[c];
      x[o] = 1.0;
      x[o + 1] = f;
      if (c == kChZ) x[o + 3] = mu;
    }
    return x;
  };
  const double twice = 0.5;  // 4^0.5 = 2
  return {lin, neg, pump({kChZ}, 0.0, 1.0), pump({kChZ}, 0.0, -1.0), pump({kChZ}, twice, 1.0),
          pump({kChPhi, kChTheta}, 0.0, 0.0)};
}

void check_option(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("horizon falsifier: " + what);
}

}  // namespace

int horizon_population(const Scenario& s, const HorizonFalsifierOptions& o) {
  std::size_t n = 0;
  for (int c = 0; c < kChannelCount; ++c) {
    if (s.disturbance.ch[c].bound() > 0.0) n += carrier_params(c) + static_cast<std::size_t>(std::max(o.window, 0));
  }
  return detail::search_population(o.population, std::max<std::size_t>(n, 1));
}

const char* to_string(HorizonObjective o) {
  return o == HorizonObjective::certificate ? "certificate" : "outer excursion";
}

HorizonFalsifierResult falsify_horizon(const Scenario& s, const Certificate& cert, const HorizonFalsifierOptions& o) {
  const auto wall_start = std::chrono::steady_clock::now();
  const bool against_cert = o.objective == HorizonObjective::certificate;
  const double T_h = against_cert ? horizon_of(s, cert) : s.sim.T;
  check_option(T_h > 0.0, "the certificate certifies no channel: no bound to falsify");
  if (!against_cert) {
    const OuterEnvelope& n = cert.nominal_outer;
    check_option(n.e[0] > 0.0 || n.e[1] > 0.0 || n.r[0] > 0.0 || n.r[1] > 0.0,
          "the nominal flight's outer loop is at rest: no excursion to compare with");
  }
  check_option(o.window >= 1, "window must be at least 1 sample");
  check_option(o.trials >= 1 && o.threads >= 1, "trials and threads must be at least 1");
  const Layout L = make_layout(s, T_h, o.window);
  check_option(L.n > 0, "every disturbance bound d_c is 0: nothing to search");
  const int pop_size = detail::search_population(o.population, L.n);
  check_option(pop_size >= 5, "CMA-ES needs a population of at least 5, got " + std::to_string(pop_size));
  check_option(o.budget >= pop_size, "the budget (" + std::to_string(o.budget) + ") is below the population (" +
                                  std::to_string(pop_size) + ")");
  HorizonFalsifierResult r;
  r.objective = o.objective;
  r.horizon = T_h;
  r.dimension = L.n;
  r.target_k = L.kstar;
  r.threshold = against_cert ? 1.0 : 2.0;
  detail::SearchSpec spec;
  spec.dimension = L.n;
  spec.fly = [&](const std::vector<double>& x) {
    const Scenario f = flight_of(L, x, o.search);
    return evaluate(cert, o.objective, f, simulate(f));
  };
  spec.threshold = r.threshold;
  if (against_cert) spec.stop_at = 1.0;  // a flight out of the certificate: the proof is falsified
  spec.budget = o.budget;
  detail::Trials t = detail::run_trials(spec, o.seeded ? seeds(L) : std::vector<std::vector<double>>{}, pop_size,
                                        o.seed, o.trials, o.threads);
  r.trials = std::move(t.trials);
  r.falsification_rate = t.falsification_rate;
  r.median_simulations_to_falsify = t.median_simulations_to_falsify;

  const Scenario search_flight = flight_of(L, t.best_x, o.search);
  r.best_search = evaluate(cert, o.objective, search_flight, simulate(search_flight)).J;
  r.replay = flight_of(L, t.best_x, IntegratorKind::cvode);
  r.signal = *r.replay.disturbance.table;
  const Trajectory w = simulate(r.replay), fine = simulate(ladder_rung(r.replay));
  r.witness_status = w.status;
  r.witness = flight_ratio(cert, w, r.replay);
  const FlightRatio f = flight_ratio(cert, fine, r.replay);
  r.witness_fine = f.ratio;
  // Rungs that end differently estimate nothing: no lower end. Both infinite (a peak above 0
  // against a stated bound of 0): the lower end is infinite; one of them: no estimate.
  const double a = r.witness.ratio, b = f.ratio;
  r.witness_low = w.status != fine.status     ? 0.0
                  : std::isinf(a) && std::isinf(b) ? std::numeric_limits<double>::infinity()
                  : std::isinf(a) || std::isinf(b) ? 0.0
                                               : std::max(0.0, std::min(a, b) - std::abs(a - b));
  r.contradiction = (w.status == fine.status && r.witness.failed && f.failed) || r.witness_low > 1.0;
  const OuterEnvelope m = measure_outer_envelope(w, r.replay);
  std::tie(r.outer_to_nominal, r.outer_quantity) = excursion(m, cert.nominal_outer);
  // The enclosure holds at t_k < T_cert (where the proof ends short of T) or t_k <= T.
  const double enclosed = cert.T_cert < cert.T ? std::nextafter(cert.T_cert, 0.0) : cert.T_cert;
  r.outer_to_enclosure = cert.T_cert > 0.0 ? outer_ratio(measure_outer_envelope(w, r.replay, enclosed), cert.logged_outer()) : 0.0;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return r;
}

}  // namespace vtol

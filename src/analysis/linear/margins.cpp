#include "vtolverify/analysis/linear/margins.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>

#include <nlohmann/json.hpp>

#include "vtolverify/analysis/linear/admissibility.hpp"

namespace vtol {

namespace {

constexpr int kDelaySteps = 64;      // of [0, t_s) (header)
constexpr int kGainSteps = 64;       // geometric, each side of 1
constexpr double kGainFloor = 0.02;  // the gain grid's ends
constexpr double kGainCeiling = 50.0;
constexpr double kBisectRelative = 1e-6;
constexpr int kCheckPoints = 8;      // per side, in margin_failure

// The channel's loop (header): (e, e_dot) and, with a delay, w(k-1).
Eigen::MatrixXd channel_loop(const Scenario& s, int ch, const LoopPerturbation& p) {
  const Gains& G = s.controller.gains;
  const double t_s = s.sim.t_s, lam = G.lambda[ch], c = G.k1[ch] - t_s * G.k2[ch];
  const double gamma = 1.0 / design_factor(s.controller.design_model, lam, t_s);
  const PlantParams& hat = s.model();
  const double ratio[kChannelCount] = {hat.m / s.plant.m, hat.I_x / s.plant.I_x, hat.I_y / s.plant.I_y,
                                       hat.I_z / s.plant.I_z};
  // w = (w_e e + w_edot e_dot): the commanded error acceleration (rad/s^2 or m/s^2)
  const double w_e = gamma * lam * (c - 1.0) / t_s, w_edot = gamma * (c - 1.0 - t_s * lam) / t_s;
  const double k = ratio[ch] * p.input_gain, u = t_s - p.delay, u2 = u * u;
  const bool delayed = p.delay > 0.0;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(delayed ? 3 : 2, delayed ? 3 : 2);
  A(0, 0) = 1.0 + k * u2 / 2.0 * w_e;
  A(0, 1) = t_s + k * u2 / 2.0 * w_edot;
  A(1, 0) = k * u * w_e;
  A(1, 1) = 1.0 + k * u * w_edot;
  if (delayed) {
    A(0, 2) = k * (t_s * t_s - u2) / 2.0;
    A(1, 2) = k * p.delay;
    A(2, 0) = w_e;
    A(2, 1) = w_edot;
  }
  return A;
}

// The first point of `grid` (increasing distance from the nominal) at which stable(x) fails,
// bisected against the last stable one; nullopt when every point is stable.
std::optional<double> first_unstable(const std::function<bool(double)>& stable, const std::function<double(int)>& grid,
                                     int steps, double tolerance) {
  double good = grid(0);
  for (int j = 1; j <= steps; ++j) {
    const double x = grid(j);
    if (stable(x)) {
      good = x;
      continue;
    }
    double bad = x;
    while (std::abs(bad - good) > tolerance * std::max(std::abs(good), 1e-300)) {
      const double mid = 0.5 * (good + bad);
      (stable(mid) ? good : bad) = mid;
    }
    return bad;
  }
  return std::nullopt;
}

bool linearised(const Scenario& s) { return s.controller.type == ControllerType::dtqsmc; }

}  // namespace

double stable_radius() { return 1.0 - kMarginalRadius; }

Eigen::MatrixXd perturbed_loop(const Scenario& s, int loop, const LoopPerturbation& p) {
  if (loop == kLoopX) return cascade_map(s, CascadeAxis::x, LoopModel::zoh, p).A;
  if (loop == kLoopY) return cascade_map(s, CascadeAxis::y, LoopModel::zoh, p).A;
  return channel_loop(s, loop, p);
}

double perturbed_radius(const Scenario& s, int loop, const LoopPerturbation& p) {
  return spectral_radius(perturbed_loop(s, loop, p));
}

LoopMargins loop_margins(const Scenario& s, int loop) {
  LoopMargins m;
  m.loop = loop;
  m.radius = perturbed_radius(s, loop, {});
  m.evaluated = linearised(s);
  if (!m.evaluated || !(m.radius < stable_radius())) return m;
  const double t_s = s.sim.t_s;
  auto stable_at = [&](const LoopPerturbation& p) { return perturbed_radius(s, loop, p) < stable_radius(); };
  const auto delay = first_unstable([&](double tau) { return stable_at({1.0, tau}); },
                                    [&](int j) { return t_s * j / kDelaySteps; }, kDelaySteps - 1, kBisectRelative);
  m.delay_capped = !delay;
  m.delay = delay ? *delay : t_s;
  const auto low = first_unstable([&](double k) { return stable_at({k, 0.0}); },
                                  [](int j) { return std::pow(kGainFloor, static_cast<double>(j) / kGainSteps); },
                                  kGainSteps, kBisectRelative);
  m.low_capped = !low;
  m.gain_low = low ? *low : kGainFloor;
  const auto high = first_unstable([&](double k) { return stable_at({k, 0.0}); },
                                   [](int j) { return std::pow(kGainCeiling, static_cast<double>(j) / kGainSteps); },
                                   kGainSteps, kBisectRelative);
  m.high_capped = !high;
  m.gain_high = high ? *high : kGainCeiling;
  return m;
}

std::array<LoopMargins, kMarginLoopCount> all_margins(const Scenario& s) {
  std::array<LoopMargins, kMarginLoopCount> out;
  for (int l = 0; l < kMarginLoopCount; ++l) out[l] = loop_margins(s, l);
  return out;
}

std::string margin_failure(const Scenario& s, int loop, const Requirements& r) {
  const double t_s = s.sim.t_s;
  char buf[120];
  auto broken = [&](const LoopPerturbation& p, const char* what, double value) {
    if (perturbed_radius(s, loop, p) < stable_radius()) return false;
    std::snprintf(buf, sizeof buf, "%s: unstable at %s %.4g", kMarginLoopNames[loop], what, value);
    return true;
  };
  if (broken({}, "radius", perturbed_radius(s, loop, {}))) return buf;
  for (int j = 1; j <= kCheckPoints; ++j) {
    const double f = static_cast<double>(j) / kCheckPoints;
    if (r.delay_margin > 0.0 && broken({1.0, f * r.delay_margin * t_s}, "delay (t_s)", f * r.delay_margin)) return buf;
    const double lo = std::pow(r.gain_margin_low, f), hi = std::pow(r.gain_margin_high, f);
    if (broken({lo, 0.0}, "actuator gain", lo) || broken({hi, 0.0}, "actuator gain", hi)) return buf;
  }
  return "";
}

double cascade_damping(const Scenario& s, CascadeAxis axis) {
  const CascadeModes m = cascade_modes(cascade_map(s, axis, LoopModel::zoh).A, s.sim.t_s);
  return m.outer_found ? m.damping_ratio : 1.0;
}

namespace {

RequirementCheck judged(const char* key, const std::string& loop, double value, double required, bool at_least) {
  RequirementCheck c;
  c.key = key;
  c.loop = loop;
  c.value = value;
  c.required = required;
  c.relation = at_least ? ">=" : "<=";
  c.met = at_least ? value >= required : value <= required;
  const double scale = std::max(std::abs(required), 1e-300);
  c.slack = (at_least ? value - required : required - value) / scale;
  return c;
}

}  // namespace

std::vector<RequirementCheck> loop_requirements(const Scenario& s, const std::array<LoopMargins, kMarginLoopCount>& m) {
  const Requirements& r = s.requirements;
  std::vector<RequirementCheck> out;
  const double zx = cascade_damping(s, CascadeAxis::x), zy = cascade_damping(s, CascadeAxis::y);
  out.push_back(judged("damping_ratio", zx <= zy ? "x" : "y", std::min(zx, zy), r.damping_ratio, true));
  int worst_r = 0, worst_d = 0, worst_lo = 0, worst_hi = 0;
  for (int l = 1; l < kMarginLoopCount; ++l) {
    if (m[l].radius > m[worst_r].radius) worst_r = l;
    if (m[l].delay < m[worst_d].delay) worst_d = l;
    if (m[l].gain_low > m[worst_lo].gain_low) worst_lo = l;
    if (m[l].gain_high < m[worst_hi].gain_high) worst_hi = l;
  }
  out.push_back(judged("spectral_radius", kMarginLoopNames[worst_r], m[worst_r].radius, r.spectral_radius, false));
  const double t_s = s.sim.t_s;
  out.push_back(judged("delay_margin", kMarginLoopNames[worst_d], m[worst_d].delay / t_s, r.delay_margin, true));
  if (m[worst_d].delay_capped) out.back().note = "stable at every delay below one sample tried (the value is a floor)";
  out.push_back(judged("gain_margin_low", kMarginLoopNames[worst_lo], m[worst_lo].gain_low, r.gain_margin_low, false));
  if (m[worst_lo].low_capped) out.back().note = "stable down to the grid's end (the value is a ceiling)";
  out.push_back(judged("gain_margin_high", kMarginLoopNames[worst_hi], m[worst_hi].gain_high, r.gain_margin_high, true));
  if (m[worst_hi].high_capped) out.back().note = "stable up to the grid's end (the value is a floor)";
  if (!m[0].evaluated) {
    for (RequirementCheck& c : out) {
      c.evaluated = false;
      c.met = false;
      c.note = "not evaluated: the sgn law has no linearisation";
    }
  }
  return out;
}

bool requirements_met(const std::vector<RequirementCheck>& checks) {
  for (const RequirementCheck& c : checks) {
    if (!c.evaluated || !c.met) return false;
  }
  return true;
}

nlohmann::json to_json(const RequirementCheck& c) {
  return {{"key", c.key}, {"loop", c.loop}, {"value", c.evaluated ? nlohmann::json(c.value) : nlohmann::json(nullptr)},
          {"relation", c.relation}, {"required", c.required}, {"evaluated", c.evaluated}, {"met", c.met},
          {"slack", c.evaluated ? nlohmann::json(c.slack) : nlohmann::json(nullptr)}, {"note", c.note}};
}

const RequirementCheck* binding_requirement(const std::vector<RequirementCheck>& checks) {
  const RequirementCheck* best = nullptr;
  for (const RequirementCheck& c : checks) {
    if (c.evaluated && (!best || c.slack < best->slack)) best = &c;
  }
  return best;
}

}  // namespace vtol

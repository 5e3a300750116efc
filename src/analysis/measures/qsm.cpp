#include "vtolverify/analysis/measures/qsm.hpp"

#include <algorithm>
#include <cmath>

#include "analysis/measures/online.hpp"

namespace vtol {

namespace {

double g_map(ControllerType type, double k1, double k2, double t_s, double S) {
  return k1 * S - t_s * k2 * (type == ControllerType::dtqsmc ? std::tanh(S) : sgn(S));
}

// sup over 0 < S <= b of |g(S)| (g is odd, so this is the sup over |S| <= b). For tanh,
// g'(S) = k1 - t_s k2 sech^2 S is monotone in S > 0, so g has at most one critical point
// there, S* = acosh(sqrt(t_s k2 / k1)) where t_s k2 / k1 > 1; with g(0) = 0 the sup is at b
// or at S* < b. (g is flat at S*: the rounding of S* changes |g(S*)| to second order.)
double sup_abs_g(ControllerType type, double k1, double k2, double t_s, double b) {
  if (type == ControllerType::dtsmc) return std::max(t_s * k2, std::abs(k1 * b - t_s * k2));
  double best = std::abs(g_map(type, k1, k2, t_s, b));
  const double r = k1 != 0.0 ? t_s * k2 / k1 : 0.0;  // cosh^2 S* at the critical point
  if (r > 1.0) {
    const double s_star = std::acosh(std::sqrt(r));
    if (s_star < b) best = std::max(best, std::abs(g_map(type, k1, k2, t_s, s_star)));
  }
  return best;
}

}  // namespace

std::optional<double> sgn_band_closed_form(double k1, double k2, double t_s, double d) {
  if (!(k1 > -1.0 && k1 < 1.0 && k2 >= d)) return std::nullopt;
  return t_s * (k2 + d) / (1.0 + std::min(k1, 0.0));
}

std::optional<double> qsm_band(ControllerType type, double k1, double k2, double t_s, double d) {
  if (!(std::abs(k1) < 1.0) || !(t_s > 0.0)) return std::nullopt;
  if (type == ControllerType::dtsmc) {
    if (auto b = sgn_band_closed_form(k1, k2, t_s, d)) return b;
  }
  // Iterate the bound from well above any band of interest; for |k1| < 1 the iteration
  // contracts at rate ~|k1| for large b.
  double b = 1e3 * (1.0 + t_s * (std::abs(k2) + d));
  for (int it = 0; it < 100000; ++it) {
    const double next = sup_abs_g(type, k1, k2, t_s, b) + t_s * d;
    if (std::abs(next - b) <= 1e-14 * std::max(b, 1e-300)) return next;
    b = next;
  }
  return b;
}

double hold_term_epsilon(double lambda_z, double t_s, double acc_max, double jerk_max) {
  return 0.5 * t_s * t_s * (lambda_z * acc_max + jerk_max);
}

namespace {

double disturbance_rate_bound(const ChannelDisturbance& c) {
  switch (c.kind) {
    case DistKind::sine:
    case DistKind::cosine:
    case DistKind::random: return std::abs(c.amplitude) * std::abs(c.omega);
    case DistKind::worst:  // held over each step (the value at t_k, as on the Euler model)
    case DistKind::table:  // likewise
    case DistKind::none:
    case DistKind::constant: return 0.0;  // no rate within a step
  }
  return 0.0;
}

}  // namespace

HoldTermBound z_hold_term_bound(const Scenario& s) {
  constexpr double kDt = 1e-4;  // s: sampling of the mission
  const AxisPlan& z = s.mission.axes[2];
  const double T = s.sim.t_s * static_cast<double>(s.sample_count());
  HoldTermBound b;
  for (double i = 0.0; i * kDt <= T; i += 1.0) b.acc_max = std::max(b.acc_max, std::abs(z.at(i * kDt).acc));
  b.jerk_max = disturbance_rate_bound(s.disturbance.ch[kChZ]);  // the held thrust: no reference jerk
  b.epsilon = hold_term_epsilon(s.controller.gains.lambda[kChZ], s.sim.t_s, b.acc_max, b.jerk_max);
  return b;
}

std::optional<double> sampled_data_band(ControllerType type, double k1, double k2, double t_s, double d,
                                        double epsilon) {
  if (!(t_s > 0.0)) return std::nullopt;
  return qsm_band(type, k1, k2, t_s, d + epsilon / t_s);
}

// Reaching, max |S| after it and the share inside from the campaign rows' accumulator
// (analysis/measures/online.hpp), one pass for every channel; the sign alternations, which a row does
// not report, here.
std::array<QsmResult, kChannelCount> analyse_qsm(const Trajectory& traj,
                                                 const std::array<std::optional<double>, kChannelCount>& bands) {
  FlightSetup setup{bands, 1.0};  // t_s: no rate is read here
  const bool any = std::any_of(bands.begin(), bands.end(), [](const auto& b) { return b.has_value(); });
  const FlightStats f = any ? analyse_stored(traj, setup) : FlightStats{};
  std::array<QsmResult, kChannelCount> out;
  for (int ch = 0; ch < kChannelCount; ++ch) {
    QsmResult& r = out[ch];
    const FlightStats::Qsm& q = f.qsm[ch];
    r.channel = ch;
    r.band = bands[ch];
    r.verdict = to_string(bands[ch] ? q.verdict : QsmVerdict::no_band);
    if (!bands[ch] || !q.reaching_step) continue;
    r.reaching_step = q.reaching_step;
    r.max_abs_after_reaching = q.max_abs_after_reaching;
    r.inside_fraction = q.inside_fraction;
    const std::size_t first = static_cast<std::size_t>(*q.reaching_step), n = traj.samples.size();
    std::size_t alternations = 0;
    for (std::size_t k = first; k + 1 < n; ++k) {
      if (traj.samples[k].ctrl.S[ch] * traj.samples[k + 1].ctrl.S[ch] < 0.0) ++alternations;
    }
    const std::size_t count = n - first;
    r.sign_alternation_rate = count > 1 ? static_cast<double>(alternations) / static_cast<double>(count - 1) : 0.0;
  }
  return out;
}

QsmResult analyse_qsm(const Trajectory& traj, int ch, std::optional<double> band) {
  std::array<std::optional<double>, kChannelCount> bands{};
  bands[ch] = band;
  return analyse_qsm(traj, bands)[ch];
}

}  // namespace vtol

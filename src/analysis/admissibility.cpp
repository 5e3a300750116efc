#include "vtolverify/analysis/admissibility.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

namespace vtol {

Eigen::Matrix2d euler_closed_loop(double k1, double k2, double lambda, double t_s) {
  const double c = k1 - t_s * k2;
  Eigen::Matrix2d A;
  A << 1.0, t_s, lambda * (c - 1.0), c - t_s * lambda;
  return A;
}

Eigen::Matrix2d zoh_closed_loop(double k1, double k2, double lambda, double t_s) {
  const double c = k1 - t_s * k2;
  Eigen::Matrix2d A;
  A << 1.0 + t_s * lambda * (c - 1.0) / 2.0, t_s * (1.0 + c - t_s * lambda) / 2.0,
      lambda * (c - 1.0), c - t_s * lambda;
  return A;
}

double spectral_radius(const Eigen::Matrix2d& A) {
  return Eigen::EigenSolver<Eigen::Matrix2d>(A, false).eigenvalues().cwiseAbs().maxCoeff();
}

namespace {

// Builds a condition "value RELATION limit" and its signed margin.
Condition make(const std::string& channel, const std::string& id, const std::string& ref,
               const std::string& rel, double value, double limit, std::string note = {}) {
  Condition c{channel, id, ref, rel, value, limit, 0.0, false, std::move(note)};
  if (rel == "<" || rel == "<=") {
    c.margin = limit - value;
    c.pass = rel == "<" ? value < limit : value <= limit;
  } else if (rel == ">") {
    c.margin = value - limit;
    c.pass = value > limit;
  } else {  // "!="
    c.margin = std::abs(value - limit);
    c.pass = value != limit;
  }
  return c;
}

}  // namespace

std::vector<Condition> check_gains(const Scenario& s) {
  std::vector<Condition> out;
  const Gains& G = s.controller.gains;
  const double t_s = s.sim.t_s;
  const DistVec d = s.disturbance.bounds();
  const char* const eq_k[kChannelCount] = {"(34)", "(60)", "(61)", "(62)"};
  const char* const eq_lambda[kChannelCount] = {"(31)", "(51)", "(52)", "(53)"};
  const char* const eq_surface[kChannelCount] = {"(34)", "(60)", "(61)", "(62)"};
  const double inertia[kChannelCount] = {0.0, s.plant.I_x, s.plant.I_y, s.plant.I_z};

  for (int c = 0; c < kChannelCount; ++c) {
    const std::string ch = kChannelNames[c];
    const double k1 = G.k1[c], k2 = G.k2[c], lam = G.lambda[c];
    if (k1 < 1.0) {
      out.push_back(make(ch, "k2_lower_bound", eq_k[c], ">", k2, d[c] * (1.0 + k1) / (1.0 - k1),
                         "worst case of S(k+2), (40)/(78)-(80)"));
    } else {
      Condition cond{ch, "k2_lower_bound", eq_k[c], ">", k2, std::nullopt, 0.0, false,
                     "undefined: the bound d (1 + k1) / (1 - k1) needs k1 < 1"};
      out.push_back(cond);
    }
    out.push_back(make(ch, "k2_ts_bound", eq_k[c], ">", (t_s * k2 - k1) / t_s, d[c],
                       "worst case of S(k+1), (41)/(81)-(83)"));
    if (c == kChZ) {
      out.push_back(make(ch, "k1_theorem", "Theorem 1", "<", k1, -1.0, "as stated in Theorem 1 (errata E10)"));
      out.push_back(make(ch, "k1_proof", "proof of Theorem 1", "<", k1, 1.0, "as used in the proof (errata E10)"));
    } else {
      out.push_back(make(ch, "k1_theorem", "Theorem 2", "<", k1, 1.0));
    }
    out.push_back(make(ch, "k1_nonzero", eq_k[c], "!=", k1, 0.0));
    out.push_back(make(ch, "lambda_positive", eq_surface[c], ">", lam, 0.0));
    out.push_back(make(ch, "lambda_convergence", eq_lambda[c], "<", std::abs(1.0 - t_s * lam), 1.0,
                       "|1 - t_s lambda| < 1, i.e. 0 < t_s lambda < 2 (errata E15)"));
    // t_s lambda = 1 is deadbeat (1 - t_s lambda = 0), not alternating: compare with a
    // relative allowance of 1e-12 for the rounding of the product.
    {
      Condition m = make(ch, "lambda_monotone", eq_lambda[c], "<=", t_s * lam, 1.0,
                         "t_s lambda <= 1: e(k) does not alternate in sign (1 is deadbeat; errata E15)");
      m.pass = t_s * lam <= 1.0 + 1e-12;
      out.push_back(m);
    }
    out.push_back(make(ch, "euler_spectral_radius", "sampled-data", "<",
                       spectral_radius(euler_closed_loop(k1, k2, lam, t_s)), 1.0,
                       "linearised law on the Euler model"));
    out.push_back(make(ch, "zoh_spectral_radius", "sampled-data", "<",
                       spectral_radius(zoh_closed_loop(k1, k2, lam, t_s)), 1.0,
                       "linearised law on the double integrator under zero-order hold"));
    // The sgn law (35), (63)-(65) switches its input by b^-1 k2 every step; where that
    // exceeds the actuator limit the reaching law (36), (66)-(68) is never in force.
    // Evaluated for the conventional DTSMC only (tanh S is small near the surface).
    if (s.controller.type == ControllerType::dtsmc) {
      const double need = c == kChZ ? s.plant.m * k2 : inertia[c] * k2;
      const double have = c == kChZ ? s.controller.saturation.u_t_max - s.plant.m * s.plant.g
                                    : s.controller.saturation.tau_max;
      out.push_back(make(ch, "switching_authority", "(35), (63)-(65)", "<=", need, have,
                         c == kChZ ? "m k_z2: thrust switching step within the margin above hover"
                                   : "I k2: torque switching step within the torque limit"));
    }
    if (c == kChZ) {
      const double umax = s.controller.saturation.u_t_max;
      out.push_back(make(ch, "hover_thrust", "section IV", "<=", s.plant.m * s.plant.g, umax,
                         "m g within the thrust limit"));
      out.push_back(make(ch, "disturbance_thrust", "section IV", "<=", s.plant.m * (s.plant.g + d[c]), umax,
                         "m (g + d_z): hover against the worst disturbance"));
    } else {
      out.push_back(make(ch, "torque_authority", "section IV", "<=", inertia[c] * d[c],
                         s.controller.saturation.tau_max, "I d: torque needed to cancel the worst disturbance"));
    }
  }
  out.push_back(make("x", "lambda_x1_positive", "(26)", ">", G.lambda_x1, 0.0));
  out.push_back(make("x", "lambda_x2_positive", "(26)", ">", G.lambda_x2, 0.0));
  out.push_back(make("y", "lambda_y1_positive", "(25)", ">", G.lambda_y1, 0.0));
  out.push_back(make("y", "lambda_y2_positive", "(25)", ">", G.lambda_y2, 0.0));
  return out;
}

nlohmann::json to_json(const Condition& c) {
  return {{"channel", c.channel}, {"id", c.id}, {"reference", c.reference},
          {"relation", c.relation}, {"value", c.value},
          {"limit", c.limit ? nlohmann::json(*c.limit) : nlohmann::json(nullptr)},
          {"margin", c.limit ? nlohmann::json(c.margin) : nlohmann::json(nullptr)},
          {"pass", c.pass}, {"note", c.note}};
}

bool decides_admissibility(const Condition& c, ControllerType controller, LoopModel model) {
  if (c.id == "k1_theorem" && c.channel == "z") return false;  // as printed; the proof's k1_proof counts
  if (c.id == "lambda_monotone") return false;
  if (c.id == "euler_spectral_radius") return model == LoopModel::euler;
  if (c.id == "zoh_spectral_radius") return model == LoopModel::zoh;
  if (c.id == "switching_authority") return controller == ControllerType::dtsmc;
  return true;
}

namespace {

// Per channel index (0..3 the sliding channels, 4 all): whether every deciding condition
// holds at t_s, and the first one that does not.
struct TsCheck {
  std::array<bool, kChannelCount + 1> pass{};
  std::array<std::string, kChannelCount + 1> failing;
};

TsCheck check_at(const Scenario& base, LoopModel model, double t_s) {
  Scenario s = base;
  s.sim.t_s = t_s;
  TsCheck r;
  r.pass.fill(true);
  for (const Condition& c : check_gains(s)) {
    if (c.pass || !decides_admissibility(c, s.controller.type, model)) continue;
    const int ch = channel_index(c.channel);
    for (int i : {ch, static_cast<int>(kChannelCount)}) {  // ch == kChannelCount for x, y: all only
      if (r.pass[i]) r.failing[i] = c.channel + "." + c.id;
      r.pass[i] = false;
    }
  }
  return r;
}

// The edge between t_a (result `at_a` for channel i) and t_b (the other result), to `tol`.
double bisect_edge(const Scenario& s, LoopModel model, int i, double t_a, double t_b, bool at_a, double tol) {
  while (t_b - t_a > tol) {
    const double mid = 0.5 * (t_a + t_b);
    if (check_at(s, model, mid).pass[i] == at_a) t_a = mid;
    else t_b = mid;
  }
  return at_a ? t_a : t_b;  // the end of the passing side
}

}  // namespace

std::vector<TsAdmissibility> admissible_ts(const Scenario& s, LoopModel model, double t_min, double t_max,
                                           double step, double tol) {
  const long n = std::max<long>(1, static_cast<long>(std::ceil((t_max - t_min) / step - 1e-9)));
  std::vector<TsAdmissibility> out(kChannelCount + 1);
  for (int i = 0; i <= kChannelCount; ++i) out[i].channel = i < kChannelCount ? kChannelNames[i] : "all";
  std::array<std::optional<double>, kChannelCount + 1> open;  // start of the interval being built
  TsCheck prev;
  double t_prev = t_min;
  for (long k = 0; k <= n; ++k) {
    const double t = k == n ? t_max : t_min + static_cast<double>(k) * step;
    const TsCheck now = check_at(s, model, t);
    for (int i = 0; i <= kChannelCount; ++i) {
      if (k > 0 && now.pass[i] != prev.pass[i]) {
        const double edge = bisect_edge(s, model, i, t_prev, t, prev.pass[i], tol);
        if (prev.pass[i]) {
          out[i].admissible.push_back({*open[i], edge});
          if (out[i].first_failing.empty()) out[i].first_failing = now.failing[i];
          open[i].reset();
        } else {
          open[i] = edge;
        }
      }
      if (k == 0 && now.pass[i]) open[i] = t;
      if (k == 0 && !now.pass[i]) out[i].first_failing = now.failing[i];
    }
    prev = now;
    t_prev = t;
  }
  for (int i = 0; i <= kChannelCount; ++i) {
    if (open[i]) out[i].admissible.push_back({*open[i], t_max});
  }
  return out;
}

}  // namespace vtol

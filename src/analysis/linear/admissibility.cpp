#include "vtolverify/analysis/linear/admissibility.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <nlohmann/json.hpp>

#include "vtolverify/analysis/linear/channel_map.hpp"
#include "vtolverify/analysis/linear/outer_loop.hpp"

namespace vtol {

Eigen::Matrix2d euler_closed_loop(double k1, double k2, double lambda, double t_s, DesignModel design) {
  const double c = k1 - t_s * k2;
  Eigen::Matrix2d A;
  if (design == DesignModel::euler) {
    A << 1.0, t_s, lambda * (c - 1.0), c - t_s * lambda;
    return A;
  }
  const double g = 1.0 / design_factor(design, lambda, t_s);  // gamma (header)
  A << 1.0, t_s, g * lambda * (c - 1.0), 1.0 + g * (c - 1.0 - t_s * lambda);
  return A;
}

Eigen::Matrix2d zoh_closed_loop(double k1, double k2, double lambda, double t_s, DesignModel design) {
  const double c = k1 - t_s * k2;
  Eigen::Matrix2d A;
  if (design == DesignModel::euler) {
    A << 1.0 + t_s * lambda * (c - 1.0) / 2.0, t_s * (1.0 + c - t_s * lambda) / 2.0,
        lambda * (c - 1.0), c - t_s * lambda;
    return A;
  }
  const double g = 1.0 / design_factor(design, lambda, t_s);
  A << 1.0 + g * t_s * lambda * (c - 1.0) / 2.0, t_s + g * t_s * (c - 1.0 - t_s * lambda) / 2.0,
      g * lambda * (c - 1.0), 1.0 + g * (c - 1.0 - t_s * lambda);
  return A;
}

DiscretePlant discretise_double_integrator(double t_s, LoopModel model) {
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();  // [A_c B_c; 0 0] t_s
  M(0, 1) = t_s;
  M(1, 2) = t_s;
  Eigen::Matrix3d E = Eigen::Matrix3d::Identity();
  if (model == LoopModel::euler) {
    E += M;  // I + t_s [A_c B_c; 0 0]: one forward-Euler step
  } else {
    // exp(M) by its Taylor series; M is nilpotent (M^3 = 0), so the terms stop being zero
    // no later than M^2 / 2 and the loop ends on an exact result.
    Eigen::Matrix3d term = Eigen::Matrix3d::Identity();
    for (int n = 1; n <= 3 && !term.isZero(0.0); ++n) {
      term = term * M / static_cast<double>(n);
      E += term;
    }
  }
  return {E.topLeftCorner<2, 2>(), E.topRightCorner<2, 1>()};
}

Eigen::RowVector2d sliding_feedback(double k1, double k2, double lambda, double t_s, DesignModel design) {
  const double c = k1 - t_s * k2;
  const double g = 1.0 / design_factor(design, lambda, t_s);  // gamma (header)
  return Eigen::RowVector2d(lambda * (c - 1.0), c - 1.0 - t_s * lambda) * (g / t_s);
}

double spectral_radius(const Eigen::Matrix2d& A) { return channel::spectral_radius(A(0, 0), A(0, 1), A(1, 0), A(1, 1)); }

Eigen::MatrixXd zoh_closed_loop_flown(double k1, double k2, double lambda, double t_s, double delay,
                                      bool backward_difference, DesignModel design) {
  const int n = 2 + (delay > 0.0 ? 1 : 0) + (backward_difference ? 1 : 0);
  const int i_w = delay > 0.0 ? 2 : -1, i_ep = backward_difference ? n - 1 : -1;
  using Row = Eigen::RowVectorXd;
  auto unit = [n](int i) {
    Row r = Row::Zero(n);
    r[i] = 1.0;
    return r;
  };
  const double c = k1 - t_s * k2, D = delay * t_s, r = t_s - D;
  const Row e = unit(0), e_dot = unit(1);
  const Row e_hat_dot = backward_difference ? Row((e - unit(i_ep)) / t_s) : e_dot;
  const Row w = (lambda * (c - 1.0) * e + (c - 1.0 - t_s * lambda) * e_hat_dot) /
                (t_s * design_factor(design, lambda, t_s));
  const Row w_prev = delay > 0.0 ? unit(i_w) : Row::Zero(n);
  Eigen::MatrixXd A(n, n);
  A.row(0) = e + t_s * e_dot + (D * D / 2.0 + D * r) * w_prev + r * r / 2.0 * w;
  A.row(1) = e_dot + D * w_prev + r * w;
  if (delay > 0.0) A.row(i_w) = w;
  if (backward_difference) A.row(i_ep) = e;
  return A;
}

Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& A) { return Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues(); }

double spectral_radius(const Eigen::MatrixXd& A) { return eigenvalues(A).cwiseAbs().maxCoeff(); }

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

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// A spectral-radius condition rho < 1. A radius within rounding of 1 fails: it has no margin
// (the rule of every radius the suite judges, margins.hpp), and the note says so.
Condition radius_condition(const std::string& channel, const std::string& id, const std::string& ref,
                           double rho, const std::string& note) {
  const bool marginal = std::abs(rho - 1.0) <= kMarginalRadius;
  Condition c = make(channel, id, ref, "<", rho, 1.0,
                     marginal ? note + "; marginal: |lambda| = 1 within rounding (" + fmt(rho - 1.0) +
                                    "), counted as failing (no margin)"
                              : note);
  if (marginal) c.pass = false;
  return c;
}

// The cascade's conditions for one outer axis: the radius on each model and the ZOH damping.
void add_cascade(const Scenario& s, CascadeAxis axis, std::vector<Condition>& out) {
  const std::string ch = axis == CascadeAxis::x ? "x" : "y";
  const std::string ref = axis == CascadeAxis::x ? "(26), sampled-data" : "(25), sampled-data";
  const double t_s = s.sim.t_s;
  const CascadeModes eu = cascade_modes(cascade_map(s, axis, LoopModel::euler).A, t_s);
  const CascadeModes zo = cascade_modes(cascade_map(s, axis, LoopModel::zoh).A, t_s);
  auto pair_note = [](const CascadeModes& m) {
    return m.outer_found ? "outer pair Re(s) = " + fmt(m.decay_rate) + " 1/s, |s| = " + fmt(m.frequency) + " rad/s"
                         : std::string("no complex outer pair");
  };
  out.push_back(radius_condition(ch, "cascade_euler_spectral_radius", ref, eu.spectral_radius,
                                 "outer loop through the inner sliding loop on the Euler model; " + pair_note(eu)));
  out.push_back(radius_condition(ch, "cascade_zoh_spectral_radius", ref, zo.spectral_radius,
                                 "outer loop through the inner sliding loop under zero-order hold; " + pair_note(zo)));
  Condition d = make(ch, "cascade_damping_ratio", ref, ">", zo.damping_ratio, 0.0,
                     "information: zeta = -Re(s) / |s| of the outer pair under ZOH; " + pair_note(zo) +
                         (zo.outer_found ? ", amplitude x" + fmt(std::exp(zo.decay_rate)) + " per second" : ""));
  d.informational = true;
  if (!zo.outer_found) {
    d.limit.reset();
    d.margin = 0.0;
    d.pass = false;
  }
  out.push_back(d);
}

// The paper's printed condition where check_gains evaluates another (z.k1_proof is set
// where it is built): the erratum that says why.
void annotate_printed(Condition& c) {
  if (c.id == "k2_crossing") {
    c.printed = "k2 > d (1 + k1) / (1 - k1), the worst case taken with delta = -d";
    c.erratum = "E23";
  } else if (c.id == "lambda_convergence") {
    c.printed = "any lambda > 0";
    c.erratum = "E15";
  } else if (c.id == "zoh_spectral_radius") {
    c.printed = "none: the proofs take the Euler model";
    c.erratum = "E21";
  } else if (c.id == "switching_authority") {
    c.printed = "none";
    c.erratum = "E22";
  } else if (c.id == "cascade_zoh_spectral_radius") {
    c.printed = "none: the outer loop (25), (26) is not analysed";
    c.erratum = "E27";
  }
}

}  // namespace

std::string condition_laws(const std::string& id) {
  for (const char* sgn_only : {"k2_lower_bound", "k2_ts_bound", "k2_crossing", "switching_authority"}) {
    if (id == sgn_only) return "sgn";
  }
  for (const char* tanh_only : {"euler_spectral_radius", "zoh_spectral_radius", "tanh_linear_band",
                                "cascade_euler_spectral_radius", "cascade_zoh_spectral_radius", "cascade_damping_ratio"}) {
    if (id == tanh_only) return "tanh";
  }
  return "both";
}

bool bears_on(const std::string& laws, ControllerType controller) {
  if (laws == "both") return true;
  return laws == (controller == ControllerType::dtsmc ? "sgn" : "tanh");
}

std::vector<Condition> check_gains(const Scenario& s) {
  std::vector<Condition> out;
  const Gains& G = s.controller.gains;
  const double t_s = s.sim.t_s;
  const DesignModel dm = s.controller.design_model;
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
    const std::string eq_cross = c == kChZ ? "(40); errata E23" : "(78)-(80); errata E23";
    if (k1 < 1.0) {
      out.push_back(make(ch, "k2_crossing", eq_cross, ">", k2, d[c] * std::max(1.0, (1.0 + k1) / (1.0 - k1)),
                         k1 < 0.0 ? "from S -> 0+ with delta = +d: S(k+2) = t_s (1 - k1)(k2 - d), crossing needs k2 > d"
                                  : "from the band edge t_s (k2 + d): crossing needs k2 > d (1 + k1) / (1 - k1)"));
    } else {
      out.push_back(Condition{ch, "k2_crossing", eq_cross, ">", k2, std::nullopt, 0.0, false,
                              "undefined: no band for k1 >= 1"});
    }
    if (c == kChZ) {
      out.push_back(make(ch, "k1_theorem", "Theorem 1", "<", k1, -1.0, "as stated in Theorem 1 (errata E10)"));
      Condition p = make(ch, "k1_proof", "proof of Theorem 1", "<", k1, 1.0, "as used in the proof (errata E10)");
      p.printed = "k_z1 < -1 (Theorem 1)";
      p.erratum = "E10";
      out.push_back(p);
    } else {
      out.push_back(make(ch, "k1_theorem", "Theorem 2", "<", k1, 1.0));
    }
    out.push_back(make(ch, "k1_nonzero", eq_k[c], "!=", k1, 0.0));
    out.push_back(make(ch, "lambda_positive", eq_surface[c], ">", lam, 0.0));
    {
      // The Euler surface's mode 1 - t_s lambda. Under ZOH the law derived on the zoh model
      // has the surface mode (2 - t_s lambda) / (2 + t_s lambda) instead, inside the unit disc
      // for every t_s lambda > 0 (errata E28): there the condition does not count, and that
      // law's t_s limit under ZOH is its spectral radius's (|k1 - t_s k2| < 1 for tanh). On the
      // Euler model it still counts.
      Condition m = make(ch, "lambda_convergence", eq_lambda[c], "<", std::abs(1.0 - t_s * lam), 1.0,
                         dm == DesignModel::zoh
                             ? "counted on the Euler model only for the zoh design: under ZOH its surface mode is "
                               "(2 - t_s lambda) / (2 + t_s lambda), stable for every t_s lambda > 0 (errata E15, E28)"
                             : "|1 - t_s lambda| < 1, i.e. 0 < t_s lambda < 2 (errata E15)");
      m.euler_model_only = dm == DesignModel::zoh;
      out.push_back(m);
    }
    // t_s lambda = 1 is deadbeat (1 - t_s lambda = 0), not alternating: compare with a
    // relative allowance of 1e-12 for the rounding of the product.
    {
      Condition m = make(ch, "lambda_monotone", eq_lambda[c], "<=", t_s * lam, 1.0,
                         "t_s lambda <= 1: e(k) does not alternate in sign (1 is deadbeat; errata E15)");
      m.pass = t_s * lam <= 1.0 + 1e-12;
      out.push_back(m);
    }
    out.push_back(radius_condition(ch, "euler_spectral_radius", "sampled-data",
                                   spectral_radius(euler_closed_loop(k1, k2, lam, t_s, dm)),
                                   std::string("linearised ") + to_string(dm) + "-designed law on the Euler model"));
    out.push_back(radius_condition(ch, "zoh_spectral_radius", "sampled-data",
                                   spectral_radius(zoh_closed_loop(k1, k2, lam, t_s, dm)),
                                   std::string("linearised ") + to_string(dm) +
                                       "-designed law on the double integrator under zero-order hold"));
    // The tanh law's band where tanh S ~ S: the fixed point of b = |c| b + t_s d (errata E24).
    {
      const double cc = std::abs(k1 - t_s * k2);
      Condition b = cc < 1.0 ? make(ch, "tanh_linear_band", "(36), (66)-(68); errata E24", "<", t_s * d[c] / (1.0 - cc),
                                    0.1, "information: t_s d / (1 - |k1 - t_s k2|) within tanh's linear range (qsm_band iterates the nonlinear map)")
                             : Condition{ch, "tanh_linear_band", "(36), (66)-(68); errata E24", "<", cc, std::nullopt,
                                         0.0, false, "undefined: |k1 - t_s k2| >= 1, no band"};
      b.informational = true;
      out.push_back(b);
    }
    // The sgn law (35), (63)-(65): one flip of sgn S steps the input by 2 b^-1 k2 (errata
    // E22); where that exceeds the actuator range the reaching law (36), (66)-(68) is never
    // in force. Evaluated for the conventional DTSMC only (tanh S is small near the surface).
    if (s.controller.type == ControllerType::dtsmc) {
      const double m = s.plant.m, mg = s.plant.m * s.plant.g;
      const Saturation& sat = s.controller.saturation;
      const double step = c == kChZ ? 2.0 * m * k2 : 2.0 * inertia[c] * k2;
      const double range = c == kChZ ? 2.0 * std::min(sat.u_t_max - mg, mg - sat.u_t_min) : 2.0 * sat.tau_max;
      out.push_back(make(ch, "switching_authority", "(35), (63)-(65); errata E22", "<=", step, range,
                         c == kChZ ? "2 m k_z2: one sgn flip steps the thrust by 2 m k_z2, within 2 min(u_t_max - m g, m g - u_t_min)"
                                   : "2 I k2: one sgn flip steps the torque from +I k2 to -I k2, within the range 2 tau_max"));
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
  add_cascade(s, CascadeAxis::x, out);
  add_cascade(s, CascadeAxis::y, out);
  for (Condition& c : out) {
    c.laws = condition_laws(c.id);
    annotate_printed(c);
  }
  return out;
}

nlohmann::json to_json(const Condition& c) {
  return {{"channel", c.channel}, {"id", c.id}, {"reference", c.reference},
          {"relation", c.relation}, {"value", c.value},
          {"limit", c.limit ? nlohmann::json(*c.limit) : nlohmann::json(nullptr)},
          {"margin", c.limit ? nlohmann::json(c.margin) : nlohmann::json(nullptr)},
          {"pass", c.pass}, {"note", c.note}, {"laws", c.laws}, {"informational", c.informational},
          {"printed", c.printed.empty() ? nlohmann::json(nullptr) : nlohmann::json(c.printed)},
          {"erratum", c.erratum.empty() ? nlohmann::json(nullptr) : nlohmann::json(c.erratum)}};
}

bool decides_admissibility(const Condition& c, ControllerType controller, LoopModel model, AdmissibilityScope scope,
                           K1Reading k1) {
  if (c.informational || !bears_on(c.laws, controller)) return false;
  // Of the two readings of k_z1's sign (errata E10) one counts: the proof's unless told.
  if (c.id == "k1_theorem" && c.channel == "z") return k1 == K1Reading::theorem;
  if (c.id == "k1_proof") return k1 == K1Reading::proof;
  if (c.id == "lambda_monotone") return false;
  if (c.euler_model_only) return model == LoopModel::euler;
  if (c.id == "euler_spectral_radius") return model == LoopModel::euler;
  if (c.id == "zoh_spectral_radius") return model == LoopModel::zoh;
  if (c.id == "cascade_euler_spectral_radius") return scope == AdmissibilityScope::whole_loop && model == LoopModel::euler;
  if (c.id == "cascade_zoh_spectral_radius") return scope == AdmissibilityScope::whole_loop && model == LoopModel::zoh;
  return true;
}

namespace {

// Per channel index (0..3 the sliding channels, 4 all): whether every deciding condition
// holds at t_s, and the first one that does not.
struct TsCheck {
  std::array<bool, kChannelCount + 1> pass{};
  std::array<std::string, kChannelCount + 1> failing;
};

TsCheck check_at(const Scenario& base, LoopModel model, AdmissibilityScope scope, double t_s) {
  Scenario s = base;
  s.sim.t_s = t_s;
  TsCheck r;
  r.pass.fill(true);
  for (const Condition& c : check_gains(s)) {
    if (c.pass || !decides_admissibility(c, s.controller.type, model, scope)) continue;
    const int ch = channel_index(c.channel);
    for (int i : {ch, static_cast<int>(kChannelCount)}) {  // ch == kChannelCount for x, y: all only
      if (r.pass[i]) r.failing[i] = c.channel + "." + c.id;
      r.pass[i] = false;
    }
  }
  return r;
}

// The edge between t_a (result `at_a` for channel i) and t_b (the other result), to `tol`.
double bisect_edge(const Scenario& s, LoopModel model, AdmissibilityScope scope, int i, double t_a, double t_b,
                   bool at_a, double tol) {
  while (t_b - t_a > tol) {
    const double mid = 0.5 * (t_a + t_b);
    if (check_at(s, model, scope, mid).pass[i] == at_a) t_a = mid;
    else t_b = mid;
  }
  return at_a ? t_a : t_b;  // the end of the passing side
}

}  // namespace

std::vector<TsAdmissibility> admissible_ts(const Scenario& s, LoopModel model, double t_min, double t_max,
                                           double step, double tol, AdmissibilityScope scope) {
  const long n = std::max<long>(1, static_cast<long>(std::ceil((t_max - t_min) / step - 1e-9)));
  std::vector<TsAdmissibility> out(kChannelCount + 1);
  for (int i = 0; i <= kChannelCount; ++i) out[i].channel = i < kChannelCount ? kChannelNames[i] : "all";
  std::array<std::optional<double>, kChannelCount + 1> open;  // start of the interval being built
  TsCheck prev;
  double t_prev = t_min;
  for (long k = 0; k <= n; ++k) {
    const double t = k == n ? t_max : t_min + static_cast<double>(k) * step;
    const TsCheck now = check_at(s, model, scope, t);
    for (int i = 0; i <= kChannelCount; ++i) {
      if (k > 0 && now.pass[i] != prev.pass[i]) {
        const double edge = bisect_edge(s, model, scope, i, t_prev, t, prev.pass[i], tol);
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

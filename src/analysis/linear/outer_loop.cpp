#include "vtolverify/analysis/linear/outer_loop.hpp"

#include <cmath>
#include <limits>

namespace vtol {

namespace {

using Row = Eigen::RowVectorXd;

// The gains and parameters of one cascade, in the x-theta form of the header.
struct CascadeParams {
  double l1, l2;          // lambda_x1 (rad/m), lambda_x2 (rad s/m) of (26) or their y twins
  double lam, k1, k2;     // the inner channel's lambda (1/s), k1, k2 (rad/s^2)
  double a;               // x_ddot = a theta (m/s^2 per rad)
  double g_hat;           // the controller's g in its consistent prediction (m/s^2)
  double inertia_ratio;   // I_hat / I
};

CascadeParams params_of(const Scenario& s, CascadeAxis axis) {
  const Gains& G = s.controller.gains;
  const PlantParams& hat = s.model();
  const int ch = axis == CascadeAxis::x ? kChTheta : kChPhi;
  CascadeParams p;
  p.l1 = axis == CascadeAxis::x ? G.lambda_x1 : G.lambda_y1;
  p.l2 = axis == CascadeAxis::x ? G.lambda_x2 : G.lambda_y2;
  p.lam = G.lambda[ch];
  p.k1 = G.k1[ch];
  p.k2 = G.k2[ch];
  p.a = hat.g * hat.m / s.plant.m;
  p.g_hat = hat.g;
  p.inertia_ratio = axis == CascadeAxis::x ? hat.I_y / s.plant.I_y : hat.I_x / s.plant.I_x;
  return p;
}

}  // namespace

CascadeMap cascade_map(const Scenario& s, CascadeAxis axis, LoopModel model, const LoopPerturbation& pert) {
  const CascadeParams p = params_of(s, axis);
  const ControllerConfig& cfg = s.controller;
  const double t_s = s.sim.t_s;
  const bool rate_memory = cfg.desired_rate == DesiredRate::backward_difference;
  const bool bd_velocity = cfg.velocity_error == VelocityError::backward_difference;

  CascadeMap m;
  const char* const ang = axis == CascadeAxis::x ? "theta" : "phi";
  const char* const pos = axis == CascadeAxis::x ? "x" : "-y";
  m.states = {pos, std::string(pos) + "_dot", ang, std::string(ang) + "_dot"};
  const int i_td = rate_memory ? static_cast<int>(m.states.size()) : -1;
  if (rate_memory) m.states.push_back(std::string(ang) + "_d(k-1)");
  const int i_xp = bd_velocity ? static_cast<int>(m.states.size()) : -1;
  if (bd_velocity) m.states.push_back(std::string(pos) + "(k-1)");
  const int i_ep = bd_velocity ? static_cast<int>(m.states.size()) : -1;
  if (bd_velocity) m.states.push_back(std::string("e_") + ang + "(k-1)");
  const bool delayed = model == LoopModel::zoh && pert.delay > 0.0;
  const int i_wp = delayed ? static_cast<int>(m.states.size()) : -1;
  if (delayed) m.states.push_back("w(k-1)");
  const int n = static_cast<int>(m.states.size());
  auto unit = [n](int i) {
    Row r = Row::Zero(n);
    r[i] = 1.0;
    return r;
  };
  const Row X = unit(0), Xd = unit(1), Th = unit(2), Thd = unit(3), zero = Row::Zero(n);

  // Outer law (26) and the desired rate.
  const Row e_x_dot = bd_velocity ? Row((X - unit(i_xp)) / t_s) : Xd;
  const Row th_d = -p.l1 * X - p.l2 * e_x_dot;
  const Row th_d_dot = rate_memory ? Row((th_d - unit(i_td)) / t_s) : zero;
  // Inner sliding law (58), tanh S ~ S.
  const Row e = Th - th_d;
  const Row e_dot = bd_velocity ? Row((e - unit(i_ep)) / t_s) : Row(Thd - th_d_dot);
  const Row S = p.lam * e + e_dot;
  // The law's design model (controller.hpp, errata E28): beta divides the command, and the
  // consistent prediction of x(k+1) holds the held acceleration's t_s^2 / 2 term for zoh.
  const bool zoh_design = cfg.design_model == DesignModel::zoh;
  const double beta = design_factor(cfg.design_model, p.lam, t_s);
  Row ff = zero;  // as-printed: the extrapolated feed-forward vanishes
  if (cfg.feedforward == Feedforward::consistent) {
    const Row x1 = X + t_s * Xd + (zoh_design ? t_s * t_s / 2.0 * p.g_hat : 0.0) * Th;
    const Row x1_dot = Xd + t_s * p.g_hat * Th;
    const Row th_d1 = -p.l1 * x1 - p.l2 * (bd_velocity ? Xd : x1_dot);
    const Row th_d1_dot = rate_memory ? Row((th_d1 - th_d) / t_s) : zero;
    ff = p.lam * (th_d + t_s * th_d_dot - th_d1) - (th_d1_dot - th_d_dot);
  }
  const double c = p.k1 - t_s * p.k2;
  const Row B = p.lam * e + (1.0 + t_s * p.lam) * e_dot + ff - c * S;
  const Row w = -p.inertia_ratio * B / (t_s * beta);  // theta_ddot over the hold (rad/s^2)

  m.A = Eigen::MatrixXd::Zero(n, n);
  const double t2 = t_s * t_s, t3 = t2 * t_s, t4 = t3 * t_s;
  if (model == LoopModel::euler) {  // (19)-(24)
    m.A.row(0) = X + t_s * Xd;
    m.A.row(1) = Xd + t_s * p.a * Th;
    m.A.row(2) = Th + t_s * Thd;
    m.A.row(3) = Thd + t_s * w;
  } else {  // exp(N t_s) of the nilpotent chain: w held over [delay, t_s), w(k-1) before it
    const double u = t_s - pert.delay, u2 = u * u, u3 = u2 * u, u4 = u3 * u;
    const Row wk = pert.input_gain * w, wp = delayed ? Row(pert.input_gain * unit(i_wp)) : zero;
    m.A.row(0) = X + t_s * Xd + p.a * (t2 / 2.0 * Th + t3 / 6.0 * Thd + u4 / 24.0 * wk + (t4 - u4) / 24.0 * wp);
    m.A.row(1) = Xd + p.a * (t_s * Th + t2 / 2.0 * Thd + u3 / 6.0 * wk + (t3 - u3) / 6.0 * wp);
    m.A.row(2) = Th + t_s * Thd + u2 / 2.0 * wk + (t2 - u2) / 2.0 * wp;
    m.A.row(3) = Thd + u * wk + pert.delay * wp;
    if (delayed) m.A.row(i_wp) = w;
  }
  if (rate_memory) m.A.row(i_td) = th_d;
  if (bd_velocity) {
    m.A.row(i_xp) = X;
    m.A.row(i_ep) = e;
  }
  return m;
}

CascadeModes cascade_modes(const Eigen::MatrixXd& A, double t_s) {
  const Eigen::VectorXcd z = eigenvalues(A);
  CascadeModes r;
  r.spectral_radius = z.cwiseAbs().maxCoeff();
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    if (!(z[i].imag() > 0.0)) continue;
    const std::complex<double> s = std::log(z[i]) / t_s;
    if (std::abs(s) < best) {
      best = std::abs(s);
      r.z_outer = z[i];
      r.decay_rate = s.real();
      r.frequency = std::abs(s);
      r.damping_ratio = -s.real() / std::abs(s);
      r.outer_found = true;
    }
  }
  return r;
}

}  // namespace vtol

#include "vtolverify/model/controller.hpp"

#include <algorithm>
#include <cmath>

#include "vtolverify/model/scenario.hpp"

namespace vtol {

Gains Gains::paper84() {
  Gains g;
  g.lambda_x1 = 1.0;
  g.lambda_x2 = 1e-4;
  g.lambda_y1 = 1.0;
  g.lambda_y2 = 1e-4;
  g.k1 = {-1e-5, -0.5, -0.5, -0.5};
  g.k2 = {1.0, 5.0, 10.0, 7.0};
  g.lambda = {50.0, 100.0, 90.0, 95.0};
  return g;
}

Gains Gains::paper86() {
  Gains g;
  g.lambda_x1 = 0.5;
  g.lambda_x2 = 5e-5;
  g.lambda_y1 = 0.5;
  g.lambda_y2 = 5e-5;
  g.k1 = {-5e-6, -0.25, -0.25, -0.25};
  g.k2 = {0.5, 2.5, 5.0, 3.5};
  g.lambda = {25.0, 50.0, 45.0, 47.5};
  return g;
}

Gains Gains::scaled(double f) const {
  Gains g = *this;
  for (double* v : {&g.lambda_x1, &g.lambda_x2, &g.lambda_y1, &g.lambda_y2}) *v *= f;
  for (int c = 0; c < kChannelCount; ++c) {
    g.lambda[c] *= f;
    g.k1[c] *= f;
    g.k2[c] *= f;
  }
  return g;
}

InputVec Saturation::apply(const InputVec& u) const {
  if (!enabled) return u;
  InputVec out;
  out[kUt] = std::clamp(u[kUt], u_t_min, u_t_max);
  for (int i = kTauPhi; i <= kTauPsi; ++i) out[i] = std::clamp(u[i], -tau_max, tau_max);
  return out;
}

std::array<double, 2> predict_attitude_reference(const Gains& G, const PlantParams& model,
                                                 VelocityError velocity_error, DesignModel design,
                                                 double t_s,
                                                 const StateVec& X, double u_t,
                                                 const AxisSample& x_ref_k1,
                                                 const AxisSample& y_ref_k1, double e_x,
                                                 double e_y) {
  const double c_phi = std::cos(X[kPhi]), s_phi = std::sin(X[kPhi]);
  const double s_theta = std::sin(X[kTheta]);
  const double c_psi = std::cos(X[kPsi]), s_psi = std::sin(X[kPsi]);
  const double x_dd = (c_phi * s_theta * c_psi + s_phi * s_psi) * u_t / model.m;  // (1)
  const double y_dd = (c_phi * s_theta * s_psi - s_phi * c_psi) * u_t / model.m;  // (2)
  const double h = design == DesignModel::zoh ? t_s * t_s / 2.0 : 0.0;  // header of controller.hpp
  const double x1 = X[kX] + t_s * X[kXDot] + h * x_dd, y1 = X[kY] + t_s * X[kYDot] + h * y_dd;  // (19), (20)
  const double xd1 = X[kXDot] + t_s * x_dd;
  const double yd1 = X[kYDot] + t_s * y_dd;
  const double ex1 = x1 - x_ref_k1.pos, ey1 = y1 - y_ref_k1.pos;
  const bool measured = velocity_error == VelocityError::measured;
  const double ex1_dot = measured ? xd1 - x_ref_k1.vel : (ex1 - e_x) / t_s;
  const double ey1_dot = measured ? yd1 - y_ref_k1.vel : (ey1 - e_y) / t_s;
  return {G.lambda_y1 * ey1 + G.lambda_y2 * ey1_dot,      // (25) at k+1
          -G.lambda_x1 * ex1 - G.lambda_x2 * ex1_dot};    // (26) at k+1
}

double design_factor(DesignModel dm, double lambda, double t_s) {
  return dm == DesignModel::zoh ? 1.0 + lambda * t_s / 2.0 : 1.0;
}

double sgn(double s) { return s > 0.0 ? 1.0 : (s < 0.0 ? -1.0 : 0.0); }

Controller::Controller(const ControllerConfig& cfg, const PlantParams& model, double t_s)
    : cfg_(cfg), model_(model), t_s_(t_s) {}

void Controller::reset() {
  first_ = true;
  prev_att_d_ = {};
  prev_e_ = {};
}

double Controller::switching(double S) const {
  return cfg_.type == ControllerType::dtqsmc ? std::tanh(S) : sgn(S);
}

double Controller::velocity_error(int slot, double e, double measured_rate_error) {
  if (cfg_.velocity_error == VelocityError::measured) return measured_rate_error;
  const double e_dot = first_ ? 0.0 : (e - prev_e_[slot]) / t_s_;
  prev_e_[slot] = e;
  return e_dot;
}

double Controller::feedforward(int ch, double r_k, double r_dot_k, double r_k1,
                               double r_dot_k1) const {
  if (cfg_.feedforward == Feedforward::as_printed) {
    // As printed in (29), (32), (33), (45)-(59); for zoh with the held acceleration's factor.
    return design_factor(cfg_.design_model, cfg_.gains.lambda[ch], t_s_) * (r_dot_k1 - r_dot_k) / t_s_;
  }
  // Derived in the header: makes S(k+1) equal the reaching law on the Euler model.
  return cfg_.gains.lambda[ch] * (r_k + t_s_ * r_dot_k - r_k1) - (r_dot_k1 - r_dot_k);
}

ControlOutput Controller::step(const StateVec& X, const std::array<AxisSample, 3>& ref_k,
                               const std::array<AxisSample, 3>& ref_k1) {
  const Gains& G = cfg_.gains;
  ControlOutput out;

  // Outer loop (25), (26).
  const double e_x = X[kX] - ref_k[0].pos, e_y = X[kY] - ref_k[1].pos;
  const double e_x_dot = velocity_error(4, e_x, X[kXDot] - ref_k[0].vel);
  const double e_y_dot = velocity_error(5, e_y, X[kYDot] - ref_k[1].vel);
  const double phi_d = G.lambda_y1 * e_y + G.lambda_y2 * e_y_dot;       // (25)
  const double theta_d = -G.lambda_x1 * e_x - G.lambda_x2 * e_x_dot;    // (26)
  const double psi_d = 0.0;

  // Desired attitude rates (errata E5).
  double phi_d_dot = 0.0, theta_d_dot = 0.0;
  if (cfg_.desired_rate == DesiredRate::backward_difference && !first_) {
    phi_d_dot = (phi_d - prev_att_d_[0]) / t_s_;
    theta_d_dot = (theta_d - prev_att_d_[1]) / t_s_;
  }
  prev_att_d_ = {phi_d, theta_d};
  out.att_d = {phi_d, theta_d, psi_d};
  out.att_d_dot = {phi_d_dot, theta_d_dot, 0.0};

  // Per-channel reference r(k), r_dot(k) and r(k+1), r_dot(k+1); z first, since the
  // attitude references at k+1 may depend on the thrust (below).
  std::array<double, kChannelCount> r_k, r_dot_k, r_k1, r_dot_k1;
  r_k[kChZ] = ref_k[2].pos;
  r_dot_k[kChZ] = ref_k[2].vel;
  r_k1[kChZ] = ref_k1[2].pos;
  r_dot_k1[kChZ] = ref_k1[2].vel;
  const std::array<double, kChannelCount> meas = {X[kZ], X[kPhi], X[kTheta], X[kPsi]};
  const std::array<double, kChannelCount> meas_dot = {X[kZDot], X[kPhiDot], X[kThetaDot], X[kPsiDot]};
  // Known drift of each channel: -g in (21); w f(k) in (22)-(24).
  const std::array<double, kChannelCount> a0 = {
      -model_.g, model_.w_phi() * X[kThetaDot] * X[kPsiDot],
      model_.w_theta() * X[kPhiDot] * X[kPsiDot], model_.w_psi() * X[kPhiDot] * X[kThetaDot]};

  // One sliding channel: S (30)/(48)-(50) and the commanded b_c u_c = -B_c / t_s.
  auto channel_law = [&](int c) {
    const double e = meas[c] - r_k[c];                                        // (27)
    const double e_dot = velocity_error(c, e, meas_dot[c] - r_dot_k[c]);
    const double lam = G.lambda[c];
    const double beta = design_factor(cfg_.design_model, lam, t_s_);  // 1 on Euler
    const double S = lam * e + e_dot;
    const double B = lam * e + (t_s_ * lam + 1.0) * e_dot +
                     feedforward(c, r_k[c], r_dot_k[c], r_k1[c], r_dot_k1[c]) +
                     t_s_ * (beta * a0[c] - (G.k1[c] / t_s_) * S + G.k2[c] * switching(S));
    out.S[c] = S;
    return -B / (t_s_ * beta);
  };

  // (33)/(35): u_t = -m / (t_s cos(phi) cos(theta)) * B_z.
  out.u_cmd[kUt] = model_.m * channel_law(kChZ) / (std::cos(X[kPhi]) * std::cos(X[kTheta]));
  const double u_t = cfg_.saturation.apply(out.u_cmd)[kUt];

  // Attitude references at k+1 (errata E5). as-printed: extrapolated at constant rate.
  // consistent: the design model predicts x, y and their rates at k+1 from X(k) and the
  // thrust just computed, (19), (20); (25), (26) then give phi_d(k+1), theta_d(k+1) exactly
  // as the next sample will compute them on the Euler model.
  for (int c = kChPhi; c <= kChPsi; ++c) {
    r_k[c] = out.att_d[c - 1];
    r_dot_k[c] = out.att_d_dot[c - 1];
    r_k1[c] = r_k[c] + t_s_ * r_dot_k[c];
    r_dot_k1[c] = r_dot_k[c];
  }
  if (cfg_.feedforward == Feedforward::consistent) {
    const std::array<double, 2> next = predict_attitude_reference(
        G, model_, cfg_.velocity_error, cfg_.design_model, t_s_, X, u_t, ref_k1[0], ref_k1[1], e_x, e_y);
    r_k1[kChPhi] = next[0];
    r_k1[kChTheta] = next[1];
    for (int c : {kChPhi, kChTheta}) {
      r_dot_k1[c] = cfg_.desired_rate == DesiredRate::backward_difference ? (r_k1[c] - r_k[c]) / t_s_ : 0.0;
    }
  }

  // (57)-(59)/(63)-(65).
  out.u_cmd[kTauPhi] = model_.I_x * channel_law(kChPhi);
  out.u_cmd[kTauTheta] = model_.I_y * channel_law(kChTheta);
  out.u_cmd[kTauPsi] = model_.I_z * channel_law(kChPsi);
  first_ = false;
  out.u_applied = cfg_.saturation.apply(out.u_cmd);
  return out;
}

std::unique_ptr<ControlLaw> paper_control_law(const Scenario& s) {
  return std::make_unique<Controller>(s.controller, s.model(), s.sim.t_s);
}

std::array<double, kChannelCount> sliding_variables(const std::array<double, kChannelCount>& lambda,
                                                    const StateVec& X,
                                                    const std::array<AxisSample, 3>& ref_k,
                                                    const std::array<double, 3>& att_d,
                                                    const std::array<double, 3>& att_d_dot) {
  // The same operations, in the same order, as Controller::step's channel_law.
  const std::array<double, kChannelCount> e = {X[kZ] - ref_k[2].pos, X[kPhi] - att_d[0],
                                               X[kTheta] - att_d[1], X[kPsi] - att_d[2]};  // (27)
  const std::array<double, kChannelCount> e_dot = {X[kZDot] - ref_k[2].vel, X[kPhiDot] - att_d_dot[0],
                                                   X[kThetaDot] - att_d_dot[1], X[kPsiDot] - att_d_dot[2]};
  std::array<double, kChannelCount> S{};
  for (int c = 0; c < kChannelCount; ++c) S[c] = lambda[c] * e[c] + e_dot[c];  // (30), (48)-(50)
  return S;
}

const char* to_string(ControllerType t) { return t == ControllerType::dtqsmc ? "dtqsmc" : "dtsmc"; }
const char* to_string(Feedforward f) {
  return f == Feedforward::as_printed ? "as-printed" : "consistent";
}
const char* to_string(VelocityError v) {
  return v == VelocityError::measured ? "measured" : "backward-difference";
}
const char* to_string(DesiredRate d) {
  return d == DesiredRate::backward_difference ? "backward-difference" : "zero";
}

const char* to_string(DesignModel d) { return d == DesignModel::euler ? "euler" : "zoh"; }

}  // namespace vtol

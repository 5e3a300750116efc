#include "vtolverify/model/controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vtolverify/model/elementary.hpp"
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

kernel::LawParams<double, bool> law_params(const ControllerConfig& cfg, const PlantParams& model, double t_s) {
  const Gains& G = cfg.gains;
  kernel::LawParams<double, bool> P;
  P.t_s = t_s;
  P.lx1 = G.lambda_x1;
  P.lx2 = G.lambda_x2;
  P.ly1 = G.lambda_y1;
  P.ly2 = G.lambda_y2;
  for (int c = 0; c < kChannelCount; ++c) {
    P.lam[c] = G.lambda[c];
    P.k1[c] = G.k1[c];
    P.k2[c] = G.k2[c];
    P.beta[c] = design_factor(cfg.design_model, G.lambda[c], t_s);  // 1 on Euler
  }
  P.h_pred = cfg.design_model == DesignModel::zoh ? t_s * t_s / 2.0 : 0.0;  // header of controller.hpp
  const double inf = std::numeric_limits<double>::infinity();
  const Saturation& sat = cfg.saturation;
  P.ut_min = sat.enabled ? sat.u_t_min : -inf;
  P.ut_max = sat.enabled ? sat.u_t_max : inf;
  P.tau_max = sat.enabled ? sat.tau_max : inf;
  P.model = kernel_body(model);
  P.tanh = cfg.type == ControllerType::dtqsmc;
  P.ff_consistent = cfg.feedforward == Feedforward::consistent;
  P.vel_measured = cfg.velocity_error == VelocityError::measured;
  P.rate_backward = cfg.desired_rate == DesiredRate::backward_difference;
  P.any_consistent = P.ff_consistent;
  return P;
}

std::array<double, 2> predict_attitude_reference(const Gains& G, const PlantParams& model,
                                                 VelocityError velocity_error, DesignModel design,
                                                 double t_s,
                                                 const StateVec& X, double u_t,
                                                 const AxisSample& x_ref_k1,
                                                 const AxisSample& y_ref_k1, double e_x,
                                                 double e_y) {
  ControllerConfig cfg;
  cfg.gains = G;
  cfg.velocity_error = velocity_error;
  cfg.design_model = design;
  const kernel::LawParams<double, bool> P = law_params(cfg, model, t_s);
  const double ref1_pos[3] = {x_ref_k1.pos, y_ref_k1.pos, 0.0}, ref1_vel[3] = {x_ref_k1.vel, y_ref_k1.vel, 0.0};
  double next[2];
  kernel::predict_attitude_reference(P, X.data(), kernel::trig(X.data()), u_t, ref1_pos, ref1_vel, e_x, e_y, next);
  return {next[0], next[1]};
}

double design_factor(DesignModel dm, double lambda, double t_s) {
  return dm == DesignModel::zoh ? 1.0 + lambda * t_s / 2.0 : 1.0;
}

double sgn(double s) { return s > 0.0 ? 1.0 : (s < 0.0 ? -1.0 : 0.0); }

Controller::Controller(const ControllerConfig& cfg, const PlantParams& model, double t_s)
    : cfg_(cfg), t_s_(t_s), law_(law_params(cfg, model, t_s)) {}

void Controller::reset() { mem_ = kernel::LawMemory<double>{}; }

ControlOutput Controller::step(const StateVec& X, const std::array<AxisSample, 3>& ref_k,
                               const std::array<AxisSample, 3>& ref_k1) {
  double pos[3], vel[3], pos1[3], vel1[3];
  for (int a = 0; a < 3; ++a) {
    pos[a] = ref_k[a].pos;
    vel[a] = ref_k[a].vel;
    pos1[a] = ref_k1[a].pos;
    vel1[a] = ref_k1[a].vel;
  }
  kernel::LawOut<double> o;
  kernel::law_step(law_, mem_, X.data(), kernel::trig(X.data()), pos, vel, pos1, vel1, o);
  ControlOutput out;
  for (int i = 0; i < 3; ++i) {
    out.att_d[i] = o.att_d[i];
    out.att_d_dot[i] = o.att_d_dot[i];
  }
  for (int c = 0; c < kChannelCount; ++c) out.S[c] = o.S[c];
  for (int i = 0; i < kInputDim; ++i) {
    out.u_cmd[i] = o.u_cmd[i];
    out.u_applied[i] = o.u_applied[i];
  }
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

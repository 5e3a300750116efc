#include "vtolverify/analysis/measures/mismatch.hpp"

#include <algorithm>
#include <cmath>

#include "vtolverify/model/design_model.hpp"
#include "vtolverify/sim/held_plant.hpp"

namespace vtol {

int euler_defect(OdeSystem& sys, CvodeIntegrator& cv, double t, const double* x, double h, double* out) {
  const int n = sys.dim();
  std::vector<double> flow(x, x + n), f(static_cast<std::size_t>(n));
  sys.rhs(t, x, f.data());
  const int flag = cv.advance(t, t + h, flow.data());
  if (flag != 0) return flag;
  for (int i = 0; i < n; ++i) out[i] = flow[static_cast<std::size_t>(i)] - (x[i] + h * f[static_cast<std::size_t>(i)]);
  return 0;
}

double fitted_order(const std::vector<double>& h, const std::vector<double>& err) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (!(err[i] > 0.0)) continue;
    const double lx = std::log(h[i]), ly = std::log(err[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
    ++n;
  }
  if (n < 2) return 0.0;
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

OneStepMismatch one_step_mismatch(const Scenario& s, const Trajectory& hybrid,
                                  const std::vector<double>& h_ladder, int stride) {
  OneStepMismatch m;
  m.h = h_ladder;
  HeldPlant plant(s.plant, s.disturbance);
  CvodeOptions tight = s.solver;
  tight.rtol = std::min(tight.rtol, 1e-13);
  tight.atol = std::min(tight.atol, 1e-15);
  CvodeIntegrator cv(plant, tight);
  for (double h : h_ladder) {
    std::array<double, kStateDim> mx{}, sum2{};
    int points = 0;
    for (std::size_t k = 0; k < hybrid.samples.size(); k += static_cast<std::size_t>(std::max(1, stride))) {
      const Sample& smp = hybrid.samples[k];
      plant.hold(smp.ctrl.u_applied);
      StateVec D;
      if (euler_defect(plant, cv, smp.t, smp.X.data(), h, D.data()) != 0) continue;
      for (int i = 0; i < kStateDim; ++i) {
        mx[i] = std::max(mx[i], std::abs(D[i]));
        sum2[i] += D[i] * D[i];
      }
      ++points;
    }
    for (int i = 0; i < kStateDim; ++i) sum2[i] = points ? std::sqrt(sum2[i] / points) : 0.0;
    m.max_abs.push_back(mx);
    m.rms.push_back(sum2);
    m.points = points;
  }
  for (int i = 0; i < kStateDim; ++i) {
    std::vector<double> e;
    for (const auto& row : m.max_abs) e.push_back(row[i]);
    m.order[i] = fitted_order(m.h, e);
  }
  for (int g = 0; g < 4; ++g) {
    std::vector<double> e;
    for (const auto& row : m.max_abs) e.push_back(*std::max_element(row.begin() + 3 * g, row.begin() + 3 * g + 3));
    m.group_order[g] = fitted_order(m.h, e);
  }
  return m;
}

ClosedLoopMismatch closed_loop_mismatch(const Scenario& s, const Trajectory& hybrid,
                                        const Trajectory& euler) {
  ClosedLoopMismatch m;
  const std::size_t n = std::min(hybrid.samples.size(), euler.samples.size());
  m.samples = static_cast<long>(n);
  for (std::size_t k = 0; k < n; ++k) {
    const StateVec d = hybrid.samples[k].X - euler.samples[k].X;
    for (int i = 0; i < kStateDim; ++i) {
      m.max_abs[i] = std::max(m.max_abs[i], std::abs(d[i]));
      m.rms[i] += d[i] * d[i];
    }
  }
  if (n) for (double& v : m.rms) v = std::sqrt(v / static_cast<double>(n));
  // One-step induced S mismatch along the hybrid run.
  const int pos[kChannelCount] = {kZ, kPhi, kTheta, kPsi};
  const std::size_t nh = hybrid.samples.size();
  for (std::size_t k = 0; k + 1 < nh; ++k) {
    const Sample& a = hybrid.samples[k];
    const StateVec pred = euler_step(a.X, a.ctrl.u_applied, a.delta, s.plant, s.sim.t_s);
    const StateVec d = hybrid.samples[k + 1].X - pred;
    for (int c = 0; c < kChannelCount; ++c) {
      const double dS = s.controller.gains.lambda[c] * d[pos[c]] + d[pos[c] + 6];
      m.s_max[c] = std::max(m.s_max[c], std::abs(dS));
      m.s_rms[c] += dS * dS;
    }
  }
  if (nh > 1) for (double& v : m.s_rms) v = std::sqrt(v / static_cast<double>(nh - 1));
  return m;
}

}  // namespace vtol

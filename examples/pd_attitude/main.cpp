// A user's control law flown by vtolverify: a PD cascade instead of the paper's
// sliding-mode law, on the hybrid plant (CVODE) of the paper's scenario.
//
// The law (of this example's own design; all gains in SI):
//   position:  a_q = q_d_ddot - kp_q e_q - kd_q e_q_dot for q = x, y, z (e = q - q_d);
//   thrust:    u_t = m (g + a_z) / (cos phi cos theta), so that z_ddot = a_z + delta_z (3);
//   attitude:  small-angle inverse of (1), (2) at psi = 0: theta_d = a_x / g,
//              phi_d = -a_y / g, psi_d = 0;
//   torques:   tau_c = I_c (-kp_a (c - c_d) - kd_a c_dot) for c = phi, theta, psi.
// Exit status 0 when the two checks below pass, 1 otherwise.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <memory>

#include "vtolverify/analysis/measures/metrics.hpp"
#include "vtolverify/analysis/measures/qsm.hpp"
#include "vtolverify/model/control_law.hpp"
#include "vtolverify/sim/simulator.hpp"

using namespace vtol;

constexpr double kp_xy = 1.0, kd_xy = 2.0;   // 1/s^2, 1/s: omega = 1 rad/s, zeta = 1
constexpr double kp_z = 25.0, kd_z = 10.0;   // omega = 5 rad/s, zeta = 1
constexpr double kp_a = 400.0, kd_a = 28.0;  // omega = 20 rad/s, zeta = 0.7

class PdAttitude : public ControlLaw {
 public:
  explicit PdAttitude(const Scenario& s) : p_(s.model()) {}  // the parameters it believes
  void reset() override {}
  ControlOutput step(const StateVec& X, const std::array<AxisSample, 3>& r,
                     const std::array<AxisSample, 3>&) override {
    auto pd = [&](int q, int q_dot, const AxisSample& d, double kp, double kd) {
      return d.acc - kp * (X[q] - d.pos) - kd * (X[q_dot] - d.vel);
    };
    const double a_x = pd(kX, kXDot, r[0], kp_xy, kd_xy), a_y = pd(kY, kYDot, r[1], kp_xy, kd_xy);
    const double a_z = pd(kZ, kZDot, r[2], kp_z, kd_z);
    ControlOutput out;
    out.att_d = {-a_y / p_.g, a_x / p_.g, 0.0};  // read by the metrics' phi, theta fitness
    out.u_cmd[kUt] = p_.m * (p_.g + a_z) / (std::cos(X[kPhi]) * std::cos(X[kTheta]));
    const double I[3] = {p_.I_x, p_.I_y, p_.I_z};
    for (int c = 0; c < 3; ++c) {
      out.u_cmd[kTauPhi + c] = I[c] * (-kp_a * (X[kPhi + c] - out.att_d[c]) - kd_a * X[kPhiDot + c]);
    }
    // The paper's surfaces at this law's own lambda = kp / kd, for the band analysis.
    out.S = sliding_variables({kp_z / kd_z, kp_a / kd_a, kp_a / kd_a, kp_a / kd_a}, X, r, out.att_d,
                              out.att_d_dot);
    return out;  // u_applied: the simulator saturates u_cmd
  }

 private:
  PlantParams p_;
};

ControlLawFactory pd_law = [](const Scenario& s) { return std::make_unique<PdAttitude>(s); };

// Check 1: the paper's scenario (mission, disturbance delta_z = 0.1 sin t, t_s = 1 ms),
// through take-off to z_d = 10 m. With the thrust inverting (3), e_z obeys
//   e_ddot + kd_z e_dot + kp_z e = delta_z + (held reference acceleration - its value),
// whose impulse response t exp(-5 t) is positive with integral 1/kp_z: |e_z| <= d / kp_z
// = 4 mm for every |delta_z| <= d = 0.1, and |e_z_dot| <= d * int |d/dt t e^-5t| = 2 d / (5 e)
// = 14.7 mm/s; the hold adds t_s J / kp_z = 2.4e-5 m (J = 0.6 m/s^3, qsm.hpp), the sampling
// O(t_s kd_z) = 1 %. Bounds with 10 % margin: 4.5 mm and S_z <= 1.1 (2.5 * 4 + 14.7) mm/s.
bool altitude_holds() {
  Scenario s;
  s.sim.T = 12.0;
  const Trajectory traj = simulate(s, pd_law);
  const Metrics m = compute_metrics(traj);
  const double band = 1.1 * (kp_z / kd_z * 4e-3 + 14.7e-3);
  const QsmResult q = analyse_qsm(traj, kChZ, band);
  std::printf("paper scenario, T = %g s: %s; fitness z %.3f %%, max |e_z| %.3g m; S_z band %.3g m/s: %s\n",
              s.sim.T, to_string(traj.status), m.fitness[kTrZ].value_or(NAN), m.max_abs_error[kTrZ],
              band, q.verdict.c_str());
  return traj.status == RunStatus::ok && m.max_abs_error[kTrZ] < 4.5e-3 && q.verdict == "holds";
}

// Check 2: the yaw step at hover, no disturbance. With phi = theta = 0 the yaw channel of
// (6) is psi_ddot = tau_psi / I_z exactly, so under the zero-order hold the error
// (psi, psi_dot) obeys x(k+1) = Phi x(k) with
//   Phi = [[1 - kp_a h^2 / 2, h - kd_a h^2 / 2], [-kp_a h, 1 - kd_a h]],
// and psi(k) = Re(c z^k) + Re(c' z'^k) with z, z' the roots of z^2 - tr z + det, c from
// psi(0) = psi0, psi(1) = Phi_11 psi0.
bool yaw_step_matches_closed_form() {
  Scenario s;
  s.sim.T = 1.0;
  s.disturbance = Disturbance{};
  s.mission = Mission{};  // hold the origin
  const double h = s.sim.t_s, psi0 = 0.1;
  s.initial_state[kPsi] = psi0;
  const Trajectory traj = simulate(s, pd_law);
  const double a = 1 - kp_a * h * h / 2, b = h - kd_a * h * h / 2, c = -kp_a * h, d = 1 - kd_a * h;
  const std::complex<double> disc = std::sqrt(std::complex<double>((a + d) * (a + d) / 4 - (a * d - b * c)));
  const std::complex<double> z1 = (a + d) / 2 + disc, z2 = (a + d) / 2 - disc;
  const std::complex<double> c1 = (a * psi0 - z2 * psi0) / (z1 - z2), c2 = psi0 - c1;
  double worst = 0.0;
  for (const Sample& smp : traj.samples) {
    const double k = static_cast<double>(smp.k);
    worst = std::max(worst, std::abs(smp.X[kPsi] - (c1 * std::pow(z1, k) + c2 * std::pow(z2, k)).real()));
  }
  // CVODE at rtol = atol = 1e-12: the flown states agree with the exact hold to ~1e-10.
  std::printf("yaw step %g rad, %zu samples: max |psi - closed form| = %.3g rad\n", psi0,
              traj.samples.size(), worst);
  return traj.status == RunStatus::ok && traj.samples.size() == 1000u && worst < 1e-8;
}

int main() {
  const bool ok1 = altitude_holds(), ok2 = yaw_step_matches_closed_form();
  std::printf("pd_attitude: %s\n", ok1 && ok2 ? "as expected" : "NOT as expected");
  return ok1 && ok2 ? 0 : 1;
}

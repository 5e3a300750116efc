#include "vtolverify/output/run_output.hpp"

#include <cstdio>
#include <cmath>

#include <nlohmann/json.hpp>

#include "vtolverify/sim/cvode_integrator.hpp"
#include "vtolverify/version.hpp"

namespace vtol {

std::string trajectory_csv(const Trajectory& traj) {
  static const char* const kHeader =
      "k,t [s],"
      "x [m],y [m],z [m],phi [rad],theta [rad],psi [rad],"
      "x_dot [m/s],y_dot [m/s],z_dot [m/s],phi_dot [rad/s],theta_dot [rad/s],psi_dot [rad/s],"
      "x_d [m],y_d [m],z_d [m],x_d_dot [m/s],y_d_dot [m/s],z_d_dot [m/s],"
      "phi_d [rad],theta_d [rad],psi_d [rad],phi_d_dot [rad/s],theta_d_dot [rad/s],psi_d_dot [rad/s],"
      "S_z [m/s],S_phi [rad/s],S_theta [rad/s],S_psi [rad/s],"
      "u_t_cmd [N],tau_phi_cmd [N*m],tau_theta_cmd [N*m],tau_psi_cmd [N*m],"
      "u_t [N],tau_phi [N*m],tau_theta [N*m],tau_psi [N*m],"
      "delta_z [m/s^2],delta_phi [rad/s^2],delta_theta [rad/s^2],delta_psi [rad/s^2]\n";
  std::string out(kHeader);
  out.reserve(out.size() + traj.samples.size() * 900);
  auto put = [&out](double v) {
    out += ',';
    out += format_double(v);
  };
  for (const Sample& s : traj.samples) {
    out += std::to_string(s.k);
    put(s.t);
    for (int i = 0; i < kStateDim; ++i) put(s.X[i]);
    for (const AxisSample& a : s.ref) put(a.pos);
    for (const AxisSample& a : s.ref) put(a.vel);
    for (double v : s.ctrl.att_d) put(v);
    for (double v : s.ctrl.att_d_dot) put(v);
    for (double v : s.ctrl.S) put(v);
    for (int i = 0; i < kInputDim; ++i) put(s.ctrl.u_cmd[i]);
    for (int i = 0; i < kInputDim; ++i) put(s.ctrl.u_applied[i]);
    for (int i = 0; i < kChannelCount; ++i) put(s.delta[i]);
    out += '\n';
  }
  return out;
}

nlohmann::json summary_json(const Scenario& s, const Trajectory& traj, const Metrics& m) {
  using nlohmann::json;
  auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  json j;
  j["status"] = to_string(traj.status);
  if (traj.status != RunStatus::ok) {
    j["failure"] = {{"message", traj.message},
                    {"time_s", traj.fail_time},
                    {"last_good_sample", traj.last_good_sample()}};
  }
  j["samples_planned"] = traj.planned;
  j["samples_logged"] = static_cast<long>(traj.samples.size());
  json fit, rms, mx;
  for (int i = 0; i < kTrackedCount; ++i) {
    if (i != kTrPsi) fit[kTrackedNames[i]] = opt(m.fitness[i]);
    rms[kTrackedNames[i]] = m.rms_error[i];
    mx[kTrackedNames[i]] = m.max_abs_error[i];
  }
  fit["average"] = opt(m.fitness_average);
  j["fitness_percent"] = fit;
  j["fitness_note"] = "eq. (85) over the logged samples; psi is undefined since psi_d = 0";
  j["rms_error"] = rms;
  j["max_abs_error"] = mx;
  j["error_units"] = "m for x, y, z; rad for phi, theta, psi";
  if (traj.status == RunStatus::ok) {
    json fs = json::array();
    for (int i = 0; i < kStateDim; ++i) fs.push_back(traj.final_state[i]);
    j["final_state"] = fs;
  }
  j["solver_stats"] = {{"steps", traj.solver.steps},
                       {"rhs_evals", traj.solver.rhs_evals},
                       {"err_test_fails", traj.solver.err_test_fails},
                       {"nonlin_iters", traj.solver.nonlin_iters},
                       {"nonlin_conv_fails", traj.solver.nonlin_conv_fails},
                       {"intervals", traj.solver.intervals}};
  j["wall_s"] = traj.wall_s;
  j["config"] = to_json(s);
  j["program"] = {{"name", "vtolverify"}, {"version", kVersion}, {"sundials", sundials_version()}};
  return j;
}

}  // namespace vtol

#include "vtolverify/output/run_output.hpp"

#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <optional>
#include <fstream>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "vtolverify/analysis/linear/admissibility.hpp"
#include "vtolverify/analysis/measures/chattering.hpp"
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

std::array<QsmResult, kChannelCount> run_bands(const Scenario& s, const Trajectory& traj) {
  const DistVec d = s.disturbance.bounds();
  const Gains& G = s.controller.gains;
  std::array<std::optional<double>, kChannelCount> bands;
  for (int c = 0; c < kChannelCount; ++c) {  // (36), (66)-(68): the band of the reaching law
    bands[c] = qsm_band(s.controller.type, G.k1[c], G.k2[c], s.sim.t_s, d[c]);
  }
  return analyse_qsm(traj, bands);
}

namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// tracking_error: max |e_a| against kTrackingRelative * range(a_d) + kTrackingFloor (header).
void check_tracking(const Trajectory& traj, const Metrics& m, std::vector<RunWarning>& failures) {
  if (traj.samples.empty()) return;
  const int tracked[3] = {kTrX, kTrY, kTrZ};
  for (int a = 0; a < 3; ++a) {
    double lo = traj.samples.front().ref[a].pos, hi = lo;
    for (const Sample& x : traj.samples) {
      lo = std::min(lo, x.ref[a].pos);
      hi = std::max(hi, x.ref[a].pos);
    }
    const double limit = kTrackingRelative * (hi - lo) + kTrackingFloor;
    const double e = m.max_abs_error[tracked[a]];
    if (!(e <= limit)) {
      failures.push_back({"tracking_error", std::string("max |e_") + kTrackedNames[tracked[a]] + "| = " + num(e) +
                                                " m exceeds " + num(kTrackingRelative * 100.0) + " % of the reference's range " +
                                                num(hi - lo) + " m + " + num(kTrackingFloor) + " m = " + num(limit) + " m"});
    }
  }
}

// gains_inadmissible: the deciding conditions of check-gains that fail (header).
void check_admissibility(const Scenario& s, std::vector<RunWarning>& w) {
  const LoopModel model = s.sim.plant == PlantKind::euler ? LoopModel::euler : LoopModel::zoh;
  for (const Condition& c : check_gains(s)) {
    if (c.pass || !decides_admissibility(c, s.controller.type, model)) continue;
    w.push_back({"gains_inadmissible", c.channel + "." + c.id + " (" + c.reference + "): value " + num(c.value) + " " +
                                           c.relation + " " + (c.limit ? num(*c.limit) : std::string("(undefined)")) +
                                           " fails"});
  }
}

// sample_time_coarse: t_s lambda_c > kMaxTsLambda, or fewer than kMinSamplesPerFlight samples.
void check_sample_time(const Scenario& s, std::vector<RunWarning>& w) {
  for (int c = 0; c < kChannelCount; ++c) {
    const double u = s.sim.t_s * s.controller.gains.lambda[c];
    if (u > kMaxTsLambda) {
      w.push_back({"sample_time_coarse", std::string("t_s lambda_") + kChannelNames[c] + " = " + num(u) + " > " +
                                             num(kMaxTsLambda) + " (t_s = " + num(s.sim.t_s) +
                                             " s): the surface pole 1 - t_s lambda (31) is negative"});
    }
  }
  if (s.sample_count() < kMinSamplesPerFlight) {
    w.push_back({"sample_time_coarse", std::to_string(s.sample_count()) + " samples over T = " + num(s.sim.T) +
                                           " s (t_s = " + num(s.sim.t_s) + " s), fewer than " +
                                           std::to_string(kMinSamplesPerFlight)});
  }
}

}  // namespace

RunVerdict run_verdict(const Scenario& s, const Trajectory& traj, const Metrics& m,
                       const std::array<QsmResult, kChannelCount>& bands) {
  RunVerdict v;
  std::vector<RunWarning> failures;
  if (traj.status != RunStatus::ok) {
    failures.push_back({"status", std::string("status ") + to_string(traj.status) + ": " + traj.message});
  }
  check_tracking(traj, m, failures);
  check_admissibility(s, failures);  // a loop the flown plant's linear model calls unstable has failed
  check_sample_time(s, v.warnings);
  for (int c = 0; c < kChannelCount; ++c) {
    if (bands[c].verdict != "fails") continue;
    v.warnings.push_back({"band_fails", std::string("S_") + kChannelNames[c] + " leaves its band " +
                                            num(bands[c].band.value_or(0.0)) + " after reaching it: max |S| " +
                                            num(bands[c].max_abs_after_reaching) + ", inside " +
                                            num(100.0 * bands[c].inside_fraction) + " %"});
  }
  v.verdict = !failures.empty() ? "failed" : v.warnings.empty() ? "ok" : "warning";
  v.warnings.insert(v.warnings.begin(), failures.begin(), failures.end());
  return v;
}

nlohmann::json summary_json(const Scenario& s, const Trajectory& traj, const Metrics& m) {
  using nlohmann::json;
  auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  json j;
  j["status"] = to_string(traj.status);
  const std::array<QsmResult, kChannelCount> bands = run_bands(s, traj);
  const RunVerdict v = run_verdict(s, traj, m, bands);
  j["verdict"] = v.verdict;
  json warn = json::array();
  for (const RunWarning& w : v.warnings) warn.push_back({{"code", w.code}, {"message", w.message}});
  j["warnings"] = warn;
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
  json sl;
  for (int c = 0; c < kChannelCount; ++c) {
    const QsmResult& q = bands[c];
    sl[kChannelNames[c]] = {{"band", opt(q.band)},
                            {"reaching_step", q.reaching_step ? json(*q.reaching_step) : json(nullptr)},
                            {"max_abs_S_after_reaching", q.reaching_step ? json(q.max_abs_after_reaching) : json(nullptr)},
                            {"inside_fraction_after_reaching", q.reaching_step ? json(q.inside_fraction) : json(nullptr)},
                            {"band_holds", q.verdict == "holds"},
                            {"band_verdict", q.verdict}};
  }
  j["sliding_bands"] = sl;
  // Each applied input's saturation and chattering (analysis/measures/chattering.hpp), over the samples.
  json in;
  for (const ChatterResult& c : analyse_chattering(traj, s.sim.t_s)) {
    in[kInputNames[c.input]] = {{"saturation_fraction", c.saturation_fraction},
                                {"sign_flip_rate", c.sign_flip_rate},
                                {"increment_reversal_rate", c.increment_reversal_rate},
                                {"total_variation_per_s", c.total_variation_per_s},
                                {"nyquist_power_share", c.nyquist_power_share}};
  }
  j["inputs"] = in;
  j["inputs_units"] = "shares in [0, 1]; total_variation_per_s in N/s (u_t) or N m/s (torques)";
  j["sliding_bands_units"] = "band and max_abs_S_after_reaching in m/s for z, rad/s for phi, theta, psi; "
                             "inside_fraction_after_reaching a share in [0, 1]";
  j["sliding_bands_note"] = "band: qsm_band, the ultimate bound of the reaching law (36), (66)-(68) on the Euler model "
                            "with the scenario's disturbance bound (the report's and the campaign's band)";
  j["integrator"] = s.sim.plant == PlantKind::euler ? "none (euler plant)" : to_string(s.sim.integrator);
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

namespace {

// The columns the run figures draw, by trajectory_csv's header names.
const char* const kPlotColumns[] = {"t [s]", "x [m]", "y [m]", "z [m]", "x_d [m]", "y_d [m]", "z_d [m]", "phi [rad]",
                                    "theta [rad]", "psi [rad]", "phi_d [rad]", "theta_d [rad]", "u_t [N]", "tau_phi [N*m]",
                                    "tau_theta [N*m]", "tau_psi [N*m]", "S_z [m/s]", "S_phi [rad/s]", "S_theta [rad/s]",
                                    "S_psi [rad/s]"};

// The finite bands of summary.json beside the trajectory, where it has them.
std::array<std::optional<double>, kChannelCount> summary_bands(const std::filesystem::path& csv_path) {
  std::array<std::optional<double>, kChannelCount> out{};
  std::ifstream in(csv_path.parent_path() / "summary.json");
  if (!in) return out;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (!j.is_object() || !j.contains("sliding_bands")) return out;
  for (int c = 0; c < kChannelCount; ++c) {
    const nlohmann::json& b = j["sliding_bands"].value(kChannelNames[c], nlohmann::json());
    if (b.is_object() && b.contains("band") && b["band"].is_number() && std::isfinite(b["band"].get<double>())) {
      out[c] = b["band"].get<double>();
    }
  }
  return out;
}

}  // namespace

std::optional<RunFile> read_run_file(const std::filesystem::path& csv_path, std::string& error) {
  std::ifstream in(csv_path);
  if (!in) {
    error = "cannot read '" + csv_path.string() + "'";
    return std::nullopt;
  }
  std::string header;
  std::getline(in, header);
  std::vector<std::string> names;
  {
    std::stringstream hs(header);
    std::string n;
    while (std::getline(hs, n, ',')) names.push_back(n);
  }
  std::vector<int> idx;
  for (const char* w : kPlotColumns) {
    const auto it = std::find(names.begin(), names.end(), w);
    if (it == names.end()) {
      error = "'" + csv_path.string() + "' has no column '" + w + "' (is it a vtolverify trajectory.csv?)";
      return std::nullopt;
    }
    idx.push_back(static_cast<int>(it - names.begin()));
  }
  std::vector<std::array<double, 21>> rows;
  std::string line;
  long lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    std::vector<double> v;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) {
      char* end = nullptr;
      v.push_back(std::strtod(cell.c_str(), &end));
      if (end == cell.c_str() || *end != '\0') {
        error = "'" + csv_path.string() + "' line " + std::to_string(lineno) + ": '" + cell + "' is not a number";
        return std::nullopt;
      }
    }
    if (v.size() != names.size()) {
      error = "'" + csv_path.string() + "' line " + std::to_string(lineno) + " has " + std::to_string(v.size()) +
              " fields, the header " + std::to_string(names.size());
      return std::nullopt;
    }
    std::array<double, 21> r{};
    for (std::size_t i = 0; i < idx.size(); ++i) r[i] = v[static_cast<std::size_t>(idx[i])];
    rows.push_back(r);
  }
  if (rows.empty()) {
    error = "'" + csv_path.string() + "' has no samples";
    return std::nullopt;
  }
  return RunFile{std::move(rows), summary_bands(csv_path)};
}

}  // namespace vtol

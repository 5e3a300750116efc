#include "vtolverify/studies/repair.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "studies/parallel.hpp"
#include "vtolverify/analysis/measures/chattering.hpp"
#include "vtolverify/analysis/measures/qsm.hpp"
#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/studies/grid.hpp"
#include "vtolverify/sim/simulator.hpp"

namespace vtol {

Scenario repair_scenario(const Scenario& base, const Gains& gains, double ts, DesignModel design) {
  Scenario s = base;
  s.controller.gains = gains;
  s.sim.t_s = ts;
  s.sim.plant = PlantKind::hybrid;
  s.sim.integrator = IntegratorKind::cvode;
  s.controller.type = ControllerType::dtqsmc;
  s.controller.feedforward = Feedforward::consistent;
  s.controller.design_model = design;
  return s;
}

namespace {

// The channel's input: u_t for z, the channel's torque otherwise (InputIndex = ChannelIndex).
void fly_and_certify(const Scenario& s, RepairCell& cell) {
  const Trajectory traj = simulate(s);
  cell.status = to_string(traj.status);
  const std::array<ChatterResult, kInputDim> chat = analyse_chattering(traj, s.sim.t_s);
  const DistVec d = s.disturbance.bounds();
  const Certificate cert = certify(s, {kChZ, kChPhi, kChTheta, kChPsi});
  for (int c = 0; c < 4; ++c) {
    RepairChannel& r = cell.ch[c];
    const Gains& G = s.controller.gains;
    r.euler_band = qsm_band(s.controller.type, G.k1[c], G.k2[c], s.sim.t_s, d[c]);
    for (const Sample& smp : traj.samples) {
      if (std::abs(smp.ctrl.S[c]) > r.max_abs_S) r.max_abs_S = std::abs(smp.ctrl.S[c]), r.max_abs_S_t = smp.t;
    }
    r.saturation_share = chat[c].saturation_fraction;
    r.sign_flip_rate = chat[c].sign_flip_rate;
    const ChannelCertificate& cc = cert.channels[static_cast<std::size_t>(c)];
    r.certified = cc.band;
    r.certificate_status = cc.status;
    r.reason = cc.reason;
  }
}

// Tunes at every grid t_s (band objective, zoh design); returns false when interrupted.
bool tune_all(const Scenario& base, const RepairOptions& o, int jobs, RepairData& out) {
  out.tuned.resize(std::size(kGridSampleTimes));
  const std::vector<char> done = run_parallel(
      out.tuned.size(), jobs,
      [&](std::size_t i) {
        TuneOptions to;
        to.budget = o.tune_budget;
        to.free_lambda = true;  // lambda in [lambda_84 / 2, ...]: (86)'s surface is in the box
        // The band against (84)'s and (86)'s under the same outer loop: the inner gains only,
        // held to stability (the sign-off's requirements are assess's and tune's business).
        to.outer = false;
        Scenario sc = repair_scenario(base, base.controller.gains, kGridSampleTimes[i], DesignModel::zoh);
        sc.requirements = stability_only();
        out.tuned[i] = tune(sc, to);
        return !stop_requested();
      },
      [](std::size_t, std::size_t) {});
  return std::all_of(done.begin(), done.end(), [](char c) { return c != 0; });
}

}  // namespace

RepairData run_repair(const Scenario& base, const RepairOptions& o, int jobs, bool progress) {
  const auto start = std::chrono::steady_clock::now();
  RepairData out;
  out.options = o;
  if (!o.enabled) return out;
  out.planned = 4 * std::size(kGridSampleTimes) + (o.own ? 1 : 0);
  if (!tune_all(base, o, jobs, out)) {
    out.interrupted = true;
    return out;
  }
  std::vector<RepairCell> plan;
  for (std::size_t i = 0; i < std::size(kGridSampleTimes); ++i) {
    const double ts = kGridSampleTimes[i];
    plan.push_back({"paper84", ts, DesignModel::euler, Gains::paper84(), "", {}});
    plan.push_back({"paper84", ts, DesignModel::zoh, Gains::paper84(), "", {}});
    plan.push_back({"paper86", ts, DesignModel::zoh, Gains::paper86(), "", {}});
    plan.push_back({"tuned", ts, DesignModel::zoh, out.tuned[i].tuned.controller.gains, "", {}});
  }
  if (o.own) plan.push_back({"scenario", o.own->sim.t_s, o.own->controller.design_model, o.own->controller.gains, "", {}});
  const std::vector<char> finished = run_parallel(
      plan.size(), jobs,
      [&](std::size_t i) {
        const bool own = plan[i].gains == "scenario";
        fly_and_certify(own ? *o.own : repair_scenario(base, plan[i].used, plan[i].ts, plan[i].design), plan[i]);
        return !stop_requested();
      },
      [&](std::size_t i, std::size_t n) {
        if (progress) {
          std::fprintf(stderr, "[%zu/%zu] repair %s %s t_s=%g\n", n, plan.size(), plan[i].gains.c_str(),
                       to_string(plan[i].design), plan[i].ts);
        }
      });
  for (std::size_t i = 0; i < plan.size(); ++i) {
    if (finished[i]) out.cells.push_back(std::move(plan[i]));
  }
  out.interrupted = out.cells.size() < out.planned;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace vtol

#include "vtolverify/rendering/certify_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "vtolverify/io/files.hpp"
#include "vtolverify/model/disturbance_table.hpp"
#include "vtolverify/output/format.hpp"

namespace vtol {

namespace {

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json trials_json(const std::vector<FalsifierTrial>& trials) {
  nlohmann::json a = nlohmann::json::array();
  for (const FalsifierTrial& t : trials) {
    a.push_back({{"seed", t.seed},
                 {"simulations", t.simulations},
                 {"simulations_to_falsify",
                  t.simulations_to_falsify ? nlohmann::json(*t.simulations_to_falsify) : nlohmann::json(nullptr)},
                 {"best", finite_or_null(t.best)}});
  }
  return a;
}

nlohmann::json to_json(const HorizonFalsifierResult& h) {
  return {{"objective", to_string(h.objective)},
          {"horizon", h.horizon},
          {"dimension", h.dimension},
          {"threshold", h.threshold},
          {"falsification_rate", h.falsification_rate},
          {"median_simulations_to_falsify", opt_json(h.median_simulations_to_falsify)},
          {"trials", trials_json(h.trials)},
          {"best_search", finite_or_null(h.best_search)},
          {"witness_ratio", finite_or_null(h.witness.ratio)},
          {"witness_bound", h.witness.bound},
          {"witness_t", h.witness.t},
          {"witness_failed", h.witness.failed},
          {"witness_ratio_fine", finite_or_null(h.witness_fine)},
          {"witness_lower_end", finite_or_null(h.witness_low)},
          {"witness_status", to_string(h.witness_status)},
          {"contradiction", h.contradiction},
          {"outer_to_nominal", finite_or_null(h.outer_to_nominal)},
          {"outer_quantity", h.outer_quantity},
          {"outer_to_enclosure", finite_or_null(h.outer_to_enclosure)},
          {"target_k", h.target_k},
          {"witness_file", "witness_horizon.csv"},
          {"witness_flight_time_s", h.replay.sim.T},
          {"seconds", h.seconds}};
}

}  // namespace

nlohmann::json to_json(const CertifyRun& run) {
  nlohmann::json j = to_json(run.certificate);
  j["verdicts"] = nlohmann::json::array();
  for (const ChannelVerdict& v : run.channels) {
    nlohmann::json w = {{"channel", kChannelNames[v.channel]},
                        {"unit", unit_of(v.channel)},
                        {"euler_band", opt_json(v.euler_band)},
                        {"certified_band", opt_json(v.certificate.band)},
                        {"until", v.certificate.band && !std::isinf(v.certificate.until) ? nlohmann::json(v.certificate.until)
                                                                                         : nlohmann::json(nullptr)},
                        {"certificate_status", v.certificate.status},
                        {"certificate_reason", v.certificate.reason},
                        {"nominal_max_abs_S", v.nominal_max},
                        {"verdict", v.verdict},
                        {"tightness", opt_json(v.tightness)},
                        {"contradiction", v.contradiction},
                        {"witness_outer_ratio", opt_json(v.witness_outer_ratio)},
                        {"witness_proven", v.witness_proven}};
    if (v.falsifier) {
      const FalsifierResult& f = *v.falsifier;
      w["witness_band"] = f.witness_band;
      w["witness_flown"] = f.witness_flown;
      w["witness_error"] = f.witness_error;
      w["witness_band_search"] = f.witness_band_search;
      w["witness_status"] = to_string(f.witness_status);
      w["target_k"] = f.target_k;
      w["window"] = f.window;
      w["falsification_rate"] = f.falsification_rate;
      w["median_simulations_to_falsify"] = opt_json(f.median_simulations_to_falsify);
      w["trials"] = trials_json(f.trials);
      w["falsifier_seconds"] = f.seconds;
      w["witness_file"] = std::string("witness_") + kChannelNames[v.channel] + ".csv";
      w["witness_flight_time_s"] = f.replay.sim.T;
    } else {
      w["witness_band"] = nullptr;
    }
    j["verdicts"].push_back(w);
  }
  j["horizon_falsifier"] = run.horizon ? to_json(*run.horizon) : nlohmann::json(nullptr);
  if (!run.horizon_skipped.empty()) j["horizon_falsifier_skipped"] = run.horizon_skipped;
  j["scenario"] = to_json(run.scenario);  // what a flight checked against it must fly
  j["seconds_total"] = run.seconds;
  j["complete"] = !run.interrupted;
  return j;
}

namespace {

std::string horizon_markdown(const HorizonFalsifierResult& h, const std::string& replay_prefix) {
  int flown = 0;
  for (const FalsifierTrial& t : h.trials) flown += t.simulations;
  std::string md = "\n## Horizon falsifier\n\nEvery channel at once over the horizon [0, " + fmt6(h.horizon) +
                   " s] (horizon_falsifier.hpp: per-sample windows at each channel's worst time, bang-bang carriers "
                   "near the outer oscillator's frequency, delta_z modulated by the attitude's sign), objective " +
                   to_string(h.objective) + ", " + std::to_string(h.dimension) + " decision variables; " +
                   std::to_string(h.trials.size()) + " trials, " + std::to_string(flown) +
                   " simulations flown; falsification rate " + fmt(h.falsification_rate) + " (J > " + fmt(h.threshold) + ")" +
                   (h.median_simulations_to_falsify ? ", median " + fmt(*h.median_simulations_to_falsify) + " simulations" : "") +
                   ".\n\n";
  auto fmt10 = [](double v) { return fmt(v, "%.10g"); };  // a ratio near 1 needs its digits
  md += "- The best signal's largest ratio to a certified bound: " + fmt10(h.witness.ratio) + " of " + h.witness.bound +
        " at t = " +
        fmt6(h.witness.t) + " s on CVODE (" + fmt10(h.witness_fine) + " at tolerances / 100, lower end " +
        fmt10(h.witness_low) + "; " + fmt10(h.best_search) + " is the objective on the search integrator)" +
        (h.contradiction ? " **CONTRADICTION: a flight leaves the certificate**" : "") + ".\n";
  md += "- Its outer loop: " + fmt(h.outer_to_nominal) + " times the nominal flight's (" + h.outer_quantity + "), " +
        fmt(h.outer_to_enclosure) + " of the certified enclosure.\n";
  md += "- Replay, from this folder: `" + replay_prefix + " --disturbance-table witness_horizon.csv --T " + fmt6(h.replay.sim.T) +
        " --integrator cvode --out replay_horizon`\n";
  return md;
}

}  // namespace

std::string certify_markdown(const CertifyRun& run, const std::string& replay_prefix) {
  const Scenario& s = run.scenario;
  std::string md = run.interrupted ? "# Certificates of the quasi-sliding band (INCOMPLETE: interrupted; the "
                                     "falsifier's trials were cut short)\n\n"
                                   : "# Certificates of the quasi-sliding band\n\n";
  const Certificate& C = run.certificate;
  std::string initial = "the state on the reference (S = e = 0 on every channel, x and y on theirs, checked)";
  if (C.initial_box) {
    const InitialBox& b = *C.initial_box;
    initial = "every start within the box about the reference (half-widths x " + fmt6(b.x) + ", y " + fmt6(b.y) + ", z " +
              fmt6(b.z) + " m; x_dot " + fmt6(b.x_dot) + ", y_dot " + fmt6(b.y_dot) + ", z_dot " + fmt6(b.z_dot) +
              " m/s; phi " + fmt6(b.phi) + ", theta " + fmt6(b.theta) + ", psi " + fmt6(b.psi) + " rad; rates " +
              fmt6(b.phi_dot) + ", " + fmt6(b.theta_dot) + ", " + fmt6(b.psi_dot) + " rad/s), the reaching phase included";
  }
  md += "What is proven, and under what. Horizon: the samples t_k <= T = " + fmt6(C.T) + " s; " +
        (C.T_cert > 0.0 ? "the outer loop's proof reaches T_cert = " + fmt6(C.T_cert) + " s (" + std::to_string(C.phases) +
                              " phases)"
                        : std::string("the outer loop is not enclosed (no channel reading it is bounded)")) +
        (C.T_all > 0.0 ? "; after the mission, every sample up to T_all = " + fmt6(C.T_all) +
                             " s (the tail phase: the outer loop proven to decay, an invariant set)"
                       : C.T_cert > 0.0 ? "; not after T (" + C.all_time + ")" : std::string()) +
        ". Initial set: " + initial + ". Disturbances: every measurable delta_c(t) with "
        "|delta_c(t)| <= d_c on every channel at once. Proven: a **certified** band bounds |S_c(k)| at every such "
        "sample (for all time where the channel reads no other), with |e_c|, the torque, the tracking errors "
        "|e_x|, |e_y| and max |phi|, |theta| beside it; **certified up to T_cert** holds for t_k < T_cert only. "
        "The outer loop is inside the proof (an enclosure over the horizon), under the restrictions of the "
        "assumptions table (each checked). The loop is the one the flight computer flies: the law's floating-point "
        "rounding (and on the Euler plant the plant step's) is inside the proof, bounded from the flown code; the "
        "verdict reads the band of the law in exact arithmetic at the same envelope (exact_band), and a logged "
        "flight obeys the logged bounds (the band plus the logged values' rounding). Between samples nothing is claimed. The witness is a flown signal: a "
        "lower end of the supremum to the accuracy of its integrator (an estimate, not a proof), except where it "
        "is replayed on the exact map in ball arithmetic (psi with w_psi = 0): there a proven lower end.\n\n";
  if (C.T_cert > 0.0) md += "Certified outer loop (t_k < T_cert): |e_x| <= " + fmt6(C.outer.e[1]) + " m, |e_y| <= " + fmt6(C.outer.e[0]) +
        " m, |phi| <= " + fmt6(C.max_angle[0]) + " rad, |theta| <= " + fmt6(C.max_angle[1]) + " rad.\n\n";
  md += "Scenario: t_s = " + fmt6(s.sim.t_s) + " s, " + to_string(s.controller.type) + ", feed-forward " +
        to_string(s.controller.feedforward) + ", plant " + to_string(s.sim.plant) + ". ";
  md += "Verdicts on the paper's claim that S stays in the Euler band on this plant.\n\n";
  md += "| channel | unit | Euler band | nominal max|S| | witness | certified | certified / witness | verdict |\n";
  md += "|---|---|---|---|---|---|---|---|\n";
  for (const ChannelVerdict& v : run.channels) {
    md += std::string("| ") + kChannelNames[v.channel] + " | " + unit_of(v.channel) + " | " +
          (v.euler_band ? fmt(*v.euler_band) : "none") + " | " + fmt(v.nominal_max) + " | " +
          (v.falsifier ? fmt(v.falsifier->witness_band) : "not searched") + " | " +
          (!v.certificate.band ? std::string("undecided")
           : v.certificate.status == "certified" ? fmt(*v.certificate.band)
                                                 : fmt(*v.certificate.band) + " (up to " + fmt(v.certificate.until) + " s)") +
          " | " +
          (v.tightness ? fmt(*v.tightness) : "-") + " | " + v.verdict + (v.contradiction ? " **CONTRADICTION**" : "") +
          " |\n";
  }
  md += "\n## Certificates\n\n";
  for (const ChannelVerdict& v : run.channels) {
    const ChannelCertificate& c = v.certificate;
    md += std::string("- **") + kChannelNames[v.channel] + "**: " + c.status;
    if (!c.reason.empty()) md += " (" + c.reason + ")";
    if (c.band) {
      md += "; b_cert = " + fmt6(*c.band) + " " + unit_of(v.channel) + ", of which the disturbance alone " +
            fmt6(c.disturbance_part) + "; |e| <= " + fmt6(c.e_bound.value_or(0.0)) + "; inputs J = " + fmt(c.inputs[1]) +
            ", n = " + fmt(c.inputs[2]) + ", mu = " + fmt(c.inputs[3]) + ", q_ref = " + fmt(c.inputs[4]);
    }
    md += "; sampled-data spectral radius " + fmt6(c.spectral_radius) + ", " + std::to_string(c.terms) + " terms.\n";
  }
  md += "\nHorizon: " + run.certificate.horizon + ".\n\n## Assumptions\n\n| assumption | value | status | detail |\n|---|---|---|---|\n";
  for (const Assumption& a : run.certificate.assumptions) {
    md += "| " + a.name + " | " + a.value + " | " + a.status + " | " + a.detail + " |\n";
  }
  md += "\n## Falsifier\n\n";
  for (const ChannelVerdict& v : run.channels) {
    if (!v.falsifier) continue;
    const FalsifierResult& f = *v.falsifier;
    md += std::string("- **") + kChannelNames[v.channel] + "**: " + std::to_string(f.trials.size()) + " trials of " +
          std::to_string(f.trials.empty() ? 0 : f.trials[0].simulations) + "+ simulations, window " +
          std::to_string(f.window) + " samples before k* = " + std::to_string(f.target_k) +
          "; falsification rate " + fmt(f.falsification_rate) +
          (f.median_simulations_to_falsify ? ", median " + fmt(*f.median_simulations_to_falsify) + " simulations" : "") +
          "; witness " + fmt6(f.witness_band) +
          (v.witness_proven ? " (a proven lower end: the signal replayed on the exact map in ball arithmetic; " +
                                  fmt6(f.witness_flown) + " on CVODE; "
                            : " (its lower end: " + fmt6(f.witness_flown) + " on CVODE less the tolerance ladder's error bar " +
                                  fmt(f.witness_error) + "; ") +
          fmt6(f.witness_band_search) +
          " on the search integrator), " +
          "its outer loop at " + (v.witness_outer_ratio ? fmt(*v.witness_outer_ratio) : "-") + " of the certified enclosure; " + fmt(f.seconds) +
          " s.\n  Replay, from this folder: `" + replay_prefix + " --disturbance-table witness_" + kChannelNames[v.channel] +
          ".csv --T " + fmt6(f.replay.sim.T) + " --integrator cvode --out replay_" + kChannelNames[v.channel] + "`\n";
  }
  if (run.horizon) md += horizon_markdown(*run.horizon, replay_prefix);
  if (!run.horizon_skipped.empty()) md += "\n## Horizon falsifier\n\nNot run: " + run.horizon_skipped + ".\n";
  md += "\nComputed in " + fmt(run.seconds) + " s.\n";
  return md;
}

void write_certify(const CertifyRun& run, const std::filesystem::path& dir, const std::string& replay_prefix) {
  for (const ChannelVerdict& v : run.channels) {
    if (v.falsifier) {
      write_disturbance_table((dir / (std::string("witness_") + kChannelNames[v.channel] + ".csv")).string(),
                              v.falsifier->witness);
    }
  }
  if (run.horizon) write_disturbance_table((dir / "witness_horizon.csv").string(), run.horizon->signal);
  write_file_atomic(dir / "certify.json", to_json(run).dump(2) + "\n");
  write_file_atomic(dir / "certify.md", certify_markdown(run, replay_prefix));
}

}  // namespace vtol

#include "vtolverify/report/certify.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <memory>
#include <stdexcept>

#include "vtolverify/analysis/qsm.hpp"
#include "vtolverify/io/files.hpp"
#include "vtolverify/io/interrupt.hpp"
#include "vtolverify/model/disturbance_table.hpp"
#include "vtolverify/sim/simulator.hpp"

#include "report/format.hpp"

namespace vtol {

namespace {

std::string fmt6(double v) { return fmt(v, "%.6g"); }


}  // namespace

std::string certify_verdict(const std::optional<double>& euler_band, const ChannelCertificate& cert,
                            const std::optional<double>& witness) {
  if (!euler_band) return "undecided";  // no band is claimed (|k1| >= 1)
  // The paper's band is a claim about its law in exact arithmetic: judged by that law's
  // certificate (the flown loop's is larger by the rounding, which the outputs state).
  const std::optional<double>& band = cert.exact_band ? cert.exact_band : cert.band;
  if (band && *band <= *euler_band) return "holds (certified)";
  if (witness && *witness > *euler_band) return "fails (witness)";
  return "undecided";
}

CertifyRun run_certify(const Scenario& s, const CertifyRunOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  CertifyRun run;
  run.scenario = s;
  run.certificate = certify(s, o.channels, o.certificate);
  std::shared_ptr<const Trajectory> calm;  // the falsifier's calm flight, one for every channel
  for (std::size_t i = 0; i < o.channels.size(); ++i) {
    const int c = o.channels[i];
    ChannelVerdict v;
    v.channel = c;
    v.certificate = run.certificate.channels[i];
    v.nominal_max = run.certificate.nominal_max_abs_S[c];
    // The Euler band: where the reaching law's image is exact (k1 <= 0 <= k2, header of
    // certificate.hpp) the least verified invariant interval, equal to qsm_band to its
    // stopping rule (1e-14) and comparable with a certificate bit for bit on the Euler plant;
    // elsewhere qsm_band.
    const double k1 = s.controller.gains.k1[c], k2 = s.controller.gains.k2[c], d = s.disturbance.ch[c].bound();
    v.euler_band = k1 <= 0.0 && k2 >= 0.0
                       ? euler_certified_band(k1, k2, s.sim.t_s, d, s.controller.type == ControllerType::dtsmc)
                       : qsm_band(s.controller.type, k1, k2, s.sim.t_s, d);
    std::optional<double> witness;
    if (o.falsify && s.sim.plant == PlantKind::hybrid) {
      if (!calm) calm = std::make_shared<const Trajectory>(falsifier_calm_flight(s));
      FalsifierOptions fo = o.falsifier;
      fo.calm = calm;
      fo.threshold = v.euler_band;           // counted: the paper's claim falsified
      fo.stop_at = v.certificate.logged_band ? v.certificate.logged_band : v.certificate.band;  // only past a proof
      v.falsifier = falsify(s, c, fo);
      FalsifierResult& f = *v.falsifier;
      if (const std::optional<double> exact =
              exact_replay_peak(f.replay, c, f.witness, static_cast<long>(f.replay.sim.T / s.sim.t_s + 0.5))) {
        f.witness_band = *exact;  // proven: where the map is exact, the witness's lower end needs no ladder
        f.witness_error = f.witness_flown - *exact;
        v.witness_proven = true;
      }
      witness = f.witness_band;
      const Trajectory tr = simulate(v.falsifier->replay);
      const double until = v.certificate.band ? v.certificate.until : 0.0;
      const Certificate& C = run.certificate;
      v.witness_outer_ratio = outer_ratio(measure_outer_envelope(tr, v.falsifier->replay, until), C.logged_outer());
      if (v.certificate.band && v.falsifier->replay.sim.T <= until) {  // the witness flies within the proof's horizon
        // The witness is a flight of the flown law (or, proven, of the exact map below it): the
        // bound a logged S obeys.
        const double logged = v.certificate.logged_band.value_or(*v.certificate.band);
        v.contradiction = *witness > logged;
        if (*witness > 0.0) v.tightness = logged / *witness;
      }
    }
    v.verdict = certify_verdict(v.euler_band, v.certificate, witness);
    run.channels.push_back(std::move(v));
  }
  const bool certified = std::any_of(run.certificate.channels.begin(), run.certificate.channels.end(),
                                     [](const ChannelCertificate& c) { return c.band.has_value(); });
  if (o.falsify && o.horizon.budget > 0) {
    const DistVec d = s.disturbance.bounds();
    if (s.sim.plant != PlantKind::hybrid) {
      run.horizon_skipped = "the horizon falsifier searches the true plant only (this scenario flies the Euler plant)";
    } else if (!certified) {
      run.horizon_skipped = "no channel is certified: no bound to falsify";
    } else if (d.maxCoeff() <= 0.0) {
      run.horizon_skipped = "every disturbance bound d_c is 0: nothing to search";
    } else if (!stop_requested()) {
      run.horizon = falsify_horizon(s, run.certificate, o.horizon);
    }
  }
  run.interrupted = stop_requested();
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

bool CertifyRun::contradiction() const {
  return (horizon && horizon->contradiction) ||
         std::any_of(channels.begin(), channels.end(), [](const ChannelVerdict& v) { return v.contradiction; });
}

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

// The first key path at which a and b differ ("" if none).
std::string first_difference(const nlohmann::json& a, const nlohmann::json& b, const std::string& path) {
  auto at = [&](const std::string& k) { return path.empty() ? k : path + "." + k; };
  if (!a.is_object() || !b.is_object()) return a == b ? "" : (path.empty() ? "the scenario" : path);
  for (auto it = a.begin(); it != a.end(); ++it) {
    if (!b.contains(it.key())) return at(it.key());
    if (std::string d = first_difference(*it, b.at(it.key()), at(it.key())); !d.empty()) return d;
  }
  for (auto it = b.begin(); it != b.end(); ++it) {
    if (!a.contains(it.key())) return at(it.key());
  }
  return "";
}

// The value at a dotted key path, as text.
std::string value_at(const nlohmann::json& j, const std::string& path) {
  const nlohmann::json* v = &j;
  std::size_t from = 0;
  while (v->is_object()) {
    const std::size_t dot = path.find('.', from);
    const std::string key = path.substr(from, dot == std::string::npos ? std::string::npos : dot - from);
    if (!v->contains(key)) return "(absent)";
    v = &v->at(key);
    if (dot == std::string::npos) break;
    from = dot + 1;
  }
  return v->dump();
}

}  // namespace

void check_certificate_scenario(const nlohmann::json& cert, const Scenario& s) {
  if (!cert.is_object() || !cert.contains("scenario") || !cert.contains("channels")) {
    throw std::invalid_argument("it is not a certify.json with its scenario (keys 'scenario' and 'channels'); "
                                "certify the scenario again");
  }
  nlohmann::json a = cert.at("scenario"), b = to_json(s);
  const bool box = cert.contains("initial_box") && !cert.at("initial_box").is_null();
  for (nlohmann::json* j : {&a, &b}) {  // what a checked flight may change
    for (const char* k : {"disturbance", "solver", "arkode"}) j->erase(k);
    for (const char* k : {"T", "samples", "integrator", "seed"}) (*j)["simulation"].erase(k);
    if (box) j->erase("initial_state");  // any start within the certified box (checked below)
  }
  if (const std::string d = first_difference(a, b, ""); !d.empty()) {
    throw std::invalid_argument("it certifies another scenario: '" + d + "' is " + value_at(a, d) + " there and " +
                                value_at(b, d) + " in this flight");
  }
  if (box) {  // the flight's start: within the box about the reference at t = 0
    const nlohmann::json& ib = cert.at("initial_box");
    const std::array<double, 12> off = initial_offsets(s);
    for (std::size_t i = 0; i < off.size(); ++i) {
      const char* key = kInitialBoxFields[i].name;
      if (!(std::abs(off[i]) <= ib.at(key).get<double>())) {
        throw std::invalid_argument(std::string("the flight starts outside the certified initial box: its ") + key +
                                    " offset " + fmt6(off[i]) + " is beyond the half-width " + fmt6(ib.at(key).get<double>()));
      }
    }
  }
  const DistVec bounds = s.disturbance.bounds();
  for (int c = 0; c < kChannelCount; ++c) {
    const double d = cert.at("scenario").at("disturbance").at(kChannelNames[c]).at("bound").get<double>();
    if (!(bounds[c] <= d)) {
      throw std::invalid_argument(std::string("the flight's disturbance bound on ") + kChannelNames[c] + " is " +
                                  fmt6(bounds[c]) + ", above the certificate's d = " + fmt6(d));
    }
  }
}

namespace {

// The peak of one quantity of a flight over the samples the bound holds at, and its instant:
// t_k <= until, or t_k < until where the proof ends there (`strict`: certified up to T_cert).
struct Peak {
  double v = 0.0, t = 0.0;
};
template <class F>
Peak peak(const Trajectory& tr, double until, bool strict, F value) {
  Peak p;
  for (const Sample& m : tr.samples) {
    if (strict ? m.t >= until : m.t > until) break;
    const double v = std::abs(value(m));
    if (v > p.v) p = {v, m.t};
  }
  return p;
}

// The bound of one quantity and a flight's peak of it, with the lower end from the ladder.
void check_one(CertificateCheck& out, const std::string& what, double bound, const std::string& unit, const Peak& p,
               const Peak& q) {
  auto fmt10 = [](double v) { return fmt(v, "%.10g"); };  // the bounds can be tight: ten digits
  // The lower end: the smaller of the two rungs' peaks less their difference, the ladder's
  // estimate of the error (the fine rung has an error of its own).
  const double low = std::min(p.v, q.v) - std::abs(p.v - q.v);
  out.lines.push_back("  max" + what + " " + fmt10(p.v) + " (lower end " + fmt10(low) + ") <= " + fmt10(bound) + " " +
                      unit + (low <= bound ? "" : " VIOLATED"));
  if (!out.violation && !(low <= bound)) {
    out.violation = what + " = " + fmt10(p.v) + " " + unit + " at t = " + fmt6(p.t) + " s (lower end " + fmt10(low) +
                    ") is above the certified bound " + fmt10(bound);
  }
}

}  // namespace

CertificateCheck check_flight(const nlohmann::json& cert, const Trajectory& t, const Trajectory& fine, const Scenario& s) {
  CertificateCheck out;
  if (fine.status != t.status) {
    out.violation = std::string("the flight ends ") + to_string(t.status) + " at the scenario's tolerances but " +
                    to_string(fine.status) + " at tolerances / 100: its integration error is not small";
  }
  const double inf = std::numeric_limits<double>::infinity();
  double outer_until = -1.0;  // the outer loop's bounds hold where every channel reading it does
  bool outer_strict = false;
  for (const nlohmann::json& cc : cert.at("channels")) {
    const std::string name = cc.at("channel").get<std::string>();
    const int c = static_cast<int>(std::find(std::begin(kChannelNames), std::end(kChannelNames), name) - std::begin(kChannelNames));
    if (c >= kChannelCount) throw std::invalid_argument("unknown channel '" + name + "' in the certificate");
    if (cc.at("certified_band").is_null()) {
      out.lines.push_back(name + ": not checked, undecided (" + cc.value("reason", std::string()) + ")");
      continue;
    }
    const double until = cc.value("for_all_time", false) ? inf : cc.at("until").get<double>();
    const bool strict = cc.at("status") != "certified";  // certified up to T_cert: t_k < T_cert
    if (cc.value("reads_outer_loop", true)) {
      outer_until = std::max(outer_until, until);
      outer_strict = strict;
    }
    out.lines.push_back(name + " (samples t_k " + (strict ? "< " : "<= ") +
                        (std::isinf(until) ? std::string("the end") : fmt6(until) + " s") + "):");
    auto both = [&](auto value) { return std::pair{peak(t, until, strict, value), peak(fine, until, strict, value)}; };
    auto [S, S2] = both([c](const Sample& m) { return m.ctrl.S[c]; });
    // What the flight computer logs obeys the logged bounds (the band plus the logged values'
    // rounding); a certificate written before they existed states only the band.
    check_one(out, "|S_" + name + "|", cc.value("logged_band", cc.at("certified_band").get<double>()), unit_of(c), S, S2);
    auto [e, e2] = both([c](const Sample& m) { return channel_tracking_error(m, c); });
    check_one(out, "|e_" + name + "|", cc.value("logged_e_bound", cc.at("e_bound").get<double>()), c == kChZ ? "m" : "rad", e, e2);
    if (!cc.at("torque_bound").is_null()) {
      const int u = c == kChZ ? kUt : kTauPhi + c - kChPhi;
      auto [T, T2] = both([u](const Sample& m) { return m.ctrl.u_cmd[u]; });  // commanded: no saturation is proven
      check_one(out, c == kChZ ? std::string("|u_t|") : "|tau_" + name + "|", cc.at("torque_bound").get<double>(),
                c == kChZ ? "N" : "N m", T, T2);
    }
  }
  if (outer_until > 0.0 && cert.contains("outer_loop")) {
    const nlohmann::json& ol_all = cert.at("outer_loop");
    nlohmann::json ol = ol_all;
    if (ol_all.contains("logged")) ol["certified"] = ol_all.at("logged");  // the logged quantities' bounds
    out.lines.push_back(std::string("outer loop (samples t_k ") + (outer_strict ? "< " : "<= ") +
                        (std::isinf(outer_until) ? std::string("the end") : fmt6(outer_until) + " s") + "):");
    auto both = [&](auto value) {
      return std::pair{peak(t, outer_until, outer_strict, value), peak(fine, outer_until, outer_strict, value)};
    };
    auto [ex, ex2] = both([](const Sample& m) { return m.X[kX] - m.ref[0].pos; });
    check_one(out, "|e_x|", ol.at("certified").at("theta_d").at("e").get<double>(), "m", ex, ex2);
    auto [ey, ey2] = both([](const Sample& m) { return m.X[kY] - m.ref[1].pos; });
    check_one(out, "|e_y|", ol.at("certified").at("phi_d").at("e").get<double>(), "m", ey, ey2);
    auto [ph, ph2] = both([](const Sample& m) { return m.X[kPhi]; });
    check_one(out, "|phi|", ol.at("max_abs_phi").get<double>(), "rad", ph, ph2);
    auto [th, th2] = both([](const Sample& m) { return m.X[kTheta]; });
    check_one(out, "|theta|", ol.at("max_abs_theta").get<double>(), "rad", th, th2);
    auto [rt, rt2] = both([](const Sample& m) { return m.ctrl.att_d[1]; });
    check_one(out, "|theta_d|", ol.at("certified").at("theta_d").at("r").get<double>(), "rad", rt, rt2);
    auto [rp, rp2] = both([](const Sample& m) { return m.ctrl.att_d[0]; });
    check_one(out, "|phi_d|", ol.at("certified").at("phi_d").at("r").get<double>(), "rad", rp, rp2);
    // The references' rates, second differences (true and predicted) and prediction errors,
    // measured as the certificate's enclosure defines them (the instants are not located).
    const double until = outer_strict ? std::nextafter(outer_until, -inf) : outer_until;
    const OuterEnvelope m = measure_outer_envelope(t, s, until), f = measure_outer_envelope(fine, s, until);
    const std::pair<const char*, std::array<double, 2> OuterEnvelope::*> fields[] = {
        {"r_dot", &OuterEnvelope::r_dot}, {"d2", &OuterEnvelope::d2}, {"d2p", &OuterEnvelope::d2p}, {"p", &OuterEnvelope::p},
        {"edot", &OuterEnvelope::edot}};
    const char* units[] = {"rad/s", "rad/s^2", "rad/s^2", "rad", "m/s"};
    for (int q = 0; q < 5; ++q) {
      for (int i = 0; i < 2; ++i) {
        const char* ref = i == 0 ? "phi_d" : "theta_d";
        check_one(out, std::string("|") + ref + " " + fields[q].first + "|",
                  ol.at("certified").at(ref).at(fields[q].first).get<double>(), units[q], {(m.*fields[q].second)[i], 0.0},
                  {(f.*fields[q].second)[i], 0.0});
      }
    }
  }
  return out;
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

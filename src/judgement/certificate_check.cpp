#include "vtolverify/judgement/certificate_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "vtolverify/output/format.hpp"

namespace vtol {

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

// The bound of one quantity and a flight's peak of it, with the lower end from the ladder.
void check_one(CertificateCheck& out, const std::string& what, double bound, const std::string& unit, const FlightPeak& p,
               const FlightPeak& q) {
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
    auto both = [&](auto value) { return std::pair{flight_peak(t, until, strict, value), flight_peak(fine, until, strict, value)}; };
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
      return std::pair{flight_peak(t, outer_until, outer_strict, value), flight_peak(fine, outer_until, outer_strict, value)};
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

}  // namespace vtol

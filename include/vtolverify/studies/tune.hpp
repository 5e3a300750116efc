#pragma once
// `vtolverify tune`: the gain search of analysis/searches/tuning.hpp; then, unless told not to, the
// sign-off stage: where the certificate (from the region's box, model/requirements.hpp) finds
// a channel's torque or thrust may saturate, that channel's reaching mode c = k1 - t_s k2 is
// slowed (k2 held) to the least c in [c, 0.95] at which it no longer does, by bisection on the
// certificate (7 halvings; each channel at most once; its conditions and requirements kept).
// The linear band grows as 1 / (1 - |c|): the stage trades band for torque, and says so.
// Then what the result is worth:
// every counted condition for the tuned gains beside (84) and (86) at the same t_s, law and
// design model; unless told not to, the certificate (certificate.hpp) of all four channels
// for the tuned scenario and for (84), (86) (the factor tuned / better of the two), and one
// hybrid flight of the tuned scenario (max|S| per channel after the first second, the
// share of samples each input saturated). Written as tuned.toml (a scenario file the
// reader accepts), tune.md, tune.json and figures/admissible_<channel>.png.
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "vtolverify/analysis/measures/chattering.hpp"  // kInputNames: the saturation shares per input
#include "vtolverify/analysis/proofs/certificate.hpp"
#include "vtolverify/analysis/searches/tuning.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/output/figures.hpp"

namespace vtol {

struct TuneRunOptions {
  TuneOptions search;
  bool certify = true;  // the certificates and the flight (header)
  bool repair_saturation = true;  // with certify: slow a channel the certificate finds saturating (header)
  int figure_grid = 81;  // points per axis of each admissible-region map (>= 2); 0: no maps
};

// A channel's admissible region for the figures: over k1 in (-1, 1) and log10 k2 in the seven
// decades below the search box's ceiling, at the tuned lambda, the ZOH margin 1 - rho where
// the point is admissible (tune_point, objective margin) and NaN where not; k1 fastest,
// figure_grid x figure_grid points.
struct AdmissibleMap {
  int n = 0;
  double lambda = 0.0;                        // 1/s
  double log10_k2_lo = 0.0, log10_k2_hi = 0.0;  // log10 of m/s^2 (z) or rad/s^2 (angles)
  std::vector<std::array<double, 3>> points;  // k1, log10 k2, margin or NaN
};

// One gain set at the tuned scenario's t_s, law and design model.
struct TuneCompared {
  std::string name;                  // tuned | paper84 | paper86
  Scenario scenario;
  std::vector<Condition> conditions;  // check_gains(scenario)
  std::vector<Condition> counted;     // those that count: the sliding channels' on zoh (decides_admissibility)
  std::optional<Certificate> certificate;
  /// Whether every counted condition holds.
  bool admissible() const {
    for (const Condition& c : counted) {
      if (!c.pass) return false;
    }
    return true;
  }
  /// Channel c's certified band, nullopt when not certified or not computed.
  std::optional<double> band(int c) const {
    if (!certificate) return std::nullopt;
    for (const ChannelCertificate& cc : certificate->channels) {
      if (cc.channel == c) return cc.band;
    }
    return std::nullopt;
  }
};

struct TuneRun {
  Scenario input;
  TuneRunOptions options;
  TuneResult result;
  std::vector<TuneCompared> sets;    // tuned, paper84, paper86
  bool flown = false;
  std::string flight_status;
  // Per channel: the tuned band over the better of (84)'s and (86)'s certified bands (nullopt
  // unless the tuned and one of them are certified), and the search box's k2 ceiling
  // (tune_k2_max; m/s^2 for z, rad/s^2 for the angles).
  std::array<std::optional<double>, kChannelCount> band_factor{};
  std::array<double, kChannelCount> k2_max{};
  std::array<AdmissibleMap, kChannelCount> maps{};  // empty with figure_grid = 0
  std::array<double, kChannelCount> flight_max_S{};  // after t = 1 s (units of S)
  std::array<double, kInputDim> saturation_fraction{};
  double seconds = 0;
  bool interrupted = false;          // a stop request cut the search or the certificates short
  // The tuned scenario certified from every start in the box x, y = +-requirements.region.
  std::optional<Certificate> region_certificate;
  // The requirements judged on the result: the loops' (TuneResult::requirements) and the
  // certificates': certificate (every channel certified over the horizon), saturation (the
  // certified torques and thrust within their limits), region, and all_time (the certificate's
  // tail phase closed: an invariant set after the mission; signoff_requirements).
  std::vector<RequirementCheck> requirements;
  // The sign-off stage (header): what it moved, and the certificates it computed.
  std::vector<std::string> signoff_moves;
  int signoff_certificates = 0;
};

/// The certificates' requirements of a tuned scenario (header): `cert` over its horizon,
/// `region` with the initial box; not evaluated where a certificate was not computed.
std::vector<RequirementCheck> signoff_requirements(const Scenario& s, const std::optional<Certificate>& cert,
                                                   const std::optional<Certificate>& region);

/// Searches, then certifies and flies the result (header). Throws std::runtime_error only
/// on a failure of the machinery.
TuneRun run_tune(const Scenario& s, const TuneRunOptions& o);


}  // namespace vtol

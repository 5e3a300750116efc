#pragma once
// `vtolverify tune`: the gain search of analysis/tuning.hpp; then, unless told not to, the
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

#include "vtolverify/analysis/certificate.hpp"
#include "vtolverify/analysis/tuning.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/output/figures.hpp"

namespace vtol {

struct TuneRunOptions {
  TuneOptions search;
  bool certify = true;  // the certificates and the flight (header)
  bool repair_saturation = true;  // with certify: slow a channel the certificate finds saturating (header)
  int figure_grid = 81;  // points per axis of each admissible-region figure (>= 2)
};

// One gain set at the tuned scenario's t_s, law and design model.
struct TuneCompared {
  std::string name;                  // tuned | paper84 | paper86
  Scenario scenario;
  std::vector<Condition> conditions;  // check_gains(scenario)
  std::optional<Certificate> certificate;
};

struct TuneRun {
  Scenario input;
  TuneRunOptions options;
  TuneResult result;
  std::vector<TuneCompared> sets;    // tuned, paper84, paper86
  bool flown = false;
  std::string flight_status;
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

/// Whether a set's counted conditions (decides_admissibility on zoh, sliding channels) hold.
bool tune_admissible(const TuneCompared& set);

/// The scenario as a TOML file the scenario reader accepts: every key it resolves, the
/// gains written one by one (a disturbance table by its absolute path).
/// `incomplete`, when not empty, is written as a first comment line (an interrupted search:
/// which channels keep the scenario's own gains).
std::string scenario_toml(const Scenario& s, const std::string& incomplete = "");

nlohmann::json to_json(const TuneRun& run);
std::string tune_markdown(const TuneRun& run);
/// The admissible region of each channel in the (k1, log10 k2) plane at the chosen lambda,
/// coloured by the ZOH margin 1 - rho.
std::vector<Figure> admissible_figures(const TuneRun& run);
/// Writes tuned.toml, tune.md, tune.json and the figures into `dir` (figures in dir/figures).
std::vector<FigureResult> write_tune(const TuneRun& run, const std::filesystem::path& dir);

}  // namespace vtol

#pragma once
// `vtolverify assess`: one page that answers, for the user's own scenario (vehicle, gains,
// t_s, law, disturbance bounds), whether its gains can fly. Per sliding channel c (z, phi,
// theta, psi):
//   1. admissibility on each model: the counted conditions (decides_admissibility on the
//      Euler and on the ZOH model, analysis/linear/admissibility.hpp), with the failing ones named,
//      and the spectral radius of each model's linearised loop;
//   2. the largest t_s up to which the gains stay admissible on the ZOH model, for the law
//      derived on the scenario's design model (admissible_ts, from 10 us);
//   3. one flight on each plant (hybrid: CVODE + zero-order hold; euler: the design model):
//      max|S_c| after reaching the paper's (Euler-model) band against that band, the share
//      of samples inside it, the sign-alternation rate of S_c, and the share of samples the
//      channel's input saturated (analysis/measures/qsm.hpp, chattering.hpp);
//   4. unless told not to, the certified band on the hybrid plant and the falsifier's
//      witness (studies/certify.hpp), with a replayable worst-case disturbance;
//   5. where a channel is not ok, the recommended repair: gains tuned at the scenario's t_s
//      on the ZOH model (studies/tune.hpp, the law derived on the zoh model, band objective),
//      written as a scenario file (tuned.toml) the same command checks again.
// The requirements (model/requirements.hpp, `[requirements]` or --require) are what a channel
// is signed off against. Its band: requirements.band_c, or where that is 0 the band the law's
// own design model predicts under the hold, beta times the Euler band (36), (66)-(68), beta =
// 1 + lambda t_s / 2 (a held disturbance enters S(k+1) as t_s beta delta; no law meets the
// Euler band itself against the worst one: F22). Its loop: the radius and margins of
// margins.hpp for its own linearised loop.
// Each channel ends in one verdict:
//   unsafe   the counted conditions fail on the ZOH model (the model of the flight computer:
//            a held input, the true kinematics), or the hybrid flight failed, or the
//            certificate meets a contradiction (a witness above its certified band: certify
//            exits 1 on it), or S_c never reached the band;
//   caution  admissible on ZOH and flown, but: no band exists; or its loop misses a
//            requirement (radius, delay or gain margin); or the hybrid flight leaves the band
//            after reaching it; or the certificate is undecided (a torque that may saturate
//            among the reasons) or holds only up to T_cert < T, or over [0, T] but not after
//            the mission (its tail phase, an invariant set, did not close: certificate.hpp,
//            "FOR ALL TIME"); or the certified band, or a
//            witness, exceeds requirements.band_ratio (1.1) times the band. The reason gives the
//            ratio to the band;
//   ok       admissible, its loop meets the requirements, the hybrid flight stays in the band,
//            and the certificate holds for all time with no actuator saturating and
//            a certified band inside the band (or was not asked for: "ok (not certified)").
// The outer loop (25), (26) ends in a verdict per axis x, y, from check-gains' x/y cascade
// (the outer loop through the inner sliding loop, linearised, analysis/linear/outer_loop.hpp):
//   unsafe   the cascade's spectral radius under ZOH is not below 1 (the whole loop is
//            unstable under the hold, whatever the sliding channels do);
//   caution  stable, but its damping ratio zeta = -Re(s) / |s| of the outer pair under ZOH is
//            below requirements.damping_ratio (the paper's gains: 1.5e-4, so an offset decays
//            over hundreds of seconds), or its radius above requirements.spectral_radius, or
//            it misses a margin (margins.hpp). A cascade with no complex pair (every mode real)
//            counts zeta = 1;
//            Or, with the certificates, the region requirement fails: some channel is not
//            certified from every start within +-requirements.region in x and y;
//   ok       stable, damped, within its margins and (certified) its region.
// The cascade is the tanh law's linearisation: under the sgn law the axes are a caution (not
// analysed).
// The exit status of the command is 1 when a channel or an outer axis is unsafe, else 0
// (cli.hpp).
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "vtolverify/analysis/linear/admissibility.hpp"
#include "vtolverify/analysis/measures/chattering.hpp"
#include "vtolverify/analysis/measures/qsm.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/output/document.hpp"
#include "vtolverify/output/figures.hpp"
#include "vtolverify/studies/certify.hpp"
#include "vtolverify/studies/tune.hpp"
#include "vtolverify/sim/trajectory.hpp"

namespace vtol {

struct AssessOptions {
  bool certify = true;        // step 4
  int falsifier_trials = 3;   // a quick search; `certify` runs the ARCH-COMP protocol (10 x 1500)
  int falsifier_budget = 400;
  int threads = 1;            // the falsifier's trials
  bool tune = true;           // step 5, only where a channel is not ok
  int tune_budget = 1500;     // objective evaluations per channel
};

// One flight of the scenario on one plant.
struct AssessFlight {
  PlantKind plant = PlantKind::hybrid;
  Trajectory traj;
  std::array<QsmResult, kChannelCount> qsm{};
  std::array<ChatterResult, kInputDim> chatter{};
};

struct ChannelAssessment {
  int channel = 0;
  std::optional<double> band;        // the band required (header; units of S_c)
  std::optional<double> euler_band;  // the paper's band (36), (66)-(68) for d_c, for comparison
  bool band_from_requirement = false;  // band is requirements.band_c (else beta x the Euler band)
  double band_ratio = 1.1;           // requirements.band_ratio: what exceeds band_ratio x band is a caution
  std::vector<std::string> misses;   // the loop's requirements it misses (margins.hpp)
  bool admissible_euler = false, admissible_zoh = false;
  std::vector<std::string> failing_euler, failing_zoh;  // "id (reference)" of counted conditions
  double radius_euler = 0.0, radius_zoh = 0.0;           // of the linearised loops
  std::optional<double> max_ts;  // s; nullopt when t_s = 10 us is not admissible already
  bool max_ts_open = false;      // admissible up to the end of the search (0.1 s)
  std::string max_ts_limit;      // the condition failing just above max_ts
  // The certified-band column (certified_ts_of, assess.cpp): the largest point of a grid of
  // kCertifiedTsPoints sample times, geometric from the scenario's t_s to max_ts, at which the
  // certificate signs the channel off (certified for all time, within band_ratio of the band
  // required at that t_s), every grid point below holding too; nullopt when the scenario's own
  // t_s does not. A grid point, not an edge: certified_ts_limit says why the next one fails.
  std::optional<double> certified_ts;  // s
  std::string certified_ts_limit;
  std::optional<ChannelVerdict> certificate;
  std::optional<ChannelTune> repair;  // tuned gains (zoh design) when the channel is not ok
  std::string verdict;  // ok | ok (not certified) | caution | unsafe
  std::string reason;   // one sentence: why
};

struct OuterAssessment {
  std::string axis;                  // x | y
  double radius_euler = 0.0, radius_zoh = 0.0;  // the cascade's, linearised
  double damping = 0.0;              // zeta of the outer pair under ZOH (1: no complex pair)
  std::string verdict, reason;
};

struct Assessment {
  Scenario scenario;
  AssessOptions options;
  std::vector<Condition> conditions;  // check_gains(scenario)
  AssessFlight hybrid, euler;
  std::vector<ChannelAssessment> channels;  // z, phi, theta, psi
  std::array<OuterAssessment, 2> outer;     // the x and y cascades
  std::optional<CertifyRun> certify;        // step 4, when asked for
  std::optional<TuneRun> tune;              // when a repair was searched
  // With the certificates and requirements.region > 0: every channel certified from the box
  // x, y within +-region (the outer axes' region requirement).
  std::optional<Certificate> region;
  double seconds = 0.0;
  bool interrupted = false;  // a stop request cut a step short: the page says INCOMPLETE
};

/// Runs steps 1-5 of the header. Throws std::runtime_error only on a failure of the
/// machinery (never for a failing verdict).
Assessment run_assessment(const Scenario& s, const AssessOptions& o);

/// The verdict rule of the header, for one channel whose other fields are filled.
void judge_channel(ChannelAssessment& c, const AssessFlight& hybrid, bool certified);

/// The outer axis' verdict from the conditions of check_gains (above), against `r` and the
/// cascade's margin check `margin_miss` (margin_failure of margins.hpp; "" when it holds).
/// `law`: the cascade is the tanh law's linearisation; for sgn the axis is a caution, not analysed.
OuterAssessment judge_outer(const std::vector<Condition>& conditions, const std::string& axis, ControllerType law,
                            const Requirements& r = {}, const std::string& margin_miss = "");

/// The region requirement on an outer axis (header): a caution unless every channel of
/// `region` (the certificate from the box +-half_width m in x and y) is certified.
void judge_region(OuterAssessment& o, const Certificate& region, double half_width);

/// The band a channel is held to (header), nullopt when the Euler band does not exist.
std::optional<double> required_band(const Scenario& s, int channel);

/// Whether any channel or outer axis is unsafe (exit status 1).
bool any_unsafe(const Assessment& a);

}  // namespace vtol

#pragma once
// The report's grid: every flight of `vtolverify report` and what is kept of each.
//
// The grid: gain sets {paper84, paper86} x t_s {0.001, 0.005, 0.01, 0.0125} x controller
// {dtqsmc, dtsmc} x feed-forward {as-printed, consistent}; each cell flies the scenario on
// the hybrid plant (CVODE) and on the Euler model, and repeats
//   - every hybrid run with tolerances 100x tighter (integrator independence);
//   - every run with the disturbance amplitudes scaled by (1 + 1e-12) (sensitivity).
// A run is flagged sensitive when the 1e-12 perturbation moves a position or angle by more
// than 1e-6 (an amplification beyond 10^6). Each fitness is printed only to the decimals that
// survive both repeats: p = floor(-log10(2 delta)), delta the largest change, capped at 4.
// Cells are independent and run on a thread pool (one SUNDIALS context per run).
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "vtolverify/analysis/linear/admissibility.hpp"
#include "vtolverify/analysis/measures/chattering.hpp"
#include "vtolverify/analysis/measures/metrics.hpp"
#include "vtolverify/analysis/measures/mismatch.hpp"
#include "vtolverify/analysis/measures/qsm.hpp"
#include "vtolverify/analysis/linear/radius_maps.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/studies/certificates.hpp"
#include "vtolverify/studies/repair.hpp"
#include "vtolverify/studies/robustness.hpp"

namespace vtol {

inline constexpr const char* kGridGainSets[2] = {"paper84", "paper86"};
inline constexpr double kGridSampleTimes[4] = {0.001, 0.005, 0.01, 0.0125};  // s

struct RunKey {
  std::string gains;
  double ts = 0.0;
  PlantKind plant = PlantKind::hybrid;
  ControllerType controller = ControllerType::dtqsmc;
  Feedforward feedforward = Feedforward::as_printed;
};

struct RunRecord {
  RunKey key;
  RunStatus status = RunStatus::ok;
  std::string message;
  long samples = 0;
  Metrics metrics;
  std::array<QsmResult, kChannelCount> qsm{};
  std::array<ChatterResult, kInputDim> chatter{};
  // Repeats: largest |change| of each fitness (percentage points) and of any position or
  // angle (m, rad) over the logged samples.
  std::array<double, kTrackedCount> fitness_delta{};
  double average_delta = 0.0;
  std::optional<double> tight_state_change;  // hybrid only
  double perturbed_state_change = 0.0;
  bool sensitive = false;
  std::array<int, kTrackedCount> fitness_decimals{};
  // Largest changes in the repeats of the other reported values (same units as the values).
  std::array<double, kChannelCount> qsm_max_delta{};
  std::array<double, kInputDim> tv_delta{}, reversal_delta{};
  int average_decimals = 0;
  double wall_s = 0.0;
};

// What the figures need of a flight: the whole flight in bins of `stride` samples, each bin
// as two rows holding per column its earlier and its later extreme (so that chattering is
// not aliased away), and every sample in a short window (where the band is visible).
struct RunSeries {
  RunKey key;
  long stride = 1;
  // Columns: t [s], x, y, z, x_d, y_d, z_d [m], phi, theta, psi, phi_d, theta_d [rad],
  // u_t [N], tau_phi, tau_theta, tau_psi [N*m], S_z [m/s], S_phi, S_theta, S_psi [rad/s].
  std::vector<std::array<double, 21>> thinned;
  std::vector<std::array<double, 21>> window;  // same columns, every sample in [t0, t0 + 0.25 s]
  std::array<std::optional<double>, kChannelCount> band{};
};

struct CellMismatch {  // hybrid vs Euler of one cell
  RunKey key;          // plant field unused
  ClosedLoopMismatch closed_loop;
  std::optional<OneStepMismatch> one_step;  // at h = t_s, from the hybrid run's states
};

// Where in [kAdmissibleTsMin, kAdmissibleTsMax] a gain set is admissible for one law on one
// model (analysis/linear/admissibility.hpp: admissible_ts), per channel and for all together.
struct TsAnswer {
  std::string gains;
  ControllerType controller = ControllerType::dtqsmc;
  LoopModel model = LoopModel::euler;
  std::vector<TsAdmissibility> channels;  // z, phi, theta, psi, all
};
inline constexpr double kAdmissibleTsMin = 0.001, kAdmissibleTsMax = 0.0125;  // s
inline constexpr double kAdmissibleTsStep = 1e-5, kAdmissibleTsTol = 1e-9;    // s: grid, edge bisection

struct ReportOptions {
  int jobs = 0;          // 0: all cores
  bool progress = true;  // on stderr
  bool variants = true;  // also evaluate the findings on the scenario variants (studies/variants.hpp)
  RobustnessOptions robustness = RobustnessOptions{};  // the region-of-attraction searches (robustness.hpp)
  CertificatesOptions certificates = CertificatesOptions{};  // section 5c (certificates.hpp)
  RepairOptions repair = RepairOptions{};                    // section 5d (repair.hpp)
};

// The findings evaluated again on a variant of the base scenario (studies/variants.hpp).
struct VariantVerdict {
  std::string id, verdict, headline;  // as in Finding
};
struct ReportData;
struct VariantResult {
  std::string name;         // e.g. "plausible_inertia"
  std::string description;  // what the variant changes, with its values and units
  std::string skipped;      // why it was not run; "" when it ran
  // The variant's grid, kept until the judgement (judgement/findings.hpp: judge_variants)
  // has turned it into `verdicts`: every finding, in registry order.
  std::shared_ptr<const ReportData> data;
  std::vector<VariantVerdict> verdicts;
  double wall_s = 0.0;
};

// The admissibility figures' data (analysis/linear/radius_maps.hpp), computed with the conditions:
// per gain set and channel the radii against t_s, and the phi channel's radius over its
// gains at kGainMapTs, with the radius-1 boundaries of both models.
inline constexpr double kRadiusSweepStep = 0.0002;  // s: t_s = 0.2 ms ... kRadiusSweepCount x 0.2 ms
inline constexpr int kRadiusSweepCount = 100;
inline constexpr double kGainMapTs = 0.005;  // s
inline constexpr GainRectangle kGainMapArea{-1.2, 1.2, 20.0, 80, 80};        // k_phi1, k_phi2 [rad/s^2]
inline constexpr GainRectangle kGainBoundaryArea{-1.2, 1.2, 20.0, 240, 200};  // the boundaries' bracketing
struct RadiusFigures {
  std::array<std::array<RadiusSweep, kChannelCount>, 2> sweeps;  // per kGridGainSets, channel
  double map_lambda = 0.0;  // lambda_phi of (84) [1/s]
  RadiusMap map;            // ZOH radius of phi over kGainMapArea
  std::vector<std::array<double, 2>> zoh_boundary, euler_boundary;  // (k_phi1, k_phi2) where rho = 1
};

struct ReportData {
  Scenario base;
  std::vector<std::pair<RunKey, std::vector<Condition>>> conditions;  // per gains x ts
  // Per entry of `conditions`: the conditions that count and fail for the tanh law on the
  // Euler model [0] and under ZOH [1] (analysis/linear/admissibility.hpp: decides_admissibility),
  // as "channel.id".
  std::vector<std::array<std::vector<std::string>, 2>> counted_failures;
  RadiusFigures radii;
  std::string sundials;  // the SUNDIALS version the flights ran on
  std::vector<TsAnswer> admissible;  // per gains x controller x model
  std::vector<RunRecord> runs;
  std::vector<CellMismatch> mismatch;
  std::optional<OneStepMismatch> ladder;  // one-step defect over a ladder of h, states of paper84 / 1 ms
  std::vector<RunSeries> series;  // one per run, same order as `runs`
  std::vector<VariantResult> variants;  // empty unless ReportOptions::variants and the grid finished
  double wall_s = 0.0;
  int jobs = 1;
  // Interruption (interrupt.hpp): the cells that had not finished, and the signal. A cell
  // is all or nothing: an interrupted one leaves no run, series or mismatch behind.
  std::size_t cells_planned = 0;
  std::vector<RunKey> not_run;  // hybrid-keyed cells (both plants of each are missing)
  int interrupted_by = 0;       // signal number, 0 if the grid finished
  RobustnessData robustness;    // run after the grid (robustness.hpp); absent if it was interrupted
  CertificatesData certificates;  // run after the robustness searches (certificates.hpp)
  RepairData repair;              // run after the certificates (repair.hpp)
  bool complete() const {
    return not_run.empty() && !robustness.interrupted && !certificates.interrupted && !repair.interrupted;
  }
};

/// The scenario of one grid cell: `base` with the cell's gains, t_s, plant, controller
/// and feed-forward.
Scenario cell_scenario(const Scenario& base, const RunKey& k);

/// Runs the whole grid for `base` (its gains, t_s, plant, controller and feed-forward are
/// varied; everything else is kept). On SIGINT/SIGTERM it stops within a flight's sample,
/// keeps the finished cells and lists the others in `not_run`.
ReportData run_report(const Scenario& base, const ReportOptions& opts);

// Lookups into the grid's results, and a run's key as JSON.
inline nlohmann::json key_json(const RunKey& k, bool with_plant = true) {
  nlohmann::json j = {{"gains", k.gains}, {"ts", k.ts}, {"controller", to_string(k.controller)},
                      {"feedforward", to_string(k.feedforward)}};
  if (with_plant) j["plant"] = to_string(k.plant);
  return j;
}

inline const RunRecord* find_run(const ReportData& d, const std::string& gains, double ts, PlantKind plant,
                          ControllerType c, Feedforward ff) {
  for (const RunRecord& r : d.runs) {
    if (r.key.gains == gains && r.key.ts == ts && r.key.plant == plant && r.key.controller == c &&
        r.key.feedforward == ff) {
      return &r;
    }
  }
  return nullptr;
}


/// Decimals of a value whose last printed digit must exceed `delta` (see header): in [0, 4].
int surviving_decimals(double delta);

}  // namespace vtol

#pragma once
// A campaign as its file describes it: the axes, their values and cells, the success
// criteria, and the reading of the file (the keys and the axes are documented in
// campaign.hpp and the README).
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "vtolverify/model/scenario.hpp"

namespace vtol {

/// Bad campaign input (exit status 2): the message names the key and where it was set.
class CampaignError : public ScenarioError {
 public:
  using ScenarioError::ScenarioError;
};

inline constexpr int kCampaignAxisCount = 18;
inline constexpr const char* kCampaignAxes[kCampaignAxisCount] = {
    "t_s",        "gains",   "gain_scale", "controller", "plant",            "feedforward",
    "disturbance", "mismatch", "delay",     "jitter",     "drop_probability", "noise_scale",
    "design_model", "m_scale", "I_x_scale", "I_y_scale", "I_z_scale",        "bound_scale"};
// The scenario key (model/settings.hpp) each axis sets as it is, "" for an axis with a meaning
// of its own (a gain preset, a factor on the base scenario's values, a disturbance model, a
// mismatch fraction): its allowed values, its default (the base scenario's value) and how a
// run applies it come from the key's entry of the settings table.
inline constexpr const char* kCampaignAxisKeys[kCampaignAxisCount] = {
    "simulation.t_s", "", "", "controller.type", "simulation.plant", "controller.feedforward",
    "", "", "timing.delay", "timing.jitter", "timing.drop_probability", "",
    "controller.design_model", "", "", "", "", ""};
// The physical axes (after design_model): the true plant's m, I_x, I_y, I_z and every
// channel's disturbance bound d, each as a factor on the base scenario's value.
inline constexpr int kAxisMScale = 13, kAxisBoundScale = 17;

struct Axis {
  std::string name;
  bool numeric = true;
  std::vector<double> values;        // numeric axes
  std::vector<std::string> labels;   // the text of every value (numeric: shortest round trip)
  std::size_t size() const { return labels.size(); }
};

enum class MismatchMode { random, corners };

// How a target on P(failure) is tested (statistics.hpp): on every recorded run (off), or
// along each cell's runs in sample order, stopping at the first decision: at doubling looks
// with the error rate split over them (exact), or by Wald's sequential probability ratio
// test (sprt).
enum class SequentialRule { off, exact, sprt };
const char* to_string(SequentialRule r);

struct SuccessCriteria {
  double max_position_error = 0.5;  // m: a run succeeds when it completes and max|x,y,z error| <= this
  bool require_band = false;        // and, when true, every channel stays in its QSM band
  double max_torque_nyquist_share = 1.0;  // and no torque chatters more than this (1: no limit)
  // A failure is a run with success == false. The target p* on each cell's P(failure), in
  // (0, 1); none: no verdict. The confidence 1 - alpha of the verdicts and of the exact
  // interval on the success rate, in (0, 1).
  std::optional<double> max_failure_probability;
  double confidence = 0.95;
  SequentialRule sequential = SequentialRule::off;  // only with a target
};

struct Campaign {
  std::string name = "campaign";
  std::uint64_t seed = 1;
  long samples = 1;                 // runs per cell
  // For hybrid-plant cells. rk4 (default): one classical RK4 step per sample interval in
  // SIMD lanes, the method of ARKODE's default rk4x1 (docs/design.md#arkode).
  IntegratorKind integrator = IntegratorKind::rk4;
  // Runs to a SIMD vector for the cells the lane simulator flies (integrator rk4, and the
  // Euler plant): 0 = the widest this CPU runs (8, 4 or 1), or 1, 4, 8 (docs/lanes.md).
  int lanes = 0;
  bool reference_check = true;      // re-run the first run of each hybrid cell with CVODE
  Scenario base;                    // embedded defaults, or the `scenario` file
  std::array<double, 4> bound{0.1, 0.1, 0.12, 0.06};  // d (m/s^2, rad/s^2), default the paper's
  double bandwidth = 5.0;           // rad/s, random model
  MismatchMode mismatch_mode = MismatchMode::random;
  SensorEffects sensor;             // noise at noise_scale = 1; quantisation always
  SuccessCriteria success;
  std::array<Axis, kCampaignAxisCount> axes;
  std::string source_text;          // the campaign file as read
  std::string scenario_text;        // the base scenario file as read ("" for the defaults)
  std::uint64_t fingerprint = 0;    // of both texts: identifies the campaign in DIR

  long cell_count() const;
  long run_count() const { return cell_count() * samples; }
  /// Index of each axis's value in cell c.
  std::array<std::size_t, kCampaignAxisCount> coords(long cell) const;
  /// Axes with more than one value.
  std::vector<int> varying_axes() const;
};

/// Reads and validates a campaign file; every cell's scenario is built and validated here,
/// so a bad combination fails before anything runs. `scenario_path` (optional) replaces
/// the file's `scenario` key (used when re-reading a campaign from its output directory).
Campaign load_campaign(const std::string& path, const std::string& scenario_path = "");

/// Loads the campaign recorded in DIR (campaign.toml, and scenario.toml when present).
Campaign load_campaign_dir(const std::filesystem::path& dir);

}  // namespace vtol

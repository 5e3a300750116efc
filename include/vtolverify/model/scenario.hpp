#pragma once
// A scenario: everything one simulation needs, with the paper's case as the embedded
// default (no file is needed for it). Loaded from TOML (verification/scenarios/paper.toml
// writes every default out), then overridden by command-line flags, then validated.
#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "vtolverify/model/controller.hpp"
#include "vtolverify/model/disturbance.hpp"
#include "vtolverify/model/plant.hpp"
#include "vtolverify/model/reference.hpp"
#include "vtolverify/model/requirements.hpp"
#include "vtolverify/model/solver_settings.hpp"

namespace vtol {

enum class PlantKind { hybrid, euler };      // true dynamics under ZOH | design model (19)-(24)
// For the hybrid plant: CVODE (the reference) | ARKODE ERKStep (campaigns' one-step
// method) | one hand-written RK4 step per sample (the cost floor).
enum class IntegratorKind { cvode, arkode, rk4 };

struct SimulationSettings {
  double t_s = 0.001;  // sample time (s)
  double T = 50.0;     // flight time (s); N = round(T / t_s) samples
  PlantKind plant = PlantKind::hybrid;
  IntegratorKind integrator = IntegratorKind::cvode;
  // The run stops with status `diverged` when a position error exceeds divergence_limit
  // (m), or a speed or angular rate exceeds divergence_rate (m/s or rad/s).
  double divergence_limit = 1000.0;
  double divergence_rate = 1e4;
};

// Timing effects of a real flight computer (simulator.hpp). Fractions of t_s.
struct TimingEffects {
  double delay = 0.0;             // the input computed at t_k is applied at t_k + delay t_s
  double jitter = 0.0;            // sample k >= 1 is taken at k t_s + j_k, j_k uniform in [-jitter t_s, jitter t_s]
  double drop_probability = 0.0;  // chance that sample k's new input never reaches the actuators
  bool any() const { return delay > 0.0 || jitter > 0.0 || drop_probability > 0.0; }
};

// Sensor effects on the state the controller measures (the plant's state is unaffected).
// Groups: 0 position (m), 1 attitude (rad), 2 velocity (m/s), 3 angular rate (rad/s).
struct SensorEffects {
  std::array<double, 4> noise_std{};  // standard deviation of white Gaussian noise, per group
  std::array<double, 4> quantum{};    // quantisation step (0: none), applied after the noise
  bool any() const {
    for (int g = 0; g < 4; ++g) {
      if (noise_std[g] > 0.0 || quantum[g] > 0.0) return true;
    }
    return false;
  }
};
inline constexpr const char* kSensorGroups[4] = {"position", "attitude", "velocity", "rate"};

// Bytes of one logged sample (sizeof(Sample), sim/trajectory.hpp, which asserts it): the
// scenario's validation refuses a flight whose trajectory would not fit in memory.
inline constexpr std::size_t kSampleBytes = 384;

struct Scenario {
  SimulationSettings sim;
  CvodeOptions solver;
  ArkodeOptions arkode;
  PlantParams plant;            // the true plant
  ControllerConfig controller;
  // What the controller believes m, g, I_x, I_y, I_z to be; unset: the true plant (no
  // model mismatch).
  std::optional<PlantParams> controller_model;
  TimingEffects timing;
  SensorEffects sensor;
  std::uint64_t seed = 0;       // every random draw of the run (rng.hpp)
  std::string gains_preset = "paper84";
  Disturbance disturbance = Disturbance::paper();
  Mission mission = Mission::paper();
  StateVec initial_state = StateVec::Zero();  // at rest at the origin
  Requirements requirements;    // what tune designs to and assess judges against (requirements.hpp)

  /// Number of samples N = round(T / t_s).
  long sample_count() const;
  const PlantParams& model() const { return controller_model ? *controller_model : plant; }
};

/// Bad input: the message names the key (and the file line where known).
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Where each key's value came from ("file.toml:12", "--ts"); used to point at the culprit.
using KeyOrigins = std::map<std::string, std::string>;

/// Reads a TOML scenario over `base`. Every key is optional; unknown keys, wrong types,
/// malformed TOML and out-of-range values throw ScenarioError naming the key and line.
Scenario load_scenario(const std::string& path, const Scenario& base, KeyOrigins& origins);

/// One --set KEY=VALUE over `base`: KEY a scenario key as a TOML file writes it (dotted:
/// plant.m, disturbance.z.amplitude, gains.preset), VALUE a TOML value (2.5, true, "x";
/// a bare word is read as a string). Read by load_scenario's own reader, so the messages
/// are a file's: the key, the expected type or choices, the unknown key with the valid
/// ones; `origins` records "--set" for every key it sets. Not validated (validate()).
Scenario apply_scenario_setting(const std::string& setting, const Scenario& base, KeyOrigins& origins);

/// The SI unit of scenario key `key` ("s", "kg", "kg*m^2", ...), "" when it has none.
const char* scenario_key_unit(const std::string& key);

/// Applies a gain preset by name ("paper84" | "paper86"); throws ScenarioError otherwise.
void apply_gain_preset(Scenario& s, const std::string& name);

/// Sets one gain by its paper name (lambda_x1, ..., k_z1, k_phi2, lambda_psi, ...).
void set_gain(Scenario& s, const std::string& name, double value);

/// Checks every range constraint of the resolved scenario; throws ScenarioError naming
/// the first violated key and, from `origins`, where it was set.
void validate(const Scenario& s, const KeyOrigins& origins);

/// The full resolved scenario as JSON (for summary.json), with units in the key names'
/// documentation (README).
nlohmann::json to_json(const Scenario& s);

const char* to_string(PlantKind p);
const char* to_string(IntegratorKind i);

}  // namespace vtol

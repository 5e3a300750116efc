#pragma once
// A scenario: everything one simulation needs, with the paper's case as the embedded
// default (no file is needed for it). Loaded from TOML (verification/scenarios/paper.toml
// writes every default out), then overridden by command-line flags, then validated.
#include <map>
#include <stdexcept>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "vtolverify/controller.hpp"
#include "vtolverify/cvode_integrator.hpp"
#include "vtolverify/disturbance.hpp"
#include "vtolverify/plant.hpp"
#include "vtolverify/reference.hpp"

namespace vtol {

enum class PlantKind { hybrid, euler };      // true dynamics under ZOH | design model (19)-(24)
enum class IntegratorKind { cvode, rk4 };    // for the hybrid plant: CVODE | one RK4 step per sample

struct SimulationSettings {
  double t_s = 0.001;  // sample time (s)
  double T = 50.0;     // flight time (s); N = round(T / t_s) samples
  PlantKind plant = PlantKind::hybrid;
  IntegratorKind integrator = IntegratorKind::cvode;
};

struct Scenario {
  SimulationSettings sim;
  CvodeOptions solver;
  PlantParams plant;            // the true plant
  ControllerConfig controller;  // the controller believes `plant` (no model mismatch yet)
  std::string gains_preset = "paper84";
  Disturbance disturbance = Disturbance::paper();
  Mission mission = Mission::paper();
  StateVec initial_state = StateVec::Zero();  // at rest at the origin

  /// Number of samples N = round(T / t_s).
  long sample_count() const;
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

#pragma once
// Every scenario key, written once: its dotted TOML key, the member of Scenario it sets, its
// unit (SI), its admissible values and its help text. The default is the member's initial
// value in scenario.hpp (a default Scenario is the embedded paper case). The scenario reader,
// validate(), to_json(), --set, "did you mean", scenario_key_unit and the TOML writer
// (scenario_toml) all walk this table, so a new key is one entry in src/model/settings.cpp.
//
// Four parts of a scenario are not single values and keep their own code beside the table
// (scenario.cpp): gains.preset (it sets every gain, before the gains of the same file),
// disturbance.table (a file read against the channels' bounds), [mission] (an initial
// position and arrays of segments) and the creation of [controller_model] (its keys not given
// are the true plant's). Relations between keys (t_s < T, u_t_min < u_t_max, delay +
// 2 jitter < 1, ...) are checked by validate() after the table's own checks.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "vtolverify/model/scenario.hpp"

namespace vtol {

enum class SettingType { number, integer, boolean, choice, text };

// The admissible values of a number or an integer: [lo, hi], each end open or closed; an
// infinite end is no bound (every value must be finite whatever the range).
struct SettingRange {
  double lo = -INFINITY, hi = INFINITY;
  bool open_lo = true, open_hi = true;
};

struct Setting {
  std::string key;  // "simulation.t_s", "disturbance.z.amplitude"
  SettingType type = SettingType::number;
  std::string unit;  // SI: "s", "kg*m^2", "rad/s^2"; "" for a ratio, a count or a name
  std::string help;
  SettingRange range;  // number and integer
  std::vector<std::string> choices;  // choice: the names it accepts, in the order the help lists them
  // The member: a number or a flag by reference to set it and by value to read it (reading
  // never creates a [controller_model]); an integer or a name through get and set.
  std::function<double&(Scenario&)> number;
  std::function<double(const Scenario&)> get_number;
  std::function<std::int64_t(const Scenario&)> get_integer;  // TOML's integers are 64-bit
  std::function<void(Scenario&, std::int64_t)> set_integer;
  bool unsigned_integer = false;  // held as unsigned 64 bits (the seed): written and shown so
  std::function<bool&(Scenario&)> flag;
  std::function<bool(const Scenario&)> get_flag;
  std::function<std::string(const Scenario&)> get_text;
  std::function<void(Scenario&, const std::string&)> set_text;  // a choice's name, known to be one
  // When the range is checked (validate) and the key written (scenario_toml); empty: always.
  std::function<bool(const Scenario&)> checked, written;

  /// The table path and the key within it: "disturbance.z" and "amplitude".
  std::string table() const { return key.substr(0, key.rfind('.')); }
  std::string leaf() const { return key.substr(key.rfind('.') + 1); }
};

// The state's keys under [initial_state], in StateIndex order.
inline constexpr const char* kStateKeys[kStateDim] = {"x", "y", "z", "phi", "theta", "psi",
                                                      "x_dot", "y_dot", "z_dot", "phi_dot", "theta_dot", "psi_dot"};

// Gain names as the paper writes them; the pointer selects the field (a scalar outer-loop
// gain, or one channel's entry of lambda, k1, k2).
struct GainField {
  const char* name;
  double Gains::*scalar;
  std::array<double, kChannelCount> Gains::*array;
  int index;
};
/// The sixteen gains, in the order a scenario file lists them.
const std::array<GainField, 16>& gain_fields();
inline double& gain_ref(Gains& g, const GainField& f) { return f.scalar ? g.*(f.scalar) : (g.*(f.array))[f.index]; }

/// Every key, in the order of a scenario file (the writer's and the reader's order).
const std::vector<Setting>& scenario_settings();

/// The setting of `key`, or nullptr.
const Setting* find_setting(const std::string& key);

/// The value of `setting` in `s` as the TOML writer writes it (17 significant digits for
/// numbers, quoted names, true/false).
std::string setting_toml_value(const Setting& setting, const Scenario& s);

/// The scenario as a TOML file the scenario reader accepts: every key it resolves, the
/// gains written one by one (a disturbance table by its absolute path). `incomplete`, when
/// not empty, is written as a first comment line (an interrupted search: which channels
/// keep the scenario's own gains).
std::string scenario_toml(const Scenario& s, const std::string& incomplete = "");

}  // namespace vtol

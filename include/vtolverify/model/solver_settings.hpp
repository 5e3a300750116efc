#pragma once
// What a scenario says of its integrators: the settings of CVODE (the reference, see
// sim/cvode_integrator.hpp) and of ARKODE's explicit Runge-Kutta stepper (the campaigns'
// one-step integrator, sim/arkode_integrator.hpp). Plain data, so that the scenario can
// hold and validate them without any solver header; the integrators read them.
#include <string>
#include <vector>

namespace vtol {

struct CvodeOptions {
  double rtol = 1e-12;    // relative tolerance (see README: converged to ~1e-8 at t_s = 1 ms)
  double atol = 1e-12;    // absolute tolerance, in the units of each state (m, rad, m/s, rad/s)
  long max_steps = 100000;  // internal steps allowed per sample interval
};

struct ArkodeOptions {
  std::string table = "rk4";
  int steps = 1;            // fixed mode: equal steps per sample interval (>= 1)
  bool adaptive = false;    // true: ERKStep step control with rtol/atol
  double rtol = 1e-10;      // adaptive mode only
  double atol = 1e-10;      // adaptive mode only, in each state's units
  long max_steps = 100000;  // internal steps allowed per interval
};

/// Table names accepted by ArkodeOptions::table.
bool arkode_table_known(const std::string& name);
/// Every such name, in the order the messages list them.
std::vector<std::string> arkode_table_names();
/// Whether a table has an embedded error estimate (needed by adaptive mode).
bool arkode_table_embedded(const std::string& name);

}  // namespace vtol

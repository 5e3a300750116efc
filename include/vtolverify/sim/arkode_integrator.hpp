#pragma once
// SUNDIALS ARKODE explicit Runge-Kutta (ERKStep) over one sample interval at a time: the
// campaigns' fast one-step integrator (CVODE stays the reference).
//
// Why a one-step method: the held input jumps at every sample instant, so a multistep
// method's history is useless across the jump and CVODE must restart at order 1 every
// sample. An explicit RK step needs no history; ERKStepReset(t0, x) at each interval costs
// almost nothing, and the dynamics within a sample are smooth and non-stiff (see
// cvode_integrator.hpp), so explicit stability is no constraint at t_s <= 12.5 ms.
//
// Two modes:
//   fixed (default): `steps` equal steps per interval of the chosen Butcher table, with
//       no error control; the interval [t0, t1] is split exactly (the stop time is t1).
//       Accuracy is measured, not estimated: each campaign compares the first run of each
//       cell with CVODE at rtol = atol = 1e-12 (campaign.hpp), and the benchmark measures
//       the position error of the 50-s paper flight (README).
//   adaptive: ERKStep's own step control with rtol/atol and an embedded table.
// Tables: "rk4" (classical, 4 stages, order 4; built here, as ARKODE 6.4 has no table of
// that name), "zonneveld" (5 stages, order 4), "dormand-prince" (7 stages, 5(4)),
// "verner" (8 stages, 6(5)). Adaptive mode needs an embedded table (not "rk4").
//
// The SUNDIALS handles live in a pimpl; no SUNDIALS header is included here.
#include <memory>
#include <string>

#include "vtolverify/model/solver_settings.hpp"
#include "vtolverify/sim/ode.hpp"

namespace vtol {

class ArkodeIntegrator {
 public:
  /// \param sys  the system; must outlive the integrator.
  /// \param opts method; throws std::runtime_error when SUNDIALS rejects it.
  ArkodeIntegrator(OdeSystem& sys, const ArkodeOptions& opts);
  ~ArkodeIntegrator();
  ArkodeIntegrator(const ArkodeIntegrator&) = delete;
  ArkodeIntegrator& operator=(const ArkodeIntegrator&) = delete;
  ArkodeIntegrator(ArkodeIntegrator&&) noexcept;
  ArkodeIntegrator& operator=(ArkodeIntegrator&&) noexcept;

  /// Integrates from (t0, x) to t1 > t0 in place.
  /// \return 0 on success, otherwise ARKODE's (negative) flag; see last_error().
  int advance(double t0, double t1, double* x);

  const SolverStats& stats() const;
  const std::string& last_error() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vtol

#pragma once
// SUNDIALS CVODE over one sample interval at a time, for zero-order-hold simulation.
//
// Method: variable-order Adams-Moulton (CV_ADAMS) with SUNDIALS' fixed-point nonlinear
// solver. Within a sample the held input is constant and the VTOL dynamics are smooth and
// non-stiff (a double integrator with weak gyroscopic coupling: the Jacobian's eigenvalues
// are of the order of the body rates, rad/s, far below 1/h), so no Jacobian and no linear
// solve are needed; BDF with Newton would pay for a Jacobian with nothing to gain.
//
// Semantics of advance(t0, t1, x): re-initialise CVODE at (t0, x) -- the held input has
// just changed, so no history survives the discontinuity -- set the stop time t1 (SUNDIALS
// 6.4 disables a stop time once reached, so it is set again for every interval), integrate
// to exactly t1 and return x(t1). CVodeReInit zeroes CVODE's counters, so they are read
// after each interval and summed into stats().
//
// The SUNDIALS handles (context, vector, nonlinear solver, CVODE memory) live in a pimpl,
// created and freed in the right order; no SUNDIALS header is included here.
#include <memory>
#include <string>

#include "vtolverify/model/solver_settings.hpp"
#include "vtolverify/sim/ode.hpp"

namespace vtol {

/// The SUNDIALS version this program was built against, e.g. "6.4.1".
const char* sundials_version();

class CvodeIntegrator {
 public:
  /// \param sys  the system; must outlive the integrator.
  /// \param opts tolerances; throws std::runtime_error when SUNDIALS rejects them.
  CvodeIntegrator(OdeSystem& sys, const CvodeOptions& opts);
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;
  CvodeIntegrator(CvodeIntegrator&&) noexcept;
  CvodeIntegrator& operator=(CvodeIntegrator&&) noexcept;

  /// Integrates from (t0, x) to t1 > t0 in place.
  /// \return 0 on success, otherwise CVODE's (negative) flag; see last_error().
  int advance(double t0, double t1, double* x);

  const SolverStats& stats() const;
  const std::string& last_error() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vtol

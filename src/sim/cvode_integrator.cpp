#include "vtolverify/sim/cvode_integrator.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_config.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <stdexcept>

#include "sim/sundials_stepper.hpp"

namespace vtol {

const char* sundials_version() { return SUNDIALS_VERSION; }

using detail::check_sundials;

// Named, not anonymous: Impl (external linkage) holds them.
namespace detail {

struct NlsDeleter {
  void operator()(SUNNonlinearSolver s) const { SUNNonlinSolFree(s); }
};
struct CvodeDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};

using NlsPtr = std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, NlsDeleter>;
using CvodePtr = std::unique_ptr<void, CvodeDeleter>;

}  // namespace detail
using detail::NlsPtr;
using detail::CvodePtr;

// The base's context and state first; destruction runs in reverse, so CVODE's memory goes
// first and the context last.
struct CvodeIntegrator::Impl : detail::SundialsStepper {
  using SundialsStepper::SundialsStepper;
  NlsPtr nls;
  CvodePtr mem;
};

CvodeIntegrator::CvodeIntegrator(OdeSystem& sys, const CvodeOptions& opts)
    : impl_(std::make_unique<Impl>(sys)) {
  Impl& s = *impl_;
  s.mem.reset(CVodeCreate(CV_ADAMS, s.ctx.get()));
  if (!s.mem) throw std::runtime_error("SUNDIALS: CVodeCreate failed");
  void* mem = s.mem.get();
  check_sundials(CVodeSetErrHandlerFn(mem, &Impl::on_error, s.user_data()), "CVodeSetErrHandlerFn");
  check_sundials(CVodeInit(mem, &Impl::rhs, 0.0, s.y.get()), "CVodeInit");
  check_sundials(CVodeSetUserData(mem, s.user_data()), "CVodeSetUserData");
  const int tol_flag = CVodeSStolerances(mem, opts.rtol, opts.atol);
  if (tol_flag < 0) {
    throw std::runtime_error("CVODE rejected the tolerances rtol=" + std::to_string(opts.rtol) +
                             ", atol=" + std::to_string(opts.atol) + ": " + s.last_error);
  }
  check_sundials(CVodeSetMaxNumSteps(mem, opts.max_steps), "CVodeSetMaxNumSteps");
  s.nls.reset(SUNNonlinSol_FixedPoint(s.y.get(), 0, s.ctx.get()));
  if (!s.nls) throw std::runtime_error("SUNDIALS: SUNNonlinSol_FixedPoint failed");
  check_sundials(CVodeSetNonlinearSolver(mem, s.nls.get()), "CVodeSetNonlinearSolver");
}

CvodeIntegrator::~CvodeIntegrator() = default;
CvodeIntegrator::CvodeIntegrator(CvodeIntegrator&&) noexcept = default;
CvodeIntegrator& CvodeIntegrator::operator=(CvodeIntegrator&&) noexcept = default;

int CvodeIntegrator::advance(double t0, double t1, double* x) {
  Impl& s = *impl_;
  void* mem = s.mem.get();
  s.load(x);
  // CVODE chooses h0 afresh at every sample. Passing the previous interval's last step as
  // CVodeSetInitStep was measured and rejected: CVODE restarts at order 1, where that step
  // is too long, and the 50-s paper flight at 1 ms then took 1.14 M RHS evaluations and
  // 196 k error-test failures instead of 0.89 M and 95 k.
  int flag = CVodeReInit(mem, t0, s.y.get());
  if (flag < 0) return flag;  // counters were not reset: nothing to add
  flag = CVodeSetStopTime(mem, t1);
  sunrealtype t_reached = t0;
  if (flag >= 0) flag = CVode(mem, t1, s.y.get(), &t_reached, CV_NORMAL);

  // Counters are per re-initialisation: read them now and sum.
  long v = 0;
  if (CVodeGetNumSteps(mem, &v) >= 0) s.stats.steps += v;
  if (CVodeGetNumRhsEvals(mem, &v) >= 0) s.stats.rhs_evals += v;
  if (CVodeGetNumErrTestFails(mem, &v) >= 0) s.stats.err_test_fails += v;
  if (CVodeGetNumNonlinSolvIters(mem, &v) >= 0) s.stats.nonlin_iters += v;
  if (CVodeGetNumNonlinSolvConvFails(mem, &v) >= 0) s.stats.nonlin_conv_fails += v;
  ++s.stats.intervals;
  return s.finish(flag, t_reached, t1, "CVODE", x);
}

const SolverStats& CvodeIntegrator::stats() const { return impl_->stats; }
const std::string& CvodeIntegrator::last_error() const { return impl_->last_error; }

}  // namespace vtol

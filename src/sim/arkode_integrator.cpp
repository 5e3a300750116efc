#include "vtolverify/sim/arkode_integrator.hpp"

#include <arkode/arkode_butcher_erk.h>
#include <arkode/arkode_erkstep.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <stdexcept>

#include "sim/sundials_stepper.hpp"

namespace vtol {

using detail::check_sundials;

// Named, not anonymous: Impl (external linkage) holds them.
namespace detail {

struct TableDeleter {
  void operator()(ARKodeButcherTable b) const { ARKodeButcherTable_Free(b); }
};
struct ErkDeleter {
  void operator()(void* mem) const { ERKStepFree(&mem); }
};

using TablePtr = std::unique_ptr<std::remove_pointer_t<ARKodeButcherTable>, TableDeleter>;
using ErkPtr = std::unique_ptr<void, ErkDeleter>;

}  // namespace detail
using detail::TablePtr;
using detail::ErkPtr;

namespace {

struct NamedTable {
  const char* name;
  ARKODE_ERKTableID id;  // ARKODE_ERK_NONE: built here
  bool embedded;
};
constexpr NamedTable kTables[] = {
    {"rk4", ARKODE_ERK_NONE, false},
    {"zonneveld", ARKODE_ZONNEVELD_5_3_4, true},
    {"dormand-prince", ARKODE_DORMAND_PRINCE_7_4_5, true},
    {"verner", ARKODE_VERNER_8_5_6, true},
};

const NamedTable* find_table(const std::string& name) {
  for (const NamedTable& t : kTables) {
    if (name == t.name) return &t;
  }
  return nullptr;
}

// The classical fourth-order Runge-Kutta tableau (Kutta 1901):
//   c = (0, 1/2, 1/2, 1), a21 = a32 = 1/2, a43 = 1, b = (1/6, 1/3, 1/3, 1/6).
ARKodeButcherTable classical_rk4() {
  const sunrealtype c[4] = {0.0, 0.5, 0.5, 1.0};
  const sunrealtype A[16] = {0.0, 0.0, 0.0, 0.0,  //
                             0.5, 0.0, 0.0, 0.0,  //
                             0.0, 0.5, 0.0, 0.0,  //
                             0.0, 0.0, 1.0, 0.0};
  const sunrealtype b[4] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};
  // No embedding (p = 0, d = NULL): usable in fixed-step mode only.
  return ARKodeButcherTable_Create(4, 4, 0, const_cast<sunrealtype*>(c), const_cast<sunrealtype*>(A),
                                   const_cast<sunrealtype*>(b), nullptr);
}

// Vector operations for the short (12-element) state, installed on the serial vector in
// place of the library's general ones: ERKStep's per-step work is a handful of linear
// combinations of 12 numbers, where the general versions' dispatch and special cases cost
// more than the arithmetic (measured: ERKStep's instructions per sample fell by a third).
// Each loop is element-wise with every input read before the output is written, so any
// aliasing of the output with an input is safe.
int fast_linear_combination(int nvec, sunrealtype* c, N_Vector* X, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(z);
  sunrealtype* zd = NV_DATA_S(z);
  sunrealtype* xd[16];
  if (nvec > 16) return -1;
  for (int i = 0; i < nvec; ++i) xd[i] = NV_DATA_S(X[i]);
  for (sunindextype j = 0; j < n; ++j) {
    sunrealtype acc = c[0] * xd[0][j];
    for (int i = 1; i < nvec; ++i) acc += c[i] * xd[i][j];
    zd[j] = acc;
  }
  return 0;
}
void fast_linear_sum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(z);
  const sunrealtype* xd = NV_DATA_S(x);
  const sunrealtype* yd = NV_DATA_S(y);
  sunrealtype* zd = NV_DATA_S(z);
  for (sunindextype j = 0; j < n; ++j) zd[j] = a * xd[j] + b * yd[j];
}
void fast_scale(sunrealtype c, N_Vector x, N_Vector z) {
  const sunindextype n = NV_LENGTH_S(z);
  const sunrealtype* xd = NV_DATA_S(x);
  sunrealtype* zd = NV_DATA_S(z);
  for (sunindextype j = 0; j < n; ++j) zd[j] = c * xd[j];
}

}  // namespace

// The base's context and state first; ERKStep's memory is freed first, the context last.
struct ArkodeIntegrator::Impl : detail::SundialsStepper {
  using SundialsStepper::SundialsStepper;
  ArkodeOptions opts;
  TablePtr table;
  ErkPtr mem;
};

ArkodeIntegrator::ArkodeIntegrator(OdeSystem& sys, const ArkodeOptions& opts) {
  const NamedTable* named = find_table(opts.table);
  if (named == nullptr) throw std::runtime_error("ARKODE: unknown Butcher table '" + opts.table + "'");
  if (opts.adaptive && !named->embedded) {
    throw std::runtime_error("ARKODE: adaptive mode needs an embedded table; '" + opts.table +
                             "' has none (use zonneveld, dormand-prince or verner)");
  }
  if (!opts.adaptive && opts.steps < 1) throw std::runtime_error("ARKODE: steps per sample must be >= 1");
  impl_ = std::make_unique<Impl>(sys);
  Impl& s = *impl_;
  s.opts = opts;
  // ERKStep's work vectors are clones of y and inherit its operations table.
  s.y->ops->nvlinearcombination = &fast_linear_combination;
  s.y->ops->nvlinearsum = &fast_linear_sum;
  s.y->ops->nvscale = &fast_scale;
  s.mem.reset(ERKStepCreate(&Impl::rhs, 0.0, s.y.get(), s.ctx.get()));
  if (!s.mem) throw std::runtime_error("SUNDIALS: ERKStepCreate failed");
  void* mem = s.mem.get();
  check_sundials(ERKStepSetErrHandlerFn(mem, &Impl::on_error, s.user_data()), "ERKStepSetErrHandlerFn");
  check_sundials(ERKStepSetUserData(mem, s.user_data()), "ERKStepSetUserData");
  s.table.reset(named->id == ARKODE_ERK_NONE ? classical_rk4() : ARKodeButcherTable_LoadERK(named->id));
  if (!s.table) throw std::runtime_error("ARKODE: cannot build table '" + opts.table + "'");
  check_sundials(ERKStepSetTable(mem, s.table.get()), "ERKStepSetTable");
  check_sundials(ERKStepSetMaxNumSteps(mem, opts.max_steps), "ERKStepSetMaxNumSteps");
  if (opts.adaptive) {
    const int flag = ERKStepSStolerances(mem, opts.rtol, opts.atol);
    if (flag < 0) {
      throw std::runtime_error("ARKODE rejected the tolerances rtol=" + std::to_string(opts.rtol) +
                               ", atol=" + std::to_string(opts.atol) + ": " + s.last_error);
    }
  }
}

ArkodeIntegrator::~ArkodeIntegrator() = default;
ArkodeIntegrator::ArkodeIntegrator(ArkodeIntegrator&&) noexcept = default;
ArkodeIntegrator& ArkodeIntegrator::operator=(ArkodeIntegrator&&) noexcept = default;

int ArkodeIntegrator::advance(double t0, double t1, double* x) {
  Impl& s = *impl_;
  void* mem = s.mem.get();
  s.load(x);
  // Reset discards the step history (there is none to keep across the input jump) and
  // zeroes nothing else: ERKStep's counters are cumulative, so stats are read as totals.
  int flag = ERKStepReset(mem, t0, s.y.get());
  if (flag >= 0 && !s.opts.adaptive) flag = ERKStepSetFixedStep(mem, (t1 - t0) / s.opts.steps);
  if (flag >= 0) flag = ERKStepSetStopTime(mem, t1);
  sunrealtype t_reached = t0;
  // One step at a time up to the stop time: the step that reaches t1 ends there exactly,
  // and no dense-output interpolation is evaluated (ARK_NORMAL would interpolate at tout).
  while (flag >= 0 && t_reached < t1) flag = ERKStepEvolve(mem, t1, s.y.get(), &t_reached, ARK_ONE_STEP);
  ++s.stats.intervals;
  return s.finish(flag, t_reached, t1, "ARKODE", x);
}

const SolverStats& ArkodeIntegrator::stats() const {
  Impl& s = *impl_;
  void* mem = s.mem.get();
  long v = 0;
  if (ERKStepGetNumSteps(mem, &v) >= 0) s.stats.steps = v;
  if (ERKStepGetNumRhsEvals(mem, &v) >= 0) s.stats.rhs_evals = v;
  if (ERKStepGetNumErrTestFails(mem, &v) >= 0) s.stats.err_test_fails = v;
  return s.stats;
}
const std::string& ArkodeIntegrator::last_error() const { return impl_->last_error; }

}  // namespace vtol

#pragma once
// What the CVODE and the ARKODE integrators share (internal to the library): RAII holders for
// the SUNDIALS context and serial vector, the check of a SUNDIALS return flag, and the stepper
// base each integrator's Impl derives from: the system, the context and the state vector (in
// that order, so that a derived Impl's solver memory is freed before them), the right-hand
// side and error handler SUNDIALS calls back, the counters and the last error's text, and
// the copy of the state in and out of one sample interval.
#include <algorithm>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include "vtolverify/sim/ode.hpp"

namespace vtol::detail {

/// Throws std::runtime_error naming the call when a SUNDIALS flag reports failure.
inline void check_sundials(int flag, const char* what) {
  if (flag < 0) throw std::runtime_error(std::string("SUNDIALS: ") + what + " failed (flag " + std::to_string(flag) + ")");
}

struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;

struct SundialsStepper {
  OdeSystem* sys = nullptr;
  ContextPtr ctx;
  VectorPtr y;  // the state, zeroed; the solvers' work vectors are its clones
  SolverStats stats;
  std::string last_error;

  /// Creates the context and the state vector for `system` (which must outlive it).
  explicit SundialsStepper(OdeSystem& system) : sys(&system) {
    SUNContext c = nullptr;
    check_sundials(SUNContext_Create(nullptr, &c), "SUNContext_Create");
    ctx.reset(c);
    y.reset(N_VNew_Serial(system.dim(), c));
    if (!y) throw std::runtime_error("SUNDIALS: N_VNew_Serial failed");
    N_VConst(0.0, y.get());
  }

  /// The right-hand side and the error handler, with this stepper as SUNDIALS' user data.
  static int rhs(sunrealtype t, N_Vector state, N_Vector ydot, void* user) {
    auto* self = static_cast<SundialsStepper*>(user);
    self->sys->rhs(t, N_VGetArrayPointer(state), N_VGetArrayPointer(ydot));
    return 0;
  }
  static void on_error(int code, const char* module, const char* function, char* msg, void* user) {
    auto* self = static_cast<SundialsStepper*>(user);
    self->last_error = std::string(module) + "/" + function + " (flag " + std::to_string(code) + "): " + msg;
  }
  void* user_data() { return this; }

  /// Loads x into the state vector for the interval from t0.
  void load(const double* x) { std::copy(x, x + sys->dim(), N_VGetArrayPointer(y.get())); }
  /// Ends the interval [t0, t1]: `flag` the solver's, `t_reached` where it stopped. Copies the
  /// state into x on success; returns 0, the solver's negative flag, or -99 when it stopped
  /// short of t1 (last_error says where; `who` names the solver).
  int finish(int flag, sunrealtype t_reached, double t1, const char* who, double* x) {
    if (flag < 0) return flag;
    if (t_reached != t1) {
      last_error = std::string(who) + " stopped at t=" + std::to_string(t_reached) + " instead of the stop time";
      return -99;
    }
    const double* state = N_VGetArrayPointer(y.get());
    std::copy(state, state + sys->dim(), x);
    return 0;
  }
};

}  // namespace vtol::detail

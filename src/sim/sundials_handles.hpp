#pragma once
// RAII holders for the SUNDIALS objects both integrators own (internal to the library):
// the context and the serial vector, and the check of a SUNDIALS return flag.
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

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

}  // namespace vtol::detail

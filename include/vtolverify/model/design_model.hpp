#pragma once
// The forward-Euler design model, eqs. (19)-(24): the model the controller is designed
// on and the stability proof assumes. One call is one sample.
#include "vtolverify/model/plant.hpp"

namespace vtol {

/// One step of the forward-Euler model (19)-(24):
///   X(k+1) = X(k) + t_s * f(X(k), U(k), delta(k)),  f the right-hand side of (1)-(6).
/// \param[in] X     state at t_k (SI units, layout in types.hpp).
/// \param[in] U     input applied at t_k (N, N*m).
/// \param[in] delta disturbance sampled at t_k (m/s^2, rad/s^2).
/// \param[in] t_s   sample time (s), > 0.
/// \return the state at t_{k+1} of the design model.
StateVec euler_step(const StateVec& X, const InputVec& U, const DistVec& delta,
                    const PlantParams& p, double t_s);

}  // namespace vtol

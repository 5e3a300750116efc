#include "vtolverify/model/design_model.hpp"

namespace vtol {

StateVec euler_step(const StateVec& X, const InputVec& U, const DistVec& delta,
                    const PlantParams& p, double t_s) {
  // (19)-(24): position rows are (7)-(12), velocity rows (13)-(18) with (1)-(6) at t_k.
  return X + t_s * plant_rhs(X, U, delta, p);
}

}  // namespace vtol

#include "vtolverify/model/plant.hpp"

namespace vtol {

kernel::Body<double> kernel_body(const PlantParams& p) {
  return {p.m, p.g, p.I_x, p.I_y, p.I_z, p.w_phi(), p.w_theta(), p.w_psi()};
}

StateVec plant_rhs(const StateVec& X, const InputVec& U, const DistVec& delta, const PlantParams& p) {
  StateVec dX;
  kernel::plant_rhs(kernel_body(p), delta.data(), X.data(), U.data(), dX.data(), kernel::trig(X.data()));
  return dX;
}

}  // namespace vtol

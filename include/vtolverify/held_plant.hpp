#pragma once
// The true plant (1)-(6) as an OdeSystem with a zero-order-hold input: hold() sets the
// input once per sample; every right-hand-side evaluation within the sample reads it, and
// evaluates the disturbance at the integrator's own time t.
#include "vtolverify/disturbance.hpp"
#include "vtolverify/ode.hpp"
#include "vtolverify/plant.hpp"

namespace vtol {

class HeldPlant final : public OdeSystem {
 public:
  HeldPlant(const PlantParams& p, const Disturbance& d) : p_(p), d_(d) {}
  int dim() const override { return kStateDim; }
  void rhs(double t, const double* x, double* xdot) override {
    Eigen::Map<const StateVec> X(x);
    Eigen::Map<StateVec> dX(xdot);
    dX = plant_rhs(X, held_, d_.at(t), p_);
  }
  void hold(const InputVec& u) { held_ = u; }
  const InputVec& held() const { return held_; }
  /// The disturbance the right-hand side evaluates (the simulator realises its random
  /// models and switches its worst-case signs in place).
  Disturbance& disturbance() { return d_; }

 private:
  PlantParams p_;
  Disturbance d_;
  InputVec held_ = InputVec::Zero();
};

}  // namespace vtol

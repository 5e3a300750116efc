#pragma once
// The true plant (1)-(6) as an OdeSystem with a zero-order-hold input: hold() sets the
// input once per sample; every right-hand-side evaluation within the sample reads it, and
// evaluates the disturbance at the integrator's own time t.
#include <limits>

#include "vtolverify/model/disturbance.hpp"
#include "vtolverify/sim/ode.hpp"
#include "vtolverify/model/plant.hpp"

namespace vtol {

class HeldPlant final : public OdeSystem {
 public:
  HeldPlant(const PlantParams& p, const Disturbance& d) : p_(p), d_(d) {}
  int dim() const override { return kStateDim; }
  void rhs(double t, const double* x, double* xdot) override {
    Eigen::Map<const StateVec> X(x);
    Eigen::Map<StateVec> dX(xdot);
    // RK4's two middle stages share their time: the disturbance there is evaluated once
    // (the random model's 32 sines are the costliest part of a right-hand side).
    if (t != cached_t_) {
      cached_t_ = t;
      cached_d_ = d_.at(t);
    }
    dX = plant_rhs(X, held_, cached_d_, p_);
  }
  /// Sets the input for the next interval; also forgets the cached disturbance, so changes
  /// made through disturbance() before it (the worst-case signs) take effect.
  void hold(const InputVec& u) {
    held_ = u;
    cached_t_ = std::numeric_limits<double>::quiet_NaN();
  }
  const InputVec& held() const { return held_; }
  /// The disturbance the right-hand side evaluates (the simulator realises its random
  /// models and switches its worst-case signs in place).
  Disturbance& disturbance() { return d_; }

 private:
  PlantParams p_;
  Disturbance d_;
  InputVec held_ = InputVec::Zero();
  double cached_t_ = std::numeric_limits<double>::quiet_NaN();
  DistVec cached_d_ = DistVec::Zero();
};

}  // namespace vtol

#pragma once
// What the lane-parallel simulator (sim/lane_kernel.hpp) hands its observer at each sample
// k: the values the scalar simulator logs in a Sample (sim/trajectory.hpp), one run per
// lane. V is double or an xsimd batch of doubles (sim/lane_ops.hpp). The observer's
// `sample(logged, s)` is called once per k with `logged` marking the lanes that logged
// sample k (a lane that has failed or finished is masked out: its values are meaningless).
#include "vtolverify/model/kernel.hpp"
#include "vtolverify/model/types.hpp"

namespace vtol {

// The law's output (kernel::LawOut): att_d, att_d_dot (rad, rad/s; errata E5), att_pred
// (phi_d(k+1), theta_d(k+1) as the consistent reading predicts them, 0 in lanes without
// it), S and sigma(S) (30), (48)-(50), u_cmd (before saturation) and u_applied (what the
// actuators hold: saturated, the previous one if dropped), N and N*m.
template <class V>
struct LaneSample : kernel::LawOut<V> {
  V t;                       // s, the actual sampling instant t_k (jitter included)
  V X[kStateDim];            // true state at t_k, before the input is applied (SI, types.hpp)
  V ref_pos[3];              // x_d, y_d, z_d at t_k (m)
};

}  // namespace vtol

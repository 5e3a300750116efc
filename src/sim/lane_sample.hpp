#pragma once
// What the lane-parallel simulator (sim/lane_kernel.hpp) hands its observer at each sample
// k: the values the scalar simulator logs in a Sample (sim/trajectory.hpp), one run per
// lane. V is double or an xsimd batch of doubles (sim/lane_ops.hpp). The observer's
// `sample(logged, s)` is called once per k with `logged` marking the lanes that logged
// sample k (a lane that has failed or finished is masked out: its values are meaningless).
#include "vtolverify/model/types.hpp"

namespace vtol {

template <class V>
struct LaneSample {
  V t;                       // s, the actual sampling instant t_k (jitter included)
  V X[kStateDim];            // true state at t_k, before the input is applied (SI, types.hpp)
  V ref_pos[3];              // x_d, y_d, z_d at t_k (m)
  V att_d[3];                // phi_d, theta_d, psi_d from (25), (26) (rad)
  V att_d_dot[3];            // their rates as the law uses them (errata E5) (rad/s)
  V att_pred[2];             // phi_d(k+1), theta_d(k+1) as the consistent reading predicts
                             // them from this sample (0 in lanes without it) (rad)
  V S[kChannelCount];        // sliding variables (30), (48)-(50) as the law computed them
  V u_cmd[kInputDim];        // the law's input, before saturation (N, N*m)
  V u_applied[kInputDim];    // what the actuators hold (saturated; the previous one if dropped)
};

}  // namespace vtol

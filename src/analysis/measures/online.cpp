#include "analysis/measures/online.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "vtolverify/analysis/measures/metrics.hpp"
#include "vtolverify/sim/trajectory.hpp"

namespace vtol {

static_assert(kOnlineTrackedCount == kTrackedCount && kTrPhi == 0 && kTrTheta == 1 && kTrPsi == 2 && kTrX == 3 &&
                  kTrY == 4 && kTrZ == 5,
              "FlightAccumulator tracks phi, theta, psi, x, y, z in metrics.hpp's order");

std::vector<Biquad> butterworth_high_pass(int order, double fraction) {
  if (order <= 0 || order % 2 != 0) throw std::invalid_argument("butterworth_high_pass: order must be even and > 0");
  if (!(fraction > 0.0 && fraction < 1.0)) throw std::invalid_argument("butterworth_high_pass: fraction must be in (0, 1)");
  // Pre-warped cut-off: the bilinear map s = (1 - z^-1) / (1 + z^-1) sends omega (rad per
  // sample) to Omega = tan(omega / 2), and the cut-off is omega_c = pi fraction.
  const double W = std::tan(0.5 * std::numbers::pi * fraction);
  std::vector<Biquad> out;
  for (int k = 1; k <= order / 2; ++k) {
    // Low-pass prototype pair 1 / (s^2 + 2 zeta s + 1), 2 zeta = 2 sin((2k - 1) pi / (2 order));
    // s -> W / s gives the high-pass s^2 / (s^2 + 2 zeta W s + W^2).
    const double two_zeta = 2.0 * std::sin((2.0 * k - 1.0) * std::numbers::pi / (2.0 * order));
    const double a0 = 1.0 + two_zeta * W + W * W;
    Biquad b;
    b.b0 = 1.0 / a0;
    b.b1 = -2.0 / a0;
    b.b2 = 1.0 / a0;
    b.a1 = (2.0 * W * W - 2.0) / a0;
    b.a2 = (1.0 - two_zeta * W + W * W) / a0;
    out.push_back(b);
  }
  return out;
}

FlightStats analyse_stored(const Trajectory& traj, const FlightSetup& setup, ShareInputs share) {
  FlightAccumulator<double> acc(std::span<const FlightSetup>(&setup, 1), share);
  LaneSample<double> s{};
  for (const Sample& smp : traj.samples) {
    s.t = smp.t;
    for (int i = 0; i < kStateDim; ++i) s.X[i] = smp.X[i];
    for (int i = 0; i < 3; ++i) {
      s.ref_pos[i] = smp.ref[i].pos;
      s.att_d[i] = smp.ctrl.att_d[i];
      s.att_d_dot[i] = smp.ctrl.att_d_dot[i];
    }
    for (int c = 0; c < kChannelCount; ++c) s.S[c] = smp.ctrl.S[c];
    for (int i = 0; i < kInputDim; ++i) {
      s.u_cmd[i] = smp.ctrl.u_cmd[i];
      s.u_applied[i] = smp.ctrl.u_applied[i];
    }
    acc.sample(true, s);
  }
  return acc.result(0);
}

const char* to_string(QsmVerdict v) {
  switch (v) {
    case QsmVerdict::no_band: return "no band";
    case QsmVerdict::not_reached: return "not reached";
    case QsmVerdict::holds: return "holds";
    case QsmVerdict::fails: return "fails";
  }
  return "?";
}

}  // namespace vtol

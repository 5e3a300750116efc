#pragma once
// Internal to the certificate (certificate.cpp): the envelope map of the attitude and altitude
// channels over one sample, and what it reads of the scenario. The derivation is in
// include/vtolverify/analysis/proofs/certificate.hpp ("The envelope map", "References").
// Every bound is outward rounded (Ball, interval.hpp).
#include <algorithm>
#include <array>
#include <cstdio>
#include <string>

#include "vtolverify/analysis/proofs/certificate.hpp"
#include "vtolverify/analysis/proofs/flown_rounding.hpp"
#include "vtolverify/analysis/proofs/interval.hpp"

namespace vtol::envelope {

// A value and its unit as the certificate's reasons print them: "2.08 N*m".
inline std::string value_unit(double v, const char* unit) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g %s", v, unit);
  return buf;
}

// What the envelope of one channel depends on, fixed for the scenario.
struct ChannelData {
  double lambda = 0, k1 = 0, k2 = 0, d = 0;
  double w = 0;        // w_phi, w_theta, w_psi (0 for z)
  double inertia = 0;  // I_x, I_y, I_z (kg m^2); m for z
  double ff = 0, mu = 0, q = 0;  // bounds of |FF|, |mu|, |q_ref| (header)
  Ball gamma{1.0};               // t_s v = gamma (...): 1 / beta for the zoh design, 1 for Euler
  double r = 0, r_dot = 0;       // bounds of the reference's value and rate (attitude)
  ChannelSums sums;
  std::array<double, 4> initial{};  // sup |l A^k x(0)| over the initial box, per direction (header)
  // The flown law's rounding at the current candidate (flown_rounding.hpp): the held
  // acceleration it adds (m/s^2, rad/s^2: a disturbance of that size) and the commanded
  // input's own error (N, N m). On the Euler plant, its step's rounding of (q, q_dot) enters
  // S(k+1) as lambda rho_q + rho_q_dot and e(k+1) as rho_q (rho_S, rho_e per step).
  double eps = 0, u_err = 0, rho_S = 0, rho_e = 0;
  // The sample instants t^_k = fl(k t_s) are t_s apart only to eta (s): timing_inputs.
  double eta = 0;
  double ref_speed = 0;  // z: the mission's largest |z_d_dot| (m/s); the attitude's is r_dot
};

// The Euler plant's step rounding of S_c per sample: lambda rho_q + rho_q_dot (q channel c's coordinate).
double step_rounding_of_S(const LawRounding& r, int c, double lambda);

// The flight's sample instants t^_k = fl(k t_s) over the horizon T (s): |t^_(k+1) - t^_k - t_s|
// <= u (t^_(k+1) + t^_k) <= 2 u (T + t_s), each product rounded once.
double sample_spacing_error(double T, double t_s);

// The envelope state: per channel the sample bounds |S|, |e|, |l_v x| (t_s v less n and FF)
// and |e_dot|; per attitude channel the rate and acceleration bounds within a sample.
struct Env {
  std::array<double, 4> S{}, e{}, v{}, edot{}, Om{}, alpha{};
};

inline std::array<std::array<double, 4>*, 6> fields(Env& x) { return {&x.S, &x.e, &x.v, &x.edot, &x.Om, &x.alpha}; }

inline std::array<const std::array<double, 4>*, 6> fields(const Env& x) { return {&x.S, &x.e, &x.v, &x.edot, &x.Om, &x.alpha}; }

// One application of the envelope map (header): the inputs each channel's bound needs,
// from the envelope X, then the bounds. Channels not `use`d are skipped (their entries stay
// 0 and no channel in use reads them). `why` names the first violated condition.
struct Step {
  Env next;
  std::array<std::array<double, 5>, 4> w{};  // d, J, n, mu, q_ref per channel
  std::string why;                           // non-empty: a restriction fails at X
  int culprit = -1;                          // the channel it fails on
  bool saturation = false;                   // the restriction is its actuator's limit
  // Upper bounds at X, for the outer loop's inputs and the outputs: the commanded
  // acceleration |v|, the angle at the sample and within it, the torque (thrust for z, N).
  std::array<double, 4> V{}, ang_k{}, ang{}, tau{};
};

// past_w: the inputs' bounds proven for earlier phases; the sums read every past sample, so
// each channel's sum takes the larger of those and this step's.
Step envelope_step(const Env& X, const std::array<ChannelData, 4>& ch, const Scenario& s, bool sgn,
                   const std::array<bool, 4>& use, const std::array<std::array<double, 5>, 4>& past_w);

// The reference bounds of every channel (header, "References").
// The feed-forward |FF| of z at a sample reads the reference there and at the next sample only,
// so it takes max |z_d_ddot| over the phase's window (A_ff); mu and q_ref enter the sums, which
// read every past sample, and take the whole mission's.
void reference_bounds(std::array<ChannelData, 4>& ch, const Scenario& s, const OuterEnvelope& H, double A_ff);

// The outer loop's envelope field by field.

// The fields of an envelope as one list, for the componentwise operations below.
// In the enclosure's order (outer_enclosure.hpp's Quantity), then p, bounded locally.
inline std::array<std::array<double, 2>*, 7> fields(OuterEnvelope& o) { return {&o.e, &o.r, &o.r_dot, &o.d2, &o.d2p, &o.edot, &o.p}; }
inline std::array<const std::array<double, 2>*, 7> fields(const OuterEnvelope& o) {
  return {&o.e, &o.r, &o.r_dot, &o.d2, &o.d2p, &o.edot, &o.p};
}

// Componentwise a <= b, f a and max(a, b) of two envelopes (any type with fields()).
template <class E>
bool le(const E& a, const E& b) {
  const auto fa = fields(a);
  const auto fb = fields(b);
  for (std::size_t i = 0; i < fa.size(); ++i) {
    for (std::size_t c = 0; c < fa[i]->size(); ++c) {
      if ((*fa[i])[c] > (*fb[i])[c]) return false;
    }
  }
  return true;
}
template <class E>
E scaled(E a, double f) {
  for (auto* x : fields(a)) {
    for (double& v : *x) v *= f;
  }
  return a;
}
template <class E>
E hull(E a, const E& b) {
  const auto fa = fields(a);
  const auto fb = fields(b);
  for (std::size_t i = 0; i < fa.size(); ++i) {
    for (std::size_t c = 0; c < fa[i]->size(); ++c) (*fa[i])[c] = std::max((*fa[i])[c], (*fb[i])[c]);
  }
  return a;
}

}  // namespace vtol::envelope

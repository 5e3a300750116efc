#pragma once
// Stability margins of the linearised sampled-data loops under ZOH: how much input delay and
// how much actuator gain each loop tolerates before a pole leaves the unit disc. An extension
// beyond the paper, for sign-off (`tune`, `assess`; model/requirements.hpp).
//
// The loops (MarginLoop): the four sliding channels alone, linearised about their surface as
// admissibility.hpp derives (tanh S ~ S; disturbance, drift and reference cancelled), and the
// two cascades x -> theta_d -> theta and y -> phi_d -> phi (outer_loop.hpp). Each is perturbed at
// its own actuator, one at a time (LoopPerturbation: the thrust for z, the channel's torque
// otherwise), the rest nominal. A channel's loop with a delay tau < t_s, in (e, e_dot, w(k-1)),
// w the commanded error acceleration of the header of admissibility.hpp and r the model
// ratio (m_hat / m for z, I_hat / I otherwise), u = t_s - tau, kappa the actuator gain:
//   e'      = e + t_s e_dot + r kappa (u^2 / 2 w + (t_s^2 - u^2) / 2 w(k-1))
//   e_dot'  = e_dot + r kappa (u w + tau w(k-1))
//   w(k-1)' = w
// which is zoh_closed_loop's map (and a zero eigenvalue) at kappa = 1, tau = 0.
//
// Stable means a spectral radius below kStableRadius (1 - kMarginalRadius): a radius within
// rounding of 1 is not stable, the rule check-gains applies (admissibility.hpp).
// The margins are found on grids refined by bisection (below), not proven: a band of
// instability narrower than a grid step between two stable points would be missed. The
// characteristic polynomial is affine in kappa and smooth in tau, so such a band would need
// two crossings of the unit circle within one step.
//   delay: tau = j t_s / 64, j = 0 .. 63, the first unstable one bisected against the last
//          stable one to 1e-6 t_s; capped at t_s (delays of a sample or more are not modelled).
//   gain:  kappa = 1 down to 0.02 and up to 50 in 64 geometric steps each, the first unstable
//          one bisected to 1e-6 relative; capped at the grid's ends.
// The sgn law has no linearisation: its margins are not evaluated (LoopMargins::evaluated).
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "vtolverify/analysis/linear/outer_loop.hpp"
#include "vtolverify/model/scenario.hpp"

namespace vtol {

enum MarginLoop { kLoopZ, kLoopPhi, kLoopTheta, kLoopPsi, kLoopX, kLoopY, kMarginLoopCount };
inline constexpr const char* kMarginLoopNames[kMarginLoopCount] = {"z", "phi", "theta", "psi", "x", "y"};

/// The radius below which a loop is stable (header).
double stable_radius();

/// The loop's one-sample map under ZOH with its actuator perturbed (header).
Eigen::MatrixXd perturbed_loop(const Scenario& s, int loop, const LoopPerturbation& p);
/// Its spectral radius.
double perturbed_radius(const Scenario& s, int loop, const LoopPerturbation& p);

struct LoopMargins {
  int loop = 0;                 // MarginLoop
  bool evaluated = false;       // false for the sgn law (header)
  double radius = 0;            // unperturbed, under ZOH
  double delay = 0;             // s: the least unstable delay found, or t_s when capped
  bool delay_capped = false;    // stable at every delay below t_s tried
  double gain_low = 1, gain_high = 1;  // the actuator-gain range about 1 found stable
  bool low_capped = false, high_capped = false;
};

/// The margins of one loop (header); all zero width when the loop is unstable unperturbed.
LoopMargins loop_margins(const Scenario& s, int loop);
std::array<LoopMargins, kMarginLoopCount> all_margins(const Scenario& s);

/// The quick check a search makes: the loop is stable at delays j tau_req / 8 and at eight
/// geometric gains on each side of 1 out to the required range. "" when it holds, else
/// which perturbation breaks it, e.g. "theta: unstable at delay 0.375 t_s".
std::string margin_failure(const Scenario& s, int loop, const Requirements& r);

/// The damping ratio of a cascade's outer pair under ZOH (outer_loop.hpp's cascade_modes); 1
/// when the map has no complex pair (every mode real: none oscillates).
double cascade_damping(const Scenario& s, CascadeAxis axis);

// One requirement of model/requirements.hpp judged on the linearised loops: the worst loop's
// value against the required one.
struct RequirementCheck {
  std::string key;          // the [requirements] key
  std::string loop;         // the loop that sets the value (the worst), e.g. "theta"
  double value = 0;         // in the key's unit (delay_margin in t_s)
  double required = 0;
  std::string relation;     // ">=" | "<=": met when value RELATION required
  bool evaluated = true;    // false: not evaluated (note says why)
  bool met = false;
  double slack = 0;         // relative distance to the requirement, >= 0 when met
  std::string note;
};

/// damping_ratio (x, y), spectral_radius, delay_margin, gain_margin_low and gain_margin_high
/// (every loop) for the scenario's gains, from `margins` (all_margins(s)).
std::vector<RequirementCheck> loop_requirements(const Scenario& s, const std::array<LoopMargins, kMarginLoopCount>& margins);

/// Whether every requirement was evaluated and met.
bool requirements_met(const std::vector<RequirementCheck>& checks);
nlohmann::json to_json(const RequirementCheck& c);

/// The requirement with the least slack among those evaluated (the binding one); nullptr when none.
const RequirementCheck* binding_requirement(const std::vector<RequirementCheck>& checks);

}  // namespace vtol

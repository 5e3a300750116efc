// Analyses at the points where a wrong formula shows: the Nyquist share of a torque that is
// neither all low nor all high frequency, the tanh band where sup |g| lies inside the band
// rather than at its edge, and the switching-authority condition's inertia per axis.
#define BOOST_TEST_MODULE guards
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "vtolverify/analysis/linear/admissibility.hpp"
#include "vtolverify/analysis/measures/chattering.hpp"
#include "vtolverify/analysis/measures/qsm.hpp"

using namespace vtol;

// A torque with 3 parts of its power at 0.7 x Nyquist and 1 part at 0.9 x Nyquist
// (amplitudes sqrt 3 and 1; integer periods over the 1000 samples, so each sine sits in one
// FFT bin): 1/4 of its power lies in the band [0.8, 1] x Nyquist. Exactly 0.25 up to the
// FFT's round-off (measured 1.1e-16; bound 1e-14); a share of amplitude would give
// 1 / (1 + sqrt 3) = 0.366.
BOOST_AUTO_TEST_CASE(nyquist_share_of_a_mixed_torque) {
  Trajectory t;
  for (int k = 0; k < 1000; ++k) {
    Sample smp;
    const double lo = std::sin(2 * M_PI * 350.0 * k / 1000.0), hi = std::sin(2 * M_PI * 450.0 * k / 1000.0);
    smp.ctrl.u_cmd = InputVec(30.0, std::sqrt(3.0) * lo + hi, lo + std::sqrt(3.0) * hi, 0.0);
    smp.ctrl.u_applied = smp.ctrl.u_cmd;
    t.samples.push_back(smp);
  }
  const auto c = analyse_chattering(t, 0.01);
  BOOST_TEST_MESSAGE("mixed torque shares " << c[kTauPhi].nyquist_power_share - 0.25 << " "
                                            << c[kTauTheta].nyquist_power_share - 0.75);
  BOOST_TEST(std::abs(c[kTauPhi].nyquist_power_share - 0.25) <= 5e-15);
  BOOST_TEST(std::abs(c[kTauTheta].nyquist_power_share - 0.75) <= 5e-15);
}

// The tanh band where sup |g| over [0, b] is attained inside the band. With k1 = 0.9 and
// c = t_s k2 = 10, g(S) = 0.9 S - 10 tanh S has its minimum where sech^2 S = k1 / c, i.e.
// S_p = acosh(sqrt(c / k1)) = 1.874, g(S_p) = -(c tanh S_p - k1 S_p) = -7.85; beyond S_p, |g|
// falls (g(7.85) = -2.9) until g turns positive and reaches 7.85 only at S = 19.8. From a
// large b the iteration b <- sup |g| + t_s d therefore settles at
//   b = c tanh S_p - k1 S_p + t_s d,
// a band whose edge is not where |g| peaks (there |g(b)| = 2.9). The closed form is exact;
// the band's grid search and golden-section refinement meet it (measured 1.1e-16 relative);
// bound 2e-14, twice the iteration's stopping test (a relative step of 1e-14).
BOOST_AUTO_TEST_CASE(tanh_band_with_the_peak_inside) {
  const double k1 = 0.9, k2 = 1000.0, t_s = 0.01, d = 0.1, c = t_s * k2;
  const double S_p = std::acosh(std::sqrt(c / k1));
  const double band = c * std::tanh(S_p) - k1 * S_p + t_s * d;
  BOOST_TEST_REQUIRE(band > S_p);  // the peak lies inside [0, band]
  BOOST_TEST_REQUIRE(std::abs(k1 * band - c * std::tanh(band)) < 0.5 * band);  // not at the edge
  const auto b = qsm_band(ControllerType::dtqsmc, k1, k2, t_s, d);
  BOOST_TEST_REQUIRE(b.has_value());
  BOOST_TEST_MESSAGE("interior-peak band " << *b << " closed form " << band << " relative " << (*b - band) / band);
  BOOST_TEST(std::abs(*b - band) <= 2e-14 * band);
}

namespace {

// The value of channel `ch`'s switching-authority condition (the step the sgn law switches
// by), for a DTSMC scenario with the given inertias and mass.
double switching_step(const std::string& ch, double m, double I_x, double I_y, double I_z) {
  Scenario s;
  s.controller.type = ControllerType::dtsmc;
  s.plant.m = m;
  s.plant.I_x = I_x;
  s.plant.I_y = I_y;
  s.plant.I_z = I_z;
  for (const Condition& c : check_gains(s)) {
    if (c.id == "switching_authority" && c.channel == ch) return c.value;
  }
  BOOST_FAIL("no switching_authority condition for " << ch);
  return 0.0;
}

}  // namespace

// switching_authority compares the sgn law's switching step b_c^-1 k2 with the actuator
// limit: b_phi^-1 = I_x, b_theta^-1 = I_y, b_psi^-1 = I_z, b_z^-1 = m (at level attitude).
// Whatever constant the condition is written with, its value scales with its own axis's
// inertia (or the mass) and with no other: doubling I_x doubles phi's value and leaves
// theta's and psi's, and so on. The ratios are of products with one rounding: exact here.
BOOST_AUTO_TEST_CASE(switching_authority_uses_the_inertia_of_its_axis) {
  const PlantParams p;
  const char* ch[4] = {"z", "phi", "theta", "psi"};
  double base[4];
  for (int i = 0; i < 4; ++i) base[i] = switching_step(ch[i], p.m, p.I_x, p.I_y, p.I_z);
  for (int i = 0; i < 4; ++i) BOOST_TEST_REQUIRE(base[i] > 0.0, ch[i]);
  // Scale one parameter at a time by 2, 3, 5, 7 (mass, I_x, I_y, I_z).
  const double f[4] = {2.0, 3.0, 5.0, 7.0};
  for (int j = 0; j < 4; ++j) {
    double q[4] = {p.m, p.I_x, p.I_y, p.I_z};
    q[j] *= f[j];
    for (int i = 0; i < 4; ++i) {
      const double want = i == j ? f[j] : 1.0;
      const double got = switching_step(ch[i], q[0], q[1], q[2], q[3]) / base[i];
      BOOST_TEST(std::abs(got - want) <= 1e-15 * want, ch[i] << " with parameter " << j << " x " << f[j] << ": ratio " << got);
    }
  }
}

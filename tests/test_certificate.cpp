// Certificates (analysis/proofs/certificate.hpp): soundness and tightness against independent
// computations: the Euler model's analytic band (qsm.hpp), the ZOH matrix of
// admissibility.hpp, long-double elementary functions, the flown one-step map, and flights.
#define BOOST_TEST_MODULE certificate
#include <boost/test/unit_test.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <iomanip>
#include <memory>
#include <random>

#include "vtolverify/analysis/linear/admissibility.hpp"
#include "vtolverify/analysis/proofs/certificate.hpp"
#include "vtolverify/analysis/proofs/interval.hpp"
#include "vtolverify/analysis/proofs/outer_enclosure.hpp"
#include "vtolverify/analysis/measures/qsm.hpp"
#include "vtolverify/model/scenario.hpp"
#include "vtolverify/sim/simulator.hpp"

using namespace vtol;

namespace {

Scenario paper(const char* gains, double t_s, bool consistent = true) {
  Scenario s;
  apply_gain_preset(s, gains);
  s.sim.t_s = t_s;
  if (consistent) s.controller.feedforward = Feedforward::consistent;
  return s;
}

// A flight whose every channel holds the given per-sample values (kind table).
Scenario with_table(Scenario s, std::vector<std::array<double, 4>> rows) {
  auto t = std::make_shared<DisturbanceTable>();
  t->t_s = s.sim.t_s;
  t->rows = std::move(rows);
  for (int c = 0; c < 4; ++c) s.disturbance.ch[c].kind = DistKind::table;
  s.disturbance.table = t;
  return s;
}

// Per-sample values uniform in [-d_c, d_c] on every channel, from `seed` (the paper's d).
std::vector<std::array<double, 4>> uniform_rows(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<std::array<double, 4>> rows(n);
  for (auto& r : rows) r = {0.1 * U(rng), 0.1 * U(rng), 0.12 * U(rng), 0.06 * U(rng)};
  return rows;
}

// The one-step map of the header without mu, q_ref and Da, for a disturbance held at
// `delta` over the sample: {S(k+1), e(k+1)} from S(k), e(k) (tanh law).
std::array<double, 2> linear_step(const ChannelSums& cs, double L, double k2, double t_s, double S, double e,
                                  double delta) {
  const double n = t_s * k2 * (S - std::tanh(S));
  return {cs.A[0] * S + cs.A[1] * e + (1 + L * t_s / 2) * n + (t_s + L * t_s * t_s / 2) * delta,
          cs.A[2] * S + cs.A[3] * e + t_s / 2 * n + t_s * t_s / 2 * delta};
}

std::array<double, 2> eig_moduli(double a, double b, double c, double d) {
  const std::complex<double> disc = std::sqrt(std::complex<double>((a - d) * (a - d) / 4 + b * c));
  const std::complex<double> m((a + d) / 2);
  double x = std::abs(m + disc), y = std::abs(m - disc);
  if (x < y) std::swap(x, y);
  return {x, y};
}

}  // namespace

// Arb's enclosures against long double. A ball's ends, rounded outward to double, bracket the
// exact value; long double's sinl, cosl, tanhl err by up to a few of its own units (2^-63
// relative), which can cross a double end when the exact value lies that close to it (a
// chance near 2^-11 per call): the check allows 8 long-double units, 1e-18 relative, far
// below any error of the arithmetic it tests.
BOOST_AUTO_TEST_CASE(elementary_functions_contain_point_values) {
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> U(-4.0, 4.0), W(0.0, 1e-3);
  long misses = 0;
  for (int i = 0; i < 100000; ++i) {
    const double x = U(rng), y = U(rng);
    const long double lx = x, ly = y;
    auto in = [&](const Ball& b, long double v) {
      const long double slack = 8.0L * fabsl(v) * 1.0842021724855044e-19L;  // 8 x 2^-63
      if (!(b.lower() - slack <= v && v <= b.upper() + slack)) ++misses;
    };
    const Ball X(x), Y(y);
    in(sin(X), sinl(lx));
    in(cos(X), cosl(lx));
    in(tanh(X), tanhl(lx));
    in(sqrt(abs(X)), sqrtl(fabsl(lx)));
    in(X * Y, lx * ly);
    in(X / Y, lx / ly);
    in(X + Y, lx + ly);
    // An interval input: the image must contain the value at any point inside.
    const double w = W(rng);
    const Ball I = Ball::interval(x - w, x + w);
    const double inner = x + w * (2.0 * (static_cast<double>(i % 1000) / 1000.0) - 1.0);
    in(sin(I), sinl(static_cast<long double>(inner)));
    in(tanh(I) * I, tanhl(static_cast<long double>(inner)) * inner);
  }
  BOOST_TEST(misses == 0);
}

// On the Euler model the certificate is the reaching law's band: never below qsm_band,
// within 1e-9 relative (qsm refines its grid to about 1e-12 for tanh; sgn is closed form).
// "Never below" up to qsm's own stopping rule: it iterates down from above and stops at a
// relative change of 1e-14, so with a contraction of at most 0.6 (|k1| + t_s k2 here) it
// may stop up to 2.5e-14 above the fixed point: 1e-12 relative covers it.
BOOST_AUTO_TEST_CASE(euler_certificate_reproduces_the_analytic_band) {
  for (const char* g : {"paper84", "paper86"}) {
    for (double t_s : {0.001, 0.005, 0.01, 0.0125}) {
      for (ControllerType type : {ControllerType::dtqsmc, ControllerType::dtsmc}) {
        Scenario s = paper(g, t_s);
        for (int c = 0; c < 4; ++c) {
          const double k1 = s.controller.gains.k1[c], k2 = s.controller.gains.k2[c];
          const double d = s.disturbance.ch[c].bound();
          const auto cert = euler_certified_band(k1, k2, t_s, d, type == ControllerType::dtsmc);
          const auto band = qsm_band(type, k1, k2, t_s, d);
          BOOST_REQUIRE(cert && band);
          BOOST_TEST(*cert >= *band * (1.0 - 1e-12));
          BOOST_TEST(*cert <= *band * (1.0 + 1e-9));
        }
      }
    }
  }
  BOOST_TEST(!euler_certified_band(1.0, 1.0, 0.001, 0.1, false));  // no band for |k1| >= 1
}

// The whole certificate on the Euler plant: every channel's bound is the Euler band (with the
// consistent feed-forward the prediction is the plant's step: P = 0, no reference residue on S),
// every channel certified over the horizon, the outer loop inside the proof.
BOOST_AUTO_TEST_CASE(certify_on_the_euler_plant) {
  Scenario s = paper("paper86", 0.005);
  s.sim.plant = PlantKind::euler;
  s.sim.T = 5.0;
  const Certificate cert = certify(s, {0, 1, 2, 3});
  BOOST_TEST(cert.T_cert == 5.0);
  for (const ChannelCertificate& cc : cert.channels) {
    BOOST_TEST_CONTEXT(kChannelNames[cc.channel]) {
      BOOST_REQUIRE(cc.band.has_value());
      auto qsm = [&](double d) {
        return *qsm_band(s.controller.type, s.controller.gains.k1[cc.channel], s.controller.gains.k2[cc.channel],
                         s.sim.t_s, d);
      };
      // The flown law's rounding adds a held acceleration eps to d (test_rounded checks it
      // against Arb; here only that it is of the rounding's size: z's, from the feed-forward's
      // lambda ulp(10 m) / t_s, is 1.6e-9 d at 5 ms, the attitude's 1.5e-10 d).
      const double d = s.disturbance.ch[cc.channel].bound();
      BOOST_TEST(cc.rounding_eps > 0.0);
      BOOST_TEST(cc.rounding_eps <= 1e-8 * d);
      // The plant's step rounds z ~ 10 m (the mission's top) by up to half an ulp: any sound
      // bound of z's step rounding, times lambda, is at least lambda ulp(10 m) / 2 = lambda 2^-50.
      if (cc.channel == kChZ) BOOST_TEST(cc.rounding_step >= s.controller.gains.lambda[kChZ] * std::ldexp(1.0, -50));
      BOOST_TEST(cc.rounding_step > 0.0);
      BOOST_TEST(cc.rounding_step <= 1e-9 * d * s.sim.t_s);
      // The Euler band of d + eps + the step's rounding per t_s (a second method: qsm.hpp).
      const double d_flown = d + cc.rounding_eps + cc.rounding_step / s.sim.t_s;
      BOOST_TEST(*cc.band >= qsm(d_flown) * (1.0 - 1e-12));  // qsm's stopping rule, as above
      BOOST_TEST(*cc.band <= qsm(d_flown) * (1.0 + 1e-9));
      BOOST_TEST(*cc.exact_band >= qsm(d) * (1.0 - 1e-12));  // the exact law: the paper's band
      BOOST_TEST(*cc.exact_band <= qsm(d) * (1.0 + 1e-9));
      BOOST_TEST(*cc.logged_band >= *cc.band);
      BOOST_TEST(cc.status == "certified");
    }
  }
}


// The flown loop on the Euler plant: with worst-case disturbances on every channel, (84) at
// 1 ms, max |S_z| exceeds the exact law's band (by 8.7e-14: the plant's step rounds z ~ 10 m
// to its ulp, and lambda carries that into S) but not the certificate of the flown loop, whose
// proof counts the law's and the plant's rounding (flown_rounding.hpp): every logged bound
// holds with a tolerance of 0. The excess over the exact band shows that the check can fail.
BOOST_AUTO_TEST_CASE(the_flown_euler_loop_keeps_its_certificate_with_no_tolerance) {
  Scenario s = paper("paper84", 0.001);
  s.sim.plant = PlantKind::euler;
  s.sim.T = 10.0;
  const Certificate cert = certify(s, {0, 1, 2, 3});
  for (const ChannelCertificate& cc : cert.channels) BOOST_REQUIRE(cc.status == "certified");
  Scenario w = s;
  for (int c = 0; c < 4; ++c) w.disturbance.ch[c].kind = DistKind::worst;
  const Trajectory tr = simulate(w);
  double max_Sz = 0.0;
  for (const Sample& m : tr.samples) max_Sz = std::max(max_Sz, std::abs(m.ctrl.S[kChZ]));
  BOOST_TEST(max_Sz > *cert.channels[kChZ].exact_band);  // the exact band alone is exceeded
  BOOST_TEST(max_Sz <= *cert.channels[kChZ].logged_band);
  const FlightRatio r = flight_ratio(cert, tr, w);
  BOOST_TEST_MESSAGE("largest ratio " << std::setprecision(17) << r.ratio << " (" << r.bound << ")");
  BOOST_TEST(!r.leaves());
}

// A in (S, e) is similar to admissibility.hpp's A_zoh in (e, e_dot): equal eigenvalues
// (to 1e-12, rounding of 2x2 products of order 1).
BOOST_AUTO_TEST_CASE(linear_part_matches_the_zoh_closed_loop) {
  for (const char* g : {"paper84", "paper86"}) {
    for (double t_s : {0.001, 0.005, 0.0125}) {
      const Gains G = g[5] == '8' && g[6] == '4' ? Gains::paper84() : Gains::paper86();
      for (int c = 0; c < 4; ++c) {
        const ChannelSums cs = channel_sums(G.lambda[c], G.k1[c], G.k2[c], t_s, false, CertifyOptions{});
        const Eigen::Matrix2d Z = zoh_closed_loop(G.k1[c], G.k2[c], G.lambda[c], t_s);
        const auto a = eig_moduli(cs.A[0], cs.A[1], cs.A[2], cs.A[3]);
        const auto b = eig_moduli(Z(0, 0), Z(0, 1), Z(1, 0), Z(1, 1));
        BOOST_TEST(std::abs(a[0] - b[0]) < 1e-12);
        BOOST_TEST(std::abs(a[1] - b[1]) < 1e-12);
        BOOST_TEST(std::abs(cs.spectral_radius - spectral_radius(Z)) < 1e-12);
      }
    }
  }
}

// The one channel map over two number types (analysis/linear/channel_map.hpp): every double
// coefficient lies within its rounding of its ball (the ball holds the exact value; the
// double's dozen roundings move it by some 1e-16 relative, measured 3.0e-16; the check
// allows 2e-15, and a wrong term changes a coefficient by far more), the double sums
// equal the ball sums' upper bounds to 3e-14 relative (up to 1106 terms, each rounded to
// 1e-16; measured 5.7e-15), and both designs' maps have the radius of the (e, e_dot) closed
// loops of admissibility.hpp, derived apart (1e-12, as above).
BOOST_AUTO_TEST_CASE(one_map_over_double_and_balls) {
  const Gains G = Gains::paper86();
  for (DesignModel dm : {DesignModel::euler, DesignModel::zoh}) {
    for (double t_s : {0.001, 0.01}) {
      for (int c = 0; c < 4; ++c) {
        const double L = G.lambda[c], k1 = G.k1[c], k2 = G.k2[c];
        const auto md = channel::map<double>(L, k1, k2, t_s, false, dm);
        const auto mb = channel::map<Ball>(L, k1, k2, t_s, false, dm);
        const std::array<std::pair<double, const Ball*>, 8> pairs = {{{md.a11, &mb.a11}, {md.a12, &mb.a12},
            {md.a21, &mb.a21}, {md.a22, &mb.a22}, {md.gn1, &mb.gn1}, {md.gn2, &mb.gn2}, {md.jS, &mb.jS}, {md.je, &mb.je}}};
        for (const auto& [v, b] : pairs) {
          const double slack = 2e-15 * std::max(std::abs(v), 1e-300);
          BOOST_TEST(v >= b->lower() - slack);
          BOOST_TEST(v <= b->upper() + slack);
        }
        const CertifyOptions o;
        const channel::Sums sd = channel::sums(md, L, t_s, o.max_terms, o.tail_tolerance);
        const ChannelSums sb = channel_sums(L, k1, k2, t_s, false, o, dm);
        BOOST_TEST_REQUIRE(sd.converged);
        BOOST_TEST_REQUIRE(sb.converged);
        BOOST_TEST(std::abs(sd.terms - sb.terms) <= 1);
        for (int l = 0; l < 4; ++l) {
          for (int i = 0; i < 5; ++i) BOOST_TEST(sd.coef[l][i] == sb.coef[l][i], boost::test_tools::tolerance(3e-14));
        }
        const Eigen::Matrix2d Z = zoh_closed_loop(k1, k2, L, t_s, dm);
        const auto a = eig_moduli(md.a11, md.a12, md.a21, md.a22);
        const auto b = eig_moduli(Z(0, 0), Z(0, 1), Z(1, 0), Z(1, 1));
        BOOST_TEST(std::abs(a[0] - b[0]) < 1e-12);
        BOOST_TEST(std::abs(a[1] - b[1]) < 1e-12);
      }
    }
  }
}

// The support function of the disturbance is attained: the bang-bang signal
// delta(s) = d sgn(m1 + (lambda m1 + m2) s) over sample k*-1-j, propagated through A by
// direct iteration (not through the sums), reaches the disturbance part of the band.
BOOST_AUTO_TEST_CASE(disturbance_part_is_attained_by_bang_bang) {
  const Gains G = Gains::paper86();
  for (double t_s : {0.001, 0.0125}) {
    const int c = kChPsi;
    const double L = G.lambda[c], d = 0.06;
    const ChannelSums cs = channel_sums(L, G.k1[c], G.k2[c], t_s, false, CertifyOptions{});
    const double bound = channel_bound(cs, {d, 0, 0, 0, 0})[0];
    // Rows e_S A^j in floating point, then the optimal (D, E) of each sample.
    const int M = static_cast<int>(cs.terms);
    std::vector<std::array<double, 2>> rows(M);
    std::array<double, 2> m = {1.0, 0.0};
    for (int j = 0; j < M; ++j) {
      rows[j] = m;
      m = {m[0] * cs.A[0] + m[1] * cs.A[2], m[0] * cs.A[1] + m[1] * cs.A[3]};
    }
    // x(k*) = sum_j A^j w_{k*-1-j}: iterate x <- A x + w from the oldest sample.
    std::array<double, 2> x = {0.0, 0.0};
    for (int j = M - 1; j >= 0; --j) {
      const double p = rows[j][0], r = L * rows[j][0] + rows[j][1];
      // delta = d sgn(p + r s) on [0, t_s]; D = int (1 + L s) delta, E = int s delta.
      const double s0 = r != 0.0 ? std::clamp(-p / r, 0.0, t_s) : t_s;
      auto piece = [&](double a, double b, double sg) {
        return std::array<double, 2>{sg * d * ((b - a) + L * (b * b - a * a) / 2), sg * d * (b * b - a * a) / 2};
      };
      const double sg0 = (p + r * s0 / 2) >= 0 ? 1.0 : -1.0;  // sign on [0, s0)
      const double sg1 = (p + r * (s0 + t_s) / 2) >= 0 ? 1.0 : -1.0;
      const auto w0 = piece(0.0, s0, sg0), w1 = piece(s0, t_s, sg1);
      const std::array<double, 2> w = {w0[0] + w1[0], w0[1] + w1[1]};
      x = {cs.A[0] * x[0] + cs.A[1] * x[1] + w[0], cs.A[2] * x[0] + cs.A[3] * x[1] + w[1]};
    }
    BOOST_TEST(x[0] <= bound);                  // the bound is an upper bound ...
    BOOST_TEST(x[0] >= bound * (1.0 - 1e-9));   // ... and attained (tail below 1e-12)
  }
}

// On the hybrid plant the law's rounding enters as a held disturbance eps: the flown loop's
// band exceeds the exact law's by at least the disturbance sums' share of eps
// (disturbance_part eps / d, the sums being linear in d), and eps is of the rounding's size.
BOOST_AUTO_TEST_CASE(the_laws_rounding_is_a_held_disturbance_of_the_flown_band) {
  Scenario s = paper("paper86", 0.001);
  s.sim.T = 5.0;
  const Certificate cert = certify(s, {0, 1, 2, 3});
  for (const ChannelCertificate& cc : cert.channels) {
    BOOST_TEST_CONTEXT(kChannelNames[cc.channel]) {
      BOOST_REQUIRE(cc.band && cc.exact_band);
      const double d = s.disturbance.ch[cc.channel].bound();
      BOOST_TEST(cc.rounding_eps > 0.0);
      BOOST_TEST(cc.rounding_eps <= 1e-6 * d);
      // Both bands are rounded up to doubles: the difference is known to 2 ulps of the band.
      const double ulp = std::nextafter(*cc.band, 1.0) - *cc.band;
      BOOST_TEST(*cc.band - *cc.exact_band >= cc.disturbance_part * cc.rounding_eps / d * (1.0 - 1e-6) - 2.0 * ulp);
      BOOST_TEST(*cc.exact_band <= *cc.band);
    }
  }
}

// The one-step relation on the flown loop (CVODE, table disturbance constant per sample):
// for psi (w_psi = 0, psi_d = 0) mu = q_ref = Da = 0, so
//   S(k+1) = a11 S + a12 e + (1 + L t_s / 2) n(S) + (t_s + L t_s^2 / 2) delta_k,
//   e(k+1) = a21 S + a22 e + (t_s / 2) n(S) + (t_s^2 / 2) delta_k
// exactly; the residual is CVODE's error: its tolerance 1e-12 on psi and psi_dot, amplified
// by S = lambda e + e_dot (lambda = 95) and summed over a few steps per sample, about 2e-10
// (measured 1.6e-10): bound 5e-10. A missing or wrong entry of A (a12 e is about 4e-7
// here) is caught.
BOOST_AUTO_TEST_CASE(one_step_map_is_exact_on_the_true_plant) {
  Scenario s = paper("paper84", 0.001);
  s.sim.T = 0.6;
  const std::vector<std::array<double, 4>> rows = uniform_rows(600, 7);
  const Trajectory tr = simulate(with_table(s, rows));
  BOOST_REQUIRE(tr.status == RunStatus::ok);
  const Gains& G = s.controller.gains;
  const int c = kChPsi;
  const double L = G.lambda[c], t_s = s.sim.t_s;
  const ChannelSums cs = channel_sums(L, G.k1[c], G.k2[c], t_s, false, CertifyOptions{});
  double worst_S = 0, worst_e = 0;
  for (std::size_t k = 0; k + 1 < tr.samples.size(); ++k) {
    const double S = tr.samples[k].ctrl.S[c], e = tr.samples[k].X[kPsi];
    const std::array<double, 2> next = linear_step(cs, L, G.k2[c], t_s, S, e, rows[k][c]);
    worst_S = std::max(worst_S, std::abs(tr.samples[k + 1].ctrl.S[c] - next[0]));
    worst_e = std::max(worst_e, std::abs(tr.samples[k + 1].X[kPsi] - next[1]));
  }
  BOOST_TEST(worst_S < 5e-10);
  BOOST_TEST(worst_e < 5e-12);  // e is psi itself: CVODE's absolute tolerance
}

// The same relation for z and theta, where mu and Da act: the residual stays within the
// certificate's bounds of mu and of Da's part, (t_s^2/2 + L t_s^3/6) J (plus CVODE's 5e-10,
// as above). On z the hold term of the mission's climb (0 -> 10 m over the first 10 s) acts
// in these 3 s, so the residual must reach a fair share of the bound; theta's mu comes from
// the x move, which starts at 13 s: there only the upper bound is tested.
BOOST_AUTO_TEST_CASE(one_step_residual_within_the_certified_inputs) {
  Scenario s = paper("paper86", 0.001);
  const Certificate cert = certify(s, {kChZ, kChTheta});
  s.sim.T = 3.0;
  const std::vector<std::array<double, 4>> rows = uniform_rows(3000, 11);
  const Trajectory tr = simulate(with_table(s, rows));
  BOOST_REQUIRE(tr.status == RunStatus::ok);
  const Gains& G = s.controller.gains;
  const double t_s = s.sim.t_s;
  for (const ChannelCertificate& cc : cert.channels) {
    const int c = cc.channel;
    BOOST_REQUIRE(cc.band.has_value());
    const double L = G.lambda[c];
    const ChannelSums cs = channel_sums(L, G.k1[c], G.k2[c], t_s, false, CertifyOptions{});
    const double allowed = cc.inputs[3] + (t_s * t_s / 2 + L * t_s * t_s * t_s / 6) * cc.inputs[1] + 5e-10;
    double worst = 0;
    for (std::size_t k = 0; k + 1 < tr.samples.size(); ++k) {
      const Sample& a = tr.samples[k];
      const double e = c == kChZ ? a.X[kZ] - a.ref[2].pos : a.X[kTheta] - a.ctrl.att_d[1];
      const double S1 = linear_step(cs, L, G.k2[c], t_s, a.ctrl.S[c], e, rows[k][c])[0];
      worst = std::max(worst, std::abs(tr.samples[k + 1].ctrl.S[c] - S1));
    }
    BOOST_TEST_CONTEXT(kChannelNames[c]) {
      BOOST_TEST(worst <= allowed);
      if (c == kChZ) BOOST_TEST(worst > 0.5 * allowed);  // mu is not vacuous: the hold term
    }
  }
}

// The flight that broke the old outer-loop premise, kept within the proof now. With (86), the
// outer loop x -> theta_d -> theta is about an oscillator of sqrt(g lambda_x1) rad/s with a
// damping ratio near 1e-4 (errata E27); the thrust cancels delta_z, so delta_z reaches the
// horizontal acceleration as phi delta_z, theta delta_z: a parametric drive, resonant at twice
// the natural frequency. delta_z = d_z sin(2 sqrt(g lambda_x1) t), within |delta_z| <= d_z,
// drives the outer loop's outputs past the nominal flight's within the paper's 50 s (the
// premise allowed 1.1 x: the flight reaches OUTER x, below). Every certified bound holds on it
// at every sample (S, e, the torques, the outer loop's enclosure, the attitude), to
// RK4's error (1e-9 of the bounds' scale, far inside the margins seen).
BOOST_AUTO_TEST_CASE(the_premise_breaking_flight_stays_within_the_proof) {
#ifndef VTOLVERIFY_SANITIZED  // a 50-s flight: the Release pass flies it, not the sanitizers'
  const Scenario base = paper("paper86", 0.001);
  const Certificate cert = certify(base, {0, 1, 2, 3});
  BOOST_REQUIRE(cert.T_cert == base.sim.T);
  Scenario s = base;
  s.sim.integrator = IntegratorKind::rk4;
  const Gains& g = s.controller.gains;
  s.disturbance.ch[kChZ].kind = DistKind::sine;
  s.disturbance.ch[kChZ].omega = 2.0 * std::sqrt(s.plant.g * g.lambda_x1);
  BOOST_REQUIRE(s.disturbance.bounds()[kChZ] <= base.disturbance.bounds()[kChZ]);  // admissible
  const Trajectory tr = simulate(s);
  BOOST_REQUIRE(tr.status == RunStatus::ok);
  const OuterEnvelope m = measure_outer_envelope(tr, s);
  const double over_nominal = outer_ratio(m, cert.nominal_outer), within = outer_ratio(m, cert.outer);
  BOOST_TEST_MESSAGE("outer loop: " << over_nominal << " x the nominal flight, " << within << " of the enclosure");
  BOOST_TEST(over_nominal > 1.0);  // the drive pumps the outer loop beyond the nominal flight
  BOOST_TEST(within <= 1.0);
  for (const ChannelCertificate& cc : cert.channels) {
    BOOST_REQUIRE(cc.band.has_value());
    double S = 0, tau = 0;
    const int u = cc.channel == kChZ ? kUt : kTauPhi + cc.channel - kChPhi;
    for (const Sample& smp : tr.samples) {
      S = std::max(S, std::abs(smp.ctrl.S[cc.channel]));
      tau = std::max(tau, std::abs(smp.ctrl.u_applied[u]));
    }
    BOOST_TEST(S <= *cc.band, kChannelNames[cc.channel]);
    BOOST_TEST(tau <= *cc.torque_bound, kChannelNames[cc.channel]);
  }
  for (const Sample& smp : tr.samples) {
    BOOST_TEST_REQUIRE(std::abs(smp.X[kPhi]) <= cert.max_angle[0]);
    BOOST_TEST_REQUIRE(std::abs(smp.X[kTheta]) <= cert.max_angle[1]);
  }
#endif
}

// Flights never leave the certified bounds: random, worst, constant and the paper's
// disturbances and random bang-bang tables on every channel at once, gains (86) at 1 and
// 5 ms, (84) at 1 ms, 2 s each on ARKODE (its error, below 1e-9 of S here, is far inside the
// margins seen); the outer loop of every flight within the certified enclosure.
BOOST_AUTO_TEST_CASE(flights_stay_inside_the_certified_band) {
  int flights = 0;
  double worst_ratio = 0.0;
  for (auto [g, t_s] : {std::pair{"paper86", 0.001}, std::pair{"paper86", 0.005}, std::pair{"paper84", 0.001}}) {
    Scenario base = paper(g, t_s);
    base.sim.T = 2.0;  // certified over the flights' 2 s: the bounds of a shorter horizon are the tighter test
    const Certificate cert = certify(base, {0, 1, 2, 3});
    for (const ChannelCertificate& cc : cert.channels) {
      BOOST_REQUIRE(cc.band.has_value());
      BOOST_TEST(cc.until >= 2.0);  // the flights below end within the proof's horizon
    }
    for (int kind = 0; kind < 5; ++kind) {
      for (std::uint64_t seed = 0; seed < 20; ++seed) {
        Scenario s = base;
        s.sim.T = 2.0;
        s.sim.integrator = IntegratorKind::arkode;
        s.seed = seed;
        const DistKind kinds[4] = {DistKind::random, DistKind::worst, DistKind::constant, DistKind::sine};
        if (kind < 4) {
          for (int c = 0; c < 4; ++c) {
            s.disturbance.ch[c].kind = kinds[kind];
            s.disturbance.ch[c].omega = kind == 0 ? 50.0 : 1.0;
            if (kind == 2 && seed % 2) s.disturbance.ch[c].amplitude = -s.disturbance.ch[c].amplitude;
          }
        } else {
          std::mt19937_64 rng(seed);
          std::vector<std::array<double, 4>> rows(static_cast<std::size_t>(s.sim.T / t_s));
          for (auto& r : rows) {
            for (int c = 0; c < 4; ++c) r[c] = (rng() % 2 ? 1.0 : -1.0) * base.disturbance.ch[c].bound();
          }
          s = with_table(s, rows);
        }
        const Trajectory tr = simulate(s);
        BOOST_REQUIRE(tr.status == RunStatus::ok);
        BOOST_TEST(outer_ratio(measure_outer_envelope(tr, s), cert.outer) <= 1.0);
        for (const Sample& smp : tr.samples) {
          for (const ChannelCertificate& cc : cert.channels) {
            worst_ratio = std::max(worst_ratio, std::abs(smp.ctrl.S[cc.channel]) / *cc.band);
          }
        }
        ++flights;
      }
    }
  }
  BOOST_TEST_MESSAGE(flights << " flights, largest max|S| / b_cert = " << worst_ratio);
  BOOST_TEST(worst_ratio <= 1.0);
  BOOST_TEST(worst_ratio > 0.3);  // the flights reach the band's scale: the check has teeth
}

// Undecided, with the reason, where the proof does not apply.
BOOST_AUTO_TEST_CASE(undecided_with_reasons) {
  {
    const Certificate c = certify(paper("paper84", 0.005), {kChPhi, kChTheta, kChZ});
    BOOST_TEST(c.channels[0].status == "undecided");
    BOOST_TEST(c.channels[0].reason.find("spectral radius is 1.03") != std::string::npos);
    BOOST_TEST(c.channels[2].reason.find("needs") != std::string::npos);  // z reads phi's envelope
  }
  {
    Scenario s = paper("paper86", 0.001);
    s.sim.T = 1.0;
    s.timing.delay = 0.2;
    const Certificate c = certify(s, {kChPsi});
    BOOST_TEST(c.channels[0].status == "undecided");
    BOOST_TEST(c.channels[0].reason.find("timing effects") != std::string::npos);
  }
  {
    // tau_max at 0.3 N m: the worst disturbance on phi needs about 0.7 N m (I_x (|v| + ...)).
    Scenario s = paper("paper86", 0.001);
    s.sim.T = 1.0;
    s.controller.saturation.tau_max = 0.3;
    const Certificate c = certify(s, {kChPhi, kChPsi});
    BOOST_TEST(c.channels[0].status == "undecided");
    BOOST_TEST(c.channels[0].reason.find("torque of phi may saturate") != std::string::npos, c.channels[0].reason);
    BOOST_TEST(c.channels[1].band.has_value());  // psi (I_z tiny) is unaffected
  }
  {
    Scenario s = paper("paper86", 0.001);
    s.sim.T = 1.0;
    s.initial_state[kPsi] = 0.01;
    const Certificate c = certify(s, {kChPsi});
    BOOST_TEST(c.channels[0].reason.find("initial state") != std::string::npos);
  }
}

// The mission's z acceleration bound: at least every sampled |z_d_ddot|, within 1e-12 of
// the largest on a fine grid (the maximum is interior: the grid misses it by O(h^2)).
BOOST_AUTO_TEST_CASE(mission_acceleration_bound) {
  const Mission m = Mission::paper();
  const double A = mission_acc_bound(m.axes[2]);
  double seen = 0;
  for (int i = 0; i <= 500000; ++i) seen = std::max(seen, std::abs(m.axes[2].at(50.0 * i / 500000).acc));
  BOOST_TEST(seen <= A);
  BOOST_TEST(seen >= A * (1 - 1e-9));
  BOOST_TEST(std::abs(A - 10.0 / std::sqrt(3.0) * 10.0 / 100.0) < 1e-12);  // by hand, the 0 -> 10 m segment
}

// The outer loop's outputs measured on a flight, against a hand computation from the logged
// samples: theta_d(k+1) against the design model's prediction from X(k) and the applied
// thrust, (19), (20) then (26), and the backward-difference rate's change. 20 s: the x move
// starts at 13 s. Same operations in another order: 1e-9 relative.
BOOST_AUTO_TEST_CASE(outer_envelope_by_hand) {
  Scenario s = paper("paper86", 0.001);
  s.sim.T = 20.0;
  const Trajectory tr = simulate(s);
  BOOST_REQUIRE(tr.status == RunStatus::ok);
  const OuterEnvelope m = measure_outer_envelope(tr, s);
  const Gains& G = s.controller.gains;
  const double t_s = s.sim.t_s, mass = s.plant.m;
  double p = 0, d2 = 0, r = 0;
  for (std::size_t k = 0; k + 1 < tr.samples.size(); ++k) {
    const Sample& a = tr.samples[k];
    const Sample& b = tr.samples[k + 1];
    const StateVec& X = a.X;
    const double ax = (std::cos(X[kPhi]) * std::sin(X[kTheta]) * std::cos(X[kPsi]) + std::sin(X[kPhi]) * std::sin(X[kPsi])) *
                      a.ctrl.u_applied[kUt] / mass;
    const double x1 = X[kX] + t_s * X[kXDot], xd1 = X[kXDot] + t_s * ax;
    const double pred = -G.lambda_x1 * (x1 - b.ref[0].pos) - G.lambda_x2 * (xd1 - b.ref[0].vel);
    p = std::max(p, std::abs(b.ctrl.att_d[1] - pred));
    d2 = std::max(d2, std::abs(b.ctrl.att_d_dot[1] - a.ctrl.att_d_dot[1]) / t_s);
    r = std::max(r, std::abs(a.ctrl.att_d[1]));
  }
  BOOST_TEST(p > 1e-10);  // the x move makes it act
  BOOST_TEST(std::abs(m.p[1] - p) <= 1e-9 * p);
  BOOST_TEST(std::abs(m.d2[1] - d2) <= 1e-9 * d2);
  BOOST_TEST(m.r[1] >= r);
  BOOST_TEST(m.r[1] <= r * (1 + 1e-12) + 1e-300);
}

// The outer enclosure's sums against a second method: the convolution written out in double,
// sum_{i<k} U(i) h(m_{k-1-i}) + U(k) h_local for every step k, with m_j from Eigen's powers
// of A (built here from the header's formula, not from the code) and h in closed form; the
// reference held still (no segment) so that the nominal part is 0. Three phases of input
// bounds 1, 2 and 3; x axis of (86) at 5 ms. The two differ by rounding only: 1e-9 relative
// (600 steps of double sums and powers, about 1e-13 measured).
BOOST_AUTO_TEST_CASE(outer_enclosure_sums_by_a_second_method) {
  Scenario s = paper("paper86", 0.005);
  s.mission.axes[0].segments.clear();
  const long N = 600;
  outer::AxisEnclosure enc(s, 0, N, 3);
  const double t = s.sim.t_s, g = s.plant.g, l1 = s.controller.gains.lambda_x1, l2 = s.controller.gains.lambda_x2;
  Eigen::Matrix2d A, I = Eigen::Matrix2d::Identity();
  A << 1 - g * l1 * t * t / 2, t - g * l2 * t * t / 2, -g * l1 * t, 1 - g * l2 * t;  // (t^2/2, t) g L, L = -(l1, l2)
  const Eigen::RowVector2d L(-l1, -l2);
  auto h = [t](const Eigen::RowVector2d& m) {  // int_0^t |m0 s + m1| ds
    const double a = m(1), b = m(1) + m(0) * t;
    if (a * b >= 0) return std::abs(a + b) * t / 2;
    return (a * a + b * b) / (2 * std::abs(m(0)));
  };
  // r: a = L; D2: a = L (A - 2I) / t^2, b = L / t^2, c_w = L / t^2 (outer_enclosure.hpp).
  const Eigen::RowVector2d aR = L, aD = L * (A - 2 * I) / (t * t), bD = L / (t * t);
  const double U[3] = {1.0, 2.0, 3.0};
  for (int p = 0; p < 3; ++p) {
    const std::array<double, outer::kQuantityCount> b = enc.bounds(p, U[p]);
    double want_r = 0, want_d2 = 0;
    for (long k = enc.start(p); k < enc.start(p + 1); ++k) {
      double r = 0, d2 = U[p] * h(bD);  // D2's own step: c_w = L / t^2
      Eigen::RowVector2d mR = aR, mD = aD;
      for (long j = 0; j < k; ++j) {  // the input of step k - 1 - j
        const long i = k - 1 - j;
        const double Ui = U[i < enc.start(1) ? 0 : i < enc.start(2) ? 1 : 2];
        r += Ui * h(mR);
        d2 += Ui * h(mD);
        mR = mR * A;
        mD = j == 0 ? Eigen::RowVector2d(aD * A + bD) : Eigen::RowVector2d(mD * A);
      }
      want_r = std::max(want_r, r);
      want_d2 = std::max(want_d2, d2);
    }
    BOOST_TEST_CONTEXT("phase " << p) {
      BOOST_TEST(b[outer::kR] >= want_r * (1 - 1e-9));
      BOOST_TEST(b[outer::kR] <= want_r * (1 + 1e-9));
      BOOST_TEST(b[outer::kD2] >= want_d2 * (1 - 1e-9));
      BOOST_TEST(b[outer::kD2] <= want_d2 * (1 + 1e-9));
    }
    enc.fix(p, U[p]);
  }
}

// The enclosure's tail (for all time, outer_enclosure.hpp "FOR ALL TIME") against a second
// method: the prefix sums Hd(n) of h(m_j) from Eigen's powers of A in double, the convolution
// of each step k >= N written as sum_r U_r (Hd(k - a_r) - Hd(k - b_r)) + U_inf Hd(k - N) +
// U_inf h_local, and the reference's response xi_nom from the plain recursion; every step from
// N to N + 40 M (M the tail's period, found here as the code does, far past K0) is evaluated,
// and the tail bound must hold them all (soundness over 40 periods) and meet their maximum: with
// U_inf above the phases' U the supremum is approached as k grows, so the far bound (the
// geometric series, the phases' decayed share, the held reference's response) decides it;
// with no inputs the reference's response alone, an x move that ends after N + 4 M (K0 is
// then 4 M past where it ends); with inputs in the tail only, the whole sum H_inf alone
// (the phases' decayed share, a looser majorant, would hide its geometric series). The loop decays slowly enough (zeta = 0.7, omega = 1 rad/s:
// lambda_x1 = 0.10194, lambda_x2 = 0.14271; M = 1024, q = 0.057, rho^(4M) = 5.8e-7) that what
// lies beyond the explicit steps shows: the far bound is measured 1.9e-7 relative above the
// supremum (4.9e-9 with inputs in the tail only: the geometric series' majorant), and the
// explicit steps alone, or the sum without its geometric series, fall short of it by 2e-9 to
// 6e-7. Bounded at 1e-6 above, 1e-12 below (the doubles' rounding of 4e4-step sums: measured
// within 3e-15). The x axis at 5 ms, three phases of U = 1, 2, 3 over N = 600 steps.
BOOST_AUTO_TEST_CASE(outer_enclosure_tail_by_a_second_method) {
  struct Case { bool held; double phases, tail; };  // the scale of the phases' U and of U_inf
  for (const Case cs : {Case{true, 1, 1}, Case{true, 0, 1}, Case{false, 1, 1}, Case{false, 0, 0}}) {
    const bool held = cs.held;
    BOOST_TEST_CONTEXT((held ? "reference held" : "an x move to 60 s, past N + 4 M") << ", U x " << cs.phases
                       << ", U_inf x " << cs.tail) {
      Scenario s = paper("paper86", 0.005);
      s.controller.gains.lambda_x1 = 0.10194;
      s.controller.gains.lambda_x2 = 0.14271;
      if (held) s.mission.axes[0].segments.clear();
      else s.mission.axes[0].segments = {{13.0, 60.0, 5.0}};  // ends at step 12000, past N + 4 M = 8792
      const long N = 600;
      outer::AxisEnclosure enc(s, 0, N, 3, {0.0, 0.0}, true);
      BOOST_REQUIRE(enc.has_tail());
      const double t = s.sim.t_s, g = s.plant.g, l1 = s.controller.gains.lambda_x1, l2 = s.controller.gains.lambda_x2;
      Eigen::Matrix2d A, I = Eigen::Matrix2d::Identity();
      A << 1 - g * l1 * t * t / 2, t - g * l2 * t * t / 2, -g * l1 * t, 1 - g * l2 * t;
      long M = 1;  // the least power of two with ||A^M||_inf <= 1/16
      for (Eigen::Matrix2d P = A; P.cwiseAbs().rowwise().sum().maxCoeff() > 1.0 / 16; P = P * P) M *= 2;
      const Eigen::RowVector2d L(-l1, -l2);
      auto h = [t](const Eigen::RowVector2d& m) {  // int_0^t |m0 s + m1| ds
        const double a = m(1), b = m(1) + m(0) * t;
        if (a * b >= 0) return std::abs(a + b) * t / 2;
        return (a * a + b * b) / (2 * std::abs(m(0)));
      };
      const long K = N + 40 * M;
      struct Q { int id; Eigen::RowVector2d a, b, cref; double local; };
      const Eigen::RowVector2d zero(0, 0), aD = L * (A - 2 * I) / (t * t), bD = L / (t * t);
      const std::array<Q, 2> qs{Q{outer::kR, L, zero, zero, 0.0}, Q{outer::kD2, aD, bD, bD, h(bD)}};
      // The reference's response in double (the nominal part).
      std::vector<Eigen::Vector2d> xi(static_cast<std::size_t>(K + 1), Eigen::Vector2d::Zero());
      std::vector<Eigen::Vector2d> delta(static_cast<std::size_t>(K + 1));
      for (long k = 0; k <= K; ++k) {
        const AxisSample r0 = s.mission.axes[0].at(static_cast<double>(k) * t), r1 = s.mission.axes[0].at(static_cast<double>(k + 1) * t);
        delta[k] = Eigen::Vector2d(r1.pos - r0.pos - t * r0.vel, r1.vel - r0.vel);
        if (k < K) xi[k + 1] = A * xi[k] - delta[k];
      }
      const double f = cs.phases;  // no inputs: the reference's response alone
      const double U[3] = {f, 2 * f, 3 * f}, U_inf = 10 * cs.tail;  // U_inf above the others: the sup is approached as k grows
      for (int p = 0; p < 3; ++p) {
        enc.bounds(p, U[p]);
        enc.fix(p, U[p]);
      }
      const std::array<double, outer::kQuantityCount> b = enc.bounds(3, U_inf);
      for (const Q& q : qs) {
        std::vector<double> Hd(static_cast<std::size_t>(K + 1), 0.0);
        Eigen::RowVector2d m = q.a;
        for (long j = 0; j < K; ++j) {
          Hd[j + 1] = Hd[j] + h(m);
          m = j == 0 ? Eigen::RowVector2d(q.a * A + q.b) : Eigen::RowVector2d(m * A);
        }
        double want = 0;
        for (long k = N; k < K; ++k) {
          double v = std::abs(q.a.dot(xi[k]) + q.b.dot(xi[k - 1]) - q.cref.dot(delta[k]));
          for (int r = 0; r < 3; ++r) v += U[r] * (Hd[k - enc.start(r)] - Hd[k - enc.start(r + 1)]);
          v += U_inf * (Hd[k - N] + q.local);
          want = std::max(want, v);
        }
        BOOST_TEST_CONTEXT("quantity " << q.id) {
          BOOST_TEST(b[q.id] >= want * (1 - 1e-12));
          BOOST_TEST(b[q.id] <= want * (1 + 1e-6));
        }
      }
    }
  }
}

// For all time (certificate.hpp, "FOR ALL TIME"): a loop whose outer gains are damped (zeta
// = 1, the gentlest pair meeting a radius of 0.998 per sample at 10 ms, as `tune` chooses it)
// is certified past its 50 s horizon, and flights of 200 s under the adversarial `worst`
// disturbance and the scenario's sinusoids, three times the horizon, stay inside every bound
// after the mission too (interval containment of point values; the flights reach 0.3 of the
// S bands after 60 s, so the check has teeth). The paper's (86), nearly undamped, gets no tail,
// with the reason; with the clock horizon at 0 the tail is not tried, and the bands proven for
// all time contain the horizon's (a hull).
BOOST_AUTO_TEST_CASE(a_damped_loop_is_certified_for_all_time, *boost::unit_test::label("end_to_end")) {
  Scenario s = paper("paper86", 0.01);
  s.controller.design_model = DesignModel::zoh;
  Gains& G = s.controller.gains;
  G.lambda_x1 = G.lambda_y1 = 0.004086, G.lambda_x2 = G.lambda_y2 = 0.04082;
  G.lambda = {25, 50, 45, 47.5};  // z, phi, theta, psi
  G.k1 = {0.009876, 0.7968, 0.8068, 0.02704};
  G.k2 = {0.9876, 2.302, 3.308, 2.704};
  const Certificate cert = certify(s, {0, 1, 2, 3});
  BOOST_TEST_REQUIRE(cert.T_all == CertifyOptions{}.clock_horizon, cert.all_time);
  for (const ChannelCertificate& cc : cert.channels) {
    BOOST_TEST_REQUIRE(cc.status == "certified", cc.reason);
    if (cc.reads_outer_loop) BOOST_TEST(cc.until == cert.T_all);
    BOOST_TEST(cc.all_time);
  }
  CertifyOptions no_tail;
  no_tail.clock_horizon = 0.0;
  const Certificate horizon_only = certify(s, {0, 1, 2, 3}, no_tail);
  BOOST_TEST(horizon_only.T_all == 0.0);
  BOOST_TEST(horizon_only.all_time.find("not asked for") != std::string::npos, horizon_only.all_time);
  for (int c = 0; c < 4; ++c) {
    BOOST_TEST(*cert.channels[c].band >= *horizon_only.channels[c].band);
    BOOST_TEST(horizon_only.channels[c].all_time == !horizon_only.channels[c].reads_outer_loop);  // psi only
  }
  for (const DistKind kind : {DistKind::worst, DistKind::sine}) {
    Scenario f = s;
    f.sim.T = 200.0;
    if (kind == DistKind::worst) {
      for (int c = 0; c < 4; ++c) f.disturbance.ch[c].kind = DistKind::worst, f.disturbance.ch[c].amplitude = cert.channels[c].inputs[0];
    }
    const Trajectory tr = simulate(f);
    BOOST_TEST_REQUIRE((tr.status == RunStatus::ok));
    const FlightRatio r = flight_ratio(cert, tr, f);
    BOOST_TEST(!r.leaves(), r.bound << " at " << r.t << " s: " << r.ratio);
    double late = 0;  // the largest |S| / band after 60 s, over the channels reading the outer loop
    for (const Sample& m : tr.samples) {
      for (int c = 0; m.t > 60.0 && c < 3; ++c) late = std::max(late, std::abs(m.ctrl.S[c]) / *cert.channels[c].band);
    }
    BOOST_TEST_MESSAGE("all time: " << r.bound << " ratio " << r.ratio << ", |S| / band after 60 s " << late);
    BOOST_TEST(late > 0.3);
  }
  Scenario paper86 = paper("paper86", 0.005);
  paper86.sim.T = 5.0;
  const Certificate undamped = certify(paper86, {kChPhi});
  BOOST_TEST(undamped.T_all == 0.0);
  BOOST_TEST(undamped.all_time.find("decays too slowly") != std::string::npos, undamped.all_time);
}

// The nominal flight's outer loop inside the enclosure, quantity by quantity: interval
// containment of point values (the enclosure is the reference's exact response plus the sums;
// the flight is one member of the set it bounds), at (86), 1 ms, over the paper's 50 s.
BOOST_AUTO_TEST_CASE(the_nominal_flight_inside_the_outer_enclosure) {
  Scenario s = paper("paper86", 0.001);
#ifdef VTOLVERIFY_SANITIZED
  s.sim.T = 15.0;  // past the x move's start (13 s); the Release pass runs the whole 50 s
#endif
  const Certificate cert = certify(s, {0, 1, 2, 3});
  BOOST_REQUIRE(cert.T_cert == s.sim.T);
  BOOST_TEST(outer_ratio(cert.nominal_outer, cert.outer) <= 1.0);
  BOOST_TEST(outer_ratio(cert.nominal_outer, cert.outer) > 0.1);  // the enclosure is not vacuous
}

// A start off the reference: with an initial box the certificate covers the reaching phase.
// (86) at 1 ms over 5 s, theta within +-5e-6 rad: S_theta(0) = lambda_theta theta(0) = 2.25e-4
// rad/s, above the band certified for a start on the reference, so a flight from the box's
// corner leaves that band at its first sample and must stay in the box's. Both corners, the
// worst-case disturbance on theta, ARKODE (its error, below 1e-9 of S, far inside the margins).
// A zero box is the start on the reference, bit for bit.
BOOST_AUTO_TEST_CASE(an_initial_box_covers_the_reaching_phase) {
  Scenario s = paper("paper86", 0.001);
  s.sim.T = 5.0;
  const Certificate on = certify(s, {0, 1, 2, 3});
  CertifyOptions o;
  o.initial_box = InitialBox{};
  const Certificate zero = certify(s, {0, 1, 2, 3}, o);
  o.initial_box->theta = 5e-6;
  const Certificate box = certify(s, {0, 1, 2, 3}, o);
  for (int c = 0; c < 4; ++c) {
    BOOST_TEST_REQUIRE(box.channels[c].band.has_value(), box.channels[c].reason);
    BOOST_TEST(*zero.channels[c].band == *on.channels[c].band);
  }
  for (double sign : {1.0, -1.0}) {
    Scenario f = s;
    f.initial_state[kTheta] = sign * 5e-6;
    f.sim.integrator = IntegratorKind::arkode;
    f.disturbance.ch[kChTheta].kind = DistKind::worst;
    const Trajectory tr = simulate(f);
    BOOST_REQUIRE(tr.status == RunStatus::ok);
    double S = 0;
    for (const Sample& smp : tr.samples) S = std::max(S, std::abs(smp.ctrl.S[kChTheta]));
    BOOST_TEST(S > *on.channels[kChTheta].band);  // the box is needed: the start leaves the on-reference band
    BOOST_TEST(S <= *box.channels[kChTheta].band);
    BOOST_TEST(outer_ratio(measure_outer_envelope(tr, f), box.outer) <= 1.0);
  }
  Scenario outside = s;
  outside.initial_state[kTheta] = 1e-5;
  const Certificate out = certify(outside, {kChTheta}, o);
  BOOST_TEST(out.channels[0].reason.find("outside the initial box") != std::string::npos, out.channels[0].reason);
  InitialBox bad;
  bad.theta = 2.0;
  BOOST_CHECK_THROW(validate(bad), std::invalid_argument);  // reaches pi/2
  bad.theta = -1e-3;
  BOOST_CHECK_THROW(validate(bad), std::invalid_argument);
}

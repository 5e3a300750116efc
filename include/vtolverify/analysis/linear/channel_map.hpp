#pragma once
// One channel's sampled-data loop over one period t_s (s), written once over the number type
// V: `double` for the tuning's search and the figures, `Ball` (analysis/proofs/interval.hpp) for the
// certificate's outward-rounded proof. The derivation, the coordinates and the inputs are in
// certificate.hpp's header; this file is its one implementation.
//
// The state is x = (S, e) (units of S, units of e); one sample of the true plant under a
// zero-order hold maps it as x_{j+1} = A x_j + (the inputs' columns below) with
//   kappa = k1 (sgn) or k1 - t_s k2 (tanh, its linear part), u = lambda t_s, and, for the
//   design model (errata E28) with gamma = 1 / (1 + u / 2) on zoh and 1 on euler:
//   zoh:   A = [kappa, 0; t_s + t_s gamma (kappa - 1 - u) / 2, 1 - u + gamma u^2 / 2]
//   euler: A = [kappa + u (kappa - 1 - u) / 2, lambda^3 t_s^2 / 2; t_s (1 + kappa - u) / 2,
//              1 - u + u^2 / 2].
// admissibility.hpp's zoh_closed_loop is the same map in (e, e_dot), derived apart; the
// tests hold the two to the same spectral radius.
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <type_traits>

#include "vtolverify/model/controller.hpp"

namespace vtol::channel {

// An upper bound of v: v itself for double, the ball's rounded-up supremum for Ball.
template <class V>
double upper(const V& v) {
  if constexpr (std::is_same_v<V, double>) return v; else return v.upper();
}
// Whether v is proven > 0 (< 0): the comparison for double, the whole ball for Ball.
template <class V>
bool proven_positive(const V& v) {
  if constexpr (std::is_same_v<V, double>) return v > 0.0; else return v.positive();
}
template <class V>
bool proven_negative(const V& v) {
  if constexpr (std::is_same_v<V, double>) return v < 0.0; else return v.negative();
}

template <class V>
struct Map {
  V a11, a12, a21, a22;  // A, row-major
  V gn1, gn2;            // the column of the tanh remainder n = t_s k2 (S - tanh S)
  V jS, je;              // the column of the jerk: |Da(tau)| <= J tau over the sample
  // The directions l whose |l x| the certificate bounds: e_S, e_e,
  // l_v = (kappa - 1 - u, lambda^2 t_s) (t_s v less n and the feed-forward) and
  // l_edot = (1, -lambda) (e_dot = S - lambda e).
  std::array<std::array<V, 2>, 4> dir;
};

template <class V>
Map<V> map(double lambda, double k1, double k2, double t_s, bool sgn, DesignModel design) {
  const V L(lambda), T(t_s), two(2.0), one(1.0), zero{};
  const V kappa = sgn ? V(k1) : V(k1) - T * V(k2);
  const V u = L * T;
  const bool zoh = design == DesignModel::zoh;
  const V gamma = zoh ? one / (one + u / two) : one;
  Map<V> m{zoh ? kappa : kappa + u / two * (kappa - one - u),
           zoh ? zero : L * L * L * T * T / two,
           zoh ? T + T * gamma / two * (kappa - one - u) : T / two * (one + kappa - u),
           zoh ? one - u + gamma * u * u / two : one - u + u * u / two,
           zoh ? one : one + u / two,
           T * gamma / two,
           T * T / two + L * T * T * T / V(6.0),
           T * T * T / V(6.0),
           {{{one, zero}, {zero, one}, {kappa - one - u, L * L * T}, {one, -L}}}};
  return m;
}

// The spectral radius of [a11, a12; a21, a22] in closed form, max |tr / 2 +- sqrt(tr^2 / 4 - det)|
// (the larger modulus never cancels), in floating point: for display, the search and the
// admissibility conditions; the proof never rests on it.
inline double spectral_radius(double a11, double a12, double a21, double a22) {
  const double tr = a11 + a22, det = a11 * a22 - a12 * a21;
  const std::complex<double> disc = std::sqrt(std::complex<double>(tr * tr / 4.0 - det));
  return std::max(std::abs(tr / 2.0 + disc), std::abs(tr / 2.0 - disc));
}

// int_0^T |p + r s| ds, bounded above: exact where the sign of p + r s on [0, T] is proven,
// else the chord bound T (|p| + |p + r T|) / 2 (|p + r s| is convex in s, and the chord is
// exact when p or p + r T is 0, the only undecided case in double).
template <class V>
V abs_linear_integral(const V& p, const V& r, const V& T) {
  using std::abs;
  const V end = p + r * T, two(2.0);
  const bool same = (proven_positive(p) && proven_positive(end)) || (proven_negative(p) && proven_negative(end));
  const bool opposite = (proven_positive(p) && proven_negative(end)) || (proven_negative(p) && proven_positive(end));
  if (same) return abs(p * T + r * T * T / two);
  if (opposite) return (p * p + end * end) / (two * abs(r));
  return T * (abs(p) + abs(end)) / two;
}

// The unit-input sums over j < M of |l A^j b| for each direction l and input column b:
// delta (the disturbance, integrated over the sample), Da (J), n, mu (the reference's
// measurement error, on S) and q_ref (on e); M the first j with ||A^j||_inf <= tail_tolerance,
// and then tail[l] = ||l A^M||_1 and c = ||A^M||_inf, all as upper bounds.
struct Sums {
  std::array<std::array<double, 5>, 4> coef{};
  std::array<double, 4> tail{};
  double c = 0.0;
  long terms = 0;
  bool converged = false;
};

template <class V>
Sums sums(const Map<V>& a, double lambda, double t_s, long max_terms, double tail_tolerance) {
  using std::abs;
  const V L(lambda), T(t_s);
  std::array<std::array<V, 2>, 2> m = {{{V(1.0), V{}}, {V{}, V(1.0)}}};  // the rows of A^j
  std::array<std::array<V, 5>, 4> sum{};
  Sums s;
  for (long j = 0; j < max_terms; ++j) {
    for (int l = 0; l < 4; ++l) {
      const V m1 = a.dir[l][0] * m[0][0] + a.dir[l][1] * m[1][0];
      const V m2 = a.dir[l][0] * m[0][1] + a.dir[l][1] * m[1][1];
      sum[l][0] += abs_linear_integral(m1, L * m1 + m2, T);  // delta
      sum[l][1] += abs(m1) * a.jS + abs(m2) * a.je;           // Da
      sum[l][2] += abs(m1 * a.gn1 + m2 * a.gn2);              // n
      sum[l][3] += abs(m1);                                   // mu
      sum[l][4] += abs(m2);                                   // q_ref
    }
    for (int l = 0; l < 2; ++l) {
      const V n1 = m[l][0] * a.a11 + m[l][1] * a.a21;
      const V n2 = m[l][0] * a.a12 + m[l][1] * a.a22;
      m[l] = {n1, n2};
    }
    const double c = std::max(upper(abs(m[0][0]) + abs(m[0][1])), upper(abs(m[1][0]) + abs(m[1][1])));
    s.terms = j + 1;
    if (c <= tail_tolerance) {
      s.converged = true;
      s.c = c;
      for (int l = 0; l < 4; ++l) {
        s.tail[l] = upper(abs(a.dir[l][0] * m[0][0] + a.dir[l][1] * m[1][0]) +
                          abs(a.dir[l][0] * m[0][1] + a.dir[l][1] * m[1][1]));
      }
      break;
    }
  }
  for (int l = 0; l < 4; ++l) {
    for (int i = 0; i < 5; ++i) s.coef[l][i] = upper(sum[l][i]);
  }
  return s;
}

// The bounds of |l x| over every reachable state for the inputs' bounds
// w = (d, J, n, mu, q_ref): P_l = sum_i coef[l][i] w_i, X = max(P_e_S, P_e_e) / (1 - c),
// bound_l = P_l + tail[l] X (certificate.hpp's header). V = Ball rounds it up.
template <class V>
std::array<double, 4> bound(const Sums& s, const std::array<double, 5>& w) {
  const double inf = std::numeric_limits<double>::infinity();
  if (!s.converged) return {inf, inf, inf, inf};
  std::array<V, 4> P{};
  for (int l = 0; l < 4; ++l) {
    for (int i = 0; i < 5; ++i) P[l] += V(s.coef[l][i]) * V(w[i]);
  }
  using std::max;
  const V X = max(P[0], P[1]) / (V(1.0) - V(s.c));
  std::array<double, 4> b;
  for (int l = 0; l < 4; ++l) b[l] = upper(P[l] + V(s.tail[l]) * X);
  return b;
}

}  // namespace vtol::channel

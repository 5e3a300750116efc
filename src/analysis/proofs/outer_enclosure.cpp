#include "vtolverify/analysis/proofs/outer_enclosure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "vtolverify/analysis/linear/channel_map.hpp"
#include "vtolverify/analysis/proofs/interval.hpp"

namespace vtol::outer {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Round-to-nearest, then one step up: an upper bound of the exact result (header).
double add_up(double a, double b) { return std::nextafter(a + b, kInf); }
double sub_up(double a, double b) { return std::nextafter(a - b, kInf); }
double mul_up(double a, double b) { return std::nextafter(a * b, kInf); }  // a, b >= 0

struct Row {
  Ball x, y;
};
struct Mat {
  Ball a11, a12, a21, a22;
};
Row operator*(const Row& r, const Mat& A) { return {r.x * A.a11 + r.y * A.a21, r.x * A.a12 + r.y * A.a22}; }
Row operator+(const Row& a, const Row& b) { return {a.x + b.x, a.y + b.y}; }
Row operator*(const Ball& c, const Row& r) { return {c * r.x, c * r.y}; }
Ball dot(const Row& r, const Row& v) { return r.x * v.x + r.y * v.y; }

Mat operator*(const Mat& a, const Mat& b) {
  return {a.a11 * b.a11 + a.a12 * b.a21, a.a11 * b.a12 + a.a12 * b.a22, a.a21 * b.a11 + a.a22 * b.a21,
          a.a21 * b.a12 + a.a22 * b.a22};
}

// A^n by squaring. A ball propagated through n products with A grows its radius like the
// n-th power of the entrywise |A| (the wrapping effect: |A| has spectral radius about
// 1 + omega t_s for the outer oscillator's rotation, e^(omega T) over the horizon); by
// squaring, through log2 n products of powers whose entries stay bounded.
Mat power(const Mat& A, long n) {
  Mat r{Ball(1.0), Ball(), Ball(), Ball(1.0)}, b = A;
  for (; n > 0; n >>= 1) {
    if (n & 1) r = r * b;
    if (n > 1) b = b * b;
  }
  return r;
}

// The spectral radius of the entrywise |A| (floating point: only the precision's choice rests on it).
double abs_spectral_radius(const Mat& A) {
  const double a = std::abs(A.a11.upper() / 2 + A.a11.lower() / 2), b = std::abs(A.a12.upper() / 2 + A.a12.lower() / 2);
  const double c = std::abs(A.a21.upper() / 2 + A.a21.lower() / 2), d = std::abs(A.a22.upper() / 2 + A.a22.lower() / 2);
  return (a + d) / 2 + std::sqrt((a - d) * (a - d) / 4 + b * c);
}

// ||A||_inf (the largest row sum of |A|), rounded up.
double inf_norm_up(const Mat& A) { return std::max((abs(A.a11) + abs(A.a12)).upper(), (abs(A.a21) + abs(A.a22)).upper()); }
Ball norm1(const Row& m) { return abs(m.x) + abs(m.y); }

// The tail's period (header, "FOR ALL TIME"): the least power of two M <= 2^20 with
// q = ||A^M||_inf <= 1/16, or 0 when there is none.
long decay_period(const Mat& A, double& q) {
  Mat P = A;
  for (long M = 1; M <= (1L << 20); M *= 2, P = P * P) {
    q = inf_norm_up(P);
    if (q <= 1.0 / 16.0) return M;
  }
  return 0;
}

// The least step k >= 1 from whose predecessor on the axis's reference is held: the flown
// instant fl((k - 1) t_s) at or after every segment's end, so that Delta(j) = 0 for j >= k - 1.
long held_from(const AxisPlan& axis, double t_s) {
  double t_end = 0.0;
  for (const Segment& seg : axis.segments) t_end = std::max(t_end, seg.t_end);
  long k = std::max(1L, static_cast<long>(t_end / t_s));
  while (static_cast<double>(k - 1) * t_s < t_end) ++k;
  return k;
}

// A = I + [0 t_s; 0 0] + (b1, b2)^T g_s L (header).
Mat feedback_map(const Ball& T, const Ball& b1, const Ball& b2, const Ball& gs, const Row& L) {
  const Ball one(1.0);
  return {one + b1 * gs * L.x, T + b1 * gs * L.y, b2 * gs * L.x, one + b2 * gs * L.y};
}

// The reference of one axis at a flown sample time t (s), exactly (balls), with the flown
// code's choice of segment (AxisPlan::at, the same comparisons on the same double t).
void reference_at(const AxisPlan& axis, double t, Ball& pos, Ball& vel) {
  double held = axis.initial;
  for (const Segment& seg : axis.segments) {
    if (t < seg.t_start) break;
    if (t >= seg.t_end) {
      held = seg.to;
      continue;
    }
    const Ball D = Ball(seg.t_end) - Ball(seg.t_start), tau = (Ball(t) - Ball(seg.t_start)) / D;
    const Ball amp = Ball(seg.to) - Ball(held), tau2 = tau * tau, one(1.0);
    pos = Ball(held) + amp * tau2 * tau * (Ball(10.0) + tau * (Ball(-15.0) + Ball(6.0) * tau));
    vel = amp * Ball(30.0) * tau2 * (one - tau) * (one - tau) / D;
    return;
  }
  pos = Ball(held);
  vel = Ball();
}

// Each quantity's a, b, c_w, c_u, c_ref (header).
struct Coef {
  Row a, b, cw, cref;
  Ball cu;
};
struct Model {
  Mat A;
  std::array<Coef, kQuantityCount> cf;
};

// The axis's map and the quantities' coefficients, at this thread's precision.
Model model(const Scenario& s, int axis) {
  const Gains& G = s.controller.gains;
  const Ball T(s.sim.t_s), T2 = T * T, two(2.0), zero;
  const bool euler_plant = s.sim.plant == PlantKind::euler;
  const Row L = axis == 0 ? Row{Ball(-G.lambda_x1), Ball(-G.lambda_x2)} : Row{Ball(G.lambda_y1), Ball(G.lambda_y2)};
  const Ball gs = axis == 0 ? Ball(s.plant.g) : -Ball(s.plant.g);
  const Ball b1 = euler_plant ? zero : T2 / two;
  const Ball h = s.controller.design_model == DesignModel::zoh ? T2 / two : zero;
  const Mat A = feedback_map(T, b1, T, gs, L), Ap = feedback_map(T, h, T, gs, L);
  const Mat A2 = {A.a11 - two, A.a12, A.a21, A.a22 - two}, Ap2 = {Ap.a11 - two, Ap.a12, Ap.a21, Ap.a22 - two};
  const Row Lt = (Ball(1.0) / T) * L, Lt2 = (Ball(1.0) / T2) * L;
  Model md{A, {}};
  std::array<Coef, kQuantityCount>& cf = md.cf;
  cf[kE] = {{Ball(1.0), zero}, {}, {}, {}, zero};
  cf[kR] = {L, {}, {}, {}, zero};
  cf[kRDot] = {Lt, Ball(-1.0) * Lt, {}, {}, zero};
  cf[kD2] = {Lt2 * A2, Lt2, Lt2, Lt2, zero};
  cf[kD2p] = {Lt2 * Ap2, Lt2, {}, Lt2, dot(Lt2, Row{h, T})};
  cf[kEDot] = {{zero, Ball(1.0)}, {}, {}, {}, zero};
  return md;
}

}  // namespace

AxisEnclosure::AxisEnclosure(const Scenario& s, int axis, long steps, int phases, std::array<double, 2> xi0,
                             bool all_time) {
  if (steps < 1 || phases < 1) throw std::invalid_argument("outer enclosure: at least one step and one phase");
  phases = static_cast<int>(std::min<long>(phases, steps));
  for (int p = 0; p <= phases; ++p) start_.push_back(steps * p / phases);
  U_.assign(phases + 1, 0.0);  // the last: the tail's
  R_.assign(phases + 1, 0.0);
  const Model md = model(s, axis);
  const Mat& A = md.A;
  const std::array<Coef, kQuantityCount>& cf = md.cf;
  double q_tail = 1.0;
  long M = 0;
  if (all_time) {
    M = decay_period(A, q_tail);
    if (M > 0) {
      tail_why_.clear();
      K0_ = std::max(steps, held_from(s.mission.axes[axis], s.sim.t_s)) + 4 * M;  // 4 periods: decayed by q^4
    } else {
      tail_why_ = "the outer loop decays too slowly for a bound for all time: ||A^M||_inf > 1/16 at M = 2^20 steps";
    }
  }
  const long len = has_tail() ? K0_ + M : steps;  // the sums' explicit terms
  const long explicit_steps = has_tail() ? K0_ : steps;
  const Ball T(s.sim.t_s), two(2.0);
  const bool euler_plant = s.sim.plant == PlantKind::euler;
  // The support function of one step's input set per unit bound of |u| (header).
  auto support = [&](const Row& m) {
    return euler_plant ? T * abs(m.y) : channel::abs_linear_integral(m.y, m.x, T);
  };
  // An input of e alone per unit bound (direction (1, 0)): the Euler plant's position rounding,
  // the hybrid plant's flow over an interval t_s + eta (certificate.cpp).
  auto support_e = [](const Row& m) { return abs(m.x); };
  const Ball c_h = euler_plant ? T : max(T * T / two, T);  // h(m) <= c_h ||m||_1
  const Ball geo = Ball(q_tail) / (Ball(1.0) - Ball(q_tail));
  std::array<std::vector<double>, kQuantityCount> initial;  // sup |F| of A^k xi(0) over the box, per step
  std::array<Ball, kQuantityCount> m_max;  // max over 1 <= n <= M of ||m_n||_1 (the tail)
  for (int q = 0; q < kQuantityCount; ++q) {
    Series& S = q_[q];
    const Coef& c = cf[q];
    S.local = (support(c.cw) + abs(c.cu)).upper();
    S.local_e = support_e(c.cw).upper();
    S.H_up.resize(len + 1);
    S.H_lo.resize(len + 1);
    S.He_up.resize(len + 1);
    S.He_lo.resize(len + 1);
    Ball H, He, last_period;         // last_period: the sum of ||m_n||_1 over [K0, K0 + M)
    Row m = c.a;                   // m_0 = a
    const Row next = c.a * A + c.b;  // m_j = (a A + b) A^(j-1), j >= 1
    constexpr long kAnchor = 1024;   // m_j afresh from A^(j-1) by squaring every kAnchor steps
    const Ball box0(xi0[0]), box1(xi0[1]);
    initial[q].resize(xi0[0] > 0.0 || xi0[1] > 0.0 ? explicit_steps : 0);
    for (long j = 0; j <= len; ++j) {
      S.H_up[j] = H.upper();
      S.H_lo[j] = H.lower();
      S.He_up[j] = He.upper();
      S.He_lo[j] = He.lower();
      if (j == len) break;
      if (!initial[q].empty() && j < explicit_steps) {
        const Row h = j == 0 ? c.a + c.b : m;  // the direction of xi(0) in F(j)
        initial[q][static_cast<std::size_t>(j)] = (abs(h.x) * box0 + abs(h.y) * box1).upper();
      }
      if (has_tail() && j >= 1 && j <= M) m_max[q] = max(m_max[q], norm1(m));
      if (has_tail() && j >= K0_) last_period += norm1(m);
      H += support(m);
      He += support_e(m);
      m = j == 0 ? next : (j % kAnchor == 0 ? next * power(A, j) : m * A);
    }
    if (has_tail()) {  // the terms from K0 + M on, by the geometric series (header)
      S.H_inf = (H + c_h * geo * last_period).upper();
      S.He_inf = (He + geo * last_period).upper();
    }
  }
  // The reference's response, xi_nom(k+1) = A xi_nom(k) - Delta(k), and each |F_nom(k)|: a
  // recursion, so its radius grows like |A|'s spectral radius to the k-th power; the midpoints
  // carry that many more bits.
  for (Series& S : q_) S.nom.resize(explicit_steps);
  const double growth = static_cast<double>(explicit_steps) * std::log2(std::max(1.0, abs_spectral_radius(A)));
  const Ball::Precision bits(Ball::kPrec + static_cast<long>(std::min(growth, 8192.0)) + 64);
  const Model fine = model(s, axis);  // A and the coefficients again, at these bits
  const AxisPlan& plan = s.mission.axes[axis];
  Row xi, xi_prev;  // xi_nom(k), xi_nom(k-1): 0 at k = 0 (the flight starts on the reference)
  Ball pos, vel, pos1, vel1;
  reference_at(plan, 0.0, pos, vel);
  for (long k = 0; k < explicit_steps; ++k) {
    reference_at(plan, static_cast<double>(k + 1) * s.sim.t_s, pos1, vel1);  // t_{k+1} as simulate() forms it
    const Row delta{pos1 - pos - Ball(s.sim.t_s) * vel, vel1 - vel};
    for (int q = 0; q < kQuantityCount; ++q) {
      const Coef& c = fine.cf[q];
      q_[q].nom[k] = abs(dot(c.a, Row{xi.x, xi.y}) + dot(c.b, xi_prev) - dot(c.cref, delta)).upper();
      if (!initial[q].empty()) q_[q].nom[k] = add_up(q_[q].nom[k], initial[q][static_cast<std::size_t>(k)]);
    }
    xi_prev = xi;
    xi = Row{fine.A.a11 * xi.x + fine.A.a12 * xi.y - delta.x, fine.A.a21 * xi.x + fine.A.a22 * xi.y - delta.y};
    pos = pos1;
    vel = vel1;
  }
  if (has_tail()) {  // k >= K0: m_(k - K0 + 1) xi_nom(K0 - 1) and m_k xi(0) (header)
    const Ball sup_xi = max(abs(xi_prev.x), abs(xi_prev.y)) + Ball(std::max(xi0[0], xi0[1]));
    for (int q = 0; q < kQuantityCount; ++q) q_[q].far_nom = (m_max[q] * sup_xi).upper();
  }
}

void AxisEnclosure::prepare(int p) {
  if (prepared_ == p) return;
  if (p == phases() && !has_tail()) throw std::logic_error("outer enclosure: no tail phase (" + tail_why_ + ")");
  const long a = start_[p], b = end(p);
  for (int q = 0; q < kQuantityCount; ++q) {
    const Series& S = q_[q];
    std::vector<double>& fx = fixed_part_[q];
    std::vector<double>& own = own_sum_[q];
    std::vector<double>& own_e = own_sum_e_[q];
    fx.assign(b - a, 0.0);
    own.assign(b - a, 0.0);
    own_e.assign(b - a, 0.0);
    // The e input's share (a rounding-sized bound): its largest phase bound times the support
    // over all the steps before phase p, [k - a, k), which contains each phase's range.
    const double R_max = p > 0 ? *std::max_element(R_.begin(), R_.begin() + p) : 0.0;
    for (long k = a; k < b; ++k) {
      double v = S.nom[k];
      for (int r = 0; r < p; ++r) {  // phases before p: the steps [start_r, start_{r+1}), all before k
        v = add_up(v, mul_up(U_[r], sub_up(S.H_up[k - start_[r]], S.H_lo[k - start_[r + 1]])));
      }
      if (R_max > 0.0) v = add_up(v, mul_up(R_max, sub_up(S.He_up[k], S.He_lo[k - a])));
      fx[k - a] = v;
      own[k - a] = add_up(S.H_up[k - a], S.local);  // phase p's own steps before k, and step k
      own_e[k - a] = add_up(S.He_up[k - a], S.local_e);
    }
  }
  prepared_ = p;
}

std::array<double, kQuantityCount> AxisEnclosure::bounds(int p, double U_p, double R_p) {
  prepare(p);
  std::array<double, kQuantityCount> out{};
  for (int q = 0; q < kQuantityCount; ++q) {
    double best = 0.0;
    for (std::size_t i = 0; i < own_sum_[q].size(); ++i) {
      double v = add_up(fixed_part_[q][i], mul_up(U_p, own_sum_[q][i]));
      if (R_p > 0.0) v = add_up(v, mul_up(R_p, own_sum_e_[q][i]));
      best = std::max(best, v);
    }
    if (p == phases()) best = std::max(best, far_bound(q, U_p, R_p));
    out[q] = best;
  }
  return out;
}

// The tail's bound over the steps k >= K0 (header, "FOR ALL TIME").
double AxisEnclosure::far_bound(int q, double U_p, double R_p) const {
  const Series& S = q_[q];
  const long n = K0_ - start_[phases()];
  const double U_max = *std::max_element(U_.begin(), U_.end() - 1), R_max = *std::max_element(R_.begin(), R_.end() - 1);
  double v = add_up(S.far_nom, mul_up(U_max, sub_up(S.H_inf, S.H_lo[n])));
  if (R_max > 0.0) v = add_up(v, mul_up(R_max, sub_up(S.He_inf, S.He_lo[n])));
  v = add_up(v, mul_up(U_p, add_up(S.H_inf, S.local)));
  if (R_p > 0.0) v = add_up(v, mul_up(R_p, add_up(S.He_inf, S.local_e)));
  return v;
}

void AxisEnclosure::fix(int p, double U_p, double R_p) {
  U_[p] = U_p;
  R_[p] = R_p;
  prepared_ = -1;
}

void AxisEnclosure::reset() {
  U_.assign(U_.size(), 0.0);
  R_.assign(R_.size(), 0.0);
  prepared_ = -1;
}

}  // namespace vtol::outer

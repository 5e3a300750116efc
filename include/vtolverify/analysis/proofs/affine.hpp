#pragma once
// Affine forms over Arb balls: x = c + sum_i a_i eps_i, each eps_i in [-1, 1] a noise symbol
// shared by every value that depends on the same input, c and a_i balls. Linear operations
// are exact on the form, so x - x, (r + e) - r and (p - (p - t_s w)) / t_s cancel instead of
// widening as intervals do; a product or a nonlinear function adds one fresh symbol for its
// remainder (standard affine arithmetic, de Figueiredo and Stolfi, here with ball
// coefficients, so every coefficient is outward rounded). range() encloses every value the
// form takes; it is what rounded.hpp reads magnitudes and branches from.
#include <algorithm>
#include <atomic>
#include <utility>
#include <vector>

#include "vtolverify/analysis/proofs/interval.hpp"

namespace vtol {

class Affine {
 public:
  Affine() = default;
  explicit Affine(Ball c) : c_(std::move(c)) {}
  /// [lo, hi] as a fresh symbol: (lo + hi) / 2 + (hi - lo) / 2 eps (outward).
  static Affine symbol(double lo, double hi) {
    Affine a(Ball(lo) / Ball(2.0) + Ball(hi) / Ball(2.0));
    const double r = (Ball(hi) / Ball(2.0) - Ball(lo) / Ball(2.0)).upper();
    if (r > 0.0) a.t_.push_back({fresh(), Ball(r)});
    return a;
  }

  const Ball& center() const { return c_; }
  bool is_point() const { return t_.empty() && c_.upper() == c_.lower(); }
  /// sum |a_i|, rounded up.
  double radius() const {
    Ball r;
    for (const auto& [id, a] : t_) r += Ball(a.mag());
    return r.upper();
  }
  Ball range() const { return t_.empty() ? c_ : c_ + Ball::symmetric(radius()); }

  Affine operator-() const {
    Affine r(-c_);
    r.t_.reserve(t_.size());
    for (const auto& [id, a] : t_) r.t_.push_back({id, -a});
    return r;
  }
  friend Affine operator+(const Affine& x, const Affine& y) { return merge(x, y, false); }
  friend Affine operator-(const Affine& x, const Affine& y) { return merge(x, y, true); }
  /// x y = cx cy + sum (cx y_i + cy x_i) eps_i + rad(x) rad(y) eps_new.
  friend Affine operator*(const Affine& x, const Affine& y) {
    Affine r(x.c_ * y.c_);
    std::size_t i = 0, j = 0;
    while (i < x.t_.size() || j < y.t_.size()) {
      if (j == y.t_.size() || (i < x.t_.size() && x.t_[i].first < y.t_[j].first)) {
        r.t_.push_back({x.t_[i].first, y.c_ * x.t_[i].second}), ++i;
      } else if (i == x.t_.size() || y.t_[j].first < x.t_[i].first) {
        r.t_.push_back({y.t_[j].first, x.c_ * y.t_[j].second}), ++j;
      } else {
        r.t_.push_back({x.t_[i].first, x.c_ * y.t_[j].second + y.c_ * x.t_[i].second}), ++i, ++j;
      }
    }
    r.add_noise((Ball(x.radius()) * Ball(y.radius())).upper());
    return r;
  }
  /// f(x) for f with derivative df, both Ball functions: x's range X, its midpoint m,
  /// alpha = f'(m) (a point); f(x) = alpha x + g(x), g(x) = f(x) - alpha x enclosed by the
  /// mean value form g(m) + (f'(X) - alpha)(X - m) over X, its width a fresh symbol.
  template <class F, class DF>
  Affine apply(F f, DF df) const {
    if (t_.empty()) return Affine(f(c_));  // a ball with no symbol: Arb's enclosure
    const Ball X = range();
    const Ball m((X.lower() + X.upper()) / 2.0);  // any point of X
    const Ball alpha(((df(m).lower() + df(m).upper()) / 2.0));
    const Ball g = (f(m) - alpha * m) + (df(X) - alpha) * (X - m);
    const double mid = (g.lower() + g.upper()) / 2.0;
    Affine r = scale(alpha);
    r.c_ += Ball(mid);
    r.add_noise(std::max((Ball(g.upper()) - Ball(mid)).upper(), (Ball(mid) - Ball(g.lower())).upper()));
    return r;
  }
  Affine scale(const Ball& k) const {
    Affine r(c_ * k);
    r.t_.reserve(t_.size());
    for (const auto& [id, a] : t_) r.t_.push_back({id, a * k});
    return r;
  }

 private:
  Ball c_;
  std::vector<std::pair<unsigned long long, Ball>> t_;  // sorted by symbol id

  static unsigned long long fresh() {
    static std::atomic<unsigned long long> next{0};
    return ++next;
  }
  void add_noise(double r) {
    if (r > 0.0) t_.push_back({fresh(), Ball(r)});  // the newest id: the order is kept
  }
  static Affine merge(const Affine& x, const Affine& y, bool minus) {
    Affine r(minus ? x.c_ - y.c_ : x.c_ + y.c_);
    std::size_t i = 0, j = 0;
    while (i < x.t_.size() || j < y.t_.size()) {
      if (j == y.t_.size() || (i < x.t_.size() && x.t_[i].first < y.t_[j].first)) {
        r.t_.push_back(x.t_[i++]);
      } else if (i == x.t_.size() || y.t_[j].first < x.t_[i].first) {
        r.t_.push_back({y.t_[j].first, minus ? -y.t_[j].second : y.t_[j].second}), ++j;
      } else {
        r.t_.push_back({x.t_[i].first, minus ? x.t_[i].second - y.t_[j].second : x.t_[i].second + y.t_[j].second}), ++i, ++j;
      }
    }
    return r;
  }
};

}  // namespace vtol
